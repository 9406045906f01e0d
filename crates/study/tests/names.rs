//! The layers above the model find the pitch state by its name, not by its index: a model
//! without a state named `x7` is refused with the names it has.

use rideheight_control::{ControlError, Weights, design_lqr_feedforward};
use rideheight_study::nonlinear::run_nonlinear;
use rideheight_study::scenario::{Scenario, run};
use rideheight_vehicle::{HalfCarParams, model, road_filter};

#[test]
fn initial_pitch_needs_a_state_named_x7() {
    let p = HalfCarParams::march_83c();
    let mut s = model(&p);
    let ad = road_filter(&p);
    let reg = design_lqr_feedforward(&s, &ad, &Weights::rho(1e6, 2, 2)).unwrap();
    let sc = Scenario::InitialPitch { theta0: 0.1 };
    assert!(run(&s, &ad, &reg, &sc, 0.1, 1e-3).is_ok());
    s.states[6].name = "theta".into();
    let err = run(&s, &ad, &reg, &sc, 0.1, 1e-3).unwrap_err();
    assert!(matches!(err, ControlError::UnknownSignal(_)), "{err:?}");
    let msg = err.to_string();
    assert!(
        msg.contains("no state named \"x7\"") && msg.contains("x6, theta, x8"),
        "{msg}"
    );
    let err = run_nonlinear(&p, &s, &ad, &reg, &sc, 0.1, 1e-3).unwrap_err();
    assert!(err.to_string().contains("no state named \"x7\""), "{err}");
}

#[test]
fn renaming_the_pitch_state_moves_the_initial_condition() {
    // Swap the names of x7 and x8: the initial condition follows the name.
    let p = HalfCarParams::march_83c();
    let mut s = model(&p);
    let ad = road_filter(&p);
    let reg = design_lqr_feedforward(&s, &ad, &Weights::rho(1e6, 2, 2)).unwrap();
    s.states.swap(6, 7);
    let r = run(&s, &ad, &reg, &Scenario::InitialPitch { theta0: 0.1 }, 1e-3, 1e-3).unwrap();
    assert_eq!(r.x[(7, 0)], 0.1);
    assert_eq!(r.x[(6, 0)], 0.0);
}
