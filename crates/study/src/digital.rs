//! Digital control of the car: the delay study (naive against delay-aware designs over the
//! sample period `h` and the computation delay `τ`), and the sampled LQG controller with a
//! sensor set — observability, margins, robustness to the aero stiffness, the loss against
//! full-state feedback, and a seeded simulation against the continuous plant.
//!
//! # The models
//!
//! The *truth* is the car's model ([`rideheight_vehicle::model`]: 8 states, 10 with actuator
//! lag) driven by the road ([`RoadModel`], its filter states appended) and by white force
//! disturbances at both axles (intensity `force_intensity` in N²·s, entering like the actuator
//! forces: aero buffeting and everything else the model leaves out — a tuning knob of the
//! estimator, documented in [`Disturbances`]). The *design model* keeps only the states the
//! cost and the sensors need: starting from the states the cost outputs (CPDP, pitch) and the
//! sensor rows touch, it adds every state those states' equations depend on, until nothing
//! changes. With ideal actuators and no passive suspension the chassis equations do not depend
//! on the wheels, so lasers, gyro and accelerometers need the chassis only (4 states, 6 with
//! actuator lag) and the reduction is exact; a stroke sensor brings in the wheels and the road.

use crate::StudyError;
use rayon::prelude::*;
use rideheight_control::delay::{DelayedPlant, DigitalRegulator, delay_aware_lqr, evaluate};
use rideheight_control::digital::{SampledLqg, delay_aware_lqg};
use rideheight_control::kalman::{Detectability, Kalman, detectability};
use rideheight_control::margins::{DiscreteController, Margins, closed_loop, discrete_loop, margins};
use rideheight_control::sampled::{Policy, SampledOptions, SampledRun, SensedPlant, run_sampled};
use rideheight_control::{Mat, Signal, SignalKind, UnknownSignal, Weights, signal_index};
use rideheight_equations::{Mode, RiccatiOptions, care, dlyap, spectral_radius};
use rideheight_vehicle::halfcar::PITCH_STATE;
use rideheight_vehicle::road::RoadModel;
use rideheight_vehicle::sensors::{Sensor, SensorRows, rows};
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
fn truth(p: &HalfCarParams, dist: &Disturbances) -> (Mat, Mat, Mat, Mat, Vec<Signal>, usize) {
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
    loop {
        let mut changed = false;
        for i in 0..nf {
            if need[i] {
                for j in 0..nf {
                    if !need[j] && full_a[(i, j)] != 0.0 {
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
    let keep: Vec<usize> = (0..nf).filter(|&i| need[i]).collect();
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

fn weights_matrices(plant: &DigitalPlant, w: &Weights) -> (Mat, Mat) {
    let qy = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_vec(w.q.clone()));
    let q = plant.cost.transpose() * qy * &plant.cost;
    let r = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_vec(w.r.clone()));
    (q, r)
}

/// The index of the pitch-angle state in the truth model.
fn pitch_index(plant: &DigitalPlant) -> Result<usize, UnknownSignal> {
    signal_index(&plant.full_states, SignalKind::State, PITCH_STATE)
}

/// The design model's initial state: pitch `theta0`, the rest at rest.
fn initial_pitch(plant: &DigitalPlant, theta0: f64) -> Result<Vec<f64>, UnknownSignal> {
    let pitch = pitch_index(plant)?;
    Ok(plant
        .keep
        .iter()
        .map(|&i| if i == pitch { theta0 } else { 0.0 })
        .collect())
}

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

fn naive_radius(plant: &DigitalPlant, f: &Mat, h: f64, tau: f64) -> Result<f64, StudyError> {
    let dp = DelayedPlant::new(&plant.a, &plant.b, h, tau)?;
    Ok(spectral_radius(&dp.closed_loop(&dp.naive_gain(f))).map_err(rideheight_control::ControlError::from)?)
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
    let cont = care(&plant.a, &plant.b, &q, &r, None, &RiccatiOptions::default())
        .map_err(rideheight_control::ControlError::from)?;
    let x0 = initial_pitch(&plant, theta0)?;
    let x0m = Mat::from_column_slice(x0.len(), 1, &x0);
    let j_cont = (x0m.transpose() * &cont.x * &x0m)[(0, 0)];
    let grid: Vec<(f64, f64)> = fracs.iter().flat_map(|&f| hs.iter().map(move |&h| (h, f))).collect();
    let points: Vec<DelayPoint> = grid
        .par_iter()
        .map(|&(h, frac)| -> Result<DelayPoint, StudyError> {
            let tau = h * frac;
            let reg = delay_aware_lqr(&plant.a, &plant.b, &q, &r, h, tau)?;
            let naive = evaluate(&reg.plant, &reg.cost, &reg.plant.naive_gain(&cont.k), &x0)?;
            let aware = evaluate(&reg.plant, &reg.cost, &reg.riccati.k, &x0)?;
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
                    if naive_radius(&plant, &cont.k, mid, mid * frac)? < 1.0 {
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
        states: plant.a.nrows(),
        points,
        naive_limits,
    })
}

/// Options of the LQG design and analysis.
#[derive(Clone, Debug)]
pub struct LqgOptions {
    /// Cost weights on CPDP and pitch, and on the forces.
    pub weights: Weights,
    /// Sample period (s).
    pub h: f64,
    /// Computation delay (s).
    pub tau: f64,
    /// The sensor set.
    pub sensors: Vec<Sensor>,
    /// Disturbances of the truth and the estimator.
    pub dist: Disturbances,
}

impl LqgOptions {
    /// The defaults of `rideheight lqg` for a car and a sensor set: the paper's weights at
    /// ρ = 1e6, h = 1 ms, τ = 0.5 ms, [`Disturbances::default_for`].
    pub fn new(p: &HalfCarParams, sensors: Vec<Sensor>) -> Self {
        Self {
            weights: Weights::rho(1e6, 2, 2),
            h: 1e-3,
            tau: 0.5e-3,
            sensors,
            dist: Disturbances::default_for(p),
        }
    }
}

/// A sampled LQG design for the car.
#[derive(Clone, Debug)]
pub struct LqgDesign {
    /// The models.
    pub plant: DigitalPlant,
    /// The sensor rows on the design model's states.
    pub sensors: SensorRows,
    /// The sensor rows on the truth's states.
    pub full_sensors: SensorRows,
    /// The controller (on `z = [x; u_{k−1}]`).
    pub design: SampledLqg,
    /// The regulator half.
    pub regulator: DigitalRegulator,
    /// The filter half.
    pub kalman: Kalman,
    /// What the sensors cannot see (all asymptotically stable, or the design fails).
    pub detectability: Detectability,
    /// Options used.
    pub h: f64,
    /// Computation delay used.
    pub tau: f64,
}

fn names(states: &[Signal], m: &Mode) -> Vec<String> {
    m.states
        .iter()
        .map(|(i, _)| {
            states
                .get(*i)
                .map(|s| format!("{} ({})", s.name, s.description))
                .unwrap_or_else(|| format!("state {i}"))
        })
        .collect()
}

/// A continuous-time mode in words: eigenvalue, frequency, damping and the states it lives in.
fn describe_continuous(m: &Mode, states: &[Signal]) -> String {
    if m.im == 0.0 {
        return format!(
            "the real mode λ = {:.3e} rad/s{} in {}",
            m.re,
            if m.re.abs() < 1e-6 {
                " (a free offset: a pole at the origin)"
            } else {
                ""
            },
            names(states, m).join(", ")
        );
    }
    format!(
        "the mode λ = {:.4} {} {:.4}i rad/s ({:.3} Hz, damping ratio {:.3}) in {}",
        m.re,
        if m.im < 0.0 { "−" } else { "+" },
        m.im.abs(),
        m.frequency_hz,
        m.damping_ratio,
        names(states, m).join(", ")
    )
}

/// A mode of the sampled loop, with its continuous-time equivalent `s = ln(z)/h`.
#[derive(Clone, Debug, Serialize)]
pub struct SampledMode {
    /// The discrete eigenvalue `z` as `[re, im]`.
    pub z: [f64; 2],
    /// `|z|` (1: on the unit circle).
    pub magnitude: f64,
    /// `s = ln(z)/h` as `[re, im]` (rad/s).
    pub s: [f64; 2],
    /// `|s|/(2π)` (Hz).
    pub frequency_hz: f64,
    /// `−Re s/|s|`.
    pub damping_ratio: f64,
    /// The states it lives in.
    pub states: Vec<String>,
}

impl SampledMode {
    fn new(m: &Mode, h: f64, states: &[Signal]) -> Self {
        let mag = m.re.hypot(m.im);
        // z = 0 to rounding: a state that is gone after one sample (the held forces).
        let (sre, sim) = if mag > 1e-12 {
            (mag.ln() / h, m.im.atan2(m.re) / h)
        } else {
            (f64::NEG_INFINITY, 0.0)
        };
        let w = sre.hypot(sim);
        Self {
            z: [m.re, m.im],
            magnitude: mag,
            s: [sre, sim],
            frequency_hz: if w.is_finite() {
                w / (2.0 * std::f64::consts::PI)
            } else {
                f64::INFINITY
            },
            damping_ratio: if w > 0.0 && w.is_finite() { -sre / w } else { 1.0 },
            states: names(states, m),
        }
    }
}

impl std::fmt::Display for SampledMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if !self.s[0].is_finite() {
            return write!(f, "z = 0 (gone after one sample) in {}", self.states.join(", "));
        }
        write!(
            f,
            "|z| = {:.6} at {:.2} Hz (s = {:.3} {} {:.2}i rad/s) in {}",
            self.magnitude,
            self.frequency_hz,
            self.s[0],
            if self.s[1] < 0.0 { "−" } else { "+" },
            self.s[1].abs(),
            self.states.join(", ")
        )
    }
}

/// The design model's states followed by the two held inputs of `z = [x; u_{k−1}]`.
pub fn z_states(plant: &DigitalPlant) -> Vec<Signal> {
    let mut s = plant.states.clone();
    s.push(Signal::new("u_prev_f", "N", "front force held from the last sample"));
    s.push(Signal::new("u_prev_r", "N", "rear force held from the last sample"));
    s
}

fn pad_rows(r: &SensorRows, nf: usize) -> SensorRows {
    let mut c = Mat::zeros(r.c.nrows(), nf);
    c.view_mut((0, 0), (r.c.nrows(), r.c.ncols())).copy_from(&r.c);
    SensorRows { c, ..r.clone() }
}

/// Designs the sampled LQG controller with delay for the car `p` (module docs): the sensor
/// set is checked first, and a set that cannot see an unstable or undamped mode is refused
/// with the mode and its states named.
pub fn lqg_design(p: &HalfCarParams, o: &LqgOptions) -> Result<LqgDesign, StudyError> {
    let sys = model(p);
    let car_rows = rows(p, &sys, &o.sensors);
    let plant = digital_plant(p, &car_rows.c, &o.dist);
    let nf = plant.full_a.nrows();
    let full_sensors = pad_rows(&car_rows, nf);
    let c = Mat::from_fn(car_rows.c.nrows(), plant.keep.len(), |i, j| {
        full_sensors.c[(i, plant.keep[j])]
    });
    let sensors = SensorRows { c, ..car_rows.clone() };
    let margin = -1e-9 * (1.0 + plant.a.norm());
    let det = detectability(&plant.a, &sensors.c, margin)?;
    let set = o.sensors.iter().map(|s| s.name()).collect::<Vec<_>>().join(", ");
    if !det.detectable {
        let bad: Vec<String> = det
            .unobservable
            .iter()
            .filter(|m| m.re >= margin)
            .map(|m| describe_continuous(m, &plant.states))
            .collect();
        return Err(StudyError::Sensors {
            sensors: set,
            detail: format!(
                "they cannot see {}, which is not asymptotically stable, so no estimator can track it — add a sensor that sees those states (e.g. lasers for ride height and pitch)",
                bad.join("; ")
            ),
        });
    }
    let (q, r) = weights_matrices(&plant, &o.weights);
    let v = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_iterator(
        sensors.sigma.len(),
        sensors.sigma.iter().map(|s| s * s),
    ));
    let (design, regulator, kalman) = delay_aware_lqg(
        &plant.a,
        &plant.b,
        &sensors.c,
        &sensors.d,
        (&q, &r),
        &plant.gwg,
        &v,
        o.h,
        o.tau,
    )?;
    Ok(LqgDesign {
        plant,
        sensors,
        full_sensors,
        design,
        regulator,
        kalman,
        detectability: det,
        h: o.h,
        tau: o.tau,
    })
}

/// Stability against a wrong aero stiffness.
#[derive(Clone, Debug, Serialize)]
pub struct KaRobustness {
    /// `(k_a change in %, spectral radius)` over the requested range.
    pub sweep: Vec<(f64, f64)>,
    /// The requested ± range (%).
    pub percent: f64,
    /// Whether the loop is stable over the whole requested range.
    pub stable_over_range: bool,
    /// Smallest k_a change (%) down to which the loop stays stable: the edge found by
    /// bisection (to 1e-6 of the search range), or the search's lower bound
    /// `search_range[0]` if the loop is stable there (`lower_edge_found` false). Below −100 %
    /// the aerodynamic spring changes sign (a positive spring).
    pub lowest_stable: f64,
    /// Largest k_a change (%) up to which the loop stays stable: the edge, or the search's
    /// upper bound `search_range[1]` (`upper_edge_found` false).
    pub highest_stable: f64,
    /// The k_a changes searched for the edges (%): [`KA_SEARCH`].
    pub search_range: [f64; 2],
    /// Whether the loop is unstable just below `lowest_stable` (a true edge) rather than
    /// stable down to the end of the search.
    pub lower_edge_found: bool,
    /// Whether the loop is unstable just above `highest_stable`.
    pub upper_edge_found: bool,
}

/// The k_a changes (%) searched for the stability edges: from −1000 % (an aerodynamic spring
/// of the opposite sign, nine times as stiff) to +1000 %.
pub const KA_SEARCH: [f64; 2] = [-1000.0, 1000.0];

impl KaRobustness {
    /// The stable range in words: "from −12.3 % to +69.6 %", with "the whole range searched"
    /// at an end where no edge was found.
    pub fn describe(&self) -> String {
        if self.lowest_stable.is_nan() {
            return "not stable at the design value".into();
        }
        let low = if self.lower_edge_found {
            format!("{:+.1} %", self.lowest_stable)
        } else {
            format!(
                "{:+.0} % (stable over the whole range searched below: no lower edge down to {:+.0} %, past zero aero stiffness at −100 %)",
                self.search_range[0], self.search_range[0]
            )
        };
        let high = if self.upper_edge_found {
            format!("{:+.1} %", self.highest_stable)
        } else {
            format!(
                "{:+.0} % (stable over the whole range searched above: no upper edge up to {:+.0} %)",
                self.search_range[1], self.search_range[1]
            )
        };
        format!("stable from {low} to {high} of the design k_a")
    }
}

/// One stationary statistic at the samples, full-state against LQG.
#[derive(Clone, Debug, Serialize)]
pub struct LossRow {
    /// Quantity.
    pub name: String,
    /// Unit.
    pub unit: String,
    /// RMS with the delay-aware full-state regulator (true state, no sensor noise).
    pub full_state: Option<f64>,
    /// RMS with the LQG controller.
    pub lqg: Option<f64>,
    /// RMS in the seeded simulation of the LQG against the truth model.
    pub simulated: Option<f64>,
}

/// A frequency response as `(Hz, gain in dB, phase in degrees)` points.
pub type FrequencyResponse = Vec<(f64, f64, f64)>;

/// The analysis of an LQG design.
#[derive(Clone, Debug, Serialize)]
pub struct LqgAnalysis {
    /// Spectral radius of the nominal closed loop (plant, estimator, controller).
    pub closed_loop_radius: f64,
    /// Spectral radius without the modes the regulator leaves on the unit circle (undamped
    /// tyres the cost does not see): the modes the controller acts on.
    pub acting_radius: f64,
    /// Modes the regulator leaves where they are (unseen by the cost), in continuous terms.
    pub unmoved: Vec<SampledMode>,
    /// Loop-at-a-time margins at each actuator.
    pub margins: Vec<(String, Margins)>,
    /// Frequency response of each broken loop: `(actuator, [(Hz, |L| in dB, ∠L in degrees)])`
    /// on 400 log-spaced frequencies up to the Nyquist frequency.
    pub loop_response: Vec<(String, FrequencyResponse)>,
    /// Aero-stiffness robustness.
    pub ka: KaRobustness,
    /// Stationary RMS values and the simulation's.
    pub loss: Vec<LossRow>,
    /// Why stationary values are missing, when they are.
    pub loss_note: Option<String>,
    /// Why the run is legitimate but degraded (a front end adds them; shown in the report).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Fraction of samples with a force at its limit in the simulation.
    pub saturated_fraction: f64,
}

/// The design model's sampled plant and sensor rows for the car `p2` (same structure as the
/// design), for robustness checks.
fn perturbed_loop(
    p2: &HalfCarParams,
    d: &LqgDesign,
    o: &LqgOptions,
    ctrl: &DiscreteController,
    skip: &[[f64; 2]],
) -> Result<f64, StudyError> {
    let sys = model(p2);
    let car_rows = rows(p2, &sys, &o.sensors);
    let plant = digital_plant(p2, &car_rows.c, &o.dist);
    let full = pad_rows(&car_rows, plant.full_a.nrows());
    let keep = &d.plant.keep;
    let a = Mat::from_fn(keep.len(), keep.len(), |i, j| plant.full_a[(keep[i], keep[j])]);
    let b = Mat::from_fn(keep.len(), plant.full_b.ncols(), |i, j| plant.full_b[(keep[i], j)]);
    let c = Mat::from_fn(full.c.nrows(), keep.len(), |i, j| full.c[(i, keep[j])]);
    let dp = DelayedPlant::new(&a, &b, d.h, d.tau)?;
    let (n, m) = (a.nrows(), b.ncols());
    let mut cz = Mat::zeros(c.nrows(), n + m);
    cz.view_mut((0, 0), (c.nrows(), n)).copy_from(&c);
    cz.view_mut((0, n), (c.nrows(), m)).copy_from(&full.d);
    radius_excluding(&closed_loop(&dp.phi_z(), &dp.gamma_z(), &cz, ctrl), skip)
}

/// The spectral radius of the nominal controller on the car with `k_a` changed by `pct` %,
/// without one eigenvalue near each of `skip` (the modes left on the unit circle; pass `&[]`
/// for the plain spectral radius).
pub fn ka_radius(
    p: &HalfCarParams,
    d: &LqgDesign,
    o: &LqgOptions,
    pct: f64,
    skip: &[[f64; 2]],
) -> Result<f64, StudyError> {
    let g = &d.design;
    let ctrl = DiscreteController::lqg(&g.phi, &g.gamma, &g.c, &g.k, &g.l);
    let mut p2 = p.clone();
    p2.k_a = p.k_a * (1.0 + pct / 100.0);
    perturbed_loop(&p2, d, o, &ctrl, skip)
}

/// RMS of CPDP, pitch, front and rear force from the covariances of the outputs `y` and of
/// the forces `u` (the order of [`LossRow`]s).
fn rms_of(y: &Mat, u: &Mat) -> Vec<f64> {
    vec![y[(0, 0)].sqrt(), y[(1, 1)].sqrt(), u[(0, 0)].sqrt(), u[(1, 1)].sqrt()]
}

/// The spectral radius of `a` without one eigenvalue near each of `skip` (within 1e-6).
fn radius_excluding(a: &Mat, skip: &[[f64; 2]]) -> Result<f64, StudyError> {
    let mut eig = rideheight_equations::eigenvalues(a).map_err(rideheight_control::ControlError::from)?;
    for z in skip {
        if let Some((i, dist)) = eig
            .iter()
            .enumerate()
            .map(|(i, e)| (i, (e.0 - z[0]).hypot(e.1 - z[1])))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            && dist < 1e-6
        {
            eig.swap_remove(i);
        }
    }
    Ok(eig.iter().fold(0.0f64, |r, e| r.max(e.0.hypot(e.1))))
}

/// Analyses an LQG design: margins, aero-stiffness robustness over `±ka_percent`, the loss
/// against full-state feedback (stationary RMS at the samples from the discrete Lyapunov
/// equation), and a seeded simulation of `seconds` against the truth model from an initial
/// pitch `theta0`, with the car's force limits; returns the run too.
pub fn lqg_analysis(
    p: &HalfCarParams,
    d: &LqgDesign,
    o: &LqgOptions,
    ka_percent: f64,
    seconds: f64,
    theta0: f64,
    seed: u64,
) -> Result<(LqgAnalysis, SampledRun), StudyError> {
    let g = &d.design;
    let ctrl = DiscreteController::lqg(&g.phi, &g.gamma, &g.c, &g.k, &g.l);
    let acl = closed_loop(&g.phi, &g.gamma, &g.c, &ctrl);
    let closed_loop_radius = spectral_radius(&acl).map_err(rideheight_control::ControlError::from)?;
    let zs = z_states(&d.plant);
    let unmoved: Vec<SampledMode> = d
        .regulator
        .riccati
        .report
        .unmoved_modes
        .iter()
        .map(|m| SampledMode::new(m, d.h, &zs))
        .collect();
    let marginal: Vec<[f64; 2]> = unmoved
        .iter()
        .filter(|m| m.magnitude > 1.0 - 1e-6)
        .map(|m| m.z)
        .collect();
    let acting_radius = radius_excluding(&acl, &marginal)?;
    let nyquist = 0.5 / d.h;
    let mut ms = Vec::new();
    let mut loop_response = Vec::new();
    for (i, name) in ["front actuator", "rear actuator"].iter().enumerate() {
        let l = discrete_loop(&g.phi, &g.gamma, &g.c, &ctrl, i, d.h);
        ms.push((name.to_string(), margins(&l, 0.01, nyquist, 3000)?));
        let pts = 400;
        let resp = (0..pts)
            .map(|k| {
                let f = 0.01 * (nyquist / 0.01).powf(k as f64 / (pts - 1) as f64);
                let v = l.response(2.0 * std::f64::consts::PI * f);
                (f, 20.0 * v.norm().log10(), v.arg().to_degrees())
            })
            .collect();
        loop_response.push((name.to_string(), resp));
    }
    // k_a robustness.
    let at = |pct: f64| ka_radius(p, d, o, pct, &marginal);
    let sweep: Vec<(f64, f64)> = (0..=40)
        .map(|i| -ka_percent + 2.0 * ka_percent * i as f64 / 40.0)
        .collect::<Vec<_>>()
        .par_iter()
        .map(|&pct| at(pct).map(|r| (pct, r)))
        .collect::<Result<_, _>>()?;
    let stable_over_range = sweep.iter().all(|s| s.1 < 1.0);
    // Bisection between a stable `good` and an unstable `bad`; `(bound, false)` when the
    // search bound itself is stable.
    let edge = |mut good: f64, mut bad: f64| -> Result<(f64, bool), StudyError> {
        if at(bad)? < 1.0 {
            return Ok((bad, false));
        }
        for _ in 0..31 {
            let mid = 0.5 * (good + bad);
            if at(mid)? < 1.0 {
                good = mid;
            } else {
                bad = mid;
            }
        }
        Ok((good, true))
    };
    let nominal_ok = acting_radius < 1.0;
    let ((lowest, lower_found), (highest, upper_found)) = if nominal_ok {
        (edge(0.0, KA_SEARCH[0])?, edge(0.0, KA_SEARCH[1])?)
    } else {
        ((f64::NAN, false), (f64::NAN, false))
    };
    let ka = KaRobustness {
        sweep,
        percent: ka_percent,
        stable_over_range,
        lowest_stable: lowest,
        highest_stable: highest,
        search_range: KA_SEARCH,
        lower_edge_found: lower_found,
        upper_edge_found: upper_found,
    };
    // Stationary loss at the samples.
    let (n, m) = (d.plant.a.nrows(), d.plant.b.ncols());
    let nz = n + m;
    let (_, wd) = rideheight_equations::van_loan_noise(&d.plant.a, &d.plant.gwg, d.h)
        .map_err(rideheight_control::ControlError::from)?;
    let mut cost_z = Mat::zeros(2, nz);
    cost_z.view_mut((0, 0), (2, n)).copy_from(&d.plant.cost);
    let v = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_iterator(
        d.sensors.sigma.len(),
        d.sensors.sigma.iter().map(|s| s * s),
    ));
    let mut loss_note = None;
    let full_state: Option<Vec<f64>> = {
        let k = &d.regulator.riccati.k;
        let a = d.regulator.plant.closed_loop(k);
        let mut w = Mat::zeros(nz, nz);
        w.view_mut((0, 0), (n, n)).copy_from(&wd);
        if spectral_radius(&a).map_err(rideheight_control::ControlError::from)? < 1.0 - 1e-9 {
            let s = dlyap(&a, &w).map_err(rideheight_control::ControlError::from)?.x;
            Some(rms_of(&(&cost_z * &s * cost_z.transpose()), &(k * &s * k.transpose())))
        } else {
            None
        }
    };
    let lqg: Option<Vec<f64>> = if closed_loop_radius < 1.0 - 1e-9 {
        let nk = ctrl.a.nrows();
        let mut w = Mat::zeros(nz + nk, nz + nk);
        w.view_mut((0, 0), (n, n)).copy_from(&wd);
        let mut bv = Mat::zeros(nz + nk, v.nrows());
        bv.view_mut((0, 0), (nz, v.nrows())).copy_from(&(&g.gamma * &ctrl.d));
        bv.view_mut((nz, 0), (nk, v.nrows())).copy_from(&ctrl.b);
        let w = w + &bv * &v * bv.transpose();
        let s = dlyap(&acl, &w).map_err(rideheight_control::ControlError::from)?.x;
        let mut cy = Mat::zeros(2, nz + nk);
        cy.view_mut((0, 0), (2, nz)).copy_from(&cost_z);
        let mut cu = Mat::zeros(m, nz + nk);
        cu.view_mut((0, 0), (m, nz)).copy_from(&(&ctrl.d * &g.c));
        cu.view_mut((0, nz), (m, nk)).copy_from(&ctrl.c);
        let u = &cu * &s * cu.transpose() + &ctrl.d * &v * ctrl.d.transpose();
        Some(rms_of(&(&cy * &s * cy.transpose()), &u))
    } else {
        None
    };
    if lqg.is_none() || full_state.is_none() {
        let modes = unmoved
            .iter()
            .filter(|m| m.magnitude > 1.0 - 1e-6 && m.s[1] >= 0.0)
            .map(|m| m.to_string())
            .collect::<Vec<_>>();
        loss_note = Some(format!(
            "no stationary variance: the closed loop keeps modes on the unit circle{} (the regulator leaves modes the cost does not see where they are; undamped tyres driven by the road grow without bound in the linear model)",
            if modes.is_empty() {
                String::new()
            } else {
                format!(" ({})", modes.join(", "))
            }
        ));
    }
    // Seeded simulation against the truth model.
    let periods = ((seconds / d.h).round() as usize).max(2);
    let limits = |i: usize| p.force_limit[i].unwrap_or(f64::INFINITY);
    let truth = SensedPlant {
        a: d.plant.full_a.clone(),
        b: d.plant.full_b.clone(),
        noise: Some(d.plant.full_gwg.clone()),
        c: d.full_sensors.c.clone(),
        d: d.full_sensors.d.clone(),
        sigma: d.full_sensors.sigma.clone(),
    };
    let nf = d.plant.full_a.nrows();
    let pitch = pitch_index(&d.plant)?;
    let x0: Vec<f64> = (0..nf).map(|i| if i == pitch { theta0 } else { 0.0 }).collect();
    let run = run_sampled(
        &truth,
        Policy::Lqg(g),
        &SampledOptions {
            h: d.h,
            tau: d.tau,
            periods,
            u_min: vec![-limits(0), -limits(1)],
            u_max: vec![limits(0), limits(1)],
            seed,
        },
        &x0,
    )?;
    // RMS over the second half (the initial pitch has died out by then).
    let from = periods / 2;
    let y = &d.plant.full_cost * run.x.columns(from, periods - from);
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let (s, k) = v.fold((0.0, 0usize), |(s, k), x| (s + x * x, k + 1));
        (s / k.max(1) as f64).sqrt()
    };
    let simulated = [
        rms(&mut y.row(0).iter().copied()),
        rms(&mut y.row(1).iter().copied()),
        rms(&mut run.u.row(0).columns(from, periods - from).iter().copied()),
        rms(&mut run.u.row(1).columns(from, periods - from).iter().copied()),
    ];
    let labels = [
        ("CPDP", "m"),
        ("pitch", "rad"),
        ("front force", "N"),
        ("rear force", "N"),
    ];
    let loss = labels
        .iter()
        .enumerate()
        .map(|(i, (name, unit))| LossRow {
            name: name.to_string(),
            unit: unit.to_string(),
            full_state: full_state.as_ref().map(|v| v[i]),
            lqg: lqg.as_ref().map(|v| v[i]),
            simulated: simulated[i].is_finite().then_some(simulated[i]),
        })
        .collect();
    Ok((
        LqgAnalysis {
            closed_loop_radius,
            acting_radius,
            unmoved,
            margins: ms,
            loop_response,
            ka,
            loss,
            loss_note,
            warnings: Vec::new(),
            saturated_fraction: run.saturated_fraction,
        },
        run,
    ))
}
