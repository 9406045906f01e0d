//! Stage 1: validate the data, scale it, and balance it.
//!
//! Every later stage works on a problem whose entries are of order one, so that no rank
//! decision, norm or product depends on the units the caller chose (a weight ρ of 1e-13 or
//! 1e300, entries near the overflow threshold), and on a diagonal change of state coordinates
//! that evens out the magnitudes the units put into the data (CAREX 2.7 mixes 0.35 and 1e9).
//!
//! # Scalings (all by powers of two, so exact)
//!
//! - Time (CARE only): `(A, Q, R) → (A/τ, Q/τ, R·τ)` keeps `X` and scales every eigenvalue by
//!   `1/τ`; `τ` brings `‖A‖_max` to order one.
//! - Solution: `X = α·X̃` solves the equation for `(Q/α, R/α, N/α)`; `α` evens out the cost and
//!   control terms (`‖Q/α‖ ≈ ‖α·G‖`, as Laub's σ-scaling of the Hamiltonian does).
//!
//! The relative residual of the normalized problem equals the caller's exactly; residuals are
//! measured on it.
//!
//! # Balancing (of the part that is solved, after the modes are classified)
//!
//! State coordinates `x = D·x̃` with `D` diagonal give `(D⁻¹AD, D⁻¹B, DQD, DN)` and
//! `X̃ = D·X·D`. `D` is the symplectic diagonal balancing of the Hamiltonian
//! `[[A, G], [Q, −Aᵀ]]` with `diag(D, D⁻¹)`: P. Benner, "Symplectic balancing of Hamiltonian
//! matrices", SIAM J. Sci. Comput. 22 (2001) 1885–1904 (SLICOT `MB04DD`). State `i` scaled by
//! `f` multiplies column `i` of the Hamiltonian (column `i` of `A`, row `i` of `Q`) by `f` and
//! divides row `i` (row `i` of `A` and of `G`) by `f`; the sweep of LAPACK's `DGEBAL` (2-norms,
//! James, Langou & Lowery 2014) evens them out. For a double integrator with weight `q` and
//! input gain `g` it reaches the scale `(qg)^{1/4}` of the eigenvalues, where the unbalanced
//! Hamiltonian's norm is `(qg)^{1/2}`: that is what keeps a large weight (ρ = 1e300) solvable.
//! The DARE uses the same coordinates (its symplectic pencil has the same blocks).

use super::Time;
use crate::accurate::{accurate_product, refined_solve};
use crate::error::EquationError;
use crate::{Mat, validate};
use nalgebra::{Cholesky, Dyn, SymmetricEigen};

/// One Riccati problem's data, `0 = Q + AᵀX + XA − (XB + N)R⁻¹(BᵀX + Nᵀ)` (CARE) or
/// `0 = AᵀXA − X − (AᵀXB + N)(R + BᵀXB)⁻¹(BᵀXA + Nᵀ) + Q` (DARE), with what can be derived
/// from it.
#[derive(Clone)]
pub(crate) struct Data {
    pub a: Mat,
    pub b: Mat,
    pub q: Mat,
    pub r: Mat,
    pub n_cross: Option<Mat>,
    /// Present where `R` is positive definite (Cholesky succeeds).
    pub inv: Option<RInverse>,
}

/// What `R⁻¹` gives: the cross-term-free form `Â = A − BR⁻¹Nᵀ`, `Q̂ = Q − NR⁻¹Nᵀ`,
/// `G = BR⁻¹Bᵀ`, each formed with compensated products and, where `R` is not well
/// conditioned, refined solves.
#[derive(Clone)]
pub(crate) struct RInverse {
    pub chol: Cholesky<f64, Dyn>,
    /// `cond(R) > 10³`: solves with `R` are refined to working precision (a plain solve
    /// would carry a relative error of `cond(R)·ε`); below it a plain solve is within
    /// `2e-13` and refinement would only cost time (half of a CARE with m = n = 200).
    pub refine: bool,
    pub g: Mat,
    pub a_hat: Mat,
    pub q_hat: Mat,
}

impl Data {
    /// `Â` (or `A` where there is no cross term).
    pub fn a_hat(&self) -> &Mat {
        self.inv.as_ref().map_or(&self.a, |i| &i.a_hat)
    }
    /// `Q̂` (or `Q`).
    pub fn q_hat(&self) -> &Mat {
        self.inv.as_ref().map_or(&self.q, |i| &i.q_hat)
    }
    /// Whether the cross-term-free form exists (no cross term, or `R` invertible).
    pub fn has_cross_free_form(&self) -> bool {
        self.n_cross.is_none() || self.inv.is_some()
    }

    /// `R⁻¹·F`, refined where `R` is not well conditioned.
    pub fn r_solve(&self, f: &Mat) -> Option<Mat> {
        let inv = self.inv.as_ref()?;
        Some(if inv.refine {
            refined_solve(&self.r, &inv.chol, f)
        } else {
            inv.chol.solve(f)
        })
    }

    fn derive(&mut self, refine: bool) {
        self.inv = Cholesky::new(self.r.clone()).map(|chol| {
            let n = self.a.nrows();
            let solve = |f: &Mat| {
                if refine {
                    refined_solve(&self.r, &chol, f)
                } else {
                    chol.solve(f)
                }
            };
            let rinv_bt = solve(&self.b.transpose());
            let g = if n <= super::residual::ACCURATE_RESIDUAL_MAX_N {
                accurate_product(&self.b, &rinv_bt)
            } else {
                &self.b * &rinv_bt
            };
            let g = sym(g);
            let (a_hat, q_hat) = match &self.n_cross {
                Some(nc) => {
                    let rinv_nt = solve(&nc.transpose());
                    let qh = &self.q - accurate_product(nc, &rinv_nt);
                    (&self.a - accurate_product(&self.b, &rinv_nt), sym(qh))
                }
                None => (self.a.clone(), self.q.clone()),
            };
            RInverse {
                chol,
                refine,
                g,
                a_hat,
                q_hat,
            }
        });
    }

    /// Sets to zero the entries of each matrix below `n·ε` times its norm: the rounding that a
    /// projection `Zᵀ·M·Z` leaves where the exact projection is zero. Left in place, the
    /// balancing would take those entries for data and scale them up (a weight seen only on
    /// positions acquiring a velocity weight of `ε·‖Q‖`, then scaled by 10¹⁵).
    pub fn clear_rounding(&mut self) {
        let n = self.a.nrows().max(1) as f64;
        let clear = |m: &mut Mat| {
            let t = n * f64::EPSILON * m.norm();
            m.iter_mut().for_each(|v| {
                if v.abs() <= t {
                    *v = 0.0;
                }
            });
        };
        clear(&mut self.a);
        clear(&mut self.b);
        clear(&mut self.q);
        if let Some(nc) = self.n_cross.as_mut() {
            clear(nc);
        }
        if let Some(inv) = self.inv.as_mut() {
            clear(&mut inv.g);
            clear(&mut inv.a_hat);
            clear(&mut inv.q_hat);
        }
    }

    /// The same problem in the coordinates `x = D·x̃`.
    pub fn in_coordinates(&self, d: &[f64]) -> Data {
        let n = self.a.nrows();
        let mut out = Data {
            a: Mat::from_fn(n, n, |i, j| self.a[(i, j)] * d[j] / d[i]),
            b: Mat::from_fn(n, self.b.ncols(), |i, j| self.b[(i, j)] / d[i]),
            q: Mat::from_fn(n, n, |i, j| self.q[(i, j)] * d[i] * d[j]),
            r: self.r.clone(),
            n_cross: self
                .n_cross
                .as_ref()
                .map(|nc| Mat::from_fn(n, nc.ncols(), |i, j| nc[(i, j)] * d[i])),
            inv: None,
        };
        out.inv = self.inv.as_ref().map(|inv| RInverse {
            chol: inv.chol.clone(),
            refine: inv.refine,
            g: Mat::from_fn(n, n, |i, j| inv.g[(i, j)] / (d[i] * d[j])),
            a_hat: Mat::from_fn(n, n, |i, j| inv.a_hat[(i, j)] * d[j] / d[i]),
            q_hat: Mat::from_fn(n, n, |i, j| inv.q_hat[(i, j)] * d[i] * d[j]),
        });
        out
    }
}

/// A validated and scaled problem.
pub(crate) struct Problem {
    pub time: Time,
    /// `X = α·X̃` (solution scaling).
    pub alpha: f64,
    /// Time scaling: eigenvalues of the normalized problem are `λ/τ` (1 for the DARE).
    pub tau: f64,
    /// α and τ applied, the caller's coordinates.
    pub norm: Data,
    /// Whether `Q̂` is positive semidefinite (always, unless indefinite weights are allowed).
    pub q_psd: bool,
    /// `R` is positive definite but so ill-conditioned that forming `R⁻¹` loses the answer
    /// (`cond(R) > 1/(10⁴·ε)`): only the extended pencil, which never inverts `R`, is used.
    pub r_ill_conditioned: bool,
}

fn sym(m: Mat) -> Mat {
    (&m + m.transpose()) * 0.5
}

/// Largest absolute entry (overflow-free, unlike a Frobenius norm of huge entries).
pub(crate) fn amax(m: &Mat) -> f64 {
    m.iter().fold(0.0f64, |a, &v| a.max(v.abs()))
}

/// The power of two nearest to `v` (`v > 0` finite), clamped to a safe exponent range.
pub(crate) fn pow2(v: f64) -> f64 {
    if !(v > 0.0) || !v.is_finite() {
        return 1.0;
    }
    2f64.powi(v.log2().round().clamp(-1000.0, 1000.0) as i32)
}

/// Validates the caller's data and builds the scaled problem.
pub(crate) fn prepare(
    time: Time,
    a: &Mat,
    b: &Mat,
    q: &Mat,
    r: &Mat,
    n_cross: Option<&Mat>,
    allow_indefinite_q: bool,
    rank_tolerance: Option<f64>,
) -> Result<Problem, EquationError> {
    let n = validate::square("A", a)?;
    validate::shape("B", b, n, b.ncols(), || format!("n×m with n = {n} (the order of A)"))?;
    let m = b.ncols();
    if m == 0 {
        return Err(EquationError::Dimension {
            argument: "B",
            expected: format!("{n}×m with m ≥ 1"),
            rows: b.nrows(),
            cols: 0,
        });
    }
    validate::shape("Q", q, n, n, || format!("{n}×{n} (the order of A)"))?;
    validate::shape("R", r, m, m, || format!("{m}×{m} (the number of columns of B)"))?;
    if let Some(nc) = n_cross {
        validate::shape("N", nc, n, m, || format!("{n}×{m} (the shape of B)"))?;
    }
    for (name, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        validate::finite(name, mat)?;
    }
    if let Some(nc) = n_cross {
        validate::finite("N", nc)?;
    }
    if let Some(t) = rank_tolerance
        && !(t >= 0.0 && t.is_finite())
    {
        return Err(EquationError::BadOption {
            option: "rank_tolerance",
            value: t,
            allowed: "a finite number ≥ 0",
        });
    }
    // Symmetry is judged on the caller's data; everything after on scaled copies.
    let q = validate::symmetric("Q", q)?;
    let r = validate::symmetric("R", r)?;

    // Time and solution scaling from the largest entries (overflow-free). The size of G =
    // B R⁻¹ Bᵀ without forming it: ‖B‖²/‖R‖ (an underestimate where R is ill-conditioned,
    // which only makes α smaller). Time is scaled to the larger of ‖A‖ and the closed-loop
    // bandwidth √(‖Q‖‖G‖) that a large weight brings, so that the Hamiltonian has norm of
    // order one at every weight.
    let (aa, qa, ba, ra) = (amax(a), amax(&q), amax(b), amax(&r));
    let g_sqrt = if ra > 0.0 { ba / ra.sqrt() } else { 0.0 };
    let tau = match time {
        Time::Continuous => {
            let h = aa.max(qa.sqrt() * g_sqrt);
            if h > 0.0 { pow2(h) } else { 1.0 }
        }
        Time::Discrete => 1.0,
    };
    let (a1, q1, r1) = (a / tau, &q / tau, &r * tau);
    let (qa, ra) = (qa / tau, ra * tau);
    let g_size = if ra > 0.0 { ba * (ba / ra) } else { 0.0 };
    let alpha = match time {
        Time::Continuous => {
            if qa > 0.0 && g_size > 0.0 {
                pow2((qa.sqrt() / g_size.sqrt()).max(f64::MIN_POSITIVE))
            } else if g_size > 0.0 {
                pow2(1.0 / g_size)
            } else {
                pow2(qa)
            }
        }
        // The DARE's X is of the size of Q where the cost dominates and of R/‖B‖² where the
        // control effort does (an unstable mode mirrored at small Q): scale by the larger so
        // that neither Q/α nor R/α is large.
        Time::Discrete => {
            let r_size = if ra > 0.0 && ba > 0.0 { (ra / ba) / ba } else { 0.0 };
            let size = qa.max(r_size);
            if size > 0.0 && size.is_finite() {
                pow2(size)
            } else {
                1.0
            }
        }
    };
    let mut norm = Data {
        a: a1,
        b: b.clone(),
        q: &q1 / alpha,
        r: &r1 / alpha,
        n_cross: n_cross.map(|nc| nc / alpha),
        inv: None,
    };
    for (name, mat) in [("A", &norm.a), ("Q", &norm.q), ("R", &norm.r)] {
        if !mat.iter().all(|v| v.is_finite()) {
            return Err(EquationError::BadOption {
                option: name_static(name),
                value: f64::INFINITY,
                allowed: "entries whose scaled size stays within the range of float64",
            });
        }
    }

    // R: positive definite for the CARE (its inverse is part of the equation), positive
    // semidefinite for the DARE (only R + BᵀXB must be invertible).
    let eig = SymmetricEigen::new(norm.r.clone()).eigenvalues;
    let lmax = eig.iter().fold(0.0f64, |acc, &v| acc.max(v.abs()));
    let lmin = eig.iter().copied().fold(f64::INFINITY, f64::min);
    norm.derive(!(lmin >= 1e-3 * lmax));
    let psd_tol = 1e3 * (m as f64) * f64::EPSILON * lmax;
    match time {
        Time::Continuous => {
            if norm.inv.is_none() || lmin <= 0.0 && lmin < -psd_tol {
                return Err(EquationError::NotPositiveDefinite {
                    argument: "R",
                    min_eigenvalue: lmin * alpha / tau,
                    tolerance: 0.0,
                });
            }
        }
        Time::Discrete => {
            if lmin < -psd_tol {
                return Err(EquationError::NotPositiveSemidefinite {
                    argument: "R",
                    min_eigenvalue: lmin * alpha,
                    tolerance: psd_tol * alpha,
                    hint: "",
                });
            }
        }
    }
    let r_ill_conditioned = !(lmin > 1e4 * f64::EPSILON * lmax) || norm.inv.is_none();

    let q_psd = if !allow_indefinite_q {
        validate::positive_semidefinite("Q", &norm.q).map_err(|e| rescale_psd_error(e, alpha * tau))?;
        if n_cross.is_some() && norm.inv.is_some() && !r_ill_conditioned {
            validate::positive_semidefinite("Q − N·R⁻¹·Nᵀ", norm.q_hat())
                .map_err(|e| rescale_psd_error(e, alpha * tau))?;
        }
        true
    } else {
        norm.inv.is_some() && validate::positive_semidefinite("Q", norm.q_hat()).is_ok()
    };

    Ok(Problem {
        time,
        alpha,
        tau,
        norm,
        q_psd,
        r_ill_conditioned,
    })
}

fn name_static(name: &str) -> &'static str {
    match name {
        "A" => "A",
        "Q" => "Q",
        _ => "R",
    }
}

/// Reports a definiteness failure in the caller's units.
fn rescale_psd_error(e: EquationError, scale: f64) -> EquationError {
    match e {
        EquationError::NotPositiveSemidefinite {
            argument,
            min_eigenvalue,
            tolerance,
            ..
        } => EquationError::NotPositiveSemidefinite {
            argument,
            min_eigenvalue: min_eigenvalue * scale,
            tolerance: tolerance * scale,
            hint: " (for an indefinite weight, as in H∞-type problems, pass --allow-indefinite-q, or RiccatiOptions::allow_indefinite_q in the library)",
        },
        other => other,
    }
}

/// The symplectic diagonal balancing of the Hamiltonian `[[A, G], [Q, −Aᵀ]]` (module docs):
/// `D = diag(d)`, powers of two. Where `R` has no inverse, `G` is replaced by the
/// pattern-preserving stand-in `B·Bᵀ` (it only steers the scaling).
pub(crate) fn symplectic_balance(p: &Data) -> Vec<f64> {
    const BALANCE_SWEEPS: usize = 12;
    // Keeps every scaled entry far from overflow and underflow.
    const MAX_SCALE: f64 = 1.0715086071862673e301; // 2^1000
    let n = p.a.nrows();
    let a = p.a_hat();
    let q = p.q_hat();
    let g_owned;
    let g = match &p.inv {
        Some(inv) => &inv.g,
        None => {
            g_owned = &p.b * p.b.transpose();
            &g_owned
        }
    };
    let mut d = vec![1.0f64; n];
    // Work on squared magnitudes of the current scaled entries.
    let mut a = a.clone();
    let mut g = g.clone();
    let mut q = q.clone();
    let norms = |a: &Mat, g: &Mat, q: &Mat, i: usize| {
        let mut c = 0.0f64;
        let mut r = 0.0f64;
        for j in 0..n {
            if j != i {
                c += a[(j, i)] * a[(j, i)];
                r += a[(i, j)] * a[(i, j)];
            }
            c += q[(i, j)] * q[(i, j)];
            r += g[(i, j)] * g[(i, j)];
        }
        (c.sqrt(), r.sqrt())
    };
    // A few sweeps: each fixes the scale of every state against the others, and the
    // diagonal terms of Q and G (scaled by f² where the estimate counts f) can make the
    // criterion oscillate between neighbouring powers of two.
    for _sweep in 0..BALANCE_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            let (mut c, mut r) = norms(&a, &g, &q, i);
            if c == 0.0 || r == 0.0 || !c.is_finite() || !r.is_finite() {
                continue;
            }
            let s = c + r;
            let mut f = 1.0f64;
            while c < r / 2.0 && d[i] * f < MAX_SCALE {
                c *= 2.0;
                r /= 2.0;
                f *= 2.0;
            }
            while c >= r * 2.0 && d[i] * f > 1.0 / MAX_SCALE {
                c /= 2.0;
                r *= 2.0;
                f /= 2.0;
            }
            if c + r < 0.95 * s {
                changed = true;
                d[i] *= f;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                    g[(i, j)] /= f;
                    g[(j, i)] /= f;
                    q[(i, j)] *= f;
                    q[(j, i)] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalings_are_exact_and_balance_a_badly_scaled_hamiltonian() {
        // Entries from 1e-6 to 1e6 in A; a weight of 1e12.
        let a = Mat::from_row_slice(2, 2, &[-1.0, 1e6, 1e-6, -2.0]);
        let b = Mat::from_row_slice(2, 1, &[1e3, 1e-3]);
        let q = Mat::from_diagonal(&nalgebra::DVector::from_vec(vec![1e12, 1.0]));
        let r = Mat::identity(1, 1);
        let p = prepare(Time::Continuous, &a, &b, &q, &r, None, false, None).unwrap();
        assert_eq!(p.alpha.log2().fract(), 0.0);
        assert_eq!(p.tau.log2().fract(), 0.0);
        let d = symplectic_balance(&p.norm);
        for &v in &d {
            assert_eq!(v.log2().fract(), 0.0);
        }
        let bal = p.norm.in_coordinates(&d);
        // The balanced A is an exact diagonal similarity of the normalized one.
        for i in 0..2 {
            for j in 0..2 {
                assert_eq!(bal.a[(i, j)], p.norm.a[(i, j)] * d[j] / d[i]);
            }
        }
        let spread = |m: &Mat| {
            let nz: Vec<f64> = m.iter().map(|v| v.abs()).filter(|&v| v > 0.0).collect();
            nz.iter().fold(0.0f64, |x, &y| x.max(y)) / nz.iter().fold(f64::INFINITY, |x, &y| x.min(y))
        };
        assert!(
            spread(&bal.a) < spread(&p.norm.a),
            "{} vs {}",
            spread(&bal.a),
            spread(&p.norm.a)
        );
    }

    #[test]
    fn balancing_a_double_integrator_reaches_the_eigenvalue_scale() {
        // x1' = x2, x2' = u, cost q·x1² + u²: Hamiltonian eigenvalues have modulus (q)^{1/4}.
        let q_w = 1e200;
        let a = Mat::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = Mat::from_row_slice(2, 1, &[0.0, 1.0]);
        let q = Mat::from_diagonal(&nalgebra::DVector::from_vec(vec![q_w, 0.0]));
        let p = prepare(Time::Continuous, &a, &b, &q, &Mat::identity(1, 1), None, false, None).unwrap();
        let bal = p.norm.in_coordinates(&symplectic_balance(&p.norm));
        let g = &bal.inv.as_ref().unwrap().g;
        let h = bal.a.norm() + g.norm() + bal.q.norm();
        // Eigenvalue modulus of the normalized problem: q^{1/4}/τ.
        let lam = q_w.powf(0.25) / p.tau;
        assert!(h < 64.0 * lam, "balanced Hamiltonian norm {h:e} vs eigenvalues {lam:e}");
    }
}
