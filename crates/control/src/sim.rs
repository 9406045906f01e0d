//! Exact sampled simulation of linear time-invariant systems.
//!
//! `x' = A·x + B·v(t)` with `v` held constant over each step (zero-order hold) is sampled
//! exactly: `x_{k+1} = Φ·x_k + Γ·v_k`, `Φ = e^{Ah}`, `Γ = ∫₀ʰ e^{Aτ}dτ·B`, both from one block
//! exponential (Van Loan 1978, via [`rideheight_equations::zoh`]). There is no integration
//! error: for inputs that are constant over each step the samples are exact up to rounding.
//! An optional white-noise input of intensity `W` is sampled as a Gaussian increment with
//! covariance `W_d = ∫₀ʰ e^{Aτ} W e^{Aᵀτ} dτ` ([`rideheight_equations::van_loan_noise`]).

use crate::{ControlError, Mat};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rideheight_equations::{van_loan_noise, zoh};

/// A sampled system `x_{k+1} = Φ·x_k + Γ·v_k (+ L·ξ_k)`.
#[derive(Clone, Debug)]
pub struct Discretized {
    /// `e^{Ah}`.
    pub phi: Mat,
    /// `∫₀ʰ e^{Aτ}dτ·B`.
    pub gamma: Mat,
    /// Cholesky factor of the noise increment covariance (if noise is simulated).
    pub noise_factor: Option<Mat>,
    /// The step `h` (s).
    pub h: f64,
}

impl Discretized {
    /// Samples `(A, B)` with step `h`; `noise` is an optional white-noise intensity `W`
    /// (n×n, ⪰ 0) entering the states directly.
    pub fn new(a: &Mat, b: &Mat, h: f64, noise: Option<&Mat>) -> Result<Self, ControlError> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(ControlError::Invalid {
                what: "time step".into(),
                value: format!("{h} s"),
                allowed: "a finite number of seconds > 0".into(),
            });
        }
        let (phi, gamma) = zoh(a, b, h)?;
        let noise_factor = match noise {
            None => None,
            Some(w) => {
                let (_, wd) = van_loan_noise(a, w, h)?;
                Some(psd_factor(&wd))
            }
        };
        Ok(Self {
            phi,
            gamma,
            noise_factor,
            h,
        })
    }
}

/// A factor `L` with `L·Lᵀ = M` for symmetric `M ⪰ 0` (eigen-decomposition, negative
/// rounding-level eigenvalues set to zero).
pub fn psd_factor(m: &Mat) -> Mat {
    let e = rideheight_equations::nalgebra::SymmetricEigen::new(m.clone());
    let d = e.eigenvalues.map(|v| v.max(0.0).sqrt());
    &e.eigenvectors * Mat::from_diagonal(&d)
}

/// Sampled states `x_0 … x_N` (columns) at times `k·h`.
#[derive(Clone, Debug)]
pub struct Trajectory {
    /// Times (s).
    pub t: Vec<f64>,
    /// States, one column per time.
    pub x: Mat,
}

/// Simulates `steps` steps from `x0`; `input(k)` gives `v_k` (held over step k); with noise,
/// `seed` seeds the Gaussian increments (ChaCha8, Box–Muller), so a run is reproducible.
pub fn simulate(
    d: &Discretized,
    x0: &[f64],
    steps: usize,
    mut input: impl FnMut(usize, f64) -> Vec<f64>,
    seed: u64,
) -> Trajectory {
    let n = d.phi.nrows();
    assert_eq!(x0.len(), n, "initial state has the wrong length");
    let mut x = Mat::zeros(n, steps + 1);
    x.column_mut(0).copy_from_slice(x0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut cur = rideheight_equations::nalgebra::DVector::from_column_slice(x0);
    let mut next = cur.clone();
    let mut xi = rideheight_equations::nalgebra::DVector::zeros(n);
    for k in 0..steps {
        let v = input(k, k as f64 * d.h);
        next.gemv(1.0, &d.phi, &cur, 0.0);
        if d.gamma.ncols() > 0 {
            let vv = rideheight_equations::nalgebra::DVector::from_column_slice(&v);
            next.gemv(1.0, &d.gamma, &vv, 1.0);
        }
        if let Some(l) = &d.noise_factor {
            for i in 0..n {
                xi[i] = gaussian(&mut rng);
            }
            next.gemv(1.0, l, &xi, 1.0);
        }
        x.column_mut(k + 1).copy_from(&next);
        std::mem::swap(&mut cur, &mut next);
    }
    Trajectory {
        t: (0..=steps).map(|k| k as f64 * d.h).collect(),
        x,
    }
}

/// A standard normal sample (Box–Muller on two uniforms).
pub fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    use rand::RngExt;
    let u1: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_decay() {
        let a = Mat::from_element(1, 1, -2.0);
        let b = Mat::zeros(1, 0);
        let d = Discretized::new(&a, &b, 0.01, None).unwrap();
        let tr = simulate(&d, &[1.0], 100, |_, _| vec![], 0);
        assert!((tr.x[(0, 100)] - (-2.0f64).exp()).abs() < 1e-14);
    }

    #[test]
    fn bad_step_refused() {
        let a = Mat::from_element(1, 1, -2.0);
        assert!(Discretized::new(&a, &Mat::zeros(1, 0), 0.0, None).is_err());
    }
}
