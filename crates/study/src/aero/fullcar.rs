//! The aero studies on the full car ([`FullGroundEffectCar`]): the trim over speed, stability
//! against speed and the porpoising runs, by the same code as the half-car's
//! ([`super::trim::branch`], [`super::stability::stability_over`], [`super::porpoise::run_on`]
//! and [`super::porpoise::bifurcation_on`], generic over [`super::platform::Platform`]), with the
//! full car's own result rows: roll and the four corners' ride heights beside the axles'.
//!
//! The active car: the half-car's fixed-gain LQR ([`super::stability`]) on the four corners
//! ([`design_fixed`]), its stability and porpoising by the same generic code.

use super::AeroStudyError;
use super::platform::Platform;
use super::stability::{DesignModel, FixedGains, StabilityCurve, stability_over};
use super::trim::branch;
use rideheight_control::{Weights, design_lqr_feedforward};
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
    stability_curve_with(car, sweep, None, "passive")
}

/// [`stability_curve`] of the passive car (`gains = None`) or of the active car with fixed
/// gains ([`design_fixed`]), labelled `label`.
pub fn stability_curve_with(
    car: &FullGroundEffectCar,
    sweep: &FullTrimSweep,
    gains: Option<&FixedGains>,
    label: &str,
) -> Result<StabilityCurve, AeroStudyError> {
    let trims: Vec<&FullTrim> = sweep.points.iter().map(|p| &p.trim).collect();
    stability_over(car, &trims, &|_| gains.cloned(), label)
}

/// The active full car's fixed gains: full-state LQR `u = −F1·x` (27)–(28) designed at the trim
/// `t` on the quasi-steady model (the downforce follows the ride heights at once: no gains on
/// `D_f`, `D_r`), with the road and acceleration disturbances of
/// [`rideheight_vehicle::fullcar::disturbance_filter`], by the half-car's Bryson rule
/// `bryson = [c.p. ride height, angle, force]` ([`super::stability::design_fixed`]):
///
/// ```text
/// q_CPDP = 1/b_h²,  q_pitch = q_roll = 1/b_θ²,  every other output 0,
/// r_i = 2/b_F²  per corner (the half-car's b_F is an axle's force, which two corners share)
/// ```
///
/// so that on a car whose sides are alike the cost of a symmetric motion is the half-car's:
/// `F_fl = F_fr = F_f/2` costs `2·(F_f/2)²·2/b_F² = F_f²/b_F²`. Its gains on the symmetric
/// motions are then the half-car's (half per corner), and roll is held by the same rule.
pub fn design_fixed(car: &FullGroundEffectCar, t: &FullTrim, bryson: [f64; 3]) -> Result<FixedGains, AeroStudyError> {
    design_at(car, t, bryson, DesignModel::QuasiSteady)
}

/// [`design_fixed`] on the model `model`: quasi-steady, or with the aero lag as states (the
/// gains then feed back the lagged downforce `D_f`, `D_r` too), as the half-car's
/// [`super::stability::design_at`].
pub fn design_at(
    car: &FullGroundEffectCar,
    t: &FullTrim,
    bryson: [f64; 3],
    model: DesignModel,
) -> Result<FixedGains, AeroStudyError> {
    let [bh, bt, bf] = bryson;
    for (what, v) in [("c.p. ride height", bh), ("angle", bt), ("force", bf)] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(AeroStudyError::Invalid {
                what: format!("Bryson's acceptable {what}"),
                value: v.to_string(),
                allowed: "a finite value greater than zero".into(),
            });
        }
    }
    let sys = car.linear(t, model == DesignModel::Lagged)?;
    let q = sys
        .outputs
        .iter()
        .map(|o| match o.name.as_str() {
            "CPDP" => 1.0 / (bh * bh),
            "pitch" | "roll" => 1.0 / (bt * bt),
            _ => 0.0,
        })
        .collect();
    let w = Weights {
        q,
        r: vec![2.0 / (bf * bf); sys.m()],
    };
    let reg = design_lqr_feedforward(&sys, &rideheight_vehicle::fullcar::disturbance_filter(&car.car), &w)?;
    Ok(FixedGains {
        design_speed: t.speed,
        states: sys.states.iter().map(|s| s.name.clone()).collect(),
        gains: (0..reg.f1.nrows())
            .map(|i| reg.f1.row(i).iter().copied().collect())
            .collect(),
        bryson,
    })
}
