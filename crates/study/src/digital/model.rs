//! The truth model and the design model kept from it, and the helpers every stage uses.

use rideheight_control::{Mat, Signal, SignalKind, UnknownSignal, Weights, signal_index};
use rideheight_vehicle::halfcar::PITCH_STATE;
use rideheight_vehicle::road::RoadModel;
use rideheight_vehicle::{HalfCarParams, model};
use serde::Serialize;

/// The disturbances of the truth model and of the estimator's model.
#[derive(Clone, Debug, Serialize)]
pub struct Disturbances {
    /// White force disturbance at each axle (N²·s): unmodelled loads, aero buffeting. Default
    /// 100 N²·s (a force with 10 N RMS in each 1 Hz band).
    pub force_intensity: f64,
    /// The road under the wheels (default: the paper's filter at 1 cm RMS).
    pub road: RoadModel,
}

impl Disturbances {
    /// The documented defaults for a car.
    pub fn default_for(p: &HalfCarParams) -> Self {
        Self {
            force_intensity: 100.0,
            road: RoadModel::paper(p.road_pole, 0.01),
        }
    }
}

/// The truth model and the design model kept from it (module docs).
#[derive(Clone, Debug)]
pub struct DigitalPlant {
    /// Truth: state matrix (car states, then road states).
    pub full_a: Mat,
    /// Truth: input matrix.
    pub full_b: Mat,
    /// Truth: white-noise intensity on the states, `G·W·Gᵀ`.
    pub full_gwg: Mat,
    /// Truth: CPDP and pitch rows.
    pub full_cost: Mat,
    /// Truth: state names.
    pub full_states: Vec<Signal>,
    /// Indices of the design model's states in the truth.
    pub keep: Vec<usize>,
    /// Design model `A`.
    pub a: Mat,
    /// Design model `B`.
    pub b: Mat,
    /// Design model CPDP and pitch rows.
    pub cost: Mat,
    /// Design model noise intensity.
    pub gwg: Mat,
    /// Design model state names.
    pub states: Vec<Signal>,
}

/// The truth model of `p` with `dist` (module docs).
pub(super) fn truth(p: &HalfCarParams, dist: &Disturbances) -> (Mat, Mat, Mat, Mat, Vec<Signal>, usize) {
    let sys = model(p);
    let (n, m) = (sys.n(), sys.m());
    let rd = dist.road.dynamics();
    let nr = rd.a.nrows();
    let nf = n + nr;
    let mut a = Mat::zeros(nf, nf);
    a.view_mut((0, 0), (n, n)).copy_from(&sys.a);
    // Road heights w = R·x_r, ẇ = R·(A_r·x_r + G·r): the rate input adds E_rate·R·A_r.
    a.view_mut((0, n), (n, nr))
        .copy_from(&(&sys.e * &rd.r + &sys.e_rate * &rd.r * &rd.a));
    a.view_mut((n, n), (nr, nr)).copy_from(&rd.a);
    let mut b = Mat::zeros(nf, m);
    b.view_mut((0, 0), (n, m)).copy_from(&sys.b);
    let mut g_road = Mat::zeros(nf, rd.g.ncols());
    g_road
        .view_mut((0, 0), (n, rd.g.ncols()))
        .copy_from(&(&sys.e_rate * &rd.r * &rd.g));
    g_road.view_mut((n, 0), (nr, rd.g.ncols())).copy_from(&rd.g);
    // The force disturbances act where the actuator forces act (on the chassis and the
    // wheels), also when the actuators have a lag.
    let ideal = model(&HalfCarParams {
        actuator_bandwidth: None,
        ..p.clone()
    });
    let mut b_force = Mat::zeros(nf, m);
    b_force.view_mut((0, 0), (8, m)).copy_from(&ideal.b);
    let gwg = &b_force * b_force.transpose() * dist.force_intensity + &g_road * &rd.w * g_road.transpose();
    let mut cost = Mat::zeros(sys.c.nrows(), nf);
    cost.view_mut((0, 0), (sys.c.nrows(), n)).copy_from(&sys.c);
    let mut states = sys.states.clone();
    for i in 0..nr {
        states.push(Signal::new(&format!("x{}", n + i + 1), "m", "road filter state"));
    }
    (a, b, gwg, cost, states, n)
}

/// The truth and design models for the cost and the sensor rows `extra` (rows over the car's
/// states, `model(p)`; may have no rows).
pub fn digital_plant(p: &HalfCarParams, extra: &Mat, dist: &Disturbances) -> DigitalPlant {
    let (full_a, full_b, full_gwg, full_cost, full_states, n) = truth(p, dist);
    let nf = full_a.nrows();
    let mut need = vec![false; nf];
    for r in [&full_cost] {
        for j in 0..r.ncols() {
            if (0..r.nrows()).any(|i| r[(i, j)] != 0.0) {
                need[j] = true;
            }
        }
    }
    for j in 0..extra.ncols().min(n) {
        if (0..extra.nrows()).any(|i| extra[(i, j)] != 0.0) {
            need[j] = true;
        }
    }
    let keep = closure(&full_a, need);
    let k = keep.len();
    let a = Mat::from_fn(k, k, |i, j| full_a[(keep[i], keep[j])]);
    let b = Mat::from_fn(k, full_b.ncols(), |i, j| full_b[(keep[i], j)]);
    let cost = Mat::from_fn(full_cost.nrows(), k, |i, j| full_cost[(i, keep[j])]);
    let gwg = Mat::from_fn(k, k, |i, j| full_gwg[(keep[i], keep[j])]);
    let states = keep.iter().map(|&i| full_states[i].clone()).collect();
    DigitalPlant {
        full_a,
        full_b,
        full_gwg,
        full_cost,
        full_states,
        keep,
        a,
        b,
        cost,
        gwg,
        states,
    }
}

/// The states marked in `need` and every state they depend on through `a` (the structural
/// closure: `j` is needed when a needed state's derivative has `a_ij ≠ 0`), in order.
pub fn closure(a: &Mat, mut need: Vec<bool>) -> Vec<usize> {
    let n = a.nrows();
    loop {
        let mut changed = false;
        for i in 0..n {
            if need[i] {
                for j in 0..n {
                    if !need[j] && a[(i, j)] != 0.0 {
                        need[j] = true;
                        changed = true;
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
    (0..n).filter(|&i| need[i]).collect()
}

pub(super) fn weights_matrices(plant: &DigitalPlant, w: &Weights) -> (Mat, Mat) {
    let qy = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_vec(w.q.clone()));
    let q = plant.cost.transpose() * qy * &plant.cost;
    let r = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_vec(w.r.clone()));
    (q, r)
}

/// The index of the pitch-angle state in the truth model.
pub(super) fn pitch_index(plant: &DigitalPlant) -> Result<usize, UnknownSignal> {
    signal_index(&plant.full_states, SignalKind::State, PITCH_STATE)
}

/// The design model's initial state: pitch `theta0`, the rest at rest.
pub(super) fn initial_pitch(plant: &DigitalPlant, theta0: f64) -> Result<Vec<f64>, UnknownSignal> {
    let pitch = pitch_index(plant)?;
    Ok(plant
        .keep
        .iter()
        .map(|&i| if i == pitch { theta0 } else { 0.0 })
        .collect())
}

/// The design model's states followed by the two held inputs of `z = [x; u_{k−1}]`.
pub fn z_states(plant: &DigitalPlant) -> Vec<Signal> {
    let mut s = plant.states.clone();
    s.push(Signal::new("u_prev_f", "N", "front force held from the last sample"));
    s.push(Signal::new("u_prev_r", "N", "rear force held from the last sample"));
    s
}

/// The fastest open-loop mode a design of `p` with weights `w` must control: the largest `|λ|`
/// (rad/s) among the eigenvalues of the car's continuous model that the continuous LQR with
/// these weights acts on (the modes it leaves alone, such as the paper's undamped tyre modes
/// that the cost cannot see, are not counted), with the eigenvalue. The sampling rule
/// `h·|λ| < π` (its Nyquist rate) is judged on it.
pub fn fastest_controlled_mode(p: &HalfCarParams, w: &Weights) -> Result<(f64, (f64, f64)), crate::StudyError> {
    let sys = model(p);
    let reg = rideheight_control::design_lqr_feedforward(&sys, &rideheight_vehicle::road_filter(p), w)?;
    let eig = rideheight_equations::eig::eigenvalues(&sys.a).map_err(rideheight_control::ControlError::from)?;
    let left = reg.unmoved_modes();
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
