//! Stationary second-order statistics of a linear system driven by white noise, exactly, by
//! Lyapunov equation (no Monte Carlo).
//!
//! For `x' = A·x + G·r`, `r` white with intensity `W` (`E{r(t)r(s)ᵀ} = W·δ(t − s)`), and
//! outputs `y = C·x`, the stationary covariance is `Σ_y = C·P·Cᵀ` with
//! `A·P + P·Aᵀ + G·W·Gᵀ = 0` (Kwakernaak & Sivan 1972, §1.11) — when it exists.
//!
//! It exists for an output exactly when every mode that the noise excites and the output
//! sees is asymptotically stable. So each request is first reduced to its minimal part:
//! the controllability staircase of `(A, G)` keeps the excited states, the observability
//! staircase of that part against `C` keeps what the outputs see
//! ([`rideheight_equations::controllability`], [`rideheight_equations::observability`]).
//! If the minimal part is Hurwitz, `P` comes from [`rideheight_equations::lyapunov()`]
//! (Bartels–Stewart); otherwise the answer is [`Stationary::Unbounded`] with the modes that
//! make the variance grow without bound. The paper's undamped tyres are the example: the
//! road excites them, so tyre deflection has no stationary variance, while the chassis
//! outputs, which the tyres do not reach, do.

use crate::{ControlError, Mat};
use rideheight_equations::{Mode, controllability, lyapunov, observability};

/// The stationary covariance of some outputs, or why there is none.
#[derive(Clone, Debug)]
pub enum Stationary {
    /// `Σ_y = C·P·Cᵀ` (p×p).
    Bounded(Mat),
    /// The variance grows without bound: these modes are excited by the noise, seen by the
    /// outputs, and not asymptotically stable.
    Unbounded(Vec<Mode>),
}

impl Stationary {
    /// The covariance if bounded.
    pub fn bounded(&self) -> Option<&Mat> {
        match self {
            Self::Bounded(m) => Some(m),
            Self::Unbounded(_) => None,
        }
    }
}

/// Stationary covariance of `y = C·x` for `x' = A·x + G·r`, `r` white of intensity `W`.
pub fn output_covariance(a: &Mat, g: &Mat, w: &Mat, c: &Mat) -> Result<Stationary, ControlError> {
    let n = a.nrows();
    let p = c.nrows();
    // Excited part.
    let ctrl = controllability(a, g, None)?;
    let s = &ctrl.staircase;
    let nr = s.n_controllable;
    if nr == 0 {
        return Ok(Stationary::Bounded(Mat::zeros(p, p)));
    }
    let z1 = s.z.columns(0, nr).into_owned();
    let ar = s.a.view((0, 0), (nr, nr)).into_owned();
    let gr = s.b.rows(0, nr).into_owned();
    let cr = c * &z1;
    // Seen part of the excited part: observability staircase of (A_r, C_r); in its
    // coordinates the observable block leads and evolves on its own.
    let obs = observability(&ar, &cr, None)?;
    let so = &obs.staircase;
    let no = so.n_controllable;
    if no == 0 {
        return Ok(Stationary::Bounded(Mat::zeros(p, p)));
    }
    let zo = so.z.columns(0, no).into_owned();
    let ao = zo.transpose() * &ar * &zo;
    let go = zo.transpose() * &gr;
    let co = &cr * &zo;
    let eig = rideheight_equations::eigenvalues(&ao)?;
    let tol = 1e2 * (n as f64) * f64::EPSILON * ao.norm().max(1.0);
    if eig.iter().any(|e| e.0 >= -tol) {
        // Describe the offending modes in the original states.
        let basis = &z1 * &zo;
        let modes = rideheight_equations::mode::describe(&ao, &basis, 1e-8, None)
            .into_iter()
            .filter(|m| m.re >= -tol)
            .collect();
        return Ok(Stationary::Unbounded(modes));
    }
    let q = &go * w * go.transpose();
    let q = (&q + q.transpose()) * 0.5;
    let po = lyapunov(&ao, &q)?.x;
    let sy = &co * po * co.transpose();
    Ok(Stationary::Bounded((&sy + sy.transpose()) * 0.5))
}

/// `E|X·Y|` for zero-mean jointly Gaussian `X`, `Y` with covariance `[[sxx, sxy], [sxy, syy]]`:
/// `(2/π)·σx·σy·(√(1 − ρ²) + ρ·arcsin ρ)` (the absolute moment of a Gaussian product; e.g.
/// Nabeya, "Absolute moments in 2-dimensional normal distribution", Ann. Inst. Stat. Math. 3
/// (1951) 2–6).
pub fn mean_abs_product(sxx: f64, sxy: f64, syy: f64) -> f64 {
    let (sx, sy) = (sxx.max(0.0).sqrt(), syy.max(0.0).sqrt());
    if sx == 0.0 || sy == 0.0 {
        return 0.0;
    }
    let rho = (sxy / (sx * sy)).clamp(-1.0, 1.0);
    2.0 / std::f64::consts::PI * sx * sy * ((1.0 - rho * rho).sqrt() + rho * rho.asin())
}

/// `P(Y ≤ −h)` for `Y ~ N(0, σ²)`: `½·erfc(h/(σ√2))`.
pub fn gaussian_tail(h: f64, sigma: f64) -> f64 {
    if sigma <= 0.0 {
        return if h <= 0.0 { 1.0 } else { 0.0 };
    }
    0.5 * erfc(h / (sigma * std::f64::consts::SQRT_2))
}

/// Complementary error function (W. J. Cody's rational Chebyshev approximations as in
/// Numerical Recipes' `erfcc`, relative error < 1.2e-7 everywhere).
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.26551223
            + t * (1.00002368
                + t * (0.37409196
                    + t * (0.09678418
                        + t * (-0.18628806
                            + t * (0.27886807
                                + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
            .exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_dof_oscillator_closed_form() {
        // x'' + 2ζω x' + ω² x = r, r white of intensity W: var(x) = W/(4ζω³),
        // var(x') = W/(4ζω) (Crandall & Mark, Random Vibration in Mechanical Systems, 1963).
        let (om, zeta, wn) = (3.0f64, 0.2f64, 2.5f64);
        let a = Mat::from_row_slice(2, 2, &[0.0, 1.0, -om * om, -2.0 * zeta * om]);
        let g = Mat::from_row_slice(2, 1, &[0.0, 1.0]);
        let w = Mat::from_element(1, 1, wn);
        let c = Mat::identity(2, 2);
        let s = output_covariance(&a, &g, &w, &c).unwrap();
        let s = s.bounded().unwrap();
        assert!((s[(0, 0)] - wn / (4.0 * zeta * om.powi(3))).abs() < 1e-14);
        assert!((s[(1, 1)] - wn / (4.0 * zeta * om)).abs() < 1e-13);
        assert!(s[(0, 1)].abs() < 1e-14);
    }

    #[test]
    fn undamped_mode_is_unbounded_only_where_seen() {
        // An undamped oscillator driven by noise beside a stable state it does not reach.
        let a = Mat::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -4.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        let g = Mat::from_row_slice(3, 2, &[0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
        let w = Mat::identity(2, 2);
        let seen = output_covariance(&a, &g, &w, &Mat::from_row_slice(1, 3, &[1.0, 0.0, 0.0])).unwrap();
        match seen {
            Stationary::Unbounded(m) => assert!(m.iter().all(|m| (m.im.abs() - 2.0).abs() < 1e-12)),
            Stationary::Bounded(_) => panic!("must be unbounded"),
        }
        let other = output_covariance(&a, &g, &w, &Mat::from_row_slice(1, 3, &[0.0, 0.0, 1.0])).unwrap();
        assert!((other.bounded().unwrap()[(0, 0)] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn helpers() {
        assert!((erfc(0.0) - 1.0).abs() < 1e-7);
        assert!((gaussian_tail(1.0, 1.0) - 0.158655254).abs() < 1e-7);
        // Independent: E|XY| = (2/π) σx σy; identical: E|X²| = σ².
        assert!((mean_abs_product(4.0, 0.0, 9.0) - 2.0 / std::f64::consts::PI * 6.0).abs() < 1e-14);
        assert!((mean_abs_product(4.0, 4.0, 4.0) - 4.0).abs() < 1e-12);
    }
}
