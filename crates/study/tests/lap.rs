//! The full car over a lap: the lap file, the runs' steady states against the static
//! equilibrium, and what the feedforward of the measured accelerations does.

use rideheight_study::fullcar::{design, weights_by_name};
use rideheight_study::lap::{G, Lap, LapControl, run_lap};
use rideheight_vehicle::four_tracks::FourTracks;
use rideheight_vehicle::fullcar::{self, FullCarParams};
use rideheight_vehicle::road::{IsoClass, RoadModel};

#[test]
fn lap_files_read_with_their_units_and_refuse_what_they_cannot() {
    let lap = Lap::from_csv(
        "l.csv",
        "time (s), a_x (g), a_y (m/s^2)\n0, 0, 0\n1, -2, 9.80665\n2, 0, 0\n",
    )
    .unwrap();
    assert_eq!(lap.t, [0.0, 1.0, 2.0]);
    assert!((lap.a_x[1] + 2.0 * G).abs() < 1e-12 && (lap.a_y[1] - G).abs() < 1e-12);
    assert!((lap.at(0.5)[0] + G).abs() < 1e-12, "linear between samples");
    for (text, needle) in [
        ("time, a_x (g), a_y (g)\n0,0,0\n1,0,0\n", "no unit"),
        ("time (s), a_x (g), a_y (parsec)\n0,0,0\n1,0,0\n", "a_y"),
        ("time (s), a_x (g), a_y (g)\n0,0,0\n0,1,0\n", "line 3"),
        ("time (s), a_x (g), a_y (g)\n0,0\n", "line 2"),
        ("time (s), a_x (g), a_y (g)\n0,0,0\n", "fewer than two"),
        ("time (s), a_x (g), a_y (g)\n0,0,0\n1,NaN,0\n", "line 3"),
        ("time (s), a_y (g), a_x (g)\n0,0,0\n1,0,0\n", "a_x"),
        ("time (s), a_x (g), a_y (g)\n0,0,0\n1,0,25\n", "20 g"),
    ] {
        let e = Lap::from_csv("l.csv", text).unwrap_err().to_string();
        assert!(e.contains(needle), "{text:?}: {e}");
    }
}

#[test]
fn a_steady_corner_settles_at_the_static_equilibrium_and_feedforward_levels_the_car() {
    let car = FullCarParams::builtin("march-83c-active-full").unwrap();
    let road = FourTracks::new(
        RoadModel::iso(IsoClass::A, car.speed, 0.01),
        car.track[0],
        car.speed,
        Some((car.wheelbase() / car.speed, 6)),
    )
    .unwrap();
    let sys = fullcar::model(&car).unwrap();
    let deg = std::f64::consts::PI / 180.0;
    let w = weights_by_name(
        &sys,
        &[
            ("CPDP", 2.5e5),
            ("pitch", 1.0 / (0.1 * deg).powi(2)),
            ("roll", 1e2 / (0.1 * deg).powi(2)),
        ],
        1.0 / 1500f64.powi(2),
    )
    .unwrap();
    let d = design(&car, &road, &w).unwrap();
    // A corner held for 6 s at 2 g.
    let lap = Lap::from_csv("corner", "time (s), a_x (g), a_y (g)\n0, 0, 0\n0.2, 0, 2\n6, 0, 2\n").unwrap();
    let roll = sys.outputs.iter().position(|s| s.name == "roll").unwrap();
    let mut end = Vec::new();
    for c in [
        LapControl::Passive,
        LapControl::Feedback,
        LapControl::FeedbackAndFeedforward,
    ] {
        let r = run_lap(&d, &lap, c, 1e-3).unwrap();
        let k = r.t.len() - 1;
        // The static equilibrium of the same loop: 0 = A_cl·x + (E_a − B·F2_a)·a.
        let (f1, f2a) = match c {
            LapControl::Passive => (
                rideheight_control::Mat::zeros(4, sys.n()),
                rideheight_control::Mat::zeros(4, 2),
            ),
            LapControl::Feedback => (d.regulator.f1.clone(), rideheight_control::Mat::zeros(4, 2)),
            LapControl::FeedbackAndFeedforward => (
                d.regulator.f1.clone(),
                d.regulator.f2.columns(d.road_states, 2).into_owned(),
            ),
        };
        let acl = &sys.a - &sys.b * &f1;
        let ea = sys.e.columns(4, 2).into_owned() - &sys.b * &f2a;
        let a = rideheight_control::Mat::from_column_slice(2, 1, &[0.0, 2.0 * G]);
        let x = acl.lu().solve(&(-(&ea * &a))).unwrap();
        let stat = (&sys.c * &x)[(roll, 0)];
        let got = r.y[(roll, k)];
        assert!(
            (got - stat).abs() <= 1e-3 * stat.abs(),
            "{c:?}: roll {got:e} at the end, static {stat:e}"
        );
        end.push(got.abs());
    }
    // With roll weighted, feedback holds the car flatter than its springs, and the
    // feedforward of the measured a_y flatter still.
    assert!(end[1] < 0.7 * end[0] && end[2] < 0.2 * end[1], "{end:?}");
}

#[test]
fn an_unstable_passive_car_is_refused_not_run() {
    // The paper's car has nothing but ideal actuators: on its own its negative aero spring
    // diverges, so a passive run over the lap would be numbers without meaning.
    let car = FullCarParams::builtin("march-83c-full").unwrap();
    let road = FourTracks::new(
        RoadModel::iso(IsoClass::A, car.speed, 0.01),
        car.track[0],
        car.speed,
        None,
    )
    .unwrap();
    let sys = fullcar::model(&car).unwrap();
    let w = weights_by_name(&sys, &[("CPDP", 1e6), ("pitch", 1e6), ("roll", 1e6)], 2.0).unwrap();
    let d = design(&car, &road, &w).unwrap();
    assert!(!rideheight_study::lap::lap_run_is_stable(&d, LapControl::Passive).unwrap());
    assert!(rideheight_study::lap::lap_run_is_stable(&d, LapControl::Feedback).unwrap());
    let e = run_lap(&d, &Lap::synthetic(), LapControl::Passive, 1e-3)
        .unwrap_err()
        .to_string();
    assert!(e.contains("growing modes"), "{e}");
    let r = run_lap(&d, &Lap::synthetic(), LapControl::Feedback, 1e-3).unwrap();
    // Its feedback (the paper's soft ρ = 1e6 design, pitch poles near 1.5 rad/s) is stable:
    // every sample finite.
    assert!(r.y.iter().all(|v| v.is_finite()), "finite");
}
