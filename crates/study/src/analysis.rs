//! Stationary stochastic analysis of one design on the paper's random road, exactly, by
//! Lyapunov equation ([`rideheight_control::stochastic`]), with a seeded Monte Carlo
//! cross-check.
//!
//! The road ([`RoadModel`]) is a first-order filtered white noise per track: the paper's
//! (with `W = 2·a·rms²`, two independent tracks) or an ISO 8608 class, whose rear wheels may
//! follow the front's track through a Padé delay and whose heights may be enveloped by the
//! tyre's contact patch: states `x_r' = A_r·x_r + G_r·r`, heights `w = R·x_r`. The design made
//! for that road ([`design_for_road`]: (28) with the road's own model) gives `u = −F1·x −
//! F2·x_r`, and the closed loop `z = [x; x_r]`, `z' = [[A − B·F1, E·R + E_rate·R·A_r − B·F2],
//! [0, A_r]]·z + [E_rate·R·G_r; G_r]·r` gives RMS values of the chassis outputs, suspension
//! travel (actuator stroke), dynamic tyre load (its spring part `k·(w − x_u)` and, with tyre
//! damping, the whole `k·(w − x_u) + c·(ẇ − ẋ_u)`), actuator forces (applied, and commanded
//! where the actuators lag), passive spring and damper forces, the mean actuator power, the
//! expected cost `J = E{yᵀQy + uᵀRu}` with `u` the command the regulator weighs, and — with a
//! static ride height — the probability that the floor touches the track (Gaussian) and the
//! expected rate of touches (Rice's formula, S. O. Rice, "Mathematical analysis of random
//! noise", Bell Syst. Tech. J. 23 (1944) §3.3: `ν = σ_ẏ/(2π·σ_y)·exp(−h²/(2σ_y²))`).

use crate::StudyError;
use rayon::prelude::*;
use rideheight_control::stochastic::{Stationary, gaussian_tail, mean_abs_product, output_covariance};
use rideheight_control::{
    ControlError, Mat, Regulator, StateSpace, UnknownSignal, Weights, design_lqr_feedforward_model,
};
use rideheight_vehicle::HalfCarParams;
use rideheight_vehicle::halfcar::{CPDP_OUTPUT, PITCH_OUTPUT, suspension_travel_rows, suspension_velocity_rows};
use rideheight_vehicle::road::RoadModel;
use serde::Serialize;

/// One stationary quantity: its RMS (or mean), or why it has none.
#[derive(Clone, Debug, Serialize)]
pub struct Quantity {
    /// Name, e.g. `rms_cpdp`.
    pub name: String,
    /// Unit.
    pub unit: String,
    /// The value, if bounded.
    pub value: Option<f64>,
    /// Why it is unbounded, if it is.
    pub unbounded_because: Option<String>,
}

/// The stationary statistics of one design.
#[derive(Clone, Debug, Serialize)]
pub struct Analysis {
    /// What was analysed.
    pub design: String,
    /// The road.
    pub road: String,
    /// Road RMS (m).
    pub road_rms: f64,
    /// Which wheel tracks the road has ([`RoadModel::tracks`]).
    pub tracks: String,
    /// The quantities.
    pub quantities: Vec<Quantity>,
    /// Things the user should know about the design (e.g. forces negligible against the
    /// passive forces: the "active" car is the passive one).
    pub warnings: Vec<String>,
}

impl Analysis {
    /// A quantity's value by name.
    pub fn value(&self, name: &str) -> Option<f64> {
        self.quantities.iter().find(|q| q.name == name).and_then(|q| q.value)
    }
}

/// Designs the regulator for the road analysed: (27) for `F1`, and (28) with the road's own
/// disturbance model `x_r' = A_r·x_r + G_r·r`, `w = R·x_r` for `F2`
/// ([`design_lqr_feedforward_model`]). For independent tracks `R = I` and this is the paper's
/// design with `A_d = −a·I`; for a rear track that follows the front's, `F2` acts on the
/// front track and the Padé states, optimal for one track seen twice.
pub fn design_for_road(sys: &StateSpace, road: &RoadModel, w: &Weights) -> Result<Regulator, StudyError> {
    let rd = road.dynamics();
    Ok(design_lqr_feedforward_model(sys, &rd.a, &rd.r, w)?)
}

/// The regulator's feedforward as a gain on the road's states `x_r`: `F2` itself where it
/// was designed for this road's model ([`design_for_road`]); `F2·R` where it was designed on
/// the road heights (the paper's `w = x_d`, e.g. [`rideheight_vehicle::road_filter`]) and is
/// applied to a road with another model (a design that ignores the delay, analysed on the
/// road that has it).
pub fn feedforward_on_road(reg: &Regulator, rd: &rideheight_vehicle::road::RoadDynamics) -> Result<Mat, StudyError> {
    let (m, nr) = (reg.f2.nrows(), rd.a.nrows());
    if reg.f2.ncols() == nr && reg.disturbance_output == rd.r && reg.disturbance_dynamics == rd.a {
        return Ok(reg.f2.clone());
    }
    let heights = reg.disturbance_output.nrows();
    if reg.f2.ncols() == heights && reg.disturbance_output == Mat::identity(heights, heights) && rd.r.nrows() == heights
    {
        return Ok(&reg.f2 * &rd.r);
    }
    Err(ControlError::Invalid {
        what: "regulator feedforward".into(),
        value: format!(
            "F2 is {m}×{} on a disturbance model of {} states",
            reg.f2.ncols(),
            reg.disturbance_dynamics.nrows()
        ),
        allowed: format!("a design for this road ({nr} states: analysis::design_for_road) or on the road heights"),
    }
    .into())
}

/// The closed loop with the road: `(A_z, G, W, R, F2_r)` for `z = [x; x_r]`,
/// `z' = [[A − B·F1, E·R + E_rate·R·A_r − B·F2_r], [0, A_r]]·z + [E_rate·R·G_r; G_r]·r`, where
/// `R` maps the road states to the heights under the axles and `F2_r` is the feedforward on
/// the road states ([`feedforward_on_road`]).
pub fn closed_loop_with_road(
    sys: &StateSpace,
    reg: &Regulator,
    road: &RoadModel,
) -> Result<(Mat, Mat, Mat, Mat, Mat), StudyError> {
    let rd = road.dynamics();
    let ff = feedforward_on_road(reg, &rd)?;
    let (n, nr, q) = (sys.n(), rd.a.nrows(), rd.g.ncols());
    let mut az = Mat::zeros(n + nr, n + nr);
    az.view_mut((0, 0), (n, n)).copy_from(&(&sys.a - &sys.b * &reg.f1));
    // Road heights R·x_r; their rates R·(A_r·x_r + G_r·r) drive tyre dampers (E_rate).
    az.view_mut((0, n), (n, nr))
        .copy_from(&(&sys.e * &rd.r - &sys.b * &ff + &sys.e_rate * &rd.r * &rd.a));
    az.view_mut((n, n), (nr, nr)).copy_from(&rd.a);
    let mut g = Mat::zeros(n + nr, q);
    g.view_mut((0, 0), (n, q)).copy_from(&(&sys.e_rate * &rd.r * &rd.g));
    g.view_mut((n, 0), (nr, q)).copy_from(&rd.g);
    Ok((az, g, rd.w, rd.r, ff))
}

/// One analysed output: name, unit, its row over `z = [x; x_r]`, and its direct white-noise
/// part (a row over `r`; nonzero only where a damper passes the raw road velocity).
struct Row {
    name: &'static str,
    unit: &'static str,
    c: Mat,
    white: Mat,
}

/// Output rows over `[x; x_r]` for the analysed quantities.
fn rows(
    p: &HalfCarParams,
    sys: &StateSpace,
    reg: &Regulator,
    rd: &rideheight_vehicle::road::RoadDynamics,
    ff: &Mat,
) -> Result<Vec<Row>, UnknownSignal> {
    let n = sys.n();
    let nr = rd.a.nrows();
    let q = rd.g.ncols();
    let road_out = &rd.r;
    let ext = |r: Mat| {
        let mut m = Mat::zeros(1, n + nr);
        m.view_mut((0, 0), (1, r.ncols())).copy_from(&r);
        m
    };
    let row = |name, unit, c| Row {
        name,
        unit,
        c,
        white: Mat::zeros(1, q),
    };
    let (sf, sr) = suspension_travel_rows(p);
    let (vf, vr) = suspension_velocity_rows(p);
    use rideheight_vehicle::halfcar::{
        FRONT_UNSPRUNG_STATE, HEAVE_RATE_STATE, PITCH_RATE_STATE, REAR_UNSPRUNG_STATE, UNSPRUNG_RATE_STATES,
        actuator_state,
    };
    let unsprung = [
        sys.state_index(FRONT_UNSPRUNG_STATE)?,
        sys.state_index(REAR_UNSPRUNG_STATE)?,
    ];
    let unsprung_rate = [
        sys.state_index(UNSPRUNG_RATE_STATES[0])?,
        sys.state_index(UNSPRUNG_RATE_STATES[1])?,
    ];
    let lag = if p.actuator_bandwidth.is_some() {
        Some([
            sys.state_index(&actuator_state(0))?,
            sys.state_index(&actuator_state(1))?,
        ])
    } else {
        None
    };
    let (heave_rate, pitch_rate) = (sys.state_index(HEAVE_RATE_STATE)?, sys.state_index(PITCH_RATE_STATE)?);
    // Tyre load, spring part k·(w − x_u), and with the damper c·(ẇ − ẋ_u), ẇ = R·(A_r·x_r + G_r·r).
    let tyre = |axle: usize, with_damper: bool| {
        let (k, c, xu, vu) = if axle == 0 {
            (p.k_f, p.c_tf, unsprung[0], unsprung_rate[0])
        } else {
            (p.k_r, p.c_tr, unsprung[1], unsprung_rate[1])
        };
        let mut m = Mat::zeros(1, n + nr);
        m[(0, xu)] = -k;
        let mut road = road_out.rows(axle, 1) * k;
        let mut white = Mat::zeros(1, q);
        if with_damper {
            m[(0, vu)] = -c;
            road += road_out.rows(axle, 1) * &rd.a * c;
            white = road_out.rows(axle, 1) * &rd.g * c;
        }
        m.view_mut((0, n), (1, nr)).copy_from(&road);
        (m, white)
    };
    // The force the actuator applies: a state behind a lag, or the command −F1·x − F2·x_r.
    let command = |i: usize| {
        let mut m = Mat::zeros(1, n + nr);
        for j in 0..n {
            m[(0, j)] = -reg.f1[(i, j)];
        }
        m.view_mut((0, n), (1, nr)).copy_from(&(-ff.rows(i, 1)));
        m
    };
    let force = |i: usize| match lag {
        Some(states) => {
            let mut m = Mat::zeros(1, n + nr);
            m[(0, states[i])] = 1.0;
            m
        }
        None => command(i),
    };
    let mut cpdp_rate = Mat::zeros(1, n + nr);
    cpdp_rate[(0, heave_rate)] = 1.0;
    cpdp_rate[(0, pitch_rate)] = -p.d();
    let mut out = vec![
        row(
            "cpdp",
            "m",
            ext(sys.c.rows(sys.output_index(CPDP_OUTPUT)?, 1).into_owned()),
        ),
        row(
            "pitch",
            "rad",
            ext(sys.c.rows(sys.output_index(PITCH_OUTPUT)?, 1).into_owned()),
        ),
        row("suspension_travel_front", "m", ext(sf.clone())),
        row("suspension_travel_rear", "m", ext(sr.clone())),
    ];
    for (axle, name, spring) in [
        (0, "dynamic_tyre_load_front", "dynamic_tyre_load_spring_front"),
        (1, "dynamic_tyre_load_rear", "dynamic_tyre_load_spring_rear"),
    ] {
        let damped = if axle == 0 { p.c_tf > 0.0 } else { p.c_tr > 0.0 };
        let (c, white) = tyre(axle, damped);
        out.push(Row {
            name,
            unit: "N",
            c,
            white,
        });
        if damped {
            out.push(row(spring, "N", tyre(axle, false).0));
        }
    }
    out.push(row("actuator_force_front", "N", force(0)));
    out.push(row("actuator_force_rear", "N", force(1)));
    out.push(row("suspension_rate_front", "m/s", ext(vf.clone())));
    out.push(row("suspension_rate_rear", "m/s", ext(vr.clone())));
    out.push(row("cpdp_rate", "m/s", cpdp_rate));
    if p.actuator_bandwidth.is_some() {
        out.push(row("actuator_command_front", "N", command(0)));
        out.push(row("actuator_command_rear", "N", command(1)));
    }
    if p.has_passive_suspension() {
        // In the actuator's sign convention the passive elements add −k_s·s − c_s·ṡ.
        out.push(row("passive_force_front", "N", ext(-(&sf * p.k_sf) - &vf * p.c_sf)));
        out.push(row("passive_force_rear", "N", ext(-(&sr * p.k_sr) - &vr * p.c_sr)));
    }
    Ok(out)
}

fn why(modes: &[rideheight_equations::Mode], states: &[String]) -> String {
    let list: Vec<String> = modes
        .iter()
        .filter(|m| m.im >= 0.0)
        .map(|m| {
            let st: Vec<String> = m
                .states
                .iter()
                .map(|(i, _)| states.get(*i).cloned().unwrap_or_else(|| format!("x{}", i + 1)))
                .collect();
            let value = if m.im == 0.0 {
                format!("{:.4e}", m.re + 0.0)
            } else {
                format!("{:.4e} ± {:.4e}i", m.re + 0.0, m.im)
            };
            format!(
                "λ = {value} ({:.2} Hz, damping {:.2e}) in {}",
                m.frequency_hz,
                m.damping_ratio + 0.0,
                st.join(", ")
            )
        })
        .collect();
    format!(
        "the road excites modes that this quantity sees and that are not asymptotically stable: {}",
        list.join("; ")
    )
}

fn modes_text(modes: &[rideheight_equations::Mode], states: &[String]) -> String {
    let w = why(modes, states);
    w.split_once(": ").map_or(w.clone(), |(_, l)| l.to_string())
}

fn unstable_why(modes: &[rideheight_equations::Mode], states: &[String]) -> String {
    format!(
        "the car is not stable here: it has modes that this quantity sees and that are not asymptotically stable ({}); the road does not excite them, but any initial offset or disturbance the model leaves out persists or grows without bound, so there is no stationary value",
        modes_text(modes, states)
    )
}

/// Analyses one design `reg` on `road` (`w`: the weights of the cost `J`; `None` for a car
/// without a cost, e.g. the passive one). The regulator's feedforward must be for this road or
/// on the road heights ([`feedforward_on_road`]).
pub fn analyze(
    p: &HalfCarParams,
    sys: &StateSpace,
    reg: &Regulator,
    label: &str,
    w: Option<&Weights>,
    road: &RoadModel,
) -> Result<Analysis, StudyError> {
    let (az, g, wn, _, ff) = closed_loop_with_road(sys, reg, road)?;
    let rd = road.dynamics();
    // The states as the reasons name them: `x1 front unsprung mass displacement (m)`.
    let mut names: Vec<String> = sys
        .states
        .iter()
        .map(|s| format!("{} {} ({})", s.name, s.description, s.unit))
        .collect();
    names.extend((0..rd.a.nrows()).map(|i| format!("road state {}", i + 1)));
    let rs = rows(p, sys, reg, &rd, &ff)?;
    let mut qs = Vec::new();
    let mut var = std::collections::HashMap::new();
    // Fast path: a Hurwitz closed loop has one stationary covariance P for every output
    // (one Lyapunov solve); otherwise each output is reduced to its minimal part.
    let tol = 1e2 * (az.nrows() as f64) * f64::EPSILON * az.norm();
    let full = {
        let q = &g * &wn * g.transpose();
        rideheight_equations::lyapunov_if_stable(&az, &((&q + q.transpose()) * 0.5), tol)?.map(|s| s.x)
    };
    let cov = |c: &Mat| -> Result<Stationary, StudyError> {
        Ok(match &full {
            Some(pm) => Stationary::Bounded(c * pm * c.transpose()),
            None => output_covariance(&az, &g, &wn, c)?,
        })
    };
    let unbounded = |name: String, unit: &str, because: String| Quantity {
        name,
        unit: unit.into(),
        value: None,
        unbounded_because: Some(because),
    };
    for r in &rs {
        let name = format!("rms_{}", r.name);
        if r.white.iter().any(|v| *v != 0.0) {
            // c·(ẇ − ẋ_u) with ẇ containing the white noise that drives a first-order road
            // filter: the damper force has no stationary variance.
            qs.push(unbounded(name, r.unit, "the tyre damper passes the road velocity, which is white noise for a first-order road filter (the force has infinite variance; its spring part, rms_dynamic_tyre_load_spring_*, is finite; a band-limited road, the tyre's contact-patch enveloping, makes the whole load finite)".into()));
            continue;
        }
        let q = match cov(&r.c)? {
            Stationary::Bounded(m) => {
                var.insert(r.name, m[(0, 0)]);
                Quantity {
                    name,
                    unit: r.unit.into(),
                    value: Some(m[(0, 0)].max(0.0).sqrt()),
                    unbounded_because: None,
                }
            }
            Stationary::Unbounded(modes) => unbounded(name, r.unit, why(&modes, &names)),
            Stationary::Unstable(modes) => unbounded(name, r.unit, unstable_why(&modes, &names)),
        };
        qs.push(q);
    }
    let row_of = |name: &str| rs.iter().find(|r| r.name == name).map(|r| &r.c);
    // Mean actuator power per axle, E|F·ṡ| and E{F·ṡ}, from the joint covariance of the
    // applied force and the stroke rate; a force with zero variance (a passive car, or a
    // regulator with no gain on what the road excites) does no work: 0 exactly.
    for axle in ["front", "rear"] {
        let (fname, vname) = (format!("actuator_force_{axle}"), format!("suspension_rate_{axle}"));
        let (abs, net) = (format!("mean_abs_power_{axle}"), format!("mean_net_power_{axle}"));
        let watts = |name: String, v: f64| Quantity {
            name,
            unit: "W".into(),
            value: Some(v),
            unbounded_because: None,
        };
        if var.get(fname.as_str()) == Some(&0.0) {
            qs.push(watts(abs, 0.0));
            qs.push(watts(net, 0.0));
            continue;
        }
        let (Some(cf), Some(cv)) = (row_of(&fname), row_of(&vname)) else {
            continue;
        };
        let mut c2 = Mat::zeros(2, az.nrows());
        c2.row_mut(0).copy_from(&cf.row(0));
        c2.row_mut(1).copy_from(&cv.row(0));
        match cov(&c2)? {
            Stationary::Bounded(m) => {
                qs.push(watts(abs, mean_abs_product(m[(0, 0)], m[(0, 1)], m[(1, 1)])));
                qs.push(watts(net, m[(0, 1)]));
            }
            Stationary::Unbounded(modes) => {
                qs.push(unbounded(abs, "W", why(&modes, &names)));
                qs.push(unbounded(net, "W", why(&modes, &names)));
            }
            Stationary::Unstable(modes) => {
                qs.push(unbounded(abs, "W", unstable_why(&modes, &names)));
                qs.push(unbounded(net, "W", unstable_why(&modes, &names)));
            }
        }
    }
    // Expected cost J = E{yᵀQy + uᵀRu} (diagonal weights), with u the force the regulator
    // weighs: the command (with actuator lag the applied force is a state behind it).
    if let Some(w) = w {
        let (cf, cr) = if p.actuator_bandwidth.is_some() {
            ("actuator_command_front", "actuator_command_rear")
        } else {
            ("actuator_force_front", "actuator_force_rear")
        };
        let parts = [
            (var.get("cpdp"), w.q[0]),
            (var.get("pitch"), w.q[1]),
            (var.get(cf), w.r[0]),
            (var.get(cr), w.r[1]),
        ];
        let j = parts.iter().try_fold(0.0, |acc, (v, wt)| v.map(|v| acc + v * wt));
        qs.push(Quantity {
            name: "expected_cost".into(),
            unit: "(weighted)".into(),
            value: j,
            unbounded_because: if j.is_none() {
                Some("an output or force in the cost has no stationary variance".into())
            } else {
                None
            },
        });
    }
    // Floor contact.
    if let Some(h) = p.ride_height {
        match (var.get("cpdp"), var.get("cpdp_rate")) {
            (Some(&vy), vdy) => {
                let sy = vy.max(0.0).sqrt();
                qs.push(Quantity {
                    name: "floor_contact_probability".into(),
                    unit: "1".into(),
                    value: Some(gaussian_tail(h, sy)),
                    unbounded_because: None,
                });
                if let Some(&vd) = vdy {
                    let rate = if sy > 0.0 {
                        vd.max(0.0).sqrt() / (2.0 * std::f64::consts::PI * sy) * (-(h * h) / (2.0 * vy)).exp()
                    } else {
                        0.0
                    };
                    qs.push(Quantity {
                        name: "floor_contact_rate".into(),
                        unit: "1/s".into(),
                        value: Some(rate),
                        unbounded_because: None,
                    });
                }
            }
            _ => qs.push(Quantity {
                name: "floor_contact_probability".into(),
                unit: "1".into(),
                value: None,
                unbounded_because: Some("the c.p. displacement has no stationary variance".into()),
            }),
        }
    }
    let mut warnings = Vec::new();
    if w.is_some()
        && let Some(wn) = negligible_force_warning(&qs)
    {
        warnings.push(wn);
    }
    Ok(Analysis {
        design: label.into(),
        road: road.name.clone(),
        road_rms: road.rms(),
        tracks: road.tracks(),
        quantities: qs,
        warnings,
    })
}

/// Actuator forces below this fraction of the passive spring and damper forces (RMS, at both
/// axles) make a design indistinguishable from the passive car.
pub const NEGLIGIBLE_FORCE_RATIO: f64 = 0.01;

/// A warning when the actuators' RMS forces are below [`NEGLIGIBLE_FORCE_RATIO`] of the
/// passive forces at both axles.
fn negligible_force_warning(qs: &[Quantity]) -> Option<String> {
    let v = |n: &str| qs.iter().find(|q| q.name == n).and_then(|q| q.value);
    let (af, ar) = (v("rms_actuator_force_front")?, v("rms_actuator_force_rear")?);
    let (pf, pr) = (v("rms_passive_force_front")?, v("rms_passive_force_rear")?);
    (af < NEGLIGIBLE_FORCE_RATIO * pf && ar < NEGLIGIBLE_FORCE_RATIO * pr).then(|| {
        format!(
            "the actuator forces (RMS {af:.3e} N front, {ar:.3e} N rear) are negligible against the passive spring and damper forces (RMS {pf:.3e} N, {pr:.3e} N): this design is the passive car. The weights are per metre, radian and newton; weight the outputs far more, or state acceptable RMS values by Bryson's rule (Weights::bryson, `--bryson` on the command line)"
        )
    })
}

/// The passive car as a design of its own: no actuator force (`F1 = 0`, `F2 = 0`).
pub fn passive(sys: &StateSpace) -> Regulator {
    let (m, n) = (sys.m(), sys.n());
    let eig = rideheight_equations::eigenvalues(&sys.a).unwrap_or_default();
    Regulator {
        f1: Mat::zeros(m, n),
        f2: Mat::zeros(m, sys.e.ncols()),
        p11: Mat::zeros(n, n),
        p12: Mat::zeros(n, sys.e.ncols()),
        closed_loop_poles: eig,
        riccati: None,
        sylvester_residual: 0.0,
        disturbance_dynamics: Mat::zeros(sys.e.ncols(), sys.e.ncols()),
        disturbance_output: Mat::identity(sys.e.ncols(), sys.e.ncols()),
    }
}

/// Sample RMS of CPDP, pitch and front suspension travel from `runs` seeded simulations of
/// `duration` s at step `h` (in parallel, each after a 10 s burn-in from rest, streaming with
/// no stored trajectory: [`rideheight_control::sim::mean_squares`]); returns
/// `(name, mean RMS, standard error of the mean)` for each.
pub fn monte_carlo(
    p: &HalfCarParams,
    sys: &StateSpace,
    reg: &Regulator,
    road: &RoadModel,
    runs: usize,
    duration: f64,
    h: f64,
    seed: u64,
) -> Result<Vec<(String, f64, f64)>, StudyError> {
    let mut rows = monte_carlo_weighted(p, sys, reg, road, None, runs, duration, h, seed)?;
    rows.truncate(3);
    Ok(rows)
}

/// As [`monte_carlo`], for every quantity [`analyze`] computes: the RMS of each output row
/// with a finite variance (a tyre damper on a white-noise road velocity has none, and is
/// left out), the mean actuator power per axle `E|F·ṡ|` and `E{F·ṡ}` (mean over the samples
/// of the product), with a static `ride_height` the floor-contact probability (the fraction
/// of samples with the c.p. displacement above it) and rate (up-crossings of that level per
/// second), and — with weights `w` — the sample cost `J = q1·ȳ1² + q2·ȳ2² + r1·ū1² + r2·ū2²`
/// (mean squares over the run, `u` the command) as `expected_cost`; for each, its mean and
/// standard error over the runs. The simulation is the closed loop with the road sampled
/// exactly (the transition matrix `e^{A_z·h}` and the noise by its exact covariance over a
/// step, Van Loan: [`rideheight_control::Discretized`]), so the sample values converge to
/// the stationary ones with no discretization error (the crossing rate alone counts only
/// the crossings the samples see, a bias of order `h` times the level's mean crossing time).
/// A quantity the exact analysis finds unbounded has no limit; its sample value grows with
/// the run's length.
pub fn monte_carlo_weighted(
    p: &HalfCarParams,
    sys: &StateSpace,
    reg: &Regulator,
    road: &RoadModel,
    w: Option<&Weights>,
    runs: usize,
    duration: f64,
    h: f64,
    seed: u64,
) -> Result<Vec<(String, f64, f64)>, StudyError> {
    let (az, g, wn, _, ff) = closed_loop_with_road(sys, reg, road)?;
    let rd = road.dynamics();
    let nz = az.nrows();
    let q = &g * &wn * g.transpose();
    let d = rideheight_control::Discretized::new(&az, &Mat::zeros(nz, 0), h, Some(&((&q + q.transpose()) * 0.5)))?;
    // The rows with a finite variance: the first three in [`monte_carlo`]'s order.
    let rs: Vec<Row> = rows(p, sys, reg, &rd, &ff)?
        .into_iter()
        .filter(|r| r.white.iter().all(|v| *v == 0.0))
        .collect();
    let index = |n: &str| rs.iter().position(|r| r.name == n);
    let mut c = Mat::zeros(rs.len(), nz);
    for (i, r) in rs.iter().enumerate() {
        c.row_mut(i).copy_from(&r.c.row(0));
    }
    let cmd = |axle: &str| {
        if p.actuator_bandwidth.is_some() {
            index(&format!("actuator_command_{axle}"))
        } else {
            index(&format!("actuator_force_{axle}"))
        }
    };
    let power: Vec<(usize, usize)> = ["front", "rear"]
        .iter()
        .filter_map(|a| {
            Some((
                index(&format!("actuator_force_{a}"))?,
                index(&format!("suspension_rate_{a}"))?,
            ))
        })
        .collect();
    let floor = p.ride_height.zip(index("cpdp"));
    let steps = crate::scenario::step_count(duration, h)?;
    let burn = (10.0 / h).round() as usize;
    // Per run: the mean squares of every row, then the mean |F·ṡ| and F·ṡ of each axle, then
    // the samples above the floor level and its up-crossings.
    let per: Vec<Vec<f64>> = (0..runs)
        .into_par_iter()
        .map(|k| {
            let mut sq = vec![0.0; rs.len()];
            let mut pw = vec![0.0; 2 * power.len()];
            let (mut above, mut up, mut was_above) = (0usize, 0usize, None::<bool>);
            rideheight_control::sim::sample_outputs(&d, &vec![0.0; nz], burn, steps, &c, seed + k as u64, |y| {
                for (s, v) in sq.iter_mut().zip(y) {
                    *s += v * v;
                }
                for (j, &(fi, vi)) in power.iter().enumerate() {
                    let pj = y[fi] * y[vi];
                    pw[2 * j] += pj.abs();
                    pw[2 * j + 1] += pj;
                }
                if let Some((level, ci)) = floor {
                    let now = y[ci] > level;
                    above += usize::from(now);
                    up += usize::from(now && was_above == Some(false));
                    was_above = Some(now);
                }
            });
            let m = steps.max(1) as f64;
            let mut v: Vec<f64> = sq.iter().chain(&pw).map(|s| s / m).collect();
            v.push(above as f64 / m);
            v.push(up as f64 / (m * h));
            v
        })
        .collect();
    let stats = |v: Vec<f64>| {
        let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len().max(2) - 1) as f64;
        (mean, (var / v.len().max(1) as f64).sqrt())
    };
    let column = |i: usize, f: &dyn Fn(f64) -> f64| stats(per.iter().map(|r| f(r[i])).collect());
    let mut out: Vec<(String, f64, f64)> = rs
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let (m, se) = column(i, &f64::sqrt);
            (format!("rms_{}", r.name), m, se)
        })
        .collect();
    for (j, &(fi, _)) in power.iter().enumerate() {
        let axle = rs[fi].name.trim_start_matches("actuator_force_");
        for (k, what) in ["abs", "net"].iter().enumerate() {
            let (m, se) = column(rs.len() + 2 * j + k, &|x| x);
            out.push((format!("mean_{what}_power_{axle}"), m, se));
        }
    }
    if floor.is_some() {
        let base = rs.len() + 2 * power.len();
        for (k, name) in ["floor_contact_probability", "floor_contact_rate"].iter().enumerate() {
            let (m, se) = column(base + k, &|x| x);
            out.push((name.to_string(), m, se));
        }
    }
    if let (Some(w), Some(ic), Some(ip), Some(cf), Some(cr)) =
        (w, index("cpdp"), index("pitch"), cmd("front"), cmd("rear"))
    {
        let (m, se) = stats(
            per.iter()
                .map(|r| w.q[0] * r[ic] + w.q[1] * r[ip] + w.r[0] * r[cf] + w.r[1] * r[cr])
                .collect(),
        );
        out.push(("expected_cost".into(), m, se));
    }
    Ok(out)
}
