//! Each claim check is computed from the simulation, and a deliberately altered result makes
//! it fail (or, for a claim the computation does not support, altering the result the other
//! way makes it pass): no check is a constant.

use rideheight_study::claims::{ClaimInputs, check_inputs};
use rideheight_study::paper::{StudyOptions, run_study};
use rideheight_vehicle::HalfCarParams;

fn inputs() -> ClaimInputs {
    let car = HalfCarParams::march_83c();
    let opts = StudyOptions {
        sweep_points: 40,
        ..StudyOptions::default()
    };
    let s = run_study(&car, &opts, &|_, _| {}).unwrap();
    ClaimInputs::from_results(&s.sys, &s.designs, &s.sweep)
}

fn passed(inp: &ClaimInputs, id: &str) -> bool {
    let c = check_inputs(inp);
    c.iter()
        .find(|c| c.id == id)
        .unwrap_or_else(|| panic!("no claim {id}"))
        .passed
}

#[test]
fn computed_verdicts() {
    let inp = inputs();
    let claims = check_inputs(&inp);
    assert_eq!(claims.len(), 14);
    for c in &claims {
        assert!(!c.evidence.is_empty() && !c.statement.is_empty());
    }
    // What the computation says about the paper's car (see the report for the evidence).
    for id in [
        "road-barely-moves-car",
        "f2-negligible",
        "f1-change-little",
        "f1-largest-at-1e9",
        "f1-not-monotonic",
        "pitch-improves-with-rho",
        "pitch-unacceptable-below-1e6",
        "cpdp-improves-slightly",
        "forces-1e0-1e3-nearly-identical",
        "forces-1e6-slightly-larger",
        "forces-1e9-dramatic",
        "front-force-early-peak-sign",
        "pole-map",
    ] {
        assert!(passed(&inp, id), "{id} should be supported");
    }
    // At ρ = 1e6 the forces need 2.3 s to stay within 2 % of their peaks: not "about 1 s".
    assert!(!passed(&inp, "forces-settle-within-1s"));
}

#[test]
fn altered_results_flip_every_check() {
    let base = inputs();
    type Alter = fn(&mut ClaimInputs);
    let cases: Vec<(&str, Alter)> = vec![
        ("road-barely-moves-car", |i| i.designs[2].road[0].max_cpdp = 1e-3),
        ("f2-negligible", |i| i.designs[1].f2_max = 1.0),
        ("f1-change-little", |i| i.sweep[5].f1[2] *= 10.0),
        ("f1-largest-at-1e9", |i| i.designs[0].f1_norm = 1e9),
        ("f1-not-monotonic", |i| {
            // Make every entry monotonic: replace the sweep by a scaled copy of one point.
            let first = i.sweep[0].clone();
            for (k, s) in i.sweep.iter_mut().enumerate() {
                s.f1 = first.f1.iter().map(|v| v * (1.0 + k as f64)).collect();
            }
        }),
        ("pitch-improves-with-rho", |i| i.designs[3].metrics.pitch_ise = 10.0),
        ("pitch-unacceptable-below-1e6", |i| {
            i.designs[0].metrics.pitch_settling = 3.0
        }),
        ("cpdp-improves-slightly", |i| i.designs[3].metrics.cpdp_ise = 1e-9),
        ("forces-1e0-1e3-nearly-identical", |i| {
            i.designs[1].metrics.peak_rear_force *= 1.5
        }),
        ("forces-1e6-slightly-larger", |i| {
            i.designs[2].metrics.peak_rear_force *= 3.0
        }),
        ("forces-1e9-dramatic", |i| {
            i.designs[3].metrics.peak_rear_force = 1300.0;
            i.designs[3].metrics.peak_front_force = 1300.0;
        }),
        ("front-force-early-peak-sign", |i| {
            i.designs[3].metrics.early_front_force.0 = -2000.0
        }),
        ("pole-map", |i| i.sweep[3].poles[6][0] = 0.5),
    ];
    for (id, alter) in cases {
        assert!(passed(&base, id), "{id} passes on the real data");
        let mut changed = base.clone();
        alter(&mut changed);
        assert!(!passed(&changed, id), "{id} must fail on altered data");
    }
    // The one claim the data do not support passes when the slow design is made faster.
    let mut changed = base.clone();
    for d in &mut changed.designs {
        d.metrics.force_settling = d.metrics.force_settling.min(0.9);
    }
    assert!(passed(&changed, "forces-settle-within-1s"));
}
