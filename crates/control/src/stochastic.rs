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
//!
//! A mode the output sees that is not asymptotically stable but that the noise does not
//! excite gives no stationary value either ([`Stationary::Unstable`]): from zero the output
//! stays at zero, but any initial offset or any disturbance the model leaves out persists or
//! grows, so the zero is not a statistic of the car. The passive paper car is the example:
//! without springs the road never reaches the chassis, whose aerodynamic negative spring
//! makes it diverge at +9.2 rad/s. This is checked on the observable part of `(A, C)` (the
//! observability staircase of the whole system).
//!
//! Before either staircase the request is reduced **structurally**, exactly: a state that no
//! chain of nonzero entries of `A` connects to a column of `G` (not excited) or to a nonzero
//! column of `C` (not seen) is dropped by selecting rows and columns, which rounds nothing
//! (Lin 1974's structural controllability; e.g. Reinschke, *Multivariable Control: A
//! Graph-theoretic Approach*, 1988, ch. 3). The numerical staircases then work only on what
//! the structure cannot settle. This matters where states differ in scale by many orders (a
//! force in newtons beside a displacement in metres): the orthogonal staircase mixes them, and
//! a coupling that is exactly zero in the model comes back as rounding of order `ε·‖A‖`, which
//! its rank decision may take for a real one (the paper's undamped wheel hop, exactly unseen
//! by a chassis output, was once reported as making it unbounded).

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
    /// No stationary value although the noise does not excite them: these modes are seen by
    /// the outputs and not asymptotically stable (any initial offset or unmodelled
    /// disturbance persists or grows).
    Unstable(Vec<Mode>),
}

impl Stationary {
    /// The covariance if bounded.
    pub fn bounded(&self) -> Option<&Mat> {
        match self {
            Self::Bounded(m) => Some(m),
            Self::Unbounded(_) | Self::Unstable(_) => None,
        }
    }
}

/// Stationary covariance of `y = C·x` for `x' = A·x + G·r`, `r` white of intensity `W`
/// (module docs: excited and seen part by staircases, then Bartels–Stewart; the seen part of
/// the whole system must be asymptotically stable too).
pub fn output_covariance(a: &Mat, g: &Mat, w: &Mat, c: &Mat) -> Result<Stationary, ControlError> {
    let n = a.nrows();
    let keep = structural_part(a, Some(g), c);
    let s = if keep.is_empty() {
        Stationary::Bounded(Mat::zeros(c.nrows(), c.nrows()))
    } else if keep.len() == n {
        excited_covariance(a, g, w, c, None)?
    } else {
        let (ak, gk, ck) = select(a, g, c, &keep);
        excited_covariance(&ak, &gk, w, &ck, Some((&keep, n)))?
    };
    if let Stationary::Bounded(_) = &s {
        let unstable = seen_unstable_modes(a, c)?;
        if !unstable.is_empty() {
            return Ok(Stationary::Unstable(unstable));
        }
    }
    Ok(s)
}

/// The states, in order, that a chain of nonzero entries of `A` connects from a nonzero row
/// of `G` (when given) and to a nonzero column of `C` (module docs: the structural part).
/// State `j` drives state `i` when `A[i, j] ≠ 0`.
pub fn structural_part(a: &Mat, g: Option<&Mat>, c: &Mat) -> Vec<usize> {
    let n = a.nrows();
    // Forward from the excited states: j → i when A[i, j] ≠ 0.
    let reach = |start: Vec<bool>, forward: bool| -> Vec<bool> {
        let mut mark = start;
        let mut stack: Vec<usize> = (0..n).filter(|&i| mark[i]).collect();
        while let Some(j) = stack.pop() {
            for i in 0..n {
                let entry = if forward { a[(i, j)] } else { a[(j, i)] };
                if !mark[i] && entry != 0.0 {
                    mark[i] = true;
                    stack.push(i);
                }
            }
        }
        mark
    };
    let excited = match g {
        Some(g) => reach((0..n).map(|i| g.row(i).iter().any(|&v| v != 0.0)).collect(), true),
        None => vec![true; n],
    };
    let seen = reach((0..n).map(|j| c.column(j).iter().any(|&v| v != 0.0)).collect(), false);
    (0..n).filter(|&i| excited[i] && seen[i]).collect()
}

/// `A`, `G`, `C` on the states `keep` only.
fn select(a: &Mat, g: &Mat, c: &Mat, keep: &[usize]) -> (Mat, Mat, Mat) {
    let k = keep.len();
    let ak = Mat::from_fn(k, k, |i, j| a[(keep[i], keep[j])]);
    let gk = Mat::from_fn(k, g.ncols(), |i, j| g[(keep[i], j)]);
    let ck = Mat::from_fn(c.nrows(), k, |i, j| c[(i, keep[j])]);
    (ak, gk, ck)
}

/// The modes of `A` that `C` sees and that are not asymptotically stable (`Re λ ≥ −tol`,
/// `tol = 100·n·ε·‖A‖`), from the observability staircase of `(A, C)`.
pub fn seen_unstable_modes(a: &Mat, c: &Mat) -> Result<Vec<Mode>, ControlError> {
    let n_all = a.nrows();
    let keep = structural_part(a, None, c);
    if keep.is_empty() {
        return Ok(Vec::new());
    }
    let (a, _, c) = select(a, &Mat::zeros(n_all, 0), c, &keep);
    let n = a.nrows();
    let obs = observability(&a, &c, None)?;
    let so = &obs.staircase;
    let no = so.n_controllable;
    if no == 0 {
        return Ok(Vec::new());
    }
    let zo = so.z.columns(0, no).into_owned();
    let ao = zo.transpose() * &a * &zo;
    let tol = 1e2 * (n as f64) * f64::EPSILON * ao.norm().max(1.0);
    let eig = rideheight_equations::eigenvalues(&ao)?;
    if eig.iter().all(|e| e.0 < -tol) {
        return Ok(Vec::new());
    }
    Ok(
        rideheight_equations::mode::describe(&ao, &embed_rows(&zo, &keep, n_all), 1e-8, None)
            .into_iter()
            .filter(|m| m.re >= -tol)
            .collect(),
    )
}

/// The rows of `basis` (over the states `keep`) placed at those states among `n_all`.
fn embed_rows(basis: &Mat, keep: &[usize], n_all: usize) -> Mat {
    let mut full = Mat::zeros(n_all, basis.ncols());
    for (i, &r) in keep.iter().enumerate() {
        full.row_mut(r).copy_from(&basis.row(i));
    }
    full
}

/// The excited-and-seen part only (module docs). `embed`: the original states of these ones
/// and the original number of states, to name offending modes in the original states.
fn excited_covariance(
    a: &Mat,
    g: &Mat,
    w: &Mat,
    c: &Mat,
    embed: Option<(&[usize], usize)>,
) -> Result<Stationary, ControlError> {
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
        let mut basis = &z1 * &zo;
        if let Some((keep, n_all)) = embed {
            basis = embed_rows(&basis, keep, n_all);
        }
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

/// Complementary error function `erfc(x) = (2/√π)·∫ₓ^∞ e^(−t²) dt`, to full double precision.
///
/// Method: `libm`'s `erfc` (the Rust port of musl's, itself from FreeBSD's `s_erf.c`, Sun
/// Microsystems 1993): rational approximations on `[0, 0.84375)`, `[0.84375, 1.25)`,
/// `[1.25, 1/0.35)` and `[1/0.35, 28)` with `erfc(x) = exp(−x² − 0.5625 + R/S)/x` in the tail;
/// errors below 1 ulp as the source states. (This replaces the Numerical Recipes `erfcc`
/// Chebyshev fit used before, whose relative error is up to 1.2e-7.)
pub fn erfc(x: f64) -> f64 {
    libm::erfc(x)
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
            Stationary::Bounded(_) | Stationary::Unstable(_) => panic!("must be unbounded"),
        }
        let other = output_covariance(&a, &g, &w, &Mat::from_row_slice(1, 3, &[0.0, 0.0, 1.0])).unwrap();
        assert!((other.bounded().unwrap()[(0, 0)] - 0.5).abs() < 1e-15);
    }

    /// erfc against 40-digit values from mpmath 1.3 (`mp.mp.dps = 40; mp.erfc(mp.mpf(x))`,
    /// printed to 20 digits), across the approximation intervals and deep into the tail, and
    /// the Gaussian tail `½·erfc(h/√2)` at 1…5 σ. The old Numerical Recipes `erfcc` failed
    /// this at 1e-12 (its relative error reaches 1.2e-7).
    #[test]
    fn erfc_is_full_precision() {
        let cases = [
            (0.1, 0.8875370839817151078),
            (0.5, 0.47950012218695346232),
            (1.0, 0.15729920705028513066),
            (2.0, 0.0046777349810472658379),
            (3.0, 0.000022090496998585441373),
            (5.0, 1.5374597944280348502e-12),
            (10.0, 2.088487583762544757e-45),
            (20.0, 5.3958656116079009289e-176),
            (26.0, 5.6631924088561428465e-296),
            (-1.0, 1.8427007929497148693),
            (-3.0, 1.9999779095030014146),
        ];
        for (x, want) in cases {
            let got = erfc(x);
            assert!(
                ((got - want) / want).abs() < 4.0 * f64::EPSILON,
                "erfc({x}) = {got:e}, want {want:e}"
            );
        }
        for (h, want) in [
            (1.0, 0.15865525393145705141),
            (2.0, 0.0227501319481792072),
            (3.0, 0.0013498980316300945267),
            (5.0, 2.8665157187919391167e-7),
        ] {
            // The argument h/√2 is rounded, and erfc amplifies a relative change of its
            // argument x by 2x² + 1 (25 at 5 σ): the bound allows for that.
            let got = gaussian_tail(h, 1.0);
            let kappa = 1.0 + h * h;
            assert!(
                ((got - want) / want).abs() < 4.0 * kappa * f64::EPSILON,
                "tail at {h} σ: {got:e}, want {want:e}"
            );
        }
    }

    /// A badly scaled case built like the paper's car on a local track: an undamped
    /// oscillator (the wheel hop, excited) beside a stable chassis whose output never sees
    /// it, with an orthogonal-staircase-unfriendly scale gap (a 1e6 feedback gain). The
    /// structural reduction drops the oscillator exactly; the chassis variance is the closed
    /// form of the one-degree-of-freedom oscillator.
    #[test]
    fn exactly_unseen_undamped_mode_leaves_a_badly_scaled_output_bounded() {
        let (om, zeta, k) = (164.56f64, 0.3f64, 1e6f64);
        // States: wheel x, wheel v, chassis z, chassis ż; chassis driven by the noise too.
        #[rustfmt::skip]
        let a = Mat::from_row_slice(4, 4, &[
            0.0, 1.0, 0.0, 0.0,
            -om * om, 0.0, k / 1e4, 0.0,
            0.0, 0.0, 0.0, 1.0,
            0.0, 0.0, -k / 1e4, -2.0 * zeta * (k / 1e4).sqrt(),
        ]);
        let g = Mat::from_row_slice(4, 1, &[0.0, om * om, 0.0, 1.0]);
        let w = Mat::identity(1, 1);
        let c = Mat::from_row_slice(1, 4, &[0.0, 0.0, 1.0, 0.0]);
        assert_eq!(structural_part(&a, Some(&g), &c), vec![2, 3]);
        let wn = (k / 1e4).sqrt();
        let want = 1.0 / (4.0 * zeta * wn.powi(3));
        let got = output_covariance(&a, &g, &w, &c).unwrap().bounded().unwrap()[(0, 0)];
        assert!(((got - want) / want).abs() < 1e-12, "{got:e} vs {want:e}");
        // The wheel itself is unbounded, and named by its states.
        let cw = Mat::from_row_slice(1, 4, &[1.0, 0.0, 0.0, 0.0]);
        match output_covariance(&a, &g, &w, &cw).unwrap() {
            Stationary::Unbounded(m) => {
                assert!(m.iter().all(|m| (m.im.abs() - om).abs() < 1e-9 * om));
                assert!(m.iter().all(|m| m.states.iter().all(|s| s.0 < 2)));
            }
            other => panic!("must be unbounded, got {other:?}"),
        }
    }

    #[test]
    fn unexcited_unstable_mode_has_no_stationary_value() {
        // x1' = 3·x1 (unstable, no noise) beside a noisy stable x2' = −x2 + r.
        let a = Mat::from_row_slice(2, 2, &[3.0, 0.0, 0.0, -1.0]);
        let g = Mat::from_row_slice(2, 1, &[0.0, 1.0]);
        let w = Mat::identity(1, 1);
        match output_covariance(&a, &g, &w, &Mat::from_row_slice(1, 2, &[1.0, 0.0])).unwrap() {
            Stationary::Unstable(m) => assert!(m.len() == 1 && (m[0].re - 3.0).abs() < 1e-12),
            other => panic!("must be unstable, got {other:?}"),
        }
        let s = output_covariance(&a, &g, &w, &Mat::from_row_slice(1, 2, &[0.0, 1.0])).unwrap();
        assert!((s.bounded().unwrap()[(0, 0)] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn helpers() {
        assert_eq!(erfc(0.0), 1.0);
        assert!((gaussian_tail(1.0, 1.0) - 0.158655254).abs() < 1e-7);
        // Independent: E|XY| = (2/π) σx σy; identical: E|X²| = σ².
        assert!((mean_abs_product(4.0, 0.0, 9.0) - 2.0 / std::f64::consts::PI * 6.0).abs() < 1e-14);
        assert!((mean_abs_product(4.0, 4.0, 4.0) - 4.0).abs() < 1e-12);
    }
}
