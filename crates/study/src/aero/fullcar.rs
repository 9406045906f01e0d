//! The aero studies on the full car ([`FullGroundEffectCar`]): the trim over speed, stability
//! against speed and the porpoising runs, by the same code as the half-car's
//! ([`super::trim::branch`], [`super::stability::stability_over`], [`super::porpoise::run`]
//! and [`super::porpoise::bifurcation`], generic over [`super::platform::Platform`]), with the
//! full car's own result rows: roll and the four corners' ride heights beside the axles'.
//!
//! The passive car only: the active car's fixed-gain design of [`super::stability`] is the
//! half-car's.

use super::AeroStudyError;
use super::platform::Platform;
use super::stability::{StabilityCurve, stability_over};
use super::trim::branch;
use rideheight_vehicle::aero::fullcar_trim::FullTrim;
use rideheight_vehicle::aero::{FlowState, FullGroundEffectCar};
use serde::Serialize;

/// One speed of the full car's sweep: the half-car's fields (same names) and the roll and
/// corner ride heights.
#[derive(Clone, Debug, Serialize)]
pub struct FullTrimPoint {
    /// Speed (m/s).
    pub speed: f64,
    /// Front ride height at the axle (m): the mean of the front corners'.
    pub ride_height_front: f64,
    /// Rear ride height at the axle (m).
    pub ride_height_rear: f64,
    /// Ride height at the c.p. (m).
    pub ride_height_cp: f64,
    /// Front downforce (N), half at each front corner.
    pub downforce_front: f64,
    /// Rear downforce (N).
    pub downforce_rear: f64,
    /// Roll angle (rad, left side up positive).
    pub roll: f64,
    /// Ride height at the front-left corner (m).
    pub ride_height_fl: f64,
    /// Front-right (m).
    pub ride_height_fr: f64,
    /// Rear-left (m).
    pub ride_height_rl: f64,
    /// Rear-right (m).
    pub ride_height_rr: f64,
    /// Flow state of the equilibrium.
    pub flow: FlowState,
    /// Whether a steady flow state exists here.
    pub flow_consistent: bool,
    /// Whether the floor rests on the track at a corner.
    pub floor_contact: bool,
    /// `det K_s` of the static stiffness over the seven positions (its sign is what matters).
    pub static_stiffness_det: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// The trim itself.
    #[serde(skip)]
    pub trim: FullTrim,
}

/// The full car's sweep.
#[derive(Clone, Debug, Serialize)]
pub struct FullTrimSweep {
    /// The trims, in speed order, as far as the branch goes.
    pub points: Vec<FullTrimPoint>,
    /// Speed at which the lowest corner ride height reaches zero (m/s), if in range.
    pub bottoming_speed: Option<f64>,
    /// Speed at which the static stiffness's determinant crosses zero (m/s), if in range.
    pub divergence_speed: Option<f64>,
    /// Why the sweep stopped before the last speed, if it did.
    pub stopped: Option<String>,
}

/// The passive full car's trim at each of `speeds` (increasing, > 0) by continuation from rest,
/// with the bottoming speed (the lowest corner on the track) and the divergence speed, as the
/// half-car's [`super::trim::trim_sweep`].
pub fn trim_sweep(car: &FullGroundEffectCar, speeds: &[f64]) -> Result<FullTrimSweep, AeroStudyError> {
    let b = branch(car, speeds, |t: &FullTrim| {
        t.ride_height_corner.iter().copied().fold(f64::INFINITY, f64::min)
    })?;
    let points = b
        .trims
        .into_iter()
        .map(|t| {
            Ok(FullTrimPoint {
                speed: t.speed,
                ride_height_front: t.ride_height[0],
                ride_height_rear: t.ride_height[1],
                ride_height_cp: t.ride_height_cp,
                downforce_front: t.downforce[0],
                downforce_rear: t.downforce[1],
                roll: t.roll,
                ride_height_fl: t.ride_height_corner[0],
                ride_height_fr: t.ride_height_corner[1],
                ride_height_rl: t.ride_height_corner[2],
                ride_height_rr: t.ride_height_corner[3],
                flow: t.flow,
                flow_consistent: t.flow_consistent,
                floor_contact: t.floor_contact,
                static_stiffness_det: car.static_det(&t)?,
                iterations: t.iterations,
                trim: t,
            })
        })
        .collect::<Result<_, AeroStudyError>>()?;
    Ok(FullTrimSweep {
        points,
        bottoming_speed: b.bottoming_speed,
        divergence_speed: b.divergence_speed,
        stopped: b.stopped,
    })
}

/// The passive full car's stability over the trims of `sweep`: eigenvalues per speed, the
/// divergence and Hopf crossings with their mode shapes (heave, pitch and roll shares), as the
/// half-car's [`super::stability::stability_curve`].
pub fn stability_curve(car: &FullGroundEffectCar, sweep: &FullTrimSweep) -> Result<StabilityCurve, AeroStudyError> {
    let trims: Vec<&FullTrim> = sweep.points.iter().map(|p| &p.trim).collect();
    stability_over(car, &trims, &|_| None, "passive")
}
