//! The full car sampled: the delay study ([`crate::digital::delay_study_of`]) on the full
//! car's design problem, the delay-aware regulator at one `(h, τ)`, the sampling rule's
//! fastest controlled mode, and the export of the full car's sampled LQG
//! ([`crate::fullcar::lqg`]) for the embedded controller.
//!
//! The design problem is the continuous one of [`crate::fullcar::design`]: `x' = A·x + B·u`
//! with the state weight `Cᵀ·Q·C` of the output weights and `R` per corner, on the states the
//! cost sees and those they depend on (as the half-car's design model,
//! [`crate::digital::digital_plant`]: on the paper's car the wheels, on ideal force actuators
//! and undamped tyres, never reach the chassis and are left out, so that their undamped hop
//! does not sit on the unit circle of every sampled loop); the cost's response starts from
//! one state displaced by name (the half-car's initial pitch is `pitch = θ0`).

use crate::StudyError;
use crate::digital::{DelayProblem, DelayStudy, delay_study_of};
use crate::export::Export;
use crate::fullcar::{FullCarDesign, FullCarLqg, LQG_SENSORS};
use rideheight_control::delay::{DigitalRegulator, delay_aware_lqr};
use rideheight_control::{Mat, Signal, StateSpace};
use rideheight_equations::nalgebra::DVector;

/// The states the cost `q` (on the states of `a`) sees and every state they depend on through
/// `a` (the structural closure), in order.
pub fn cost_states(a: &Mat, q: &Mat) -> Vec<usize> {
    let n = a.nrows();
    crate::digital::closure(a, (0..n).map(|j| (0..n).any(|i| q[(i, j)] != 0.0)).collect())
}

/// The design problem of `d` with the cost's response from `state = value` (module docs),
/// and the indices of the car's states it keeps.
pub fn delay_problem(d: &FullCarDesign, state: &str, value: f64) -> Result<(DelayProblem, Vec<usize>), StudyError> {
    let sys = &d.sys;
    let i = sys.state_index(state)?;
    let qy = Mat::from_diagonal(&DVector::from_vec(d.weights.q.clone()));
    let q = sys.c.transpose() * qy * &sys.c;
    let keep = cost_states(&sys.a, &q);
    if !keep.contains(&i) {
        return Err(StudyError::Vehicle(rideheight_vehicle::VehicleError::BadValue {
            key: "initial state".into(),
            value: state.into(),
            allowed: "a state the weighted outputs see".into(),
        }));
    }
    let k = keep.len();
    let x0 = keep.iter().map(|&j| if j == i { value } else { 0.0 }).collect();
    Ok((
        DelayProblem {
            a: Mat::from_fn(k, k, |r, c| sys.a[(keep[r], keep[c])]),
            b: Mat::from_fn(k, sys.m(), |r, c| sys.b[(keep[r], c)]),
            q: Mat::from_fn(k, k, |r, c| q[(keep[r], keep[c])]),
            r: Mat::from_diagonal(&DVector::from_vec(d.weights.r.clone())),
            x0,
        },
        keep,
    ))
}

/// The delay study of the full car (as the half-car's: naive against delay-aware designs over
/// `hs` × `fracs`), the cost that of the response from `pitch = theta0`.
pub fn delay_study(d: &FullCarDesign, hs: &[f64], fracs: &[f64], theta0: f64) -> Result<DelayStudy, StudyError> {
    delay_study_of(&delay_problem(d, "pitch", theta0)?.0, hs, fracs, theta0)
}

/// The delay-aware regulator of the full car at one `(h, τ)` on its design problem, with the
/// names of the states of `z = [x; u_{k−1}]` (the kept states, then the held forces).
pub fn delay_design(d: &FullCarDesign, h: f64, tau: f64) -> Result<(DigitalRegulator, Vec<Signal>), StudyError> {
    let (pr, keep) = delay_problem(d, "pitch", 0.0)?;
    let reg = delay_aware_lqr(&pr.a, &pr.b, &pr.q, &pr.r, h, tau)?;
    let all = z_states(&d.sys);
    let n = d.sys.n();
    let names = keep
        .iter()
        .map(|&i| all[i].clone())
        .chain(all[n..].iter().cloned())
        .collect();
    Ok((reg, names))
}

/// The states of `z = [x; u_{k−1}]` of a sampled design on `sys`: its states, then each
/// actuator's force held from the last sample (`u_prev_fl`, …).
pub fn z_states(sys: &StateSpace) -> Vec<Signal> {
    let mut s = sys.states.clone();
    for u in &sys.inputs {
        let corner = u.name.strip_prefix("F_").unwrap_or(&u.name);
        s.push(Signal::new(
            &format!("u_prev_{corner}"),
            &u.unit,
            &format!("{} held from the last sample", u.description),
        ));
    }
    s
}

/// The fastest open-loop mode the design `d` must control: the largest `|λ|` (rad/s) among the
/// eigenvalues of the car's `A` that the regulator does not leave alone, with the eigenvalue
/// (the sampling rule `h·|λ| < π` is judged on it).
pub fn fastest_controlled_mode(d: &FullCarDesign) -> Result<(f64, (f64, f64)), StudyError> {
    let eig = rideheight_equations::eigenvalues(&d.sys.a).map_err(rideheight_control::ControlError::from)?;
    let left = d.regulator.unmoved_modes();
    let mut best = (0.0, (0.0, 0.0));
    for &(re, im) in &eig {
        let mag = re.hypot(im);
        let alone = left.iter().any(|m| (m.re - re).hypot(m.im - im) <= 1e-6 * mag.max(1.0));
        if !alone && mag > best.0 {
            best = (mag, (re, im));
        }
    }
    Ok(best)
}

/// The full car's LQG sensors ([`LQG_SENSORS`]) as signals with units.
pub fn lqg_sensor_signals() -> Vec<Signal> {
    LQG_SENSORS
        .iter()
        .map(|name| {
            let (unit, what) = if name.starts_with("laser") {
                (
                    "m",
                    "ride-height laser: the chassis above the mean track plane at the corner",
                )
            } else if name.starts_with("gyro") {
                ("rad/s", "rate gyro")
            } else {
                ("m", "actuator stroke")
            };
            Signal::new(name, unit, what)
        })
        .collect()
}

/// The export of the full car's sampled LQG `l` of the design `d`, with force limits `±limit`
/// per corner (N, in the order of the actuators).
pub fn export<'a>(l: &'a FullCarLqg, d: &FullCarDesign, limit: [f64; 4], description: String) -> Export<'a> {
    Export {
        design: &l.design,
        u_min: limit.iter().map(|f| -f).collect(),
        u_max: limit.to_vec(),
        h: l.h,
        delay: l.tau,
        states: z_states(&d.sys),
        sensors: lqg_sensor_signals(),
        actuators: d.sys.inputs.clone(),
        description,
    }
}

/// The aero-stiffness robustness of a full-car LQG: the nominal controller (regulator and
/// estimator, fixed) on the car with every aero spring scaled by `1 + pct/100`, sampled
/// exactly with its delay, for `points` values of `pct` evenly from `−percent` to `+percent`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct KaScan {
    /// `(pct, spectral radius of the closed loop)`.
    pub points: Vec<(f64, f64)>,
    /// The scanned range (± %).
    pub percent: f64,
    /// Whether every scanned loop is asymptotically stable.
    pub stable_over_range: bool,
}

/// [`KaScan`] of the LQG `l` of `car` (sensors [`LQG_SENSORS`], whose rows do not depend on
/// `k_a`: the controller's `C_z` is the perturbed car's too).
pub fn ka_scan(
    car: &rideheight_vehicle::fullcar::FullCarParams,
    l: &FullCarLqg,
    percent: f64,
    points: usize,
) -> Result<KaScan, StudyError> {
    use rayon::prelude::*;
    use rideheight_control::delay::DelayedPlant;
    use rideheight_control::margins::{DiscreteController, closed_loop};
    if !(percent > 0.0 && percent < 100.0) || points < 2 {
        return Err(StudyError::Vehicle(rideheight_vehicle::VehicleError::BadValue {
            key: "k_a scan".into(),
            value: format!("±{percent} % at {points} points"),
            allowed: "a range in (0, 100) % and at least 2 points".into(),
        }));
    }
    let g = &l.design;
    let ctrl = DiscreteController::lqg(&g.phi, &g.gamma, &g.c, &g.k, &g.l);
    let pts = (0..points)
        .into_par_iter()
        .map(|i| -> Result<(f64, f64), StudyError> {
            let pct = -percent + 2.0 * percent * i as f64 / (points - 1) as f64;
            let mut c2 = car.clone();
            let f = 1.0 + pct / 100.0;
            c2.k_a *= f;
            c2.k_a_axle = car.k_a_axle.map(|k| [k[0] * f, k[1] * f]);
            let sys = rideheight_vehicle::fullcar::model(&c2)?;
            let dp = DelayedPlant::new(&sys.a, &sys.b, l.h, l.tau)?;
            let acl = closed_loop(&dp.phi_z(), &dp.gamma_z(), &g.c, &ctrl);
            let r = rideheight_equations::spectral_radius(&acl).map_err(rideheight_control::ControlError::from)?;
            Ok((pct, r))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let stable_over_range = pts.iter().all(|p| p.1 < 1.0);
    Ok(KaScan {
        points: pts,
        percent,
        stable_over_range,
    })
}
