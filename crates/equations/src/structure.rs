//! Controllability and observability: orthogonal staircase decompositions and the modes they
//! leave out.
//!
//! # Method
//!
//! The controllability staircase form (Van Dooren, "The generalized eigenstructure problem in
//! linear system theory", IEEE TAC 26 (1981) 111–129; Varga, "Computation of irreducible
//! generalized state-space realizations", Kybernetika 26 (1990); as in SLICOT `TB01MD` and
//! MATLAB's `ctrbf`): orthogonal `Z` with
//!
//! ```text
//! Zᵀ A Z = [ A_c  A_12 ]     Zᵀ B = [ B_c ]
//!          [  0   A_u  ]            [  0  ]
//! ```
//!
//! built block by block with Householder QR with column pivoting; a block's rank is the number
//! of pivots above the tolerance. The default tolerance is `n·ε·max(‖A‖_F, ‖B‖_F)`; a caller can
//! pass its own. A structural pass (graph reachability on the sparsity pattern) first sets
//! aside the states that are exactly unreachable. The eigenvalues of `A_u` are the
//! uncontrollable modes. Observability of
//! `(A, C)` is controllability of `(Aᵀ, Cᵀ)`.

use crate::error::EquationError;
use crate::mode::{Mode, ModeReason, describe};
use crate::{Mat, validate};

/// An orthogonal controllability staircase `Ã = Zᵀ A Z`, `B̃ = Zᵀ B`.
#[derive(Clone, Debug)]
pub struct Staircase {
    /// `Zᵀ A Z`, block upper triangular with the controllable part leading.
    pub a: Mat,
    /// `Zᵀ B`, zero below the first `n_controllable` rows.
    pub b: Mat,
    /// The orthogonal transformation.
    pub z: Mat,
    /// Dimension of the controllable subspace (the first columns of `Z` span it).
    pub n_controllable: usize,
    /// Sizes of the staircase blocks.
    pub block_sizes: Vec<usize>,
    /// Rank tolerance used.
    pub tolerance: f64,
}

/// The controllable/uncontrollable split and the modes left out.
#[derive(Clone, Debug)]
pub struct Decomposition {
    /// The staircase.
    pub staircase: Staircase,
    /// Eigenvalues of the uncontrollable (or unobservable) part, with their states.
    pub modes: Vec<Mode>,
}

impl Staircase {
    /// The uncontrollable block `A_u`.
    pub fn uncontrollable_block(&self) -> Mat {
        let nc = self.n_controllable;
        let n = self.a.nrows();
        self.a.view((nc, nc), (n - nc, n - nc)).into_owned()
    }
}

/// Householder reflector acting on rows `off..off+v.len()`.
struct Reflector {
    off: usize,
    v: Vec<f64>,
    tau: f64,
}

impl Reflector {
    /// `M ← (I − τ v vᵀ)·M` on rows `off..off+len`, column by column (contiguous).
    fn left(&self, m: &mut Mat) {
        let nr = m.nrows();
        let len = self.v.len();
        for col in m.as_mut_slice().chunks_exact_mut(nr.max(1)) {
            let seg = &mut col[self.off..self.off + len];
            let s: f64 = self.tau * seg.iter().zip(&self.v).map(|(a, b)| a * b).sum::<f64>();
            if s != 0.0 {
                for (x, vi) in seg.iter_mut().zip(&self.v) {
                    *x -= s * vi;
                }
            }
        }
    }
    /// `M ← M·(I − τ v vᵀ)` on columns `off..off+len`: `w = M v`, then `M −= τ w vᵀ`.
    fn right(&self, m: &mut Mat) {
        let nr = m.nrows();
        let data = m.as_mut_slice();
        let mut w = vec![0.0; nr];
        for (i, vi) in self.v.iter().enumerate() {
            if *vi != 0.0 {
                let col = &data[(self.off + i) * nr..(self.off + i + 1) * nr];
                for (wr, c) in w.iter_mut().zip(col) {
                    *wr += c * vi;
                }
            }
        }
        for (i, vi) in self.v.iter().enumerate() {
            let f = self.tau * vi;
            if f != 0.0 {
                let col = &mut data[(self.off + i) * nr..(self.off + i + 1) * nr];
                for (c, wr) in col.iter_mut().zip(&w) {
                    *c -= wr * f;
                }
            }
        }
    }
}

/// Householder QR with column pivoting of `w`, stopping when the largest remaining column norm
/// is at most `tol`. Returns the reflectors (offsets relative to the rows of `w`).
fn pivoted_qr(mut w: Mat, tol: f64) -> Vec<Reflector> {
    let (nr, nc) = (w.nrows(), w.ncols());
    let mut refl = Vec::new();
    let mut cols: Vec<usize> = (0..nc).collect();
    for k in 0..nr.min(nc) {
        // Pivot: the remaining column with the largest norm below row k.
        let mut best = (0.0f64, k);
        for (p, &c) in cols.iter().enumerate().skip(k) {
            let mut s = 0.0;
            for i in k..nr {
                s += w[(i, c)] * w[(i, c)];
            }
            if s.sqrt() > best.0 {
                best = (s.sqrt(), p);
            }
        }
        if best.0 <= tol {
            break;
        }
        cols.swap(k, best.1);
        let c = cols[k];
        let alpha = w[(k, c)];
        let norm = best.0;
        let beta = if alpha >= 0.0 { -norm } else { norm };
        let tau = (beta - alpha) / beta;
        let scal = 1.0 / (alpha - beta);
        let mut v = vec![1.0; nr - k];
        for i in k + 1..nr {
            v[i - k] = w[(i, c)] * scal;
        }
        let r = Reflector { off: k, v, tau };
        r.left(&mut w);
        refl.push(r);
    }
    refl
}

/// Default rank tolerance `n·ε·max(‖A‖_F, ‖B‖_F)`.
pub fn default_tolerance(a: &Mat, b: &Mat) -> f64 {
    let n = a.nrows().max(1) as f64;
    n * f64::EPSILON * a.norm().max(b.norm()).max(f64::MIN_POSITIVE)
}

/// States structurally reachable from the inputs: BFS from the rows where `B` is nonzero,
/// along edges `j → i` wherever `A[i][j] ≠ 0`. The others are exactly unreachable.
pub(crate) fn structurally_reachable(a: &Mat, b: &Mat) -> Vec<bool> {
    let n = a.nrows();
    let mut reach = vec![false; n];
    let mut stack: Vec<usize> = (0..n).filter(|&i| (0..b.ncols()).any(|j| b[(i, j)] != 0.0)).collect();
    for &i in &stack {
        reach[i] = true;
    }
    while let Some(j) = stack.pop() {
        for i in 0..n {
            if !reach[i] && a[(i, j)] != 0.0 {
                reach[i] = true;
                stack.push(i);
            }
        }
    }
    reach
}

/// Computes the controllability staircase of `(A, B)`.
///
/// A structural pass runs first: states that no path in the sparsity graph of `(A, B)`
/// reaches are exactly uncontrollable and are permuted to the end before the numerical
/// staircase runs on the rest. So exact zeros stay exact (the half-car's tyre states keep
/// exactly zero gains) and the orthogonal transformations never mix decoupled states.
pub fn controllability_staircase(a: &Mat, b: &Mat, tol: Option<f64>) -> Result<Staircase, EquationError> {
    let n = validate::square("A", a)?;
    validate::shape("B", b, n, b.ncols(), || format!("n×m with n = {n} (the order of A)"))?;
    validate::finite("A", a)?;
    validate::finite("B", b)?;
    let reach = structurally_reachable(a, b);
    let perm: Vec<usize> = (0..n)
        .filter(|&i| reach[i])
        .chain((0..n).filter(|&i| !reach[i]))
        .collect();
    let nr = reach.iter().filter(|&&r| r).count();
    let tol_v = match tol {
        Some(t) if !(t >= 0.0) || !t.is_finite() => {
            return Err(EquationError::BadOption {
                option: "rank tolerance",
                value: t,
                allowed: "a finite number ≥ 0",
            });
        }
        Some(t) => t,
        None => default_tolerance(a, b),
    };
    let ar = Mat::from_fn(nr, nr, |i, j| a[(perm[i], perm[j])]);
    let br = Mat::from_fn(nr, b.ncols(), |i, j| b[(perm[i], j)]);
    let inner = numerical_staircase(&ar, &br, tol_v);
    // Z = Pᵀ·diag(Z_R, I).
    let mut z = Mat::zeros(n, n);
    for (k, &pk) in perm.iter().enumerate() {
        if k < nr {
            for c in 0..nr {
                z[(pk, c)] = inner.z[(k, c)];
            }
        } else {
            z[(pk, k)] = 1.0;
        }
    }
    let nc = inner.n_controllable;
    let mut at = z.transpose() * a * &z;
    let mut bt = z.transpose() * b;
    for j in 0..nc {
        for i in nc..n {
            at[(i, j)] = 0.0;
        }
    }
    for j in 0..b.ncols() {
        for i in nc..n {
            bt[(i, j)] = 0.0;
        }
    }
    Ok(Staircase {
        a: at,
        b: bt,
        z,
        n_controllable: nc,
        block_sizes: inner.block_sizes,
        tolerance: tol_v,
    })
}

/// The numerical staircase on a structurally reachable system.
fn numerical_staircase(a: &Mat, b: &Mat, tol: f64) -> Staircase {
    let n = a.nrows();
    let mut at = a.clone();
    let mut bt = b.clone();
    let mut z = Mat::identity(n, n);
    let mut offset = 0usize;
    let mut prev = 0usize;
    let mut first = true;
    let mut sizes = Vec::new();
    while offset < n {
        let w = if first {
            bt.view((offset, 0), (n - offset, bt.ncols())).into_owned()
        } else {
            at.view((offset, prev), (n - offset, offset - prev)).into_owned()
        };
        let refl = pivoted_qr(w, tol);
        let r = refl.len();
        for h in &refl {
            let h = Reflector {
                off: h.off + offset,
                v: h.v.clone(),
                tau: h.tau,
            };
            h.left(&mut at);
            h.right(&mut at);
            h.left(&mut bt);
            h.right(&mut z);
        }
        // Zero what the rank decision declared negligible.
        if first {
            for j in 0..bt.ncols() {
                for i in offset + r..n {
                    bt[(i, j)] = 0.0;
                }
            }
        } else {
            for j in prev..offset {
                for i in offset + r..n {
                    at[(i, j)] = 0.0;
                }
            }
        }
        if r == 0 {
            break;
        }
        sizes.push(r);
        prev = offset;
        offset += r;
        first = false;
    }
    Staircase {
        a: at,
        b: bt,
        z,
        n_controllable: offset,
        block_sizes: sizes,
        tolerance: tol,
    }
}

fn cluster_tol() -> f64 {
    1e-8
}

/// Controllability decomposition of `(A, B)` with the uncontrollable modes.
pub fn controllability(a: &Mat, b: &Mat, tol: Option<f64>) -> Result<Decomposition, EquationError> {
    let s = controllability_staircase(a, b, tol)?;
    let nc = s.n_controllable;
    let n = a.nrows();
    let basis = s.z.columns(nc, n - nc).into_owned();
    let modes = describe(
        &s.uncontrollable_block(),
        &basis,
        cluster_tol(),
        Some(ModeReason::Unreachable),
    );
    Ok(Decomposition { staircase: s, modes })
}

/// Observability decomposition of `(A, C)`: the staircase of `(Aᵀ, Cᵀ)`. In it, the first
/// `n_controllable` columns of `Z` span the observable directions and the rest the
/// unobservable subspace; the modes are the unobservable ones.
///
/// `C` may also be a positive semidefinite weight `Q` (n×n): `(A, Q)` and `(A, Q^{1/2})` have
/// the same unobservable subspace.
pub fn observability(a: &Mat, c: &Mat, tol: Option<f64>) -> Result<Decomposition, EquationError> {
    let n = validate::square("A", a)?;
    validate::shape("C", c, c.nrows(), n, || format!("p×n with n = {n} (the order of A)"))?;
    let s = controllability_staircase(&a.transpose(), &c.transpose(), tol)?;
    let no = s.n_controllable;
    let basis = s.z.columns(no, n - no).into_owned();
    // In the dual coordinates Zᵀ Aᵀ Z, the unobservable block's transpose is Zᵀ A Z restricted.
    let au = s.uncontrollable_block().transpose();
    let modes = describe(&au, &basis, cluster_tol(), Some(ModeReason::UnseenByCost));
    Ok(Decomposition { staircase: s, modes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncontrollable_mode_found() {
        // x1' = -x1 + u, x2' = 2 x2 (unreachable, unstable), x3' = x1 - 3 x3
        let a = Mat::from_row_slice(3, 3, &[-1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 1.0, 0.0, -3.0]);
        let b = Mat::from_row_slice(3, 1, &[1.0, 0.0, 0.0]);
        let d = controllability(&a, &b, None).unwrap();
        assert_eq!(d.staircase.n_controllable, 2);
        assert_eq!(d.modes.len(), 1);
        assert!((d.modes[0].re - 2.0).abs() < 1e-14);
        assert_eq!(d.modes[0].states[0].0, 1);
        // Structure: Zᵀ A Z has a zero lower-left block; Zᵀ B zero below.
        let s = &d.staircase;
        assert!(s.a[(2, 0)].abs() < 1e-15 && s.a[(2, 1)].abs() < 1e-15);
        let back = &s.z * &s.a * s.z.transpose();
        assert!((back - &a).norm() < 1e-14);
    }

    #[test]
    fn unobservable_modes_of_decoupled_block() {
        // Two decoupled oscillators; the weight sees only the first.
        let a = Mat::from_row_slice(
            4,
            4,
            &[
                0.0, 1.0, 0.0, 0.0, -4.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -9.0, 0.0,
            ],
        );
        let q = Mat::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 0.0, 0.0, 0.0]));
        let d = observability(&a, &q, None).unwrap();
        assert_eq!(d.staircase.n_controllable, 2);
        assert_eq!(d.modes.len(), 2);
        for m in &d.modes {
            assert!(m.re.abs() < 1e-14 && (m.im.abs() - 3.0).abs() < 1e-13);
            let idx: Vec<usize> = m.states.iter().map(|s| s.0).collect();
            assert!(idx.contains(&2) && idx.contains(&3) && idx.len() == 2);
        }
    }
}
