//! Stationary analysis: Lyapunov against seeded Monte Carlo, unbounded variance on the
//! paper's undamped tyres, and the passive car.

use rideheight_control::{Weights, design_lqr_feedforward};
use rideheight_study::analysis::{analyze, monte_carlo, monte_carlo_weighted, passive};
use rideheight_vehicle::road::RoadModel;
use rideheight_vehicle::{HalfCarParams, model, road_filter};

fn passive_car() -> HalfCarParams {
    let mut p = HalfCarParams::march_83c();
    p.k_sf = 10000.0 * 4.4482216152605 / 0.0254; // 10 000 lbf/in, as the 1980s cars ran
    p.k_sr = p.k_sf;
    p.c_sf = 5000.0;
    p.c_sr = 5000.0;
    p.ride_height = Some(0.02);
    p
}

#[test]
fn lyapunov_agrees_with_monte_carlo() {
    let p = passive_car();
    let s = model(&p);
    let ad = road_filter(&p);
    let w = Weights::rho(1e6, 2, 2);
    let reg = design_lqr_feedforward(&s, &ad, &w).unwrap();
    assert!(reg.riccati.as_ref().unwrap().closed_loop_asymptotically_stable);
    let a = analyze(&p, &s, &reg, "rho 1e6", Some(&w), &RoadModel::paper(p.road_pole, 0.01)).unwrap();
    // 8 seeded runs of 100 s at 1 ms each; the sample RMS must lie within 4 standard errors
    // of the exact stationary value (the standard error is measured from the runs).
    let mc = monte_carlo(&p, &s, &reg, &RoadModel::paper(p.road_pole, 0.01), 8, 100.0, 1e-3, 11).unwrap();
    for (name, mean, se) in mc {
        let exact = a.value(&name).unwrap();
        assert!(se > 0.0 && se < 0.1 * exact, "{name}: standard error {se:e}");
        assert!(
            (mean - exact).abs() <= 4.0 * se,
            "{name}: Monte Carlo {mean:e} ± {se:e} vs Lyapunov {exact:e}"
        );
    }
    // Floor contact: the Gaussian tail at the static ride height, a number in (0, 1).
    let pc = a.value("floor_contact_probability").unwrap();
    assert!(pc > 0.0 && pc < 1.0);
    // Every quantity the exact analysis gives (RMS values, powers, floor contact, the cost),
    // each against its own Monte Carlo estimate.
    let all = monte_carlo_weighted(
        &p,
        &s,
        &reg,
        &RoadModel::paper(p.road_pole, 0.01),
        Some(&w),
        8,
        100.0,
        1e-3,
        11,
    )
    .unwrap();
    let names: Vec<&str> = all.iter().map(|r| r.0.as_str()).collect();
    for q in a.quantities.iter().filter(|q| q.value.is_some()) {
        assert!(
            names.contains(&q.name.as_str()),
            "{} has no Monte Carlo estimate",
            q.name
        );
    }
    for (name, mean, se) in all {
        let exact = a.value(&name).unwrap();
        assert!(
            se > 0.0 && se < 0.2 * exact.abs(),
            "{name}: standard error {se:e} of {exact:e}"
        );
        assert!(
            (mean - exact).abs() <= 4.0 * se,
            "{name}: Monte Carlo {mean:e} ± {se:e} vs Lyapunov {exact:e}"
        );
    }
}

#[test]
fn undamped_tyres_make_tyre_quantities_unbounded_and_say_why() {
    let p = HalfCarParams::march_83c();
    let s = model(&p);
    let ad = road_filter(&p);
    let w = Weights::rho(1e6, 2, 2);
    let reg = design_lqr_feedforward(&s, &ad, &w).unwrap();
    let a = analyze(&p, &s, &reg, "rho 1e6", Some(&w), &RoadModel::paper(p.road_pole, 0.01)).unwrap();
    for (name, state) in [
        ("rms_suspension_travel_front", "x1"),
        ("rms_dynamic_tyre_load_rear", "x5"),
        ("rms_suspension_rate_front", "x1"),
    ] {
        let q = a.quantities.iter().find(|q| q.name == name).unwrap();
        assert!(q.value.is_none(), "{name} must be unbounded");
        let why = q.unbounded_because.as_ref().unwrap();
        assert!(why.contains("26.19 Hz") && why.contains(state), "{name}: {why}");
    }
    // The chassis does not see the road at all: zero variance, exactly.
    assert_eq!(a.value("rms_cpdp"), Some(0.0));
    assert_eq!(a.value("rms_pitch"), Some(0.0));
    assert_eq!(a.value("expected_cost"), Some(0.0));
    // The force is identically zero on this road (the chassis never moves), so it does no
    // work although the stroke rate has no stationary variance.
    assert_eq!(a.value("rms_actuator_force_front"), Some(0.0));
    assert_eq!(a.value("mean_abs_power_front"), Some(0.0));
    assert_eq!(a.value("mean_net_power_front"), Some(0.0));
}

#[test]
fn passive_car_is_a_design_of_its_own() {
    let p = passive_car();
    let s = model(&p);
    let a = analyze(
        &p,
        &s,
        &passive(&s),
        "passive",
        None,
        &RoadModel::paper(p.road_pole, 0.01),
    )
    .unwrap();
    assert_eq!(a.value("rms_actuator_force_front"), Some(0.0));
    assert!(a.value("rms_cpdp").unwrap() > 0.0);
    // Twice the road, twice the RMS (linearity).
    let b = analyze(
        &p,
        &s,
        &passive(&s),
        "passive",
        None,
        &RoadModel::paper(p.road_pole, 0.02),
    )
    .unwrap();
    let (r1, r2) = (a.value("rms_pitch").unwrap(), b.value("rms_pitch").unwrap());
    assert!((r2 / r1 - 2.0).abs() < 1e-12);
}

#[test]
fn actuator_lag_adds_two_states_and_tends_to_the_ideal_actuator() {
    let ideal = passive_car();
    let w = Weights::rho(1e6, 2, 2);
    let value = |p: &HalfCarParams, name: &str| {
        let s = model(p);
        let ad = road_filter(p);
        let reg = design_lqr_feedforward(&s, &ad, &w).unwrap();
        (
            s.n(),
            analyze(p, &s, &reg, "x", Some(&w), &RoadModel::paper(p.road_pole, 0.01))
                .unwrap()
                .value(name)
                .unwrap(),
        )
    };
    let (n0, c0) = value(&ideal, "rms_cpdp");
    let mut fast = ideal.clone();
    fast.actuator_bandwidth = Some(2.0 * std::f64::consts::PI * 1e4);
    let (n1, c1) = value(&fast, "rms_cpdp");
    assert_eq!((n0, n1), (8, 10));
    assert!(
        (c1 / c0 - 1.0).abs() < 1e-3,
        "10 kHz actuators behave as ideal ones: {c1} vs {c0}"
    );
    let mut slow = ideal.clone();
    slow.actuator_bandwidth = Some(2.0 * std::f64::consts::PI * 1.0);
    let (_, f_slow) = value(&slow, "rms_actuator_force_front");
    assert!(f_slow.is_finite());
}

#[test]
fn rear_delay_through_pade_converges_with_order() {
    let p = passive_car();
    let s = model(&p);
    let ad = road_filter(&p);
    let w = Weights::rho(1e6, 2, 2);
    let reg = design_lqr_feedforward(&s, &ad, &w).unwrap();
    let tau = p.wheelbase() / p.speed;
    let base = RoadModel::paper(p.road_pole, 0.01);
    let indep = analyze(&p, &s, &reg, "x", Some(&w), &base).unwrap();
    let pitch = |order: usize| {
        analyze(&p, &s, &reg, "x", Some(&w), &base.clone().with_rear_delay(tau, order))
            .unwrap()
            .value("rms_pitch")
            .unwrap()
    };
    let (p2, p3, p4) = (pitch(2), pitch(3), pitch(4));
    // Orders 3 and 4 agree far better than 2 and 3: the approximation converges.
    assert!((p3 - p4).abs() < 0.2 * (p2 - p3).abs().max(1e-12), "{p2} {p3} {p4}");
    assert!((p3 - p4).abs() < 1e-3 * p4);
    // One track seen twice is not two independent tracks (0.6 % more pitch here: with a
    // 27 ms delay the two inputs decorrelate above a few hertz, where pitch responds).
    assert!((p4 / indep.value("rms_pitch").unwrap() - 1.0).abs() > 1e-3);
}

#[test]
fn tyre_damping_makes_the_regulator_stabilizing_and_the_damper_force_unbounded() {
    let mut p = HalfCarParams::march_83c();
    p.c_tf = 1500.0;
    p.c_tr = 1500.0;
    let s = model(&p);
    let ad = road_filter(&p);
    let w = Weights::rho(1e6, 2, 2);
    let reg = design_lqr_feedforward(&s, &ad, &w).unwrap();
    // The tyre modes are still unseen by the cost, but now damped: a stabilizing solution.
    assert_eq!(
        reg.riccati.as_ref().unwrap().kind,
        rideheight_equations::SolutionKind::Stabilizing
    );
    assert!(reg.riccati.as_ref().unwrap().closed_loop_asymptotically_stable);
    let a = analyze(&p, &s, &reg, "x", Some(&w), &RoadModel::paper(p.road_pole, 0.01)).unwrap();
    assert!(
        a.value("rms_suspension_travel_front").unwrap() > 0.0,
        "stroke is bounded now"
    );
    let q = a
        .quantities
        .iter()
        .find(|q| q.name == "rms_dynamic_tyre_load_front")
        .unwrap();
    assert!(q.value.is_none() && q.unbounded_because.as_ref().unwrap().contains("white"));
    // The chassis still does not see the road.
    assert!(a.value("rms_cpdp").unwrap() < 1e-12);
}

#[test]
fn tyre_damping_decays_the_wheel_hop_after_a_step() {
    let mut p = HalfCarParams::march_83c();
    p.c_tf = 1500.0;
    p.c_tr = 1500.0;
    let s = model(&p);
    let ad = road_filter(&p);
    let reg = design_lqr_feedforward(&s, &ad, &Weights::rho(1e6, 2, 2)).unwrap();
    let r = rideheight_study::scenario::run(
        &s,
        &ad,
        &reg,
        &rideheight_study::scenario::Scenario::RoadStep {
            height: 0.0254,
            delay: 0.027,
        },
        2.0,
        1e-4,
    )
    .unwrap();
    let last = r.x.ncols() - 1;
    assert!(
        (r.x[(0, last)] - 0.0254).abs() < 1e-4,
        "the wheel settles on the step: {}",
        r.x[(0, last)]
    );
    assert!(r.y.row(0).amax() < 1e-12, "CPDP untouched");
}
