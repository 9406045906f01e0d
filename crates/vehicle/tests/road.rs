//! Generated ISO 8608 profiles have their class's PSD.

use rideheight_control::{Discretized, Mat, simulate};
use rideheight_vehicle::road::{IsoClass, N0, RoadModel};

/// Welch estimate (Hann window, 50 % overlap) of the one-sided spatial PSD at `n` cycles/m
/// of a profile sampled every `ds` metres, by direct DFT at that frequency.
fn welch_at(x: &[f64], ds: f64, n: f64, seg: usize) -> f64 {
    let w: Vec<f64> = (0..seg)
        .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / seg as f64).cos())
        .collect();
    let wss: f64 = w.iter().map(|v| v * v).sum();
    let (mut acc, mut count) = (0.0, 0);
    let mut start = 0;
    while start + seg <= x.len() {
        let (mut re, mut im) = (0.0, 0.0);
        for k in 0..seg {
            let ph = -2.0 * std::f64::consts::PI * n * k as f64 * ds;
            re += w[k] * x[start + k] * ph.cos();
            im += w[k] * x[start + k] * ph.sin();
        }
        acc += 2.0 * (re * re + im * im) * ds / wss;
        count += 1;
        start += seg / 2;
    }
    acc / count as f64
}

#[test]
fn iso_profiles_fall_inside_their_class() {
    let v = 50.0;
    let h = 0.005;
    let ds = v * h;
    for (class, seed) in [(IsoClass::B, 3u64), (IsoClass::C, 4), (IsoClass::E, 5)] {
        let road = RoadModel::iso(class, v, 0.01);
        let a = Mat::from_element(1, 1, -road.pole);
        let wn = Mat::from_element(1, 1, road.intensity);
        let d = Discretized::new(&a, &Mat::zeros(1, 0), h, Some(&wn)).unwrap();
        let tr = simulate(&d, &[0.0], 120_000, |_, _, _| {}, seed);
        let x: Vec<f64> = tr.x.row(0).iter().copied().collect();
        let (lo, hi) = class.bounds();
        for n in [0.05, 0.1, 0.2, 0.5] {
            // G_d(n0) implied by the estimate at n (waviness 2), averaged over 3 nearby bins.
            let est: f64 = [0.98, 1.0, 1.02]
                .iter()
                .map(|f| welch_at(&x, ds, n * f, 4096) * (n * f / N0).powi(2))
                .sum::<f64>()
                / 3.0;
            assert!(
                est > lo && est < hi,
                "class {class:?} at n = {n}: G_d(n0) ≈ {est:e}, class limits [{lo:e}, {hi:e}]"
            );
        }
    }
}
