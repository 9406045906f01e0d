//! The QZ iteration: Hessenberg–triangular `(H, T)` to generalized real Schur form `(S, T)`,
//! `H = Q·S·Zᵀ`, `T_in = Q·T_out·Zᵀ`.
//!
//! # Method
//!
//! Moler & Stewart, "An algorithm for generalized matrix eigenvalue problems", *SIAM J.
//! Numer. Anal.* 10 (1973) 241–256, in the form of LAPACK's `DHGEQZ` (Golub & Van Loan,
//! *Matrix Computations*, 4th ed., §7.7.6):
//!
//! - **Deflation.** A subdiagonal entry of `H` is set to zero when
//!   `|h_{j,j−1}| ≤ max(safmin, ε·(|h_{jj}| + |h_{j−1,j−1}|))`; a diagonal entry of `T` when
//!   `|t_{jj}| < ε·‖T‖_F`. A zero `t_{jj}` (an infinite eigenvalue) is either split off at the
//!   top of the active block, when `h_{j,j−1}` is zero or two consecutive subdiagonals are
//!   small enough, or chased down to `t_{nn}` by rotations and split off at the bottom.
//! - **Shifts.** The eigenvalues of the trailing 2×2 pencil (`DLAG2`): a real one nearer to
//!   `h_{nn}/t_{nn}` gives an implicit single-shift sweep of Givens rotations, a complex pair an
//!   implicit Francis double-shift sweep of 3×3 Householder reflectors (the first column of the
//!   shifted product by the EISPACK `QZIT` formula; the right reflectors that keep `T`
//!   triangular are found by solving a 2×2 system, LAPACK's `DLAGBC` trick). Every tenth
//!   iteration without deflation uses an exceptional single shift.
//! - **2×2 blocks.** A 2×2 active block with complex eigenvalues is standardized: its `T`
//!   block is diagonalized by the rotations of the 2×2 SVD (`DLASV2`) and made positive, so
//!   that `t_{jj} ≥ t_{j+1,j+1} > 0`; if the rotations moved the eigenvalues onto the real line
//!   the iteration continues and splits the block.
//! - **Signs.** Every 1×1 block gets `t_{jj} ≥ 0` by negating the column `j` of `S`, `T` and
//!   `Z`.
//! - **Limit.** At most `30·n` iterations in total, else [`EquationError::NoConvergence`].
//!
//! The iteration is backward stable: `(S, T)` is exactly equivalent to `(H + E, T + F)` with
//! `‖E‖ ≈ n·ε·‖H‖`, `‖F‖ ≈ n·ε·‖T‖`.

use super::kernels::{SAFMIN, ULP, block_lag2, larfg, lartg, lasv2, negate_col, rot_cols, rot_rows};
use crate::Mat;
use crate::error::EquationError;

/// Runs the QZ iteration on the Hessenberg–triangular pair `(h, t)`, accumulating the left
/// transformations into `q` and the right ones into `z` (`q ← q·Q`, `z ← z·Z`).
pub(super) fn qz(h: &mut Mat, t: &mut Mat, q: &mut Mat, z: &mut Mat) -> Result<(), EquationError> {
    let n = h.nrows();
    if n == 0 {
        return Ok(());
    }
    let safmax = 1.0 / SAFMIN;
    let anorm = hessenberg_norm(h);
    let bnorm = t.norm();
    let atol = SAFMIN.max(ULP * anorm);
    let btol = SAFMIN.max(ULP * bnorm);
    let ascale = 1.0 / SAFMIN.max(anorm);
    let bscale = 1.0 / SAFMIN.max(bnorm);
    let nq = q.nrows();
    let nz = z.nrows();

    // Rows/columns 0..=ilast are still active; ifrstm = 0 and ilastm = n − 1 throughout
    // because the whole Schur form is wanted.
    let ilo = 0usize;
    let ifrstm = 0usize;
    let ilastm = n - 1;
    let mut ilast = n - 1;
    let mut iiter = 0usize;
    let mut eshift = 0.0f64;
    let maxit = 30 * n;

    // Subdiagonal deflation test at row j (j ≥ 1).
    let small_sub =
        |h: &Mat, j: usize| h[(j, j - 1)].abs() <= SAFMIN.max(ULP * (h[(j, j)].abs() + h[(j - 1, j - 1)].abs()));

    for _jiter in 0..maxit {
        // ---- Split the matrix if possible. ----
        // What to do next: deflate a 1×1 at ilast (with or without first zeroing
        // h[ilast][ilast−1] because t[ilast][ilast] = 0), or a QZ step on ifirst..=ilast.
        enum Next {
            Deflate1,
            ZeroSubThenDeflate1,
            Step(usize),
        }
        let next = 'split: {
            if ilast == ilo {
                break 'split Next::Deflate1;
            }
            if small_sub(h, ilast) {
                h[(ilast, ilast - 1)] = 0.0;
                break 'split Next::Deflate1;
            }
            if t[(ilast, ilast)].abs() <= btol {
                t[(ilast, ilast)] = 0.0;
                break 'split Next::ZeroSubThenDeflate1;
            }
            // General case: look for a split or a zero of T from the bottom up.
            let mut j = ilast - 1;
            loop {
                // Test 1: h[j][j−1] = 0 or j = ilo.
                let ilazro = if j == ilo {
                    true
                } else if small_sub(h, j) {
                    h[(j, j - 1)] = 0.0;
                    true
                } else {
                    false
                };
                // Test 2: t[j][j] = 0.
                if t[(j, j)].abs() < btol {
                    t[(j, j)] = 0.0;
                    // Test 1a: two consecutive small subdiagonals in H.
                    let mut ilazr2 = false;
                    if !ilazro {
                        let mut temp = h[(j, j - 1)].abs();
                        let mut temp2 = h[(j, j)].abs();
                        let tempr = temp.max(temp2);
                        if tempr < 1.0 && tempr != 0.0 {
                            temp /= tempr;
                            temp2 /= tempr;
                        }
                        if temp * (ascale * h[(j + 1, j)].abs()) <= temp2 * (ascale * atol) {
                            ilazr2 = true;
                        }
                    }
                    if ilazro || ilazr2 {
                        // The leading diagonal entry of T in the block is zero: split a 1×1
                        // block off at the top (at j), repeatedly while the next one is zero.
                        for jch in j..ilast {
                            let (c, s, r) = lartg(h[(jch, jch)], h[(jch + 1, jch)]);
                            h[(jch, jch)] = r;
                            h[(jch + 1, jch)] = 0.0;
                            rot_rows(h, jch, jch + 1, jch + 1..ilastm + 1, c, s);
                            rot_rows(t, jch, jch + 1, jch + 1..ilastm + 1, c, s);
                            rot_cols(q, jch, jch + 1, 0..nq, c, s);
                            if ilazr2 {
                                h[(jch, jch - 1)] *= c;
                            }
                            ilazr2 = false;
                            if t[(jch + 1, jch + 1)].abs() >= btol {
                                if jch + 1 >= ilast {
                                    break 'split Next::Deflate1;
                                }
                                break 'split Next::Step(jch + 1);
                            }
                            t[(jch + 1, jch + 1)] = 0.0;
                        }
                        break 'split Next::ZeroSubThenDeflate1;
                    }
                    // Only test 2 passed: chase the zero down to t[ilast][ilast].
                    for jch in j..ilast {
                        let (c, s, r) = lartg(t[(jch, jch + 1)], t[(jch + 1, jch + 1)]);
                        t[(jch, jch + 1)] = r;
                        t[(jch + 1, jch + 1)] = 0.0;
                        if jch + 1 < ilastm {
                            rot_rows(t, jch, jch + 1, jch + 2..ilastm + 1, c, s);
                        }
                        rot_rows(h, jch, jch + 1, jch - 1..ilastm + 1, c, s);
                        rot_cols(q, jch, jch + 1, 0..nq, c, s);
                        let (c, s, r) = lartg(h[(jch + 1, jch)], h[(jch + 1, jch - 1)]);
                        h[(jch + 1, jch)] = r;
                        h[(jch + 1, jch - 1)] = 0.0;
                        rot_cols(h, jch, jch - 1, ifrstm..jch + 1, c, s);
                        rot_cols(t, jch, jch - 1, ifrstm..jch, c, s);
                        rot_cols(z, jch, jch - 1, 0..nz, c, s);
                    }
                    break 'split Next::ZeroSubThenDeflate1;
                } else if ilazro {
                    // Only test 1 passed: work on j..=ilast.
                    break 'split Next::Step(j);
                }
                // Neither test passed: try the next j (j = ilo always passes test 1).
                j -= 1;
            }
        };

        let ifirst = match next {
            Next::ZeroSubThenDeflate1 | Next::Deflate1 => {
                if matches!(next, Next::ZeroSubThenDeflate1) {
                    // t[ilast][ilast] = 0: clear h[ilast][ilast−1] to split off a 1×1 block.
                    let (c, s, r) = lartg(h[(ilast, ilast)], h[(ilast, ilast - 1)]);
                    h[(ilast, ilast)] = r;
                    h[(ilast, ilast - 1)] = 0.0;
                    rot_cols(h, ilast, ilast - 1, ifrstm..ilast, c, s);
                    rot_cols(t, ilast, ilast - 1, ifrstm..ilast, c, s);
                    rot_cols(z, ilast, ilast - 1, 0..nz, c, s);
                }
                // h[ilast][ilast−1] = 0: standardize the sign of T (and write a zero as +0).
                if t[(ilast, ilast)] < 0.0 {
                    negate_col(h, ilast, ifrstm..ilast + 1);
                    negate_col(t, ilast, ifrstm..ilast + 1);
                    negate_col(z, ilast, 0..nz);
                } else if t[(ilast, ilast)] == 0.0 {
                    t[(ilast, ilast)] = 0.0;
                }
                if ilast == ilo {
                    return Ok(());
                }
                ilast -= 1;
                iiter = 0;
                eshift = 0.0;
                continue;
            }
            Next::Step(f) => f,
        };

        // ---- QZ step on ifirst..=ilast (ifirst < ilast, |t_jj| ≥ btol there). ----
        iiter += 1;
        let (mut s1, mut wr, wi);
        if iiter.is_multiple_of(10) {
            // Exceptional shift (single shift only).
            if (maxit as f64 * SAFMIN) * h[(ilast, ilast - 1)].abs() < t[(ilast - 1, ilast - 1)].abs() {
                eshift = h[(ilast, ilast - 1)] / t[(ilast - 1, ilast - 1)];
            } else {
                eshift += 1.0 / (SAFMIN * maxit as f64);
            }
            s1 = 1.0;
            wr = eshift;
            wi = 0.0;
        } else {
            // Shifts from the trailing 2×2 pencil; the first root of DLAG2 is the Wilkinson
            // shift.
            let (sc1, sc2, w1, w2, wim) = block_lag2(h, t, ilast - 1);
            let tll = t[(ilast, ilast)];
            let hll = h[(ilast, ilast)];
            if ((w1 / sc1) * tll - hll).abs() > ((w2 / sc2) * tll - hll).abs() {
                s1 = sc2;
                wr = w2;
            } else {
                s1 = sc1;
                wr = w1;
            }
            wi = wim;
        }

        if wi == 0.0 {
            // ---- Implicit single-shift sweep. ----
            // Guard the shift against overflow.
            let temp = ascale.min(1.0) * (0.5 * safmax);
            let mut scale = if s1 > temp { temp / s1 } else { 1.0 };
            let temp = bscale.min(1.0) * (0.5 * safmax);
            if wr.abs() > temp {
                scale = scale.min(temp / wr.abs());
            }
            s1 *= scale;
            wr *= scale;
            // Two consecutive small subdiagonals: start the sweep lower.
            let mut istart = ifirst;
            for j in (ifirst + 1..ilast).rev() {
                let mut temp = (s1 * h[(j, j - 1)]).abs();
                let mut temp2 = (s1 * h[(j, j)] - wr * t[(j, j)]).abs();
                let tempr = temp.max(temp2);
                if tempr < 1.0 && tempr != 0.0 {
                    temp /= tempr;
                    temp2 /= tempr;
                }
                if ((ascale * h[(j + 1, j)]) * temp).abs() <= (ascale * atol) * temp2 {
                    istart = j;
                    break;
                }
            }
            let (mut c, mut s, _) = lartg(
                s1 * h[(istart, istart)] - wr * t[(istart, istart)],
                s1 * h[(istart + 1, istart)],
            );
            for j in istart..ilast {
                if j > istart {
                    let (c2, s2, r) = lartg(h[(j, j - 1)], h[(j + 1, j - 1)]);
                    c = c2;
                    s = s2;
                    h[(j, j - 1)] = r;
                    h[(j + 1, j - 1)] = 0.0;
                }
                rot_rows(h, j, j + 1, j..ilastm + 1, c, s);
                rot_rows(t, j, j + 1, j..ilastm + 1, c, s);
                rot_cols(q, j, j + 1, 0..nq, c, s);
                let (c2, s2, r) = lartg(t[(j + 1, j + 1)], t[(j + 1, j)]);
                t[(j + 1, j + 1)] = r;
                t[(j + 1, j)] = 0.0;
                rot_cols(h, j + 1, j, ifrstm..(j + 2).min(ilast) + 1, c2, s2);
                rot_cols(t, j + 1, j, ifrstm..j + 1, c2, s2);
                rot_cols(z, j + 1, j, 0..nz, c2, s2);
            }
            continue;
        }

        if ifirst + 1 == ilast {
            // ---- 2×2 block with complex eigenvalues: standardize. ----
            // Diagonalize its T block by the rotations of its SVD, with t11 > 0.
            let l = ilast;
            let (mut b22, mut b11, mut sr, mut cr, sl, cl) = lasv2(t[(l - 1, l - 1)], t[(l - 1, l)], t[(l, l)]);
            if b11 < 0.0 {
                cr = -cr;
                sr = -sr;
                b11 = -b11;
                b22 = -b22;
            }
            rot_rows(h, l - 1, l, l - 1..ilastm + 1, cl, sl);
            rot_cols(h, l - 1, l, ifrstm..l + 1, cr, sr);
            if l < ilastm {
                rot_rows(t, l - 1, l, l + 1..ilastm + 1, cl, sl);
            }
            if ifrstm < l - 1 {
                rot_cols(t, l - 1, l, ifrstm..ifirst, cr, sr);
            }
            rot_cols(q, l - 1, l, 0..nq, cl, sl);
            rot_cols(z, l - 1, l, 0..nz, cr, sr);
            t[(l - 1, l - 1)] = b11;
            t[(l - 1, l)] = 0.0;
            t[(l, l - 1)] = 0.0;
            t[(l, l)] = b22;
            if b22 < 0.0 {
                negate_col(h, l, ifrstm..l + 1);
                negate_col(t, l, ifrstm..l + 1);
                negate_col(z, l, 0..nz);
            }
            // If the standardization moved the shift onto the real line, iterate again (a real
            // single-shift step will split the block).
            let (_, _, _, _, wi2) = block_lag2(h, t, l - 1);
            if wi2 == 0.0 {
                continue;
            }
            if ifirst == ilo {
                return Ok(());
            }
            ilast = ifirst - 1;
            iiter = 0;
            eshift = 0.0;
            continue;
        }

        // ---- Francis implicit double-shift sweep on a block of order ≥ 3. ----
        // First column of (A·B⁻¹)² − c·A·B⁻¹ + d (EISPACK QZIT), scaled.
        let (f, l) = (ifirst, ilast);
        let ad11 = (ascale * h[(l - 1, l - 1)]) / (bscale * t[(l - 1, l - 1)]);
        let ad21 = (ascale * h[(l, l - 1)]) / (bscale * t[(l - 1, l - 1)]);
        let ad12 = (ascale * h[(l - 1, l)]) / (bscale * t[(l, l)]);
        let ad22 = (ascale * h[(l, l)]) / (bscale * t[(l, l)]);
        let u12 = t[(l - 1, l)] / t[(l, l)];
        let ad11l = (ascale * h[(f, f)]) / (bscale * t[(f, f)]);
        let ad21l = (ascale * h[(f + 1, f)]) / (bscale * t[(f, f)]);
        let ad12l = (ascale * h[(f, f + 1)]) / (bscale * t[(f + 1, f + 1)]);
        let ad22l = (ascale * h[(f + 1, f + 1)]) / (bscale * t[(f + 1, f + 1)]);
        let ad32l = (ascale * h[(f + 2, f + 1)]) / (bscale * t[(f + 1, f + 1)]);
        let u12l = t[(f, f + 1)] / t[(f + 1, f + 1)];
        let mut v = [
            (ad11 - ad11l) * (ad22 - ad11l) - ad12 * ad21 + ad21 * u12 * ad11l + (ad12l - ad11l * u12l) * ad21l,
            ((ad22l - ad11l) - ad21l * u12l - (ad11 - ad11l) - (ad22 - ad11l) + ad21 * u12) * ad21l,
            ad32l * ad21l,
        ];
        let (_, mut tau) = larfg(&mut v);
        v[0] = 1.0;

        for j in f..l - 1 {
            // Zero column j−1 of H below the subdiagonal (except at the start).
            if j > f {
                v = [h[(j, j - 1)], h[(j + 1, j - 1)], h[(j + 2, j - 1)]];
                let (beta, tau2) = larfg(&mut v);
                tau = tau2;
                v[0] = 1.0;
                h[(j, j - 1)] = beta;
                h[(j + 1, j - 1)] = 0.0;
                h[(j + 2, j - 1)] = 0.0;
            }
            reflect_rows3(h, j, j..ilastm + 1, v, tau);
            reflect_rows3(t, j, j..ilastm + 1, v, tau);
            reflect_cols3(q, j, 0..nq, v, tau);

            // Zero column j of T below the diagonal with a reflector from the right: its
            // first column is proportional to [scale; −u] where W·u = scale·T[j+1..j+3][j],
            // W = T[j+1..j+3][j+1..j+3] (LU with complete pivoting, scaled against overflow).
            let mut ilpivt = false;
            let temp = t[(j + 1, j + 1)].abs().max(t[(j + 1, j + 2)].abs());
            let temp2 = t[(j + 2, j + 1)].abs().max(t[(j + 2, j + 2)].abs());
            let (scale, mut u1, mut u2);
            if temp.max(temp2) < SAFMIN {
                scale = 0.0;
                u1 = 1.0;
                u2 = 0.0;
            } else {
                let (mut w11, mut w21, mut w12, mut w22);
                if temp >= temp2 {
                    w11 = t[(j + 1, j + 1)];
                    w21 = t[(j + 2, j + 1)];
                    w12 = t[(j + 1, j + 2)];
                    w22 = t[(j + 2, j + 2)];
                    u1 = t[(j + 1, j)];
                    u2 = t[(j + 2, j)];
                } else {
                    w21 = t[(j + 1, j + 1)];
                    w11 = t[(j + 2, j + 1)];
                    w22 = t[(j + 1, j + 2)];
                    w12 = t[(j + 2, j + 2)];
                    u2 = t[(j + 1, j)];
                    u1 = t[(j + 2, j)];
                }
                // Swap columns if necessary.
                if w12.abs() > w11.abs() {
                    ilpivt = true;
                    std::mem::swap(&mut w11, &mut w12);
                    std::mem::swap(&mut w21, &mut w22);
                }
                // LU factor.
                let m = w21 / w11;
                u2 -= m * u1;
                w22 -= m * w12;
                // Solve, with the scale factor.
                if w22.abs() < SAFMIN {
                    scale = 0.0;
                    u2 = 1.0;
                    u1 = -w12 / w11;
                } else {
                    let mut sc = 1.0f64;
                    if w22.abs() < u2.abs() {
                        sc = (w22 / u2).abs();
                    }
                    if w11.abs() < u1.abs() {
                        sc = sc.min((w11 / u1).abs());
                    }
                    u2 = (sc * u2) / w22;
                    u1 = (sc * u1 - w12 * u2) / w11;
                    scale = sc;
                }
            }
            if ilpivt {
                std::mem::swap(&mut u1, &mut u2);
            }
            // Householder vector.
            let t1 = (scale * scale + u1 * u1 + u2 * u2).sqrt();
            let tau_r = 1.0 + scale / t1;
            let vs = -1.0 / (scale + t1);
            let vr = [1.0, vs * u1, vs * u2];
            reflect_cols3(h, j, ifrstm..(j + 3).min(l) + 1, vr, tau_r);
            reflect_cols3(t, j, ifrstm..j + 3, vr, tau_r);
            reflect_cols3(z, j, 0..nz, vr, tau_r);
            t[(j + 1, j)] = 0.0;
            t[(j + 2, j)] = 0.0;
        }

        // Last two rows: Givens rotations.
        let j = l - 1;
        let (c, s, r) = lartg(h[(j, j - 1)], h[(j + 1, j - 1)]);
        h[(j, j - 1)] = r;
        h[(j + 1, j - 1)] = 0.0;
        rot_rows(h, j, j + 1, j..ilastm + 1, c, s);
        rot_rows(t, j, j + 1, j..ilastm + 1, c, s);
        rot_cols(q, j, j + 1, 0..nq, c, s);
        let (c, s, r) = lartg(t[(j + 1, j + 1)], t[(j + 1, j)]);
        t[(j + 1, j + 1)] = r;
        t[(j + 1, j)] = 0.0;
        rot_cols(h, j + 1, j, ifrstm..l + 1, c, s);
        rot_cols(t, j + 1, j, ifrstm..l, c, s);
        rot_cols(z, j + 1, j, 0..nz, c, s);
    }
    Err(EquationError::NoConvergence {
        routine: "the QZ iteration (GeneralizedSchur::new)",
        iterations: maxit,
    })
}

/// Frobenius norm of the upper Hessenberg part of `h`.
fn hessenberg_norm(h: &Mat) -> f64 {
    let n = h.nrows();
    let mut scale = 0.0f64;
    let mut ssq = 1.0f64;
    for j in 0..n {
        for i in 0..(j + 2).min(n) {
            let v = h[(i, j)].abs();
            if v != 0.0 {
                if scale < v {
                    ssq = 1.0 + ssq * (scale / v) * (scale / v);
                    scale = v;
                } else {
                    ssq += (v / scale) * (v / scale);
                }
            }
        }
    }
    scale * ssq.sqrt()
}

/// Rows `r..r+3` over the columns `cols`: `M ← (I − τ·v·vᵀ)·M`, `v[0] = 1`.
#[inline]
fn reflect_rows3(m: &mut Mat, r: usize, cols: std::ops::Range<usize>, v: [f64; 3], tau: f64) {
    if tau == 0.0 || cols.is_empty() {
        return;
    }
    let n = m.nrows();
    let (t2, t3) = (tau * v[1], tau * v[2]);
    for col in m.as_mut_slice()[cols.start * n..cols.end * n].chunks_exact_mut(n) {
        let s = col[r] + v[1] * col[r + 1] + v[2] * col[r + 2];
        col[r] -= s * tau;
        col[r + 1] -= s * t2;
        col[r + 2] -= s * t3;
    }
}

/// Columns `c..c+3` over the rows `rows`: `M ← M·(I − τ·v·vᵀ)`, `v[0] = 1`.
#[inline]
fn reflect_cols3(m: &mut Mat, c: usize, rows: std::ops::Range<usize>, v: [f64; 3], tau: f64) {
    if tau == 0.0 || rows.is_empty() {
        return;
    }
    let n = m.nrows();
    let (t2, t3) = (tau * v[1], tau * v[2]);
    let data = &mut m.as_mut_slice()[c * n..(c + 3) * n];
    let (x, rest) = data.split_at_mut(n);
    let (y, w) = rest.split_at_mut(n);
    for i in rows {
        let s = x[i] + v[1] * y[i] + v[2] * w[i];
        x[i] -= s * tau;
        y[i] -= s * t2;
        w[i] -= s * t3;
    }
}
