//! The full car's design and stationary analysis on four wheel tracks.
//!
//! Design: (27) on the full car ([`rideheight_vehicle::fullcar`]) with diagonal weights on its
//! named outputs, (28) with the disturbance model of the four tracks
//! ([`rideheight_vehicle::four_tracks`]) and of the measured accelerations (first-order,
//! pole `accel_pole`): `F2` acts on the road states and on `[a_x, a_y]`
//! ([`rideheight_control::design_lqr_feedforward_model`]). Analysis: the closed loop with the
//! road's states, `z' = [[A − B·F1, E_w·R + E_rate,w·R·A_r − B·F2_r], [0, A_r]]·z +
//! [E_rate,w·R·G_r; G_r]·r`, its stationary covariance by one Lyapunov equation where it is
//! asymptotically stable and output by output (the excited and seen part) where it is not
//! ([`rideheight_control::stochastic::output_covariance`]); the accelerations are zero on the
//! random road. Every value is named by the signal it belongs to.

use crate::StudyError;
use rideheight_control::stochastic::{Stationary, output_covariance};
use rideheight_control::{Mat, Regulator, StateSpace, Weights, design_lqr_feedforward_model};
use rideheight_equations::Mode;
use rideheight_vehicle::four_tracks::FourTracks;
use rideheight_vehicle::fullcar::{self, CORNERS, FullCarParams};
use serde::Serialize;

/// A full-car design on a road.
#[derive(Clone, Debug)]
pub struct FullCarDesign {
    /// The car's model (named signals).
    pub sys: StateSpace,
    /// The weights on the outputs and inputs, in their order.
    pub weights: Weights,
    /// `F1`, `F2` (on the road states, then `a_x`, `a_y`) and the Riccati report.
    pub regulator: Regulator,
    /// The disturbance model: `A_d` (road states, then the two accelerations).
    pub a_d: Mat,
    /// Number of road states (the first columns of `F2`).
    pub road_states: usize,
    /// The part of `A` the aero springs make (`A` less that of the car without them): the car
    /// at speed `V` has `A + ((V/V_ref)² − 1)·A_aero` (the aero stiffness grows with dynamic
    /// pressure), `V_ref` = [`Self::speed`].
    pub a_aero: Mat,
    /// The speed the car (and the design) is at (m/s).
    pub speed: f64,
}

impl FullCarDesign {
    /// The design in words: `LQR on 18 states, Q on CPDP 2.500e5, pitch 3.283e5, R = 4.444e-7
    /// per corner`.
    pub fn describe(&self) -> String {
        if self.regulator.riccati.is_none() && self.regulator.f1.iter().all(|v| *v == 0.0) {
            return "passive car (no actuator force)".into();
        }
        let weighted: Vec<String> = self
            .sys
            .outputs
            .iter()
            .zip(&self.weights.q)
            .filter(|(_, q)| **q > 0.0)
            .map(|(s, q)| format!("{} {q:.3e}", s.name))
            .collect();
        format!(
            "LQR on {} states, Q on {}, R = {:.3e} per corner",
            self.sys.n(),
            weighted.join(", "),
            self.weights.r.first().copied().unwrap_or(0.0)
        )
    }
}

/// Output weights by name: `(output name, weight)`; every other output weight 0. Input
/// weights `r` per corner.
pub fn weights_by_name(sys: &StateSpace, q: &[(&str, f64)], r: f64) -> Result<Weights, StudyError> {
    let mut w = vec![0.0; sys.outputs.len()];
    for (name, v) in q {
        let i = sys.outputs.iter().position(|s| s.name == *name).ok_or_else(|| {
            rideheight_vehicle::VehicleError::BadValue {
                key: "output weight".into(),
                value: format!("{name:?}"),
                allowed: format!(
                    "an output of the car: {}",
                    sys.outputs
                        .iter()
                        .map(|s| s.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }
        })?;
        w[i] = *v;
    }
    Ok(Weights {
        q: w,
        r: vec![r; sys.m()],
    })
}

/// Designs the full car for the road `road` with weights `w` (one per output of
/// [`fullcar::model`], one per corner force).
pub fn design(car: &FullCarParams, road: &FourTracks, w: &Weights) -> Result<FullCarDesign, StudyError> {
    let sys = fullcar::model(car)?;
    let rd = road.dynamics();
    let nr = rd.a.nrows();
    let mut a_d = Mat::zeros(nr + 2, nr + 2);
    a_d.view_mut((0, 0), (nr, nr)).copy_from(&rd.a);
    a_d[(nr, nr)] = -car.accel_pole;
    a_d[(nr + 1, nr + 1)] = -car.accel_pole;
    let mut w_out = Mat::zeros(6, nr + 2);
    w_out.view_mut((0, 0), (4, nr)).copy_from(&rd.r);
    w_out[(4, nr)] = 1.0;
    w_out[(5, nr + 1)] = 1.0;
    let regulator = design_lqr_feedforward_model(&sys, &a_d, &w_out, w)?;
    // A design whose stability margin float64 cannot resolve, or whose closed loop has a mode
    // that is not stable although the cost sees it, is no design: refused, naming the weights.
    let weights_value = || format!("Q = {:?}, R = {:?}", w.q, w.r);
    if let Some(r) = &regulator.riccati
        && !r.margin_resolved
    {
        return Err(StudyError::Vehicle(rideheight_vehicle::VehicleError::BadValue {
            key: "weights".into(),
            value: weights_value(),
            allowed: "weights whose design float64 can decide: the closed loop's stability margin is within rounding of zero here (weights too far apart; keep the ratios of the output to the input weights within about 1e12)".into(),
        }));
    }
    let acl = &sys.a - &sys.b * &regulator.f1;
    let tol = 1e2 * (acl.nrows() as f64) * f64::EPSILON * acl.norm();
    let unstable: Vec<String> = rideheight_equations::eigenvalues(&acl)
        .map_err(rideheight_control::ControlError::from)?
        .iter()
        .filter(|e| e.0 > tol)
        .map(|e| format!("{:.4e} ± {:.4e}i", e.0, e.1.abs()))
        .collect();
    if !unstable.is_empty() {
        return Err(StudyError::Vehicle(rideheight_vehicle::VehicleError::BadValue {
            key: "weights".into(),
            value: weights_value(),
            allowed: format!(
                "weights whose design is stable; this one's closed loop has growing modes ({}): weights too far apart for float64 (keep the output-to-input weight ratios within about 1e12)",
                unstable.join(", ")
            ),
        }));
    }
    let mut no_aero = car.clone();
    no_aero.k_a = 0.0;
    no_aero.k_a_axle = car.k_a_axle.map(|_| [0.0, 0.0]);
    let a_aero = &sys.a - fullcar::model(&no_aero)?.a;
    Ok(FullCarDesign {
        sys,
        weights: w.clone(),
        regulator,
        a_d,
        road_states: nr,
        a_aero,
        speed: car.speed,
    })
}

/// One analysed quantity: an RMS value or why it has none.
#[derive(Clone, Debug, Serialize)]
pub struct FullCarQuantity {
    /// `rms_<signal>`.
    pub name: String,
    /// Unit.
    pub unit: String,
    /// The stationary RMS value, if bounded.
    pub value: Option<f64>,
    /// Why it is unbounded, naming the modes.
    pub unbounded_because: Option<String>,
}

/// A closed-loop mode and what moves in it.
#[derive(Clone, Debug, Serialize)]
pub struct NamedMode {
    /// `λ` as `[re, im]` (1/s, rad/s).
    pub eigenvalue: [f64; 2],
    /// Frequency (Hz) and damping ratio.
    pub frequency_hz: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
    /// The motion it is mostly (`heave`, `pitch`, `roll`, `wheel hop fl`, …, `actuator`,
    /// `road`), and every part with at least 20 % of the largest participation.
    pub kind: String,
    /// The parts and their participation (largest 1).
    pub parts: Vec<(String, f64)>,
    /// How many modes share this eigenvalue (to 1e-8 relative). Above 1 (the four identical
    /// tyres of a symmetric car) single eigenvectors are not defined: the parts are those of
    /// the modes' common invariant subspace (its orthonormal basis' row norms, summed by part).
    pub multiplicity: usize,
}

/// The stationary statistics of a full-car design on its road, and its closed-loop modes.
#[derive(Clone, Debug, Serialize)]
pub struct FullCarAnalysis {
    /// The road, in words.
    pub road: String,
    /// Every output's, force's, stroke's and tyre load's RMS value.
    pub quantities: Vec<FullCarQuantity>,
    /// The closed loop's modes (one of each conjugate pair).
    pub modes: Vec<NamedMode>,
}

impl FullCarAnalysis {
    /// A quantity's value by name.
    pub fn value(&self, name: &str) -> Option<f64> {
        self.quantities.iter().find(|q| q.name == name).and_then(|q| q.value)
    }
}

/// The part of the car a state belongs to: its chassis motion, a wheel, an actuator or the
/// road.
fn part_of(name: &str) -> String {
    if let Some(c) = name.strip_prefix("zu_").or_else(|| name.strip_prefix("vu_")) {
        return format!("wheel hop {c}");
    }
    for dof in ["heave", "pitch", "roll"] {
        if name == dof || name == format!("{dof}_rate") {
            return dof.into();
        }
    }
    // The applied forces behind the actuators' lag (`F_fl_actual`, …).
    if name.starts_with("F_") && name.ends_with("_actual") {
        return "actuator".into();
    }
    "road".into()
}

/// The closed loop's modes with what moves in them, by participation factors
/// `p_k = |w_k·v_k|` of the right and left eigenvectors `v`, `w` of each eigenvalue
/// (Pérez-Arriaga, Verghese & Schweppe, "Selective modal analysis", IEEE Trans. PAS 101
/// (1982)): dimensionless and the same whatever the units of the states, summed over the
/// states of each part (a wheel, heave, pitch, roll, the actuators). The eigenvectors come
/// from two steps of inverse iteration at a shift `10⁻⁹·|λ|` off each eigenvalue.
fn named_modes(a: &Mat, states: &[String]) -> Vec<NamedMode> {
    use rideheight_equations::nalgebra::{Complex, DMatrix, DVector};
    let n = a.nrows();
    let eigs = rideheight_equations::eigenvalues(a).unwrap_or_default();
    let ac: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    let mut out: Vec<NamedMode> = Vec::new();
    let same = |x: (f64, f64), y: [f64; 2]| (x.0 - y[0]).hypot(x.1 - y[1]) <= 1e-8 * (1.0 + y[0].hypot(y[1]));
    for &(re, im) in eigs.iter().filter(|e| e.1 >= 0.0) {
        if let Some(m) = out.iter_mut().find(|m| same((re, im), m.eigenvalue)) {
            m.multiplicity += 1;
            continue;
        }
        let lam = Complex::new(re, im);
        let shift = lam + Complex::new(1.0, 1.0) * (1e-9 * lam.norm().max(1e-6));
        let m = &ac - DMatrix::<Complex<f64>>::identity(n, n) * shift;
        let lu = m.clone().lu();
        let lut = m.adjoint().lu();
        let start = DVector::<Complex<f64>>::from_fn(n, |i, _| Complex::new(1.0 + 0.37 * i as f64, 0.11 * i as f64));
        type Vc = DVector<Complex<f64>>;
        let iterate = |f: &dyn Fn(&Vc) -> Option<Vc>| {
            let mut v = start.clone();
            for _ in 0..2 {
                v = f(&v)?;
                let nv = v.norm();
                v /= Complex::new(nv, 0.0);
            }
            Some(v)
        };
        let (Some(v), Some(w)) = (iterate(&|x| lu.solve(x)), iterate(&|x| lut.solve(x))) else {
            continue;
        };
        // w holds the left eigenvector's conjugate (a solve with the adjoint).
        let pf: Vec<f64> = (0..n).map(|k| (w[k].conj() * v[k]).norm()).collect();
        let mut parts: Vec<(String, f64)> = Vec::new();
        for (k, p) in pf.iter().enumerate() {
            let part = part_of(&states[k]);
            match parts.iter_mut().find(|x| x.0 == part) {
                Some(x) => x.1 += p,
                None => parts.push((part, *p)),
            }
        }
        let top = parts.iter().fold(0.0f64, |acc, b| acc.max(b.1));
        for p in &mut parts {
            p.1 /= top.max(f64::MIN_POSITIVE);
        }
        parts.retain(|p| p.1 >= 0.2);
        parts.sort_by(|x, y| y.1.total_cmp(&x.1));
        let mode = Mode::from_eigenvalue(re, im);
        out.push(NamedMode {
            eigenvalue: [re + 0.0, im],
            frequency_hz: mode.frequency_hz,
            damping_ratio: mode.damping_ratio + 0.0,
            kind: parts.iter().map(|p| p.0.clone()).collect::<Vec<_>>().join(" + "),
            parts,
            multiplicity: 1,
        });
    }
    // Repeated eigenvalues: the parts of the common invariant subspace instead.
    if out.iter().any(|m| m.multiplicity > 1) {
        let subspaces = rideheight_equations::mode::describe(a, &Mat::identity(n, n), 1e-8, None);
        for m in out.iter_mut().filter(|m| m.multiplicity > 1) {
            let Some(sub) = subspaces.iter().find(|x| same((x.re, x.im.abs()), m.eigenvalue)) else {
                continue;
            };
            let mut parts: Vec<(String, f64)> = Vec::new();
            for (k, w) in &sub.states {
                let part = part_of(&states[*k]);
                match parts.iter_mut().find(|x| x.0 == part) {
                    Some(x) => x.1 += w,
                    None => parts.push((part, *w)),
                }
            }
            let top = parts.iter().fold(0.0f64, |acc, b| acc.max(b.1));
            for p in &mut parts {
                p.1 /= top.max(f64::MIN_POSITIVE);
            }
            parts.retain(|p| p.1 >= 0.2);
            parts.sort_by(|x, y| y.1.total_cmp(&x.1).then(x.0.cmp(&y.0)));
            m.kind = format!(
                "{} ({} modes at this eigenvalue)",
                parts.iter().map(|p| p.0.clone()).collect::<Vec<_>>().join(" + "),
                m.multiplicity
            );
            m.parts = parts;
        }
    }
    out
}

/// Analyses `d` on its road `road` (the one it was designed for): [`stationary`] and
/// [`closed_loop_modes`].
pub fn analyze(car: &FullCarParams, d: &FullCarDesign, road: &FourTracks) -> Result<FullCarAnalysis, StudyError> {
    Ok(FullCarAnalysis {
        road: road.describe(),
        quantities: stationary(car, d, road)?,
        modes: closed_loop_modes(d),
    })
}

/// The closed loop's modes `A − B·F1` with what moves in them (the road's states, which the
/// loop does not move, left out).
pub fn closed_loop_modes(d: &FullCarDesign) -> Vec<NamedMode> {
    let sys = &d.sys;
    let acl = &sys.a - &sys.b * &d.regulator.f1;
    let state_names: Vec<String> = sys.states.iter().map(|s| s.name.clone()).collect();
    named_modes(&acl, &state_names)
}

/// The car on its four tracks, `z = [x; x_r]`: `z' = [[A − B·F1, E_w·R + E_rate,w·R·A_r − B·F2_r],
/// [0, A_r]]·z + [E_rate,w·R·G_r; G_r]·r` (module docs), with the gains `f1` and the
/// feedforward `f2r` on the road states (zero for the car without control); returns the
/// matrix and the noise input `G`. Used by the stationary analysis, the time responses and the
/// LQG's truth model.
pub fn road_loop(sys: &StateSpace, rd: &rideheight_vehicle::road::RoadDynamics, f1: &Mat, f2r: &Mat) -> (Mat, Mat) {
    let (n, nr, q) = (sys.n(), rd.a.nrows(), rd.g.ncols());
    let (ew, erw) = (sys.e.columns(0, 4).into_owned(), sys.e_rate.columns(0, 4).into_owned());
    let mut az = Mat::zeros(n + nr, n + nr);
    az.view_mut((0, 0), (n, n)).copy_from(&(&sys.a - &sys.b * f1));
    az.view_mut((0, n), (n, nr))
        .copy_from(&(&ew * &rd.r + &erw * &rd.r * &rd.a - &sys.b * f2r));
    az.view_mut((n, n), (nr, nr)).copy_from(&rd.a);
    let mut g = Mat::zeros(n + nr, q);
    g.view_mut((0, 0), (n, q)).copy_from(&(&erw * &rd.r * &rd.g));
    g.view_mut((n, 0), (nr, q)).copy_from(&rd.g);
    (az, g)
}

/// The stationary RMS value of every output, commanded force, stroke and tyre load of `d` on
/// its road `road` (the analysis of [`analyze`] without the modes).
pub fn stationary(
    car: &FullCarParams,
    d: &FullCarDesign,
    road: &FourTracks,
) -> Result<Vec<FullCarQuantity>, StudyError> {
    let sys = &d.sys;
    let rd = road.dynamics();
    let (n, nr) = (sys.n(), rd.a.nrows());
    let f2r = d.regulator.f2.columns(0, d.road_states).into_owned();
    let (az, g) = road_loop(sys, &rd, &d.regulator.f1, &f2r);
    let mut names: Vec<String> = sys.states.iter().map(|s| s.name.clone()).collect();
    names.extend((0..nr).map(|i| format!("road{}", i + 1)));
    // Rows over z: the outputs, the commanded forces, the strokes, the tyre loads (spring
    // part k_t·(w − z_u): the damper part sees the road velocity, white on this road).
    let mut rows: Vec<(String, String, Mat)> = Vec::new();
    let ext = |r: &Mat| {
        let mut m = Mat::zeros(1, n + nr);
        m.view_mut((0, 0), (1, r.ncols())).copy_from(r);
        m
    };
    for (i, s) in sys.outputs.iter().enumerate() {
        rows.push((s.name.clone(), s.unit.clone(), ext(&sys.c.rows(i, 1).into_owned())));
    }
    for (i, s) in sys.inputs.iter().enumerate() {
        let mut m = Mat::zeros(1, n + nr);
        m.view_mut((0, 0), (1, n)).copy_from(&(-d.regulator.f1.rows(i, 1)));
        m.view_mut((0, n), (1, nr)).copy_from(&(-f2r.rows(i, 1)));
        rows.push((s.name.clone(), s.unit.clone(), m));
    }
    let (strokes, _) = fullcar::stroke_rows(car);
    for (i, c) in CORNERS.iter().enumerate() {
        rows.push((format!("stroke_{c}"), "m".into(), ext(&strokes.rows(i, 1).into_owned())));
    }
    for (i, c) in CORNERS.iter().enumerate() {
        let mut m = Mat::zeros(1, n + nr);
        m[(0, 2 * i)] = -car.k_t[i];
        m.view_mut((0, n), (1, nr)).copy_from(&(rd.r.rows(i, 1) * car.k_t[i]));
        rows.push((format!("tyre_load_spring_{c}"), "N".into(), m));
    }
    let tol = 1e2 * (az.nrows() as f64) * f64::EPSILON * az.norm();
    let qn = &g * &rd.w * g.transpose();
    let full = rideheight_equations::lyapunov_if_stable(&az, &((&qn + qn.transpose()) * 0.5), tol)
        .map_err(rideheight_control::ControlError::from)?
        .map(|s| s.x);
    let mut quantities = Vec::new();
    for (name, unit, c) in rows {
        let st = match &full {
            Some(p) => Stationary::Bounded(&c * p * c.transpose()),
            None => output_covariance(&az, &g, &rd.w, &c)?,
        };
        let (value, because) = match st {
            Stationary::Bounded(v) => (Some(v[(0, 0)].max(0.0).sqrt()), None),
            Stationary::Unbounded(m) | Stationary::Unstable(m) => {
                let list: Vec<String> = m
                    .iter()
                    .filter(|x| x.im >= 0.0)
                    .map(|x| {
                        let st: Vec<&str> = x.states.iter().map(|(i, _)| names[*i].as_str()).collect();
                        format!("{:.2} Hz in {}", x.frequency_hz, st.join(", "))
                    })
                    .collect();
                (
                    None,
                    Some(format!(
                        "it sees modes that are not asymptotically stable: {}",
                        list.join("; ")
                    )),
                )
            }
        };
        quantities.push(FullCarQuantity {
            name: format!("rms_{name}"),
            unit,
            value,
            unbounded_because: because,
        });
    }
    Ok(quantities)
}

/// The sensors of the full car's LQG: a ride-height laser at each corner (the chassis above
/// the mean track plane there, as the half-car's lasers), pitch- and roll-rate gyros, and the
/// actuator stroke at each corner; noise levels of [`rideheight_vehicle::car::SensorNoise`]'s
/// defaults (the roll gyro as the pitch gyro).
pub const LQG_SENSORS: [&str; 10] = [
    "laser_fl",
    "laser_fr",
    "laser_rl",
    "laser_rr",
    "gyro_pitch",
    "gyro_roll",
    "stroke_fl",
    "stroke_fr",
    "stroke_rl",
    "stroke_rr",
];

/// A sampled full-car LQG: the delay-aware regulator and steady-state Kalman filter of
/// [`rideheight_control::digital::delay_aware_lqg`] on `z = [x; u_{k−1}]`.
#[derive(Clone, Debug)]
pub struct FullCarLqg {
    /// The controller's matrices (Φ_z, Γ_z, C_z, K, L).
    pub design: rideheight_control::digital::SampledLqg,
    /// Spectral radius of the sampled regulator loop `Φ_z − Γ_z·K`.
    pub regulator_radius: f64,
    /// Spectral radius of the estimator's error dynamics `(I − L·C_z)·Φ_z`.
    pub estimator_radius: f64,
    /// Sample period and computation delay (s).
    pub h: f64,
    /// Computation delay (s).
    pub tau: f64,
    /// The plant the design assumes, with its sensors and noise: the truth of
    /// [`simulate_lqg`].
    pub plant: rideheight_control::sampled::SensedPlant,
}

/// Designs the full car's sampled LQG at period `h` with delay `tau` for output weights
/// `w` (state weight `Cᵀ·Q·C`): sensors [`LQG_SENSORS`]; process noise the road heights
/// under the four wheels as white noise of the road's low-frequency level `W/a²` (what a
/// first-order road gives below its pole) plus a white force of 100 N²·s at each corner.
pub fn lqg(car: &FullCarParams, road: &FourTracks, w: &Weights, h: f64, tau: f64) -> Result<FullCarLqg, StudyError> {
    use rideheight_control::digital::delay_aware_lqg;
    let sys = fullcar::model(car)?;
    let (n, m) = (sys.n(), sys.m());
    let noise = rideheight_vehicle::car::SensorNoise::default();
    let (strokes, _) = fullcar::stroke_rows(car);
    let mut c = Mat::zeros(10, n);
    let mut sigma = Vec::new();
    for i in 0..4 {
        let out = sys
            .outputs
            .iter()
            .position(|s| s.name == format!("ride_height_{}", CORNERS[i]))
            .expect("a corner output");
        c.row_mut(i).copy_from(&sys.c.row(out));
        sigma.push(noise.laser);
        for j in 0..fullcar::STATES {
            c[(6 + i, j)] = strokes[(i, j)];
        }
    }
    for (row, state) in [(4, "pitch_rate"), (5, "roll_rate")] {
        let k = sys
            .states
            .iter()
            .position(|s| s.name == state)
            .expect("a chassis state");
        c[(row, k)] = 1.0;
        sigma.push(noise.gyro);
    }
    sigma.extend([noise.stroke; 4]);
    let v = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_iterator(
        10,
        sigma.iter().map(|s| s * s),
    ));
    let q_road = road.road.intensity / road.road.pole.powi(2);
    let ew = sys.e.columns(0, 4).into_owned();
    let gwg = &ew * &ew.transpose() * q_road + &sys.b * sys.b.transpose() * 100.0;
    let qy = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_vec(w.q.clone()));
    let q = sys.c.transpose() * &qy * &sys.c;
    let r = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_vec(w.r.clone()));
    let design = delay_aware_lqg(&sys.a, &sys.b, &c, &Mat::zeros(10, m), (&q, &r), &gwg, &v, h, tau)?.design;
    let radius = |a: &Mat| rideheight_equations::spectral_radius(a).map_err(rideheight_control::ControlError::from);
    let regulator_radius = radius(&(&design.phi - &design.gamma * &design.k))?;
    let nz = design.phi.nrows();
    let estimator_radius = radius(&((Mat::identity(nz, nz) - &design.l * &design.c) * &design.phi))?;
    Ok(FullCarLqg {
        design,
        regulator_radius,
        estimator_radius,
        h,
        tau,
        plant: rideheight_control::sampled::SensedPlant {
            a: sys.a.clone(),
            b: sys.b.clone(),
            noise: Some(gwg),
            c: c.clone(),
            d: Mat::zeros(10, m),
            sigma,
        },
    })
}

/// A seeded run of the full car's sampled LQG `l` against the car on its road: the truth is
/// the car with the four tracks' states (`z = [x; x_r]`, the road of [`stationary`], not the
/// design model's white road heights), the estimator's force noise (100 N²·s per corner) and
/// sensor noise, sampled exactly with the delay and no force limits, for `periods` samples
/// from `pitch = theta0`: the RMS of every output over the run after its first second, and
/// the largest force.
#[derive(Clone, Debug, Serialize)]
pub struct LqgRun {
    /// Samples.
    pub periods: usize,
    /// Seed.
    pub seed: u64,
    /// Initial pitch (rad).
    pub theta0: f64,
    /// `(output, unit, RMS after the first second)`.
    pub rms: Vec<(String, String, f64)>,
    /// The largest force command of the run (N).
    pub peak_force: f64,
}

/// Runs [`LqgRun`] of `l` on `road`.
pub fn simulate_lqg(
    sys: &StateSpace,
    l: &FullCarLqg,
    road: &FourTracks,
    periods: usize,
    theta0: f64,
    seed: u64,
) -> Result<LqgRun, StudyError> {
    use rideheight_control::sampled::{Policy, SampledOptions, SensedPlant, run_sampled};
    let (n, m) = (sys.n(), sys.m());
    let rd = road.dynamics();
    let nr = rd.a.nrows();
    let (a, g) = road_loop(sys, &rd, &Mat::zeros(m, n), &Mat::zeros(m, nr));
    let mut b = Mat::zeros(n + nr, m);
    b.view_mut((0, 0), (n, m)).copy_from(&sys.b);
    let force = &b * b.transpose() * 100.0;
    let noise = &g * &rd.w * g.transpose() + force;
    let mut c = Mat::zeros(l.plant.c.nrows(), n + nr);
    c.view_mut((0, 0), (l.plant.c.nrows(), n)).copy_from(&l.plant.c);
    let truth = SensedPlant {
        a,
        b,
        noise: Some((&noise + noise.transpose()) * 0.5),
        c,
        d: l.plant.d.clone(),
        sigma: l.plant.sigma.clone(),
    };
    let mut x0 = vec![0.0; n + nr];
    x0[sys.state_index("pitch")?] = theta0;
    let run = run_sampled(
        &truth,
        Policy::Lqg(&l.design),
        &SampledOptions {
            h: l.h,
            tau: l.tau,
            periods,
            u_min: vec![f64::NEG_INFINITY; m],
            u_max: vec![f64::INFINITY; m],
            seed,
        },
        &x0,
    )?;
    let skip = ((1.0 / l.h).round() as usize).min(periods.saturating_sub(1));
    let y = &sys.c * run.x.rows(0, n);
    let rms = sys
        .outputs
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let v: f64 = (skip..periods).map(|k| y[(i, k)].powi(2)).sum::<f64>() / (periods - skip) as f64;
            (s.name.clone(), s.unit.clone(), v.sqrt())
        })
        .collect();
    Ok(LqgRun {
        periods,
        seed,
        theta0,
        rms,
        peak_force: run.u.amax(),
    })
}
