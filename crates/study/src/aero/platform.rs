//! What the aero studies need of a car, written once for the half-car
//! ([`GroundEffectCar`]) and the full car ([`FullGroundEffectCar`]): its trim at a speed from
//! a nearby trim, its linear model there, its non-linear right-hand side, and where its heave,
//! pitch and roll states are. The trim sweep ([`super::trim`]), the stability curve and its
//! crossings ([`super::stability`]) and the porpoising runs ([`super::porpoise`]) are generic
//! over [`Platform`]; each car keeps its own result types.

use super::AeroStudyError;
use super::stability::ModeShape;
use rideheight_control::{Mat, StateSpace};
use rideheight_vehicle::aero::dynamics::Dynamics;
use rideheight_vehicle::aero::fullcar_dynamics::{self, FullDynamics};
use rideheight_vehicle::aero::trim::{self, Trim};
use rideheight_vehicle::aero::{AeroError, AeroMap, FlowState, FullGroundEffectCar, GroundEffectCar, fullcar_trim};

/// The non-linear equations of a car at one speed, as the porpoising runs use them: on the
/// mean track plane (no road), commands `u` per actuator.
pub trait Rhs {
    /// Number of states.
    fn dim(&self) -> usize;
    /// `ẋ = f(x, u)` with the flow state `flow`.
    fn rhs(&self, x: &[f64], u: &[f64], flow: FlowState, dx: &mut [f64]);
    /// The axle ride heights `[h_f, h_r]` (m) the map sees.
    fn ride_heights(&self, x: &[f64]) -> [f64; 2];
    /// Whether the floor touches the track (an axle's, or a corner's, ride height below zero).
    fn contact(&self, x: &[f64], axle: [f64; 2]) -> bool;
}

impl Rhs for Dynamics<'_> {
    fn dim(&self) -> usize {
        self.layout.n
    }
    fn rhs(&self, x: &[f64], u: &[f64], flow: FlowState, dx: &mut [f64]) {
        Dynamics::rhs(self, x, [u[0], u[1]], [0.0; 2], [0.0; 2], flow, dx)
    }
    fn ride_heights(&self, x: &[f64]) -> [f64; 2] {
        Dynamics::ride_heights(self, x)
    }
    fn contact(&self, _: &[f64], rh: [f64; 2]) -> bool {
        rh[0] < 0.0 || rh[1] < 0.0
    }
}

impl Rhs for FullDynamics<'_> {
    fn dim(&self) -> usize {
        self.layout.n
    }
    fn rhs(&self, x: &[f64], u: &[f64], flow: FlowState, dx: &mut [f64]) {
        FullDynamics::rhs(self, x, [u[0], u[1], u[2], u[3]], [0.0; 4], [0.0; 4], flow, dx)
    }
    fn ride_heights(&self, x: &[f64]) -> [f64; 2] {
        FullDynamics::ride_heights(self, x)
    }
    fn contact(&self, x: &[f64], _: [f64; 2]) -> bool {
        self.corner_ride_heights(x).iter().any(|&h| h < 0.0)
    }
}

/// A car the aero studies run on (module docs).
pub trait Platform: Sync {
    /// Its trim.
    type Trim: Clone + Send + Sync;
    /// Its non-linear equations at a speed.
    type Dyn<'a>: Rhs
    where
        Self: 'a;
    /// Number of actuator inputs.
    const INPUTS: usize;
    /// The index of the heave state (the one a run is kicked in).
    const HEAVE: usize;
    /// The trim's speed (m/s).
    fn speed(t: &Self::Trim) -> f64;
    /// The trim's state.
    fn state(t: &Self::Trim) -> &[f64];
    /// The trim's flow state.
    fn flow(t: &Self::Trim) -> FlowState;
    /// Its axle ride heights (m).
    fn ride_height(t: &Self::Trim) -> [f64; 2];
    /// Its downforce per axle (N).
    fn downforce(t: &Self::Trim) -> [f64; 2];
    /// Whether the trim's floor touches the track.
    fn floor_contact(t: &Self::Trim) -> bool;
    /// The map.
    fn map(&self) -> &AeroMap;
    /// The c.p. ride height of axle ride heights (m).
    fn h_cp(&self, h: [f64; 2]) -> f64;
    /// The force limit of each actuator input, where the car has one.
    fn force_limit(&self, input: usize) -> Option<f64>;
    /// The passive trim at rest.
    fn rest(&self) -> Result<Self::Trim, AeroError>;
    /// The passive trim at `v` by Newton from the trim `near` (one step, no continuation).
    fn trim_near(&self, v: f64, near: &Self::Trim) -> Result<Self::Trim, AeroError>;
    /// The linear model at a trim, with (`lag`) or without the aero lag states.
    fn linear(&self, t: &Self::Trim, lag: bool) -> Result<StateSpace, AeroStudyError>;
    /// `det K_s` of the static stiffness at a trim (its sign is what matters).
    fn static_det(&self, t: &Self::Trim) -> Result<f64, AeroStudyError>;
    /// The mode shape of the eigenvalue `lam` of `a` (the system matrix over `sys`'s states).
    fn mode(&self, a: &Mat, sys: &StateSpace, lam: [f64; 2]) -> Result<ModeShape, AeroStudyError>;
    /// The equations at speed `v`.
    fn dynamics(&self, v: f64) -> Self::Dyn<'_>;
    /// The static ride heights at rest `[front, rear]` (m).
    fn static_ride_height(&self) -> [f64; 2];
    /// The car with both static ride heights moved by `offset` (m) and its passive springs at
    /// the wheels (the half-car's `k_sf`, `k_sr`; the full car's four `k_s`, its bars and heave
    /// springs as they are) scaled by `spring_factor`: a porpoising map's cell.
    fn varied(&self, offset: f64, spring_factor: f64) -> Self
    where
        Self: Sized;
}

impl Platform for GroundEffectCar {
    type Trim = Trim;
    type Dyn<'a> = Dynamics<'a>;
    const INPUTS: usize = 2;
    const HEAVE: usize = 2;
    fn speed(t: &Trim) -> f64 {
        t.speed
    }
    fn state(t: &Trim) -> &[f64] {
        &t.x
    }
    fn flow(t: &Trim) -> FlowState {
        t.flow
    }
    fn ride_height(t: &Trim) -> [f64; 2] {
        t.ride_height
    }
    fn downforce(t: &Trim) -> [f64; 2] {
        t.downforce
    }
    fn floor_contact(t: &Trim) -> bool {
        t.floor_contact
    }
    fn map(&self) -> &AeroMap {
        &self.map
    }
    fn h_cp(&self, h: [f64; 2]) -> f64 {
        GroundEffectCar::h_cp(self, h)
    }
    fn force_limit(&self, input: usize) -> Option<f64> {
        self.car.force_limit[input]
    }
    fn rest(&self) -> Result<Trim, AeroError> {
        trim::trim(self, 0.0, [0.0; 2], [0.0; 4])
    }
    fn trim_near(&self, v: f64, near: &Trim) -> Result<Trim, AeroError> {
        trim::trim(self, v, [0.0; 2], trim::positions(near))
    }
    fn linear(&self, t: &Trim, lag: bool) -> Result<StateSpace, AeroStudyError> {
        Ok(rideheight_vehicle::aero::linearise::linearise(self, t, lag).sys)
    }
    fn static_det(&self, t: &Trim) -> Result<f64, AeroStudyError> {
        Ok(rideheight_vehicle::aero::linearise::static_stiffness(self, t).determinant())
    }
    fn mode(&self, a: &Mat, sys: &StateSpace, lam: [f64; 2]) -> Result<ModeShape, AeroStudyError> {
        super::stability::mode_shape(a, sys, lam, self.car.wheelbase())
    }
    fn dynamics(&self, v: f64) -> Dynamics<'_> {
        Dynamics::new(self, v)
    }
    fn static_ride_height(&self) -> [f64; 2] {
        self.static_ride_height
    }
    fn varied(&self, offset: f64, spring_factor: f64) -> Self {
        let mut c = self.clone();
        c.static_ride_height = self.static_ride_height.map(|h| h + offset);
        c.car.k_sf *= spring_factor;
        c.car.k_sr *= spring_factor;
        c
    }
}

impl Platform for FullGroundEffectCar {
    type Trim = fullcar_trim::FullTrim;
    type Dyn<'a> = FullDynamics<'a>;
    const INPUTS: usize = 4;
    const HEAVE: usize = fullcar_dynamics::HEAVE;
    fn speed(t: &Self::Trim) -> f64 {
        t.speed
    }
    fn state(t: &Self::Trim) -> &[f64] {
        &t.x
    }
    fn flow(t: &Self::Trim) -> FlowState {
        t.flow
    }
    fn ride_height(t: &Self::Trim) -> [f64; 2] {
        t.ride_height
    }
    fn downforce(t: &Self::Trim) -> [f64; 2] {
        t.downforce
    }
    fn floor_contact(t: &Self::Trim) -> bool {
        t.floor_contact
    }
    fn map(&self) -> &AeroMap {
        &self.map
    }
    fn h_cp(&self, h: [f64; 2]) -> f64 {
        FullGroundEffectCar::h_cp(self, h)
    }
    fn force_limit(&self, input: usize) -> Option<f64> {
        self.car.force_limit[input / 2]
    }
    fn rest(&self) -> Result<Self::Trim, AeroError> {
        fullcar_trim::trim(self, 0.0, [0.0; 4], [0.0; 7])
    }
    fn trim_near(&self, v: f64, near: &Self::Trim) -> Result<Self::Trim, AeroError> {
        fullcar_trim::trim(self, v, [0.0; 4], fullcar_trim::positions(near))
    }
    fn linear(&self, t: &Self::Trim, lag: bool) -> Result<StateSpace, AeroStudyError> {
        let l = rideheight_vehicle::aero::fullcar_linearise::linearise(self, t, lag).map_err(AeroError::from)?;
        Ok(l.sys)
    }
    fn static_det(&self, t: &Self::Trim) -> Result<f64, AeroStudyError> {
        let k = rideheight_vehicle::aero::fullcar_linearise::static_stiffness(self, t).map_err(AeroError::from)?;
        Ok(k.determinant())
    }
    fn mode(&self, a: &Mat, sys: &StateSpace, lam: [f64; 2]) -> Result<ModeShape, AeroStudyError> {
        let track = 0.5 * (self.car.track[0] + self.car.track[1]);
        super::stability::mode_shape_of(
            a,
            sys,
            lam,
            ("heave", "pitch", self.car.wheelbase()),
            Some(("roll", track)),
        )
    }
    fn dynamics(&self, v: f64) -> FullDynamics<'_> {
        FullDynamics::new(self, v)
    }
    fn static_ride_height(&self) -> [f64; 2] {
        self.static_ride_height
    }
    fn varied(&self, offset: f64, spring_factor: f64) -> Self {
        let mut c = self.clone();
        c.static_ride_height = self.static_ride_height.map(|h| h + offset);
        for k in &mut c.car.k_s {
            *k *= spring_factor;
        }
        c
    }
}

/// The trim at `v` continued from `from` (a trim at another speed) in up to 2⁸ equal speed
/// steps: the whole way in one Newton solve first, then in twice as many steps after each
/// failure (each step starting from the last).
pub fn continue_on<P: Platform + ?Sized>(car: &P, from: &P::Trim, v: f64) -> Result<P::Trim, AeroStudyError> {
    continuation(from, v, P::speed, |vk, c| car.trim_near(vk, c))
}

/// [`continue_on`] with the one-step solve `step(v, near)` given.
pub fn continuation<T: Clone>(
    from: &T,
    v: f64,
    speed: impl Fn(&T) -> f64,
    step: impl Fn(f64, &T) -> Result<T, AeroError>,
) -> Result<T, AeroStudyError> {
    let v0 = speed(from);
    let mut pieces = 1usize;
    loop {
        let mut ok = true;
        let mut c = from.clone();
        for k in 1..=pieces {
            let vk = v0 + (v - v0) * k as f64 / pieces as f64;
            match step(vk, &c) {
                Ok(t) => c = t,
                Err(e) => {
                    if pieces >= 256 {
                        return Err(e.into());
                    }
                    ok = false;
                    break;
                }
            }
        }
        if ok {
            return Ok(c);
        }
        pieces *= 2;
    }
}
