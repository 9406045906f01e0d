//! The full car's design and analysis: named modes, bounded statistics, the weights acting
//! where they are put.

use rideheight_study::fullcar::{analyze, design, weights_by_name};
use rideheight_vehicle::four_tracks::FourTracks;
use rideheight_vehicle::fullcar::{self, FullCarParams};
use rideheight_vehicle::road::{IsoClass, RoadModel};

fn setup() -> (FullCarParams, FourTracks) {
    let car = FullCarParams::builtin("march-83c-active-full").unwrap();
    let road = FourTracks::new(
        RoadModel::iso(IsoClass::A, car.speed, 0.01),
        car.track[0],
        car.speed,
        Some((car.wheelbase() / car.speed, 6)),
    )
    .unwrap();
    (car, road)
}

/// Bryson's output weights for 2 mm CPDP, 0.1° pitch and 0.1° roll (the input weight is
/// 1/(1.5 kN)² per corner).
fn bryson() -> [(&'static str, f64); 3] {
    let deg = std::f64::consts::PI / 180.0;
    [
        ("CPDP", 1.0 / 0.002f64.powi(2)),
        ("pitch", 1.0 / (0.1 * deg).powi(2)),
        ("roll", 1.0 / (0.1 * deg).powi(2)),
    ]
}

#[test]
fn the_active_full_car_design_names_its_modes_and_has_bounded_statistics() {
    let (car, road) = setup();
    let sys = fullcar::model(&car).unwrap();
    let q = bryson();
    let w = weights_by_name(&sys, &q, 1.0 / 1500f64.powi(2)).unwrap();
    let d = design(&car, &road, &w).unwrap();
    let report = d.regulator.riccati.as_ref().unwrap();
    assert!(report.closed_loop_asymptotically_stable);
    let an = analyze(&car, &d, &road).unwrap();
    for q in &an.quantities {
        let v = q
            .value
            .unwrap_or_else(|| panic!("{} unbounded: {:?}", q.name, q.unbounded_because));
        assert!(v.is_finite() && v >= 0.0, "{}: {v}", q.name);
    }
    // Left and right the same on a symmetric car on statistically symmetric tracks.
    for (l, r) in [
        ("rms_ride_height_fl", "rms_ride_height_fr"),
        ("rms_F_rl_cmd", "rms_F_rr_cmd"),
    ] {
        let (a, b) = (an.value(l).unwrap(), an.value(r).unwrap());
        assert!((a - b).abs() <= 1e-9 * a, "{l} {a} vs {r} {b}");
    }
    // The modes: a roll mode, a pitch and a heave mode, four wheel hops, four actuators.
    let kinds: Vec<&str> = an.modes.iter().map(|m| m.kind.as_str()).collect();
    assert!(kinds.iter().any(|k| k.starts_with("roll")), "{kinds:?}");
    assert!(kinds.iter().any(|k| k.starts_with("pitch")), "{kinds:?}");
    assert!(kinds.iter().any(|k| k.starts_with("heave")), "{kinds:?}");
    assert_eq!(
        kinds.iter().filter(|k| k.starts_with("wheel hop")).count(),
        4,
        "{kinds:?}"
    );
    assert_eq!(
        kinds.iter().filter(|k| k.starts_with("actuator")).count(),
        4,
        "{kinds:?}"
    );
    // Weighting roll harder reduces roll and leaves the symmetric motion nearly alone.
    let mut q2 = q;
    q2[2].1 *= 100.0;
    let w2 = weights_by_name(&sys, &q2, 1.0 / 1500f64.powi(2)).unwrap();
    let an2 = analyze(&car, &design(&car, &road, &w2).unwrap(), &road).unwrap();
    assert!(an2.value("rms_roll").unwrap() < 0.5 * an.value("rms_roll").unwrap());
    let (p1, p2) = (an.value("rms_pitch").unwrap(), an2.value("rms_pitch").unwrap());
    assert!(
        (p1 - p2).abs() <= 1e-6 * p1,
        "pitch {p1} vs {p2}: roll and pitch decouple on a symmetric car"
    );
}

#[test]
fn an_unknown_output_weight_is_refused_by_name() {
    let (car, _) = setup();
    let sys = fullcar::model(&car).unwrap();
    let e = weights_by_name(&sys, &[("yaw", 1.0)], 1.0).unwrap_err().to_string();
    assert!(e.contains("yaw") && e.contains("ride_height_fl"), "{e}");
}

#[test]
fn the_full_car_lqg_is_stable_and_the_embedded_step_reproduces_it_bit_for_bit() {
    use rideheight_controller::{Controller, Gains};
    let (car, road) = setup();
    let sys = fullcar::model(&car).unwrap();
    let q = bryson();
    let w = weights_by_name(&sys, &q, 1.0 / 1500f64.powi(2)).unwrap();
    let l = rideheight_study::fullcar::lqg(&car, &road, &w, 1e-3, 0.5e-3).unwrap();
    assert!(
        l.regulator_radius < 1.0 && l.estimator_radius < 1.0,
        "{} {}",
        l.regulator_radius,
        l.estimator_radius
    );
    let d = &l.design;
    assert_eq!((d.phi.nrows(), d.gamma.ncols(), d.c.nrows()), (22, 4, 10));
    let (lo, hi) = ([-5e3; 4], [5e3; 4]);
    let g: Gains<22, 4, 10> = rideheight_study::export::to_gains(d, lo, hi);
    let mut ctl = Controller::<f64, 22, 4, 10>::new(&g);
    let mut xhat = vec![0.0; 22];
    for k in 0..2000 {
        let y: [f64; 10] = std::array::from_fn(|i| 1e-3 * (((k * 7 + i * 3) % 11) as f64 - 5.0));
        let u = ctl.step(&y);
        let r = rideheight_control::digital::reference_step(d, &lo, &hi, &mut xhat, &y);
        for i in 0..4 {
            assert_eq!(u[i].to_bits(), r[i].to_bits(), "sample {k}, force {i}");
        }
    }
}

#[test]
fn repeated_tyre_modes_are_named_once_and_extreme_weights_are_refused() {
    // The paper's car on four corners: four identical undamped tyres, one eigenvalue four
    // times; no single eigenvector means anything, the common subspace does.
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
    let an = analyze(&car, &design(&car, &road, &w).unwrap(), &road).unwrap();
    let hop: Vec<_> = an.modes.iter().filter(|m| m.kind.starts_with("wheel hop")).collect();
    assert_eq!(
        hop.len(),
        1,
        "{:?}",
        an.modes.iter().map(|m| &m.kind).collect::<Vec<_>>()
    );
    assert_eq!(hop[0].multiplicity, 4);
    for c in ["fl", "fr", "rl", "rr"] {
        let part = hop[0].parts.iter().find(|p| p.0 == format!("wheel hop {c}")).unwrap();
        assert!((part.1 - 1.0).abs() < 1e-6, "{c}: {}", part.1);
    }
    // Weights 1e66 apart: the design's margin is below what float64 resolves; refused by name.
    let (car, road) = setup();
    let sys = fullcar::model(&car).unwrap();
    let w = weights_by_name(&sys, &[("CPDP", 1e66), ("roll", 1.0)], 1e-6).unwrap();
    let e = design(&car, &road, &w).unwrap_err().to_string();
    assert!(e.contains("weights"), "{e}");
}
