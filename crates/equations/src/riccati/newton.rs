//! Stage 4: Newton refinement of a computed solution.
//!
//! CARE: Newton–Kleinman, `A_cᵀ·Δ + Δ·A_c = −Res(X)` with `A_c = A − B·R⁻¹(BᵀX + Nᵀ)`
//! (D. L. Kleinman, IEEE TAC 13 (1968) 114–115), in residual-correction form with the exact
//! line search of Benner & Byers (IEEE TAC 43 (1998) 101–107): `X + t·Δ` with `t ∈ [0, 2]`
//! minimizing `‖(1 − t)·Res − t²·ΔGΔ‖_F`.
//! DARE: Hewer's iteration, `A_cᵀ·Δ·A_c − Δ = −Res(X)` with `A_c = A − B·K(X)` (G. A. Hewer,
//! IEEE TAC 16 (1971) 382–384).
//!
//! # When to stop
//!
//! On the size of the step, not on the residual alone: a normwise residual at its rounding
//! floor can hide an error far above it in a small entry of `X` beside large ones (CAREX 2.3
//! at ε = 1e9). Steps are taken while they contract (each at most half the previous one) and
//! the residual does not grow beyond its rounding noise; a step of relative size `≤ ε` ends
//! the iteration, as does a step that no longer contracts once the residual is at its floor,
//! or two steps in a row that cut the residual by less than half above it.

use super::Time;
use super::hamiltonian::Similar;
use super::problem::Data;
use super::residual::ACCURATE_RESIDUAL_MAX_N;
use crate::Mat;
use crate::lyapunov::{lyap_transposed_from_schur, stein_from_schur};
use crate::schur::RealSchur;

/// What [`refine`] returns.
pub(crate) struct Refined {
    /// The best iterate (its high part, the float64 matrix returned).
    pub x: Mat,
    /// Steps taken (accepted or not).
    pub steps: usize,
    /// Relative residual before refinement and after each step.
    pub hist: Vec<f64>,
    /// Schur form of the closed loop (transposed for the DARE) that the last accepted step
    /// started from.
    pub schur: Option<RealSchur>,
    /// The residual of `x` (problem coordinates) and its relative size on the caller's data.
    pub residual: Mat,
    pub relative_residual: f64,
    /// The Newton correction computed at the returned iterate, where the iteration stopped on
    /// it (its size is the first-order error estimate).
    pub next: Option<Mat>,
    /// Total relative change of the iterate, `Σ‖tΔ‖/‖X‖`.
    pub moved: f64,
    /// `‖Ω⁻¹‖` estimated in the frozen (Schur solution's) closed loop, where there was one.
    pub inverse_norm: Option<f64>,
}

/// The closed loop `A − B·K(X)` of the problem `p`.
pub(crate) fn closed_loop(time: Time, p: &Data, x: &Mat) -> Mat {
    let mut rhs = match time {
        Time::Continuous => p.b.transpose() * x,
        Time::Discrete => p.b.transpose() * x * &p.a,
    };
    if let Some(nc) = &p.n_cross {
        rhs += nc.transpose();
    }
    let k = match time {
        Time::Continuous => p
            .r_solve(&rhs)
            .unwrap_or_else(|| Mat::from_element(p.b.ncols(), p.a.ncols(), f64::NAN)),
        Time::Discrete => {
            let s = &p.r + p.b.transpose() * x * &p.b;
            s.lu()
                .solve(&rhs)
                .unwrap_or_else(|| Mat::from_element(p.b.ncols(), p.a.ncols(), f64::NAN))
        }
    };
    &p.a - &p.b * k
}

/// Newton refinement (module docs). `res_fn` evaluates the residual of an iterate in the
/// problem's coordinates together with the relative residual on the caller's data, so that
/// the limiting accuracy is set by the caller's data and not by the transformed problem.
///
/// `caller_norm` is the Frobenius norm of an iterate in the caller's coordinates: step sizes
/// are judged there.
///
/// `frozen`, when given (the Hamiltonian path), solves each step's Lyapunov equation in the
/// Schur solution's closed loop instead of a new Schur form (a simplified Newton step, a few
/// matrix products); while its steps contract by a factor of ten or more it is kept, otherwise
/// the iteration goes on with true Newton steps. A start already at rounding level thus costs
/// one residual and one cheap solve. With a frozen form, `‖Ω⁻¹‖` is estimated first; where
/// the rounding noise of a working-precision residual, amplified by it, stays below the
/// accuracy aimed at, working-precision residuals drive the iteration (mixed-precision
/// iterative refinement needs the compensated ones only beyond that); otherwise, or once
/// their corrections stop contracting, residuals are compensated.
pub(crate) fn refine(
    time: Time,
    p: &Data,
    x0: Mat,
    max_steps: usize,
    res_fn: &dyn Fn(&Mat, &Mat, bool) -> (Mat, f64),
    frozen: Option<&Similar>,
    caller_norm: &dyn Fn(&Mat) -> f64,
) -> Refined {
    let mut x_lo = Mat::zeros(x0.nrows(), x0.ncols());
    let ill_r = p.inv.as_ref().is_some_and(|i| i.refine);
    let floor_n = if ill_r { 1 } else { p.a.nrows() };
    let n = p.a.nrows() as f64;
    // With the frozen form at hand, ‖Ω⁻¹‖ costs two cheap solves (the report needs it anyway).
    // A working-precision residual is enough exactly where its rounding noise, amplified by
    // ‖Ω⁻¹‖, stays below the accuracy aimed at (128ε of X). The noise is taken as 2·√n·ε of
    // the terms: rounding errors of the 2n products in each entry add like a random walk
    // (measured: 7ε at n = 30 on random systems, where the worst case is 60ε).
    let inverse_norm =
        frozen.and_then(|f| super::report::inverse_operator_norm_with(p.a.nrows(), &|c: &Mat| f.lyap(c)));
    let mut compensated = true;
    let (mut res, mut rel) = match inverse_norm {
        Some(om) if p.a.nrows() <= ACCURATE_RESIDUAL_MAX_N && !ill_r => {
            let (r, rl) = res_fn(&x0, &x_lo, false);
            let terms = r.norm() / rl.max(f64::MIN_POSITIVE);
            let noise = 2.0 * n.sqrt() * f64::EPSILON * terms;
            if om * noise <= 128.0 * f64::EPSILON * x0.norm() {
                compensated = false;
                (r, rl)
            } else {
                res_fn(&x0, &x_lo, true)
            }
        }
        _ => res_fn(&x0, &x_lo, true),
    };
    let mut hist = vec![rel];
    let mut last_schur = None;
    let mut x = x0;
    // The rounding noise of the residual's own evaluation: compensated residuals resolve down
    // to ε, plain ones carry noise of order n·ε (measured stalls sit near 10·n·ε).
    let floor = if floor_n <= ACCURATE_RESIDUAL_MAX_N {
        f64::EPSILON * (n / 4.0).max(1.0)
    } else {
        20.0 * n * f64::EPSILON
    };
    let mut steps = 0;
    let mut stalls = 0;
    let mut prev_step = f64::INFINITY;
    let mut use_frozen = frozen.is_some();
    let mut next = None;
    let mut moved = 0.0f64;
    while steps < max_steps && rel.is_finite() {
        let frozen_now = frozen.filter(|_| use_frozen);
        let (delta, s) = match frozen_now {
            Some(f) => match f.lyap(&(-&res)) {
                Some(d) => (d, None),
                None => {
                    use_frozen = false;
                    continue;
                }
            },
            None => {
                let ac = closed_loop(time, p, &x);
                if !ac.iter().all(|v| v.is_finite()) {
                    break;
                }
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
            if frozen_now.is_some() {
                use_frozen = false;
                continue;
            }
            break;
        }
        // Step sizes in the caller's coordinates: the balanced coordinates weight the entries
        // differently, and a step negligible there can be a large relative change of the
        // entry that dominates the caller's X (DAREX 2.5).
        let step = caller_norm(&delta) / caller_norm(&x).max(f64::MIN_POSITIVE);
        // Working-precision residuals carry noise of order n·ε.
        let floor_now = if compensated {
            floor
        } else {
            floor.max(20.0 * n * f64::EPSILON)
        };
        let at_floor = rel <= floor_now;
        // A step of a few ulps changes nothing that matters (an error of 128ε ≈ 3e-14 is
        // inside every accuracy target, whose floor is 1e-13); its size is the error estimate.
        let negligible = step <= 128.0 * f64::EPSILON;
        if !compensated && !negligible && steps > 0 && step > 0.1 * prev_step {
            // Working-precision residuals no longer drive the error down (their rounding,
            // amplified by the conditioning, is now the step): measure the residual again,
            // compensated, and go on from that.
            compensated = true;
            (res, rel) = res_fn(&x, &x_lo, true);
            hist.push(rel);
            prev_step = f64::INFINITY;
            continue;
        }
        if negligible || (at_floor && step > 0.9 * prev_step) {
            // Converged, or rounding noise: the step no longer contracts. Its size is the
            // first-order error estimate at the returned iterate.
            next = Some(delta);
            break;
        }
        let t = match (time, &p.inv) {
            (Time::Continuous, Some(inv)) => line_search(&res, &(&delta * &inv.g * &delta)),
            _ => 1.0,
        };
        let mut xn = x.clone();
        let mut xn_lo = x_lo.clone();
        for ((h, l), d) in xn.iter_mut().zip(xn_lo.iter_mut()).zip(delta.iter()) {
            (*h, *l) = crate::accurate::dd_add(*h, *l, d * t);
        }
        let (rn, reln) = res_fn(&xn, &xn_lo, compensated);
        steps += 1;
        hist.push(reln);
        let accept = reln < rel || (reln <= 2.0 * rel.max(floor_now) && step < 0.9 * prev_step);
        if !accept {
            if frozen_now.is_some() {
                // The frozen closed loop is too far from the true one: go on with Newton.
                use_frozen = false;
                continue;
            }
            if !compensated {
                // A working-precision residual cannot tell: measure it compensated.
                compensated = true;
                (res, rel) = res_fn(&x, &x_lo, true);
                hist.push(rel);
                prev_step = f64::INFINITY;
                continue;
            }
            next = Some(delta);
            break;
        }
        let gain = reln / rel;
        if frozen_now.is_some() && step > 0.1 * prev_step {
            use_frozen = false;
        }
        x = xn;
        x_lo = xn_lo;
        res = rn;
        rel = reln;
        if s.is_some() {
            last_schur = s;
        }
        moved += step * t;
        prev_step = step * t;
        if !at_floor && rel > floor_now && gain > 0.5 {
            stalls += 1;
            if stalls >= 2 {
                break;
            }
        } else {
            stalls = 0;
        }
    }
    Refined {
        x,
        steps,
        hist,
        schur: last_schur,
        residual: res,
        relative_residual: rel,
        next,
        moved,
        inverse_norm,
    }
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

/// A stabilizing start for Newton's method: the stabilizing solution for the weight
/// `Q₀ = c·I` (with the problem's `Â`, `G`), `c = max(‖Q̂‖_F, ‖G‖_F)/n`; with every state seen,
/// its Hamiltonian (or symplectic pencil) has no eigenvalue near the boundary unless the system
/// is nearly unstabilizable, so the first methods' trouble with eigenvalues near the axis does
/// not reach it. Newton's method from a stabilizing start converges to the stabilizing
/// solution (Kleinman 1968; Hewer 1971; Benner & Byers 1998 with the line search).
pub(crate) fn stabilizing_start(time: Time, p: &Data) -> Result<Mat, crate::error::EquationError> {
    let n = p.a.nrows();
    let inv = p
        .inv
        .as_ref()
        .ok_or_else(|| crate::error::EquationError::ComputationFailed {
            reason: "Newton's method needs R⁻¹".into(),
        })?;
    let c = (p.q_hat().norm().max(inv.g.norm()) / n as f64).max(f64::MIN_POSITIVE);
    let mut d = p.clone();
    let q0 = Mat::identity(n, n) * c;
    d.q = q0.clone();
    d.n_cross = None;
    d.inv = Some(super::problem::RInverse {
        chol: inv.chol.clone(),
        refine: inv.refine,
        g: inv.g.clone(),
        a_hat: inv.a_hat.clone(),
        q_hat: q0,
    });
    match time {
        Time::Continuous => Ok(super::hamiltonian::solve(&d)?.0),
        Time::Discrete => super::doubling::solve(&d),
    }
}
