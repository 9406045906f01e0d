//! Road profiles: the rear axle sees exactly the front's road, `delay` later; measured CSV
//! profiles are read with clear errors.

use rideheight_study::scenario::Scenario;
use rideheight_vehicle::road::{IsoClass, RoadModel};

#[test]
fn rear_follows_the_front_track_exactly() {
    let road = RoadModel::iso(IsoClass::C, 89.4, 0.01);
    let delay = 2.4384 / 89.4;
    let sc = Scenario::random_profile(&road, 89.4, 500.0, 0.05, delay, 7).unwrap();
    for k in 0..2000 {
        let t = 0.05 + k as f64 * 1e-3;
        let now = sc.road_at(t);
        let later = sc.road_at(t + delay);
        assert!(
            (later[1] - now[0]).abs() < 1e-12,
            "at t = {t}: rear {} vs front {}",
            later[1],
            now[0]
        );
    }
    // The profile is not flat.
    let h: Vec<f64> = (0..1000).map(|k| sc.road_at(k as f64 * 1e-2)[0]).collect();
    assert!(h.iter().any(|v| v.abs() > 1e-3));
}

#[test]
fn measured_profile_from_csv() {
    let text = "distance_m,height_m\n0,0\n10,0\n10.5,0.02\n11,0\n";
    let sc = Scenario::profile_from_csv("bump.csv", text, 10.0, 0.2).unwrap();
    // At 10 m/s the front reaches 10.25 m at t = 1.025 s: halfway up the ramp.
    assert!((sc.road_at(1.025)[0] - 0.01).abs() < 1e-12);
    assert!((sc.road_at(1.225)[1] - 0.01).abs() < 1e-12);
    assert_eq!(sc.road_at(5.0)[0], 0.0, "beyond the profile the road is level");
    let e = Scenario::profile_from_csv("bad.csv", "0,0\n5,oops\n", 10.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.csv line 2") && e.contains("oops"), "{e}");
    let e = Scenario::profile_from_csv("back.csv", "0,0\n5,0\n4,0\n", 10.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("line 3") && e.contains("increasing"), "{e}");
}

/// The tyre dampers feel the road's velocity: on the second built-in car (tyre damping
/// 370 N·s/m) a (1 − cos) bump simulated by [`rideheight_study::scenario::run`] agrees with an
/// independent RK4 integration of `x' = A_cl·x + E_cl·w + E_rate·ẇ` with the bump's analytic
/// velocity, to the zero-order hold's first-order error; leaving `E_rate·ẇ` out (as the
/// simulation once did) is more than ten times further off (measured: 18 times at a 0.1 ms step).
#[test]
fn a_bump_under_damped_tyres_includes_the_road_velocity() {
    use rideheight_control::{Mat, Weights, design_lqr_feedforward};
    let p = rideheight_vehicle::HalfCarParams::march_83c_active();
    let sys = rideheight_vehicle::model(&p);
    assert!(sys.e_rate.iter().any(|v| *v != 0.0), "the car has tyre damping");
    let reg = design_lqr_feedforward(&sys, &rideheight_vehicle::road_filter(&p), &Weights::rho(1e6, 2, 2)).unwrap();
    let (height, dur, delay) = (0.02, 0.05, p.wheelbase() / p.speed);
    let sc = Scenario::RoadBump {
        height,
        duration: dur,
        delay,
    };
    let (t_end, h) = (0.3, 1e-4);
    let r = rideheight_study::scenario::run(&sys, &Mat::zeros(2, 2), &reg, &sc, t_end, h).unwrap();
    let acl = &sys.a - &sys.b * &reg.f1;
    let ecl = &sys.e - &sys.b * &reg.f2;
    let w = 2.0 * std::f64::consts::PI / dur;
    let prof = |t: f64| -> (f64, f64) {
        if (0.0..=dur).contains(&t) {
            (0.5 * height * (1.0 - (w * t).cos()), 0.5 * height * w * (w * t).sin())
        } else {
            (0.0, 0.0)
        }
    };
    let road = |t: f64| {
        let (f, fd) = prof(t);
        let (r, rd) = prof(t - delay);
        (
            Mat::from_column_slice(2, 1, &[f, r]),
            Mat::from_column_slice(2, 1, &[fd, rd]),
        )
    };
    let rhs = |t: f64, x: &Mat| {
        let (wv, wd) = road(t);
        &acl * x + &ecl * wv + &sys.e_rate * wd
    };
    let n = sys.n();
    let mut x = Mat::zeros(n, 1);
    let hh = 1e-5;
    let mut worst = 0.0f64;
    let mut worst_without = 0.0f64;
    let scale = r.x.amax();
    let without = {
        // The same run without the road velocity: x' = A_cl·x + E_cl·w, held.
        let d = rideheight_control::Discretized::new(&acl, &ecl, h, None).unwrap();
        rideheight_control::simulate(
            &d,
            &vec![0.0; n],
            r.t.len() - 1,
            |_, t, v| v.copy_from_slice(&sc.road_at(t)),
            0,
        )
        .x
    };
    let per = (h / hh).round() as usize;
    for k in 0..r.t.len() {
        let t = r.t[k];
        for i in 0..n {
            worst = worst.max((r.x[(i, k)] - x[(i, 0)]).abs());
            worst_without = worst_without.max((without[(i, k)] - x[(i, 0)]).abs());
        }
        for j in 0..per {
            let s = t + j as f64 * hh;
            let k1 = rhs(s, &x);
            let k2 = rhs(s + 0.5 * hh, &(&x + &k1 * (0.5 * hh)));
            let k3 = rhs(s + 0.5 * hh, &(&x + &k2 * (0.5 * hh)));
            let k4 = rhs(s + hh, &(&x + &k3 * hh));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (hh / 6.0);
        }
    }
    assert!(worst <= 0.02 * scale, "worst {worst:e} of {scale:e}");
    assert!(
        worst_without >= 10.0 * worst,
        "without the road velocity {worst_without:e} vs {worst:e}"
    );
    eprintln!(
        "bump on damped tyres: worst state error {worst:.3e} (with E_rate·ẇ), {worst_without:.3e} (without), scale {scale:.3e}"
    );
}
