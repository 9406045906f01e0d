//! Time responses of the full car: a symmetric full car released from a pitch, or driven
//! over the same bump on both sides, moves exactly as the half-car it was made from; a roll
//! release never moves heave or pitch; the random road's run is reproducible and its RMS
//! values agree with the exact stationary analysis.

use rideheight_control::{Mat, Weights, design_lqr_feedforward};
use rideheight_study::fullcar::{FullCarDesign, analyze, design, weights_by_name};
use rideheight_study::fullcar_sim::{FullScenario, stream};
use rideheight_study::scenario::{Scenario, run};
use rideheight_vehicle::HalfCarParams;
use rideheight_vehicle::four_tracks::FourTracks;
use rideheight_vehicle::fullcar::{FullCarParams, RollGeometry};
use rideheight_vehicle::road::{IsoClass, RoadModel};

/// The second built-in half-car with ideal actuators (so that the full car's states embed the
/// half-car's: tyre damping, springs and dampers kept), and its full car.
fn cars() -> (HalfCarParams, FullCarParams, FourTracks) {
    let mut half = HalfCarParams::march_83c_active();
    half.actuator_bandwidth = None;
    let full = FullCarParams::from_half_car(&half, &RollGeometry::march_83c()).unwrap();
    let road = FourTracks::new(
        RoadModel::iso(IsoClass::C, full.speed, 0.01),
        full.track[0],
        full.speed,
        Some((full.wheelbase() / full.speed, 6)),
    )
    .unwrap();
    (half, full, road)
}

fn full_design(full: &FullCarParams, road: &FourTracks, rho: f64) -> FullCarDesign {
    let sys = rideheight_vehicle::fullcar::model(full).unwrap();
    let w = weights_by_name(&sys, &[("CPDP", rho), ("pitch", rho), ("roll", rho)], 2.0).unwrap();
    design(full, road, &w).unwrap()
}

type Rows = Vec<(f64, Vec<f64>, Vec<f64>, Vec<f64>)>;

fn collect(d: &FullCarDesign, road: &FourTracks, sc: &FullScenario, t: f64, h: f64) -> Rows {
    let mut rows = Vec::new();
    stream::<rideheight_study::StudyError>(d, road, sc, t, h, |s| {
        rows.push((s.t, s.y.to_vec(), s.u.to_vec(), s.x.to_vec()));
        Ok(())
    })
    .unwrap();
    rows
}

fn out(d: &FullCarDesign, name: &str) -> usize {
    d.sys.output_index(name).unwrap()
}

#[test]
fn a_symmetric_full_car_moves_as_its_half_car() {
    let (half, full, road) = cars();
    let rho = 1e6;
    let d = full_design(&full, &road, rho);
    let hsys = rideheight_vehicle::model(&half);
    let mut hreg =
        design_lqr_feedforward(&hsys, &rideheight_vehicle::road_filter(&half), &Weights::rho(rho, 2, 2)).unwrap();
    // The full car's deterministic roads are fed back alone: compare with the half-car's
    // feedback alone.
    hreg.f2 = Mat::zeros(hreg.f2.nrows(), hreg.f2.ncols());
    let (t_end, h) = (1.0, 1e-3);
    let cases = [
        (
            FullScenario::Initial {
                state: "pitch".into(),
                value: 0.1,
            },
            Scenario::InitialPitch { theta0: 0.1 },
        ),
        {
            let bump = Scenario::RoadBump {
                height: 0.02,
                duration: 0.05,
                delay: full.wheelbase() / full.speed,
            };
            (
                FullScenario::Road {
                    left: Some(bump.clone()),
                    right: Some(bump.clone()),
                },
                bump,
            )
        },
    ];
    for (fs, hs) in cases {
        let rows = collect(&d, &road, &fs, t_end, h);
        let r = run(&hsys, &Mat::zeros(2, 2), &hreg, &hs, t_end, h).unwrap();
        assert_eq!(rows.len(), r.t.len());
        let (cp, pi) = (out(&d, "CPDP"), out(&d, "pitch"));
        let (hc, hp) = (hsys.output_index("CPDP").unwrap(), hsys.output_index("pitch").unwrap());
        let scale_y = [r.y.row(hc).amax(), r.y.row(hp).amax()];
        let scale_u = r.u.amax();
        let mut worst = 0.0f64;
        for (k, (_, y, u, _)) in rows.iter().enumerate() {
            worst = worst.max((y[cp] - r.y[(hc, k)]).abs() / scale_y[0]);
            worst = worst.max((y[pi] - r.y[(hp, k)]).abs() / scale_y[1]);
            // Each corner carries half its axle's force.
            for (c, axle) in [(0, 0), (1, 0), (2, 1), (3, 1)] {
                worst = worst.max((u[c] - 0.5 * r.u[(axle, k)]).abs() / scale_u);
            }
            assert!(y[out(&d, "roll")].abs() <= 1e-14, "no roll");
        }
        assert!(worst <= 1e-10, "{}: worst relative difference {worst:e}", fs.label());
        eprintln!(
            "{}: full car vs half-car, worst relative difference {worst:.2e}",
            fs.label()
        );
    }
}

#[test]
fn a_roll_release_leaves_heave_and_pitch_untouched() {
    let (_, full, road) = cars();
    let d = full_design(&full, &road, 1e6);
    let rows = collect(
        &d,
        &road,
        &FullScenario::Initial {
            state: "roll".into(),
            value: 0.01,
        },
        2.0,
        1e-3,
    );
    let roll = out(&d, "roll");
    let peak_roll = rows.iter().map(|r| r.1[roll].abs()).fold(0.0, f64::max);
    assert!(peak_roll >= 0.01 * (1.0 - 1e-12));
    for name in ["heave", "pitch", "CPDP"] {
        let i = out(&d, name);
        let peak = rows.iter().map(|r| r.1[i].abs()).fold(0.0, f64::max);
        assert!(peak <= 1e-12 * peak_roll, "{name} moved by {peak:e}");
    }
    // It does settle: the design damps roll.
    let last = rows.last().unwrap().1[roll].abs();
    eprintln!("roll after 2 s: {last:.3e} rad of 0.01");
    assert!(last < 0.05 * 0.01, "roll after 2 s: {last:e}");
    let e = stream::<rideheight_study::StudyError>(
        &d,
        &road,
        &FullScenario::Initial {
            state: "yaw".into(),
            value: 0.1,
        },
        1.0,
        1e-3,
        |_| Ok(()),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("yaw") && e.contains("roll"), "{e}");
}

#[test]
fn the_random_road_run_is_reproducible_and_agrees_with_the_stationary_analysis() {
    let car = FullCarParams::builtin("march-83c-active-full").unwrap();
    let road = FourTracks::new(
        RoadModel::iso(IsoClass::C, car.speed, 0.01),
        car.track[0],
        car.speed,
        Some((car.wheelbase() / car.speed, 6)),
    )
    .unwrap();
    let sys = rideheight_vehicle::fullcar::model(&car).unwrap();
    let deg = std::f64::consts::PI / 180.0;
    let w = weights_by_name(
        &sys,
        &[
            ("CPDP", 1.0 / 0.002f64.powi(2)),
            ("pitch", 1.0 / (0.1 * deg).powi(2)),
            ("roll", 1.0 / (0.1 * deg).powi(2)),
        ],
        1.0 / 1500f64.powi(2),
    )
    .unwrap();
    let d = design(&car, &road, &w).unwrap();
    let an = analyze(&car, &d, &road).unwrap();
    let sc = FullScenario::WhiteNoiseRoad { seed: 11 };
    let (t_end, h) = (60.0, 1e-3);
    let a = collect(&d, &road, &sc, t_end, h);
    let b = collect(&d, &road, &sc, t_end, h);
    assert!(a == b, "the same seed gives the same run");
    // RMS over the run (after 1 s) against the exact values: a 60 s run of motions whose
    // correlation times are below 0.5 s has a relative standard error of a few per cent.
    for name in ["CPDP", "pitch", "roll", "ride_height_fl"] {
        let i = out(&d, name);
        let xs: Vec<f64> = a.iter().skip(1000).map(|r| r.1[i]).collect();
        let rms = (xs.iter().map(|v| v * v).sum::<f64>() / xs.len() as f64).sqrt();
        let exact = an.value(&format!("rms_{name}")).unwrap();
        let rel = (rms / exact - 1.0).abs();
        eprintln!(
            "{name}: simulated RMS {rms:.4e}, exact {exact:.4e} ({:+.1} %)",
            100.0 * (rms / exact - 1.0)
        );
        assert!(rel < 0.08, "{name}: simulated {rms:e} vs exact {exact:e}");
    }
}

/// The seeded profiles of a full car's random road carry the tracks' left–right coherence:
/// over 20 km their correlation and RMS are the model's stationary values (from its
/// Lyapunov equation) within the sampling error.
#[test]
fn random_track_profiles_are_correlated_as_the_model() {
    let car = FullCarParams::builtin("march-83c-active-full").unwrap();
    let road = FourTracks::new(
        RoadModel::iso(IsoClass::C, car.speed, 0.01),
        car.track[0],
        car.speed,
        None,
    )
    .unwrap();
    let (l, r) = rideheight_study::fullcar_sim::random_track_profiles(&road, 20_000.0, 0.05, 0.03, 5).unwrap();
    let heights = |s: &Scenario| match s {
        Scenario::Profile { height, .. } => height.clone(),
        _ => unreachable!("a profile"),
    };
    let (hl, hr) = (heights(&l), heights(&r));
    let n = hl.len() as f64;
    let (ml, mr) = (hl.iter().sum::<f64>() / n, hr.iter().sum::<f64>() / n);
    let cov = hl.iter().zip(&hr).map(|(a, b)| (a - ml) * (b - mr)).sum::<f64>() / n;
    let (vl, vr) = (
        hl.iter().map(|a| (a - ml).powi(2)).sum::<f64>() / n,
        hr.iter().map(|b| (b - mr).powi(2)).sum::<f64>() / n,
    );
    let rd = road.dynamics();
    let gwg = &rd.g * &rd.w * rd.g.transpose();
    let p = rideheight_equations::lyapunov(&rd.a, &((&gwg + gwg.transpose()) * 0.5))
        .unwrap()
        .x;
    let cov_model = &rd.r * p * rd.r.transpose();
    let rho_model = cov_model[(0, 1)] / (cov_model[(0, 0)] * cov_model[(1, 1)]).sqrt();
    let rho = cov / (vl * vr).sqrt();
    eprintln!(
        "left–right correlation {rho:.3} (model {rho_model:.3}); RMS {:.4e}, {:.4e} (model {:.4e})",
        vl.sqrt(),
        vr.sqrt(),
        cov_model[(0, 0)].sqrt()
    );
    assert!(rho_model > 0.5, "the tracks are correlated: {rho_model}");
    assert!((rho - rho_model).abs() < 0.1, "correlation {rho} vs {rho_model}");
    for v in [vl, vr] {
        assert!(
            (v.sqrt() / cov_model[(0, 0)].sqrt() - 1.0).abs() < 0.2,
            "RMS {} vs {}",
            v.sqrt(),
            cov_model[(0, 0)].sqrt()
        );
    }
}
