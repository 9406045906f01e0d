//! "Chassis mode" is a property of the car's model (the states it marks as chassis states and
//! the closed-loop mode's participation), not a frequency threshold: on the half-car it picks
//! exactly the poles below 100 rad/s that the paper's figure 12 shows, at every ρ.

use rideheight_control::{Weights, design_lqr_feedforward};
use rideheight_study::sweep::logspace;
use rideheight_vehicle::{HalfCarParams, model, printed_model, road_filter};

#[test]
fn chassis_modes_are_the_slow_ones_on_the_half_car() {
    let p = HalfCarParams::march_83c();
    let ad = road_filter(&p);
    for sys in [model(&p), printed_model()] {
        assert_eq!(sys.chassis_states(), [2, 3, 6, 7]);
        for rho in logspace(1e0, 1e9, 91) {
            let reg = design_lqr_feedforward(&sys, &ad, &Weights::rho(rho, 2, 2)).unwrap();
            let acl = &sys.a - &sys.b * &reg.f1;
            let flags = sys.chassis_flags(&acl, &reg.closed_loop_poles);
            assert_eq!(flags.len(), reg.closed_loop_poles.len());
            for (e, &chassis) in reg.closed_loop_poles.iter().zip(&flags) {
                assert_eq!(chassis, e.1.abs() < 100.0, "ρ = {rho:e}: pole {e:?}");
            }
            assert_eq!(flags.iter().filter(|&&c| c).count(), 4, "ρ = {rho:e}");
        }
    }
}

#[test]
fn the_open_loop_tyre_modes_are_not_chassis_modes() {
    let p = HalfCarParams::march_83c();
    let sys = model(&p);
    for m in sys.modes_of(&sys.a) {
        let tyre = (m.im.abs() - 164.56).abs() < 0.05;
        assert_eq!(sys.is_chassis_mode(&m), !tyre, "{m}");
    }
}
