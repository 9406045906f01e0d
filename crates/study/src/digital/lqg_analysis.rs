//! The analysis of an LQG design: margins, aero-stiffness robustness, loss, simulation.

use crate::StudyError;
use rayon::prelude::*;
use rideheight_control::Mat;
use rideheight_control::delay::DelayedPlant;
use rideheight_control::margins::{DiscreteController, Margins, closed_loop, discrete_loop, margins};
use rideheight_control::sampled::{Policy, SampledOptions, SampledRun, SensedPlant, run_sampled};
use rideheight_equations::{dlyap, spectral_radius};
use rideheight_vehicle::sensors::rows;
use rideheight_vehicle::{HalfCarParams, model};
use serde::Serialize;

use super::lqg_design::*;
use super::model::*;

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
pub(super) fn perturbed_loop(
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
pub(super) fn rms_of(y: &Mat, u: &Mat) -> Vec<f64> {
    vec![y[(0, 0)].sqrt(), y[(1, 1)].sqrt(), u[(0, 0)].sqrt(), u[(1, 1)].sqrt()]
}

/// The spectral radius of `a` without one eigenvalue near each of `skip` (within 1e-6).
pub(super) fn radius_excluding(a: &Mat, skip: &[[f64; 2]]) -> Result<f64, StudyError> {
    let mut eig = rideheight_equations::eigenvalues(a)?;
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
    let closed_loop_radius = spectral_radius(&acl)?;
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
    let (_, wd) = rideheight_equations::van_loan_noise(&d.plant.a, &d.plant.gwg, d.h)?;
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
        if spectral_radius(&a)? < 1.0 - 1e-9 {
            let s = dlyap(&a, &w)?.x;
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
        let s = dlyap(&acl, &w)?.x;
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
