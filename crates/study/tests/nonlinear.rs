//! The non-linear simulation: without limits it follows the linear closed loop; with them it
//! clips the force and engages the bump stops, and reports how long.

use rideheight_control::{Weights, design_lqr_feedforward};
use rideheight_study::nonlinear::run_nonlinear;
use rideheight_study::scenario::{Scenario, run};
use rideheight_vehicle::{HalfCarParams, model, road_filter};

#[test]
fn without_limits_it_matches_the_linear_closed_loop() {
    let p = HalfCarParams::march_83c();
    let s = model(&p);
    let ad = road_filter(&p);
    let reg = design_lqr_feedforward(&s, &ad, &Weights::rho(1e6, 2, 2)).unwrap();
    let sc = Scenario::InitialPitch { theta0: 0.1 };
    let lin = run(&s, &ad, &reg, &sc, 3.0, 1e-4).unwrap();
    let (nl, rep) = run_nonlinear(&p, &s, &ad, &reg, &sc, 3.0, 1e-4).unwrap();
    let diff = (&lin.y - &nl.y).amax();
    assert!(
        diff < 1e-3 * 0.1,
        "sampled feedback at 0.1 ms differs from continuous by {diff:e}"
    );
    assert_eq!(rep.time_saturated, [0.0, 0.0]);
    assert_eq!(rep.bump_stop_contacts, [0, 0]);
}

#[test]
fn force_limit_clips_and_is_reported() {
    let mut p = HalfCarParams::march_83c();
    p.force_limit = [Some(1000.0); 2];
    let s = model(&p);
    let ad = road_filter(&p);
    // ρ = 1e9 asks for 1.8 kN front and 3.2 kN rear at t = 0.
    let reg = design_lqr_feedforward(&s, &ad, &Weights::rho(1e9, 2, 2)).unwrap();
    let (r, rep) = run_nonlinear(&p, &s, &ad, &reg, &Scenario::InitialPitch { theta0: 0.1 }, 5.0, 1e-3).unwrap();
    assert!(rep.max_force[0] <= 1000.0 && rep.max_force[1] <= 1000.0);
    assert_eq!(rep.max_force[1], 1000.0);
    assert!(rep.time_saturated[1] > 0.0, "{rep:?}");
    // Still brings the pitch back (the limit is not so tight as to lose the car).
    assert!(r.y[(1, r.y.ncols() - 1)].abs() < 0.01);
}

#[test]
fn stroke_limit_engages_the_bump_stop() {
    let mut p = HalfCarParams::march_83c();
    p.stroke_limit = [Some(0.005); 2];
    let s = model(&p);
    let ad = road_filter(&p);
    let reg = design_lqr_feedforward(&s, &ad, &Weights::rho(1e6, 2, 2)).unwrap();
    let sc = Scenario::RoadBump {
        height: 0.0254,
        duration: 0.05,
        delay: 0.027,
    };
    let (_, rep) = run_nonlinear(&p, &s, &ad, &reg, &sc, 1.0, 1e-4).unwrap();
    assert!(rep.bump_stop_contacts[0] >= 1 && rep.bump_stop_time[0] > 0.0, "{rep:?}");
    // The bump stop holds the stroke near the limit: far less than the 1 in bump's travel.
    assert!(rep.max_stroke[0] < 0.0254, "{rep:?}");
}
