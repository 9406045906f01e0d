//! The full car: a rigid sprung mass in heave, pitch and roll on four unsprung masses, with
//! an actuator (and optional passive spring and damper) at each corner, anti-roll bars and
//! heave (third) springs per axle, the paper's aerodynamic negative spring at the centre of
//! pressure, and longitudinal and lateral acceleration as measured disturbances.
//!
//! # Coordinates and signs
//!
//! `x` forward from the c.g., `y` to the left, `z` up. Corners in the order FL, FR, RL, RR at
//! `(x, y) = (l_f, t_f/2), (l_f, −t_f/2), (−l_r, t_r/2), (−l_r, −t_r/2)`. Chassis heave `z`
//! (c.g., up positive), pitch `θ` (nose up positive), roll `φ` (left side up positive); a body
//! point at `(x, y)` moves by `z + x·θ + y·φ` (small angles). The suspension stroke at corner
//! `i` is `s_i = z_u,i − (z + x_i·θ + y_i·φ)` (bump positive), as the half-car's
//! ([`crate::halfcar::suspension_travel_rows`]).
//!
//! # Equations
//!
//! Forces between the wheel and the chassis, in the paper's actuator convention (on the
//! unsprung mass upward, on the chassis downward):
//!
//! ```text
//! F_tot,i = F_i − k_s,i·s_i − c_s,i·ṡ_i − k_arb,a·(s_L − s_R)·(±1) − (k_h,a/4)·(s_L + s_R)
//! ```
//!
//! with `a` the axle of corner `i`, `L`, `R` its left and right corners and `+1` on the left,
//! `−1` on the right (the bar resists the stroke difference: its roll stiffness is
//! `k_arb·t²`; the heave spring resists the mean stroke: in pure heave it adds `k_h` per axle,
//! in roll nothing). Then
//!
//! ```text
//! m_u,i·z̈_u,i = k_t,i·(w_i − z_u,i) + c_t,i·(ẇ_i − ż_u,i) + F_tot,i + F_geo,i
//! m_s·z̈       =  Σ_j k_a,j·z_j − Σ F_tot,i
//! I_θ·θ̈       =  Σ_j x_j·k_a,j·z_j − Σ x_i·F_tot,i + m_s·h·a_x
//! I_φ·φ̈       =             − Σ y_i·F_tot,i + m_s·(h − h_rc)·a_y
//! ```
//!
//! with the aero springs `k_a,j` (magnitudes of negative springs) at the body points `x_j` on
//! the centreline, displaced by `z_j = z + x_j·θ`: the paper's one spring `k_a` at the c.p.
//! (`x = −d`, `z_cp = z − d·θ`, `d = p_f − l_f`), or, where the car gives them, one per axle
//! (`k_a,f` at `x = l_f`, `k_a,r` at `x = −l_r`: a downforce that changes with the ride
//! height at each axle, the paper's c.p. spring being the special case of rank one;
//! [`FullCarParams::aero_springs`]),
//! `h` the c.g. height, `h_rc = h_rc,f + (h_rc,r − h_rc,f)·l_f/l` the roll axis under the
//! c.g. The accelerations are the car's (braking `a_x < 0`, a left turn `a_y > 0`): the
//! inertial forces at the c.g. pitch the nose down under braking and roll the car onto its
//! outside wheels. The part of the lateral load transfer the links carry (roll centres above
//! the ground) goes straight to the wheels: `F_geo = ±m_s·(l_{r|f}/l)·a_y·h_rc,a / t_a` on the
//! left (+) and right (−) wheel of each axle. Anti-pitch geometry (`anti`, anti-dive and
//! anti-squat) likewise lets the links carry a fraction `anti_a` of each axle's longitudinal
//! transfer `ΔF_f = −m_s·h·a_x/l`, `ΔF_r = +m_s·h·a_x/l`: a force `−anti_a·ΔF_a/2` between
//! each wheel of the axle and the body (in the actuator's convention), so that with
//! `anti = 1` no spring deflects and the body pitches only on its tyres; the same fraction
//! whatever the sign of `a_x` (a linear model). The unsprung masses' own load transfer is left
//! out (their c.g. at the ground). The paper's half-car is this model driven symmetrically:
//! [`FullCarParams::from_half_car`] gives each corner half of an axle's mass, tyre and
//! passive elements.
//!
//! States (14): `zu_fl, vu_fl, zu_fr, vu_fr, zu_rl, vu_rl, zu_rr, vu_rr, heave, heave_rate,
//! pitch, pitch_rate, roll, roll_rate`. Inputs: `F_fl, F_fr, F_rl, F_rr` (N). Disturbances:
//! `w_fl, w_fr, w_rl, w_rr` (road height under each wheel, m), `a_x`, `a_y` (m/s²).
//! Outputs: `CPDP`, `pitch`, `roll`, `heave`, `warp` (the diagonal difference of the
//! suspension strokes `s_fl − s_fr − s_rl + s_rr`: the rigid chassis's own corners cannot
//! warp), the ride heights at the four corners and at the front and rear axle centreline
//! (chassis displacement there, from the mean track plane as the paper's CPDP).

use crate::VehicleError;
use crate::car::HalfCarParams;
use crate::halfcar::with_actuator_lag;
use rideheight_control::{Mat, Signal, StateSpace};
use serde::Serialize;

/// The corners, in the order of every per-corner array.
pub const CORNERS: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// Number of states of the full car without actuator lag.
pub const STATES: usize = 14;

/// Parameters of the full car. All SI; per-corner arrays in the order of [`CORNERS`],
/// per-axle arrays `[front, rear]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FullCarParams {
    /// A name for reports.
    pub name: String,
    /// Forward speed (m/s); `k_a` is the value at this speed.
    pub speed: f64,
    /// Sprung (chassis) mass (kg).
    pub m_s: f64,
    /// Chassis pitch inertia about the c.g. (kg·m²).
    pub i_pitch: f64,
    /// Chassis roll inertia about the c.g. (kg·m²).
    pub i_roll: f64,
    /// Centre of gravity to front axle (m).
    pub l_f: f64,
    /// Centre of gravity to rear axle (m).
    pub l_r: f64,
    /// Centre of pressure to front axle (m).
    pub p_f: f64,
    /// Centre of pressure to rear axle (m).
    pub p_r: f64,
    /// Track widths `[front, rear]` (m).
    pub track: [f64; 2],
    /// Height of the c.g. above the ground (m).
    pub h_cg: f64,
    /// Roll-centre heights `[front, rear]` (m; 0: every roll moment through the suspension).
    pub h_rc: [f64; 2],
    /// Anti-pitch geometry `[front, rear]`: the fraction of each axle's longitudinal load
    /// transfer the suspension links carry straight to the wheels (anti-dive at the front
    /// under braking, anti-squat at the rear under traction; 0: all through the springs). The
    /// linear model applies the same fraction whatever the sign of `a_x`.
    pub anti: [f64; 2],
    /// Unsprung mass per corner (kg).
    pub m_u: [f64; 4],
    /// Tyre stiffness per corner (N/m).
    pub k_t: [f64; 4],
    /// Tyre damping per corner (N·s/m).
    pub c_t: [f64; 4],
    /// Passive spring in parallel with each actuator (N/m).
    pub k_s: [f64; 4],
    /// Passive damper in parallel with each actuator (N·s/m).
    pub c_s: [f64; 4],
    /// Anti-roll bar per axle, as the force at each wheel per metre of left–right stroke
    /// difference (N/m); roll stiffness `k_arb·t²` (N·m/rad).
    pub k_arb: [f64; 2],
    /// Heave (third) spring per axle: the force per metre of the axle's mean stroke (N/m).
    pub k_heave: [f64; 2],
    /// Magnitude of the aerodynamic negative spring at the c.p. (N/m); with [`Self::k_a_axle`]
    /// the sum of the two.
    pub k_a: f64,
    /// The aerodynamic negative spring per axle `[front, rear]` (N/m, magnitudes), acting at
    /// the axles instead of `k_a` at the c.p., where the car gives them.
    pub k_a_axle: Option<[f64; 2]>,
    /// Road shaping-filter pole (rad/s): each wheel track `ẇ = −road_pole·w + r`.
    pub road_pole: f64,
    /// Pole of the measured accelerations' disturbance model (rad/s): `ȧ = −accel_pole·a + r`.
    pub accel_pole: f64,
    /// Actuator bandwidth (rad/s), if the actuators are not ideal (first-order lag per corner).
    pub actuator_bandwidth: Option<f64>,
    /// Static ride height of the floor at the c.p. (m), if known.
    pub ride_height: Option<f64>,
    /// The largest force of each corner's actuator `[front corners, rear corners]` (N), where
    /// known: the exported controller's clamp.
    pub force_limit: [Option<f64>; 2],
}

/// What a full car adds to a half-car: the lateral geometry and the roll elements.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RollGeometry {
    /// Track widths `[front, rear]` (m).
    pub track: [f64; 2],
    /// Roll inertia about the c.g. (kg·m²).
    pub i_roll: f64,
    /// c.g. height (m).
    pub h_cg: f64,
    /// Roll-centre heights `[front, rear]` (m).
    pub h_rc: [f64; 2],
    /// Anti-roll bars `[front, rear]` (N/m at the wheel per metre of stroke difference).
    pub k_arb: [f64; 2],
    /// Heave springs `[front, rear]` (N/m).
    pub k_heave: [f64; 2],
    /// Pole of the acceleration disturbance model (rad/s).
    pub accel_pole: f64,
}

/// Where the built-in full cars' values come from.
pub const MARCH_83C_FULL_SOURCES: &str = "Values and where they come from:
  masses, pitch inertia, wheelbase, c.p., k_f, k_r, k_a, 200 mph: Metz & Maddock (1986), section 2,
    each corner carrying half of the paper's per-axle mass, tyre and suspension values
  track = 68 in front, 64 in rear: ASSUMPTION, of the order of 1983 CART cars (the paper gives none)
  i_roll = 160 kg*m^2: ASSUMPTION, the sprung mass at a roll radius of gyration of 0.5 m
  h_cg = 0.30 m: ASSUMPTION, typical of ground-effect cars of the period
  h_rc = 0 front and rear: ASSUMPTION (every roll moment through the suspension, as the
    paper's actuators carry every load)
  k_arb = 0, k_heave = 0: the paper's car has ideal actuators and nothing else
  accel_pole = 1 rad/s: ASSUMPTION, lap accelerations that change over about a second";

impl RollGeometry {
    /// The assumed roll geometry of the built-in March 83C full cars
    /// ([`MARCH_83C_FULL_SOURCES`]).
    pub fn march_83c() -> Self {
        let inch = 0.0254;
        Self {
            track: [68.0 * inch, 64.0 * inch],
            i_roll: 160.0,
            h_cg: 0.30,
            h_rc: [0.0, 0.0],
            k_arb: [0.0, 0.0],
            k_heave: [0.0, 0.0],
            accel_pole: 1.0,
        }
    }
}

impl FullCarParams {
    /// The full car of a half-car: each corner gets half of its axle's unsprung mass, tyre
    /// stiffness and damping and passive spring and damper (the half-car's values are per
    /// axle), the chassis the half-car's mass, pitch inertia and geometry, and `g` the rest.
    /// Driven symmetrically (the same road left and right, no lateral acceleration) it moves
    /// as the half-car: with per-corner forces `F_fl = F_fr = F_f/2`.
    pub fn from_half_car(p: &HalfCarParams, g: &RollGeometry) -> Result<Self, VehicleError> {
        let half = |f: f64, r: f64| [f / 2.0, f / 2.0, r / 2.0, r / 2.0];
        let car = Self {
            name: format!("{} (full car)", p.name),
            speed: p.speed,
            m_s: p.m_2,
            i_pitch: p.inertia,
            i_roll: g.i_roll,
            l_f: p.l_f,
            l_r: p.l_r,
            p_f: p.p_f,
            p_r: p.p_r,
            track: g.track,
            h_cg: g.h_cg,
            h_rc: g.h_rc,
            anti: [0.0, 0.0],
            m_u: half(p.m_f, p.m_r),
            k_t: half(p.k_f, p.k_r),
            c_t: half(p.c_tf, p.c_tr),
            k_s: half(p.k_sf, p.k_sr),
            c_s: half(p.c_sf, p.c_sr),
            k_arb: g.k_arb,
            k_heave: g.k_heave,
            k_a: p.k_a,
            k_a_axle: None,
            road_pole: p.road_pole,
            accel_pole: g.accel_pole,
            actuator_bandwidth: p.actuator_bandwidth,
            ride_height: p.ride_height,
            // Each corner carries half its axle's force.
            force_limit: [p.force_limit[0].map(|f| f / 2.0), p.force_limit[1].map(|f| f / 2.0)],
        };
        car.check()?;
        Ok(car)
    }

    /// The names of the built-in full cars (without `builtin:`).
    pub const BUILTIN: &'static [&'static str] = &["march-83c-full", "march-83c-active-full"];

    /// The car at another forward speed `v` (m/s): the aero stiffness scales with dynamic
    /// pressure, `k_a(V) = k_a·(V/V_ref)²` with `V_ref` the car's `speed`, as the half-car's
    /// [`HalfCarParams::at_speed`]; everything else is unchanged.
    pub fn at_speed(&self, v: f64) -> Result<Self, VehicleError> {
        if !(v > 0.0 && v.is_finite()) {
            return Err(VehicleError::BadValue {
                key: "speed".into(),
                value: format!("{v} m/s"),
                allowed: "a speed greater than zero".into(),
            });
        }
        let mut p = self.clone();
        let scale = (v / self.speed).powi(2);
        p.k_a = self.k_a * scale;
        p.k_a_axle = self.k_a_axle.map(|k| [k[0] * scale, k[1] * scale]);
        p.speed = v;
        p.check()?;
        Ok(p)
    }

    /// The aero springs `(k_a,j, x_j)`: magnitude (N/m) and body position ahead of the c.g.
    /// (m) on the centreline (module docs).
    pub fn aero_springs(&self) -> Vec<(f64, f64)> {
        match self.k_a_axle {
            Some([f, r]) => vec![(f, self.l_f), (r, -self.l_r)],
            None => vec![(self.k_a, -self.d())],
        }
    }

    /// Values far beyond any road vehicle's are refused by name before they reach a solver
    /// (where `m_s = 1e300` or `i_roll = 1e-12` would fail as an ill-conditioned equation,
    /// naming no key). The ranges are wide: every race or road car lies well inside them.
    fn check_plausible(&self) -> Result<(), VehicleError> {
        let mut checks: Vec<(String, f64, f64, f64, &str)> = vec![
            ("speed".into(), self.speed, 0.0, 200.0, "m/s"),
            ("m_s".into(), self.m_s, 1.0, 1e5, "kg"),
            ("i_pitch".into(), self.i_pitch, 1e-2, 1e7, "kg·m²"),
            ("i_roll".into(), self.i_roll, 1e-2, 1e7, "kg·m²"),
            ("l_f".into(), self.l_f, 0.0, 50.0, "m"),
            ("l_r".into(), self.l_r, 0.0, 50.0, "m"),
            ("p_f".into(), self.p_f, 0.0, 50.0, "m"),
            ("p_r".into(), self.p_r, 0.0, 50.0, "m"),
            ("track_front".into(), self.track[0], 0.0, 10.0, "m"),
            ("track_rear".into(), self.track[1], 0.0, 10.0, "m"),
            ("h_cg".into(), self.h_cg, 0.0, 10.0, "m"),
            ("k_a".into(), self.k_a, 0.0, 1e10, "N/m"),
            ("road_pole".into(), self.road_pole, 0.0, 1e6, "rad/s"),
            ("accel_pole".into(), self.accel_pole, 0.0, 1e6, "rad/s"),
        ];
        for (a, axle) in ["front", "rear"].iter().enumerate() {
            checks.push((format!("h_rc_{axle}"), self.h_rc[a], 0.0, 10.0, "m"));
            checks.push((format!("k_arb_{axle}"), self.k_arb[a], 0.0, 1e10, "N/m"));
            checks.push((format!("k_heave_{axle}"), self.k_heave[a], 0.0, 1e10, "N/m"));
            if let Some(k) = self.k_a_axle {
                checks.push((format!("k_a_{axle}"), k[a], 0.0, 1e10, "N/m"));
            }
        }
        for (i, c) in CORNERS.iter().enumerate() {
            checks.push((format!("m_u_{c}"), self.m_u[i], 0.1, 1e4, "kg"));
            checks.push((format!("k_t_{c}"), self.k_t[i], 1.0, 1e10, "N/m"));
            checks.push((format!("k_s_{c}"), self.k_s[i], 0.0, 1e10, "N/m"));
            checks.push((format!("c_t_{c}"), self.c_t[i], 0.0, 1e8, "N·s/m"));
            checks.push((format!("c_s_{c}"), self.c_s[i], 0.0, 1e8, "N·s/m"));
        }
        if let Some(bw) = self.actuator_bandwidth {
            checks.push(("actuator_bandwidth".into(), bw, 0.0, 1e6, "rad/s"));
        }
        if let Some(h) = self.ride_height {
            checks.push(("ride_height".into(), h, 0.0, 1.0, "m"));
        }
        for (a, axle) in ["front", "rear"].iter().enumerate() {
            if let Some(f) = self.force_limit[a] {
                if !(f > 0.0) {
                    return Err(VehicleError::BadValue {
                        key: format!("force_limit_{axle}"),
                        value: format!("{f} N"),
                        allowed: "a force greater than zero".into(),
                    });
                }
                checks.push((format!("force_limit_{axle}"), f, 0.0, 1e7, "N"));
            }
        }
        for (key, v, lo, hi, unit) in checks {
            if !(v >= lo && v <= hi) {
                return Err(VehicleError::BadValue {
                    key,
                    value: format!("{v:e} {unit}"),
                    allowed: format!("a value from {lo:e} to {hi:e} {unit} (far beyond any road vehicle otherwise)"),
                });
            }
        }
        Ok(())
    }

    /// The built-in full cars by name: `march-83c-full` (the paper's car on four corners) and
    /// `march-83c-active-full` (the second built-in car on four corners), with the roll
    /// geometry of [`RollGeometry::march_83c`].
    pub fn builtin(name: &str) -> Result<Self, VehicleError> {
        let half = match name {
            "march-83c-full" => HalfCarParams::march_83c(),
            "march-83c-active-full" => HalfCarParams::march_83c_active(),
            other => {
                return Err(VehicleError::BadValue {
                    key: "car".into(),
                    value: format!("builtin:{other}"),
                    allowed: "a built-in full car: builtin:march-83c-full or builtin:march-83c-active-full".into(),
                });
            }
        };
        Self::from_half_car(&half, &RollGeometry::march_83c())
    }

    /// `d = p_f − l_f`: how far the c.p. lies behind the c.g. (m).
    pub fn d(&self) -> f64 {
        self.p_f - self.l_f
    }

    /// Wheelbase `l_f + l_r` (m).
    pub fn wheelbase(&self) -> f64 {
        self.l_f + self.l_r
    }

    /// The corners' positions `(x, y)` from the c.g. (m), in the order of [`CORNERS`].
    pub fn corners(&self) -> [(f64, f64); 4] {
        let [tf, tr] = self.track;
        [
            (self.l_f, tf / 2.0),
            (self.l_f, -tf / 2.0),
            (-self.l_r, tr / 2.0),
            (-self.l_r, -tr / 2.0),
        ]
    }

    /// Height of the roll axis under the c.g. (m).
    pub fn roll_axis_height(&self) -> f64 {
        self.h_rc[0] + (self.h_rc[1] - self.h_rc[0]) * self.l_f / self.wheelbase()
    }

    /// Checks every value: masses, inertias, tracks and the geometry positive and finite,
    /// stiffnesses and damping non-negative, `p_f + p_r = l_f + l_r`. A track of zero would
    /// make the roll equations singular; it is refused by name.
    pub fn check(&self) -> Result<(), VehicleError> {
        let bad = |key: &str, v: f64, allowed: &str| {
            Err(VehicleError::BadValue {
                key: key.into(),
                value: format!("{v}"),
                allowed: allowed.into(),
            })
        };
        let positive = [
            ("speed", self.speed),
            ("m_s", self.m_s),
            ("i_pitch", self.i_pitch),
            ("i_roll", self.i_roll),
            ("l_f", self.l_f),
            ("l_r", self.l_r),
            ("p_f", self.p_f),
            ("p_r", self.p_r),
            ("track_front", self.track[0]),
            ("track_rear", self.track[1]),
            ("road_pole", self.road_pole),
            ("accel_pole", self.accel_pole),
        ];
        for (k, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                let why = if k.starts_with("track") {
                    "a track width greater than zero (a car with no track cannot roll: its roll equations would be singular)"
                } else {
                    "a finite value greater than zero"
                };
                return bad(k, v, why);
            }
        }
        for (i, c) in CORNERS.iter().enumerate() {
            if !(self.m_u[i] > 0.0 && self.m_u[i].is_finite()) {
                return bad(&format!("m_u_{c}"), self.m_u[i], "a finite mass greater than zero");
            }
            if !(self.k_t[i] > 0.0 && self.k_t[i].is_finite()) {
                return bad(&format!("k_t_{c}"), self.k_t[i], "a finite stiffness greater than zero");
            }
            for (k, v) in [("c_t", self.c_t[i]), ("k_s", self.k_s[i]), ("c_s", self.c_s[i])] {
                if !(v >= 0.0 && v.is_finite()) {
                    return bad(&format!("{k}_{c}"), v, "a finite value, zero or more");
                }
            }
        }
        for (a, axle) in ["front", "rear"].iter().enumerate() {
            for (k, v) in [
                ("k_arb", self.k_arb[a]),
                ("k_heave", self.k_heave[a]),
                ("h_rc", self.h_rc[a]),
            ] {
                if !(v >= 0.0 && v.is_finite()) {
                    return bad(&format!("{k}_{axle}"), v, "a finite value, zero or more");
                }
            }
            if !(0.0..=1.0).contains(&self.anti[a]) {
                return bad(&format!("anti_{axle}"), self.anti[a], "a fraction from 0 to 1");
            }
        }
        if !(self.h_cg >= 0.0 && self.h_cg.is_finite()) {
            return bad("h_cg", self.h_cg, "a finite height, zero or more");
        }
        if !(self.k_a >= 0.0 && self.k_a.is_finite()) {
            return bad(
                "k_a",
                self.k_a,
                "a finite stiffness, zero or more (the magnitude of the negative spring)",
            );
        }
        if let Some(k) = self.k_a_axle {
            for (v, key) in k.iter().zip(["k_a_front", "k_a_rear"]) {
                if !(*v >= 0.0 && v.is_finite()) {
                    return bad(
                        key,
                        *v,
                        "a finite stiffness, zero or more (the magnitude of the negative spring)",
                    );
                }
            }
        }
        if let Some(bw) = self.actuator_bandwidth
            && !(bw > 0.0 && bw.is_finite())
        {
            return bad("actuator_bandwidth", bw, "a finite bandwidth greater than zero");
        }
        self.check_plausible()?;
        let (wb1, wb2) = (self.p_f + self.p_r, self.wheelbase());
        if (wb1 - wb2).abs() > 1e-6 * wb2.max(wb1) {
            return Err(VehicleError::Inconsistent {
                detail: format!("p_f + p_r = {wb1:.4} m but l_f + l_r = {wb2:.4} m; both must equal the wheelbase"),
            });
        }
        Ok(())
    }
}

/// The named states of the full car (without actuator lag).
pub fn states() -> Vec<Signal> {
    let mut s = Vec::with_capacity(STATES);
    for (c, name) in CORNERS
        .iter()
        .zip(["front left", "front right", "rear left", "rear right"])
    {
        s.push(Signal::new(
            &format!("zu_{c}"),
            "m",
            &format!("{name} unsprung mass displacement"),
        ));
        s.push(Signal::new(
            &format!("vu_{c}"),
            "m/s",
            &format!("{name} unsprung mass velocity"),
        ));
    }
    s.push(Signal::new("heave", "m", "chassis c.g. vertical displacement").on_chassis());
    s.push(Signal::new("heave_rate", "m/s", "chassis c.g. vertical velocity").on_chassis());
    s.push(Signal::new("pitch", "rad", "chassis pitch angle (nose up positive)").on_chassis());
    s.push(Signal::new("pitch_rate", "rad/s", "chassis pitch rate").on_chassis());
    s.push(Signal::new("roll", "rad", "chassis roll angle (left side up positive)").on_chassis());
    s.push(Signal::new("roll_rate", "rad/s", "chassis roll rate").on_chassis());
    s
}

/// Index of the chassis states heave, pitch and roll (their rates follow each).
const HEAVE: usize = 8;
const PITCH: usize = 10;
const ROLL: usize = 12;

/// The body displacement at `(x, y)` as a row over the 14 states: `z + x·θ + y·φ`.
fn body_point(x: f64, y: f64) -> Mat {
    let mut r = Mat::zeros(1, STATES);
    r[(0, HEAVE)] = 1.0;
    r[(0, PITCH)] = x;
    r[(0, ROLL)] = y;
    r
}

/// The row over the 14 states that picks state `k`.
fn unit_row(k: usize) -> Mat {
    let mut r = Mat::zeros(1, STATES);
    r[(0, k)] = 1.0;
    r
}

/// The suspension strokes `s_i = z_u,i − (z + x_i·θ + y_i·φ)` as rows over the 14 states
/// (one row per corner), and their rates.
pub fn stroke_rows(p: &FullCarParams) -> (Mat, Mat) {
    let mut s = Mat::zeros(4, STATES);
    let mut v = Mat::zeros(4, STATES);
    for (i, &(x, y)) in p.corners().iter().enumerate() {
        let b = body_point(x, y);
        for j in 0..STATES {
            s[(i, j)] = -b[(0, j)];
        }
        s[(i, 2 * i)] += 1.0;
    }
    // The rates: each displacement's column moves to its rate's.
    for i in 0..4 {
        for j in (0..STATES).step_by(2) {
            v[(i, j + 1)] = s[(i, j)];
        }
    }
    (s, v)
}

/// The full-car model (module docs): states, inputs, disturbances and outputs named; with
/// `actuator_bandwidth` four more states (the applied forces) behind a first-order lag.
pub fn model(p: &FullCarParams) -> Result<StateSpace, VehicleError> {
    p.check()?;
    let n = STATES;
    let xy = p.corners();
    let (s, v) = stroke_rows(p);
    // Forces at each corner from the passive elements (rows over the states, per corner),
    // in the actuator's sign convention.
    let mut fp = Mat::zeros(4, n);
    for i in 0..4 {
        let a = i / 2;
        let (l, r) = (2 * a, 2 * a + 1);
        let side = if i == l { 1.0 } else { -1.0 };
        for j in 0..n {
            fp[(i, j)] = -p.k_s[i] * s[(i, j)]
                - p.c_s[i] * v[(i, j)]
                - side * p.k_arb[a] * (s[(l, j)] - s[(r, j)])
                - p.k_heave[a] / 4.0 * (s[(l, j)] + s[(r, j)]);
        }
    }
    let mut a = Mat::zeros(n, n);
    for k in (0..n).step_by(2) {
        a[(k, k + 1)] = 1.0;
    }
    let mut b = Mat::zeros(n, 4);
    let mut e = Mat::zeros(n, 6);
    let mut e_rate = Mat::zeros(n, 6);
    let d = p.d();
    let cp = body_point(-d, 0.0);
    // Unsprung masses.
    for i in 0..4 {
        let row = 2 * i + 1;
        let m = p.m_u[i];
        a[(row, 2 * i)] -= p.k_t[i] / m;
        a[(row, 2 * i + 1)] -= p.c_t[i] / m;
        for j in 0..n {
            a[(row, j)] += fp[(i, j)] / m;
        }
        b[(row, i)] = 1.0 / m;
        e[(row, i)] = p.k_t[i] / m;
        e_rate[(row, i)] = p.c_t[i] / m;
    }
    // Lateral load transfer through the roll centres, straight to the wheels.
    let l = p.wheelbase();
    for (axle, share) in [(0usize, p.l_r / l), (1, p.l_f / l)] {
        let f = p.m_s * share * p.h_rc[axle] / p.track[axle];
        e[(2 * (2 * axle) + 1, 5)] = f / p.m_u[2 * axle];
        e[(2 * (2 * axle + 1) + 1, 5)] = -f / p.m_u[2 * axle + 1];
    }
    // The chassis: heave, pitch, roll (force and moments of the corner forces, the aero
    // spring at the c.p., the inertial moments of the measured accelerations).
    let inertia = [p.m_s, p.i_pitch, p.i_roll];
    for (k, &dof) in [HEAVE, PITCH, ROLL].iter().enumerate() {
        let row = dof + 1;
        let arm = |i: usize| match k {
            0 => 1.0,
            1 => xy[i].0,
            _ => xy[i].1,
        };
        for i in 0..4 {
            for j in 0..n {
                a[(row, j)] -= arm(i) * fp[(i, j)] / inertia[k];
            }
            b[(row, i)] = -arm(i) / inertia[k];
        }
        for (ka, x) in p.aero_springs() {
            let arm = match k {
                0 => 1.0,
                1 => x,
                _ => 0.0,
            };
            let at = body_point(x, 0.0);
            for j in 0..n {
                a[(row, j)] += ka * arm * at[(0, j)] / inertia[k];
            }
        }
    }
    e[(PITCH + 1, 4)] = p.m_s * p.h_cg / p.i_pitch;
    // Anti-pitch geometry: the links carry `anti_a` of each axle's longitudinal transfer
    // (ΔF_front = −m_s·h·a_x/l, ΔF_rear = +m_s·h·a_x/l) between the body and the wheels, as a
    // force in the actuator's convention of −anti_a·ΔF_a/2 at each corner of the axle.
    for i in 0..4 {
        let a = i / 2;
        let transfer = if a == 0 {
            -p.m_s * p.h_cg / l
        } else {
            p.m_s * p.h_cg / l
        };
        let f = -p.anti[a] * transfer / 2.0;
        if f != 0.0 {
            e[(2 * i + 1, 4)] += f / p.m_u[i];
            let arms = [1.0, xy[i].0, xy[i].1];
            for (k, &dof) in [HEAVE, PITCH, ROLL].iter().enumerate() {
                e[(dof + 1, 4)] -= arms[k] * f / inertia[k];
            }
        }
    }
    e[(ROLL + 1, 5)] = p.m_s * (p.h_cg - p.roll_axis_height()) / p.i_roll;
    // Outputs.
    let mut c = Mat::zeros(11, n);
    let mut outputs = Vec::new();
    let mut put = |row: usize, r: &Mat, sig: Signal| {
        for j in 0..n {
            c[(row, j)] = r[(0, j)];
        }
        outputs.push(sig);
    };
    put(
        0,
        &cp,
        Signal::new("CPDP", "m", "centre-of-pressure displacement z − d·θ"),
    );
    put(1, &unit_row(PITCH), Signal::new("pitch", "rad", "pitch angle θ"));
    put(
        2,
        &unit_row(ROLL),
        Signal::new("roll", "rad", "roll angle φ (left side up positive)"),
    );
    put(
        3,
        &body_point(0.0, 0.0),
        Signal::new("heave", "m", "c.g. vertical displacement z"),
    );
    let mut warp = Mat::zeros(1, n);
    for (i, sign) in [1.0, -1.0, -1.0, 1.0].iter().enumerate() {
        for j in 0..n {
            warp[(0, j)] += sign * s[(i, j)];
        }
    }
    put(
        4,
        &warp,
        Signal::new("warp", "m", "stroke warp s_fl − s_fr − s_rl + s_rr"),
    );
    for (i, (cn, name)) in CORNERS
        .iter()
        .zip(["front left", "front right", "rear left", "rear right"])
        .enumerate()
    {
        put(
            5 + i,
            &body_point(xy[i].0, xy[i].1),
            Signal::new(
                &format!("ride_height_{cn}"),
                "m",
                &format!("chassis displacement at the {name} corner"),
            ),
        );
    }
    put(
        9,
        &body_point(p.l_f, 0.0),
        Signal::new(
            "ride_height_front",
            "m",
            "chassis displacement at the front axle, centreline",
        ),
    );
    put(
        10,
        &body_point(-p.l_r, 0.0),
        Signal::new(
            "ride_height_rear",
            "m",
            "chassis displacement at the rear axle, centreline",
        ),
    );
    let inputs = CORNERS
        .iter()
        .zip(["front left", "front right", "rear left", "rear right"])
        .map(|(cn, name)| Signal::new(&format!("F_{cn}"), "N", &format!("{name} actuator force")))
        .collect();
    let mut disturbances: Vec<Signal> = CORNERS
        .iter()
        .zip(["front left", "front right", "rear left", "rear right"])
        .map(|(cn, name)| Signal::new(&format!("w_{cn}"), "m", &format!("road height under the {name} wheel")))
        .collect();
    disturbances.push(Signal::new(
        "a_x",
        "m/s^2",
        "longitudinal acceleration (braking negative)",
    ));
    disturbances.push(Signal::new(
        "a_y",
        "m/s^2",
        "lateral acceleration (to the left positive)",
    ));
    let sys = StateSpace::new(a, b, e, e_rate, c, states(), inputs, disturbances, outputs).map_err(|e| {
        VehicleError::Inconsistent {
            detail: format!("the full-car model: {e}"),
        }
    })?;
    Ok(match p.actuator_bandwidth {
        Some(bw) => {
            // The applied forces behind the lag, named by their corner (the half-car's
            // builder numbers them x15…x18).
            let mut lagged = with_actuator_lag(&sys, bw);
            for (i, c) in CORNERS.iter().enumerate() {
                lagged.states[STATES + i].name = format!("F_{c}_actual");
            }
            lagged
        }
        None => sys,
    })
}

/// The disturbance model of the full car: each wheel track through the road filter
/// `−road_pole`, each measured acceleration through `−accel_pole` (6×6, diagonal).
pub fn disturbance_filter(p: &FullCarParams) -> Mat {
    let mut a = Mat::zeros(6, 6);
    for i in 0..4 {
        a[(i, i)] = -p.road_pole;
    }
    a[(4, 4)] = -p.accel_pole;
    a[(5, 5)] = -p.accel_pole;
    a
}

/// The symmetric motions of the full car as the half-car's: `T` (14×8) maps the half-car's
/// states `x1…x8` to the full car's (both front wheels at `x1`, both rear at `x5`, no roll),
/// `U` (4×2) its per-axle forces to per-corner ones (`F_fl = F_fr = F_f/2`). For a
/// symmetric car `A_full·T = T·A_half` and `B_full·U = T·B_half`.
pub fn symmetric_embedding() -> (Mat, Mat) {
    let mut t = Mat::zeros(STATES, 8);
    for (full, half) in [
        (0, 0),
        (1, 1),
        (2, 0),
        (3, 1),
        (4, 4),
        (5, 5),
        (6, 4),
        (7, 5),
        (HEAVE, 2),
        (HEAVE + 1, 3),
        (PITCH, 6),
        (PITCH + 1, 7),
    ] {
        t[(full, half)] = 1.0;
    }
    let mut u = Mat::zeros(4, 2);
    u[(0, 0)] = 0.5;
    u[(1, 0)] = 0.5;
    u[(2, 1)] = 0.5;
    u[(3, 1)] = 0.5;
    (t, u)
}
