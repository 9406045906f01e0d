//! Algebraic Riccati equations, continuous (CARE) and discrete (DARE), that say what they
//! could not do.
//!
//! CARE: `AᵀX + XA − (XB + N)R⁻¹(BᵀX + Nᵀ) + Q = 0`, gain `K = R⁻¹(BᵀX + Nᵀ)`.
//!
//! DARE: `AᵀXA − X − (AᵀXB + N)(R + BᵀXB)⁻¹(BᵀXA + Nᵀ) + Q = 0`,
//! gain `K = (R + BᵀXB)⁻¹(BᵀXA + Nᵀ)`.
//!
//! # What is returned
//!
//! - Where a stabilizing solution exists (the closed loop `A − BK` Hurwitz, or Schur-stable
//!   for the DARE), it is returned.
//! - Where modes that the cost cannot see (unobservable from `Q`) are not asymptotically
//!   stable and keep a stabilizing solution from existing — the half-car's undamped tyre-hop
//!   modes — the optimal regulator for what the cost sees is returned: the minimal positive
//!   semidefinite solution, with zero gain on the unseen part. The report names every mode
//!   left where it is and says that the closed loop is not asymptotically stable, and why.
//! - Where the part of the system the cost sees is not stabilizable, the error
//!   [`EquationError::NotStabilizable`] names the modes no input reaches.
//!
//! # Method
//!
//! 1. The cross term is removed: `Â = A − B R⁻¹ Nᵀ`, `Q̂ = Q − N R⁻¹ Nᵀ`, `G = B R⁻¹ Bᵀ`.
//! 2. Orthogonal staircases ([`crate::structure`]) find the modes unobservable from `Q̂` and
//!    uncontrollable from `B`. If an unobservable mode is on the stability boundary (or an
//!    unreachable one outside it), the problem is restricted to the observable part
//!    `(A₁₁, B₁, Q₁₁)` of the observability staircase, where a stabilizing solution exists,
//!    and `X = Z₁·X₁₁·Z₁ᵀ`. That is the minimal positive semidefinite solution: in staircase
//!    coordinates `A = [[A₁₁, 0], [A₂₁, A₂₂]]`, `Q = diag(Q₁₁, 0)`, and `diag(X₁₁, 0)` solves
//!    the equation with the unobservable states' cost identically zero (Kučera, "A contribution
//!    to matrix quadratic equations", IEEE TAC 17 (1972) 344–347; Lancaster & Rodman,
//!    *Algebraic Riccati Equations*, 1995, ch. 7).
//! 3. CARE: Laub's Schur method on the scaled Hamiltonian `[[A, −σG], [−Q/σ, −Aᵀ]]`,
//!    `σ = √(‖Q‖/‖G‖)` (A. J. Laub, "A Schur method for solving algebraic Riccati equations",
//!    IEEE TAC 24 (1979) 913–921): real Schur form, stable eigenvalues reordered first,
//!    `X = σ·U₂₁U₁₁⁻¹`.
//!    DARE: the structure-preserving doubling algorithm (E. K.-W. Chu, H.-Y. Fan, W.-W. Lin,
//!    "A structure-preserving doubling algorithm for discrete-time algebraic Riccati
//!    equations", *Linear Algebra Appl.* 396 (2005) 55–80), which needs no inverse of `A`.
//! 4. Newton refinement: Newton–Kleinman steps (D. L. Kleinman, IEEE TAC 13 (1968) 114–115)
//!    with the exact line search of Benner & Byers (IEEE TAC 43 (1998) 101–107) for the CARE,
//!    Hewer's iteration (IEEE TAC 16 (1971) 382–384) for the DARE, in residual-correction
//!    form, until the residual stops decreasing.
//! 5. The report: relative residual `‖Res‖_F / Σ‖terms‖_F`; an estimate of `‖Ω⁻¹‖` for the
//!    closed-loop Lyapunov operator `Ω(Δ) = A_cᵀΔ + ΔA_c` (or `A_cᵀΔA_c − Δ`) by power
//!    iteration (a lower bound, as LAPACK's estimators give), the first-order relative
//!    condition estimate `‖Ω⁻¹‖·Σ‖terms‖/‖X‖`, and the first-order forward-error estimate
//!    `‖Ω⁻¹‖·‖Res‖/‖X‖`.

use crate::accurate::{Acc, accurate_product, refined_solve};
use crate::error::EquationError;
use crate::lyapunov::{lyap_transposed_from_schur, stein_from_schur};
use crate::mode::Mode;
use crate::schur::{Eig, RealSchur};
use crate::structure::{controllability, observability};
use crate::{Mat, validate};
use nalgebra::Cholesky;
use serde::Serialize;

/// Options for [`care`] and [`dare`]. `Default` gives the documented defaults.
#[derive(Clone, Debug)]
pub struct RiccatiOptions {
    /// Accept an indefinite `Q` (H∞-type problems such as CAREX 2.5). Default `false`: an
    /// indefinite `Q` is an error. With it, no minimal-PSD fallback is tried.
    pub allow_indefinite_q: bool,
    /// Rank tolerance for the staircases; `None`: `n·ε·max(‖A‖_F, ‖·‖_F)`.
    pub rank_tolerance: Option<f64>,
    /// Maximum Newton refinement steps (default 12; 0 disables refinement).
    pub max_refinement_steps: usize,
    /// Estimate the condition number (three extra Lyapunov solves; default `true`).
    pub estimate_condition: bool,
}

impl Default for RiccatiOptions {
    fn default() -> Self {
        Self {
            allow_indefinite_q: false,
            rank_tolerance: None,
            max_refinement_steps: 12,
            estimate_condition: true,
        }
    }
}

/// Which solution was returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolutionKind {
    /// The stabilizing solution.
    Stabilizing,
    /// The minimal positive semidefinite solution (no stabilizing solution exists).
    MinimalPsd,
}

/// What the solver did and how good the answer is.
#[derive(Clone, Debug, Serialize)]
pub struct RiccatiReport {
    /// Which solution this is.
    pub kind: SolutionKind,
    /// Method used, in words.
    pub method: String,
    /// `‖Res(X)‖_F / Σ‖terms‖_F`.
    pub relative_residual: f64,
    /// First-order relative condition estimate (None where the closed-loop Lyapunov operator
    /// is singular, e.g. when modes are left on the imaginary axis, or not estimated).
    pub condition_estimate: Option<f64>,
    /// First-order relative forward-error estimate `‖Ω⁻¹‖·‖Res‖/‖X‖`.
    pub forward_error_estimate: Option<f64>,
    /// Whether all closed-loop eigenvalues are strictly inside the stability region.
    pub closed_loop_asymptotically_stable: bool,
    /// `max Re λ(A − BK)` (CARE) or `max |λ(A − BK)|` (DARE).
    pub stability_margin: f64,
    /// First-order bound on how far the closed-loop eigenvalues may move given the
    /// forward-error estimate: `‖A_c(X + δX) − A_c(X)‖_F` with `‖δX‖ = ferr·‖X‖`.
    pub margin_uncertainty: Option<f64>,
    /// The closed loop is asymptotically stable with a margin larger than
    /// `margin_uncertainty`: the computation can vouch for it. False at the limit of what
    /// float64 can decide (CAREX 2.5 with ε = 0, whose exact closed loop sits on the axis).
    pub stabilizing_certified: bool,
    /// Modes the regulator leaves where they are, with the reason.
    pub unmoved_modes: Vec<Mode>,
    /// Dimension of the part of the problem actually solved (n, or the observable part).
    pub solved_order: usize,
    /// Newton refinement steps taken.
    pub refinement_steps: usize,
    /// Relative residual before refinement and after each step.
    pub residual_history: Vec<f64>,
    /// A plain statement of the outcome.
    pub statement: String,
}

/// A Riccati solution, its gain and closed loop.
#[derive(Clone, Debug)]
pub struct RiccatiSolution {
    /// The solution `X` (symmetric).
    pub x: Mat,
    /// The gain `K` (control `u = −K·x`).
    pub k: Mat,
    /// Eigenvalues of `A − B·K`.
    pub closed_loop_eigenvalues: Vec<Eig>,
    /// The report.
    pub report: RiccatiReport,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Time {
    Continuous,
    Discrete,
}

/// Validated, cross-term-free problem data.
struct Problem {
    a_hat: Mat,
    b: Mat,
    q_hat: Mat,
    r: Mat,
    r_chol: Cholesky<f64, nalgebra::Dyn>,
    g: Mat,
    n_cross: Option<Mat>,
    q_psd: bool,
}

fn prepare(
    a: &Mat,
    b: &Mat,
    q: &Mat,
    r: &Mat,
    n_cross: Option<&Mat>,
    opts: &RiccatiOptions,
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
    if let Some(t) = opts.rank_tolerance {
        if !(t >= 0.0 && t.is_finite()) {
            return Err(EquationError::BadOption {
                option: "rank_tolerance",
                value: t,
                allowed: "a finite number ≥ 0",
            });
        }
    }
    let q = validate::symmetric("Q", q)?;
    let r = validate::symmetric("R", r)?;
    validate::positive_definite("R", &r)?;
    let r_chol = Cholesky::new(r.clone()).ok_or(EquationError::NotPositiveDefinite {
        argument: "R",
        min_eigenvalue: validate::min_eigenvalue(&r),
        tolerance: 0.0,
    })?;
    let rinv_bt = refined_solve(&r, &r_chol, &b.transpose());
    // Compensated where the residuals are (small orders); a plain product above.
    let g = if n <= ACCURATE_RESIDUAL_MAX_N {
        accurate_product(b, &rinv_bt)
    } else {
        b * &rinv_bt
    };
    let g = (&g + g.transpose()) * 0.5;
    let (a_hat, q_hat) = match n_cross {
        Some(nc) => {
            let rinv_nt = refined_solve(&r, &r_chol, &nc.transpose());
            let qh = &q - accurate_product(nc, &rinv_nt);
            (a - accurate_product(b, &rinv_nt), (&qh + qh.transpose()) * 0.5)
        }
        None => (a.clone(), q.clone()),
    };
    let mut q_psd = true;
    if !opts.allow_indefinite_q {
        validate::positive_semidefinite("Q", &q)?;
        if n_cross.is_some() {
            validate::positive_semidefinite("Q − N·R⁻¹·Nᵀ", &q_hat)?;
        }
    } else {
        q_psd = validate::positive_semidefinite("Q", &q_hat).is_ok();
    }
    Ok(Problem {
        a_hat,
        b: b.clone(),
        q_hat,
        r,
        r_chol,
        g,
        n_cross: n_cross.cloned(),
        q_psd,
    })
}

/// Tolerance for "on the stability boundary" for eigenvalues of `a`.
fn boundary_tol(a: &Mat) -> f64 {
    1e2 * (a.nrows() as f64) * f64::EPSILON * a.norm().max(1.0)
}

fn unstable(time: Time, e: (f64, f64), tol: f64) -> bool {
    match time {
        Time::Continuous => e.0 >= -tol,
        Time::Discrete => e.0.hypot(e.1) >= 1.0 - tol,
    }
}

fn on_boundary(time: Time, e: (f64, f64), tol: f64) -> bool {
    match time {
        Time::Continuous => e.0.abs() <= tol,
        Time::Discrete => (e.0.hypot(e.1) - 1.0).abs() <= tol,
    }
}

fn same_eig(a: (f64, f64), b: (f64, f64)) -> bool {
    (a.0 - b.0).hypot(a.1 - b.1) <= 1e-6 * (1.0 + a.0.hypot(a.1))
}

/// The Riccati residual and the relative residual `‖Res‖_F / Σ‖terms‖_F`.
///
/// For orders up to [`ACCURATE_RESIDUAL_MAX_N`] every entry is accumulated with compensated
/// dot products (as if in twice the working precision), and the quadratic term is formed as
/// `WᵀR⁻¹W` with `W = BᵀX` and a refined solve rather than as `X·G·X`; that is what lets
/// Newton refinement reach the accuracy the data allow on ill-conditioned cases (CAREX 2.2,
/// the half-car at ρ = 1). Above it, plain products.
fn residual(time: Time, a: &Mat, g: &Mat, q: &Mat, b: &Mat, r: &Mat, x: &Mat) -> (Mat, f64) {
    let n = a.nrows();
    match time {
        Time::Continuous => {
            if n <= ACCURATE_RESIDUAL_MAX_N {
                let w = accurate_product(&b.transpose(), x); // m×n
                let chol = Cholesky::new(r.clone());
                let y = match &chol {
                    Some(c) => refined_solve(r, c, &w),
                    None => return residual_plain(a, g, q, x),
                };
                let m = b.ncols();
                let mut res = Mat::zeros(n, n);
                for jj in 0..n {
                    for ii in 0..=jj {
                        let mut acc = Acc::new(q[(ii, jj)]);
                        for k in 0..n {
                            acc.add_prod(a[(k, ii)], x[(k, jj)]);
                            acc.add_prod(x[(ii, k)], a[(k, jj)]);
                        }
                        for l in 0..m {
                            acc.add_prod(-w[(l, ii)], y[(l, jj)]);
                        }
                        let v = acc.value();
                        res[(ii, jj)] = v;
                        res[(jj, ii)] = v;
                    }
                }
                let xa = x * a;
                let quad = w.transpose() * &y;
                let denom = 2.0 * xa.norm() + quad.norm() + q.norm();
                let rel = res.norm() / denom.max(f64::MIN_POSITIVE);
                (res, rel)
            } else {
                residual_plain(a, g, q, x)
            }
        }
        Time::Discrete => {
            // X·B first, accurately: when B's columns lie near X's null space, BᵀXB and BᵀXA
            // cancel heavily and a rounded X·B would swamp them.
            let xa = accurate_product(x, a);
            let atxa = accurate_product(&a.transpose(), &xa);
            let xb = accurate_product(x, b);
            let btxa = accurate_product(&xb.transpose(), a);
            let s = r + accurate_product(&b.transpose(), &xb);
            let s = (&s + s.transpose()) * 0.5;
            let corr = match Cholesky::new(s.clone()) {
                Some(c) => accurate_product(&btxa.transpose(), &refined_solve(&s, &c, &btxa)),
                None => btxa.transpose() * s.lu().solve(&btxa).unwrap_or_else(|| Mat::zeros(b.ncols(), a.ncols())),
            };
            let res = &atxa - x - &corr + q;
            let res = (&res + res.transpose()) * 0.5;
            let denom = atxa.norm() + x.norm() + corr.norm() + q.norm();
            let rel = res.norm() / denom.max(f64::MIN_POSITIVE);
            (res, rel)
        }
    }
}

/// Orders up to which residuals are accumulated in compensated arithmetic.
pub const ACCURATE_RESIDUAL_MAX_N: usize = 64;

fn residual_plain(a: &Mat, g: &Mat, q: &Mat, x: &Mat) -> (Mat, f64) {
    let xa = x * a;
    let xgx = x * g * x;
    let res = xa.transpose() + &xa - &xgx + q;
    let res = (&res + res.transpose()) * 0.5;
    let denom = 2.0 * xa.norm() + xgx.norm() + q.norm();
    let rel = res.norm() / denom.max(f64::MIN_POSITIVE);
    (res, rel)
}

/// The closed loop of the Schur solution in the form Laub's method gives for free: with the
/// stable invariant subspace `[U11; U21]` of the (scaled) Hamiltonian and its Schur block
/// `T11`, `A − G·X = U11·T11·U11⁻¹`. Lyapunov equations in the closed loop are then solved
/// without another Schur form: `A_clᵀ·Δ + Δ·A_cl = C` ⇔ `T11ᵀ·Y + Y·T11 = U11ᵀ·C·U11`,
/// `Δ = U11⁻ᵀ·Y·U11⁻¹`. Used for Newton refinement (a simplified Newton step with this
/// frozen closed loop) and the condition estimate at orders above
/// [`ACCURATE_RESIDUAL_MAX_N`]; its accuracy degrades with `cond(U11)`, which both uses
/// tolerate (a refinement step is kept only if it lowers the residual).
struct Similar {
    t11: Mat,
    u11: Mat,
    u11t_lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
}

impl Similar {
    /// Solves `A_clᵀ·Δ + Δ·A_cl = C`.
    fn lyap(&self, c: &Mat) -> Option<Mat> {
        let mut y = self.u11.transpose() * c * &self.u11;
        crate::sylvester::quasi_sylvester(&self.t11, crate::sylvester::Op::T, &self.t11, &mut y);
        let w = self.u11t_lu.solve(&y)?;
        let d = self.u11t_lu.solve(&w.transpose())?;
        let d = d.transpose();
        Some((&d + d.transpose()) * 0.5)
    }
}

/// Laub's Schur method on the scaled Hamiltonian; returns the stabilizing solution and the
/// closed loop's similarity form ([`Similar`]), or an error.
fn care_schur(a: &Mat, g: &Mat, q: &Mat) -> Result<(Mat, Similar), EquationError> {
    let n = a.nrows();
    let (qn, gn) = (q.norm(), g.norm());
    let sigma = if qn > 0.0 && gn > 0.0 { (qn / gn).sqrt() } else { 1.0 };
    let mut h = Mat::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(g * (-sigma)));
    h.view_mut((n, 0), (n, n)).copy_from(&(q * (-1.0 / sigma)));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let mut s = RealSchur::new(&h)?;
    let k = s.reorder(|re, _| re < 0.0)?;
    if k != n {
        let mut e = s.eigenvalues();
        e.sort_by(|x, y| x.0.abs().partial_cmp(&y.0.abs()).unwrap_or(std::cmp::Ordering::Equal));
        e.truncate(4);
        return Err(EquationError::NoStabilizingSolution {
            reason: format!(
                "the Hamiltonian matrix has {k} eigenvalues with negative real part where {n} are needed; its eigenvalues closest to the imaginary axis are {}",
                e.iter()
                    .map(|v| format!("{:.6e}{:+.6e}i", v.0, v.1))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            eigenvalues: e,
        });
    }
    let u11 = s.z.view((0, 0), (n, n)).into_owned();
    let u21 = s.z.view((n, 0), (n, n)).into_owned();
    // X U11 = U21 → U11ᵀ Xᵀ = U21ᵀ
    let lu = u11.transpose().lu();
    let xt = lu.solve(&u21.transpose()).ok_or_else(|| EquationError::NoStabilizingSolution {
        reason: "the stable invariant subspace of the Hamiltonian is not a graph (U₁₁ singular): the system is not stabilizable".into(),
        eigenvalues: Vec::new(),
    })?;
    let x = xt.transpose() * sigma;
    let similar = Similar {
        t11: s.t.view((0, 0), (n, n)).into_owned(),
        u11,
        u11t_lu: lu,
    };
    Ok(((&x + x.transpose()) * 0.5, similar))
}

/// Structure-preserving doubling for the DARE `X = AᵀX(I + GX)⁻¹A + Q`.
fn dare_sda(a: &Mat, g: &Mat, q: &Mat) -> Result<Mat, EquationError> {
    let n = a.nrows();
    let id = Mat::identity(n, n);
    let (mut ak, mut gk, mut hk) = (a.clone(), g.clone(), q.clone());
    for it in 0..80 {
        let w = &id + &gk * &hk;
        let lu = w.lu();
        let Some(w_a) = lu.solve(&ak) else {
            return Err(EquationError::NoStabilizingSolution {
                reason: format!("I + G·H became singular in the doubling iteration (step {it})"),
                eigenvalues: Vec::new(),
            });
        };
        let w_g = lu.solve(&gk).expect("same LU");
        let a_next = &ak * &w_a;
        let g_next = &gk + &ak * w_g * ak.transpose();
        let h_next = &hk + ak.transpose() * &hk * &w_a;
        let change = (&h_next - &hk).norm();
        let scale = h_next.norm().max(f64::MIN_POSITIVE);
        ak = a_next;
        gk = (&g_next + g_next.transpose()) * 0.5;
        hk = (&h_next + h_next.transpose()) * 0.5;
        if !hk.iter().all(|v| v.is_finite()) {
            break;
        }
        if change <= f64::EPSILON * scale && ak.norm() <= 1e-8 * (1.0 + a.norm()) {
            return Ok(hk);
        }
        if it > 5 && ak.norm() == 0.0 {
            return Ok(hk);
        }
    }
    Err(EquationError::NoStabilizingSolution {
        reason: "the doubling iteration did not converge: the symplectic pencil has eigenvalues on (or too close to) the unit circle".into(),
        eigenvalues: Vec::new(),
    })
}

/// Newton refinement in residual-correction form. Returns the best iterate, the steps taken,
/// the residual history and the Schur form of the closed-loop matrix (transposed for the
/// DARE) at the iterate the last accepted step started from.
///
/// `res_fn` evaluates the residual of an iterate in the subproblem's coordinates together with
/// the relative residual on the original data, so that the limiting accuracy is set by the
/// original data and not by the rounded, transformed subproblem.
fn refine(
    time: Time,
    p: &Sub,
    x0: Mat,
    max_steps: usize,
    res_fn: &dyn Fn(&Mat) -> (Mat, f64),
    frozen: Option<&Similar>,
) -> Refined {
    let (mut res, mut rel) = res_fn(&x0);
    let mut hist = vec![rel];
    let mut last_schur = None;
    let mut x = x0;
    // Below this the residual is rounding noise of its own evaluation: no step can help.
    // Compensated residuals (n ≤ ACCURATE_RESIDUAL_MAX_N) resolve down to ε; plain ones
    // carry noise of order n·ε, and measured stalls sit near 10·n·ε.
    let n = p.a.nrows() as f64;
    let floor = if p.a.nrows() <= ACCURATE_RESIDUAL_MAX_N {
        f64::EPSILON * (n / 4.0).max(1.0)
    } else {
        20.0 * n * f64::EPSILON
    };
    let mut steps = 0;
    let mut stalls = 0;
    while steps < max_steps && rel > floor {
        let (delta, s) = match frozen {
            Some(f) => {
                let Some(d) = f.lyap(&(-&res)) else {
                    break;
                };
                (d, None)
            }
            None => {
                let ac = closed_loop(time, p, &x);
                let Ok(s) = RealSchur::new(&match time {
                    Time::Continuous => ac.clone(),
                    Time::Discrete => ac.transpose(),
                }) else {
                    break;
                };
                let d = match time {
                    Time::Continuous => lyap_transposed_from_schur(&s, &(-&res)),
                    Time::Discrete => stein_from_schur(&s, &(-&res)),
                };
                (d, Some(s))
            }
        };
        let delta = (&delta + delta.transpose()) * 0.5;
        if !delta.iter().all(|v| v.is_finite()) {
            break;
        }
        let t = match time {
            Time::Continuous => line_search(&res, &(&delta * &p.g * &delta)),
            Time::Discrete => 1.0,
        };
        let xn = &x + &delta * t;
        let (rn, reln) = res_fn(&xn);
        steps += 1;
        hist.push(reln);
        if reln < rel {
            let gain = reln / rel;
            x = xn;
            res = rn;
            rel = reln;
            last_schur = s;
            if gain > 0.5 {
                stalls += 1;
                if stalls >= 2 {
                    break;
                }
            } else {
                stalls = 0;
            }
        } else {
            break;
        }
    }
    Refined {
        x,
        steps,
        hist,
        schur: last_schur,
        residual: res,
        relative_residual: rel,
    }
}

/// What [`refine`] returns.
struct Refined {
    /// The best iterate.
    x: Mat,
    /// Steps taken.
    steps: usize,
    /// Relative residual before refinement and after each step.
    hist: Vec<f64>,
    /// Schur form of the closed loop the last accepted step started from.
    schur: Option<RealSchur>,
    /// The residual of `x` (subproblem coordinates) and its relative size on the original data.
    residual: Mat,
    relative_residual: f64,
}

/// Minimizes `‖(1 − t)·R − t²·V‖_F²` over `t ∈ [0, 2]` (Benner & Byers 1998).
fn line_search(r: &Mat, v: &Mat) -> f64 {
    let alpha = r.norm_squared();
    let beta = v.norm_squared();
    let gamma = r.dot(v);
    let f = |t: f64| (1.0 - t).powi(2) * alpha - 2.0 * (1.0 - t) * t * t * gamma + t.powi(4) * beta;
    let mut best = (f(1.0), 1.0);
    for i in 0..=40 {
        let t = i as f64 * 0.05;
        let v = f(t);
        if v < best.0 {
            best = (v, t);
        }
    }
    // Golden-section refinement around the best sample.
    let (mut lo, mut hi) = ((best.1 - 0.05).max(0.0), (best.1 + 0.05).min(2.0));
    let gr = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let c = hi - gr * (hi - lo);
        let d = lo + gr * (hi - lo);
        if f(c) < f(d) {
            hi = d;
        } else {
            lo = c;
        }
    }
    let t = 0.5 * (lo + hi);
    if f(t) < best.0 { t } else { best.1 }
}

/// A cross-term-free (sub)problem.
struct Sub {
    a: Mat,
    b: Mat,
    g: Mat,
    q: Mat,
    r: Mat,
}

fn closed_loop(time: Time, p: &Sub, x: &Mat) -> Mat {
    match time {
        Time::Continuous => &p.a - &p.g * x,
        Time::Discrete => {
            let s = &p.r + p.b.transpose() * x * &p.b;
            let k = s
                .lu()
                .solve(&(p.b.transpose() * x * &p.a))
                .unwrap_or_else(|| Mat::zeros(p.b.ncols(), p.a.ncols()));
            &p.a - &p.b * k
        }
    }
}

/// Power-iteration estimate of ‖Ω⁻¹‖ for the closed-loop Lyapunov operator.
///
/// `schur`, when given, is the Schur form of `A_c` (continuous) or `A_cᵀ` (discrete).
fn inverse_operator_norm(time: Time, ac: &Mat, schur: Option<&RealSchur>) -> Option<f64> {
    let owned;
    let s = match schur {
        Some(s) => s,
        None => {
            owned = RealSchur::new(&match time {
                Time::Continuous => ac.clone(),
                Time::Discrete => ac.transpose(),
            })
            .ok()?;
            &owned
        }
    };
    inverse_operator_norm_with(ac.nrows(), &|z: &Mat| {
        Some(match time {
            Time::Continuous => lyap_transposed_from_schur(s, z),
            Time::Discrete => stein_from_schur(s, z),
        })
    })
}

/// Three steps of power iteration on `Ω⁻¹` given a solver of `Ω(Y) = Z`, from a fixed
/// symmetric start: an estimate (from below) of `‖Ω⁻¹‖_F`.
fn inverse_operator_norm_with(n: usize, solve: &dyn Fn(&Mat) -> Option<Mat>) -> Option<f64> {
    // Deterministic symmetric start.
    let mut z = Mat::from_fn(n, n, |i, j| 1.0 + 0.1 * (((i * 7 + j * 7 + i * j) % 13) as f64));
    z = (&z + z.transpose()) * 0.5;
    z /= z.norm();
    let mut est = 0.0f64;
    for _ in 0..3 {
        let y = solve(&z)?;
        let ny = y.norm();
        if !ny.is_finite() {
            return None;
        }
        est = est.max(ny);
        if ny == 0.0 {
            break;
        }
        z = y / ny;
    }
    Some(est)
}

/// Solves the CARE `AᵀX + XA − (XB + N)R⁻¹(BᵀX + Nᵀ) + Q = 0` (see the module docs).
///
/// `n_cross` is the optional cross weight `N` (n×m) of the cost `∫ xᵀQx + 2xᵀNu + uᵀRu`.
///
/// # Errors
///
/// Shapes, non-finite entries, `Q`/`R` not symmetric, `R` not positive definite, `Q` (or
/// `Q − NR⁻¹Nᵀ`) not positive semidefinite unless allowed, the seen part not stabilizable,
/// and no stabilizing solution for an indefinite `Q`.
///
/// # Example
///
/// ```
/// use rideheight_equations::{care, Mat, RiccatiOptions};
/// // x' = u, cost ∫ x² + u²: X = 1, K = 1.
/// let one = Mat::from_element(1, 1, 1.0);
/// let s = care(&Mat::zeros(1, 1), &one, &one, &one, None, &RiccatiOptions::default()).unwrap();
/// assert!((s.x[(0, 0)] - 1.0).abs() < 1e-15);
/// assert!(s.report.closed_loop_asymptotically_stable);
/// ```
pub fn care(
    a: &Mat,
    b: &Mat,
    q: &Mat,
    r: &Mat,
    n_cross: Option<&Mat>,
    opts: &RiccatiOptions,
) -> Result<RiccatiSolution, EquationError> {
    solve(Time::Continuous, a, b, q, r, n_cross, opts)
}

/// Solves the DARE `AᵀXA − X − (AᵀXB + N)(R + BᵀXB)⁻¹(BᵀXA + Nᵀ) + Q = 0` (see the module
/// docs); errors as for [`care`].
///
/// # Example
///
/// ```
/// use rideheight_equations::{dare, Mat, RiccatiOptions};
/// // x⁺ = x + u, cost Σ x² + u²: X = (1 + √5)/2.
/// let one = Mat::from_element(1, 1, 1.0);
/// let s = dare(&one, &one, &one, &one, None, &RiccatiOptions::default()).unwrap();
/// assert!((s.x[(0, 0)] - (1.0 + 5f64.sqrt()) / 2.0).abs() < 1e-14);
/// ```
pub fn dare(
    a: &Mat,
    b: &Mat,
    q: &Mat,
    r: &Mat,
    n_cross: Option<&Mat>,
    opts: &RiccatiOptions,
) -> Result<RiccatiSolution, EquationError> {
    solve(Time::Discrete, a, b, q, r, n_cross, opts)
}

fn solve(
    time: Time,
    a: &Mat,
    b: &Mat,
    q: &Mat,
    r: &Mat,
    n_cross: Option<&Mat>,
    opts: &RiccatiOptions,
) -> Result<RiccatiSolution, EquationError> {
    let p = prepare(a, b, q, r, n_cross, opts)?;
    // The common case first, without the staircases: if the Schur method finds a solution whose
    // closed loop is asymptotically stable and shares no eigenvalue with the open loop, no mode
    // was left unmoved (an uncontrollable mode, or one the cost does not see, stays an
    // eigenvalue of A − BK), so the staircases could only have confirmed it. Otherwise the
    // structured path below decides, names the modes, or reports the error.
    // States that are exactly unreachable or unseen by the sparsity pattern alone (the
    // half-car's tyres) are certain to be left alone: go straight to the structured path.
    let exact_gap = || {
        crate::structure::structurally_reachable(&p.a_hat, &p.b).contains(&false)
            || crate::structure::structurally_reachable(&p.a_hat.transpose(), &p.q_hat).contains(&false)
    };
    if time == Time::Continuous && p.q_psd && !exact_gap() {
        if let Some(s) = solve_with(time, a, b, &p, opts, false)? {
            return Ok(s);
        }
    }
    Ok(solve_with(time, a, b, &p, opts, true)?.expect("the structured path always answers"))
}

/// The solver proper; `structured = false` skips the staircases and returns `None` where
/// they would be needed (see [`solve`]).
fn solve_with(
    time: Time,
    a: &Mat,
    b: &Mat,
    p: &Problem,
    opts: &RiccatiOptions,
    structured: bool,
) -> Result<Option<RiccatiSolution>, EquationError> {
    let n = a.nrows();
    let tol_b = boundary_tol(&p.a_hat);
    let mut unmoved: Vec<Mode> = Vec::new();
    let mut reduce_to: Option<(Mat, usize)> = None;
    if structured && p.q_psd {
        let obs = observability(&p.a_hat, &p.q_hat, opts.rank_tolerance)?;
        let ctrl = controllability(&p.a_hat, &p.b, opts.rank_tolerance)?;
        let seen_bad: Vec<Mode> = ctrl
            .modes
            .iter()
            .filter(|m| unstable(time, (m.re, m.im), tol_b))
            .filter(|m| !obs.modes.iter().any(|o| same_eig((o.re, o.im), (m.re, m.im))))
            .cloned()
            .collect();
        if !seen_bad.is_empty() {
            return Err(EquationError::NotStabilizable { modes: seen_bad });
        }
        let need = obs.modes.iter().any(|m| on_boundary(time, (m.re, m.im), tol_b))
            || ctrl.modes.iter().any(|m| unstable(time, (m.re, m.im), tol_b));
        unmoved.extend(obs.modes.iter().cloned());
        for c in &ctrl.modes {
            if !obs.modes.iter().any(|o| same_eig((o.re, o.im), (c.re, c.im))) {
                unmoved.push(c.clone());
            }
        }
        if need {
            reduce_to = Some((obs.staircase.z.clone(), obs.staircase.n_controllable));
        }
    }
    let kind = if reduce_to.is_some() {
        SolutionKind::MinimalPsd
    } else {
        SolutionKind::Stabilizing
    };
    // The subproblem actually solved.
    let sub = match &reduce_to {
        None => Sub {
            a: p.a_hat.clone(),
            b: p.b.clone(),
            g: p.g.clone(),
            q: p.q_hat.clone(),
            r: p.r.clone(),
        },
        Some((z, no)) => {
            let z1 = z.columns(0, *no);
            let a11 = z1.transpose() * &p.a_hat * z1;
            let b1 = z1.transpose() * &p.b;
            let q11 = z1.transpose() * &p.q_hat * z1;
            let g11 = z1.transpose() * &p.g * z1;
            Sub {
                a: a11,
                b: b1,
                g: (&g11 + g11.transpose()) * 0.5,
                q: (&q11 + q11.transpose()) * 0.5,
                r: p.r.clone(),
            }
        }
    };
    let solved_order = sub.a.nrows();
    let mut similar: Option<Similar> = None;
    let refined = if solved_order == 0 {
        Refined {
            x: Mat::zeros(0, 0),
            steps: 0,
            hist: vec![0.0],
            schur: None,
            residual: Mat::zeros(0, 0),
            relative_residual: 0.0,
        }
    } else {
        let use_similar = time == Time::Continuous && reduce_to.is_none() && n > ACCURATE_RESIDUAL_MAX_N;
        let x0 = match time {
            Time::Continuous => match care_schur(&sub.a, &sub.g, &sub.q) {
                Ok((x, sim)) => {
                    if use_similar {
                        similar = Some(sim);
                    }
                    x
                }
                Err(_) if !structured => return Ok(None),
                Err(e) => return Err(e),
            },
            Time::Discrete => dare_sda(&sub.a, &sub.g, &sub.q)?,
        };
        let res_fn = |xs: &Mat| -> (Mat, f64) {
            match &reduce_to {
                None => residual(time, &sub.a, &sub.g, &sub.q, &sub.b, &sub.r, xs),
                Some((z, no)) => {
                    let z1 = z.columns(0, *no);
                    let xf = z1 * xs * z1.transpose();
                    let xf = (&xf + xf.transpose()) * 0.5;
                    let (rf, rel) = residual(time, &p.a_hat, &p.g, &p.q_hat, &p.b, &p.r, &xf);
                    let r11 = z1.transpose() * rf * z1;
                    ((&r11 + r11.transpose()) * 0.5, rel)
                }
            }
        };
        refine(time, &sub, x0, opts.max_refinement_steps, &res_fn, similar.as_ref())
    };
    let Refined {
        x: x_sub,
        steps,
        hist,
        schur: step_schur,
        residual: res_final,
        relative_residual: rel_final,
    } = refined;
    let x = match &reduce_to {
        None => x_sub.clone(),
        Some((z, no)) => {
            let z1 = z.columns(0, *no);
            let x = z1 * &x_sub * z1.transpose();
            (&x + x.transpose()) * 0.5
        }
    };
    // Gain and closed loop on the original data.
    let bt_x = b.transpose() * &x;
    let k = match time {
        Time::Continuous => {
            let mut rhs = bt_x.clone();
            if let Some(nc) = &p.n_cross {
                rhs += nc.transpose();
            }
            refined_solve(&p.r, &p.r_chol, &rhs)
        }
        Time::Discrete => {
            let s = &p.r + &bt_x * b;
            let s = (&s + s.transpose()) * 0.5;
            let mut rhs = &bt_x * a;
            if let Some(nc) = &p.n_cross {
                rhs += nc.transpose();
            }
            match Cholesky::new(s.clone()) {
                Some(c) => c.solve(&rhs),
                None => s.lu().solve(&rhs).ok_or(EquationError::Singular {
                    equation: "gain (R + BᵀXB)",
                    detail: "R + BᵀXB is singular".into(),
                })?,
            }
        }
    };
    let acl = a - b * &k;
    // The closed loop's Schur form serves the condition estimate (continuous, full problem).
    // After a Newton step the step's own Schur form (of the closed loop one step earlier, a
    // change of the order of the final correction) serves it, and the eigenvalues of the
    // final closed loop are computed without Schur vectors.
    let reuse = time == Time::Continuous && reduce_to.is_none() && (step_schur.is_some() || similar.is_some());
    let (cl_schur, cl) = if reuse {
        (step_schur, RealSchur::triangular_only(&acl)?.eigenvalues())
    } else {
        let s = RealSchur::new(&acl)?;
        let e = s.eigenvalues();
        (Some(s), e)
    };
    let margin = match time {
        Time::Continuous => cl.iter().map(|e| e.0).fold(f64::NEG_INFINITY, f64::max),
        Time::Discrete => cl.iter().map(|e| e.0.hypot(e.1)).fold(0.0, f64::max),
    };
    let tol_cl = boundary_tol(&acl);
    let stable = cl.iter().all(|&e| !unstable(time, e, tol_cl));
    if !structured {
        // Verify what the staircases were skipped for (see [`solve`]).
        if !stable {
            return Ok(None);
        }
        let open = crate::eig::eigenvalues(&p.a_hat)?;
        if open.iter().any(|&o| cl.iter().any(|&c| same_eig(o, c))) {
            return Ok(None);
        }
    }
    // Without a reduction the refinement's last residual is that of X on the original data.
    let relres = if reduce_to.is_none() && solved_order > 0 {
        rel_final
    } else {
        residual(time, &p.a_hat, &p.g, &p.q_hat, &p.b, &p.r, &x).1
    };
    // Condition and forward error on the solved part (its closed loop must be stable).
    let (cond, ferr) = if opts.estimate_condition && solved_order > 0 {
        let ac_sub = closed_loop(time, &sub, &x_sub);
        let shared = if time == Time::Continuous && reduce_to.is_none() {
            cl_schur.as_ref()
        } else {
            None
        };
        let est = match &similar {
            Some(sim) => inverse_operator_norm_with(ac_sub.nrows(), &|c: &Mat| sim.lyap(c)),
            None => inverse_operator_norm(time, &ac_sub, shared),
        };
        match est {
            Some(om) => {
                let xn = x_sub.norm().max(f64::MIN_POSITIVE);
                let res_sub = if reduce_to.is_none() {
                    res_final.clone()
                } else {
                    residual(time, &sub.a, &sub.g, &sub.q, &sub.b, &sub.r, &x_sub).0
                };
                let terms = match time {
                    Time::Continuous => {
                        2.0 * (&x_sub * &sub.a).norm() + (&x_sub * &sub.g * &x_sub).norm() + sub.q.norm()
                    }
                    Time::Discrete => (sub.a.transpose() * &x_sub * &sub.a).norm() + xn + sub.q.norm(),
                };
                (Some(om * terms / xn), Some(om * res_sub.norm() / xn))
            }
            None => (None, None),
        }
    } else {
        (None, None)
    };
    let uncertainty = ferr.map(|fe| {
        let full = Sub {
            a: p.a_hat.clone(),
            b: p.b.clone(),
            g: p.g.clone(),
            q: p.q_hat.clone(),
            r: p.r.clone(),
        };
        (closed_loop(time, &full, &(&x * (1.0 + fe))) - closed_loop(time, &full, &x)).norm()
    });
    let distance = match time {
        Time::Continuous => -margin,
        Time::Discrete => 1.0 - margin,
    };
    let certified = stable && uncertainty.is_some_and(|u| distance > u);
    let method = match (time, kind) {
        (Time::Continuous, SolutionKind::Stabilizing) => format!(
            "Schur method on the scaled Hamiltonian (Laub 1979) + {steps} Newton–Kleinman step(s) with line search"
        ),
        (Time::Continuous, SolutionKind::MinimalPsd) => format!(
            "restriction to the observable part (order {solved_order} of {n}), Schur method (Laub 1979) + {steps} Newton–Kleinman step(s)"
        ),
        (Time::Discrete, SolutionKind::Stabilizing) => {
            format!("structure-preserving doubling (Chu, Fan & Lin 2005) + {steps} Hewer step(s)")
        }
        (Time::Discrete, SolutionKind::MinimalPsd) => format!(
            "restriction to the observable part (order {solved_order} of {n}), structure-preserving doubling + {steps} Hewer step(s)"
        ),
    };
    let boundary = match time {
        Time::Continuous => "on the imaginary axis",
        Time::Discrete => "on the unit circle",
    };
    let statement = match kind {
        SolutionKind::Stabilizing => {
            if stable && !certified {
                format!(
                    "the closed loop is asymptotically stable as computed, but its margin ({}) is within the estimated accuracy of the computation (±{:.1e}): the problem is at the limit of what float64 can decide, so the solution is NOT certified as stabilizing",
                    match time {
                        Time::Continuous => format!("max Re λ = {margin:.3e}"),
                        Time::Discrete => format!("max |λ| = {margin:.12}"),
                    },
                    uncertainty.unwrap_or(f64::INFINITY)
                )
            } else if stable {
                if unmoved.is_empty() {
                    "stabilizing solution: the closed loop is asymptotically stable".to_string()
                } else {
                    format!(
                        "stabilizing solution: the closed loop is asymptotically stable; {} stable mode(s) that the cost does not see or no input reaches stay where they are",
                        unmoved.len()
                    )
                }
            } else {
                format!(
                    "the computed solution does not stabilize the closed loop within rounding (largest closed-loop {} = {margin:.3e}): it is ill-conditioned",
                    if time == Time::Continuous {
                        "real part"
                    } else {
                        "modulus"
                    }
                )
            }
        }
        SolutionKind::MinimalPsd => {
            let bad: Vec<&Mode> = unmoved.iter().filter(|m| unstable(time, (m.re, m.im), tol_b)).collect();
            format!(
                "no stabilizing solution exists: {} mode(s) that the cost does not see are not asymptotically stable ({}); this is the minimal positive semidefinite solution, the optimal regulator for what the cost sees, with zero gain on the unseen part. The closed loop is NOT asymptotically stable: it keeps {}",
                bad.len(),
                if bad.iter().any(|m| on_boundary(time, (m.re, m.im), tol_b)) {
                    boundary
                } else {
                    "outside the stability region"
                },
                crate::mode::list(&bad.into_iter().cloned().collect::<Vec<_>>())
            )
        }
    };
    Ok(Some(RiccatiSolution {
        x,
        k,
        closed_loop_eigenvalues: cl,
        report: RiccatiReport {
            kind,
            method,
            relative_residual: relres,
            condition_estimate: cond,
            forward_error_estimate: ferr,
            closed_loop_asymptotically_stable: stable,
            stability_margin: margin,
            margin_uncertainty: uncertainty,
            stabilizing_certified: certified,
            unmoved_modes: unmoved,
            solved_order,
            refinement_steps: steps,
            residual_history: hist,
            statement,
        },
    }))
}
