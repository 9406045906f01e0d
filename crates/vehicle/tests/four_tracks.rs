//! The four wheel tracks: each track has the road's spectrum, the model's coherence is close
//! to the isotropic surface's, and tracks generated from the model (seeded) have that
//! coherence.

use rideheight_control::{Discretized, Mat};
use rideheight_vehicle::four_tracks::{FourTracks, KAPPA};
use rideheight_vehicle::road::{IsoClass, RoadModel};

fn tracks(delay: bool) -> FourTracks {
    let v = 89.408; // 200 mph
    let road = RoadModel::iso(IsoClass::C, v, 0.01);
    let tau = 2.4384 / v;
    FourTracks::new(road, 1.7272, v, delay.then_some((tau, 6))).unwrap()
}

/// `K₁(x) = ∫₀^∞ e^{−x·cosh t}·cosh t dt` by the trapezoidal rule (spectrally accurate for
/// this integrand).
fn bessel_k1(x: f64) -> f64 {
    let h = 1e-3;
    let mut s = 0.5 * (-x).exp();
    let mut t: f64 = h;
    loop {
        let v = (-x * t.cosh()).exp() * t.cosh();
        s += v;
        if v < 1e-300 || (v < 1e-18 * s) {
            break;
        }
        t += h;
    }
    s * h
}

#[test]
fn the_rational_coherence_is_within_0_034_of_the_isotropic_surface() {
    // γ_iso(n) = x·K₁(x), x = 2π·n·B (Dodds & Robson 1973, waviness 2); the model's
    // 1/(1 + (x/κ)²).
    let mut worst: f64 = 0.0;
    for i in 1..400 {
        let x = i as f64 * 0.025;
        let iso = x * bessel_k1(x);
        let model = 1.0 / (1.0 + (x / KAPPA).powi(2));
        worst = worst.max((iso - model).abs());
    }
    assert!(worst <= 0.034, "largest difference {worst}");
    assert!(worst >= 0.02, "the models differ (not the same function): {worst}");
    // And the track's model gives the same coherence at f = n·V.
    let t = tracks(true);
    let n = 0.3;
    let x = 2.0 * std::f64::consts::PI * n * t.track;
    assert!((t.coherence(n * t.speed) - 1.0 / (1.0 + (x / KAPPA).powi(2))).abs() < 1e-15);
}

#[test]
fn every_track_has_the_roads_variance() {
    for delay in [false, true] {
        let t = tracks(delay);
        let d = t.dynamics();
        let q = &d.g * &d.w * d.g.transpose();
        let p = rideheight_equations::lyapunov(&d.a, &q).unwrap().x;
        let cov = &d.r * &p * d.r.transpose();
        let var = t.road.rms().powi(2);
        // Front tracks exactly (the mean and difference filters are power complementary); the
        // delayed rear through an all-pass Padé approximant, also exactly.
        for i in 0..4 {
            assert!(
                (cov[(i, i)] - var).abs() <= 1e-10 * var,
                "track {i} (delay {delay}): {} vs {var}",
                cov[(i, i)]
            );
        }
        // Left and right correlated, less than fully.
        let rho = cov[(0, 1)] / var;
        assert!(rho > 0.5 && rho < 1.0, "left–right correlation {rho}");
        if !delay {
            // Independent rear tracks: no correlation with the front.
            assert!(cov[(0, 2)].abs() <= 1e-12 * var && cov[(1, 3)].abs() <= 1e-12 * var);
        }
    }
}

/// Welch estimates (Hann window, `k` segments of `len` samples at step `h`) of the coherence
/// `Re S_LR / √(S_L·S_R)` of channels 0 and 1 at the bins `bins`.
fn coherence_estimate(d: &Discretized, c: &Mat, len: usize, k: usize, bins: &[usize], seed: u64) -> Vec<f64> {
    let n = d.phi.nrows();
    let mut seg: Vec<[f64; 2]> = Vec::with_capacity(len);
    let (mut sll, mut srr, mut slr) = (vec![0.0; bins.len()], vec![0.0; bins.len()], vec![0.0; bins.len()]);
    let window: Vec<f64> = (0..len)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / len as f64).cos())
        .collect();
    rideheight_control::sim::sample_outputs(d, &vec![0.0; n], 20_000, len * k, c, seed, |y| {
        seg.push([y[0], y[1]]);
        if seg.len() == len {
            for (b, &bin) in bins.iter().enumerate() {
                let (mut lr, mut li, mut rr, mut ri) = (0.0, 0.0, 0.0, 0.0);
                for (i, s) in seg.iter().enumerate() {
                    let ph = -2.0 * std::f64::consts::PI * (bin * i) as f64 / len as f64;
                    let (cs, sn) = (ph.cos() * window[i], ph.sin() * window[i]);
                    lr += s[0] * cs;
                    li += s[0] * sn;
                    rr += s[1] * cs;
                    ri += s[1] * sn;
                }
                sll[b] += lr * lr + li * li;
                srr[b] += rr * rr + ri * ri;
                slr[b] += lr * rr + li * ri;
            }
            seg.clear();
        }
    });
    (0..bins.len()).map(|b| slr[b] / (sll[b] * srr[b]).sqrt()).collect()
}

#[test]
fn generated_tracks_have_the_models_coherence() {
    let t = tracks(true);
    let d = t.dynamics();
    let h = 2e-3;
    let noise = &d.g * &d.w * d.g.transpose();
    let disc = Discretized::new(&d.a, &Mat::zeros(d.a.nrows(), 0), h, Some(&noise)).unwrap();
    let (len, k) = (1024, 400);
    let df = 1.0 / (len as f64 * h);
    let freqs = [2.0, 5.0, 10.0, 20.0, 40.0];
    let bins: Vec<usize> = freqs.iter().map(|f| (f / df).round() as usize).collect();
    let est = coherence_estimate(&disc, &d.r, len, k, &bins, 1983);
    for (&bin, e) in bins.iter().zip(&est) {
        let f = bin as f64 * df;
        let model = t.coherence(f);
        // Standard deviation of a coherence estimate from k segments is about (1 − γ²)/√k
        // (0.05 at most here); four of them.
        let tol = 4.0 * (1.0 - model * model).max(0.05) / (k as f64).sqrt();
        assert!(
            (e - model).abs() <= tol,
            "{f:.2} Hz: estimate {e:.4}, model {model:.4} (tolerance {tol:.3})"
        );
    }
    eprintln!("coherence at {freqs:?} Hz: estimated {est:.3?}");
    // The coherence falls from near 1 to near 0 over these frequencies: the check can fail.
    assert!(est[0] > 0.9 && est[4] < 0.2, "{est:?}");
}

#[test]
fn bad_geometry_is_refused() {
    let road = RoadModel::iso(IsoClass::C, 80.0, 0.01);
    let e = FourTracks::new(road.clone(), 0.0, 80.0, None).unwrap_err().to_string();
    assert!(e.contains("track"), "{e}");
    assert!(FourTracks::new(road, 1.6, 80.0, Some((0.03, 0))).is_err());
}
