//! An analytic ground-effect floor: a downforce peak at a critical ride height, a loss of
//! downforce below it, a hysteresis between attached and stalled flow, and a first-order lag.
//!
//! # The quasi-steady curve
//!
//! At the reference speed the floor's downforce, acting at its centre of pressure, is
//!
//! ```text
//! D_floor(h_cp) = D_peak · s(h_cp/h_c),   s(x) = 2x/(1 + x²)
//! ```
//!
//! with `h_cp` the ride height at the c.p. (between the axles, as in [`super::linear`]) and
//! `h_c` the critical height. `s` rises as the floor nears the track (`s ≈ 2/x` far from it:
//! the force enhancement of ground effect), peaks at `x = 1` with `s = 1` and falls to 0 at
//! the track (`s ≈ 2x`): the four regimes Senior and Zhang measured on a diffuser in ground
//! effect, force enhancement, a maximum, force reduction and loss, reduced here to one smooth
//! curve (A. E. Senior and X. Zhang, "The force and pressure of a diffuser-equipped bluff body
//! in ground effect", *J. Fluids Eng.* 123(1), 105–111, 2001). Its slope
//! `s'(x) = 2(1 − x²)/(1 + x²)²` is the aero stiffness: negative above `h_c` (the paper's
//! negative spring, steepest `−1/4` at `x = √3`), positive below (the force falls as the floor
//! nears the track), largest `+2` at the track. Below the track (`h_cp < 0`, floor contact)
//! the curve is continued with its slope at 0, `s = 2x`.
//!
//! # Balance and rake
//!
//! The floor's c.p. moves forward by `cp_shift` metres per metre of rake (rear minus front
//! ride height, from the static rake): front share `a = (p_r + cp_shift·(Δh − Δh_0))/l`,
//! `D_f = a·D_floor`, `D_r = (1 − a)·D_floor`. With `cp_shift ≠ 0` the stiffness matrix is not
//! symmetric: the aero forces are circulatory and can drive a coalescence of heave and pitch.
//! Fixed wings add `wing_front`, `wing_rear` (no ride-height dependence).
//!
//! # Stall hysteresis
//!
//! The flow has two states. Attached flow follows `D_floor`; it stalls when `h_cp` falls below
//! `stall_height`, and a stalled floor keeps `(1 − stall_loss)·D_floor` until `h_cp` rises above
//! `reattach_height` (≥ `stall_height`): the hysteresis loop between attached and separated
//! flow that Ruhrmann and Zhang measured on a diffuser moved towards and away from the ground
//! (A. Ruhrmann and X. Zhang, "Influence of diffuser angle on a bluff body in ground effect",
//! *J. Fluids Eng.* 125(2), 332–338, 2003). Without stall (`stall_loss = 0`) the two branches
//! coincide.
//!
//! # Lag
//!
//! The downforce follows its quasi-steady value with a first-order lag,
//! `τ·Ḋ = D_qs − D`, `τ = lag_factor·floor_length/V`: the time the flow takes to cross the
//! floor (`lag_factor` of them), the convective time of unsteady aerodynamics. A change of
//! flow state is a step of `D_qs`, and the lag makes the force continuous.

use super::map::AeroReference;
use super::{AeroError, map_err};
use serde::Serialize;

/// The analytic floor (module docs). Forces at the reference speed and density.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GroundEffectFloor {
    /// Peak floor downforce `D_peak` (N).
    pub peak_downforce: f64,
    /// Critical c.p. ride height `h_c` where the downforce peaks (m).
    pub critical_height: f64,
    /// Forward travel of the floor's c.p. per metre of rake, `cp_shift` (m/m).
    pub cp_shift: f64,
    /// The rake (rear minus front ride height, m) at which the floor's c.p. is the car's.
    pub reference_rake: f64,
    /// Attached flow stalls below this c.p. ride height (m).
    pub stall_height: f64,
    /// Stalled flow reattaches above this c.p. ride height (m, ≥ `stall_height`).
    pub reattach_height: f64,
    /// Fraction of the floor downforce lost while stalled (0 ≤ · < 1).
    pub stall_loss: f64,
    /// Floor length (m), for the lag.
    pub floor_length: f64,
    /// Lag time constant in floor-crossing times (`τ = lag_factor·floor_length/V`; 0: no lag).
    pub lag_factor: f64,
    /// Front wing downforce (N), independent of ride height.
    pub wing_front: f64,
    /// Rear wing downforce (N), independent of ride height.
    pub wing_rear: f64,
    /// Centre of pressure to front axle (m): where the floor's c.p. sits at the reference rake.
    pub p_f: f64,
    /// Centre of pressure to rear axle (m).
    pub p_r: f64,
    /// The reference speed and density.
    pub reference: AeroReference,
}

/// `s(x) = 2x/(1 + x²)` for `x ≥ 0`, `2x` below, and its derivative.
pub fn shape(x: f64) -> (f64, f64) {
    if x < 0.0 {
        return (2.0 * x, 2.0);
    }
    let q = 1.0 + x * x;
    (2.0 * x / q, 2.0 * (1.0 - x * x) / (q * q))
}

impl GroundEffectFloor {
    /// Checks the parameters.
    pub fn check(&self) -> Result<(), AeroError> {
        let pos = [
            ("floor.peak_downforce", self.peak_downforce),
            ("floor.critical_height", self.critical_height),
            ("floor.floor_length", self.floor_length),
        ];
        for (k, v) in pos {
            if !(v > 0.0 && v.is_finite()) {
                return Err(map_err(k, v.to_string(), "a finite value greater than zero"));
            }
        }
        for (k, v) in [
            ("floor.stall_height", self.stall_height),
            ("floor.lag_factor", self.lag_factor),
            ("floor.wing_front", self.wing_front),
            ("floor.wing_rear", self.wing_rear),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(map_err(k, v.to_string(), "a finite value of zero or more"));
            }
        }
        if !(self.reattach_height >= self.stall_height && self.reattach_height.is_finite()) {
            return Err(map_err(
                "floor.reattach_height",
                format!("{} m", self.reattach_height),
                format!("at least floor.stall_height ({} m)", self.stall_height),
            ));
        }
        if !(0.0..1.0).contains(&self.stall_loss) {
            return Err(map_err(
                "floor.stall_loss",
                self.stall_loss.to_string(),
                "a fraction 0 ≤ stall_loss < 1",
            ));
        }
        if !self.cp_shift.is_finite() || !self.reference_rake.is_finite() {
            return Err(map_err("floor.cp_shift", self.cp_shift.to_string(), "a finite number"));
        }
        self.reference.check()
    }

    /// The ride height at the c.p. (m).
    pub fn h_cp(&self, h: [f64; 2]) -> f64 {
        (self.p_r * h[0] + self.p_f * h[1]) / (self.p_f + self.p_r)
    }

    /// The quasi-steady downforce at the axles (N) and its stiffness matrix `∂D_i/∂h_j`
    /// (N/m) at the reference, on the branch of `stalled`.
    pub fn eval(&self, h: [f64; 2], stalled: bool) -> ([f64; 2], [[f64; 2]; 2]) {
        let l = self.p_f + self.p_r;
        let g = [self.p_r / l, self.p_f / l];
        let (s, ds) = shape(self.h_cp(h) / self.critical_height);
        let k = if stalled { 1.0 - self.stall_loss } else { 1.0 };
        let d = k * self.peak_downforce * s;
        // ∂D/∂h_j = k·D_peak·s'·g_j/h_c
        let dd = [
            k * self.peak_downforce * ds * g[0] / self.critical_height,
            k * self.peak_downforce * ds * g[1] / self.critical_height,
        ];
        let a = (self.p_r + self.cp_shift * (h[1] - h[0] - self.reference_rake)) / l;
        let da = [-self.cp_shift / l, self.cp_shift / l];
        (
            [a * d + self.wing_front, (1.0 - a) * d + self.wing_rear],
            [
                [a * dd[0] + da[0] * d, a * dd[1] + da[1] * d],
                [(1.0 - a) * dd[0] - da[0] * d, (1.0 - a) * dd[1] - da[1] * d],
            ],
        )
    }

    /// The quasi-steady downforce at the axles alone (N, at the reference): [`Self::eval`]
    /// without the stiffness, for the right-hand side of a simulation.
    pub fn force(&self, h: [f64; 2], stalled: bool) -> [f64; 2] {
        let l = self.p_f + self.p_r;
        let x = self.h_cp(h) / self.critical_height;
        let s = if x < 0.0 { 2.0 * x } else { 2.0 * x / (1.0 + x * x) };
        let k = if stalled { 1.0 - self.stall_loss } else { 1.0 };
        let d = k * self.peak_downforce * s;
        let a = (self.p_r + self.cp_shift * (h[1] - h[0] - self.reference_rake)) / l;
        [a * d + self.wing_front, (1.0 - a) * d + self.wing_rear]
    }

    /// The flow state after the c.p. ride height became `h_cp` (the hysteresis rule).
    pub fn next_stalled(&self, stalled: bool, h_cp: f64) -> bool {
        if self.stall_loss == 0.0 {
            false
        } else if stalled {
            h_cp <= self.reattach_height
        } else {
            h_cp < self.stall_height
        }
    }
}
