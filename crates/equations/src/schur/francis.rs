//! The implicit double-shift Francis QR iteration (LAPACK `DLAHQR`).

use super::householder::{apply2_cols, apply3_cols, larfg};
use super::standardize::standardize_block;
use crate::Mat;
use crate::error::EquationError;

/// Francis double-shift QR on an upper Hessenberg `H`, accumulating into `Z`; on return `H`
/// is in real Schur form with standardized 2×2 blocks.
pub(super) fn francis_qr(h: &mut Mat, z: &mut Mat) -> Result<(), EquationError> {
    lahqr(h, z).map_err(|_| EquationError::NoConvergence {
        routine: "real Schur (Francis QR)",
        iterations: 30 * h.nrows().max(10),
    })
}

/// [`francis_qr`] with LAPACK `DLAHQR`'s report of a failure: `Err(i)` when the iteration
/// did not converge within `30·max(n, 10)` iterations on the active block ending at row `i`
/// (0-based); then rows and columns `i+1..` are in (standardized) Schur form and the rest of
/// `H` is still Hessenberg, with `H` and `Z` updated consistently throughout.
pub(super) fn lahqr(h: &mut Mat, z: &mut Mat) -> Result<(), usize> {
    let n = h.nrows();
    if n == 0 {
        return Ok(());
    }
    let nz = z.nrows();
    let ulp = f64::EPSILON;
    let safmin = f64::MIN_POSITIVE;
    let smlnum = safmin * (n as f64 / ulp);
    // Clear below the first subdiagonal (exact zeros from the reduction).
    for j in 0..n {
        for i in j + 2..n {
            h[(i, j)] = 0.0;
        }
    }
    let itmax = 30 * n.max(10);
    let mut i = n - 1; // active block is l..=i
    let mut kdefl = 0usize;
    loop {
        let mut l = 0usize;
        let mut converged = false;
        for its in 0..=itmax {
            // Look for a single small subdiagonal element.
            let mut k = i;
            while k > l {
                let hk = h[(k, k - 1)].abs();
                if hk <= smlnum {
                    break;
                }
                let mut tst = h[(k - 1, k - 1)].abs() + h[(k, k)].abs();
                if tst == 0.0 {
                    if k >= l + 2 {
                        tst += h[(k - 1, k - 2)].abs();
                    }
                    if k < i {
                        tst += h[(k + 1, k)].abs();
                    }
                }
                if hk <= ulp * tst {
                    let ab = hk.max(h[(k - 1, k)].abs());
                    let ba = hk.min(h[(k - 1, k)].abs());
                    let aa = h[(k, k)].abs().max((h[(k - 1, k - 1)] - h[(k, k)]).abs());
                    let bb = h[(k, k)].abs().min((h[(k - 1, k - 1)] - h[(k, k)]).abs());
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h[(l, l - 1)] = 0.0;
            }
            if l + 1 >= i {
                converged = true;
                break;
            }
            kdefl += 1;
            let _ = its;
            // Shifts.
            let (h11, h12, h21, h22);
            if kdefl.is_multiple_of(20) {
                let s = h[(i, i - 1)].abs() + h[(i - 1, i - 2)].abs();
                h11 = 0.75 * s + h[(i, i)];
                h12 = -0.4375 * s;
                h21 = s;
                h22 = h11;
            } else if kdefl.is_multiple_of(10) {
                let s = h[(l + 1, l)].abs() + h[(l + 2, l + 1)].abs();
                h11 = 0.75 * s + h[(l, l)];
                h12 = -0.4375 * s;
                h21 = s;
                h22 = h11;
            } else {
                h11 = h[(i - 1, i - 1)];
                h21 = h[(i, i - 1)];
                h12 = h[(i - 1, i)];
                h22 = h[(i, i)];
            }
            let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
            let (rt1r, rt1i, rt2r, rt2i);
            if s == 0.0 {
                rt1r = 0.0;
                rt1i = 0.0;
                rt2r = 0.0;
                rt2i = 0.0;
            } else {
                let (a11, a12, a21, a22) = (h11 / s, h12 / s, h21 / s, h22 / s);
                let tr = (a11 + a22) / 2.0;
                let det = (a11 - tr) * (a22 - tr) - a12 * a21;
                let rtdisc = det.abs().sqrt();
                if det >= 0.0 {
                    rt1r = tr * s;
                    rt2r = rt1r;
                    rt1i = rtdisc * s;
                    rt2i = -rt1i;
                } else {
                    let r1 = tr + rtdisc;
                    let r2 = tr - rtdisc;
                    let r = if (r1 - a22).abs() <= (r2 - a22).abs() { r1 } else { r2 };
                    rt1r = r * s;
                    rt2r = rt1r;
                    rt1i = 0.0;
                    rt2i = 0.0;
                }
            }
            // Look for two consecutive small subdiagonals.
            let mut v = [0.0f64; 3];
            let mut m = i - 2;
            loop {
                let h21s0 = h[(m + 1, m)];
                let s = (h[(m, m)] - rt2r).abs() + rt2i.abs() + h21s0.abs();
                let h21s = h21s0 / s;
                v[0] = h21s * h[(m, m + 1)] + (h[(m, m)] - rt1r) * ((h[(m, m)] - rt2r) / s) - rt1i * (rt2i / s);
                v[1] = h21s * (h[(m, m)] + h[(m + 1, m + 1)] - rt1r - rt2r);
                v[2] = h21s * h[(m + 2, m + 1)];
                let s = v[0].abs() + v[1].abs() + v[2].abs();
                v[0] /= s;
                v[1] /= s;
                v[2] /= s;
                if m == l {
                    break;
                }
                let h00 = h[(m, m - 1)].abs() * (v[1].abs() + v[2].abs());
                let h11 = v[0].abs() * (h[(m - 1, m - 1)].abs() + h[(m, m)].abs() + h[(m + 1, m + 1)].abs());
                if h00 <= ulp * h11 {
                    break;
                }
                m -= 1;
            }
            // Double-shift QR sweep over rows m..=i.
            for k in m..i {
                let nr = 3.min(i - k + 1);
                if k > m {
                    for r in 0..nr {
                        v[r] = h[(k + r, k - 1)];
                    }
                }
                let (beta, t1) = larfg(&mut v[..nr]);
                if k > m {
                    h[(k, k - 1)] = beta;
                    h[(k + 1, k - 1)] = 0.0;
                    if k < i - 1 {
                        h[(k + 2, k - 1)] = 0.0;
                    }
                } else if m > l {
                    h[(k, k - 1)] *= 1.0 - t1;
                }
                let v2 = v[1];
                let t2 = t1 * v2;
                if nr == 3 {
                    let v3 = v[2];
                    let t3 = t1 * v3;
                    for col in h.as_mut_slice()[k * n..].chunks_exact_mut(n) {
                        let c = &mut col[k..k + 3];
                        let sum = c[0] + v2 * c[1] + v3 * c[2];
                        c[0] -= sum * t1;
                        c[1] -= sum * t2;
                        c[2] -= sum * t3;
                    }
                    let jmax = (k + 3).min(i);
                    apply3_cols(h, k, 0..jmax + 1, v2, v3, t1, t2, t3);
                    apply3_cols(z, k, 0..nz, v2, v3, t1, t2, t3);
                } else {
                    for col in h.as_mut_slice()[k * n..].chunks_exact_mut(n) {
                        let c = &mut col[k..k + 2];
                        let sum = c[0] + v2 * c[1];
                        c[0] -= sum * t1;
                        c[1] -= sum * t2;
                    }
                    apply2_cols(h, k, 0..i + 1, v2, t1, t2);
                    apply2_cols(z, k, 0..nz, v2, t1, t2);
                }
            }
        }
        if !converged {
            return Err(i);
        }
        if l + 1 == i {
            standardize_block(h, z, i - 1);
        }
        kdefl = 0;
        if l == 0 {
            break;
        }
        i = l - 1;
    }
    Ok(())
}
