//! The small-bulge multishift QR algorithm with aggressive early deflation, for the larger
//! orders.
//!
//! # Method
//!
//! Braman, Byers & Mathias, "The multishift QR algorithm. Part I: Maintaining well-focused
//! shifts and level 3 performance" and "Part II: Aggressive early deflation", *SIAM J. Matrix
//! Anal. Appl.* 23 (2002) 929–947 and 948–973, in the form of LAPACK 3.12's `DLAQR0` (driver),
//! `DLAQR5` (sweep), `DLAQR1` (first column of the shift polynomial) and `DLAQR4` (the same
//! driver one level down), with the tuning of LAPACK's `IPARMQ`:
//!
//! * every iteration first looks for converged eigenvalues in a trailing *deflation window*
//!   of about `IPARMQ`'s `NW` rows (aggressive early deflation, [`super::aed`]);
//! * if that deflates little (at most 14 % of the window, `NIBBLE`), a QR sweep follows with
//!   `NS` shifts: the window's undeflatable Ritz values, those of smallest magnitude. The
//!   shifts ride as `NS/2` double-shift 3×3 bulges in a tightly packed chain that is chased
//!   down the diagonal `NS` columns at a time: inside a `2·NS`-square slab the reflectors are
//!   applied near the diagonal and accumulated into an orthogonal `U`, and the rest of `H` and
//!   `Z` is updated by three matrix products per slab (`DLAQR5` with `KACC22 = 1`; below 14
//!   shifts the reflectors go straight to the whole rows and columns, as `IPARMQ` says);
//! * each bulge checks for a negligible subdiagonal as it passes ("vigilant" deflation, with
//!   the Ahues–Tisseur test), and a bulge that collapsed is re-introduced when that is safe;
//! * exceptional shifts after every 6 iterations without deflation, and a varying window
//!   after 5.
//!
//! `IPARMQ`'s parameters for an active order `nh` (those of the whole matrix, as in LAPACK):
//! `NS = 2, 4, 10` from `nh = 1, 30, 60`; `max(10, nh / round(log₂ nh))` from 150; 64 from 590;
//! the window `NW = NS` up to `nh = 500` and `3·NS/2` above; windows of more than `NMIN = 75`
//! rows are themselves reduced by this algorithm one level down (`DLAQR4`), smaller ones by
//! the double-shift QR ([`super::francis`]).

use super::aed::{AedWork, aed};
use super::blocks::{Scratch, left_mul_t, right_mul};
use super::francis::lahqr;
use super::householder::{apply2_cols, apply2_rows, apply3_cols, apply3_rows, larfg};
use super::standardize::lanv2_eigs;
use super::{block_eigs, blocks_of};
use crate::Mat;

/// Orders up to which `DLAQR0` hands the whole problem to the double-shift QR (`NTINY`).
const NTINY: usize = 15;
/// Deflation windows of more than `NMIN` rows are reduced by the multishift QR itself.
pub(super) const NMIN: usize = 75;
/// A sweep is skipped when the deflation window deflated more than `NIBBLE` % of its rows.
const NIBBLE: usize = 14;
/// Iterations without deflation after which the window size varies.
const KEXNW: usize = 5;
/// Iterations without deflation after which exceptional shifts are used.
const KEXSH: usize = 6;
/// The exceptional shifts' constants (as in `DLAHQR`).
const WILK1: f64 = 0.75;
const WILK2: f64 = -0.4375;
/// Shift counts from which the sweep accumulates its reflectors for matrix products
/// (`IPARMQ`'s `KACMIN`).
const KACMIN: usize = 14;

/// `IPARMQ`'s recommended number of simultaneous shifts for active order `nh`.
pub(super) fn recommended_shifts(nh: usize) -> usize {
    let mut ns = 2;
    if nh >= 30 {
        ns = 4;
    }
    if nh >= 60 {
        ns = 10;
    }
    if nh >= 150 {
        // NINT(LOG(REAL(NH)) / LOG(TWO)) in single precision.
        let l = ((nh as f32).ln() / 2f32.ln()).round() as usize;
        ns = 10.max(nh / l);
    }
    if nh >= 590 {
        ns = 64;
    }
    if nh >= 3000 {
        ns = 128;
    }
    if nh >= 6000 {
        ns = 256;
    }
    2.max(ns - ns % 2)
}

/// `IPARMQ`'s recommended deflation window size for active order `nh`.
pub(super) fn recommended_window(nh: usize) -> usize {
    let ns = recommended_shifts(nh);
    if nh <= 500 { ns } else { 3 * ns / 2 }
}

/// 1-based element of a column-major slice with leading dimension `ld`, as in the Fortran.
macro_rules! at {
    ($d:expr, $ld:expr, $i:expr, $j:expr) => {
        $d[($i) - 1 + (($j) - 1) * $ld]
    };
}

/// The multishift QR iteration on the upper Hessenberg `H` (order `n`), accumulating into
/// `Z` (`n` rows, or none): on success `H` is in real Schur form with standardized 2×2
/// blocks (below the first subdiagonal exactly zero). LAPACK `DLAQR0` with `WANTT`, on the
/// whole matrix; `top_level = false` gives `DLAQR4` (deflation windows and shift
/// computations by the double-shift QR only). `Err(i)`: no convergence within
/// `30·max(10, n)` iterations; rows `i+1..` (0-based) have converged and `H`, `Z` are
/// consistent.
pub(super) fn multishift_qr(h: &mut Mat, z: &mut Mat, top_level: bool) -> Result<(), usize> {
    let n = h.nrows();
    if n == 0 {
        return Ok(());
    }
    if n <= NTINY {
        return lahqr(h, z);
    }
    let result = laqr0(h, z, top_level);
    // DHSEQR's "clear out the trash".
    for j in 0..n {
        for i in j + 2..n {
            h[(i, j)] = 0.0;
        }
    }
    result
}

/// `DLAQR0`/`DLAQR4`, 1-based active block `ilo = 1`, `ihi = n` (`n > NTINY`).
fn laqr0(h: &mut Mat, z: &mut Mat, top_level: bool) -> Result<(), usize> {
    let n = h.nrows();
    let (ilo, ihi) = (1usize, n);
    let nh_all = ihi - ilo + 1;
    let nwr = recommended_window(nh_all).max(2).min(nh_all).min((n - 1) / 3);
    let nsr = recommended_shifts(nh_all).min((n - 3) / 6).min(ihi - ilo);
    let nsr = 2.max(nsr - nsr % 2);
    let nmin = NMIN.max(NTINY);
    let nwmax = (n - 1) / 3;
    let mut nw = nwmax;
    let nsmax = (n - 3) / 6;
    let nsmax = nsmax - nsmax % 2;
    let accum = recommended_shifts(nh_all) >= KACMIN;
    let mut ndfl = 1usize;
    let mut ndec: isize = -1;
    let itmax = 30usize.max(2 * KEXSH) * 10usize.max(nh_all);
    // Ritz values and shifts, by row (1-based: wr[i - 1]).
    let mut wr = vec![0.0f64; n];
    let mut wi = vec![0.0f64; n];
    let mut ws = Workspace::default();
    let mut kbot = ihi;
    for _ in 0..itmax {
        if kbot < ilo {
            return Ok(());
        }
        // The active block ktop..=kbot: below the last zero subdiagonal.
        let mut ktop = ilo;
        for k in (ilo + 1..=kbot).rev() {
            if h[(k - 1, k - 2)] == 0.0 {
                ktop = k;
                break;
            }
        }
        let nh = kbot - ktop + 1;
        let nwupbd = nh.min(nwmax);
        // The deflation window: NWR rows, doubled while no deflation happens, one more row
        // where that makes its top subdiagonal smaller.
        if ndfl < KEXNW {
            nw = nwupbd.min(nwr);
        } else {
            nw = nwupbd.min(2 * nw);
        }
        if nw < nwmax {
            if nw + 1 >= nh {
                nw = nh;
            } else {
                let kwtop = kbot - nw + 1;
                if h[(kwtop - 1, kwtop - 2)].abs() > h[(kwtop - 2, kwtop - 3)].abs() {
                    nw += 1;
                }
            }
        }
        if ndfl < KEXNW {
            ndec = -1;
        } else if ndec >= 0 || nw >= nwupbd {
            ndec += 1;
            if (nw as isize) - ndec < 2 {
                ndec = 0;
            }
            nw = (nw as isize - ndec) as usize;
        }
        // Aggressive early deflation: `ld` converged eigenvalues, `ls` shifts above them.
        let (ls, ld) = aed(h, z, ktop, kbot, nw, &mut wr, &mut wi, top_level, &mut ws.aed);
        kbot -= ld;
        let mut ks = kbot + 1 - ls;
        // Skip the sweep when enough deflated (and the active block is not small).
        if ld == 0 || (100 * ld <= nw * NIBBLE && kbot + 1 - ktop > nmin.min(nwmax)) {
            let mut ns = nsmax.min(nsr).min(2.max(kbot - ktop));
            ns -= ns % 2;
            if ndfl.is_multiple_of(KEXSH) {
                // Exceptional shifts.
                ks = kbot + 1 - ns;
                let mut i = kbot;
                while i >= (ks + 1).max(ktop + 2) {
                    let ss = h[(i - 1, i - 2)].abs() + h[(i - 2, i - 3)].abs();
                    let aa = WILK1 * ss + h[(i - 1, i - 1)];
                    let ((r1, i1), (r2, i2)) = lanv2_eigs(aa, ss, WILK2 * ss, aa);
                    wr[i - 2] = r1;
                    wi[i - 2] = i1;
                    wr[i - 1] = r2;
                    wi[i - 1] = i2;
                    if i < 2 {
                        break;
                    }
                    i -= 2;
                }
                if ks == ktop {
                    wr[ks] = h[(ks, ks)];
                    wi[ks] = 0.0;
                    wr[ks - 1] = wr[ks];
                    wi[ks - 1] = wi[ks];
                }
            } else {
                // Too few shifts from the window: eigenvalues of the trailing NS×NS block.
                if kbot + 1 - ks <= ns / 2 {
                    ks = kbot + 1 - ns;
                    let mut t = h.view((ks - 1, ks - 1), (ns, ns)).into_owned();
                    let mut none = Mat::zeros(0, ns);
                    let inf = if top_level && ns > nmin {
                        multishift_qr(&mut t, &mut none, false)
                    } else {
                        lahqr(&mut t, &mut none)
                    };
                    let first = match inf {
                        Ok(()) => 0,
                        Err(i) => i + 1,
                    };
                    for (k, s) in blocks_of(&t) {
                        let (l1, l2) = block_eigs(&t, k, s);
                        wr[ks - 1 + k] = l1.0;
                        wi[ks - 1 + k] = l1.1;
                        if s == 2 {
                            wr[ks + k] = l2.0;
                            wi[ks + k] = l2.1;
                        }
                    }
                    ks += first;
                    if ks >= kbot {
                        let ((r1, i1), (r2, i2)) = lanv2_eigs(
                            h[(kbot - 2, kbot - 2)],
                            h[(kbot - 2, kbot - 1)],
                            h[(kbot - 1, kbot - 2)],
                            h[(kbot - 1, kbot - 1)],
                        );
                        wr[kbot - 2] = r1;
                        wi[kbot - 2] = i1;
                        wr[kbot - 1] = r2;
                        wi[kbot - 1] = i2;
                        ks = kbot - 1;
                    }
                }
                // More shifts than needed: keep those of smallest magnitude (sorted to the
                // bottom).
                if kbot + 1 - ks > ns {
                    let mut sorted = false;
                    let mut k = kbot;
                    while k > ks && !sorted {
                        sorted = true;
                        for i in ks..k {
                            if wr[i - 1].abs() + wi[i - 1].abs() < wr[i].abs() + wi[i].abs() {
                                sorted = false;
                                wr.swap(i - 1, i);
                                wi.swap(i - 1, i);
                            }
                        }
                        k -= 1;
                    }
                }
                // Shuffle shifts into pairs of real shifts and pairs of complex conjugate
                // shifts, assuming complex conjugates are adjacent.
                let mut i = kbot;
                while i >= ks + 2 {
                    if wi[i - 1] != -wi[i - 2] {
                        let s = wr[i - 1];
                        wr[i - 1] = wr[i - 2];
                        wr[i - 2] = wr[i - 3];
                        wr[i - 3] = s;
                        let s = wi[i - 1];
                        wi[i - 1] = wi[i - 2];
                        wi[i - 2] = wi[i - 3];
                        wi[i - 3] = s;
                    }
                    i -= 2;
                }
            }
            // With two real shifts use the one closer to H(kbot, kbot) twice.
            if kbot + 1 - ks == 2 && wi[kbot - 1] == 0.0 {
                let hkk = h[(kbot - 1, kbot - 1)];
                if (wr[kbot - 1] - hkk).abs() < (wr[kbot - 2] - hkk).abs() {
                    wr[kbot - 2] = wr[kbot - 1];
                } else {
                    wr[kbot - 1] = wr[kbot - 2];
                }
            }
            ns = ns.min(kbot + 1 - ks);
            ns -= ns % 2;
            ks = kbot + 1 - ns;
            sweep(
                accum,
                ktop,
                kbot,
                &mut wr[ks - 1..kbot],
                &mut wi[ks - 1..kbot],
                h,
                z,
                &mut ws,
            );
        }
        if ld > 0 {
            ndfl = 1;
        } else {
            ndfl += 1;
        }
    }
    Err(kbot - 1)
}

/// Scratch space of the sweep, kept across sweeps.
#[derive(Default)]
struct Workspace {
    u: Mat,
    scratch: Scratch,
    aed: AedWork,
}

/// First column of `(H − s₁I)(H − s₂I)` scaled, for the leading 2×2 or 3×3 block of `H` at
/// 1-based `(k, k)` (LAPACK `DLAQR1`); `s₁, s₂` a complex conjugate pair or two reals.
fn shift_column(hd: &[f64], ld: usize, k: usize, nn: usize, s1: (f64, f64), s2: (f64, f64)) -> [f64; 3] {
    let h = |i: usize, j: usize| at!(hd, ld, k + i - 1, k + j - 1);
    let (sr1, si1) = s1;
    let (sr2, si2) = s2;
    if nn == 2 {
        let s = (h(1, 1) - sr2).abs() + si2.abs() + h(2, 1).abs();
        if s == 0.0 {
            return [0.0; 3];
        }
        let h21s = h(2, 1) / s;
        [
            h21s * h(1, 2) + (h(1, 1) - sr1) * ((h(1, 1) - sr2) / s) - si1 * (si2 / s),
            h21s * (h(1, 1) + h(2, 2) - sr1 - sr2),
            0.0,
        ]
    } else {
        let s = (h(1, 1) - sr2).abs() + si2.abs() + h(2, 1).abs() + h(3, 1).abs();
        if s == 0.0 {
            return [0.0; 3];
        }
        let h21s = h(2, 1) / s;
        let h31s = h(3, 1) / s;
        [
            (h(1, 1) - sr1) * ((h(1, 1) - sr2) / s) - si1 * (si2 / s) + h(1, 2) * h21s + h(1, 3) * h31s,
            h21s * (h(1, 1) + h(2, 2) - sr1 - sr2) + h(2, 3) * h31s,
            h31s * (h(1, 1) + h(3, 3) - sr1 - sr2) + h21s * h(3, 2),
        ]
    }
}

/// `DLAQR5`'s vigilant deflation check of the subdiagonal `H(k+1, k)` (1-based): the
/// traditional small-compared-to-nearby-diagonals criterion and the Ahues–Tisseur criterion
/// (LAWN 122, 1997) must both hold; then the entry is set to zero.
fn vigilant_deflation(hd: &mut [f64], ld: usize, k: usize, ktop: usize, kbot: usize, smlnum: f64, ulp: f64) {
    let sub = at!(hd, ld, k + 1, k);
    if sub == 0.0 {
        return;
    }
    let mut tst1 = at!(hd, ld, k, k).abs() + at!(hd, ld, k + 1, k + 1).abs();
    if tst1 == 0.0 {
        if k > ktop {
            tst1 += at!(hd, ld, k, k - 1).abs();
        }
        if k >= ktop + 2 {
            tst1 += at!(hd, ld, k, k - 2).abs();
        }
        if k >= ktop + 3 {
            tst1 += at!(hd, ld, k, k - 3).abs();
        }
        if k + 2 <= kbot {
            tst1 += at!(hd, ld, k + 2, k + 1).abs();
        }
        if k + 3 <= kbot {
            tst1 += at!(hd, ld, k + 3, k + 1).abs();
        }
        if k + 4 <= kbot {
            tst1 += at!(hd, ld, k + 4, k + 1).abs();
        }
    }
    if sub.abs() <= smlnum.max(ulp * tst1) {
        let up = at!(hd, ld, k, k + 1).abs();
        let h12 = sub.abs().max(up);
        let h21 = sub.abs().min(up);
        let d = (at!(hd, ld, k, k) - at!(hd, ld, k + 1, k + 1)).abs();
        let h11 = at!(hd, ld, k + 1, k + 1).abs().max(d);
        let h22 = at!(hd, ld, k + 1, k + 1).abs().min(d);
        let scl = h11 + h12;
        let tst2 = h22 * (h11 / scl);
        if tst2 == 0.0 || h21 * (h12 / scl) <= smlnum.max(ulp * tst2) {
            at!(hd, ld, k + 1, k) = 0.0;
        }
    }
}

/// One small-bulge multishift QR sweep over the active block `ktop..=kbot` (1-based) of `H`
/// with the shifts `sr + i·si` (LAPACK `DLAQR5`, `WANTT`; `accum` is `KACC22 = 1`: the
/// reflectors of each slab are accumulated into `U` and applied far from the diagonal, and to
/// `Z`, by matrix products).
#[allow(clippy::too_many_arguments)]
fn sweep(
    accum: bool,
    ktop: usize,
    kbot: usize,
    sr: &mut [f64],
    si: &mut [f64],
    h: &mut Mat,
    z: &mut Mat,
    ws: &mut Workspace,
) {
    let n = h.nrows();
    let ld = n;
    let nz = z.nrows();
    let wantz = nz > 0;
    let nshfts = sr.len();
    if nshfts < 2 || ktop >= kbot {
        return;
    }
    // Shuffle shifts into pairs of real shifts and pairs of complex conjugate shifts.
    let mut i = 1;
    while i + 2 <= nshfts {
        if si[i - 1] != -si[i] {
            let s = sr[i - 1];
            sr[i - 1] = sr[i];
            sr[i] = sr[i + 1];
            sr[i + 1] = s;
            let s = si[i - 1];
            si[i - 1] = si[i];
            si[i] = si[i + 1];
            si[i + 1] = s;
        }
        i += 2;
    }
    let ns = nshfts - nshfts % 2;
    let ulp = f64::EPSILON;
    let smlnum = f64::MIN_POSITIVE * (n as f64 / ulp);
    if ktop + 2 <= kbot {
        h[(ktop + 1, ktop - 1)] = 0.0;
    }
    let nbmps = ns / 2;
    let kdu = 4 * nbmps;
    if accum && ws.u.nrows() != kdu {
        ws.u = Mat::zeros(kdu, kdu);
    }
    // The bulges' reflectors: v[m − 1] = [τ, v₂, v₃].
    let mut v = vec![[0.0f64; 3]; nbmps + 1];
    let (ktop_i, kbot_i) = (ktop as isize, kbot as isize);
    let step = 2 * nbmps as isize;
    let mut incol = ktop_i - step + 1;
    while incol <= kbot_i - 2 {
        let jtop = if accum { ktop_i.max(incol) as usize } else { 1 };
        let ndcol = incol + kdu as isize;
        if accum {
            ws.u.fill(0.0);
            ws.u.fill_diagonal(1.0);
        }
        // Near-the-diagonal chase of the chain of bulges 2·nbmps columns to the right
        // (columns before ktop and after kbot are phantoms).
        for krcol in incol..=(incol + step - 1).min(kbot_i - 2) {
            let mtop = 1.max((ktop_i - krcol) / 2 + 1) as usize;
            let mbot = (nbmps as isize).min((kbot_i - krcol - 1) / 2) as usize;
            let m22 = mbot + 1;
            let bmp22 = mbot < nbmps && krcol + 2 * (m22 as isize - 1) == kbot_i - 2;
            let jbot = if accum { (ndcol.min(kbot_i)) as usize } else { n };
            if bmp22 {
                // A 2×2 reflector at the bottom.
                let k = (krcol + 2 * (m22 as isize - 1)) as usize;
                let hd = h.as_mut_slice();
                let mut x = [0.0f64; 2];
                if k + 1 == ktop {
                    let c = shift_column(
                        hd,
                        ld,
                        k + 1,
                        2,
                        (sr[2 * m22 - 2], si[2 * m22 - 2]),
                        (sr[2 * m22 - 1], si[2 * m22 - 1]),
                    );
                    x.copy_from_slice(&c[..2]);
                    let (_, tau) = larfg(&mut x);
                    v[m22 - 1] = [tau, x[1], 0.0];
                } else {
                    x[0] = at!(hd, ld, k + 1, k);
                    x[1] = at!(hd, ld, k + 2, k);
                    let (beta, tau) = larfg(&mut x);
                    v[m22 - 1] = [tau, x[1], 0.0];
                    at!(hd, ld, k + 1, k) = beta;
                    at!(hd, ld, k + 2, k) = 0.0;
                }
                let t1 = v[m22 - 1][0];
                let v2 = v[m22 - 1][1];
                let t2 = t1 * v2;
                apply2_cols(h, k, jtop - 1..kbot.min(k + 3), v2, t1, t2);
                apply2_rows(h, k, k..jbot, v2, t1, t2);
                if k >= ktop {
                    vigilant_deflation(h.as_mut_slice(), ld, k, ktop, kbot, smlnum, ulp);
                }
                if accum {
                    let kms = (k as isize - incol) as usize;
                    let j0 = 1.max(ktop_i - incol) as usize;
                    apply2_cols(&mut ws.u, kms, j0 - 1..kdu, v2, t1, t2);
                } else if wantz {
                    apply2_cols(z, k, 0..nz, v2, t1, t2);
                }
            }
            // The chain of 3×3 reflectors, bottom bulge first.
            for m in (mtop..=mbot).rev() {
                let k = (krcol + 2 * (m as isize - 1)) as usize;
                {
                    let hd = h.as_mut_slice();
                    if k + 1 == ktop {
                        let mut x = shift_column(
                            hd,
                            ld,
                            ktop,
                            3,
                            (sr[2 * m - 2], si[2 * m - 2]),
                            (sr[2 * m - 1], si[2 * m - 1]),
                        );
                        let (_, tau) = larfg(&mut x);
                        v[m - 1] = [tau, x[1], x[2]];
                    } else {
                        // The delayed transformation of the row below the bulge (its first
                        // two entries are zero).
                        let [t1, v2, v3] = v[m - 1];
                        let (t2, t3) = (t1 * v2, t1 * v3);
                        let refsum = v3 * at!(hd, ld, k + 3, k + 2);
                        at!(hd, ld, k + 3, k) = -refsum * t1;
                        at!(hd, ld, k + 3, k + 1) = -refsum * t2;
                        at!(hd, ld, k + 3, k + 2) -= refsum * t3;
                        // The reflector that moves the bulge one step.
                        let mut x = [at!(hd, ld, k + 1, k), at!(hd, ld, k + 2, k), at!(hd, ld, k + 3, k)];
                        let (beta, tau) = larfg(&mut x);
                        v[m - 1] = [tau, x[1], x[2]];
                        if at!(hd, ld, k + 3, k) != 0.0
                            || at!(hd, ld, k + 3, k + 1) != 0.0
                            || at!(hd, ld, k + 3, k + 2) == 0.0
                        {
                            // Typical case: not collapsed.
                            at!(hd, ld, k + 1, k) = beta;
                            at!(hd, ld, k + 2, k) = 0.0;
                            at!(hd, ld, k + 3, k) = 0.0;
                        } else {
                            // The bulge collapsed (vigilant deflation or underflow): try a
                            // fresh one from the shifts, unless its fill is not negligible.
                            let mut vt = shift_column(
                                hd,
                                ld,
                                k + 1,
                                3,
                                (sr[2 * m - 2], si[2 * m - 2]),
                                (sr[2 * m - 1], si[2 * m - 1]),
                            );
                            let (_, tau) = larfg(&mut vt);
                            let (t1, t2, t3) = (tau, tau * vt[1], tau * vt[2]);
                            let refsum = at!(hd, ld, k + 1, k) + vt[1] * at!(hd, ld, k + 2, k);
                            if (at!(hd, ld, k + 2, k) - refsum * t2).abs() + (refsum * t3).abs()
                                > ulp
                                    * (at!(hd, ld, k, k).abs()
                                        + at!(hd, ld, k + 1, k + 1).abs()
                                        + at!(hd, ld, k + 2, k + 2).abs())
                            {
                                at!(hd, ld, k + 1, k) = beta;
                                at!(hd, ld, k + 2, k) = 0.0;
                                at!(hd, ld, k + 3, k) = 0.0;
                            } else {
                                at!(hd, ld, k + 1, k) -= refsum * t1;
                                at!(hd, ld, k + 2, k) = 0.0;
                                at!(hd, ld, k + 3, k) = 0.0;
                                v[m - 1] = [tau, vt[1], vt[2]];
                            }
                        }
                    }
                }
                // From the right, and the first column of the update from the left (needed by
                // the deflation check; the rest of the left update is delayed).
                let [t1, v2, v3] = v[m - 1];
                let (t2, t3) = (t1 * v2, t1 * v3);
                apply3_cols(h, k, jtop - 1..kbot.min(k + 3), v2, v3, t1, t2, t3);
                apply3_rows(h, k, k..k + 1, v2, v3, t1, t2, t3);
                if k < ktop {
                    continue;
                }
                vigilant_deflation(h.as_mut_slice(), ld, k, ktop, kbot, smlnum, ulp);
            }
            // The delayed updates from the left.
            for m in (mtop..=mbot).rev() {
                let k = (krcol + 2 * (m as isize - 1)) as usize;
                let [t1, v2, v3] = v[m - 1];
                let j0 = ktop.max((krcol + 2 * m as isize) as usize);
                apply3_rows(h, k, j0 - 1..jbot, v2, v3, t1, t1 * v2, t1 * v3);
            }
            // Accumulate the reflectors in U, or apply them to Z now.
            if accum {
                for m in (mtop..=mbot).rev() {
                    let k = krcol + 2 * (m as isize - 1);
                    let kms = (k - incol) as usize;
                    let i2 = 1.max(ktop_i - incol).max(kms as isize - (krcol - incol) + 1) as usize;
                    let i4 = (kdu as isize).min(krcol + 2 * (mbot as isize - 1) - incol + 5) as usize;
                    let [t1, v2, v3] = v[m - 1];
                    apply3_cols(&mut ws.u, kms, i2 - 1..i4, v2, v3, t1, t1 * v2, t1 * v3);
                }
            } else if wantz {
                for m in (mtop..=mbot).rev() {
                    let k = (krcol + 2 * (m as isize - 1)) as usize;
                    let [t1, v2, v3] = v[m - 1];
                    apply3_cols(z, k, 0..nz, v2, v3, t1, t1 * v2, t1 * v3);
                }
            }
        }
        // The far-from-diagonal updates by U.
        if accum {
            let k1 = 1.max(ktop_i - incol) as usize;
            let nu = (kdu - 0.max(ndcol - kbot_i) as usize) + 1 - k1;
            let r0 = (incol + k1 as isize) as usize; // 1-based first row/column of the slab
            let c_first = ndcol.min(kbot_i) as usize + 1;
            let u = ws.u.view((k1 - 1, k1 - 1), (nu, nu));
            // Horizontal: H(r0.., c_first..n) ← Uᵀ·H.
            if c_first <= n {
                left_mul_t(h, r0 - 1, c_first - 1, n + 1 - c_first, u, &mut ws.scratch);
            }
            // Vertical: H(1..rows, r0..) ← H·U.
            let rows = (ktop_i.max(incol) - 1) as usize;
            right_mul(h, 0, rows, r0 - 1, u, &mut ws.scratch);
            if wantz {
                right_mul(z, 0, nz, r0 - 1, u, &mut ws.scratch);
            }
        }
        incol += step;
    }
}
