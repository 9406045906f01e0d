//! Digital control with a computation delay: the plant sampled exactly with the held input
//! as an extra state, the continuous cost sampled over the same periods, the delay-aware
//! gain from the DARE, and the evaluation of any gain (the naive one included) by the
//! discrete Lyapunov equation.
//!
//! # The sampled plant
//!
//! A controller samples `x_k = x(kh)`, computes for `τ` seconds (`0 ≤ τ ≤ h`) and sends
//! `u_k` at `kh + τ`; the D/A converter holds it until `u_{k+1}` arrives. Over one period the
//! plant sees `u_{k−1}` on `[kh, kh+τ)` and `u_k` on `[kh+τ, (k+1)h)`, so exactly
//!
//! ```text
//! x_{k+1} = Φ·x_k + Γ1·u_{k−1} + Γ0·u_k,   Φ = e^{Ah},  Γ0 = Γ(h−τ),  Γ1 = e^{A(h−τ)}·Γ(τ),
//! Γ(t) = ∫₀ᵗ e^{As} ds·B,
//! ```
//!
//! and with `z_k = [x_k; u_{k−1}]`: `z_{k+1} = Φ_z·z_k + Γ_z·u_k`, `Φ_z = [[Φ, Γ1], [0, 0]]`,
//! `Γ_z = [Γ0; I]` (Åström & Wittenmark, *Computer-Controlled Systems*, 3rd ed., 1997,
//! sec. 2.3; Mita, "Optimal digital feedback control systems counting computation time of
//! control laws", IEEE TAC 30 (1985), the reference Metz & Maddock give). `τ = 0` gives
//! `Γ1 = 0` and `τ = h` gives `Γ0 = 0` (a full sample of delay).
//!
//! # The sampled cost
//!
//! The input `u_k` acts on `[kh+τ, (k+1)h+τ)`, a whole period during which it does not
//! change. Counting the continuous cost `∫ xᵀQx + uᵀRu dt` over those windows makes stage
//! `k` depend on `(z_k, u_k)` only: with `x(kh+τ) = M·z_k`, `M = [e^{Aτ}, Γ(τ)]`, and the
//! held-input sampled cost `(Q_d, R_d, N_d)` of one period ([`sampled_cost`]),
//!
//! ```text
//! ℓ_k = z_kᵀ·MᵀQ_dM·z_k + 2·z_kᵀ·MᵀN_d·u_k + u_kᵀ·R_d·u_k,
//! ```
//!
//! and the total cost from `t = 0` is `Σ ℓ_k` plus the first `[0, τ)`, which no decision
//! changes. `R_d ≻ 0` for every `τ`, so the DARE of `(Φ_z, Γ_z, MᵀQ_dM, R_d, MᵀN_d)` is
//! well posed even at `τ = h` (where a per-period count `[kh, (k+1)h)` would have a zero
//! input weight). This is the "loss function with time delay" of Åström & Wittenmark,
//! sec. 11.2, written with the shifted window.
//!
//! The held-input sampled cost itself (Van Loan, "Computing integrals involving the matrix
//! exponential", IEEE TAC 23 (1978), Theorem 1): with `x(t) = e^{At}x_k + ∫₀ᵗe^{As}ds·B·u_k`
//! over one period, `∫₀ʰ xᵀQx + uᵀRu dt = [x_k; u_k]ᵀ·[[Q_d, N], [Nᵀ, R_d]]·[x_k; u_k]`, read
//! off one block exponential of `[[−Fᵀ, Q_z], [0, F]]·h` with `F = [[A, B], [0, 0]]`,
//! `Q_z = diag(Q, R)`.

use crate::{ControlError, Mat};
use rideheight_equations::{RiccatiOptions, RiccatiSolution, dare, dlyap, expm, spectral_radius, zoh};

/// The sampled cost `(Q_d, R_d, N)` of `∫ xᵀQx + uᵀRu dt` over one period `h` with the input
/// held (module docs).
pub fn sampled_cost(a: &Mat, b: &Mat, q: &Mat, r: &Mat, h: f64) -> Result<(Mat, Mat, Mat), ControlError> {
    let (n, m) = (a.nrows(), b.ncols());
    let nz = n + m;
    let mut f = Mat::zeros(nz, nz);
    f.view_mut((0, 0), (n, n)).copy_from(a);
    f.view_mut((0, n), (n, m)).copy_from(b);
    let mut qz = Mat::zeros(nz, nz);
    qz.view_mut((0, 0), (n, n)).copy_from(q);
    qz.view_mut((n, n), (m, m)).copy_from(r);
    let mut big = Mat::zeros(2 * nz, 2 * nz);
    big.view_mut((0, 0), (nz, nz)).copy_from(&(-f.transpose() * h));
    big.view_mut((0, nz), (nz, nz)).copy_from(&(&qz * h));
    big.view_mut((nz, nz), (nz, nz)).copy_from(&(&f * h));
    let e = expm(&big)?;
    let g22 = e.view((nz, nz), (nz, nz)).into_owned();
    let g12 = e.view((0, nz), (nz, nz)).into_owned();
    let qd = g22.transpose() * g12;
    let qd = (&qd + qd.transpose()) * 0.5;
    Ok((
        qd.view((0, 0), (n, n)).into_owned(),
        qd.view((n, n), (m, m)).into_owned(),
        qd.view((0, n), (n, m)).into_owned(),
    ))
}

/// A plant sampled with period `h` and computation delay `τ` (module docs).
#[derive(Clone, Debug)]
pub struct DelayedPlant {
    /// Sample period (s).
    pub h: f64,
    /// Computation delay (s), `0 ≤ τ ≤ h`.
    pub tau: f64,
    /// `Φ = e^{Ah}` (n×n).
    pub phi: Mat,
    /// `Γ0 = Γ(h − τ)`: how the new input `u_k` enters (n×m).
    pub gamma0: Mat,
    /// `Γ1 = e^{A(h−τ)}·Γ(τ)`: how the held input `u_{k−1}` enters (n×m).
    pub gamma1: Mat,
    /// `M = [e^{Aτ}, Γ(τ)]`: the state when `u_k` takes effect, from `z_k` (n×(n+m)).
    pub at_switch: Mat,
}

fn check_timing(h: f64, tau: f64) -> Result<(), ControlError> {
    if !(h > 0.0 && h.is_finite()) {
        return Err(ControlError::Invalid {
            what: "sample period h".into(),
            value: format!("{h} s"),
            allowed: "a finite number of seconds > 0".into(),
        });
    }
    if !(tau >= 0.0 && tau <= h) {
        return Err(ControlError::Invalid {
            what: "computation delay τ".into(),
            value: format!("{tau} s"),
            allowed: format!("0 ≤ τ ≤ h = {h} s"),
        });
    }
    Ok(())
}

/// `(e^{At}, Γ(t))`, with `(I, 0)` for `t = 0`.
fn zoh_or_hold(a: &Mat, b: &Mat, t: f64) -> Result<(Mat, Mat), ControlError> {
    if t > 0.0 {
        Ok(zoh(a, b, t)?)
    } else {
        Ok((Mat::identity(a.nrows(), a.nrows()), Mat::zeros(b.nrows(), b.ncols())))
    }
}

impl DelayedPlant {
    /// Samples `x' = A·x + B·u` with period `h` and delay `τ`.
    pub fn new(a: &Mat, b: &Mat, h: f64, tau: f64) -> Result<Self, ControlError> {
        check_timing(h, tau)?;
        let (n, m) = (a.nrows(), b.ncols());
        let phi = expm(&(a * h))?;
        let (phi_rest, gamma0) = zoh_or_hold(a, b, h - tau)?;
        let (phi_tau, gamma_tau) = zoh_or_hold(a, b, tau)?;
        let gamma1 = &phi_rest * &gamma_tau;
        let mut at_switch = Mat::zeros(n, n + m);
        at_switch.view_mut((0, 0), (n, n)).copy_from(&phi_tau);
        at_switch.view_mut((0, n), (n, m)).copy_from(&gamma_tau);
        Ok(Self {
            h,
            tau,
            phi,
            gamma0,
            gamma1,
            at_switch,
        })
    }

    /// Plant states n.
    pub fn n(&self) -> usize {
        self.phi.nrows()
    }

    /// Inputs m.
    pub fn m(&self) -> usize {
        self.gamma0.ncols()
    }

    /// `Φ_z = [[Φ, Γ1], [0, 0]]` ((n+m)×(n+m)).
    pub fn phi_z(&self) -> Mat {
        let (n, m) = (self.n(), self.m());
        let mut p = Mat::zeros(n + m, n + m);
        p.view_mut((0, 0), (n, n)).copy_from(&self.phi);
        p.view_mut((0, n), (n, m)).copy_from(&self.gamma1);
        p
    }

    /// `Γ_z = [Γ0; I]` ((n+m)×m).
    pub fn gamma_z(&self) -> Mat {
        let (n, m) = (self.n(), self.m());
        let mut g = Mat::zeros(n + m, m);
        g.view_mut((0, 0), (n, m)).copy_from(&self.gamma0);
        g.view_mut((n, 0), (m, m)).fill_with_identity();
        g
    }

    /// The augmented closed loop `Φ_z − Γ_z·K` for `u_k = −K·z_k`.
    pub fn closed_loop(&self, k: &Mat) -> Mat {
        self.phi_z() - self.gamma_z() * k
    }

    /// A continuous-time gain `F` (`u = −F·x`) applied at the samples, as `K = [F, 0]`: the
    /// naive digital controller that ignores the delay.
    pub fn naive_gain(&self, f: &Mat) -> Mat {
        let (n, m) = (self.n(), self.m());
        let mut k = Mat::zeros(m, n + m);
        k.view_mut((0, 0), (m, n)).copy_from(f);
        k
    }
}

/// The continuous cost `∫ xᵀQx + uᵀRu dt` sampled over the shifted windows (module docs):
/// `ℓ_k = zᵀQ_z z + 2 zᵀN_z u + uᵀR_z u`, and the cost of the first `[0, τ)` as
/// `z_0ᵀ·initial·z_0`.
#[derive(Clone, Debug)]
pub struct DelayedCost {
    /// `Q_z = MᵀQ_dM` ((n+m)×(n+m)).
    pub q: Mat,
    /// `R_z = R_d` (m×m).
    pub r: Mat,
    /// `N_z = MᵀN_d` ((n+m)×m).
    pub n: Mat,
    /// The cost of `[0, τ)` with `u_{−1}` held: the held-input sampled cost over `τ` on `z_0`.
    pub initial: Mat,
}

impl DelayedCost {
    /// Samples the cost for the plant `(A, B)` of `plant`.
    pub fn new(a: &Mat, b: &Mat, q: &Mat, r: &Mat, plant: &DelayedPlant) -> Result<Self, ControlError> {
        let (n, m) = (a.nrows(), b.ncols());
        let (qd, rd, nd) = sampled_cost(a, b, q, r, plant.h)?;
        let mt = plant.at_switch.transpose();
        let qz = &mt * &qd * &plant.at_switch;
        let qz = (&qz + qz.transpose()) * 0.5;
        let nz = &mt * &nd;
        let mut initial = Mat::zeros(n + m, n + m);
        if plant.tau > 0.0 {
            let (q1, r1, n1) = sampled_cost(a, b, q, r, plant.tau)?;
            initial.view_mut((0, 0), (n, n)).copy_from(&q1);
            initial.view_mut((n, n), (m, m)).copy_from(&r1);
            initial.view_mut((0, n), (n, m)).copy_from(&n1);
            initial.view_mut((n, 0), (m, n)).copy_from(&n1.transpose());
        }
        Ok(Self {
            q: qz,
            r: rd,
            n: nz,
            initial,
        })
    }

    /// The stage weight of the closed loop `u = −K·z`: `Q_z − N_zK − KᵀN_zᵀ + KᵀR_zK`.
    pub fn closed_loop_weight(&self, k: &Mat) -> Mat {
        let nk = &self.n * k;
        let w = &self.q - &nk - nk.transpose() + k.transpose() * &self.r * k;
        (&w + w.transpose()) * 0.5
    }
}

/// The delay-aware digital regulator: `K` from the DARE of the sampled plant and cost.
#[derive(Clone, Debug)]
pub struct DigitalRegulator {
    /// The sampled plant.
    pub plant: DelayedPlant,
    /// The sampled cost.
    pub cost: DelayedCost,
    /// The DARE solution (`x`, `k` with `u_k = −K·z_k`, report).
    pub riccati: RiccatiSolution,
}

/// Designs the delay-aware regulator for `x' = A·x + B·u`, cost `∫ xᵀQx + uᵀRu`, period `h`,
/// delay `τ` (module docs). The DARE is solved by [`rideheight_equations::dare`], so modes the
/// cost does not see and that sit on the unit circle are left where they are and reported.
pub fn delay_aware_lqr(a: &Mat, b: &Mat, q: &Mat, r: &Mat, h: f64, tau: f64) -> Result<DigitalRegulator, ControlError> {
    let plant = DelayedPlant::new(a, b, h, tau)?;
    let cost = DelayedCost::new(a, b, q, r, &plant)?;
    let riccati = dare(
        &plant.phi_z(),
        &plant.gamma_z(),
        &cost.q,
        &cost.r,
        Some(&cost.n),
        &RiccatiOptions::default(),
    )?;
    Ok(DigitalRegulator { plant, cost, riccati })
}

/// How a gain does on the sampled plant.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Evaluation {
    /// Spectral radius of `Φ_z − Γ_z·K` (below 1: asymptotically stable).
    pub spectral_radius: f64,
    /// The total continuous cost from `t = 0` for the initial state given (None if the
    /// closed loop is not asymptotically stable: the cost is unbounded or undefined).
    pub cost: Option<f64>,
}

/// Evaluates `u_k = −K·z_k` on the sampled plant from `x(0) = x0`, `u_{−1} = 0`: the total
/// cost `z_0ᵀ(X + initial)z_0` with `X = A_clᵀ·X·A_cl + W_cl` from the discrete Lyapunov
/// equation ([`rideheight_equations::dlyap`]).
pub fn evaluate(plant: &DelayedPlant, cost: &DelayedCost, k: &Mat, x0: &[f64]) -> Result<Evaluation, ControlError> {
    let acl = plant.closed_loop(k);
    let rho = spectral_radius(&acl)?;
    if !(rho < 1.0 - 1e-12) {
        return Ok(Evaluation {
            spectral_radius: rho,
            cost: None,
        });
    }
    let w = cost.closed_loop_weight(k);
    let x = dlyap(&acl.transpose(), &w)?.x;
    let nz = acl.nrows();
    let mut z0 = Mat::zeros(nz, 1);
    for (i, v) in x0.iter().enumerate() {
        z0[(i, 0)] = *v;
    }
    let j = (z0.transpose() * (&x + &cost.initial) * &z0)[(0, 0)];
    Ok(Evaluation {
        spectral_radius: rho,
        cost: Some(j),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rideheight_equations::zoh;

    #[test]
    fn sampled_cost_matches_a_fine_riemann_sum() {
        let a = Mat::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.4]);
        let b = Mat::from_row_slice(2, 1, &[0.0, 1.0]);
        let q = Mat::from_row_slice(2, 2, &[3.0, 0.2, 0.2, 1.0]);
        let r = Mat::from_element(1, 1, 0.5);
        let h = 0.05;
        let (qd, rd, nd) = sampled_cost(&a, &b, &q, &r, h).unwrap();
        // Riemann sum of the integrand along x(t) for x0 = e1 + 2 e2, u = 0.7.
        let x0 = Mat::from_column_slice(2, 1, &[1.0, 2.0]);
        let u = Mat::from_element(1, 1, 0.7);
        let steps = 20_000;
        let dt = h / steps as f64;
        let mut sum = 0.0;
        for k in 0..steps {
            let t = (k as f64 + 0.5) * dt;
            let (phi, gam) = zoh(&a, &b, t).unwrap();
            let x = &phi * &x0 + &gam * &u;
            sum += ((x.transpose() * &q * &x)[(0, 0)] + (u.transpose() * &r * &u)[(0, 0)]) * dt;
        }
        let got =
            (x0.transpose() * &qd * &x0 + u.transpose() * &rd * &u)[(0, 0)] + 2.0 * (x0.transpose() * &nd * &u)[(0, 0)];
        assert!((got - sum).abs() < 1e-9 * sum, "{got} vs {sum}");
    }

    fn plant() -> (Mat, Mat) {
        // An unstable "aero spring" oscillator: x'' = 60 x + u.
        (
            Mat::from_row_slice(2, 2, &[0.0, 1.0, 60.0, -0.5]),
            Mat::from_row_slice(2, 1, &[0.0, 1.0]),
        )
    }

    #[test]
    fn the_two_input_matrices_add_up_to_the_held_input_one() {
        // With u_{k−1} = u_k the delay does not matter: Γ0 + Γ1 = Γ(h).
        let (a, b) = plant();
        let (_, g) = zoh(&a, &b, 0.01).unwrap();
        for tau in [0.0, 0.003, 0.01] {
            let p = DelayedPlant::new(&a, &b, 0.01, tau).unwrap();
            let s = &p.gamma0 + &p.gamma1;
            assert!((&s - &g).norm() < 1e-14 * g.norm(), "τ = {tau}");
        }
        let p0 = DelayedPlant::new(&a, &b, 0.01, 0.0).unwrap();
        assert_eq!(p0.gamma1.norm(), 0.0);
        let p1 = DelayedPlant::new(&a, &b, 0.01, 0.01).unwrap();
        assert_eq!(p1.gamma0.norm(), 0.0);
    }

    #[test]
    fn bad_timing_is_refused() {
        let (a, b) = plant();
        assert!(DelayedPlant::new(&a, &b, 0.0, 0.0).is_err());
        assert!(DelayedPlant::new(&a, &b, 0.01, 0.02).is_err());
        assert!(DelayedPlant::new(&a, &b, 0.01, -1e-9).is_err());
        assert!(DelayedPlant::new(&a, &b, f64::NAN, 0.0).is_err());
    }
}
