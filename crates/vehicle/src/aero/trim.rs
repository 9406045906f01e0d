//! The static equilibrium (trim) of the ground-effect car at a speed: the state with every
//! velocity zero where springs, bump stops, tyres, floor contact and downforce balance,
//!
//! ```text
//! r(q) = [m_f·ẍ_1, m_2·z̈, m_r·ẍ_5, I·θ̈](q, ẋ = 0) = 0,   q = (x1, z, x5, θ)
//! ```
//!
//! with the equations of [`super::dynamics`] (the lagged downforce at its quasi-steady value,
//! the actuators at their commanded, clipped force).
//!
//! # Method
//!
//! Newton's method with a central-difference Jacobian (step 1e-7 m or rad) and a backtracking
//! line search on `‖r‖∞` (halving the step until the residual falls; J. E. Dennis and
//! R. B. Schnabel, *Numerical Methods for Unconstrained Optimization and Nonlinear
//! Equations*, 1983, §6.3), from a starting point the caller gives (continuation in speed:
//! the trim at the previous speed). Converged when the full Newton step is below 1e-12 m
//! (rad) and `‖r‖∞` below 1e-6 N per newton of downforce plus 1e-6 N; otherwise, after 60
//! iterations, or when the line search cannot lower the residual (a fold: no equilibrium
//! near the start), an [`AeroError::Trim`] that names the speed and the last residual.
//!
//! # Flow state
//!
//! On a floor with stall the trim is sought on the attached branch first; if it lies below
//! the stall height it is sought again on the stalled branch, and if that one lies above the
//! reattachment height no steady flow exists (the car must oscillate between the branches),
//! which the result says ([`Trim::flow_consistent`]).

use super::car::GroundEffectCar;
use super::dynamics::Dynamics;
use super::map::FlowState;
use super::{AeroError, map::AeroMap};
use rideheight_equations::nalgebra::{Const, DimMin, SMatrix, SVector};
use serde::Serialize;

/// A trim (module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trim {
    /// Speed (m/s).
    pub speed: f64,
    /// The state at equilibrium, in the layout of [`Dynamics`] at this speed.
    pub x: Vec<f64>,
    /// Ride heights `[front, rear]` at the axles (m).
    pub ride_height: [f64; 2],
    /// Ride height at the c.p. (m).
    pub ride_height_cp: f64,
    /// Downforce `[front, rear]` (N).
    pub downforce: [f64; 2],
    /// The actuator forces held (N).
    pub actuator_force: [f64; 2],
    /// The flow state of the equilibrium.
    pub flow: FlowState,
    /// Whether the flow state is consistent with the hysteresis rule at this trim (false:
    /// attached flow would stall here and stalled flow would reattach: no steady flow).
    pub flow_consistent: bool,
    /// Whether the floor touches the track (a ride height below zero: on the skid block).
    pub floor_contact: bool,
    /// Whether the ride heights lie outside a tabulated map's grid.
    pub outside_map: bool,
    /// Newton iterations.
    pub iterations: usize,
    /// Final residual `‖r‖∞` (N).
    pub residual: f64,
}

const POS: [usize; 4] = [0, 2, 4, 6];

fn residual(dyn_: &Dynamics, q: &[f64; 4], u: [f64; 2], flow: FlowState) -> ([f64; 4], Vec<f64>) {
    let x = state(dyn_, q, u, flow);
    let mut dx = vec![0.0; x.len()];
    dyn_.rhs(&x, u, [0.0; 2], [0.0; 2], flow, &mut dx);
    let p = &dyn_.car.car;
    ([dx[1] * p.m_f, dx[3] * p.m_2, dx[5] * p.m_r, dx[7] * p.inertia], x)
}

/// The full state at positions `q`, zero velocities, downforce and actuators at rest values.
fn state(dyn_: &Dynamics, q: &[f64; 4], u: [f64; 2], flow: FlowState) -> Vec<f64> {
    let mut x = vec![0.0; dyn_.layout.n];
    for (k, &i) in POS.iter().enumerate() {
        x[i] = q[k];
    }
    if let Some(k) = dyn_.layout.aero {
        let d = dyn_
            .map()
            .sample(dyn_.ride_heights(&x), dyn_.speed, dyn_.car.air_density, flow)
            .force;
        x[k] = d[0];
        x[k + 1] = d[1];
    }
    if let Some(k) = dyn_.layout.actuator {
        let c = dyn_.clip(u);
        x[k] = c[0];
        x[k + 1] = c[1];
    }
    x
}

fn norm<const N: usize>(r: &[f64; N]) -> f64 {
    r.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}

/// Newton on one flow branch from `q0`.
fn newton(dyn_: &Dynamics, q0: [f64; 4], u: [f64; 2], flow: FlowState) -> Result<([f64; 4], usize, f64), AeroError> {
    damped_newton(dyn_.speed, q0, |q| {
        let (r, x) = residual(dyn_, q, u, flow);
        let d = dyn_.downforce(&x, flow);
        (r, 1e-6 * (1.0 + d[0].abs() + d[1].abs()))
    })
}

/// The damped Newton iteration of the module docs on `N` positions: `f(q)` gives the residual
/// `r(q)` (N, N·m) and its tolerance (1e-6 N per newton of downforce plus 1e-6 N). Shared by
/// the half-car ([`trim`]) and the full car ([`super::fullcar_trim`]).
pub(crate) fn damped_newton<const N: usize>(
    v: f64,
    q0: [f64; N],
    f: impl Fn(&[f64; N]) -> ([f64; N], f64),
) -> Result<([f64; N], usize, f64), AeroError>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    let fail = |reason: String| AeroError::Trim { speed: v, reason };
    let mut q = q0;
    let (mut r, _) = f(&q);
    for it in 1..=60 {
        let mut jac = SMatrix::<f64, N, N>::zeros();
        for j in 0..N {
            let h = 1e-7;
            let (mut a, mut b) = (q, q);
            a[j] += h;
            b[j] -= h;
            let (ra, _) = f(&a);
            let (rb, _) = f(&b);
            for i in 0..N {
                jac[(i, j)] = (ra[i] - rb[i]) / (2.0 * h);
            }
        }
        let rv = SVector::<f64, N>::from_row_slice(&r);
        let step = jac
            .lu()
            .solve(&(-rv))
            .filter(|s| s.iter().all(|x| x.is_finite()))
            .ok_or_else(|| {
                fail(format!(
                    "singular static stiffness after {it} Newton iterations (a fold: the equilibrium is lost)"
                ))
            })?;
        let r0 = norm(&r);
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            let qn: [f64; N] = std::array::from_fn(|k| q[k] + t * step[k]);
            let (rn, _) = f(&qn);
            if norm(&rn) < r0 || r0 == 0.0 {
                q = qn;
                r = rn;
                accepted = true;
                break;
            }
            t *= 0.5;
        }
        let full = step.amax();
        let (_, tol) = f(&q);
        if norm(&r) <= tol && (t == 1.0 && full <= 1e-12 || norm(&r) <= 1e-3 * tol) {
            return Ok((q, it, norm(&r)));
        }
        if !accepted {
            if norm(&r) <= tol {
                return Ok((q, it, norm(&r)));
            }
            return Err(fail(format!(
                "the Newton iteration stalled at residual {:.3e} N after {it} iterations (no equilibrium near the start: a fold, the car is sucked down)",
                norm(&r)
            )));
        }
    }
    Err(fail(format!(
        "no convergence in 60 Newton iterations (residual {:.3e} N)",
        norm(&r)
    )))
}

/// The trim at speed `v` with actuator commands `u` (N; zero for the passive car) from the
/// positions `start` (`x1, z, x5, θ`; e.g. the trim at a nearby speed) — module docs.
pub fn trim(car: &GroundEffectCar, v: f64, u: [f64; 2], start: [f64; 4]) -> Result<Trim, AeroError> {
    if !(v >= 0.0 && v.is_finite()) {
        return Err(AeroError::Trim {
            speed: v,
            reason: "the speed must be finite and zero or more".into(),
        });
    }
    let dyn_ = Dynamics::new(car, v.max(1e-9));
    let mut flow = FlowState::Attached;
    let (mut q, mut it, mut res) = newton(&dyn_, start, u, flow)?;
    let mut consistent = true;
    if car.map.has_stall() {
        let x = state(&dyn_, &q, u, flow);
        let h = dyn_.ride_heights(&x);
        if car.map.next_flow(FlowState::Attached, h) == FlowState::Stalled {
            flow = FlowState::Stalled;
            let s = newton(&dyn_, q, u, flow)?;
            (q, it, res) = (s.0, it + s.1, s.2);
            let x = state(&dyn_, &q, u, flow);
            consistent = car.map.next_flow(FlowState::Stalled, dyn_.ride_heights(&x)) == FlowState::Stalled;
        }
    }
    let x = state(&dyn_, &q, u, flow);
    let h = dyn_.ride_heights(&x);
    let s = car.map.sample(h, dyn_.speed, car.air_density, flow);
    let t = Trim {
        speed: v,
        ride_height: h,
        ride_height_cp: car.h_cp(h),
        downforce: s.force,
        actuator_force: dyn_.actuator_forces(&x, u),
        flow,
        flow_consistent: consistent,
        floor_contact: h[0] < 0.0 || h[1] < 0.0,
        outside_map: s.outside,
        iterations: it,
        residual: res,
        x,
    };
    if t.outside_map
        && let Some(e) = outside_grid(&car.map, v, h)
    {
        return Err(e);
    }
    Ok(t)
}

/// The error of a trim at ride heights `h` beyond a tabulated map's grid (None for the other
/// maps, which are defined everywhere).
pub(crate) fn outside_grid(map: &AeroMap, v: f64, h: [f64; 2]) -> Option<AeroError> {
    let AeroMap::Grid(_) = map else { return None };
    let (a, b) = map.grid_range()?;
    Some(AeroError::Trim {
        speed: v,
        reason: format!(
            "the trim ride heights h_f = {:.2} mm, h_r = {:.2} mm lie outside the map's grid ({:.1}…{:.1} mm front, {:.1}…{:.1} mm rear); extend the map",
            h[0] * 1e3,
            h[1] * 1e3,
            a[0] * 1e3,
            a[1] * 1e3,
            b[0] * 1e3,
            b[1] * 1e3
        ),
    })
}

/// The positions `x1, z, x5, θ` of a trim, to start the next one from.
pub fn positions(t: &Trim) -> [f64; 4] {
    POS.map(|i| t.x[i])
}

/// The trim of the active car holding the ride heights `set_point` `[h_f, h_r]` (m) at the
/// axles: the chassis positions follow from the set point (`z`, `θ` from
/// `h − h_0 = (z + l_f·θ, z − l_r·θ)`), and Newton's method (as [`trim`]) finds the unsprung
/// positions and the actuator forces `F_f, F_r` that balance the map's downforce there: the
/// static feedforward at this speed. A force beyond the car's limit is an error naming the
/// speed and the force (the set point cannot be held).
pub fn trim_held(car: &GroundEffectCar, v: f64, set_point: [f64; 2], start: [f64; 4]) -> Result<Trim, AeroError> {
    let p = &car.car;
    let dh = [
        set_point[0] - car.static_ride_height[0],
        set_point[1] - car.static_ride_height[1],
    ];
    let l = p.l_f + p.l_r;
    let theta = (dh[0] - dh[1]) / l;
    let z = dh[0] - p.l_f * theta;
    // Unknowns y = (x1, x5, F_f, F_r); `start` gives x1, x5 (positions 0, 2) and the forces (1, 3).
    let dyn_ = Dynamics::new(car, v.max(1e-9));
    let uncapped = GroundEffectCar {
        car: crate::HalfCarParams {
            force_limit: [None; 2],
            ..p.clone()
        },
        ..car.clone()
    };
    let dyn_free = Dynamics::new(&uncapped, v.max(1e-9));
    let to_q = |y: &[f64; 4]| [y[0], z, y[1], theta];
    let res = |y: &[f64; 4]| residual(&dyn_free, &to_q(y), [y[2], y[3]], FlowState::Attached).0;
    let mut y = [start[0], start[2], start[1], start[3]];
    let mut r = res(&y);
    let scale = 1.0 + p.k_f.max(p.k_r) * 1e-2;
    for it in 1..=60 {
        let mut jac = rideheight_equations::nalgebra::Matrix4::<f64>::zeros();
        for j in 0..4 {
            let h = if j < 2 { 1e-7 } else { 1e-3 };
            let (mut a, mut b) = (y, y);
            a[j] += h;
            b[j] -= h;
            let (ra, rb) = (res(&a), res(&b));
            for i in 0..4 {
                jac[(i, j)] = (ra[i] - rb[i]) / (2.0 * h);
            }
        }
        let step = jac
            .lu()
            .solve(&(-rideheight_equations::nalgebra::Vector4::from_row_slice(&r)))
            .ok_or_else(|| AeroError::Trim {
                speed: v,
                reason: "singular Jacobian while holding the set point".into(),
            })?;
        for k in 0..4 {
            y[k] += step[k];
        }
        r = res(&y);
        if norm(&r) <= 1e-6 * scale && step.iter().take(2).all(|s| s.abs() <= 1e-12) {
            let u = [y[2], y[3]];
            for (i, name) in ["front", "rear"].iter().enumerate() {
                if let Some(lim) = p.force_limit[i]
                    && u[i].abs() > lim
                {
                    return Err(AeroError::Trim {
                        speed: v,
                        reason: format!(
                            "holding the ride heights {:.2} mm, {:.2} mm needs {:.0} N at the {name} actuator, beyond its {:.0} N limit",
                            set_point[0] * 1e3,
                            set_point[1] * 1e3,
                            u[i],
                            lim
                        ),
                    });
                }
            }
            let x = state(&dyn_, &to_q(&y), u, FlowState::Attached);
            let h = dyn_.ride_heights(&x);
            let s = car.map.sample(h, dyn_.speed, car.air_density, FlowState::Attached);
            let stalled = car.map.next_flow(FlowState::Attached, h) == FlowState::Stalled;
            return Ok(Trim {
                speed: v,
                ride_height: h,
                ride_height_cp: car.h_cp(h),
                downforce: s.force,
                actuator_force: u,
                flow: FlowState::Attached,
                flow_consistent: !stalled,
                floor_contact: h[0] < 0.0 || h[1] < 0.0,
                outside_map: s.outside,
                iterations: it,
                residual: norm(&r),
                x,
            });
        }
    }
    Err(AeroError::Trim {
        speed: v,
        reason: format!(
            "holding the set point: no convergence in 60 Newton iterations (residual {:.3e} N)",
            norm(&r)
        ),
    })
}

/// The start of [`trim_held`] from a held trim: `x1, F_f, x5, F_r`.
pub fn held_start(t: &Trim) -> [f64; 4] {
    [t.x[0], t.actuator_force[0], t.x[4], t.actuator_force[1]]
}
