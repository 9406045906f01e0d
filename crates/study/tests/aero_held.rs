//! The active car about a held set point (`rideheight_study::aero::held`): with a deliberately
//! wrong feedforward (the controller's map scaled by 0.9, through its air density: the
//! downforce is proportional to ρ), the regulator alone keeps the steady ride-height error of
//! the closed form `Δx = −(A − B·F)⁻¹·B·d` (the static gain of the closed loop to the force
//! error `d`), and with integral action the error goes to zero; the augmented closed loop is
//! stable at its design speed.

use rideheight_control::Mat;
use rideheight_study::aero::held::{FeedforwardTable, GainLaw, Hold, Loop, closed_loop_matrix, design, held_trim};
use rideheight_study::aero::stability::{DEFAULT_BRYSON, DesignModel};
use rideheight_vehicle::aero::GroundEffectCar;
use rideheight_vehicle::aero::linearise::linearise;

const V: f64 = 60.0;

/// The set point: the passive trim's ride heights at 60 m/s (held there, the true feedforward
/// is small; the controller's is off by 10 % of the downforce the springs would carry).
fn set_point(car: &GroundEffectCar) -> [f64; 2] {
    rideheight_study::aero::held::reference_trim(car, Hold::Trim, V)
        .unwrap()
        .ride_height
}

fn wrong(car: &GroundEffectCar) -> GroundEffectCar {
    let mut c = car.clone();
    c.air_density *= 0.9;
    c
}

/// Runs the truth car for `secs` from the controller's reference; returns the final ride
/// heights and the largest deviation over the last second.
fn settle(car: &GroundEffectCar, integral: Option<f64>, secs: f64) -> ([f64; 2], f64) {
    let ctl = wrong(car);
    let sp = set_point(car);
    let hold = Hold::SetPoint(sp);
    let table = FeedforwardTable::new(&ctl, hold, &[V]).unwrap();
    let td = held_trim(&ctl, sp, V).unwrap();
    let g = design(&ctl, &td, DEFAULT_BRYSON, DesignModel::QuasiSteady, integral).unwrap();
    let law = GainLaw::fixed(car, &td, &g);
    let lp = Loop {
        car,
        table: Some(&table),
        gains: Some(&law),
        road: None,
    };
    let h = 5e-4;
    let n = (secs / h) as usize;
    let mut last = Vec::new();
    let end = lp.simulate(&td.x, [0.0; 2], td.flow, h, n, &|_| V, &mut |s| {
        if s.i + (1.0 / h) as usize >= n {
            last.push(s.ride_height);
        }
    });
    assert_eq!(end.steps, n, "the run stayed finite");
    let fin = *last.last().unwrap();
    let spread = last
        .iter()
        .map(|r| (r[0] - fin[0]).abs().max((r[1] - fin[1]).abs()))
        .fold(0.0, f64::max);
    (fin, spread)
}

#[test]
fn without_integral_the_error_is_the_closed_loops_static_gain() {
    let car = GroundEffectCar::ground_effect();
    let ctl = wrong(&car);
    let sp = set_point(&car);
    let truth = held_trim(&car, sp, V).unwrap();
    let believed = held_trim(&ctl, sp, V).unwrap();
    let g = design(&ctl, &believed, DEFAULT_BRYSON, DesignModel::QuasiSteady, None).unwrap();
    // The closed form on the true car's linear model at its held trim.
    let lin = linearise(&car, &truth, true);
    let f = g.over(&lin.sys);
    let n = lin.sys.n();
    let du = Mat::from_column_slice(
        2,
        1,
        &[
            believed.actuator_force[0] - truth.actuator_force[0],
            believed.actuator_force[1] - truth.actuator_force[1],
        ],
    );
    let dx_ref = Mat::from_fn(n, 1, |i, _| believed.x[i] - truth.x[i]);
    let d = du + &f * dx_ref;
    let acl = &lin.sys.a - &lin.sys.b * &f;
    let dx = -(acl.lu().solve(&(&lin.sys.b * d)).unwrap());
    let (lf, lr) = (car.car.l_f, car.car.l_r);
    let (z, th) = (dx[(2, 0)], dx[(6, 0)]);
    let closed = [z + lf * th, z - lr * th];
    let (h, spread) = settle(&car, None, 8.0);
    let err = [h[0] - sp[0], h[1] - sp[1]];
    println!(
        "feedforward error {:.1} N, {:.1} N; steady error {:.4} mm, {:.4} mm; closed form {:.4} mm, {:.4} mm",
        believed.actuator_force[0] - truth.actuator_force[0],
        believed.actuator_force[1] - truth.actuator_force[1],
        err[0] * 1e3,
        err[1] * 1e3,
        closed[0] * 1e3,
        closed[1] * 1e3
    );
    let scale = closed[0].abs().max(closed[1].abs());
    assert!(scale > 1e-5, "a 10 % map error leaves an error above 10 µm: {scale:e}");
    assert!(spread < 1e-3 * scale, "settled: {spread:e} m over the last second");
    for i in 0..2 {
        // Linear to second order in the error: within 3 % of the largest error.
        assert!(
            (err[i] - closed[i]).abs() < 0.03 * scale,
            "axle {i}: {:e} m against the closed form {:e} m",
            err[i],
            closed[i]
        );
    }
}

#[test]
fn integral_action_removes_the_error_of_a_wrong_feedforward() {
    let car = GroundEffectCar::ground_effect();
    let sp = set_point(&car);
    let (h0, _) = settle(&car, None, 8.0);
    let e0 = (h0[0] - sp[0]).abs().max((h0[1] - sp[1]).abs());
    let (h, spread) = settle(&car, Some(0.5), 20.0);
    let e = (h[0] - sp[0]).abs().max((h[1] - sp[1]).abs());
    println!(
        "steady error without integral {:.4} mm, with {:.2e} mm",
        e0 * 1e3,
        e * 1e3
    );
    assert!(spread < 1e-2 * e0);
    assert!(e < 1e-3 * e0, "error {e:e} m against {e0:e} m without integral action");
}

#[test]
fn the_augmented_closed_loop_is_stable_at_its_design_speed() {
    let car = GroundEffectCar::ground_effect();
    let sp = set_point(&car);
    let t = held_trim(&car, sp, V).unwrap();
    let g = design(&car, &t, DEFAULT_BRYSON, DesignModel::QuasiSteady, Some(0.5)).unwrap();
    assert!(g.states.iter().any(|s| s == "∫h_f") && g.states.iter().any(|s| s == "∫h_r"));
    let a = closed_loop_matrix(&car, &t, &g).unwrap();
    let e = rideheight_equations::eigenvalues(&a).unwrap();
    let worst = e.iter().map(|x| x.0).fold(f64::NEG_INFINITY, f64::max);
    println!("largest real part with integrators {worst:.4} 1/s");
    assert!(worst < 0.0, "unstable: {worst}");
    // The integrators are not left alone: two eigenvalues more than the plant, none at 0.
    assert_eq!(e.len(), linearise(&car, &t, true).sys.n() + 2);
    assert!(e.iter().all(|x| x.0.hypot(x.1) > 1e-6));
}
