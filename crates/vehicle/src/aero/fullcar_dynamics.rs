//! The non-linear full car on an aero map ([`super::fullcar`]): the equations of motion of
//! [`crate::fullcar`] with the map's downforce at the axle ride heights, its lag and stall
//! hysteresis per axle, bump stops, the floor's contact with the track and actuator force
//! limits and bandwidth per corner.
//!
//! States, in the order of the linear model ([`super::fullcar_linearise`]): the 14 states of
//! [`crate::fullcar::states`] (`zu_fl, vu_fl, …, heave, heave_rate, pitch, pitch_rate, roll,
//! roll_rate`; perturbations from rest at V = 0), then the lagged downforce `D_f, D_r` (N,
//! when the map has a lag), then the four actual actuator forces (when the car has an actuator
//! bandwidth). With the corners at `(x_i, y_i)`, the strokes
//! `s_i = z_u,i − (z + x_i·θ + y_i·φ)`, the corner ride heights
//! `h_i = h_a,0 + z + x_i·θ + y_i·φ` and the axle ride heights `h_a = h_a,0 + z + x_a·θ` (the
//! mean of the axle's two corners):
//!
//! ```text
//! P_i   = F_i − k_s,i·s_i − c_s,i·ṡ_i − k_arb,a·(s_L − s_R)·(±1) − (k_h,a/4)·(s_L + s_R) + B_i(s_i)
//! m_u,i·z̈_u,i = k_t,i·(w_i − z_u,i) + c_t,i·(ẇ_i − ż_u,i) + P_i
//! m_s·z̈ = −Σ P_i − (D_f + D_r) + Σ G_i
//! I_θ·θ̈ = −Σ x_i·P_i − (l_f·D_f − l_r·D_r) + Σ x_i·G_i
//! I_φ·φ̈ = −Σ y_i·P_i + Σ y_i·G_i                          (D_a/2 at ±t_a/2: no roll moment)
//! τ·Ḋ_a = D_qs,a(h_f, h_r, V, flow) − D_a                   (or D_a = D_qs,a without lag)
//! ```
//!
//! with `F_i` the actuator force clipped to its corner's limit (behind its first-order lag
//! when the car has one), `B_i(s) = −k_b·(s − s_max)` beyond `+s_max` and `−k_b·(s + s_max)`
//! beyond `−s_max`, `G_i = (k_c/2)·(−h_i) + (c_c/2)·max(−ḣ_i, 0)` while `h_i < 0` (the skid
//! block under corner `i`). Gravity and the static preloads balance at rest and cancel; the
//! measured accelerations `a_x`, `a_y` of the linear full car are zero here (a straight at
//! constant speed). The flow state changes between steps by the map's hysteresis rule
//! ([`AeroMap::next_flow`]) on the axle ride heights.

use super::dynamics::Layout;
use super::fullcar::FullGroundEffectCar;
use super::map::{AeroMap, FlowState};
use crate::fullcar::STATES;

/// Index of the chassis states heave, pitch and roll in the state vector (their rates follow).
pub const HEAVE: usize = 8;
/// Pitch (rad).
pub const PITCH: usize = 10;
/// Roll (rad).
pub const ROLL: usize = 12;

/// The non-linear full car at one speed.
#[derive(Clone, Debug)]
pub struct FullDynamics<'a> {
    /// The car.
    pub car: &'a FullGroundEffectCar,
    /// Speed (m/s).
    pub speed: f64,
    /// The aero lag at this speed (s).
    pub tau: Option<f64>,
    /// The state layout (the half-car's type: `actuator` is the first of four here).
    pub layout: Layout,
    corners: [(f64, f64); 4],
}

impl<'a> FullDynamics<'a> {
    /// The car at speed `v`.
    pub fn new(car: &'a FullGroundEffectCar, v: f64) -> Self {
        let tau = car.lag_time(v);
        let mut n = STATES;
        let aero = tau.map(|_| {
            n += 2;
            STATES
        });
        let actuator = car.car.actuator_bandwidth.map(|_| {
            n += 4;
            n - 4
        });
        Self {
            car,
            speed: v,
            tau,
            layout: Layout { n, aero, actuator },
            corners: car.car.corners(),
        }
    }

    /// The map.
    pub fn map(&self) -> &AeroMap {
        &self.car.map
    }

    /// Ride heights at the axles `[h_f, h_r]` (m) of the state `x`: the mean of each axle's
    /// corners, `h_a,0 + z + x_a·θ`.
    pub fn ride_heights(&self, x: &[f64]) -> [f64; 2] {
        let p = &self.car.car;
        [
            self.car.static_ride_height[0] + x[HEAVE] + p.l_f * x[PITCH],
            self.car.static_ride_height[1] + x[HEAVE] - p.l_r * x[PITCH],
        ]
    }

    /// Ride heights at the corners `[fl, fr, rl, rr]` (m) of the state `x`.
    pub fn corner_ride_heights(&self, x: &[f64]) -> [f64; 4] {
        [0, 1, 2, 3].map(|i| {
            let (cx, cy) = self.corners[i];
            self.car.static_ride_height[i / 2] + x[HEAVE] + cx * x[PITCH] + cy * x[ROLL]
        })
    }

    /// Commands clipped to the corners' force limits.
    pub fn clip(&self, u: [f64; 4]) -> [f64; 4] {
        let lim = self.car.car.force_limit;
        [0, 1, 2, 3].map(|i| match lim[i / 2] {
            Some(l) => u[i].clamp(-l, l),
            None => u[i],
        })
    }

    /// The actuator forces applied: the actual forces (lag states) or the clipped commands.
    pub fn actuator_forces(&self, x: &[f64], u: [f64; 4]) -> [f64; 4] {
        match self.layout.actuator {
            Some(k) => [x[k], x[k + 1], x[k + 2], x[k + 3]],
            None => self.clip(u),
        }
    }

    /// The downforce per axle acting on the chassis (N) at `x` with flow `flow`.
    pub fn downforce(&self, x: &[f64], flow: FlowState) -> [f64; 2] {
        match self.layout.aero {
            Some(k) => [x[k], x[k + 1]],
            None => self
                .map()
                .force(self.ride_heights(x), self.speed, self.car.air_density, flow),
        }
    }

    /// `ẋ = f(x, u, w, ẇ)` (module docs): commands `u` per corner (N), road `w` under each
    /// wheel and its rate (m, m/s).
    pub fn rhs(&self, x: &[f64], u: [f64; 4], w: [f64; 4], w_rate: [f64; 4], flow: FlowState, dx: &mut [f64]) {
        let c = self.car;
        let p = &c.car;
        let xy = &self.corners;
        let body = |i: usize, k: usize| x[k] + xy[i].0 * x[k + 2] + xy[i].1 * x[k + 4];
        let s = [0, 1, 2, 3].map(|i| x[2 * i] - body(i, HEAVE));
        let sd = [0, 1, 2, 3].map(|i| x[2 * i + 1] - body(i, HEAVE + 1));
        let f_act = self.actuator_forces(x, u);
        let kb = c.bump_stop_stiffness;
        let mut pf = [0.0; 4];
        for i in 0..4 {
            let a = i / 2;
            let (l, r) = (2 * a, 2 * a + 1);
            let side = if i == l { 1.0 } else { -1.0 };
            let mut b = 0.0;
            if let Some(lim) = c.stroke_limit[a] {
                if s[i] > lim {
                    b = -kb * (s[i] - lim);
                } else if s[i] < -lim {
                    b = -kb * (s[i] + lim);
                }
            }
            pf[i] = f_act[i]
                - p.k_s[i] * s[i]
                - p.c_s[i] * sd[i]
                - side * p.k_arb[a] * (s[l] - s[r])
                - p.k_heave[a] / 4.0 * (s[l] + s[r])
                + b;
        }
        let hc = self.corner_ride_heights(x);
        let mut g = [0.0; 4];
        for i in 0..4 {
            if hc[i] < 0.0 {
                let hd = body(i, HEAVE + 1);
                g[i] = 0.5 * c.floor_contact_stiffness * (-hc[i]) + 0.5 * c.floor_contact_damping * (-hd).max(0.0);
            }
        }
        let h = self.ride_heights(x);
        let d = match self.layout.aero {
            Some(k) => [x[k], x[k + 1]],
            None => self.map().force(h, self.speed, c.air_density, flow),
        };
        for i in 0..4 {
            dx[2 * i] = x[2 * i + 1];
            dx[2 * i + 1] = (p.k_t[i] * (w[i] - x[2 * i]) + p.c_t[i] * (w_rate[i] - x[2 * i + 1]) + pf[i]) / p.m_u[i];
        }
        let (mut fz, mut my, mut mx) = (0.0, 0.0, 0.0);
        for i in 0..4 {
            let f = g[i] - pf[i];
            fz += f;
            my += xy[i].0 * f;
            mx += xy[i].1 * f;
        }
        dx[HEAVE] = x[HEAVE + 1];
        dx[HEAVE + 1] = (fz - (d[0] + d[1])) / p.m_s;
        dx[PITCH] = x[PITCH + 1];
        dx[PITCH + 1] = (my - (p.l_f * d[0] - p.l_r * d[1])) / p.i_pitch;
        dx[ROLL] = x[ROLL + 1];
        dx[ROLL + 1] = mx / p.i_roll;
        if let (Some(k), Some(tau)) = (self.layout.aero, self.tau) {
            let qs = self.map().force(h, self.speed, c.air_density, flow);
            dx[k] = (qs[0] - x[k]) / tau;
            dx[k + 1] = (qs[1] - x[k + 1]) / tau;
        }
        if let (Some(k), Some(bw)) = (self.layout.actuator, p.actuator_bandwidth) {
            let uc = self.clip(u);
            for i in 0..4 {
                dx[k + i] = bw * (uc[i] - x[k + i]);
            }
        }
    }
}
