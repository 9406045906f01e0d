//! The paper's aero spring as a map: a downforce at the centre of pressure that grows
//! linearly as the floor nears the track,
//!
//! ```text
//! D_cp(h_f, h_r) = D_0 − k_a·(h_cp − h_cp,0),   h_cp = (p_r·h_f + p_f·h_r)/l
//! D_f = D_cp·p_r/l,   D_r = D_cp·p_f/l
//! ```
//!
//! (`l = p_f + p_r` the wheelbase; `h_cp` the ride height at the c.p., linear between the
//! axles; the force split to the axles by the lever rule). Its stiffness matrix
//! `K = ∂(D_f, D_r)/∂(h_f, h_r) = −k_a·g·gᵀ` with `g = (p_r/l, p_f/l)` is symmetric and of
//! rank one; in the chassis coordinates `(z, θ)`, with `h_f = z + l_f·θ`, `h_r = z − l_r·θ`,
//! it gives the generalized force `−Jᵀ·K·J·q = k_a·(1, −d)ᵀ(1, −d)·q`: exactly the `k_a`
//! terms of equations (12) and (16) of Metz & Maddock (1986) (`d = p_f − l_f`).

use super::map::AeroReference;
use crate::car::HalfCarParams;
use serde::Serialize;

/// The paper's linear aero spring at its centre of pressure (module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinearMap {
    /// Magnitude of the negative spring at the reference (N/m).
    pub k_a: f64,
    /// Downforce at the c.p. at `h_cp0`, at the reference (N).
    pub d_0: f64,
    /// The c.p. ride height where the downforce is `d_0` (m).
    pub h_cp0: f64,
    /// Centre of pressure to front axle (m).
    pub p_f: f64,
    /// Centre of pressure to rear axle (m).
    pub p_r: f64,
    /// The reference speed and density.
    pub reference: AeroReference,
}

impl LinearMap {
    /// The paper's car's `k_a` at its c.p., at the car's speed (the paper's 200 mph) and ISA
    /// sea-level density. The paper gives no static downforce: `d_0 = 0` at the c.p.'s static
    /// ride height (`ride_height`, or 1.5 in when the car has none); only the trim depends on
    /// these two, not the linear model.
    pub fn paper(p: &HalfCarParams) -> Self {
        Self {
            k_a: p.k_a,
            d_0: 0.0,
            h_cp0: p.ride_height.unwrap_or(0.0381),
            p_f: p.p_f,
            p_r: p.p_r,
            reference: AeroReference {
                speed: p.speed,
                density: super::map::ISA_DENSITY,
            },
        }
    }

    /// The ride height at the c.p. from the axles' (m).
    pub fn h_cp(&self, h: [f64; 2]) -> f64 {
        (self.p_r * h[0] + self.p_f * h[1]) / (self.p_f + self.p_r)
    }

    /// Downforce at the axles (N) and its stiffness matrix `∂D_i/∂h_j` (N/m) at the reference.
    pub fn eval(&self, h: [f64; 2]) -> ([f64; 2], [[f64; 2]; 2]) {
        let l = self.p_f + self.p_r;
        let g = [self.p_r / l, self.p_f / l];
        let d = self.d_0 - self.k_a * (self.h_cp(h) - self.h_cp0);
        (
            [d * g[0], d * g[1]],
            [
                [-self.k_a * g[0] * g[0], -self.k_a * g[0] * g[1]],
                [-self.k_a * g[1] * g[0], -self.k_a * g[1] * g[1]],
            ],
        )
    }
}
