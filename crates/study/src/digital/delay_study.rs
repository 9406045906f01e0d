//! The delay study: naive against delay-aware designs over the sample period and the delay.

use crate::StudyError;
use rayon::prelude::*;
use rideheight_control::delay::{DelayedPlant, DigitalRegulator, delay_aware_lqr, evaluate};
use rideheight_control::{Mat, Signal, Weights};
use rideheight_equations::{RiccatiOptions, care, spectral_radius};
use rideheight_vehicle::HalfCarParams;
use serde::Serialize;

use super::model::*;

/// One point of the delay study.
#[derive(Clone, Debug, Serialize)]
pub struct DelayPoint {
    /// Sample period (s).
    pub h: f64,
    /// Computation delay as a fraction of `h`.
    pub tau_fraction: f64,
    /// Spectral radius with the continuous gain applied at the samples.
    pub naive_radius: f64,
    /// Its cost over the continuous optimum (None: not asymptotically stable).
    pub naive_cost_ratio: Option<f64>,
    /// Spectral radius of the delay-aware design.
    pub aware_radius: f64,
    /// Its cost over the continuous optimum.
    pub aware_cost_ratio: Option<f64>,
}

/// The largest sample period at which the naive design is still asymptotically stable, for
/// one delay fraction.
#[derive(Clone, Debug, Serialize)]
pub struct NaiveLimit {
    /// `τ/h`.
    pub tau_fraction: f64,
    /// Largest stable `h` (s), found by bisection between the grid points (None: stable over
    /// the whole grid, or unstable at its smallest `h`: [`NaiveLimit::grid`] says which).
    pub h_max: Option<f64>,
    /// Where the limit lies against the grid.
    pub grid: NaiveGrid,
}

/// Where the naive design's stability limit lies against the grid of sample periods.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum NaiveGrid {
    /// Between two grid points ([`NaiveLimit::h_max`]).
    LimitFound,
    /// Stable at every sample period of the grid.
    StableOverGrid,
    /// Unstable already at the smallest sample period of the grid.
    UnstableAtFirstPoint,
}

impl DelayStudy {
    /// The naive design's limit at one delay fraction in words: `97.89 ms`, `stable over the
    /// whole grid (h up to 100 ms)` or `unstable already at the grid's smallest h (0.5 ms)`.
    pub fn describe_naive_limit(&self, l: &NaiveLimit) -> String {
        let hs: Vec<f64> = self
            .points
            .iter()
            .filter(|pt| pt.tau_fraction == l.tau_fraction)
            .map(|pt| pt.h)
            .collect();
        let ms = |h: Option<&f64>| h.map_or("—".to_string(), |h| format!("{} ms", (h * 1e9).round() / 1e6));
        match (l.grid, l.h_max) {
            (NaiveGrid::LimitFound, Some(h)) => format!("{:.2} ms", h * 1e3),
            (NaiveGrid::UnstableAtFirstPoint, _) => {
                format!("unstable already at the grid's smallest h ({})", ms(hs.first()))
            }
            _ => format!("stable over the whole grid (h up to {})", ms(hs.last())),
        }
    }
}

/// The delay study.
#[derive(Clone, Debug, Serialize)]
pub struct DelayStudy {
    /// The continuous optimum cost of the initial-pitch response `x0ᵀ·P·x0`.
    pub continuous_cost: f64,
    /// Initial pitch (rad).
    pub theta0: f64,
    /// Number of design-model states.
    pub states: usize,
    /// The grid, `h` fastest.
    pub points: Vec<DelayPoint>,
    /// Where the naive design fails, per delay fraction.
    pub naive_limits: Vec<NaiveLimit>,
}

pub(super) fn naive_radius(a: &Mat, b: &Mat, f: &Mat, h: f64, tau: f64) -> Result<f64, StudyError> {
    let dp = DelayedPlant::new(a, b, h, tau)?;
    Ok(spectral_radius(&dp.closed_loop(&dp.naive_gain(f)))?)
}

/// A continuous design problem for the delay study, of any car: `x' = A·x + B·u`, the cost
/// `∫ xᵀ·Q·x + uᵀ·R·u dt` and the initial state of the cost's response.
#[derive(Clone, Debug)]
pub struct DelayProblem {
    /// `A`.
    pub a: Mat,
    /// `B`.
    pub b: Mat,
    /// `Q` on the states.
    pub q: Mat,
    /// `R`.
    pub r: Mat,
    /// The initial state of the cost's response.
    pub x0: Vec<f64>,
}

/// The delay-aware regulator at one `(h, τ)` on the cost's design model of `p`, with the
/// names of the states of `z = [x; u_{k−1}]`.
pub fn delay_design(
    p: &HalfCarParams,
    w: &Weights,
    h: f64,
    tau: f64,
) -> Result<(DigitalRegulator, Vec<Signal>), StudyError> {
    let plant = digital_plant(p, &Mat::zeros(0, 8), &Disturbances::default_for(p));
    let (q, r) = weights_matrices(&plant, w);
    let reg = delay_aware_lqr(&plant.a, &plant.b, &q, &r, h, tau)?;
    Ok((reg, z_states(&plant)))
}

/// Runs the delay study on the cost's design model of `p` with weights `w` over the sample
/// periods `hs` and delay fractions `fracs`; the cost is that of the initial-pitch response
/// `θ0` from `t = 0` (the total continuous cost, computed exactly: [`evaluate`]).
pub fn delay_study(
    p: &HalfCarParams,
    w: &Weights,
    hs: &[f64],
    fracs: &[f64],
    theta0: f64,
) -> Result<DelayStudy, StudyError> {
    let plant = digital_plant(p, &Mat::zeros(0, 8), &Disturbances::default_for(p));
    let (q, r) = weights_matrices(&plant, w);
    let x0 = initial_pitch(&plant, theta0)?;
    let problem = DelayProblem {
        a: plant.a.clone(),
        b: plant.b.clone(),
        q,
        r,
        x0,
    };
    delay_study_of(&problem, hs, fracs, theta0)
}

/// The delay study of any car's design problem `pr` (as [`delay_study`]); `theta0` is only
/// recorded (the response starts from `pr.x0`).
pub fn delay_study_of(pr: &DelayProblem, hs: &[f64], fracs: &[f64], theta0: f64) -> Result<DelayStudy, StudyError> {
    let (q, r) = (&pr.q, &pr.r);
    let cont = care(&pr.a, &pr.b, q, r, None, &RiccatiOptions::default())?;
    let x0m = Mat::from_column_slice(pr.x0.len(), 1, &pr.x0);
    let x0 = &pr.x0;
    let j_cont = (x0m.transpose() * &cont.x * &x0m)[(0, 0)];
    let grid: Vec<(f64, f64)> = fracs.iter().flat_map(|&f| hs.iter().map(move |&h| (h, f))).collect();
    let points: Vec<DelayPoint> = grid
        .par_iter()
        .map(|&(h, frac)| -> Result<DelayPoint, StudyError> {
            let tau = h * frac;
            let reg = delay_aware_lqr(&pr.a, &pr.b, q, r, h, tau)?;
            let naive = evaluate(&reg.plant, &reg.cost, &reg.plant.naive_gain(&cont.k), x0)?;
            let aware = evaluate(&reg.plant, &reg.cost, &reg.riccati.k, x0)?;
            Ok(DelayPoint {
                h,
                tau_fraction: frac,
                naive_radius: naive.spectral_radius,
                naive_cost_ratio: naive.cost.map(|j| j / j_cont),
                aware_radius: aware.spectral_radius,
                aware_cost_ratio: aware.cost.map(|j| j / j_cont),
            })
        })
        .collect::<Result<_, _>>()?;
    let mut naive_limits = Vec::new();
    for &frac in fracs {
        let row: Vec<&DelayPoint> = points.iter().filter(|pt| pt.tau_fraction == frac).collect();
        let first_bad = row.iter().position(|pt| pt.naive_radius >= 1.0);
        let h_max = match first_bad {
            Some(i) if i > 0 => {
                let (mut lo, mut hi) = (row[i - 1].h, row[i].h);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if naive_radius(&pr.a, &pr.b, &cont.k, mid, mid * frac)? < 1.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                Some(lo)
            }
            _ => None,
        };
        let grid = match (first_bad, h_max) {
            (_, Some(_)) => NaiveGrid::LimitFound,
            (Some(_), None) => NaiveGrid::UnstableAtFirstPoint,
            (None, None) => NaiveGrid::StableOverGrid,
        };
        naive_limits.push(NaiveLimit {
            tau_fraction: frac,
            h_max,
            grid,
        });
    }
    Ok(DelayStudy {
        continuous_cost: j_cont,
        theta0,
        states: pr.a.nrows(),
        points,
        naive_limits,
    })
}
