//! Real Schur form `A = Z T Zᵀ` and its reordering.
//!
//! `T` is upper quasi-triangular: 1×1 blocks hold real eigenvalues, 2×2 blocks hold complex
//! conjugate pairs in the standard form `[a b; c a]` with `b·c < 0`. `Z` is orthogonal.
//!
//! # Method
//!
//! 1. Householder reduction to upper Hessenberg form (Golub & Van Loan, *Matrix Computations*,
//!    4th ed., Algorithm 7.4.2).
//! 2. The implicit double-shift Francis QR iteration with the deflation criterion of Ahues and
//!    Tisseur and exceptional shifts every 10 iterations, following the structure of LAPACK's
//!    `DLAHQR` (Golub & Van Loan Algorithm 7.5.2; Ahues & Tisseur, LAPACK Working Note 122,
//!    1997).
//! 3. Each 2×2 block is brought to standard form by the rotation of LAPACK's `DLANV2`.
//! 4. Reordering swaps adjacent blocks with the direct swapping method of Bai & Demmel, "On
//!    swapping diagonal blocks in real Schur form", *Linear Algebra Appl.* 186 (1993) 73–95
//!    (as in LAPACK's `DLAEXC`/`DTREXC`): solve the small Sylvester equation
//!    `T11·X − X·T22 = T12`, orthogonalize `[−X; I]`, apply the orthogonal factor.
//!
//! All steps are backward stable: the computed `T`, `Z` satisfy `A + E = Z T Zᵀ` with
//! `‖E‖ ≈ n·ε·‖A‖`.

use crate::Mat;
use crate::error::EquationError;

/// A real Schur decomposition `A = Z·T·Zᵀ`.
#[derive(Clone, Debug)]
pub struct RealSchur {
    /// Upper quasi-triangular factor with standardized 2×2 blocks.
    pub t: Mat,
    /// Orthogonal factor.
    pub z: Mat,
}

/// One eigenvalue `re + i·im` (for a complex pair, the member with `im > 0` comes first).
pub type Eig = (f64, f64);

impl RealSchur {
    /// Computes the real Schur form of the square matrix `a`.
    ///
    /// Returns [`EquationError::NoConvergence`] if the QR iteration fails to converge within
    /// `30·n` iterations per eigenvalue (not observed in practice on finite input).
    pub fn new(a: &Mat) -> Result<Self, EquationError> {
        let n = a.nrows();
        assert_eq!(n, a.ncols(), "RealSchur::new needs a square matrix");
        let mut t = a.clone();
        let mut z = Mat::identity(n, n);
        hessenberg(&mut t, &mut z);
        francis_qr(&mut t, &mut z)?;
        Ok(Self { t, z })
    }

    /// The quasi-triangular factor `T` alone (no `Z`: the orthogonal transformations are not
    /// accumulated, about a third less work), for eigenvalues. The result has `z` with no rows.
    pub fn triangular_only(a: &Mat) -> Result<Self, EquationError> {
        let n = a.nrows();
        assert_eq!(n, a.ncols(), "RealSchur::triangular_only needs a square matrix");
        let mut t = a.clone();
        let mut z = Mat::zeros(0, n);
        hessenberg(&mut t, &mut z);
        francis_qr(&mut t, &mut z)?;
        Ok(Self { t, z })
    }

    /// Order of the matrix.
    pub fn n(&self) -> usize {
        self.t.nrows()
    }

    /// The diagonal blocks as `(start, size)`.
    pub fn blocks(&self) -> Vec<(usize, usize)> {
        blocks_of(&self.t)
    }

    /// Eigenvalues in the order they appear on the diagonal of `T`.
    pub fn eigenvalues(&self) -> Vec<Eig> {
        let mut out = Vec::with_capacity(self.n());
        for (k, s) in self.blocks() {
            let (l1, l2) = block_eigs(&self.t, k, s);
            out.push(l1);
            if s == 2 {
                out.push(l2);
            }
        }
        out
    }

    /// Reorders the form so that every block whose eigenvalue satisfies `select(re, im)` comes
    /// first (leading part of `T`, leading columns of `Z`). Returns the dimension of the
    /// selected invariant subspace.
    ///
    /// A complex pair is judged by one call with `im > 0`. If swapping makes a 2×2 block
    /// split into two real eigenvalues (only possible when the pair is numerically real), each
    /// is judged on its own.
    ///
    /// Method: DTRSEN's order of adjacent Bai–Demmel swaps, organized in windows as in
    /// Kressner, "Block algorithms for reordering standard and generalized Schur forms", ACM
    /// TOMS 32 (2006): the swaps of one window are applied to a copy of its diagonal block while
    /// their orthogonal factor is accumulated, and the rest of `T` and `Z` is updated once per
    /// window by matrix products instead of once per swap by rotations.
    pub fn reorder<F: Fn(f64, f64) -> bool>(&mut self, select: F) -> Result<usize, EquationError> {
        let n = self.n();
        if n <= REORDER_WINDOW {
            return reorder_unblocked(&mut self.t, &mut self.z, &select, 0, n);
        }
        let mut ks = 0usize;
        loop {
            // The next group: up to REORDER_GROUP selected blocks after ks; `hi` ends the last.
            let mut k = ks;
            let mut count = 0;
            let mut hi = ks;
            let mut leading = true;
            while k < n && count < REORDER_GROUP {
                let s = block_size_at(&self.t, k);
                let (l, _) = block_eigs(&self.t, k, s);
                if select(l.0, l.1) {
                    if leading {
                        ks = k + s; // already in place
                    } else {
                        count += 1;
                    }
                    hi = k + s;
                } else {
                    leading = false;
                }
                k += s;
            }
            if count == 0 {
                return Ok(ks);
            }
            // Carry the group up to ks, one window at a time from the bottom.
            loop {
                let mut lo = hi.saturating_sub(REORDER_WINDOW).max(ks);
                if lo > ks && self.t[(lo, lo - 1)] != 0.0 {
                    lo -= 1; // do not split a 2×2 block
                }
                let placed = self.reorder_window(&select, lo, hi)?;
                if lo == ks {
                    ks += placed;
                    break;
                }
                hi = lo + placed;
            }
        }
    }

    /// Reorders the diagonal block `lo..hi` on a copy, then applies its orthogonal factor to
    /// the rest of `T` and to `Z`; returns the size of the selected leading part of the window.
    fn reorder_window<F: Fn(f64, f64) -> bool>(
        &mut self,
        select: &F,
        lo: usize,
        hi: usize,
    ) -> Result<usize, EquationError> {
        let n = self.n();
        let w = hi - lo;
        let mut tw = self.t.view((lo, lo), (w, w)).into_owned();
        let mut qw = Mat::identity(w, w);
        let placed = reorder_unblocked(&mut tw, &mut qw, select, 0, w).map_err(|e| match e {
            EquationError::ReorderFailed { position, residual } => EquationError::ReorderFailed {
                position: position + lo,
                residual,
            },
            other => other,
        })?;
        self.t.view_mut((lo, lo), (w, w)).copy_from(&tw);
        if hi < n {
            let right = self.t.view((lo, hi), (w, n - hi)).into_owned();
            self.t
                .view_mut((lo, hi), (w, n - hi))
                .copy_from(&(qw.transpose() * right));
        }
        if lo > 0 {
            let above = self.t.view((0, lo), (lo, w)).into_owned();
            self.t.view_mut((0, lo), (lo, w)).copy_from(&(above * &qw));
        }
        let nz = self.z.nrows();
        let zc = self.z.view((0, lo), (nz, w)).into_owned();
        self.z.view_mut((0, lo), (nz, w)).copy_from(&(zc * &qw));
        Ok(placed)
    }
}

/// Orders of `T` up to which [`RealSchur::reorder`] swaps on the whole matrix, and the window
/// size above it.
const REORDER_WINDOW: usize = 48;
/// Selected blocks carried up together through the windows.
const REORDER_GROUP: usize = 12;

/// DTRSEN's reordering by adjacent swaps on the blocks `from..to` of `T` (the whole of `T`
/// and `Z` is updated): every selected block is moved up, in order, to follow the selected
/// ones before it. Returns the size of the selected leading part, counted from `from`.
fn reorder_unblocked<F: Fn(f64, f64) -> bool>(
    t: &mut Mat,
    z: &mut Mat,
    select: &F,
    from: usize,
    to: usize,
) -> Result<usize, EquationError> {
    let n = to;
    let mut ks = from;
    loop {
        // Advance over the leading run of selected blocks.
        while ks < n {
            let s = block_size_at(t, ks);
            let (l, _) = block_eigs(t, ks, s);
            if select(l.0, l.1) {
                ks += s;
            } else {
                break;
            }
        }
        // Find the next selected block after ks.
        let mut k = ks;
        let mut found = None;
        while k < n {
            let s = block_size_at(t, k);
            let (l, _) = block_eigs(t, k, s);
            if select(l.0, l.1) {
                found = Some((k, s));
                break;
            }
            k += s;
        }
        let Some((mut here, mut s)) = found else {
            return Ok(ks - from);
        };
        // Move it up to ks by adjacent swaps.
        while here > ks {
            let prev = if here >= ks + 2 && t[(here - 1, here - 2)] != 0.0 {
                2
            } else {
                1
            };
            let start = here - prev;
            swap_blocks(t, z, start, prev, s)?;
            here = start;
            s = block_size_at(t, here);
        }
    }
}

/// Size (1 or 2) of the diagonal block starting at `k`.
pub(crate) fn block_size_at(t: &Mat, k: usize) -> usize {
    if k + 1 < t.nrows() && t[(k + 1, k)] != 0.0 {
        2
    } else {
        1
    }
}

/// All diagonal blocks `(start, size)` of a quasi-triangular matrix.
pub(crate) fn blocks_of(t: &Mat) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut out = Vec::new();
    let mut k = 0;
    while k < n {
        let s = block_size_at(t, k);
        out.push((k, s));
        k += s;
    }
    out
}

/// Eigenvalues of the block at `k` of size `s` (the second is a copy for `s = 1`).
pub(crate) fn block_eigs(t: &Mat, k: usize, s: usize) -> (Eig, Eig) {
    if s == 1 {
        let l = (t[(k, k)], 0.0);
        (l, l)
    } else {
        let a = t[(k, k)];
        let b = t[(k, k + 1)];
        let c = t[(k + 1, k)];
        let d = t[(k + 1, k + 1)];
        // Standardized: a == d, b*c < 0.
        let re = 0.5 * (a + d);
        let im = (b.abs().sqrt()) * (c.abs().sqrt());
        ((re, im), (re, -im))
    }
}

/// Orders from which the Hessenberg reduction is blocked, and the panel width.
const HESSENBERG_BLOCKED_FROM: usize = 96;
const HESSENBERG_PANEL: usize = 32;

/// Householder reduction to upper Hessenberg form, `A ← Qᵀ A Q`, `Z ← Q` (`Z` the identity on
/// entry): unblocked for small orders, blocked above [`HESSENBERG_BLOCKED_FROM`].
///
/// The blocked form is LAPACK's `DGEHRD`/`DLAHR2` (Quintana-Ortí & van de Geijn, "Improving
/// the performance of reduction to Hessenberg form", ACM TOMS 32 (2006)): a panel of `nb`
/// reflectors is built with the compact WY form `Q = I − V·T·Vᵀ` and `Y = A·V·T`, and the rest
/// of the matrix is updated by matrix products, `A ← A − Y·Vᵀ` (right) and
/// `A ← A − V·Tᵀ·(Vᵀ·A)` (left); `Q` is accumulated backwards panel by panel the same way.
fn hessenberg(a: &mut Mat, z: &mut Mat) {
    let n = a.nrows();
    if n < HESSENBERG_BLOCKED_FROM {
        hessenberg_unblocked(a, z);
        return;
    }
    let mut panels: Vec<(usize, Mat, Mat)> = Vec::new();
    let mut k = 0usize;
    while k + 2 < n {
        let ib = HESSENBERG_PANEL.min(n - 2 - k);
        let m = n - k - 1; // rows k+1..n
        let mut v = Mat::zeros(m, ib);
        let mut t = Mat::zeros(ib, ib);
        let mut y = Mat::zeros(n, ib);
        for i in 0..ib {
            let col = k + i;
            if i > 0 {
                // Right transformation of the previous reflectors on rows k+1.. of this column:
                // a[:, col] −= Y[:, 0..i]·V[i−1, 0..i]ᵀ.
                for p in 0..i {
                    let f = v[(i - 1, p)];
                    if f != 0.0 {
                        for r in k + 1..n {
                            a[(r, col)] -= y[(r, p)] * f;
                        }
                    }
                }
                // Left: b ← (I − V T Vᵀ)ᵀ b on rows k+1.. (b = a[k+1.., col]).
                let mut w = vec![0.0; i];
                for p in 0..i {
                    let mut s = 0.0;
                    for r in p..m {
                        s += v[(r, p)] * a[(k + 1 + r, col)];
                    }
                    w[p] = s;
                }
                // w ← Tᵀ w (T upper triangular).
                for p in (0..i).rev() {
                    let mut s = 0.0;
                    for q in 0..=p {
                        s += t[(q, p)] * w[q];
                    }
                    w[p] = s;
                }
                for p in 0..i {
                    let wp = w[p];
                    if wp != 0.0 {
                        for r in p..m {
                            a[(k + 1 + r, col)] -= v[(r, p)] * wp;
                        }
                    }
                }
            }
            // The reflector for a[col+1.., col].
            let alpha = a[(col + 1, col)];
            let mut xnorm2 = 0.0;
            for r in col + 2..n {
                xnorm2 += a[(r, col)] * a[(r, col)];
            }
            let tau;
            v[(i, i)] = 1.0;
            if xnorm2 == 0.0 {
                tau = 0.0;
            } else {
                let norm = (alpha * alpha + xnorm2).sqrt();
                let beta = if alpha >= 0.0 { -norm } else { norm };
                tau = (beta - alpha) / beta;
                let scal = 1.0 / (alpha - beta);
                for r in col + 2..n {
                    v[(r - k - 1, i)] = a[(r, col)] * scal;
                    a[(r, col)] = 0.0;
                }
                a[(col + 1, col)] = beta;
            }
            // Y[k+1.., i] = τ·(A[k+1.., col+1..]·v − Y[k+1.., 0..i]·(V[:, 0..i]ᵀ·v)).
            {
                let data = a.as_slice();
                let ycol = &mut vec![0.0; m];
                for c in col + 1..n {
                    let vc = v[(c - k - 1, i)];
                    if vc != 0.0 {
                        let acol = &data[c * n + k + 1..(c + 1) * n];
                        for (yr, ar) in ycol.iter_mut().zip(acol) {
                            *yr += ar * vc;
                        }
                    }
                }
                let mut tv = vec![0.0; i];
                for p in 0..i {
                    let mut s = 0.0;
                    for r in i..m {
                        s += v[(r, p)] * v[(r, i)];
                    }
                    tv[p] = s;
                }
                for p in 0..i {
                    if tv[p] != 0.0 {
                        for r in 0..m {
                            ycol[r] -= y[(k + 1 + r, p)] * tv[p];
                        }
                    }
                }
                for r in 0..m {
                    y[(k + 1 + r, i)] = tau * ycol[r];
                }
                // T[0..i, i] = −τ·T[0..i, 0..i]·tv; T[i, i] = τ.
                for q in 0..i {
                    let mut s = 0.0;
                    for p in q..i {
                        s += t[(q, p)] * tv[p];
                    }
                    t[(q, i)] = -tau * s;
                }
                t[(i, i)] = tau;
            }
        }
        // Y[0..=k, :] = A[0..=k, k+1..]·V·T (those rows of the panel were not touched).
        if k + 1 > 0 {
            let top = a.view((0, k + 1), (k + 1, m)) * &v * &t;
            y.view_mut((0, 0), (k + 1, ib)).copy_from(&top);
        }
        // Rows 0..=k of the panel's columns k+1..k+ib−1: −Y_top·V[0..ib−1, :]ᵀ.
        if ib > 1 {
            let vt = v.view((0, 0), (ib - 1, ib)).transpose();
            let yt = y.view((0, 0), (k + 1, ib)).into_owned();
            a.view_mut((0, k + 1), (k + 1, ib - 1)).gemm(-1.0, &yt, &vt, 1.0);
        }
        // Trailing columns c ≥ k+ib: right update A[:, c] −= Y·V[c−k−1, :]ᵀ, then left update.
        let nt = n - k - ib;
        if nt > 0 {
            let vt = v.view((ib - 1, 0), (nt, ib)).transpose();
            a.view_mut((0, k + ib), (n, nt)).gemm(-1.0, &y, &vt, 1.0);
            let trail = a.view((k + 1, k + ib), (m, nt)).into_owned();
            let w = t.transpose() * (v.transpose() * &trail);
            a.view_mut((k + 1, k + ib), (m, nt)).gemm(-1.0, &v, &w, 1.0);
        }
        panels.push((k, v, t));
        k += ib;
    }
    // Z = P_0·P_1⋯ with P = I − V·T·Vᵀ on rows/columns k+1.., backwards on the identity
    // (not wanted when `z` has no rows).
    if z.nrows() == 0 {
        return;
    }
    for (k, v, t) in panels.iter().rev() {
        let m = n - k - 1;
        let zt = z.view((k + 1, k + 1), (m, m)).into_owned();
        let w = t * (v.transpose() * &zt);
        z.view_mut((k + 1, k + 1), (m, m)).gemm(-1.0, v, &w, 1.0);
    }
}

/// Householder reduction to upper Hessenberg form: `A ← Qᵀ A Q`, `Z ← Q` (`Z` must be the
/// identity on entry).
///
/// Per reflector the left update and the product `w = (QᵀA)·v` that the right update needs
/// are fused into one pass over the trailing columns (each column is updated and immediately
/// accumulated into `w` while it is in cache), followed by the rank-one right update: two
/// passes over the matrix instead of three. `Q = H₁·H₂⋯` is accumulated afterwards, backwards
/// (LAPACK `DORGHR`/`DORG2R` order), where each reflector only meets the trailing block that is
/// not yet the identity: `4n³/3` flops instead of `2n³`.
fn hessenberg_unblocked(a: &mut Mat, z: &mut Mat) {
    let n = a.nrows();
    if n < 3 {
        return;
    }
    // Reflectors: v (with v[0] = 1) stored contiguously, one slot of length n per step.
    let mut vs = vec![0.0; n * (n - 2)];
    let mut taus = vec![0.0; n - 2];
    let mut w = vec![0.0; n];
    for k in 0..n - 2 {
        let m = n - k - 1;
        let alpha = a[(k + 1, k)];
        let mut xnorm2 = 0.0;
        for i in k + 2..n {
            xnorm2 += a[(i, k)] * a[(i, k)];
        }
        if xnorm2 == 0.0 {
            continue;
        }
        let norm = (alpha * alpha + xnorm2).sqrt();
        let beta = if alpha >= 0.0 { -norm } else { norm };
        let tau = (beta - alpha) / beta;
        let scal = 1.0 / (alpha - beta);
        let v = &mut vs[k * n..k * n + m];
        v[0] = 1.0;
        for i in 1..m {
            v[i] = a[(k + 1 + i, k)] * scal;
        }
        taus[k] = tau;
        a[(k + 1, k)] = beta;
        for i in k + 2..n {
            a[(i, k)] = 0.0;
        }
        let v = &vs[k * n..k * n + m];
        let data = a.as_mut_slice();
        w.fill(0.0);
        // Left update of column j, then w += A[:, j]·v_j with the updated column.
        for j in k + 1..n {
            let col = &mut data[j * n..(j + 1) * n];
            let (top, bottom) = col.split_at_mut(k + 1);
            let mut s = 0.0;
            for (x, vi) in bottom.iter().zip(v) {
                s += x * vi;
            }
            s *= tau;
            for (x, vi) in bottom.iter_mut().zip(v) {
                *x -= s * vi;
            }
            let vj = v[j - k - 1];
            for (wr, x) in w[..k + 1].iter_mut().zip(top.iter()) {
                *wr += x * vj;
            }
            for (wr, x) in w[k + 1..].iter_mut().zip(bottom.iter()) {
                *wr += x * vj;
            }
        }
        // Right update A[:, k+1..] -= τ·w·vᵀ.
        for j in k + 1..n {
            let f = tau * v[j - k - 1];
            let col = &mut data[j * n..(j + 1) * n];
            for (x, wr) in col.iter_mut().zip(w.iter()) {
                *x -= f * wr;
            }
        }
    }
    // Z = H_0·H_1⋯H_{n−3}, accumulated backwards on the identity (not wanted when `z` has
    // no rows).
    if z.nrows() == 0 {
        return;
    }
    debug_assert!(z.nrows() == n && z.ncols() == n);
    let zd = z.as_mut_slice();
    for k in (0..n - 2).rev() {
        let tau = taus[k];
        if tau == 0.0 {
            continue;
        }
        let m = n - k - 1;
        let v = &vs[k * n..k * n + m];
        for j in k + 1..n {
            let col = &mut zd[j * n + k + 1..(j + 1) * n];
            let mut s = 0.0;
            for (x, vi) in col.iter().zip(v) {
                s += x * vi;
            }
            if s == 0.0 {
                continue;
            }
            s *= tau;
            for (x, vi) in col.iter_mut().zip(v) {
                *x -= s * vi;
            }
        }
    }
}

/// Applies the rotation `[x; y] ← [c s; −s c]·[x; y]` to rows `r1`, `r2` of columns `cols`.
fn rot_rows(t: &mut Mat, r1: usize, r2: usize, cols: std::ops::Range<usize>, c: f64, s: f64) {
    let n = t.nrows();
    let data = t.as_mut_slice();
    if cols.is_empty() {
        return;
    }
    for col in data[cols.start * n..cols.end * n].chunks_exact_mut(n) {
        let x = col[r1];
        let y = col[r2];
        col[r1] = c * x + s * y;
        col[r2] = c * y - s * x;
    }
}

/// Applies the rotation to columns `c1`, `c2` of rows `rows`: `[x y] ← [x y]·[c −s; s c]`.
fn rot_cols(t: &mut Mat, c1: usize, c2: usize, rows: std::ops::Range<usize>, c: f64, s: f64) {
    debug_assert!(c1 < c2);
    let n = t.nrows();
    let data = t.as_mut_slice();
    let (a, b) = data.split_at_mut(c2 * n);
    let x = &mut a[c1 * n + rows.start..c1 * n + rows.end];
    let y = &mut b[rows.start..rows.end];
    for (xv, yv) in x.iter_mut().zip(y.iter_mut()) {
        let (xo, yo) = (*xv, *yv);
        *xv = c * xo + s * yo;
        *yv = c * yo - s * xo;
    }
}

/// Standardization of a real 2×2 block (LAPACK `DLANV2`): returns the rotation `(cs, sn)` and
/// the new entries `(a, b, c, d)` with `[a b; c d]_old = [cs −sn; sn cs]·[a b; c d]_new·[cs sn; −sn cs]`.
/// Real eigenvalues give `c = 0`; a complex pair gives `a = d`, `b·c < 0`.
fn lanv2(mut a: f64, mut b: f64, mut c: f64, mut d: f64) -> (f64, f64, f64, f64, f64, f64) {
    let eps = f64::EPSILON;
    let (mut cs, mut sn);
    if c == 0.0 {
        cs = 1.0;
        sn = 0.0;
    } else if b == 0.0 {
        cs = 0.0;
        sn = 1.0;
        std::mem::swap(&mut a, &mut d);
        b = -c;
        c = 0.0;
    } else if (a - d) == 0.0 && b.signum() != c.signum() {
        cs = 1.0;
        sn = 0.0;
    } else {
        let temp = a - d;
        let mut p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let bcmis = b.abs().min(c.abs()) * b.signum() * c.signum();
        let scale = p.abs().max(bcmax);
        let mut z = p / scale * p + bcmax / scale * bcmis;
        if z >= 4.0 * eps {
            // Real eigenvalues.
            z = p + (scale.sqrt() * z.sqrt()).copysign(p);
            a = d + z;
            d -= bcmax / z * bcmis;
            let tau = c.hypot(z);
            cs = z / tau;
            sn = c / tau;
            b -= c;
            c = 0.0;
        } else {
            // Complex or nearly equal real eigenvalues: make the diagonal equal.
            let sigma = b + c;
            let tau = sigma.hypot(temp);
            cs = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
            sn = -(p / (tau * cs)) * if sigma >= 0.0 { 1.0 } else { -1.0 };
            let aa = a * cs + b * sn;
            let bb = -a * sn + b * cs;
            let cc = c * cs + d * sn;
            let dd = -c * sn + d * cs;
            a = aa * cs + cc * sn;
            b = bb * cs + dd * sn;
            c = -aa * sn + cc * cs;
            d = -bb * sn + dd * cs;
            let temp = 0.5 * (a + d);
            a = temp;
            d = temp;
            if c != 0.0 {
                if b != 0.0 {
                    if b.signum() == c.signum() {
                        // Real eigenvalues after all: reduce to upper triangular.
                        let sab = b.abs().sqrt();
                        let sac = c.abs().sqrt();
                        p = (sab * sac).copysign(c);
                        let tau = 1.0 / (b + c).abs().sqrt();
                        a = temp + p;
                        d = temp - p;
                        b -= c;
                        c = 0.0;
                        let cs1 = sab * tau;
                        let sn1 = sac * tau;
                        let t2 = cs * cs1 - sn * sn1;
                        sn = cs * sn1 + sn * cs1;
                        cs = t2;
                    }
                } else {
                    b = -c;
                    c = 0.0;
                    let t2 = cs;
                    cs = -sn;
                    sn = t2;
                }
            }
        }
    }
    (cs, sn, a, b, c, d)
}

/// Standardizes the 2×2 block at rows/cols `k, k+1` of `T` and updates `Z`.
fn standardize_block(t: &mut Mat, z: &mut Mat, k: usize) {
    let n = t.nrows();
    let (cs, sn, a, b, c, d) = lanv2(t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)]);
    t[(k, k)] = a;
    t[(k, k + 1)] = b;
    t[(k + 1, k)] = c;
    t[(k + 1, k + 1)] = d;
    if k + 2 < n {
        rot_rows(t, k, k + 1, k + 2..n, cs, sn);
    }
    rot_cols(t, k, k + 1, 0..k, cs, sn);
    let nz = z.nrows();
    rot_cols(z, k, k + 1, 0..nz, cs, sn);
}

/// Householder vector for a 2- or 3-vector (LAPACK `DLARFG`): returns `(beta, tau)` and
/// overwrites `x[1..]` with `v[1..]` (`v[0] = 1`), so that `(I − τ v vᵀ) x = [beta, 0, ..]`.
fn larfg(x: &mut [f64]) -> (f64, f64) {
    let alpha = x[0];
    let mut xn2 = 0.0;
    for &xi in &x[1..] {
        xn2 += xi * xi;
    }
    if xn2 == 0.0 {
        return (alpha, 0.0);
    }
    let norm = (alpha * alpha + xn2).sqrt();
    let beta = if alpha >= 0.0 { -norm } else { norm };
    let tau = (beta - alpha) / beta;
    let scal = 1.0 / (alpha - beta);
    for xi in &mut x[1..] {
        *xi *= scal;
    }
    (beta, tau)
}

/// Francis double-shift QR on an upper Hessenberg `H`, accumulating into `Z`; on return `H`
/// is in real Schur form with standardized 2×2 blocks.
fn francis_qr(h: &mut Mat, z: &mut Mat) -> Result<(), EquationError> {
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
            if kdefl % 20 == 0 {
                let s = h[(i, i - 1)].abs() + h[(i - 1, i - 2)].abs();
                h11 = 0.75 * s + h[(i, i)];
                h12 = -0.4375 * s;
                h21 = s;
                h22 = h11;
            } else if kdefl % 10 == 0 {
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
            return Err(EquationError::NoConvergence {
                routine: "real Schur (Francis QR)",
                iterations: itmax,
            });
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

/// Columns `k, k+1` of rows `rows`: `M ← M·(I − τ v vᵀ)` with `v = [1, v2]`.
fn apply2_cols(mt: &mut Mat, k: usize, rows: std::ops::Range<usize>, v2: f64, t1: f64, t2: f64) {
    let nr = mt.nrows();
    let data = mt.as_mut_slice();
    let (c0, rest) = data[k * nr..].split_at_mut(nr);
    let c1 = &mut rest[..nr];
    for (a, b) in c0[rows.clone()].iter_mut().zip(c1[rows].iter_mut()) {
        let sum = *a + v2 * *b;
        *a -= sum * t1;
        *b -= sum * t2;
    }
}

/// Columns `k, k+1, k+2` of rows `rows`: `M ← M·(I − τ v vᵀ)` with `v = [1, v2, v3]`.
#[allow(clippy::too_many_arguments)]
fn apply3_cols(mt: &mut Mat, k: usize, rows: std::ops::Range<usize>, v2: f64, v3: f64, t1: f64, t2: f64, t3: f64) {
    let nr = mt.nrows();
    let data = mt.as_mut_slice();
    let (c0, rest) = data[k * nr..].split_at_mut(nr);
    let (c1, rest) = rest.split_at_mut(nr);
    let c2 = &mut rest[..nr];
    let (c0, c1, c2) = (&mut c0[rows.clone()], &mut c1[rows.clone()], &mut c2[rows]);
    for ((a, b), c) in c0.iter_mut().zip(c1.iter_mut()).zip(c2.iter_mut()) {
        let sum = *a + v2 * *b + v3 * *c;
        *a -= sum * t1;
        *b -= sum * t2;
        *c -= sum * t3;
    }
}

/// Swaps the adjacent diagonal blocks of sizes `p` (at `k`) and `q` (at `k + p`) of the Schur
/// form `T`, updating `Z` (Bai & Demmel 1993, direct swapping).
pub(crate) fn swap_blocks(t: &mut Mat, z: &mut Mat, k: usize, p: usize, q: usize) -> Result<(), EquationError> {
    let n = t.nrows();
    let nz = z.nrows();
    if p == 1 && q == 1 {
        let t11 = t[(k, k)];
        let t22 = t[(k + 1, k + 1)];
        let t12 = t[(k, k + 1)];
        // Rotation that maps [t12; t22 - t11] to [r; 0].
        let f = t12;
        let g = t22 - t11;
        let r = f.hypot(g);
        if r == 0.0 {
            return Ok(());
        }
        let (cs, sn) = (f / r, g / r);
        if k + 2 < n {
            rot_rows(t, k, k + 1, k + 2..n, cs, sn);
        }
        rot_cols(t, k, k + 1, 0..k, cs, sn);
        t[(k, k)] = t22;
        t[(k + 1, k + 1)] = t11;
        rot_cols(z, k, k + 1, 0..nz, cs, sn);
        return Ok(());
    }
    let nb = p + q;
    // Solve T11 X − X T22 = T12 (p×q) as a small Kronecker system, with scaling.
    let mut kron = [[0.0f64; 4]; 4];
    let mut rhs = [0.0f64; 4];
    // unknown index: X[i][j] -> i + p*j
    for j in 0..q {
        for i in 0..p {
            let row = i + p * j;
            rhs[row] = t[(k + i, k + p + j)];
            for i2 in 0..p {
                kron[row][i2 + p * j] += t[(k + i, k + i2)];
            }
            for j2 in 0..q {
                kron[row][i + p * j2] -= t[(k + p + j2, k + p + j)];
            }
        }
    }
    let mut x = [0.0f64; 4];
    let nk = p * q;
    let scale = small_solve(&mut kron, &mut rhs, nk, &mut x);
    // M = [-X; scale·I] (nb × q); QR via Householder to get the orthogonal factor Qm (nb×nb).
    let mut mm = [[0.0f64; 2]; 4];
    for i in 0..p {
        for j in 0..q {
            mm[i][j] = -x[i + p * j];
        }
    }
    for j in 0..q {
        mm[p + j][j] = scale;
    }
    let mut qm = [[0.0f64; 4]; 4];
    for i in 0..nb {
        qm[i][i] = 1.0;
    }
    for j in 0..q {
        let mut col: Vec<f64> = (j..nb).map(|i| mm[i][j]).collect();
        let (beta, tau) = larfg(&mut col);
        if tau == 0.0 {
            continue;
        }
        let mut vv = [0.0f64; 4];
        vv[j] = 1.0;
        vv[j + 1..nb].copy_from_slice(&col[1..nb - j]);
        mm[j][j] = beta;
        for i in j + 1..nb {
            mm[i][j] = 0.0;
        }
        for jj in j + 1..q {
            let mut s = 0.0;
            for i in j..nb {
                s += vv[i] * mm[i][jj];
            }
            for i in j..nb {
                mm[i][jj] -= tau * s * vv[i];
            }
        }
        // qm ← qm·(I − τ v vᵀ)
        for r in 0..nb {
            let mut s = 0.0;
            for i in j..nb {
                s += qm[r][i] * vv[i];
            }
            for i in j..nb {
                qm[r][i] -= tau * s * vv[i];
            }
        }
    }
    // Apply: T[k..k+nb, :] ← Qmᵀ T[k..k+nb, :] for columns k..n; T[:, k..k+nb] ← T Qm for rows 0..k+nb.
    let mut buf = [0.0f64; 4];
    {
        let data = t.as_mut_slice();
        for col in data[k * n..].chunks_exact_mut(n) {
            let seg = &mut col[k..k + nb];
            for i in 0..nb {
                let mut s = 0.0;
                for r in 0..nb {
                    s += qm[r][i] * seg[r];
                }
                buf[i] = s;
            }
            seg.copy_from_slice(&buf[..nb]);
        }
    }
    right_apply_small(t, k, nb, &qm, k + nb);
    right_apply_small(z, k, nb, &qm, nz);
    // The new lower-left block (rows k+q.., cols k..k+q) must be negligible.
    let mut lower = 0.0f64;
    let mut tnorm = 0.0f64;
    for j in k..k + nb {
        for i in k..k + nb {
            tnorm = tnorm.max(t[(i, j)].abs());
        }
    }
    for j in k..k + q {
        for i in k + q..k + nb {
            lower = lower.max(t[(i, j)].abs());
            t[(i, j)] = 0.0;
        }
    }
    if lower > 1e3 * f64::EPSILON * tnorm.max(f64::MIN_POSITIVE) * 10.0 {
        return Err(EquationError::ReorderFailed {
            position: k,
            residual: lower / tnorm,
        });
    }
    // Clear entries below the subdiagonal inside the new blocks and restandardize.
    if q == 2 {
        standardize_block(t, z, k);
    } else {
        // 1×1 at k: nothing below
    }
    if p == 2 {
        // The old T11 now sits at k+q.
        standardize_block(t, z, k + q);
    }
    Ok(())
}

/// `M[0..rows, k..k+nb] ← M[0..rows, k..k+nb]·Qm` for a small orthogonal `Qm` (nb ≤ 4),
/// on contiguous column segments.
fn right_apply_small(mt: &mut Mat, k: usize, nb: usize, qm: &[[f64; 4]; 4], rows: usize) {
    let n = mt.nrows();
    let data = mt.as_mut_slice();
    let block = &mut data[k * n..(k + nb) * n];
    let mut old = [[0.0f64; 4]; 1];
    for r in 0..rows {
        for i in 0..nb {
            old[0][i] = block[i * n + r];
        }
        for j in 0..nb {
            let mut s = 0.0;
            for i in 0..nb {
                s += old[0][i] * qm[i][j];
            }
            block[j * n + r] = s;
        }
    }
}

/// Solves the `n`×`n` system (n ≤ 4) by Gaussian elimination with complete pivoting; tiny
/// pivots are perturbed to `ε·max|K|` (as LAPACK's `DLASY2` does);
/// overflow is not guarded (inputs are blocks of a Schur form, of moderate size).
/// Returns the scale factor `s` with `K x = s·rhs` (always 1 here).
pub(crate) fn small_solve(k: &mut [[f64; 4]; 4], rhs: &mut [f64; 4], n: usize, x: &mut [f64; 4]) -> f64 {
    let mut colperm = [0usize, 1, 2, 3];
    let mut kmax = 0.0f64;
    for r in 0..n {
        for c in 0..n {
            kmax = kmax.max(k[r][c].abs());
        }
    }
    let smin = (f64::EPSILON * kmax).max(f64::MIN_POSITIVE * 1e3);
    for c0 in 0..n {
        // complete pivot
        let (mut pr, mut pc, mut pv) = (c0, c0, 0.0f64);
        for r in c0..n {
            for c in c0..n {
                if k[r][c].abs() > pv {
                    pv = k[r][c].abs();
                    pr = r;
                    pc = c;
                }
            }
        }
        k.swap(c0, pr);
        rhs.swap(c0, pr);
        if pc != c0 {
            for row in k.iter_mut() {
                row.swap(c0, pc);
            }
            colperm.swap(c0, pc);
        }
        if k[c0][c0].abs() < smin {
            k[c0][c0] = smin;
        }
        for r in c0 + 1..n {
            let f = k[r][c0] / k[c0][c0];
            if f != 0.0 {
                for c in c0..n {
                    k[r][c] -= f * k[c0][c];
                }
                rhs[r] -= f * rhs[c0];
            }
        }
    }
    let scale = 1.0;
    let mut y = [0.0f64; 4];
    for r in (0..n).rev() {
        let mut s = rhs[r];
        for c in r + 1..n {
            s -= k[r][c] * y[c];
        }
        y[r] = s / k[r][r];
    }
    for r in 0..n {
        x[colperm[r]] = y[r];
    }
    scale
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random(n: usize, seed: u64) -> Mat {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        Mat::from_fn(n, n, |_, _| rng.random::<f64>() * 2.0 - 1.0)
    }

    fn check_schur(a: &Mat, s: &RealSchur) {
        let n = a.nrows();
        let recon = &s.z * &s.t * s.z.transpose();
        let err = (&recon - a).norm() / a.norm().max(1.0);
        let tol = 64.0 * f64::EPSILON * (n as f64);
        assert!(err < tol, "reconstruction {err:e} > {tol:e} at n = {n}");
        let orth = (s.z.transpose() * &s.z - Mat::identity(n, n)).norm();
        assert!(orth < tol, "orthogonality {orth:e}");
        for j in 0..n {
            for i in j + 2..n {
                assert_eq!(s.t[(i, j)], 0.0);
            }
        }
        for (k, sz) in s.blocks() {
            if sz == 2 {
                assert_eq!(s.t[(k, k)], s.t[(k + 1, k + 1)]);
                assert!(s.t[(k, k + 1)] * s.t[(k + 1, k)] < 0.0);
                if k + 2 < n {
                    assert_eq!(s.t[(k + 2, k + 1)], 0.0);
                }
            }
        }
    }

    #[test]
    fn schur_random_sizes() {
        // 97, 150 and 230 exercise the blocked Hessenberg reduction and the windowed reordering.
        for (idx, &n) in [1usize, 2, 3, 4, 7, 14, 31, 64, 97, 150, 230].iter().enumerate() {
            let a = random(n, 100 + idx as u64);
            let s = RealSchur::new(&a).unwrap();
            check_schur(&a, &s);
        }
    }

    #[test]
    fn triangular_only_gives_the_same_t() {
        for (n, seed) in [(5usize, 9u64), (40, 10), (130, 11)] {
            let a = random(n, seed);
            let full = RealSchur::new(&a).unwrap();
            let t_only = RealSchur::triangular_only(&a).unwrap();
            assert_eq!(t_only.z.nrows(), 0);
            // The same operations on T: identical bits.
            assert_eq!(full.t, t_only.t, "n = {n}");
        }
    }

    #[test]
    fn blocked_and_unblocked_hessenberg_agree() {
        for (n, seed) in [(96usize, 1u64), (121, 2), (200, 3)] {
            let a = random(n, seed);
            let (mut h1, mut z1) = (a.clone(), Mat::identity(n, n));
            let (mut h2, mut z2) = (a.clone(), Mat::identity(n, n));
            hessenberg(&mut h1, &mut z1);
            hessenberg_unblocked(&mut h2, &mut z2);
            // Same reflectors in the same order: the same H and Q up to rounding.
            let tol = 1e3 * f64::EPSILON * (n as f64);
            assert!(
                (&h1 - &h2).norm() < tol * a.norm(),
                "H differs at n = {n}: {:e}",
                (&h1 - &h2).norm()
            );
            assert!((&z1 - &z2).norm() < tol, "Q differs at n = {n}");
            for j in 0..n {
                for i in j + 2..n {
                    assert_eq!(h1[(i, j)], 0.0);
                }
            }
            let recon = &z1 * &h1 * z1.transpose();
            assert!((&recon - &a).norm() < tol * a.norm());
        }
    }

    #[test]
    fn schur_eigenvalues_closed_form() {
        // Companion matrix of (x-1)(x-2)(x^2+1) = x^4 - 3x^3 + 3x^2 - 3x + 2
        let a = Mat::from_row_slice(
            4,
            4,
            &[
                3.0, -3.0, 3.0, -2.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
            ],
        );
        let s = RealSchur::new(&a).unwrap();
        let mut e = s.eigenvalues();
        e.sort_by(|x, y| x.partial_cmp(y).unwrap());
        let want = [(0.0, -1.0), (0.0, 1.0), (1.0, 0.0), (2.0, 0.0)];
        for (g, w) in e.iter().zip(want) {
            assert!((g.0 - w.0).abs() < 1e-12 && (g.1 - w.1).abs() < 1e-12, "{g:?} vs {w:?}");
        }
    }

    #[test]
    fn reorder_moves_selected_first() {
        // 120 and 260 go through the windowed reordering.
        for (idx, &n) in [2usize, 5, 8, 20, 41, 120, 260].iter().enumerate() {
            let a = random(n, 7 + idx as u64);
            let mut s = RealSchur::new(&a).unwrap();
            let before = s.eigenvalues();
            let want = before.iter().filter(|e| e.0 < 0.0).count();
            let k = s.reorder(|re, _| re < 0.0).unwrap();
            assert_eq!(k, want);
            check_schur(&a, &s);
            let after = s.eigenvalues();
            for (i, e) in after.iter().enumerate() {
                assert_eq!(e.0 < 0.0, i < k, "eigenvalue {e:?} at {i}, k = {k}");
            }
            // Same spectrum (sorted), to rounding.
            let mut b = before.clone();
            let mut c = after.clone();
            b.sort_by(|x, y| x.partial_cmp(y).unwrap());
            c.sort_by(|x, y| x.partial_cmp(y).unwrap());
            for (x, y) in b.iter().zip(&c) {
                assert!((x.0 - y.0).abs() + (x.1 - y.1).abs() < 1e-10 * (1.0 + x.0.abs() + x.1.abs()));
            }
        }
    }
}
