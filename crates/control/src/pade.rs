//! Padé approximation of a pure delay `e^{−sτ}` as a state-space system, for delays in linear
//! models (the rear wheels see the front's road `wheelbase/speed` later).
//!
//! The `[m/m]` Padé approximant is `N(−sτ)/N(sτ)` with `N(x) = Σ_k c_k x^k`,
//! `c_k = (2m − k)!·m! / ((2m)!·k!·(m − k)!)` (G. A. Baker and P. Graves-Morris, *Padé
//! Approximants*, 2nd ed., 1996, §1.2; the delay case e.g. in Franklin, Powell &
//! Emami-Naeini, *Feedback Control of Dynamic Systems*). It is realized in controllable
//! canonical form: all-pass, stable, exact at s = 0 and accurate while `ωτ ≪ m`.

use crate::Mat;

/// `(A, B, C, D)` of the `[order/order]` Padé approximant of `e^{−sτ}` (order ≥ 1, τ > 0).
pub fn pade_delay(tau: f64, order: usize) -> (Mat, Mat, Mat, f64) {
    assert!(order >= 1 && tau > 0.0, "pade_delay needs order ≥ 1 and τ > 0");
    let m = order;
    let fact = |k: usize| (1..=k).fold(1.0f64, |a, b| a * b as f64);
    let c: Vec<f64> = (0..=m)
        .map(|k| fact(2 * m - k) * fact(m) / (fact(2 * m) * fact(k) * fact(m - k)))
        .collect();
    // Realize G(p) = N(−p)/N(p) in the normalized variable p = s·τ (coefficients of order
    // one, a well-scaled companion form), then map time back: dx/dt = (A_p x + B_p u)/τ.
    let lead = c[m];
    let den: Vec<f64> = c.iter().map(|v| v / lead).collect();
    let num: Vec<f64> = (0..=m)
        .map(|k| c[k] * if k % 2 == 0 { 1.0 } else { -1.0 } / lead)
        .collect();
    let d = num[m];
    let rem: Vec<f64> = (0..m).map(|k| num[k] - d * den[k]).collect();
    let mut a = Mat::zeros(m, m);
    for i in 0..m - 1 {
        a[(i, i + 1)] = 1.0 / tau;
    }
    for k in 0..m {
        a[(m - 1, k)] = -den[k] / tau;
    }
    let mut b = Mat::zeros(m, 1);
    b[(m - 1, 0)] = 1.0 / tau;
    let cm = Mat::from_fn(1, m, |_, k| rem[k]);
    (a, b, cm, d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Discretized, simulate};

    fn freq(a: &Mat, b: &Mat, c: &Mat, d: f64, w: f64) -> (f64, f64) {
        // H(iω) = C (iωI − A)⁻¹ B + D via the real 2m×2m system.
        let m = a.nrows();
        let mut big = Mat::zeros(2 * m, 2 * m);
        big.view_mut((0, 0), (m, m)).copy_from(&(-a));
        big.view_mut((m, m), (m, m)).copy_from(&(-a));
        big.view_mut((0, m), (m, m)).copy_from(&(Mat::identity(m, m) * -w));
        big.view_mut((m, 0), (m, m)).copy_from(&(Mat::identity(m, m) * w));
        let mut rhs = Mat::zeros(2 * m, 1);
        rhs.view_mut((0, 0), (m, 1)).copy_from(b);
        let x = big.lu().solve(&rhs).unwrap();
        let re = (c * x.rows(0, m))[(0, 0)] + d;
        let im = (c * x.rows(m, m))[(0, 0)];
        (re, im)
    }

    #[test]
    fn matches_the_exact_delay_at_low_frequency() {
        let tau = 0.027;
        for order in [1usize, 2, 3] {
            let (a, b, c, d) = pade_delay(tau, order);
            for &wt in &[0.05, 0.2, 0.5] {
                let w = wt / tau;
                let (re, im) = freq(&a, &b, &c, d, w);
                let err = (re - (wt).cos()).hypot(im + (wt).sin());
                // The [m/m] error grows like (ωτ)^(2m+1).
                let bound = 2.0 * wt.powi(2 * order as i32 + 1) / (order as f64).powi(2);
                assert!(
                    err < bound.max(1e-14),
                    "order {order}, ωτ = {wt}: error {err:e} > {bound:e}"
                );
                assert!((re.hypot(im) - 1.0).abs() < 1e-12, "all-pass");
            }
        }
    }

    #[test]
    fn delays_a_sine_in_time() {
        // A 2 Hz sine through a 27 ms second-order Padé against the exactly delayed sine.
        let (tau, order, f) = (0.027, 2, 2.0);
        let (a, b, c, d) = pade_delay(tau, order);
        let h = 1e-4;
        let dz = Discretized::new(&a, &b, h, None).unwrap();
        let u = |t: f64| (2.0 * std::f64::consts::PI * f * t).sin();
        let tr = simulate(&dz, &[0.0; 2], 30_000, |_, t, v| v[0] = u(t + 0.5 * h), 0);
        let mut worst = 0.0f64;
        for k in 20_000..30_000 {
            let t = k as f64 * h;
            let y = (&c * tr.x.column(k))[(0, 0)] + d * u(t);
            worst = worst.max((y - u(t - tau)).abs());
        }
        assert!(worst < 2e-3, "max error {worst:e} after transients");
    }
}
