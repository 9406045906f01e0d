//! Sampled-data design: the continuous cost sampled exactly, the discrete LQR, and the
//! steady-state Kalman filter, for controllers that run at a sample period `h`.
//!
//! - Cost sampling ([`sampled_cost`], defined in [`crate::delay`], whose design it serves).
//! - The delay-aware LQG ([`delay_aware_lqg`]): the regulator of [`crate::delay`] and the
//!   discrete Kalman filter of [`crate::kalman`] on the delay-augmented model.

pub use crate::delay::sampled_cost;
use crate::{ControlError, Mat};

/// A sampled LQG design: plant `(Φ, Γ)`, feedback `K`, Kalman gain `L`.
#[derive(Clone, Debug)]
pub struct SampledLqg {
    /// `e^{Ah}`.
    pub phi: Mat,
    /// `∫₀ʰ e^{As}ds·B`.
    pub gamma: Mat,
    /// Measurement matrix.
    pub c: Mat,
    /// `u = −K·x̂`.
    pub k: Mat,
    /// Measurement-update gain.
    pub l: Mat,
}

/// What [`delay_aware_lqg`] designs: the controller's matrices, the delay-aware regulator
/// they hold and the Kalman filter.
#[derive(Clone, Debug)]
pub struct DelayAwareLqg {
    /// The controller's matrices on `z = [x; u_{k−1}]`: `Φ_z`, `Γ_z`, `[C, D]`, `K`, `L`.
    pub design: SampledLqg,
    /// The delay-aware regulator (the sampled plant, its DARE, the gain `K`).
    pub regulator: crate::delay::DigitalRegulator,
    /// The steady-state Kalman filter (the gain `L` and its Riccati solution).
    pub kalman: crate::kalman::Kalman,
}

/// The delay-aware sampled LQG design: the regulator of [`crate::delay::delay_aware_lqr`] on
/// `z = [x; u_{k−1}]` and the steady-state Kalman filter of the same augmented model
/// ([`crate::kalman::kalman_discrete`]). Sensors read `y_k = C·x(kh) + D·u_{k−1} + v_k`, so
/// on `z` the measurement matrix is `[C, D]` and accelerometers (which see the applied
/// force) need no feedthrough. `gwg` is the continuous process-noise intensity `G·W·Gᵀ`,
/// sampled by Van Loan's method over one period; the held-input block carries no noise (the
/// controller knows what it sent). `V` is the sensor noise covariance per sample.
pub fn delay_aware_lqg(
    a: &Mat,
    b: &Mat,
    c: &Mat,
    d: &Mat,
    weights: (&Mat, &Mat),
    gwg: &Mat,
    v: &Mat,
    h: f64,
    tau: f64,
) -> Result<DelayAwareLqg, ControlError> {
    let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
    let reg = crate::delay::delay_aware_lqr(a, b, weights.0, weights.1, h, tau)?;
    let (_, wd) = rideheight_equations::van_loan_noise(a, gwg, h)?;
    let mut wz = Mat::zeros(n + m, n + m);
    wz.view_mut((0, 0), (n, n)).copy_from(&wd);
    let mut cz = Mat::zeros(p, n + m);
    cz.view_mut((0, 0), (p, n)).copy_from(c);
    cz.view_mut((0, n), (p, m)).copy_from(d);
    let phi = reg.plant.phi_z();
    let kf = crate::kalman::kalman_discrete(&phi, &cz, &wz, v)?;
    let design = SampledLqg {
        phi,
        gamma: reg.plant.gamma_z(),
        c: cz,
        k: reg.riccati.k.clone(),
        l: kf.l.clone(),
    };
    Ok(DelayAwareLqg {
        design,
        regulator: reg,
        kalman: kf,
    })
}

/// The design-side reference of one controller sample, in the operation order the embedded
/// controller (`rideheight-controller`) documents: innovation `e_i = y_i − Σ_j C_ij·x̂_j`
/// (subtracting term by term, j ascending), `x̂_i += Σ_j L_ij·e_j`, `u_i = clamp(−Σ_j K_ij·x̂_j)`,
/// `x̂⁺_i = Σ_j Φ_ij·x̂_j + Σ_j Γ_ij·u_j`. Same order, same roundings: an `f64` embedded
/// controller reproduces it bit for bit.
pub fn reference_step(d: &SampledLqg, u_min: &[f64], u_max: &[f64], xhat: &mut [f64], y: &[f64]) -> Vec<f64> {
    let (n, m, p) = (d.phi.nrows(), d.gamma.ncols(), d.c.nrows());
    let mut e = vec![0.0; p];
    for i in 0..p {
        let mut s = y[i];
        for j in 0..n {
            s -= d.c[(i, j)] * xhat[j];
        }
        e[i] = s;
    }
    for i in 0..n {
        let mut s = xhat[i];
        for j in 0..p {
            s += d.l[(i, j)] * e[j];
        }
        xhat[i] = s;
    }
    let mut u = vec![0.0; m];
    for i in 0..m {
        let mut s = 0.0;
        for j in 0..n {
            s -= d.k[(i, j)] * xhat[j];
        }
        u[i] = if s < u_min[i] {
            u_min[i]
        } else if s > u_max[i] {
            u_max[i]
        } else {
            s
        };
    }
    let mut nx = vec![0.0; n];
    for i in 0..n {
        let mut s = 0.0;
        for j in 0..n {
            s += d.phi[(i, j)] * xhat[j];
        }
        for j in 0..m {
            s += d.gamma[(i, j)] * u[j];
        }
        nx[i] = s;
    }
    xhat.copy_from_slice(&nx);
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampled_lqg_is_stable() {
        // An unstable scalar-like plant (aero spring) with position measured, no delay.
        let a = Mat::from_row_slice(2, 2, &[0.0, 1.0, 80.0, 0.0]);
        let b = Mat::from_row_slice(2, 1, &[0.0, 1.0]);
        let c = Mat::from_row_slice(1, 2, &[1.0, 0.0]);
        let d = delay_aware_lqg(
            &a,
            &b,
            &c,
            &Mat::zeros(1, 1),
            (&Mat::identity(2, 2), &Mat::from_element(1, 1, 1e-3)),
            &Mat::identity(2, 2),
            &Mat::from_element(1, 1, 1e-6),
            1e-3,
            0.0,
        )
        .unwrap()
        .design;
        let id = Mat::identity(3, 3);
        let acl = &d.phi - &d.gamma * &d.k;
        assert!(rideheight_equations::spectral_radius(&acl).unwrap() < 1.0);
        let aest = (id - &d.l * &d.c) * &d.phi;
        assert!(rideheight_equations::spectral_radius(&aest).unwrap() < 1.0);
    }
}
