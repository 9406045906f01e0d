//! Diagonal balancing `A' = D⁻¹·A·D` with `D` a diagonal of powers of two (exact in binary).
//!
//! Method: Parlett & Reinsch, "Balancing a matrix for calculation of eigenvalues and
//! eigenvectors", Numer. Math. 13 (1969), with the 2-norm criterion of LAPACK 3.5+ `DGEBAL`
//! (James, Langou & Lowery, "On matrix balancing and eigenvector computation", 2014): row and
//! column `i` (off the diagonal) are scaled by a power of two until their norms are within a
//! factor of two, sweeping until no scaling reduces `‖row‖ + ‖col‖` by 5 %. The Lyapunov
//! solvers use it so that a closed loop mixing units (metres and newtons, gains of 1e5) is
//! solved as accurately as a well-scaled one.

use crate::Mat;

/// Returns `(D⁻¹·A·D, d)` with `D = diag(d)`.
pub fn balance(a: &Mat) -> (Mat, Vec<f64>) {
    let n = a.nrows();
    let mut b = a.clone();
    let mut d = vec![1.0f64; n];
    for _sweep in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let mut c = 0.0f64;
            let mut r = 0.0f64;
            for j in 0..n {
                if j != i {
                    c += b[(j, i)] * b[(j, i)];
                    r += b[(i, j)] * b[(i, j)];
                }
            }
            let (mut c, mut r) = (c.sqrt(), r.sqrt());
            if c == 0.0 || r == 0.0 || !c.is_finite() || !r.is_finite() {
                continue;
            }
            let s = c + r;
            let mut f = 1.0f64;
            while c < r / 2.0 && f < 1e150 {
                c *= 2.0;
                r /= 2.0;
                f *= 2.0;
            }
            while c >= r * 2.0 && f > 1e-150 {
                c /= 2.0;
                r *= 2.0;
                f /= 2.0;
            }
            if c + r < 0.95 * s {
                changed = true;
                d[i] *= f;
                for j in 0..n {
                    b[(i, j)] /= f;
                    b[(j, i)] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    (b, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balancing_is_an_exact_similarity_that_evens_out_rows_and_columns() {
        let a = Mat::from_row_slice(3, 3, &[1.0, 1e6, 0.0, 1e-6, 2.0, 3e5, 0.0, 1e-5, -1.0]);
        let (b, d) = balance(&a);
        for i in 0..3 {
            for j in 0..3 {
                // Powers of two: exact.
                assert_eq!(b[(i, j)], a[(i, j)] * d[j] / d[i]);
            }
        }
        assert!(b.norm() < 1e-3 * a.norm(), "{}", b.norm());
        for v in d {
            assert_eq!(v.log2().fract(), 0.0);
        }
    }
}
