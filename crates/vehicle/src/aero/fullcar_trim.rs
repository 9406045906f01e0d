//! The static equilibrium (trim) of the full ground-effect car at a speed: the state with
//! every velocity zero where springs, bars, bump stops, tyres, floor contact and downforce
//! balance in heave, pitch and roll,
//!
//! ```text
//! r(q) = [m_u,i·z̈_u,i (4 corners), m_s·z̈, I_θ·θ̈, I_φ·φ̈](q, ẋ = 0) = 0,
//! q = (zu_fl, zu_fr, zu_rl, zu_rr, heave, pitch, roll)
//! ```
//!
//! with the equations of [`super::fullcar_dynamics`] (the lagged downforce at its
//! quasi-steady value, the actuators at their commanded, clipped force).
//!
//! # Method
//!
//! The half-car's ([`super::trim`]): Newton's method with a central-difference Jacobian (step
//! 1e-7 m or rad) and a backtracking line search on `‖r‖∞`, from a starting point the caller
//! gives (the trim at a nearby speed), converged when the full step is below 1e-12 and `‖r‖∞`
//! below 1e-6 N per newton of downforce plus 1e-6 N; the same iteration
//! ([`super::trim`]'s `damped_newton`) on seven positions. The flow state: the attached branch
//! first, the stalled one if the attached trim lies below the stall height, and whether the
//! result is consistent with the hysteresis rule, as the half-car's.

use super::AeroError;
use super::fullcar::FullGroundEffectCar;
use super::fullcar_dynamics::{FullDynamics, HEAVE, PITCH, ROLL};
use super::map::FlowState;
use super::trim::{damped_newton, outside_grid};
use serde::Serialize;

/// A trim of the full car (module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FullTrim {
    /// Speed (m/s).
    pub speed: f64,
    /// The state at equilibrium, in the layout of [`FullDynamics`] at this speed.
    pub x: Vec<f64>,
    /// Ride heights `[front, rear]` at the axles (m): the mean of each axle's corners.
    pub ride_height: [f64; 2],
    /// Ride heights at the corners `[fl, fr, rl, rr]` (m).
    pub ride_height_corner: [f64; 4],
    /// Ride height at the c.p. (m).
    pub ride_height_cp: f64,
    /// Roll angle (rad, left side up positive).
    pub roll: f64,
    /// Downforce `[front, rear]` per axle (N), half at each corner.
    pub downforce: [f64; 2],
    /// The actuator forces held per corner (N).
    pub actuator_force: [f64; 4],
    /// The flow state of the equilibrium.
    pub flow: FlowState,
    /// Whether the flow state is consistent with the hysteresis rule at this trim.
    pub flow_consistent: bool,
    /// Whether the floor touches the track at a corner.
    pub floor_contact: bool,
    /// Whether the axle ride heights lie outside a tabulated map's grid.
    pub outside_map: bool,
    /// Newton iterations.
    pub iterations: usize,
    /// Final residual `‖r‖∞` (N).
    pub residual: f64,
}

/// The positions in the state vector: the four unsprung masses, heave, pitch, roll.
pub const POS: [usize; 7] = [0, 2, 4, 6, HEAVE, PITCH, ROLL];

/// The full state at positions `q`, zero velocities, downforce and actuators at rest values.
fn state(d: &FullDynamics, q: &[f64; 7], u: [f64; 4], flow: FlowState) -> Vec<f64> {
    let mut x = vec![0.0; d.layout.n];
    for (k, &i) in POS.iter().enumerate() {
        x[i] = q[k];
    }
    if let Some(k) = d.layout.aero {
        let f = d
            .map()
            .sample(d.ride_heights(&x), d.speed, d.car.air_density, flow)
            .force;
        x[k] = f[0];
        x[k + 1] = f[1];
    }
    if let Some(k) = d.layout.actuator {
        let c = d.clip(u);
        x[k..k + 4].copy_from_slice(&c);
    }
    x
}

fn residual(d: &FullDynamics, q: &[f64; 7], u: [f64; 4], flow: FlowState) -> ([f64; 7], f64) {
    let x = state(d, q, u, flow);
    let mut dx = vec![0.0; x.len()];
    d.rhs(&x, u, [0.0; 4], [0.0; 4], flow, &mut dx);
    let p = &d.car.car;
    let f = d.downforce(&x, flow);
    (
        [
            dx[1] * p.m_u[0],
            dx[3] * p.m_u[1],
            dx[5] * p.m_u[2],
            dx[7] * p.m_u[3],
            dx[HEAVE + 1] * p.m_s,
            dx[PITCH + 1] * p.i_pitch,
            dx[ROLL + 1] * p.i_roll,
        ],
        1e-6 * (1.0 + f[0].abs() + f[1].abs()),
    )
}

/// The trim at speed `v` with actuator commands `u` per corner (N; zero for the passive car)
/// from the positions `start` ([`POS`]; e.g. the trim at a nearby speed) — module docs.
pub fn trim(car: &FullGroundEffectCar, v: f64, u: [f64; 4], start: [f64; 7]) -> Result<FullTrim, AeroError> {
    if !(v >= 0.0 && v.is_finite()) {
        return Err(AeroError::Trim {
            speed: v,
            reason: "the speed must be finite and zero or more".into(),
        });
    }
    let d = FullDynamics::new(car, v.max(1e-9));
    let solve = |q0: [f64; 7], flow: FlowState| damped_newton(d.speed, q0, |q| residual(&d, q, u, flow));
    let mut flow = FlowState::Attached;
    let (mut q, mut it, mut res) = solve(start, flow)?;
    let mut consistent = true;
    if car.map.has_stall() {
        let h = d.ride_heights(&state(&d, &q, u, flow));
        if car.map.next_flow(FlowState::Attached, h) == FlowState::Stalled {
            flow = FlowState::Stalled;
            let s = solve(q, flow)?;
            (q, it, res) = (s.0, it + s.1, s.2);
            let h = d.ride_heights(&state(&d, &q, u, flow));
            consistent = car.map.next_flow(FlowState::Stalled, h) == FlowState::Stalled;
        }
    }
    let x = state(&d, &q, u, flow);
    let h = d.ride_heights(&x);
    let hc = d.corner_ride_heights(&x);
    let s = car.map.sample(h, d.speed, car.air_density, flow);
    if s.outside
        && let Some(e) = outside_grid(&car.map, v, h)
    {
        return Err(e);
    }
    Ok(FullTrim {
        speed: v,
        ride_height: h,
        ride_height_corner: hc,
        ride_height_cp: car.h_cp(h),
        roll: x[ROLL],
        downforce: s.force,
        actuator_force: d.actuator_forces(&x, u),
        flow,
        flow_consistent: consistent,
        floor_contact: hc.iter().any(|&v| v < 0.0),
        outside_map: s.outside,
        iterations: it,
        residual: res,
        x,
    })
}

/// The positions ([`POS`]) of a trim, to start the next one from.
pub fn positions(t: &FullTrim) -> [f64; 7] {
    POS.map(|i| t.x[i])
}
