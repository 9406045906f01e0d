//! The active car about a held ride-height set point: the set point held by the actuators,
//! the static force from the map as feedforward at the current speed, optional integral action
//! on the front and rear ride heights and the regulator acting on the deviations, within the
//! force limits; and the one closed loop every non-linear run of the aero platform uses
//! ([`Loop`]: constant speed, speed ramps, a lap's speed trace; smooth track or a road).
//!
//! # The control law
//!
//! With `x_ref(V)`, `u_ff(V)` the held trim at the current speed `V`
//! ([`rideheight_vehicle::aero::trim::trim_held`]: the chassis at the set point, the actuator
//! forces that balance the map's downforce there) or the passive trim (`u_ff = 0`), tabulated
//! over speed and interpolated linearly between the table's speeds:
//!
//! ```text
//! u = clip( u_ff(V) − F(V)·(x − x_ref(V)) − F_I(V)·ξ ),     ξ̇ = h − h_ref(V)
//! ```
//!
//! `h = (h_f, h_r)` the ride heights at the axles (to the track the floor sees), `ξ = (∫h_f,
//! ∫h_r)` the integrators (without integral action `F_I = 0` and ξ is not integrated),
//! `F(V)` fixed gains or gains scheduled on speed ([`super::schedule`]). The feedforward
//! table may come from another car than the simulated one (a controller whose map is wrong:
//! [`FeedforwardTable::new`] with the controller's car).
//!
//! Anti-windup: conditional integration (K. J. Åström and T. Hägglund, *Advanced PID
//! Control*, ISA 2006, §3.5): ξ is frozen over a step in which a command is at its force limit.
//!
//! # The augmented design (integral action)
//!
//! The linear model at the trim, `ẋ = A·x + B·u`, is augmented with the integrators of the
//! ride heights at the axles, `ξ̇ = C_h·x`, `C_h = [[1, l_f], [1, −l_r]]` on `(x3, x7)`:
//!
//! ```text
//! d/dt [x; ξ] = [[A, 0], [C_h, 0]]·[x; ξ] + [B; 0]·u,      y = [C·x; ξ]
//! ```
//!
//! and the LQR ((27), [`rideheight_control::design_lqr_feedforward`]) is designed on it with
//! Bryson's weights extended by the acceptable integrated error `h_max·T_I` on each of `∫h_f`,
//! `∫h_r` (`h_max` Bryson's acceptable c.p. ride height, `T_I` the user's integral time: an
//! error of `h_max` held for `T_I` costs as much as an error of `h_max`; a shorter `T_I`
//! weighs the integrators more). The gains `[F, F_I]` act on the states by name (`∫h_f`,
//! `∫h_r` are [`INTEGRATOR_STATES`]). The augmented pair is stabilisable when `C_h·A⁻¹·B` has
//! rank two: two actuators set heave and pitch, which the half-car's does. At a steady state
//! `ξ̇ = 0` gives `h = h_ref`: the integrators remove the steady ride-height error that a
//! wrong feedforward (a map error, a speed between the table's points) leaves, where the
//! regulator without them leaves `Δx = −(A − B·F)⁻¹·B·δu` for a force error `δu`
//! (B. D. O. Anderson and J. B. Moore, *Optimal Control: Linear Quadratic Methods*, 1990,
//! §10.2, the integral-action augmentation).

use super::AeroStudyError;
use super::schedule::Schedule;
use super::stability::{DesignModel, FixedGains, design_at};
use rideheight_control::{Mat, Signal, StateSpace, Weights, design_lqr_feedforward};
use rideheight_vehicle::aero::dynamics::Dynamics;
use rideheight_vehicle::aero::linearise::linearise;
use rideheight_vehicle::aero::trim::{Trim, held_start, trim_held};
use rideheight_vehicle::aero::{FlowState, GroundEffectCar};
use rideheight_vehicle::halfcar::road_filter;
use serde::Serialize;

/// The names of the integrator states of the augmented design (m·s).
pub const INTEGRATOR_STATES: [&str; 2] = ["∫h_f", "∫h_r"];

/// What the active car holds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Hold {
    /// The passive trim at each speed (no feedforward: the actuators only regulate).
    Trim,
    /// The static ride heights at rest, held at every speed.
    Rest,
    /// These ride heights `[front, rear]` at the axles (m).
    SetPoint([f64; 2]),
}

impl Hold {
    /// The set point on `car` (None: the passive trim).
    pub fn set_point(&self, car: &GroundEffectCar) -> Option<[f64; 2]> {
        match self {
            Hold::Trim => None,
            Hold::Rest => Some(car.static_ride_height),
            Hold::SetPoint(h) => Some(*h),
        }
    }

    /// A short label for pages and tables.
    pub fn label(&self, car: &GroundEffectCar) -> String {
        match self.set_point(car) {
            None => "the passive trim".into(),
            Some(h) => format!("{:.1} mm, {:.1} mm", h[0] * 1e3, h[1] * 1e3),
        }
    }
}

/// `car` without force limits (a feedforward beyond them is still computed, and clipped in
/// the loop).
fn unlimited(car: &GroundEffectCar) -> GroundEffectCar {
    let mut c = car.clone();
    c.car.force_limit = [None; 2];
    c
}

/// The held trim at `v` by continuation from rest in up to 2⁸ speed steps, forces unlimited.
pub fn held_trim(car: &GroundEffectCar, set_point: [f64; 2], v: f64) -> Result<Trim, AeroStudyError> {
    let c = unlimited(car);
    let pieces = (v / 5.0).ceil().clamp(1.0, 256.0) as usize;
    let mut start = [0.0; 4];
    let mut t = None;
    for k in 1..=pieces {
        let tk = trim_held(&c, v * k as f64 / pieces as f64, set_point, start)?;
        start = held_start(&tk);
        t = Some(tk);
    }
    t.ok_or_else(|| AeroStudyError::Unresolved("no held trim".into()))
}

/// The trim a design is made at: the held trim at `v` or the passive trim.
pub fn reference_trim(car: &GroundEffectCar, hold: Hold, v: f64) -> Result<Trim, AeroStudyError> {
    match hold.set_point(car) {
        Some(sp) => held_trim(car, sp, v),
        None => {
            let rest = rideheight_vehicle::aero::trim::trim(car, 0.0, [0.0; 2], [0.0; 4])?;
            super::trim::continue_to(car, &rest, v, [0.0; 2])
        }
    }
}

/// The linear model `sys` augmented with the integrators of the ride heights at the axles
/// (module docs): two states [`INTEGRATOR_STATES`] and two outputs, the same names.
pub fn augment_integrators(sys: &StateSpace, l_f: f64, l_r: f64) -> Result<StateSpace, AeroStudyError> {
    let n = sys.n();
    let (iz, ith) = (sys.state_index("x3")?, sys.state_index("x7")?);
    let na = n + 2;
    let mut a = Mat::zeros(na, na);
    a.view_mut((0, 0), (n, n)).copy_from(&sys.a);
    for (i, l) in [l_f, -l_r].iter().enumerate() {
        a[(n + i, iz)] = 1.0;
        a[(n + i, ith)] = *l;
    }
    let pad = |x: &Mat| {
        let mut o = Mat::zeros(na, x.ncols());
        o.view_mut((0, 0), (n, x.ncols())).copy_from(x);
        o
    };
    let p = sys.c.nrows();
    let mut c = Mat::zeros(p + 2, na);
    c.view_mut((0, 0), (p, n)).copy_from(&sys.c);
    c[(p, n)] = 1.0;
    c[(p + 1, n + 1)] = 1.0;
    let mut states = sys.states.clone();
    let mut outputs = sys.outputs.clone();
    for (nm, axle) in INTEGRATOR_STATES.iter().zip(["front", "rear"]) {
        let s = Signal::new(nm, "m*s", &format!("integral of the {axle} ride-height error"));
        states.push(s.clone());
        outputs.push(s);
    }
    let out = StateSpace {
        a,
        b: pad(&sys.b),
        e: pad(&sys.e),
        e_rate: pad(&sys.e_rate),
        c,
        states,
        inputs: sys.inputs.clone(),
        disturbances: sys.disturbances.clone(),
        outputs,
    };
    out.assert_consistent();
    Ok(out)
}

/// The LQR at trim `t` on `model` ([`design_at`]), with integral action when
/// `integral_time` is given (`T_I`, s: the augmented design of the module docs).
pub fn design(
    car: &GroundEffectCar,
    t: &Trim,
    bryson: [f64; 3],
    model: DesignModel,
    integral_time: Option<f64>,
) -> Result<FixedGains, AeroStudyError> {
    let Some(ti) = integral_time else {
        return design_at(car, t, bryson, model);
    };
    if !(ti > 0.0 && ti.is_finite()) {
        return Err(AeroStudyError::Invalid {
            what: "integral time".into(),
            value: format!("{ti} s"),
            allowed: "a finite time greater than 0".into(),
        });
    }
    let lin = linearise(car, t, model == DesignModel::Lagged);
    let aug = augment_integrators(&lin.sys, car.car.l_f, car.car.l_r)?;
    let hi = bryson[0] * ti;
    let w = Weights::bryson(&[bryson[0], bryson[1], hi, hi], &[bryson[2], bryson[2]])?;
    let reg = design_lqr_feedforward(&aug, &road_filter(&car.car), &w)?;
    Ok(FixedGains {
        design_speed: t.speed,
        states: aug.states.iter().map(|s| s.name.clone()).collect(),
        gains: (0..reg.f1.nrows())
            .map(|i| reg.f1.row(i).iter().copied().collect())
            .collect(),
        bryson,
    })
}

/// The closed loop of the augmented design at trim `t` (lagged model, actuator states):
/// `[[A − B·F, −B·F_I], [C_h, 0]]`, to check its eigenvalues.
pub fn closed_loop_matrix(car: &GroundEffectCar, t: &Trim, g: &FixedGains) -> Result<Mat, AeroStudyError> {
    let lin = linearise(car, t, true);
    let aug = augment_integrators(&lin.sys, car.car.l_f, car.car.l_r)?;
    Ok(&aug.a - &aug.b * g.over(&aug))
}

/// The states of the car in the layout of [`Dynamics`] at the trim's speed, by name.
fn state_names(car: &GroundEffectCar, t: &Trim) -> Vec<String> {
    linearise(car, t, true)
        .sys
        .states
        .iter()
        .map(|s| s.name.clone())
        .collect()
}

/// Gains over the non-linear car's states, fixed or scheduled on speed: `(V_k, F_k, F_I,k)`,
/// interpolated linearly in speed between the points and held beyond the ends (as
/// [`Schedule::at`]).
#[derive(Clone, Debug)]
pub struct GainLaw {
    points: Vec<(f64, Mat, Mat)>,
    integral: bool,
}

impl GainLaw {
    /// From a gain matrix over the car's states (no integral action).
    pub fn matrix(f: Mat) -> Self {
        Self {
            points: vec![(0.0, f, Mat::zeros(2, 2))],
            integral: false,
        }
    }

    fn split(g: &FixedGains, names: &[String]) -> (Mat, Mat) {
        let m = g.gains.len();
        let mut f = Mat::zeros(m, names.len());
        let mut fi = Mat::zeros(m, 2);
        for (k, s) in g.states.iter().enumerate() {
            if let Some(j) = names.iter().position(|n| n == s) {
                for i in 0..m {
                    f[(i, j)] = g.gains[i][k];
                }
            } else if let Some(j) = INTEGRATOR_STATES.iter().position(|n| n == s) {
                for i in 0..m {
                    fi[(i, j)] = g.gains[i][k];
                }
            }
        }
        (f, fi)
    }

    /// Fixed gains, matched by name to the states of the car at the trim `t` (integrator
    /// columns, if any, give integral action).
    pub fn fixed(car: &GroundEffectCar, t: &Trim, g: &FixedGains) -> Self {
        let (f, fi) = Self::split(g, &state_names(car, t));
        Self {
            points: vec![(g.design_speed, f, fi)],
            integral: g.states.iter().any(|s| INTEGRATOR_STATES.contains(&s.as_str())),
        }
    }

    /// A schedule's gains, matched by name to the states of the car at the trim `t`.
    pub fn scheduled(car: &GroundEffectCar, t: &Trim, s: &Schedule) -> Self {
        let names = state_names(car, t);
        Self {
            points: s
                .points
                .iter()
                .map(|g| {
                    let (f, fi) = Self::split(g, &names);
                    (g.design_speed, f, fi)
                })
                .collect(),
            integral: s.states().iter().any(|n| INTEGRATOR_STATES.contains(&n.as_str())),
        }
    }

    /// Whether the law integrates the ride-height errors.
    pub fn has_integral(&self) -> bool {
        self.integral
    }

    /// The one gain matrix of a fixed law without integral action (None for a schedule or
    /// with integrators).
    pub fn fixed_matrix(&self) -> Option<&Mat> {
        (self.points.len() == 1 && !self.integral).then(|| &self.points[0].1)
    }

    /// `F(V)`, `F_I(V)` into `f`, `fi`.
    fn at(&self, v: f64, f: &mut Mat, fi: &mut Mat) {
        let p = &self.points;
        if p.len() == 1 {
            f.copy_from(&p[0].1);
            fi.copy_from(&p[0].2);
            return;
        }
        let k = p.partition_point(|q| q.0 <= v).clamp(1, p.len() - 1) - 1;
        let s = ((v - p[k].0) / (p[k + 1].0 - p[k].0)).clamp(0.0, 1.0);
        f.copy_from(&(&p[k].1 * (1.0 - s) + &p[k + 1].1 * s));
        fi.copy_from(&(&p[k].2 * (1.0 - s) + &p[k + 1].2 * s));
    }
}

/// The reference trims over speed: `x_ref(V)`, `u_ff(V)` (module docs), linear between the
/// table's speeds, held beyond its ends.
#[derive(Clone, Debug)]
pub struct FeedforwardTable {
    /// The trims, in increasing speed.
    pub trims: Vec<Trim>,
}

impl FeedforwardTable {
    /// One trim (a constant-speed run).
    pub fn single(t: &Trim) -> Self {
        Self { trims: vec![t.clone()] }
    }

    /// Trims given in increasing or decreasing speed.
    pub fn from_trims(trims: &[Trim]) -> Self {
        let mut trims = trims.to_vec();
        trims.sort_by(|a, b| a.speed.total_cmp(&b.speed));
        Self { trims }
    }

    /// The table of `hold` on `controller` (the car the controller believes in) at `speeds`
    /// (increasing): held trims with their feedforward, or passive trims by continuation.
    pub fn new(controller: &GroundEffectCar, hold: Hold, speeds: &[f64]) -> Result<Self, AeroStudyError> {
        if speeds.is_empty() || speeds.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(AeroStudyError::Invalid {
                what: "feedforward table speeds".into(),
                value: format!("{} speeds", speeds.len()),
                allowed: "one or more increasing speeds".into(),
            });
        }
        let mut trims = Vec::with_capacity(speeds.len());
        match hold.set_point(controller) {
            Some(sp) => {
                let c = unlimited(controller);
                let mut t = held_trim(controller, sp, speeds[0])?;
                trims.push(t.clone());
                for &v in &speeds[1..] {
                    t = trim_held(&c, v, sp, held_start(&t))?;
                    trims.push(t.clone());
                }
            }
            None => {
                let mut t = reference_trim(controller, Hold::Trim, speeds[0])?;
                trims.push(t.clone());
                for &v in &speeds[1..] {
                    t = super::trim::continue_to(controller, &t, v, [0.0; 2])?;
                    trims.push(t.clone());
                }
            }
        }
        Ok(Self { trims })
    }

    /// `x_ref(V)`, `u_ff(V)`, `h_ref(V)` into the buffers.
    fn at(&self, v: f64, x: &mut [f64], u: &mut [f64; 2], h: &mut [f64; 2]) {
        let t = &self.trims;
        let k = t.partition_point(|q| q.speed <= v).clamp(1, t.len().max(2) - 1) - 1;
        let (a, b) = (&t[k], &t[(k + 1).min(t.len() - 1)]);
        let s = if b.speed > a.speed {
            ((v - a.speed) / (b.speed - a.speed)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        for (j, xj) in x.iter_mut().enumerate() {
            *xj = a.x[j] + s * (b.x[j] - a.x[j]);
        }
        for i in 0..2 {
            u[i] = a.actuator_force[i] + s * (b.actuator_force[i] - a.actuator_force[i]);
            h[i] = a.ride_height[i] + s * (b.ride_height[i] - a.ride_height[i]);
        }
    }
}

/// The tracks under the car at a time: `[w, ẇ]` under the tyres and under the floor at
/// each axle (m, m/s).
pub type Tracks = [[[f64; 2]; 2]; 2];

/// What one step of a [`Loop`] gives its observer.
#[derive(Clone, Copy, Debug)]
pub struct StepSample<'a> {
    /// Step index (0-based; the sample is at the end of the step).
    pub i: usize,
    /// Speed over the step (m/s).
    pub speed: f64,
    /// The state at the end of the step.
    pub x: &'a [f64],
    /// Ride heights at the axles to the track the floor sees (m).
    pub ride_height: [f64; 2],
    /// The reference ride heights `h_ref(V)` (m).
    pub ride_height_ref: [f64; 2],
    /// The commands, clipped to the force limits (N).
    pub force: [f64; 2],
    /// Whether a command was at its force limit.
    pub saturated: bool,
    /// Flow state after the step.
    pub flow: FlowState,
}

/// The closed loop of the non-linear car (module docs).
pub struct Loop<'a> {
    /// The simulated car.
    pub car: &'a GroundEffectCar,
    /// The reference and feedforward (None: passive car).
    pub table: Option<&'a FeedforwardTable>,
    /// The gains (None: passive car).
    pub gains: Option<&'a GainLaw>,
    /// The road (None: the smooth mean plane).
    pub road: Option<&'a super::track::Road>,
}

/// The final state of a [`Loop::simulate`].
#[derive(Clone, Debug)]
pub struct LoopEnd {
    /// The car's state.
    pub x: Vec<f64>,
    /// The integrators `∫h_f`, `∫h_r` (m·s).
    pub xi: [f64; 2],
    /// Flow state.
    pub flow: FlowState,
    /// Distance travelled (m).
    pub distance: f64,
    /// Steps taken (fewer than asked when the state became non-finite).
    pub steps: usize,
}

impl Loop<'_> {
    /// RK4 at step `h` over `n` steps, the speed `speed(i)` and the command held over step `i`
    /// (a zero-order hold), the integrators integrated with the car's states, the flow state
    /// updated after each step by the map's hysteresis rule; `observe` sees every step. Stops
    /// early (`steps < n`) at a non-finite state.
    #[allow(clippy::too_many_arguments)]
    pub fn simulate(
        &self,
        x0: &[f64],
        xi0: [f64; 2],
        flow0: FlowState,
        h: f64,
        n: usize,
        speed: &dyn Fn(usize) -> f64,
        observe: &mut dyn FnMut(&StepSample),
    ) -> LoopEnd {
        let car = self.car;
        let dim = x0.len();
        let mut x = x0.to_vec();
        let mut xi = xi0;
        let mut flow = flow0;
        let mut rk = super::rk4::Rk4::new(dim + 2);
        let mut y = vec![0.0; dim + 2];
        let mut xr = vec![0.0; dim];
        let (mut uff, mut href) = ([0.0; 2], [0.0; 2]);
        let m = 2;
        let (mut f, mut fi) = (Mat::zeros(m, dim), Mat::zeros(m, 2));
        let lim = car.car.force_limit;
        let mut dist = 0.0;
        let mut last_v = f64::NAN;
        let mut d = Dynamics::new(car, speed(0).max(1e-9));
        let integral = self.gains.is_some_and(|g| g.has_integral());
        for i in 0..n {
            let v = speed(i);
            if v != last_v {
                d = Dynamics::new(car, v.max(1e-9));
                if let Some(t) = self.table {
                    t.at(v, &mut xr, &mut uff, &mut href);
                }
                if let Some(g) = self.gains {
                    g.at(v, &mut f, &mut fi);
                }
                last_v = v;
            }
            let mut u = [0.0; 2];
            if self.gains.is_some() {
                for r in 0..m {
                    let mut s = uff[r];
                    for j in 0..dim {
                        s -= f[(r, j)] * (x[j] - xr[j]);
                    }
                    if integral {
                        s -= fi[(r, 0)] * xi[0] + fi[(r, 1)] * xi[1];
                    }
                    u[r] = s;
                }
            }
            let saturated = (0..2).any(|r| lim[r].is_some_and(|l| u[r].abs() >= l));
            let integrate = integral && !saturated;
            let tracks = |c: f64| match self.road {
                Some(r) => r.tracks(dist + v * c * h, v),
                None => [[[0.0; 2]; 2]; 2],
            };
            let stage = |y: &[f64], tr: Tracks, out: &mut [f64]| {
                d.rhs_tracks(&y[..dim], u, tr[0], tr[1], flow, &mut out[..dim]);
                if integrate {
                    let rh = d.ride_heights(&y[..dim]);
                    out[dim] = rh[0] - tr[1][0][0] - href[0];
                    out[dim + 1] = rh[1] - tr[1][0][1] - href[1];
                } else {
                    out[dim] = 0.0;
                    out[dim + 1] = 0.0;
                }
            };
            y[..dim].copy_from_slice(&x);
            y[dim..].copy_from_slice(&xi);
            let (tr0, trh, tr1) = (tracks(0.0), tracks(0.5), tracks(1.0));
            // The car's states and the integrators as one state of the step.
            rk.step(&mut y, h, |c, yc, dy| stage(yc, [tr0, trh, trh, tr1][c], dy));
            x.copy_from_slice(&y[..dim]);
            xi.copy_from_slice(&y[dim..]);
            dist += v * h;
            let mut rh = d.ride_heights(&x);
            for (j, r) in rh.iter_mut().enumerate() {
                *r -= tr1[1][0][j];
            }
            flow = car.map.next_flow(flow, rh);
            if !(rh[0].is_finite() && rh[1].is_finite()) {
                return LoopEnd {
                    x,
                    xi,
                    flow,
                    distance: dist,
                    steps: i,
                };
            }
            observe(&StepSample {
                i,
                speed: v,
                x: &x,
                ride_height: rh,
                ride_height_ref: href,
                force: d.clip(u),
                saturated,
                flow,
            });
        }
        LoopEnd {
            x,
            xi,
            flow,
            distance: dist,
            steps: n,
        }
    }
}
