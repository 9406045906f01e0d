//! The matrix exponential and Van Loan's block-exponential integrals.
//!
//! # Method
//!
//! Scaling and squaring with diagonal Padé approximants of degree 3, 5, 7, 9 or 13, the degree
//! and the scaling `s` chosen from `‖A‖₁` with the thresholds `θ_m` of N. J. Higham, "The scaling
//! and squaring method for the matrix exponential revisited", *SIAM J. Matrix Anal. Appl.* 26
//! (2005) 1179–1193 (Algorithm 2.3). Backward error at most the unit roundoff in exact
//! arithmetic for the chosen degree.
//!
//! Van Loan, "Computing integrals involving the matrix exponential", *IEEE TAC* 23 (1978)
//! 395–404: the exponential of one block-triangular matrix yields the zero-order-hold input
//! matrix `Γ = ∫₀ʰ e^{Aτ} dτ·B` and the sampled noise covariance
//! `W_d = ∫₀ʰ e^{Aτ} W e^{Aᵀτ} dτ`.

use crate::error::EquationError;
use crate::{Mat, validate};

const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const B7: [f64; 8] = [17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0];
const B9: [f64; 10] = [
    17643225600.0,
    8821612800.0,
    2075673600.0,
    302702400.0,
    30270240.0,
    2162160.0,
    110880.0,
    3960.0,
    90.0,
    1.0,
];
const B13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];
const THETA: [(usize, f64); 4] = [
    (3, 1.495585217958292e-2),
    (5, 2.539398330063230e-1),
    (7, 9.504178996162932e-1),
    (9, 2.097847961257068e0),
];
const THETA13: f64 = 5.371920351148152;

fn norm1(a: &Mat) -> f64 {
    (0..a.ncols())
        .map(|j| a.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

fn pade_solve(u: Mat, v: Mat) -> Result<Mat, EquationError> {
    // r = (V − U)⁻¹ (V + U)
    let p = &v + &u;
    let q = v - u;
    let lu = q.lu();
    lu.solve(&p).ok_or(EquationError::Singular {
        equation: "Padé denominator (matrix exponential)",
        detail: "V − U is singular; the input is too large or not finite".into(),
    })
}

/// `e^A` for a square matrix `A` (Higham 2005, Algorithm 2.3; see the module docs).
pub fn expm(a: &Mat) -> Result<Mat, EquationError> {
    let n = validate::square("A", a)?;
    validate::finite("A", a)?;
    let id = Mat::identity(n, n);
    let nrm = norm1(a);
    let a2 = a * a;
    for &(m, theta) in &THETA {
        if nrm <= theta {
            let b: &[f64] = match m {
                3 => &B3,
                5 => &B5,
                7 => &B7,
                _ => &B9,
            };
            // U = A Σ b_{2k+1} A^{2k}, V = Σ b_{2k} A^{2k}
            let mut pow = id.clone();
            let mut u = Mat::zeros(n, n);
            let mut v = Mat::zeros(n, n);
            for k in 0..=m / 2 {
                if k > 0 {
                    pow = &pow * &a2;
                }
                u += &pow * b[2 * k + 1];
                v += &pow * b[2 * k];
            }
            let u = a * u;
            return pade_solve(u, v);
        }
    }
    let s = if nrm > THETA13 {
        (nrm / THETA13).log2().ceil().max(0.0) as i32
    } else {
        0
    };
    let scale = 2f64.powi(-s);
    let a1 = a * scale;
    let a2 = &a2 * (scale * scale);
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let b = &B13;
    let u_inner = &a6 * b[13] + &a4 * b[11] + &a2 * b[9];
    let u = &a1 * (&a6 * u_inner + &a6 * b[7] + &a4 * b[5] + &a2 * b[3] + &id * b[1]);
    let v_inner = &a6 * b[12] + &a4 * b[10] + &a2 * b[8];
    let v = &a6 * v_inner + &a6 * b[6] + &a4 * b[4] + &a2 * b[2] + &id * b[0];
    let mut r = pade_solve(u, v)?;
    for _ in 0..s {
        r = &r * &r;
    }
    Ok(r)
}

/// Zero-order-hold discretization of `x' = A·x + B·u` with sample period `h`:
/// returns `(Φ, Γ)` with `Φ = e^{Ah}`, `Γ = ∫₀ʰ e^{Aτ} dτ·B`, from
/// `exp([[A, B], [0, 0]]·h) = [[Φ, Γ], [0, I]]` (Van Loan 1978).
pub fn zoh(a: &Mat, b: &Mat, h: f64) -> Result<(Mat, Mat), EquationError> {
    let n = validate::square("A", a)?;
    validate::shape("B", b, n, b.ncols(), || format!("n×m with n = {n} (the order of A)"))?;
    if !(h > 0.0 && h.is_finite()) {
        return Err(EquationError::BadOption {
            option: "sample period h",
            value: h,
            allowed: "a finite number > 0",
        });
    }
    let m = b.ncols();
    let mut big = Mat::zeros(n + m, n + m);
    big.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    big.view_mut((0, n), (n, m)).copy_from(&(b * h));
    let e = expm(&big)?;
    Ok((e.view((0, 0), (n, n)).into_owned(), e.view((0, n), (n, m)).into_owned()))
}

/// Covariance of the state increment over one sample period for `x' = A·x + w`, `w` white
/// with intensity `W`: returns `(Φ, W_d)` with `W_d = ∫₀ʰ e^{Aτ} W e^{Aᵀτ} dτ`, from
/// `exp([[−A, W], [0, Aᵀ]]·h) = [[·, Φ⁻¹W_d], [0, Φᵀ]]` (Van Loan 1978, Theorem 1).
pub fn van_loan_noise(a: &Mat, w: &Mat, h: f64) -> Result<(Mat, Mat), EquationError> {
    let n = validate::square("A", a)?;
    validate::shape("W", w, n, n, || format!("{n}×{n} (the order of A)"))?;
    if !(h > 0.0 && h.is_finite()) {
        return Err(EquationError::BadOption {
            option: "sample period h",
            value: h,
            allowed: "a finite number > 0",
        });
    }
    let w = validate::symmetric("W", w)?;
    let mut big = Mat::zeros(2 * n, 2 * n);
    big.view_mut((0, 0), (n, n)).copy_from(&(-a * h));
    big.view_mut((0, n), (n, n)).copy_from(&(&w * h));
    big.view_mut((n, n), (n, n)).copy_from(&(a.transpose() * h));
    let e = expm(&big)?;
    let phi = e.view((n, n), (n, n)).transpose();
    let f12 = e.view((0, n), (n, n)).into_owned();
    let wd = &phi * f12;
    let wd = (&wd + wd.transpose()) * 0.5;
    Ok((phi, wd))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_closed_form() {
        for &t in &[1e-3, 0.1, 1.0, 10.0, 100.0] {
            let a = Mat::from_row_slice(2, 2, &[0.0, t, -t, 0.0]);
            let e = expm(&a).unwrap();
            let want = Mat::from_row_slice(2, 2, &[t.cos(), t.sin(), -t.sin(), t.cos()]);
            assert!((e - want).norm() < 1e-14 * (1.0 + t), "t = {t}");
        }
    }

    #[test]
    fn jordan_block_closed_form() {
        // exp([[l, 1], [0, l]]) = e^l [[1, 1], [0, 1]]
        let l = -3.0;
        let a = Mat::from_row_slice(2, 2, &[l, 1.0, 0.0, l]);
        let e = expm(&a).unwrap();
        let want = Mat::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]) * l.exp();
        assert!((e - want).norm() < 1e-15);
    }

    #[test]
    fn zoh_scalar() {
        let a = Mat::from_element(1, 1, -2.0);
        let b = Mat::from_element(1, 1, 3.0);
        let (phi, gam) = zoh(&a, &b, 0.1).unwrap();
        assert!((phi[(0, 0)] - (-0.2f64).exp()).abs() < 1e-16);
        assert!((gam[(0, 0)] - 3.0 * (1.0 - (-0.2f64).exp()) / 2.0).abs() < 1e-15);
        let (_, wd) = van_loan_noise(&a, &Mat::from_element(1, 1, 5.0), 0.1).unwrap();
        // ∫ e^{-4τ} 5 dτ = 5 (1 − e^{−0.4}) / 4
        assert!((wd[(0, 0)] - 5.0 * (1.0 - (-0.4f64).exp()) / 4.0).abs() < 1e-15);
    }
}
