//! The ride height to the local track against the paper's mean plane, side by side.
//!
//! The paper's aero spring acts on the chassis displacement alone, so the road never reaches
//! the chassis through the aerodynamics and, on the paper's car (no passive suspension), the
//! feedforward `F2` is zero. A real floor feels the gap to the track under it: with
//! [`RideHeightReference::LocalTrack`] the aero ride heights are `h_i − w_i` at the axles (the
//! track between them taken as linear). At one trim, on a random road, this module designs the
//! regulator ((27)–(28), [`crate::analysis::design_for_road`], full state on the lagged model)
//! on each model and evaluates
//!
//! - the mean-plane design on the mean-plane plant (what the paper's model predicts),
//! - the mean-plane design on the local-track plant (what that design does on the real car),
//! - the local-track design on the local-track plant,
//! - the passive car on the local-track plant,
//!
//! each by the stationary covariance of the closed loop with the road's states (its excited and
//! seen part, [`rideheight_control::stochastic::output_covariance`]:
//! [`crate::analysis::closed_loop_with_road`]): the RMS c.p. ride height from the mean plane
//! (`x3 − d·x7`) and from the local track (`x3 − d·x7 − (p_r·w_f + p_f·w_r)/l`), and the
//! probability that the floor touches the track, `P(h_cp,trim + Δh_local ≤ 0)` for a Gaussian
//! `Δh_local` ([`rideheight_control::stochastic::gaussian_tail`]: measured from the local
//! track in every case), and the size of `F2` (Frobenius norm over the road's states).

use super::AeroStudyError;
use crate::analysis::{closed_loop_with_road, design_for_road, passive};
use rideheight_control::stochastic::{Stationary, gaussian_tail, output_covariance};
use rideheight_control::{Mat, Regulator, StateSpace, Weights};
use rideheight_vehicle::aero::GroundEffectCar;
use rideheight_vehicle::aero::linearise::{RideHeightReference, linearise_with};
use rideheight_vehicle::aero::trim::Trim;
use rideheight_vehicle::road::RoadModel;
use serde::Serialize;

/// One evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct Evaluation {
    /// Which design on which plant.
    pub label: String,
    /// Frobenius norm of the feedforward on the road's states (N/m).
    pub f2_norm: f64,
    /// RMS c.p. ride height from the mean plane (m), if bounded.
    pub rms_ride_height_mean_plane: Option<f64>,
    /// RMS c.p. ride height from the local track (m), if bounded.
    pub rms_ride_height_local_track: Option<f64>,
    /// Probability that the floor touches the local track at the c.p., if bounded.
    pub floor_contact_probability: Option<f64>,
    /// `"bounded"`; `"unbounded"` (a mode the road excites and the ride height sees is not
    /// asymptotically stable: the variance grows without bound); or `"unstable"` (a mode the
    /// ride height sees is not asymptotically stable, excited or not: the loop has no
    /// stationary state), from [`output_covariance`] of the ride height to the local track.
    pub status: &'static str,
}

impl Evaluation {
    /// A value in millimetres with `digits` decimals, or the status where there is none.
    pub fn mm(&self, x: Option<f64>, digits: usize) -> String {
        x.map_or(self.status.to_string(), |v| format!("{:.digits$}", v * 1e3))
    }
}

/// The comparison at one trim.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// Speed (m/s).
    pub speed: f64,
    /// Static c.p. ride height at the trim (m).
    pub ride_height_cp: f64,
    /// The road.
    pub road: String,
    /// The evaluations (module docs).
    pub evaluations: Vec<Evaluation>,
}

fn evaluate(
    car: &GroundEffectCar,
    trim: &Trim,
    plant: &StateSpace,
    reg: &Regulator,
    road: &RoadModel,
    label: &str,
) -> Result<Evaluation, AeroStudyError> {
    let (az, g, wn, r_map, ff) = closed_loop_with_road(plant, reg, road)?;
    let n = plant.n();
    let p = &car.car;
    let l = p.wheelbase();
    let (x3, x7) = (plant.state_index("x3")?, plant.state_index("x7")?);
    let mut mean = Mat::zeros(1, az.nrows());
    mean[(0, x3)] = 1.0;
    mean[(0, x7)] = -p.d();
    let mut local = mean.clone();
    let gw = Mat::from_row_slice(1, 2, &[p.p_r / l, p.p_f / l]) * &r_map;
    for j in 0..gw.ncols() {
        local[(0, n + j)] -= gw[(0, j)];
    }
    // The excited and seen part only (undamped tyre modes the output does not see do not make
    // it unbounded): rideheight_control::stochastic::output_covariance.
    let rms = |c: &Mat| -> Result<(Option<f64>, &'static str), AeroStudyError> {
        let s = output_covariance(&az, &g, &wn, c)?;
        let status = match &s {
            Stationary::Bounded(_) => "bounded",
            Stationary::Unbounded(_) => "unbounded",
            Stationary::Unstable(_) => "unstable",
        };
        Ok((s.bounded().map(|m| m[(0, 0)].max(0.0).sqrt()), status))
    };
    let (local_rms, status) = rms(&local)?;
    Ok(Evaluation {
        label: label.into(),
        f2_norm: ff.norm(),
        rms_ride_height_mean_plane: rms(&mean)?.0,
        rms_ride_height_local_track: local_rms,
        floor_contact_probability: local_rms.map(|s| gaussian_tail(trim.ride_height_cp, s)),
        status,
    })
}

/// The comparison of the module docs at `trim` on `road`, with Bryson's weights `bryson`
/// (c.p. ride height, pitch, force).
pub fn compare(
    car: &GroundEffectCar,
    trim: &Trim,
    road: &RoadModel,
    bryson: [f64; 3],
) -> Result<Comparison, AeroStudyError> {
    let mean = linearise_with(car, trim, true, RideHeightReference::MeanPlane).sys;
    let local = linearise_with(car, trim, true, RideHeightReference::LocalTrack).sys;
    let w = Weights::bryson(&[bryson[0], bryson[1]], &[bryson[2], bryson[2]])?;
    let d_mean = design_for_road(&mean, road, &w)?;
    let d_local = design_for_road(&local, road, &w)?;
    let pass = passive(&local);
    Ok(Comparison {
        speed: trim.speed,
        ride_height_cp: trim.ride_height_cp,
        road: road.tracks(),
        evaluations: vec![
            evaluate(
                car,
                trim,
                &mean,
                &d_mean,
                road,
                "mean-plane design on the mean-plane model (the paper's view)",
            )?,
            evaluate(
                car,
                trim,
                &local,
                &d_mean,
                road,
                "mean-plane design on the local-track car",
            )?,
            evaluate(
                car,
                trim,
                &local,
                &d_local,
                road,
                "local-track design on the local-track car",
            )?,
            evaluate(car, trim, &local, &pass, road, "passive car on the local track")?,
        ],
    })
}
