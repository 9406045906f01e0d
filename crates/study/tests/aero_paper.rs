//! The paper study run through the paper's `k_a` as a linear aero map: every claim, the four
//! designs' gains and responses and the ρ sweep reproduce today's study to 1e-12.

use rideheight_study::paper::{StudyOptions, run_study, run_study_on};
use rideheight_vehicle::HalfCarParams;
use rideheight_vehicle::aero::GroundEffectCar;
use rideheight_vehicle::aero::linearise::linearise;
use rideheight_vehicle::aero::trim::trim;

/// Every number of two JSON trees, pairwise: the largest difference relative to the larger of
/// the two numbers' magnitudes and `floor` (the scale under which a number is rounding).
fn max_rel(path: &str, a: &serde_json::Value, b: &serde_json::Value, floor: f64, worst: &mut f64) {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            let d = (x - y).abs() / x.abs().max(y.abs()).max(floor);
            if d > 1e-12 {
                eprintln!("{path}: {x:e} vs {y:e}");
            }
            *worst = worst.max(d);
        }
        (Array(x), Array(y)) => {
            assert_eq!(x.len(), y.len());
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                max_rel(&format!("{path}[{i}]"), x, y, floor, worst);
            }
        }
        (Object(x), Object(y)) => {
            assert_eq!(x.len(), y.len());
            for (k, v) in x {
                max_rel(&format!("{path}.{k}"), v, &y[k], floor, worst);
            }
        }
        (x, y) => assert_eq!(x, y),
    }
}

#[test]
fn the_paper_study_through_the_linear_map() {
    let p = HalfCarParams::march_83c();
    let car = GroundEffectCar::paper_linear(&p);
    let t = trim(&car, p.speed, [0.0; 2], [0.0; 4]).unwrap();
    let sys = linearise(&car, &t, false).sys;
    let opts = StudyOptions::default();
    let today = run_study(&p, &opts, &|_, _| {}).unwrap();
    let mapped = run_study_on(&p, sys, &opts, &|_, _| {}).unwrap();
    // Every claim: the same verdict and the same evidence, as printed.
    assert_eq!(today.claims.len(), mapped.claims.len());
    for (a, b) in today.claims.iter().zip(&mapped.claims) {
        assert_eq!((&a.id, a.passed, &a.evidence), (&b.id, b.passed, &b.evidence));
    }
    let mut worst = 0.0f64;
    for (a, b) in today.designs.iter().zip(&mapped.designs) {
        let scale = a.reg.f1.amax();
        let d = (&a.reg.f1 - &b.reg.f1).amax() / scale;
        worst = worst.max(d);
        let j = |x: &rideheight_study::paper::DesignRun| serde_json::to_value((&x.metrics, &x.road)).unwrap();
        max_rel("design", &j(a), &j(b), 1e-9, &mut worst);
    }
    // The sweep: gains normwise (relative to the largest gain, as the Riccati solution's
    // accuracy is stated), the closed-loop poles as sets, normwise (relative to the largest
    // modulus; their order from the Schur form may differ), metrics entry by entry.
    let normwise = |x: &[Vec<f64>], y: &[Vec<f64>]| {
        let big = x.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        x.iter()
            .flatten()
            .zip(y.iter().flatten())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / big.max(1e-300)
    };
    let sorted = |p: &[[f64; 2]]| {
        let mut v = p.to_vec();
        v.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        v.into_iter().map(|e| e.to_vec()).collect::<Vec<_>>()
    };
    assert_eq!(today.sweep.len(), mapped.sweep.len());
    for (a, b) in today.sweep.iter().zip(&mapped.sweep) {
        assert_eq!(a.rho, b.rho);
        worst = worst.max(normwise(&a.f1, &b.f1)).max(normwise(&a.f2, &b.f2));
        worst = worst.max(normwise(&sorted(&a.poles), &sorted(&b.poles)));
        max_rel(
            "sweep metrics",
            &serde_json::to_value(&a.metrics).unwrap(),
            &serde_json::to_value(&b.metrics).unwrap(),
            1e-9,
            &mut worst,
        );
    }
    eprintln!("largest relative difference: {worst:e}");
    assert!(worst < 1e-12, "{worst:e}");
}
