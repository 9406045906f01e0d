//! The non-linear half-car on an aero map: the equations of motion with the map's downforce,
//! its lag and stall hysteresis, bump stops, the floor's contact with the track and actuator
//! force limits.
//!
//! States, in the order of the linear model ([`super::linearise`]): the paper's `x1 … x8`
//! (perturbations from rest at V = 0; [`crate::halfcar`]), then the lagged downforce
//! `D_f, D_r` (N, when the map has a lag), then the actual actuator forces (when the car has
//! an actuator bandwidth). With the ride heights at the axles from the mean track plane
//! `h_f = h_f,0 + z + l_f·θ`, `h_r = h_r,0 + z − l_r·θ` and the strokes
//! `s_f = x1 − (z + l_f·θ)`, `s_r = x5 − (z − l_r·θ)`:
//!
//! ```text
//! P_i   = F_i − k_s,i·s_i − c_s,i·ṡ_i + B_i(s_i)                (actuator convention, as (9)–(16))
//! m_u,i·ẍ_u,i = k_t,i·(w_i − x_u,i) + c_t,i·(ẇ_i − ẋ_u,i) + P_i
//! m_2·z̈ = −(P_f + P_r) − (D_f + D_r) + G_f + G_r
//! I·θ̈   = −l_f·P_f + l_r·P_r − l_f·D_f + l_r·D_r + l_f·G_f − l_r·G_r
//! τ·Ḋ_i = D_qs,i(h_f, h_r, V, flow) − D_i                      (or D_i = D_qs,i without lag)
//! ```
//!
//! with `F_i` the actuator force clipped to its limit (behind its first-order lag when the car
//! has one), `B_i(s) = −k_b·(s − s_max)` beyond `+s_max` and `−k_b·(s + s_max)` beyond `−s_max`
//! (bump stops), `G_i = k_c·(−h_i) + c_c·max(−ḣ_i, 0)` while `h_i < 0` (the skid block on the
//! track). Gravity and the static preloads balance at rest and cancel from these equations.
//! The flow state changes between steps by the map's hysteresis rule ([`AeroMap::next_flow`]).

use super::car::GroundEffectCar;
use super::map::{AeroMap, FlowState};

/// Index of the lagged-downforce states, if any, and of the actuator states, if any.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Number of states.
    pub n: usize,
    /// First lagged-downforce state (`D_f`), when the map lags at this speed.
    pub aero: Option<usize>,
    /// First actuator-force state, when the actuators have a bandwidth.
    pub actuator: Option<usize>,
}

/// The non-linear car at one speed.
#[derive(Clone, Debug)]
pub struct Dynamics<'a> {
    /// The car.
    pub car: &'a GroundEffectCar,
    /// Speed (m/s).
    pub speed: f64,
    /// The aero lag at this speed (s).
    pub tau: Option<f64>,
    /// The state layout.
    pub layout: Layout,
    /// Whether the aero ride heights are measured to the track under each axle
    /// (`h_i − w_i`, [`super::linearise::RideHeightReference::LocalTrack`]) instead of the mean
    /// plane (the default, the paper's); the floor's contact with the track follows the same choice.
    pub local_track: bool,
    /// `1/m_f, 1/m_2, 1/m_r, 1/I, 1/τ` (0 without lag), precomputed for the right-hand side.
    inv: [f64; 5],
    /// The analytic floor and its dynamic-pressure factor at this speed, when the map is one
    /// (the same product [`AeroMap::force`] forms, taken once).
    floor: Option<(&'a super::floor::GroundEffectFloor, f64)>,
}

impl<'a> Dynamics<'a> {
    /// The car at speed `v`.
    pub fn new(car: &'a GroundEffectCar, v: f64) -> Self {
        let tau = car.lag_time(v);
        let mut n = 8;
        let aero = tau.map(|_| {
            n += 2;
            8
        });
        let actuator = car.car.actuator_bandwidth.map(|_| {
            n += 2;
            n - 2
        });
        let p = &car.car;
        Self {
            car,
            speed: v,
            tau,
            layout: Layout { n, aero, actuator },
            local_track: false,
            inv: [
                1.0 / p.m_f,
                1.0 / p.m_2,
                1.0 / p.m_r,
                1.0 / p.inertia,
                tau.map_or(0.0, |t| 1.0 / t),
            ],
            floor: match &car.map {
                AeroMap::Floor(f) => Some((f, car.map.reference().scale(v, car.air_density))),
                _ => None,
            },
        }
    }

    /// The quasi-steady downforce at the ride heights `h` ([`AeroMap::force`] at this speed).
    fn quasi_steady(&self, h: [f64; 2], flow: FlowState) -> [f64; 2] {
        match self.floor {
            Some((f, s)) => {
                let d = f.force(h, flow == FlowState::Stalled);
                [d[0] * s, d[1] * s]
            }
            None => self.map().force(h, self.speed, self.car.air_density, flow),
        }
    }

    /// The map.
    pub fn map(&self) -> &AeroMap {
        &self.car.map
    }

    /// Ride heights at the axles `[h_f, h_r]` (m) of the state `x`.
    pub fn ride_heights(&self, x: &[f64]) -> [f64; 2] {
        let p = &self.car.car;
        [
            self.car.static_ride_height[0] + x[2] + p.l_f * x[6],
            self.car.static_ride_height[1] + x[2] - p.l_r * x[6],
        ]
    }

    /// The actuator forces applied: the actual forces (lag states) or the clipped commands.
    pub fn actuator_forces(&self, x: &[f64], u: [f64; 2]) -> [f64; 2] {
        match self.layout.actuator {
            Some(k) => [x[k], x[k + 1]],
            None => self.clip(u),
        }
    }

    /// Commands clipped to the car's force limits.
    pub fn clip(&self, u: [f64; 2]) -> [f64; 2] {
        let lim = &self.car.car.force_limit;
        let one = |u: f64, l: Option<f64>| match l {
            Some(l) => u.clamp(-l, l),
            None => u,
        };
        [one(u[0], lim[0]), one(u[1], lim[1])]
    }

    /// The downforce acting on the chassis (N) at `x` with flow `flow`.
    pub fn downforce(&self, x: &[f64], flow: FlowState) -> [f64; 2] {
        match self.layout.aero {
            Some(k) => [x[k], x[k + 1]],
            None => self
                .map()
                .force(self.ride_heights(x), self.speed, self.car.air_density, flow),
        }
    }

    /// `ẋ = f(x, u, w, ẇ)` (module docs): commands `u` (N), road `w` and its rate (m, m/s).
    /// The floor sees the same road under each axle when [`Self::local_track`] is set, the
    /// mean plane otherwise ([`Self::rhs_tracks`] with `w_floor = w` or 0).
    pub fn rhs(&self, x: &[f64], u: [f64; 2], w: [f64; 2], w_rate: [f64; 2], flow: FlowState, dx: &mut [f64]) {
        let (wf, wf_rate) = if self.local_track {
            (w, w_rate)
        } else {
            ([0.0; 2], [0.0; 2])
        };
        self.rhs_tracks(x, u, [w, w_rate], [wf, wf_rate], flow, dx);
    }

    /// `ẋ = f(x, u, w, ẇ)` with the track the tyres roll on, `tyre = [w, ẇ]`, apart from the
    /// track the floor sees at each axle, `floor = [w_a, ẇ_a]` (m, m/s): the aero ride heights
    /// and the floor's contact are `h_i − w_a,i` (the local track, e.g. averaged over the
    /// floor's length; zero: the mean plane).
    pub fn rhs_tracks(
        &self,
        x: &[f64],
        u: [f64; 2],
        tyre: [[f64; 2]; 2],
        floor: [[f64; 2]; 2],
        flow: FlowState,
        dx: &mut [f64],
    ) {
        let [w, w_rate] = tyre;
        let c = self.car;
        let p = &c.car;
        let (lf, lr) = (p.l_f, p.l_r);
        // The paper's eight states by pattern (no bounds check in what follows).
        let [x0, x1, x2, x3, x4, x5, x6, x7, ..] = *x else {
            return;
        };
        let s = [x0 - (x2 + lf * x6), x4 - (x2 - lr * x6)];
        let sd = [x1 - (x3 + lf * x7), x5 - (x3 - lr * x7)];
        let f_act = self.actuator_forces(x, u);
        let k_s = [p.k_sf, p.k_sr];
        let c_s = [p.c_sf, p.c_sr];
        let kb = p.bump_stop_stiffness.unwrap_or(10.0 * p.k_f);
        let mut pf = [0.0; 2];
        for i in 0..2 {
            let mut b = 0.0;
            if let Some(lim) = p.stroke_limit[i] {
                if s[i] > lim {
                    b = -kb * (s[i] - lim);
                } else if s[i] < -lim {
                    b = -kb * (s[i] + lim);
                }
            }
            pf[i] = f_act[i] - k_s[i] * s[i] - c_s[i] * sd[i] + b;
        }
        let mut h = self.ride_heights(x);
        let mut hd = [x3 + lf * x7, x3 - lr * x7];
        for i in 0..2 {
            h[i] -= floor[0][i];
            hd[i] -= floor[1][i];
        }
        let mut g = [0.0; 2];
        for i in 0..2 {
            if h[i] < 0.0 {
                g[i] = c.floor_contact_stiffness * (-h[i]) + c.floor_contact_damping * (-hd[i]).max(0.0);
            }
        }
        let d = match self.layout.aero {
            Some(k) => [x[k], x[k + 1]],
            None => self.quasi_steady(h, flow),
        };
        let inv = &self.inv;
        let Some(dx8) = dx.get_mut(..8) else {
            return;
        };
        dx8.copy_from_slice(&[
            x1,
            (p.k_f * (w[0] - x0) + p.c_tf * (w_rate[0] - x1) + pf[0]) * inv[0],
            x3,
            (-(pf[0] + pf[1]) - (d[0] + d[1]) + g[0] + g[1]) * inv[1],
            x5,
            (p.k_r * (w[1] - x4) + p.c_tr * (w_rate[1] - x5) + pf[1]) * inv[2],
            x7,
            (-lf * pf[0] + lr * pf[1] - lf * d[0] + lr * d[1] + lf * g[0] - lr * g[1]) * inv[3],
        ]);
        if let Some(k) = self.layout.aero {
            let qs = self.quasi_steady(h, flow);
            dx[k] = (qs[0] - x[k]) * inv[4];
            dx[k + 1] = (qs[1] - x[k + 1]) * inv[4];
        }
        if let (Some(k), Some(bw)) = (self.layout.actuator, p.actuator_bandwidth) {
            let uc = self.clip(u);
            dx[k] = bw * (uc[0] - x[k]);
            dx[k + 1] = bw * (uc[1] - x[k + 1]);
        }
    }
}
