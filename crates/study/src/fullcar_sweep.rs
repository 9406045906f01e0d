//! The full car's ρ sweep (`rideheight sweep` on a full car): for each ρ the design with
//! `Q = ρ` on CPDP, pitch and roll and `R = 2` per corner (the half-car's `Q = ρ·I`, `R = I`
//! per axle, mapped as in the README), its closed-loop poles, and the metrics of its
//! initial-pitch response ([`crate::scenario::Metrics`], streamed: [`crate::fullcar_sim`])
//! with the forces summed per axle, so that a symmetric full car gives the half-car's sweep.

use crate::StudyError;
use crate::fullcar::{FullCarDesign, design, weights_by_name};
use crate::fullcar_sim::{FullScenario, stream};
use crate::scenario::{Metrics, MetricsStream};
use crate::sweep::InitialPitch;
use rayon::prelude::*;
use rideheight_vehicle::four_tracks::FourTracks;
use rideheight_vehicle::fullcar::FullCarParams;

/// One design of the full car's sweep.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FullSweepPoint {
    /// ρ.
    pub rho: f64,
    /// `F1`, one row per corner force.
    pub f1: Vec<Vec<f64>>,
    /// The largest real part of the closed-loop chassis modes (1/s).
    pub max_re_chassis_pole: f64,
    /// The initial-pitch response's metrics (per-axle forces).
    pub metrics: Metrics,
}

/// The metrics of `d`'s initial-pitch response `ip`, forces summed per axle.
pub fn initial_pitch_metrics(d: &FullCarDesign, road: &FourTracks, ip: InitialPitch) -> Result<Metrics, StudyError> {
    let (cpdp, pitch) = (d.sys.output_index("CPDP")?, d.sys.output_index("pitch")?);
    let samples = (ip.duration / ip.h).round() as usize + 1;
    let mut m = MetricsStream::new(ip.theta0, ip.h, samples);
    let sc = FullScenario::Initial {
        state: "pitch".into(),
        value: ip.theta0,
    };
    stream::<StudyError>(d, road, &sc, ip.duration, ip.h, |s| {
        m.push([s.y[cpdp], s.y[pitch]], [s.u[0] + s.u[1], s.u[2] + s.u[3]]);
        Ok(())
    })?;
    Ok(m.finish())
}

/// The sweep over `rhos`, in parallel, in order; `progress` once per finished design.
pub fn sweep(
    car: &FullCarParams,
    road: &FourTracks,
    rhos: &[f64],
    ip: InitialPitch,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<FullSweepPoint>, StudyError> {
    let sys = rideheight_vehicle::fullcar::model(car)?;
    rhos.par_iter()
        .map(|&rho| -> Result<FullSweepPoint, StudyError> {
            let mut w = weights_by_name(&sys, &[("CPDP", rho), ("pitch", rho), ("roll", rho)], 2.0)?;
            w.r = vec![2.0; sys.m()];
            let d = design(car, road, &w)?;
            let acl = &d.sys.a - &d.sys.b * &d.regulator.f1;
            let poles: Vec<(f64, f64)> = d.regulator.closed_loop_poles.iter().map(|e| (e.0, e.1)).collect();
            let chassis = d.sys.chassis_flags(&acl, &poles);
            let max_re_chassis_pole = poles
                .iter()
                .zip(&chassis)
                .filter(|(_, c)| **c)
                .map(|(e, _)| e.0)
                .fold(f64::NEG_INFINITY, f64::max);
            let metrics = initial_pitch_metrics(&d, road, ip)?;
            progress();
            Ok(FullSweepPoint {
                rho,
                f1: crate::sweep::rows(&d.regulator.f1),
                max_re_chassis_pole,
                metrics,
            })
        })
        .collect()
}
