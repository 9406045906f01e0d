//! Sweeps over the weight ratio ρ: for each ρ the design, its closed-loop poles and the 10 s
//! initial-pitch response with its metrics, computed while simulating (no trajectory is
//! stored). Designs run in parallel (rayon).

use crate::StudyError;
use crate::scenario::{Metrics, initial_pitch_metrics};
use rayon::prelude::*;
use rideheight_control::{Mat, Regulator, StateSpace, Weights, design_lqr_feedforward};
use serde::Serialize;

/// `n` log-spaced values in `[lo, hi]`.
pub fn logspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![lo],
        _ => (0..n)
            .map(|i| 10f64.powf(lo.log10() + (hi.log10() - lo.log10()) * i as f64 / (n - 1) as f64))
            .collect(),
    }
}

/// One point of a sweep.
#[derive(Clone, Debug, Serialize)]
pub struct SweepPoint {
    /// ρ (Q = ρ·I, R = I).
    pub rho: f64,
    /// F1 (row-major, m×n).
    pub f1: Vec<Vec<f64>>,
    /// F2 (row-major, m×q).
    pub f2: Vec<Vec<f64>>,
    /// Closed-loop poles `[re, im]` of `A − B·F1`.
    pub poles: Vec<[f64; 2]>,
    /// Metrics of the initial-pitch response (if simulated).
    pub metrics: Option<Metrics>,
}

/// Row-major nested vectors of a matrix.
pub fn rows(m: &Mat) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// The initial-pitch response a sweep simulates for each design's metrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialPitch {
    /// Initial pitch (rad).
    pub theta0: f64,
    /// Length of the response (s).
    pub duration: f64,
    /// Step (s).
    pub h: f64,
}

impl InitialPitch {
    /// The paper's: 0.1 rad, 10 s at 1 ms.
    pub const PAPER: Self = Self {
        theta0: 0.1,
        duration: 10.0,
        h: 1e-3,
    };
}

/// Designs (and optionally simulates) every ρ; `progress` is called once per finished point.
pub fn sweep(
    sys: &StateSpace,
    a_d: &Mat,
    rhos: &[f64],
    simulate: Option<InitialPitch>,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<(SweepPoint, Regulator)>, StudyError> {
    rhos.par_iter()
        .map(|&rho| {
            let reg = design_lqr_feedforward(sys, a_d, &Weights::rho(rho, sys.c.nrows(), sys.m()))?;
            let metrics = match simulate {
                // Streamed: the metrics of `run` + `Metrics::of`, without the trajectory.
                Some(ip) => Some(initial_pitch_metrics(sys, &reg, ip.theta0, ip.duration, ip.h)?),
                None => None,
            };
            progress();
            Ok((
                SweepPoint {
                    rho,
                    f1: rows(&reg.f1),
                    f2: rows(&reg.f2),
                    poles: reg.closed_loop_poles.iter().map(|e| [e.0, e.1]).collect(),
                    metrics,
                },
                reg,
            ))
        })
        .collect()
}
