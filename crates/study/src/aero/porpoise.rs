//! Porpoising: the non-linear car on its map ([`rideheight_vehicle::aero::dynamics`]: stall
//! and its hysteresis, aero lag, bump stops, floor contact, actuator force limits) simulated
//! at constant speed from a small perturbation of its trim, and the limit cycle it settles
//! into, if any.
//!
//! # Method
//!
//! Classical fourth-order Runge–Kutta at a fixed step (default 0.5 ms, a tenth of the period
//! of the fastest mode's 26 Hz tyre hop or less), the flow state updated after each step by
//! the map's hysteresis rule (a switch between steps, so the step bounds the switching
//! time). The active car applies `u = −F·(x − x_trim)` (fixed gains, [`super::stability`]),
//! clipped to its force limits: it holds the passive trim, so the static downforce needs no
//! actuator force; or, with [`Active`], it holds a ride-height set point with the map's static
//! force as feedforward at the run's speed and optional integral action (the loop of
//! [`super::held`], which every run here goes through). On a road ([`super::track`]) the
//! classification below sees the road's response as well as any limit cycle.
//!
//! # Limit-cycle detection
//!
//! The c.p. ride height `h_cp(t)` over the last third of the run, split into two halves
//! (after the first two thirds as transient): its peak-to-peak value `A_1`, `A_2` in each. A
//! limit cycle is a late amplitude `A_2` above 10 µm that neither decays nor grows by more than
//! 3 % over the half (`0.97 ≤ A_2/A_1 ≤ 1.03`; close to a Hopf speed the decay or growth is
//! slow, and a run must be long enough for it to show); below 10 µm or decaying, no limit cycle
//! (`amplitude = 0`); still growing, "growing" (run longer). The frequency is the number of
//! upward crossings of the half's mean over the time between the first and the last.
//! The bifurcation diagram steps the speed up and then down, each step continuing from the
//! state the last one ended in (flow state included), so that a hysteresis of the flow shows
//! as two branches.

use super::AeroStudyError;
use super::held::{FeedforwardTable, GainLaw, Hold, Loop, LoopEnd};
use super::platform::{Platform, Rhs, continue_on};
use super::rk4::Rk4;
use super::stability::FixedGains;
use super::track::Road;
use rayon::prelude::*;
use rideheight_control::Mat;
use rideheight_vehicle::aero::trim::Trim;
use rideheight_vehicle::aero::{FlowState, GroundEffectCar};
use serde::Serialize;

/// At most this many integration steps in one run.
pub const MAX_STEPS: usize = 2_000_000;
/// At most this many cells in a porpoising map.
pub const MAX_CELLS: usize = 1600;

/// Options of a run.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct RunOptions {
    /// Step (s).
    pub step: f64,
    /// Duration (s).
    pub duration: f64,
    /// Initial heave perturbation from trim (m).
    pub kick: f64,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            step: 5e-4,
            duration: 8.0,
            kick: 1e-3,
        }
    }
}

impl RunOptions {
    /// Checks the limits: step in (0, 2 ms], at most [`MAX_STEPS`] steps, kick finite.
    pub fn check(&self) -> Result<usize, AeroStudyError> {
        let n = self.duration / self.step;
        if !(self.step > 0.0 && self.step <= 2e-3) {
            return Err(AeroStudyError::Invalid {
                what: "step".into(),
                value: format!("{} s", self.step),
                allowed: "greater than 0 and at most 2 ms (the tyre hop is at 26 Hz)".into(),
            });
        }
        if !(n >= 30.0 && n <= MAX_STEPS as f64) {
            return Err(AeroStudyError::Invalid {
                what: "duration/step".into(),
                value: format!("{n:.3e} steps"),
                allowed: format!("30 to {MAX_STEPS} steps"),
            });
        }
        if !(self.kick.is_finite() && self.kick.abs() < 0.05) {
            return Err(AeroStudyError::Invalid {
                what: "kick".into(),
                value: format!("{} m", self.kick),
                allowed: "a finite perturbation below 50 mm".into(),
            });
        }
        Ok(n.round() as usize)
    }
}

/// What a run settled into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// The perturbation decays: no porpoising.
    Decays,
    /// A steady limit cycle: porpoising.
    LimitCycle,
    /// Still growing at the end of the run.
    Growing,
}

/// One run's result.
#[derive(Clone, Debug, Serialize)]
pub struct RunResult {
    /// Speed (m/s).
    pub speed: f64,
    /// Peak-to-peak c.p. ride height in the limit cycle (m; 0 if none).
    pub amplitude: f64,
    /// Frequency of the oscillation (Hz; 0 if none).
    pub frequency: f64,
    /// What the run settled into.
    pub outcome: Outcome,
    /// Peak-to-peak c.p. ride height in the last sixth of the run, whatever the outcome (m).
    pub late_peak_to_peak: f64,
    /// Fraction of the time the floor touched the track.
    pub contact_fraction: f64,
    /// Fraction of the time the flow was stalled.
    pub stalled_fraction: f64,
    /// Fraction of the time an actuator was at its force limit.
    pub saturated_fraction: f64,
}

/// A trace kept for plotting (every `keep`-th step).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Trace {
    /// Time (s).
    pub t: Vec<f64>,
    /// c.p. ride height (m).
    pub h_cp: Vec<f64>,
    /// Front and rear ride height (m).
    pub h: Vec<[f64; 2]>,
}

/// Simulates the car at speed `trim.speed` from `x0` (and flow `flow0`) for `n` steps of `h`;
/// returns the final state and flow, the c.p. ride height at every step and the fractions.
/// The active car (`gains`, over the car's states) holds `trim` with its actuator forces as
/// feedforward (zero at a passive trim): the loop of [`super::held`].
pub fn simulate(
    car: &GroundEffectCar,
    trim: &Trim,
    gains: Option<&Mat>,
    x0: &[f64],
    flow0: FlowState,
    h: f64,
    n: usize,
) -> (Vec<f64>, FlowState, Vec<f64>, [f64; 3]) {
    let law = gains.map(|f| GainLaw::matrix(f.clone()));
    let (end, hcp, fr) = simulate_law(
        car,
        &FeedforwardTable::single(trim),
        law.as_ref(),
        None,
        x0,
        [0.0; 2],
        flow0,
        h,
        n,
    );
    (end.x, end.flow, hcp, fr)
}

/// [`simulate`] with a [`GainLaw`] (integral action, the integrators starting at `xi0`) about
/// a [`FeedforwardTable`] at the speed of its first trim, on a road if given (from distance 0;
/// the c.p. ride height is then the one to the track the floor sees).
#[allow(clippy::too_many_arguments)]
pub fn simulate_law(
    car: &GroundEffectCar,
    table: &FeedforwardTable,
    law: Option<&GainLaw>,
    road: Option<&Road>,
    x0: &[f64],
    xi0: [f64; 2],
    flow0: FlowState,
    h: f64,
    n: usize,
) -> (LoopEnd, Vec<f64>, [f64; 3]) {
    let v = table.trims[0].speed;
    // The common case, passive or fixed gains about a passive trim on a smooth track: the same
    // arithmetic without the held loop's feedforward, integrators and road (`simulate_on`, the
    // tight loop of either car; the results are the same to the bit).
    let about_passive_trim = table.trims.len() == 1 && table.trims[0].actuator_force == [0.0; 2];
    if road.is_none() && about_passive_trim {
        let fast = match law {
            None => Some(None),
            Some(l) => l.fixed_matrix().map(Some),
        };
        if let Some(f) = fast {
            let (x, flow, hcp, fr) = simulate_on(car, &table.trims[0], f, x0, flow0, h, n);
            let end = LoopEnd {
                x,
                xi: xi0,
                flow,
                distance: v * h * n as f64,
                steps: n,
            };
            return (end, hcp, fr);
        }
    }
    let lp = Loop {
        car,
        table: law.map(|_| table),
        gains: law,
        road,
    };
    let mut hcp = Vec::with_capacity(n);
    let (mut contact, mut stalled, mut sat) = (0usize, 0usize, 0usize);
    let end = lp.simulate(x0, xi0, flow0, h, n, &|_| v, &mut |s| {
        contact += usize::from(s.ride_height[0] < 0.0 || s.ride_height[1] < 0.0);
        stalled += usize::from(s.flow == FlowState::Stalled);
        sat += usize::from(s.saturated);
        hcp.push(car.h_cp(s.ride_height));
    });
    hcp.resize(n, f64::NAN);
    let nf = n.max(1) as f64;
    (end, hcp, [contact as f64 / nf, stalled as f64 / nf, sat as f64 / nf])
}

/// Peak-to-peak value and frequency of `y` sampled every `h` (upward crossings of the mean).
pub fn amplitude_frequency(y: &[f64], h: f64) -> (f64, f64) {
    if y.is_empty() {
        return (0.0, 0.0);
    }
    let (lo, hi) = y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| (a.0.min(v), a.1.max(v)));
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let ups: Vec<usize> = (1..y.len()).filter(|&i| y[i - 1] < mean && y[i] >= mean).collect();
    let f = if ups.len() >= 2 {
        (ups.len() - 1) as f64 / ((ups[ups.len() - 1] - ups[0]) as f64 * h)
    } else {
        0.0
    };
    (hi - lo, f)
}

/// Classifies the c.p. ride height of a run (module docs).
pub fn classify(speed: f64, hcp: &[f64], h: f64, fractions: [f64; 3]) -> RunResult {
    let n = hcp.len();
    let third = n / 3;
    let a = &hcp[n - third..n - third / 2];
    let b = &hcp[n - third / 2..];
    let (a1, _) = amplitude_frequency(a, h);
    let (a2, f2) = amplitude_frequency(b, h);
    let ratio = a2 / a1.max(1e-300);
    let outcome = if a2 < 1e-5 || ratio < 0.97 {
        Outcome::Decays
    } else if ratio > 1.03 {
        Outcome::Growing
    } else {
        Outcome::LimitCycle
    };
    let lc = outcome == Outcome::LimitCycle;
    RunResult {
        speed,
        amplitude: if lc { a2 } else { 0.0 },
        frequency: if lc { f2 } else { 0.0 },
        outcome,
        late_peak_to_peak: a2,
        contact_fraction: fractions[0],
        stalled_fraction: fractions[1],
        saturated_fraction: fractions[2],
    }
}

/// The initial state: the trim with heave (the state named `x3`) perturbed by `kick`.
pub fn kicked(trim: &Trim, kick: f64) -> Vec<f64> {
    let mut x = trim.x.clone();
    let heave = rideheight_vehicle::halfcar::states()
        .iter()
        .position(|s| s.name == "x3")
        .expect("the half-car has a heave state x3");
    x[heave] += kick;
    x
}

/// The active car of a run: its gains (fixed; with integral action when they have the
/// integrator states of [`super::held`]), what it holds and the car its feedforward is
/// computed on (None: the simulated car itself; another car: a controller with a wrong map).
#[derive(Clone, Copy, Debug)]
pub struct Active<'a> {
    /// The gains.
    pub gains: &'a FixedGains,
    /// What it holds.
    pub hold: Hold,
    /// The car the feedforward table is computed on.
    pub controller: Option<&'a GroundEffectCar>,
}

impl<'a> Active<'a> {
    /// The gains holding the passive trim (no feedforward), as the runs always did.
    pub fn trim(gains: &'a FixedGains) -> Self {
        Self {
            gains,
            hold: Hold::Trim,
            controller: None,
        }
    }

    /// The reference at the passive trim `t` of `car`: `t` itself, or the held trim at its speed.
    pub fn reference(&self, car: &GroundEffectCar, t: &Trim) -> Result<FeedforwardTable, AeroStudyError> {
        match self.hold {
            Hold::Trim if self.controller.is_none() => Ok(FeedforwardTable::single(t)),
            _ => FeedforwardTable::new(self.controller.unwrap_or(car), self.hold, &[t.speed]),
        }
    }

    /// The reference and the gains over the states at the passive trim `t`.
    pub fn law(&self, car: &GroundEffectCar, t: &Trim) -> Result<(FeedforwardTable, GainLaw), AeroStudyError> {
        let table = self.reference(car, t)?;
        let law = GainLaw::fixed(car, &table.trims[0], self.gains);
        Ok((table, law))
    }
}

/// The reference at the passive trim `t` and the gains of `active` (None: the passive car,
/// its own trim).
fn reference_and_law(
    car: &GroundEffectCar,
    t: &Trim,
    active: Option<&Active>,
) -> Result<(FeedforwardTable, Option<GainLaw>), AeroStudyError> {
    match active {
        Some(a) => a.law(car, t).map(|(tb, l)| (tb, Some(l))),
        None => Ok((FeedforwardTable::single(t), None)),
    }
}

/// One constant-speed run from the trim perturbed by `o.kick` (module docs).
pub fn run(
    car: &GroundEffectCar,
    trim: &Trim,
    gains: Option<&FixedGains>,
    o: &RunOptions,
) -> Result<(RunResult, Trace), AeroStudyError> {
    run_active(car, trim, gains.map(Active::trim).as_ref(), None, o)
}

/// [`run`] with the active car of `active` (holding a set point, integral action), on `road`
/// if given: from its reference trim at `trim.speed` perturbed by `o.kick`.
pub fn run_active(
    car: &GroundEffectCar,
    trim: &Trim,
    active: Option<&Active>,
    road: Option<&Road>,
    o: &RunOptions,
) -> Result<(RunResult, Trace), AeroStudyError> {
    let n = o.check()?;
    let (table, law) = reference_and_law(car, trim, active)?;
    let start = &table.trims[0];
    let (_, hcp, fr) = simulate_law(
        car,
        &table,
        law.as_ref(),
        road,
        &kicked(start, o.kick),
        [0.0; 2],
        start.flow,
        o.step,
        n,
    );
    finite(&hcp, trim.speed)?;
    let keep = (n / 4000).max(1);
    let trace = Trace {
        t: (0..n).step_by(keep).map(|i| (i + 1) as f64 * o.step).collect(),
        h_cp: hcp.iter().step_by(keep).copied().collect(),
        h: Vec::new(),
    };
    Ok((classify(trim.speed, &hcp, o.step, fr), trace))
}

fn finite(y: &[f64], v: f64) -> Result<(), AeroStudyError> {
    if y.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(AeroStudyError::Unresolved(format!(
            "the simulation at {v:.3} m/s produced a non-finite ride height (reduce --step)"
        )))
    }
}

/// The gains over the states of the car at this trim's speed.
pub fn gain_matrix(car: &GroundEffectCar, trim: &Trim, g: &FixedGains) -> Mat {
    let lin = rideheight_vehicle::aero::linearise::linearise(car, trim, true);
    g.over(&lin.sys)
}

/// One step of the bifurcation diagram.
#[derive(Clone, Debug, Serialize)]
pub struct SweepStep {
    /// "up" or "down".
    pub direction: &'static str,
    /// The run at this speed.
    #[serde(flatten)]
    pub result: RunResult,
    /// Flow state at the end of the dwell.
    pub flow: FlowState,
}

/// The bifurcation diagram: the speeds of `trims` up, then down, each dwell `o.duration`
/// continuing from the last state (module docs). The first dwell starts from the first trim
/// perturbed by `o.kick`.
pub fn bifurcation(
    car: &GroundEffectCar,
    trims: &[Trim],
    gains: Option<&FixedGains>,
    o: &RunOptions,
) -> Result<Vec<SweepStep>, AeroStudyError> {
    bifurcation_active(car, trims, gains.map(Active::trim).as_ref(), None, o)
}

/// [`bifurcation`] with the active car of `active`: at each speed of `trims` (the passive
/// trims) it holds its reference there, the integrators continuing from dwell to dwell; on
/// `road` if given (each dwell from distance 0 of the same realisation).
pub fn bifurcation_active(
    car: &GroundEffectCar,
    trims: &[Trim],
    active: Option<&Active>,
    road: Option<&Road>,
    o: &RunOptions,
) -> Result<Vec<SweepStep>, AeroStudyError> {
    let n = bifurcation_steps(trims.len(), o)?;
    let laws = trims
        .iter()
        .map(|t| reference_and_law(car, t, active))
        .collect::<Result<Vec<_>, _>>()?;
    let first = &laws[0].0.trims[0];
    let start = (kicked(first, o.kick), [0.0; 2], first.flow);
    up_and_down(trims.len(), start, |i, (x, xi, flow)| {
        let (table, law) = &laws[i];
        let (end, hcp, fr) = simulate_law(car, table, law.as_ref(), road, &x, xi, flow, o.step, n);
        finite(&hcp, trims[i].speed)?;
        let result = classify(trims[i].speed, &hcp, o.step, fr);
        Ok((result, end.flow, (end.x, end.xi, end.flow)))
    })
}

/// The steps per dwell of a bifurcation sweep over `speeds` speeds, its work checked first.
fn bifurcation_steps(speeds: usize, o: &RunOptions) -> Result<usize, AeroStudyError> {
    let n = o.check()?;
    if speeds * 2 * n > 50 * MAX_STEPS {
        return Err(AeroStudyError::Invalid {
            what: "bifurcation work".into(),
            value: format!("{speeds} speeds × 2 × {n} steps"),
            allowed: format!("at most {} steps in all", 50 * MAX_STEPS),
        });
    }
    Ok(n)
}

/// The dwells of a bifurcation sweep: speeds `0 … count−1` up, then down, each `dwell(i,
/// state)` continuing from the last one's end state (`start` first), giving its result, the
/// flow at its end and the state to continue from.
fn up_and_down<S>(
    count: usize,
    start: S,
    mut dwell: impl FnMut(usize, S) -> Result<(RunResult, FlowState, S), AeroStudyError>,
) -> Result<Vec<SweepStep>, AeroStudyError> {
    let order = (0..count)
        .map(|i| (i, "up"))
        .chain((0..count).rev().map(|i| (i, "down")));
    let mut out = Vec::with_capacity(2 * count);
    let mut state = start;
    for (i, dir) in order {
        let (result, flow, next) = dwell(i, state)?;
        out.push(SweepStep {
            direction: dir,
            result,
            flow,
        });
        state = next;
    }
    Ok(out)
}

/// The second axis of a porpoising map (the first is speed).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MapAxis {
    /// Both static ride heights moved by the same offset (m).
    RideHeight,
    /// Both passive springs scaled by a factor (× the car's).
    Spring,
}

/// One cell of the porpoising map.
#[derive(Clone, Debug, Serialize)]
pub struct MapCell {
    /// Speed (m/s).
    pub speed: f64,
    /// The value on the second axis (m of ride-height offset, or the spring factor).
    pub axis_value: f64,
    /// The spring factor of this cell's car (1 on a ride-height map).
    pub spring_factor: f64,
    /// Offset of both static ride heights from the car's (m).
    pub ride_height_offset: f64,
    /// Static c.p. ride height at rest of this cell's car (m).
    pub static_ride_height_cp: f64,
    /// The passive car's run (None where it has no trim).
    pub passive: Option<RunResult>,
    /// The active car's run.
    pub active: Option<RunResult>,
}

/// The porpoising map over `speeds` × `values` on `axis` (offsets of both static ride heights,
/// or factors on both passive springs), passive and, with `gains`, active (designed once, on
/// the car itself); cells in parallel. A cell whose car has no trim at its speed (the
/// continuation fails) is left `None`.
pub fn porpoising_map(
    car: &GroundEffectCar,
    speeds: &[f64],
    axis: MapAxis,
    offsets: &[f64],
    gains: Option<&FixedGains>,
    o: &RunOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<MapCell>, AeroStudyError> {
    porpoising_map_held(car, speeds, axis, offsets, gains, Hold::Trim, None, o, progress)
}

/// [`porpoising_map`] with the active car holding `hold` in each cell: the passive trim, the
/// cell car's ride heights at rest, or a set point moved by the cell's ride-height offset;
/// the feedforward from the cell's car. A cell whose set point cannot be held within the force
/// limits still runs (the feedforward is clipped with the rest of the command).
#[allow(clippy::too_many_arguments)]
pub fn porpoising_map_held(
    car: &GroundEffectCar,
    speeds: &[f64],
    axis: MapAxis,
    offsets: &[f64],
    gains: Option<&FixedGains>,
    hold: Hold,
    road: Option<&Road>,
    o: &RunOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<MapCell>, AeroStudyError> {
    let n = o.check()?;
    map_cells(car, speeds, axis, offsets, gains, progress, &|c, t, offset, g| {
        let cell_hold = match hold {
            Hold::SetPoint(h) => Hold::SetPoint(h.map(|x| x + offset)),
            other => other,
        };
        let a = g.map(|g| Active {
            gains: g,
            hold: cell_hold,
            controller: None,
        });
        let (table, law) = reference_and_law(c, t, a.as_ref())?;
        let s = &table.trims[0];
        let (_, hcp, fr) = simulate_law(
            c,
            &table,
            law.as_ref(),
            road,
            &kicked(s, o.kick),
            [0.0; 2],
            s.flow,
            o.step,
            n,
        );
        finite(&hcp, t.speed)?;
        Ok(classify(t.speed, &hcp, o.step, fr))
    })
}

/// A run over a speed ramp.
#[derive(Clone, Debug, Serialize)]
pub struct RampRun {
    /// Time (s), every `keep`-th step.
    pub t: Vec<f64>,
    /// Speed (m/s) at those times.
    pub speed: Vec<f64>,
    /// c.p. ride height (m) at those times.
    pub h_cp: Vec<f64>,
    /// Peak-to-peak c.p. ride height over consecutive windows of 0.5 s, `(mean speed, m)`.
    pub envelope: Vec<(f64, f64)>,
}

/// The car over a speed ramp: the speed moves linearly from the first to the last trim of
/// `trims` (increasing or decreasing, by continuation; at least two) over `duration`, the
/// equations of [`rideheight_vehicle::aero::dynamics::Dynamics`] rebuilt at every step's speed (the downforce's dynamic pressure
/// and lag follow it), from the first trim perturbed by `kick`. The active car holds the
/// passive trim interpolated linearly between the neighbouring trims of the list, with the
/// fixed gains. RK4 at `step`, the speed held over a step.
pub fn ramp(
    car: &GroundEffectCar,
    trims: &[Trim],
    gains: Option<&FixedGains>,
    duration: f64,
    step: f64,
    kick: f64,
) -> Result<RampRun, AeroStudyError> {
    ramp_active(car, trims, gains.map(Active::trim).as_ref(), None, duration, step, kick)
}

/// The steps of a speed ramp over `trims` trims, checked: at least two trims, the run's limits.
fn ramp_steps(trims: usize, duration: f64, step: f64, kick: f64) -> Result<usize, AeroStudyError> {
    let n = RunOptions { step, duration, kick }.check()?;
    if trims < 2 {
        return Err(AeroStudyError::Invalid {
            what: "ramp".into(),
            value: format!("{trims} trims"),
            allowed: "two or more trims".into(),
        });
    }
    Ok(n)
}

/// What a ramp keeps of its steps: every `keep`-th sample (about 4000 in all) and the
/// peak-to-peak c.p. ride height over consecutive windows of 0.5 s with their mean speed.
struct RampRecorder {
    run: RampRun,
    keep: usize,
    step: f64,
    win: usize,
    lo: f64,
    hi: f64,
    vsum: f64,
    cnt: usize,
}

impl RampRecorder {
    fn new(n: usize, step: f64) -> Self {
        Self {
            run: RampRun {
                t: Vec::new(),
                speed: Vec::new(),
                h_cp: Vec::new(),
                envelope: Vec::new(),
            },
            keep: (n / 4000).max(1),
            step,
            win: (0.5 / step).round().max(1.0) as usize,
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            vsum: 0.0,
            cnt: 0,
        }
    }

    /// Step `i` at speed `v` ended with c.p. ride height `h`.
    fn push(&mut self, i: usize, v: f64, h: f64) {
        if i.is_multiple_of(self.keep) {
            self.run.t.push((i + 1) as f64 * self.step);
            self.run.speed.push(v);
            self.run.h_cp.push(h);
        }
        self.lo = self.lo.min(h);
        self.hi = self.hi.max(h);
        self.vsum += v;
        self.cnt += 1;
        if self.cnt == self.win {
            self.run.envelope.push((self.vsum / self.cnt as f64, self.hi - self.lo));
            (self.lo, self.hi, self.vsum, self.cnt) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0);
        }
    }
}

/// [`ramp`] with the active car of `active`: its reference (the passive trims, or the held
/// trims with their feedforward, computed at the speeds of `trims`) interpolated linearly in
/// speed; on `road` if given (from distance 0).
pub fn ramp_active(
    car: &GroundEffectCar,
    trims: &[Trim],
    active: Option<&Active>,
    road: Option<&Road>,
    duration: f64,
    step: f64,
    kick: f64,
) -> Result<RampRun, AeroStudyError> {
    let n = ramp_steps(trims.len(), duration, step, kick)?;
    let (v0, v1) = (trims[0].speed, trims[trims.len() - 1].speed);
    let (table, law) = match active {
        Some(a) => {
            let table = match (a.hold, a.controller) {
                (Hold::Trim, None) => FeedforwardTable::from_trims(trims),
                _ => {
                    let mut sp: Vec<f64> = trims.iter().map(|t| t.speed).collect();
                    sp.sort_by(f64::total_cmp);
                    FeedforwardTable::new(a.controller.unwrap_or(car), a.hold, &sp)?
                }
            };
            let first = if v0 <= v1 { 0 } else { table.trims.len() - 1 };
            let law = GainLaw::fixed(car, &table.trims[first], a.gains);
            (Some(table), Some(law))
        }
        None => (None, None),
    };
    let start = match &table {
        Some(tb) => tb
            .trims
            .iter()
            .min_by(|a, b| (a.speed - v0).abs().total_cmp(&(b.speed - v0).abs()))
            .unwrap_or(&trims[0]),
        None => &trims[0],
    };
    let mut out = RampRecorder::new(n, step);
    let lp = Loop {
        car,
        table: table.as_ref(),
        gains: law.as_ref(),
        road,
    };
    let speed = |i: usize| v0 + (v1 - v0) * (i as f64 + 0.5) / n as f64;
    let end: LoopEnd = lp.simulate(&kicked(start, kick), [0.0; 2], start.flow, step, n, &speed, &mut |s| {
        out.push(s.i, s.speed, car.h_cp(s.ride_height));
    });
    let out = out.run;
    if end.steps < n || out.h_cp.iter().any(|h| !h.is_finite()) {
        return Err(AeroStudyError::Unresolved(format!(
            "the ramp produced a non-finite ride height at {:.3} m/s (reduce the step)",
            speed(end.steps)
        )));
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------
// The same runs on either car ([`Platform`]: the half-car or the full car), the active car
// holding the passive trim with fixed gains. The half-car's runs above go through the held
// loop of [`super::held`] (set points, integral action, roads), which is the half-car's only.
// ---------------------------------------------------------------------------------------

/// [`simulate`] on either car, the trim held by fixed gains (no set point, no integral action, no road) ([`Platform`]): the gains `F` (one row per actuator) act on the
/// deviation from the trim's state.
pub fn simulate_on<P: Platform>(
    car: &P,
    trim: &P::Trim,
    gains: Option<&Mat>,
    x0: &[f64],
    flow0: FlowState,
    h: f64,
    n: usize,
) -> (Vec<f64>, FlowState, Vec<f64>, [f64; 3]) {
    let d = car.dynamics(P::speed(trim));
    let xt = P::state(trim);
    let dim = d.dim();
    let m = P::INPUTS;
    let mut x = x0.to_vec();
    let mut flow = flow0;
    let mut rk = Rk4::new(dim);
    let mut hcp = Vec::with_capacity(n);
    let (mut contact, mut stalled, mut sat) = (0usize, 0usize, 0usize);
    let control = |x: &[f64]| -> [f64; 4] {
        let mut u = [0.0; 4];
        if let Some(f) = gains {
            for i in 0..m {
                let mut s = 0.0;
                for j in 0..dim {
                    s -= f[(i, j)] * (x[j] - xt[j]);
                }
                u[i] = s;
            }
        }
        u
    };
    for _ in 0..n {
        let u = control(&x);
        if (0..m).any(|i| car.force_limit(i).is_some_and(|l| u[i].abs() >= l)) {
            sat += 1;
        }
        rk.step(&mut x, h, |_, y, dy| d.rhs(y, &u[..m], flow, dy));
        let rh = d.ride_heights(&x);
        flow = car.map().next_flow(flow, rh);
        if d.contact(&x, rh) {
            contact += 1;
        }
        if flow == FlowState::Stalled {
            stalled += 1;
        }
        hcp.push(car.h_cp(rh));
    }
    let nf = n.max(1) as f64;
    (
        x,
        flow,
        hcp,
        [contact as f64 / nf, stalled as f64 / nf, sat as f64 / nf],
    )
}

/// The initial state: the trim with heave (the state named `x3` on the half-car, `heave` on
/// the full car) perturbed by `kick`.
pub fn kicked_on<P: Platform>(trim: &P::Trim, kick: f64) -> Vec<f64> {
    let mut x = P::state(trim).to_vec();
    x[P::HEAVE] += kick;
    x
}

/// One constant-speed run from the trim perturbed by `o.kick` (module docs), on either car.
pub fn run_on<P: Platform>(
    car: &P,
    trim: &P::Trim,
    gains: Option<&FixedGains>,
    o: &RunOptions,
) -> Result<(RunResult, Trace), AeroStudyError> {
    let n = o.check()?;
    let f = gains.map(|g| gain_matrix_on(car, trim, g)).transpose()?;
    let (_, _, hcp, fr) = simulate_on(
        car,
        trim,
        f.as_ref(),
        &kicked_on::<P>(trim, o.kick),
        P::flow(trim),
        o.step,
        n,
    );
    let v = P::speed(trim);
    finite(&hcp, v)?;
    let keep = (n / 4000).max(1);
    let trace = Trace {
        t: (0..n).step_by(keep).map(|i| (i + 1) as f64 * o.step).collect(),
        h_cp: hcp.iter().step_by(keep).copied().collect(),
        h: Vec::new(),
    };
    Ok((classify(v, &hcp, o.step, fr), trace))
}

/// The gains over the states of the car at this trim's speed.
pub fn gain_matrix_on<P: Platform>(car: &P, trim: &P::Trim, g: &FixedGains) -> Result<Mat, AeroStudyError> {
    Ok(g.over(&car.linear(trim, true)?))
}

/// The bifurcation diagram: the speeds of `trims` up, then down, each dwell `o.duration`
/// continuing from the last state (module docs). The first dwell starts from the first trim
/// perturbed by `o.kick`.
pub fn bifurcation_on<P: Platform>(
    car: &P,
    trims: &[P::Trim],
    gains: Option<&FixedGains>,
    o: &RunOptions,
) -> Result<Vec<SweepStep>, AeroStudyError> {
    let n = bifurcation_steps(trims.len(), o)?;
    let start = (kicked_on::<P>(&trims[0], o.kick), P::flow(&trims[0]));
    up_and_down(trims.len(), start, |i, (x, flow)| {
        let t = &trims[i];
        let f = gains.map(|g| gain_matrix_on(car, t, g)).transpose()?;
        let (xe, fe, hcp, fr) = simulate_on(car, t, f.as_ref(), &x, flow, o.step, n);
        let v = P::speed(t);
        finite(&hcp, v)?;
        Ok((classify(v, &hcp, o.step, fr), fe, (xe, fe)))
    })
}

/// The porpoising map over `speeds` × `values` on `axis` (offsets of both static ride heights,
/// or factors on both passive springs), passive and, with `gains`, active (designed once, on
/// the car itself); cells in parallel. A cell whose car has no trim at its speed (the
/// continuation fails) is left `None`. On either car ([`Platform::varied`]).
pub fn porpoising_map_on<P: Platform>(
    car: &P,
    speeds: &[f64],
    axis: MapAxis,
    offsets: &[f64],
    gains: Option<&FixedGains>,
    o: &RunOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<MapCell>, AeroStudyError> {
    let n = o.check()?;
    map_cells(car, speeds, axis, offsets, gains, progress, &|c, t, _, g| {
        let f = g.map(|g| gain_matrix_on(c, t, g)).transpose()?;
        let (_, _, hcp, fr) = simulate_on(c, t, f.as_ref(), &kicked_on::<P>(t, o.kick), P::flow(t), o.step, n);
        finite(&hcp, P::speed(t))?;
        Ok(classify(P::speed(t), &hcp, o.step, fr))
    })
}

/// One cell's run: the cell's car, its passive trim, the cell's ride-height offset and the
/// gains (None: passive).
type CellRun<'a, P> =
    dyn Fn(&P, &<P as Platform>::Trim, f64, Option<&FixedGains>) -> Result<RunResult, AeroStudyError> + Sync + 'a;

/// The porpoising map's cells over `speeds` × `offsets` on `axis`, in parallel: each cell's car
/// ([`Platform::varied`]), its trim by continuation from rest (a cell without one is left
/// `None`), and `run` passive and, with `gains`, active.
fn map_cells<P: Platform>(
    car: &P,
    speeds: &[f64],
    axis: MapAxis,
    offsets: &[f64],
    gains: Option<&FixedGains>,
    progress: &(dyn Fn(usize, usize) + Sync),
    run: &CellRun<P>,
) -> Result<Vec<MapCell>, AeroStudyError> {
    let cells = speeds.len() * offsets.len();
    if cells > MAX_CELLS {
        return Err(AeroStudyError::Invalid {
            what: "porpoising map".into(),
            value: format!("{} speeds × {} values = {cells} cells", speeds.len(), offsets.len()),
            allowed: format!("at most {MAX_CELLS} cells (40 × 40)"),
        });
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let jobs: Vec<(usize, usize)> = (0..offsets.len())
        .flat_map(|j| (0..speeds.len()).map(move |i| (i, j)))
        .collect();
    let out: Vec<Result<MapCell, AeroStudyError>> = jobs
        .par_iter()
        .map(|&(i, j)| {
            let (offset, factor) = match axis {
                MapAxis::RideHeight => (offsets[j], 1.0),
                MapAxis::Spring => (0.0, offsets[j]),
            };
            let c = car.varied(offset, factor);
            let rest = c.rest()?;
            let trim = continue_on(&c, &rest, speeds[i]).ok();
            let go = |g: Option<&FixedGains>| -> Result<Option<RunResult>, AeroStudyError> {
                let Some(t) = &trim else { return Ok(None) };
                run(&c, t, offset, g).map(Some)
            };
            let cell = MapCell {
                speed: speeds[i],
                axis_value: offsets[j],
                spring_factor: factor,
                ride_height_offset: offset,
                static_ride_height_cp: c.h_cp(c.static_ride_height()),
                passive: go(None)?,
                active: match gains {
                    Some(g) => go(Some(g))?,
                    None => None,
                },
            };
            let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(k, cells);
            Ok(cell)
        })
        .collect();
    out.into_iter().collect()
}

/// The car over a speed ramp: the speed moves linearly from the first to the last trim of
/// `trims` (increasing or decreasing, by continuation; at least two) over `duration`, the
/// equations of [`rideheight_vehicle::aero::dynamics::Dynamics`] (or the full car's) rebuilt at every step's speed (the downforce's dynamic pressure
/// and lag follow it), from the first trim perturbed by `kick`. The active car holds the
/// passive trim interpolated linearly between the neighbouring trims of the list, with the
/// fixed gains. RK4 at `step`, the speed held over a step.
pub fn ramp_on<P: Platform>(
    car: &P,
    trims: &[P::Trim],
    gains: Option<&FixedGains>,
    duration: f64,
    step: f64,
    kick: f64,
) -> Result<RampRun, AeroStudyError> {
    let n = ramp_steps(trims.len(), duration, step, kick)?;
    let (v0, v1) = (P::speed(&trims[0]), P::speed(&trims[trims.len() - 1]));
    let f = gains.map(|g| gain_matrix_on(car, &trims[0], g)).transpose()?;
    let dim = P::state(&trims[0]).len();
    let m = P::INPUTS;
    let mut x = kicked_on::<P>(&trims[0], kick);
    let mut flow = P::flow(&trims[0]);
    let mut rk = Rk4::new(dim);
    let mut out = RampRecorder::new(n, step);
    let setpoint = |v: f64| -> Vec<f64> {
        let i = trims
            .windows(2)
            .position(|w| (P::speed(&w[0]) - v) * (P::speed(&w[1]) - v) <= 0.0)
            .unwrap_or(trims.len() - 2);
        let (a, b) = (&trims[i], &trims[i + 1]);
        let (va, vb) = (P::speed(a), P::speed(b));
        let s = if vb == va {
            0.0
        } else {
            ((v - va) / (vb - va)).clamp(0.0, 1.0)
        };
        P::state(a)
            .iter()
            .zip(P::state(b))
            .map(|(p, q)| p + s * (q - p))
            .collect()
    };
    for i in 0..n {
        let v = v0 + (v1 - v0) * (i as f64 + 0.5) / n as f64;
        let d = car.dynamics(v);
        let u = match &f {
            Some(f) => {
                let xs = setpoint(v);
                let mut u = [0.0; 4];
                for r in 0..m {
                    u[r] = -(0..dim).map(|j| f[(r, j)] * (x[j] - xs[j])).sum::<f64>();
                }
                u
            }
            None => [0.0; 4],
        };
        rk.step(&mut x, step, |_, y, dy| d.rhs(y, &u[..m], flow, dy));
        let rh = d.ride_heights(&x);
        flow = car.map().next_flow(flow, rh);
        let h = car.h_cp(rh);
        if !h.is_finite() {
            return Err(AeroStudyError::Unresolved(format!(
                "the ramp produced a non-finite ride height at {v:.3} m/s (reduce the step)"
            )));
        }
        out.push(i, v, h);
    }
    Ok(out.run)
}

/// The one-sided amplitude spectrum of `y` sampled at times `t` (uniform), over its last half,
/// mean removed: `|Y(f)| = (2/N)·|Σ y_k·e^{−2πi·f·t_k}|` at `points` frequencies from `f_max/points`
/// to `f_max` (Hz), by direct summation (a sinusoid of amplitude `a` at one of the
/// frequencies reads `a`).
pub fn amplitude_spectrum(t: &[f64], y: &[f64], f_max: f64, points: usize) -> Vec<(f64, f64)> {
    let n0 = y.len() / 2;
    let (t, y) = (&t[n0..], &y[n0..]);
    let n = y.len().max(1) as f64;
    let mean = y.iter().sum::<f64>() / n;
    (1..=points)
        .map(|k| {
            let f = f_max * k as f64 / points as f64;
            let (mut re, mut im) = (0.0, 0.0);
            for (tk, yk) in t.iter().zip(y) {
                let ph = -2.0 * std::f64::consts::PI * f * tk;
                re += (yk - mean) * ph.cos();
                im += (yk - mean) * ph.sin();
            }
            (f, 2.0 / n * re.hypot(im))
        })
        .collect()
}
