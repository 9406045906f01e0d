//! The trim over speed: the static equilibrium ([`rideheight_vehicle::aero::trim`]) at each
//! speed of a grid, by continuation from rest (each trim starts from the previous one; a
//! failed step is retried from up to 2⁸ smaller speed steps), with two speeds found on the
//! way by bisection to 1e-9 relative:
//!
//! - the **bottoming speed**, where the lowest ride height reaches the track: above it no
//!   equilibrium clears the ground (the car sits on its skid block);
//! - the **divergence speed**, where `det K_s` of the static stiffness
//!   ([`rideheight_vehicle::aero::linearise::static_stiffness`]) crosses zero: the aero
//!   stiffness overcomes the springs and the equilibrium loses static stability; beyond a
//!   fold the branch ends and the sweep says so.

use super::AeroStudyError;
use super::platform::{Platform, continuation, continue_on};
use rideheight_vehicle::aero::linearise::static_stiffness;
use rideheight_vehicle::aero::trim::{Trim, positions, trim};
use rideheight_vehicle::aero::{FlowState, GroundEffectCar};
use serde::Serialize;

/// One speed of the sweep.
#[derive(Clone, Debug, Serialize)]
pub struct TrimPoint {
    /// Speed (m/s).
    pub speed: f64,
    /// Front ride height at the axle (m).
    pub ride_height_front: f64,
    /// Rear ride height at the axle (m).
    pub ride_height_rear: f64,
    /// Ride height at the c.p. (m).
    pub ride_height_cp: f64,
    /// Front downforce (N).
    pub downforce_front: f64,
    /// Rear downforce (N).
    pub downforce_rear: f64,
    /// Flow state of the equilibrium.
    pub flow: FlowState,
    /// Whether a steady flow state exists here (false: attached flow would stall and stalled
    /// flow reattach).
    pub flow_consistent: bool,
    /// Whether the floor rests on the track.
    pub floor_contact: bool,
    /// `det K_s` of the static stiffness (N⁴·m⁻²·rad⁻², its sign is what matters).
    pub static_stiffness_det: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// The trim itself.
    #[serde(skip)]
    pub trim: Trim,
}

/// The sweep.
#[derive(Clone, Debug, Serialize)]
pub struct TrimSweep {
    /// The trims, in speed order, as far as the branch goes.
    pub points: Vec<TrimPoint>,
    /// Speed at which the lowest ride height reaches zero (m/s), if in range.
    pub bottoming_speed: Option<f64>,
    /// Speed at which the static stiffness's determinant crosses zero (m/s), if in range.
    pub divergence_speed: Option<f64>,
    /// Why the sweep stopped before the last speed, if it did.
    pub stopped: Option<String>,
}

fn point(car: &GroundEffectCar, t: Trim) -> TrimPoint {
    let det = static_stiffness(car, &t).determinant();
    TrimPoint {
        speed: t.speed,
        ride_height_front: t.ride_height[0],
        ride_height_rear: t.ride_height[1],
        ride_height_cp: t.ride_height_cp,
        downforce_front: t.downforce[0],
        downforce_rear: t.downforce[1],
        flow: t.flow,
        flow_consistent: t.flow_consistent,
        floor_contact: t.floor_contact,
        static_stiffness_det: det,
        iterations: t.iterations,
        trim: t,
    }
}

/// The trim at `v` continued from `from` (a trim at another speed), with up to 2⁸ sub-steps
/// ([`super::platform::continuation`]).
pub fn continue_to(car: &GroundEffectCar, from: &Trim, v: f64, u: [f64; 2]) -> Result<Trim, AeroStudyError> {
    continuation(from, v, |t| t.speed, |vk, c| trim(car, vk, u, positions(c)))
}

/// Bisection on `f(trim) ≤ 0` between two trims (f(a) > 0 ≥ f(b)) by continuation, to 1e-9
/// relative speed.
fn bisect<P: Platform>(car: &P, a: &P::Trim, b_speed: f64, f: impl Fn(&P::Trim) -> f64) -> Result<f64, AeroStudyError> {
    let (mut lo, mut hi) = (a.clone(), b_speed);
    while hi - P::speed(&lo) > 1e-9 * hi {
        let mid = 0.5 * (P::speed(&lo) + hi);
        match continue_on(car, &lo, mid) {
            Ok(t) if f(&t) > 0.0 => lo = t,
            _ => hi = mid,
        }
    }
    Ok(0.5 * (P::speed(&lo) + hi))
}

/// The passive trims of a sweep (module docs), for either car: the trims as far as the branch
/// goes, the bottoming and divergence speeds, and why the sweep stopped, if it did.
pub struct Branch<T> {
    /// The trims, in speed order.
    pub trims: Vec<T>,
    /// Speed at which the lowest ride height reaches zero (m/s), if in range.
    pub bottoming_speed: Option<f64>,
    /// Speed at which the static stiffness's determinant crosses zero (m/s), if in range.
    pub divergence_speed: Option<f64>,
    /// Why the sweep stopped before the last speed, if it did.
    pub stopped: Option<String>,
}

/// The trim of the passive car at each of `speeds` (increasing, > 0) by continuation from rest
/// (module docs), on either car; `min_h` is the lowest ride height of a trim (the axles' on
/// the half-car, the corners' on the full car).
pub fn branch<P: Platform>(
    car: &P,
    speeds: &[f64],
    min_h: impl Fn(&P::Trim) -> f64,
) -> Result<Branch<P::Trim>, AeroStudyError> {
    let rest = car.rest()?;
    let mut prev = rest;
    let mut trims = Vec::with_capacity(speeds.len());
    let mut bottoming = None;
    let mut divergence = None;
    let mut stopped = None;
    let det = |t: &P::Trim| car.static_det(t).unwrap_or(f64::NAN);
    let mut prev_det = det(&prev);
    for &v in speeds {
        let t = match continue_on(car, &prev, v) {
            Ok(t) => t,
            Err(e) => {
                if divergence.is_none() {
                    divergence = Some(bisect(car, &prev, v, det)?);
                }
                stopped = Some(format!("the trim branch ends near {:.3} m/s: {e}", P::speed(&prev)));
                break;
            }
        };
        if bottoming.is_none() && min_h(&prev) > 0.0 && min_h(&t) <= 0.0 {
            bottoming = Some(bisect(car, &prev, v, &min_h)?);
        }
        let d = car.static_det(&t)?;
        if divergence.is_none() && prev_det > 0.0 && d <= 0.0 {
            divergence = Some(bisect(car, &prev, v, det)?);
        }
        if !P::ride_height(&t)
            .iter()
            .chain(&P::downforce(&t))
            .all(|x| x.is_finite())
        {
            return Err(AeroStudyError::Unresolved(format!("the trim at {v} m/s is not finite")));
        }
        prev_det = d;
        prev = t.clone();
        trims.push(t);
    }
    Ok(Branch {
        trims,
        bottoming_speed: bottoming,
        divergence_speed: divergence,
        stopped,
    })
}

/// The trim of the passive car at each of `speeds` (increasing, > 0) by continuation from rest
/// (module docs).
pub fn trim_sweep(car: &GroundEffectCar, speeds: &[f64]) -> Result<TrimSweep, AeroStudyError> {
    let b = branch(car, speeds, |t: &Trim| t.ride_height[0].min(t.ride_height[1]))?;
    Ok(TrimSweep {
        points: b.trims.into_iter().map(|t| point(car, t)).collect(),
        bottoming_speed: b.bottoming_speed,
        divergence_speed: b.divergence_speed,
        stopped: b.stopped,
    })
}

/// The active car holding a ride-height set point over speed
/// ([`rideheight_vehicle::aero::trim::trim_held`]): the actuator forces at each speed (the
/// static feedforward from the map), and the lowest speed at which the force limits cannot
/// hold it any more (bisection to 1e-9 relative), if in range.
#[derive(Clone, Debug, Serialize)]
pub struct HeldSweep {
    /// The set point `[front, rear]` (m).
    pub set_point: [f64; 2],
    /// `(speed, actuator_force_front, actuator_force_rear, downforce_front, downforce_rear)`
    /// per speed held (m/s, N).
    pub points: Vec<HeldPoint>,
    /// Lowest speed at which the set point needs more than the force limit (m/s).
    pub hold_limit_speed: Option<f64>,
}

/// One speed of a [`HeldSweep`].
#[derive(Clone, Debug, Serialize)]
pub struct HeldPoint {
    /// Speed (m/s).
    pub speed: f64,
    /// Front actuator force (N; negative holds the chassis up).
    pub actuator_force_front: f64,
    /// Rear actuator force (N).
    pub actuator_force_rear: f64,
    /// Front downforce (N).
    pub downforce_front: f64,
    /// Rear downforce (N).
    pub downforce_rear: f64,
}

/// The sweep of [`HeldSweep`] over `speeds` (increasing).
pub fn held_sweep(car: &GroundEffectCar, speeds: &[f64], set_point: [f64; 2]) -> Result<HeldSweep, AeroStudyError> {
    use rideheight_vehicle::aero::trim::{held_start, trim_held};
    let mut start = [0.0; 4];
    let mut points = Vec::new();
    let mut limit = None;
    let mut last_ok: Option<f64> = None;
    for &v in speeds {
        match trim_held(car, v, set_point, start) {
            Ok(t) => {
                start = held_start(&t);
                last_ok = Some(v);
                points.push(HeldPoint {
                    speed: v,
                    actuator_force_front: t.actuator_force[0],
                    actuator_force_rear: t.actuator_force[1],
                    downforce_front: t.downforce[0],
                    downforce_rear: t.downforce[1],
                });
            }
            Err(e) => {
                let msg = e.to_string();
                if !msg.contains("beyond its") {
                    return Err(e.into());
                }
                let (mut lo, mut hi) = (last_ok.unwrap_or(0.0), v);
                let mut s = start;
                while hi - lo > 1e-9 * hi {
                    let mid = 0.5 * (lo + hi);
                    match trim_held(car, mid, set_point, s) {
                        Ok(t) => {
                            s = held_start(&t);
                            lo = mid;
                        }
                        Err(_) => hi = mid,
                    }
                }
                limit = Some(0.5 * (lo + hi));
                break;
            }
        }
    }
    Ok(HeldSweep {
        set_point,
        points,
        hold_limit_speed: limit,
    })
}
