//! Node slopes of the piecewise cubic Hermite interpolant that preserves monotonicity
//! ("PCHIP").
//!
//! Given nodes `x_0 < … < x_{n−1}` and values `y_k`, with intervals `h_k = x_{k+1} − x_k` and
//! secants `δ_k = (y_{k+1} − y_k)/h_k`, the interior slopes are the weighted harmonic mean
//!
//! ```text
//! d_k = (w_1 + w_2) / (w_1/δ_{k−1} + w_2/δ_k),  w_1 = 2h_k + h_{k−1},  w_2 = h_k + 2h_{k−1}
//! ```
//!
//! where `δ_{k−1}` and `δ_k` have the same strict sign, and `d_k = 0` otherwise; the end slopes
//! come from the shape-preserving three-point formula. With these slopes the Hermite cubic is
//! monotone on every interval where the data are (F. N. Fritsch and R. E. Carlson, "Monotone
//! piecewise cubic interpolation", *SIAM J. Numer. Anal.* 17(2), 238–246, 1980; the weights
//! of F. N. Fritsch and J. Butland, "A method for constructing local monotone piecewise cubic
//! interpolants", *SIAM J. Sci. Stat. Comput.* 5(2), 300–304, 1984; the end rule as in
//! C. Moler, *Numerical Computing with MATLAB*, 2004, §3.6 `pchip`, and scipy's
//! `PchipInterpolator`). Linear data get their exact slope everywhere, so a linear function
//! is reproduced exactly. With two nodes the interpolant is the straight line.

/// The PCHIP slopes at the nodes `x` (strictly increasing, at least two) of the values `y`.
pub fn slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    assert!(
        n >= 2 && y.len() == n,
        "pchip needs two or more nodes and one value per node"
    );
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
    if n == 2 {
        return vec![delta[0]; 2];
    }
    let mut d = vec![0.0; n];
    for k in 1..n - 1 {
        let (a, b) = (delta[k - 1], delta[k]);
        if a * b > 0.0 {
            let w1 = 2.0 * h[k] + h[k - 1];
            let w2 = h[k] + 2.0 * h[k - 1];
            d[k] = (w1 + w2) / (w1 / a + w2 / b);
        }
    }
    d[0] = end_slope(h[0], h[1], delta[0], delta[1]);
    d[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    d
}

/// The shape-preserving three-point end slope (Moler 2004, `pchipend`).
fn end_slope(h0: f64, h1: f64, del0: f64, del1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * del0 - h0 * del1) / (h0 + h1);
    if d.signum() != del0.signum() || del0 == 0.0 {
        0.0
    } else if del0.signum() != del1.signum() && d.abs() > 3.0 * del0.abs() {
        3.0 * del0
    } else {
        d
    }
}

/// The cubic Hermite basis on `t ∈ [0, 1]`: `(h00, h10, h01, h11)` (value at the left node,
/// slope at the left node times the interval, value at the right, slope at the right) and
/// their derivatives with respect to `t`.
pub fn hermite(t: f64) -> ([f64; 4], [f64; 4]) {
    let t2 = t * t;
    let t3 = t2 * t;
    (
        [
            2.0 * t3 - 3.0 * t2 + 1.0,
            t3 - 2.0 * t2 + t,
            -2.0 * t3 + 3.0 * t2,
            t3 - t2,
        ],
        [
            6.0 * t2 - 6.0 * t,
            3.0 * t2 - 4.0 * t + 1.0,
            -6.0 * t2 + 6.0 * t,
            3.0 * t2 - 2.0 * t,
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_data_get_their_slope() {
        let x = [0.0, 0.1, 0.35, 0.4, 1.0];
        let y: Vec<f64> = x.iter().map(|v| 3.0 - 2.0 * v).collect();
        for d in slopes(&x, &y) {
            assert!((d + 2.0).abs() < 1e-14, "{d}");
        }
    }

    #[test]
    fn a_local_extremum_gets_a_flat_slope() {
        let d = slopes(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0]);
        assert_eq!(d[1], 0.0);
    }
}
