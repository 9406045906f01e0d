//! The non-linear car over a lap's speed trace, with gains fixed at one design speed against
//! gains scheduled on speed: the closed loop of [`super::held`] (held set point or passive
//! trim as reference, the feedforward at the current speed, optional integral action), the
//! speed following the trace, on a smooth track or a road ([`super::track`]).
//!
//! # The speed trace
//!
//! The built-in lap of [`crate::lap`] gives accelerations and no speed, so the aero lap has a
//! built-in speed trace of its own ([`SpeedTrace::builtin`]): a corner exit at the lowest
//! speed, a straight accelerating to the highest, a braking zone and a slow corner, linear
//! between the corners of the profile; a lap file with a speed column
//! ([`crate::lap::Lap::from_csv`]) gives its own trace.
//!
//! # What is measured
//!
//! Over the whole lap: the RMS and the peak of the c.p. ride-height error `h_cp − h_cp,ref(V)`
//! (to the track the floor sees), the lowest ride height at either axle, the time the floor is
//! on the track, the time an actuator is at its force limit, and whether the car porpoises:
//! the error, split into consecutive windows of [`WINDOW`] with each window's least-squares
//! line removed, has a peak-to-peak above [`PORPOISE_THRESHOLD`] in at least
//! [`PORPOISE_WINDOWS`] consecutive windows while oscillating (at least two upward crossings
//! of the line in each; windows after the first [`SETTLE`] seconds), or the run diverges (a ride height beyond ±[`DIVERGED`] from the
//! reference, or a non-finite state), which ends it. On a road the detector is not applied (the
//! road's response alone exceeds the threshold), only a divergence is reported.

use super::AeroStudyError;
use super::held::{FeedforwardTable, GainLaw, Hold, Loop, design, reference_trim};
use super::schedule::Schedule;
use super::stability::{DesignModel, FixedGains};
use super::track::Road;
use rideheight_vehicle::aero::GroundEffectCar;
use rideheight_vehicle::aero::trim::Trim;
use serde::Serialize;

/// Windows of the porpoising detector (s).
pub const WINDOW: f64 = 0.5;
/// The first seconds of a lap, the start's transient, are not judged by the porpoising
/// detector (the run starts in the reference trim, which a car at its force limits cannot hold).
pub const SETTLE: f64 = 2.0;
/// Peak-to-peak c.p. ride-height error of a porpoising window (m).
pub const PORPOISE_THRESHOLD: f64 = 2e-3;
/// Consecutive windows above the threshold that make porpoising.
pub const PORPOISE_WINDOWS: usize = 4;
/// A ride height this far from its reference ends the run as diverged (m).
pub const DIVERGED: f64 = 0.2;
/// At most this many steps in a lap run.
pub const MAX_STEPS: usize = 4_000_000;

/// A speed trace, linear between samples.
#[derive(Clone, Debug, Serialize)]
pub struct SpeedTrace {
    /// What it is.
    pub name: String,
    /// Time (s), increasing, from 0.
    pub t: Vec<f64>,
    /// Speed (m/s).
    pub v: Vec<f64>,
}

impl SpeedTrace {
    /// The built-in trace (module docs) between `low` and `high` (m/s), 24 s: `low` for 2 s,
    /// accelerating to `high` over 10 s, `high` for 4 s, braking to `low` over 3 s, `low` for 5 s.
    pub fn builtin(low: f64, high: f64) -> Result<Self, AeroStudyError> {
        if !(low > 0.0 && high >= low && high <= crate::lap::MAX_SPEED) {
            return Err(AeroStudyError::Invalid {
                what: "lap speeds".into(),
                value: format!("{low}…{high} m/s"),
                allowed: format!("0 < lowest ≤ highest ≤ {} m/s", crate::lap::MAX_SPEED),
            });
        }
        Ok(Self {
            name: format!(
                "built-in aero lap: {low:.0} m/s for 2 s, accelerating to {high:.0} m/s over 10 s, 4 s at {high:.0} m/s, braking to {low:.0} m/s over 3 s, 5 s at {low:.0} m/s"
            ),
            t: vec![0.0, 2.0, 12.0, 16.0, 19.0, 24.0],
            v: vec![low, low, high, high, low, low],
        })
    }

    /// The speed trace of a lap that has one.
    pub fn from_lap(lap: &crate::lap::Lap) -> Result<Self, AeroStudyError> {
        let v = lap.speed.clone().ok_or_else(|| AeroStudyError::Invalid {
            what: "lap".into(),
            value: lap.name.clone(),
            allowed: "a lap with a speed column (the aero lap follows the speed)".into(),
        })?;
        if v.iter().any(|&x| !(x > 0.0)) {
            return Err(AeroStudyError::Invalid {
                what: "lap speed".into(),
                value: "a speed of 0 or less".into(),
                allowed: "speeds greater than 0 throughout".into(),
            });
        }
        let t0 = lap.t[0];
        Ok(Self {
            name: lap.name.clone(),
            t: lap.t.iter().map(|t| t - t0).collect(),
            v,
        })
    }

    /// The speed at `t`, held beyond the ends.
    pub fn at(&self, t: f64) -> f64 {
        let k = self.t.partition_point(|&x| x <= t);
        if k == 0 {
            return self.v[0];
        }
        if k >= self.t.len() {
            return self.v[self.v.len() - 1];
        }
        let (t0, t1) = (self.t[k - 1], self.t[k]);
        self.v[k - 1] + (self.v[k] - self.v[k - 1]) * (t - t0) / (t1 - t0)
    }

    /// Duration (s).
    pub fn duration(&self) -> f64 {
        self.t[self.t.len() - 1]
    }

    /// Lowest and highest speed (m/s).
    pub fn range(&self) -> (f64, f64) {
        self.v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| (a.0.min(v), a.1.max(v)))
    }
}

/// Options of the aero lap.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct LapOptions {
    /// Integration step (s).
    pub step: f64,
    /// The fixed gains' design speed (m/s).
    pub design_speed: f64,
    /// Design speeds of the schedule, evenly over the trace's range (2 … 50).
    pub schedule: usize,
    /// Bryson's acceptable c.p. ride height, pitch and force.
    pub bryson: [f64; 3],
    /// The model the designs see.
    pub model: DesignModel,
    /// Integral time `T_I` of the integral action (s; None: none).
    pub integral_time: Option<f64>,
    /// What the active car holds.
    pub hold: Hold,
}

/// What a lap run measured (module docs).
#[derive(Clone, Debug, Serialize)]
pub struct LapMetrics {
    /// RMS c.p. ride-height error (m).
    pub rms_cp_error: f64,
    /// Peak |c.p. ride-height error| (m).
    pub peak_cp_error: f64,
    /// Lowest ride height at either axle (m).
    pub min_ride_height: f64,
    /// Time the floor was on the track (s).
    pub floor_contact_time: f64,
    /// Time an actuator was at its force limit (s).
    pub saturation_time: f64,
    /// Whether the car porpoised (or diverged). On a road the detector is not applied (the
    /// road's own response exceeds its threshold): only a divergence counts there.
    pub porpoising: bool,
    /// Whether the porpoising detector was applied (false on a road).
    pub porpoising_judged: bool,
    /// Time and speed where porpoising was first detected (start of the first window of the
    /// run of windows; s, m/s).
    pub porpoising_onset: Option<(f64, f64)>,
    /// Time the run diverged and ended (s), if it did.
    pub diverged_at: Option<f64>,
}

/// Time traces of a lap run, every `keep`-th step.
#[derive(Clone, Debug, Default, Serialize)]
pub struct LapTrace {
    /// Time (s).
    pub t: Vec<f64>,
    /// Speed (m/s).
    pub speed: Vec<f64>,
    /// Front, rear ride height (m).
    pub ride_height: Vec<[f64; 2]>,
    /// Front, rear reference ride height (m).
    pub ride_height_ref: Vec<[f64; 2]>,
    /// Front, rear actuator force command after clipping (N).
    pub force: Vec<[f64; 2]>,
}

/// One lap run.
#[derive(Clone, Debug, Serialize)]
pub struct LapRun {
    /// "fixed gains (…)" or "scheduled gains (…)".
    pub label: String,
    /// The metrics.
    pub metrics: LapMetrics,
    /// The traces.
    pub trace: LapTrace,
}

/// The fixed against the scheduled run.
#[derive(Clone, Debug, Serialize)]
pub struct LapComparison {
    /// The speed trace.
    pub trace_name: String,
    /// The road, if any.
    pub road: Option<String>,
    /// The options.
    pub options: LapOptions,
    /// The fixed gains.
    pub fixed: LapRun,
    /// The scheduled gains.
    pub scheduled: LapRun,
    /// The schedule's design speeds (m/s).
    pub schedule_speeds: Vec<f64>,
    /// Fraction of the lap where the feedforward alone is beyond a force limit (the set point
    /// cannot be held there).
    pub feedforward_beyond_limit: f64,
}

/// The reference table over the trace's range at 1 m/s spacing (at least 2 speeds, at most
/// [`super::MAX_SPEEDS`]).
fn table_speeds(lo: f64, hi: f64) -> Vec<f64> {
    let hi = hi.max(lo + 1.0);
    let n = (((hi - lo) / 1.0).ceil() as usize + 1).clamp(2, super::MAX_SPEEDS);
    (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect()
}

/// One lap run of `law` about `table` (module docs).
pub fn run(
    car: &GroundEffectCar,
    trace: &SpeedTrace,
    table: &FeedforwardTable,
    law: &GainLaw,
    road: Option<&Road>,
    step: f64,
    label: String,
) -> Result<LapRun, AeroStudyError> {
    let n = (trace.duration() / step).round() as usize;
    if !(step > 0.0 && step <= 2e-3 && (30..=MAX_STEPS).contains(&n)) {
        return Err(AeroStudyError::Invalid {
            what: "lap step".into(),
            value: format!("{step} s ({n} steps)"),
            allowed: format!("a step in (0, 2 ms] and 30 to {MAX_STEPS} steps"),
        });
    }
    let v0 = trace.at(0.0);
    let start: Trim = {
        let t = &table.trims;
        let k = t.partition_point(|q| q.speed <= v0).clamp(1, t.len()) - 1;
        t[k].clone()
    };
    let lp = Loop {
        car,
        table: Some(table),
        gains: Some(law),
        road,
    };
    let keep = (n / 6000).max(1);
    let win = (WINDOW / step).round().max(2.0) as usize;
    let mut tr = LapTrace::default();
    let (mut sum2, mut peak, mut hmin) = (0.0, 0.0f64, f64::INFINITY);
    let (mut contact, mut sat) = (0usize, 0usize);
    let mut window: Vec<f64> = Vec::with_capacity(win);
    let mut above = 0usize;
    let mut onset: Option<(f64, f64)> = None;
    let mut run_start: Option<(f64, f64)> = None;
    let mut diverged: Option<f64> = None;
    let mut count = 0usize;
    let speed = |i: usize| trace.at((i as f64 + 0.5) * step);
    // Stop at divergence: the observer cannot end the loop, so it runs in pieces.
    let chunk = win;
    let (mut x, mut xi, mut flow) = (start.x.clone(), [0.0; 2], start.flow);
    let mut i0 = 0usize;
    while i0 < n && diverged.is_none() {
        let m = chunk.min(n - i0);
        let off = i0;
        let end = lp.simulate(&x, xi, flow, step, m, &|i| speed(off + i), &mut |s| {
            let i = off + s.i;
            let t = (i + 1) as f64 * step;
            let e = car.h_cp(s.ride_height) - car.h_cp(s.ride_height_ref);
            if diverged.is_some() {
                return;
            }
            if (0..2).any(|k| (s.ride_height[k] - s.ride_height_ref[k]).abs() > DIVERGED) {
                diverged = Some(t);
                return;
            }
            count += 1;
            sum2 += e * e;
            peak = peak.max(e.abs());
            hmin = hmin.min(s.ride_height[0].min(s.ride_height[1]));
            contact += usize::from(s.ride_height[0] < 0.0 || s.ride_height[1] < 0.0);
            sat += usize::from(s.saturated);
            if i.is_multiple_of(keep) {
                tr.t.push(t);
                tr.speed.push(s.speed);
                tr.ride_height.push(s.ride_height);
                tr.ride_height_ref.push(s.ride_height_ref);
                tr.force.push(s.force);
            }
            if t > SETTLE {
                window.push(e);
            }
            if window.len() == win {
                let (p2p, ups) = detrended(&window);
                if p2p > PORPOISE_THRESHOLD && ups >= 2 {
                    if above == 0 {
                        run_start = Some((t - WINDOW, s.speed));
                    }
                    above += 1;
                    if above >= PORPOISE_WINDOWS && onset.is_none() {
                        onset = run_start;
                    }
                } else {
                    above = 0;
                }
                window.clear();
            }
        });
        if end.steps < m {
            diverged = Some((off + end.steps + 1) as f64 * step);
        }
        (x, xi, flow) = (end.x, end.xi, end.flow);
        i0 += m;
    }
    let nf = count.max(1) as f64;
    Ok(LapRun {
        label,
        metrics: LapMetrics {
            rms_cp_error: (sum2 / nf).sqrt(),
            peak_cp_error: peak,
            min_ride_height: hmin,
            floor_contact_time: contact as f64 * step,
            saturation_time: sat as f64 * step,
            porpoising: (road.is_none() && onset.is_some()) || diverged.is_some(),
            porpoising_judged: road.is_none(),
            porpoising_onset: if road.is_none() { onset } else { None },
            diverged_at: diverged,
        },
        trace: tr,
    })
}

/// Peak-to-peak of `y` about its least-squares line, and the upward crossings of the line.
fn detrended(y: &[f64]) -> (f64, usize) {
    let n = y.len() as f64;
    let tm = (n - 1.0) / 2.0;
    let ym = y.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in y.iter().enumerate() {
        let d = i as f64 - tm;
        sxy += d * (v - ym);
        sxx += d * d;
    }
    let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let r: Vec<f64> = y
        .iter()
        .enumerate()
        .map(|(i, v)| v - ym - b * (i as f64 - tm))
        .collect();
    let (lo, hi) = r
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| (a.0.min(v), a.1.max(v)));
    let ups = (1..r.len()).filter(|&i| r[i - 1] < 0.0 && r[i] >= 0.0).count();
    (hi - lo, ups)
}

/// The lap with fixed gains (designed at `o.design_speed`) against gains scheduled on
/// `o.schedule` speeds over the trace's range, both about the same reference and
/// feedforward (module docs); `progress(k, 2)` after each run.
pub fn compare(
    car: &GroundEffectCar,
    trace: &SpeedTrace,
    road: Option<&Road>,
    o: &LapOptions,
    progress: &dyn Fn(usize, usize),
) -> Result<LapComparison, AeroStudyError> {
    if !(2..=50).contains(&o.schedule) {
        return Err(AeroStudyError::Invalid {
            what: "schedule".into(),
            value: o.schedule.to_string(),
            allowed: "2 to 50 design speeds".into(),
        });
    }
    let (lo, hi) = trace.range();
    let table = FeedforwardTable::new(car, o.hold, &table_speeds(lo, hi))?;
    let td = reference_trim(car, o.hold, o.design_speed)?;
    let fixed_g = design(car, &td, o.bryson, o.model, o.integral_time)?;
    let ds = super::speed_grid(lo, hi.max(lo + 1.0), o.schedule)?;
    let points = ds
        .iter()
        .map(|&v| {
            design(
                car,
                &reference_trim(car, o.hold, v)?,
                o.bryson,
                o.model,
                o.integral_time,
            )
        })
        .collect::<Result<Vec<FixedGains>, _>>()?;
    let sched = Schedule { points };
    let at = &table.trims[0];
    let lim = car.car.force_limit;
    let beyond = {
        let n = 2000;
        (0..n)
            .filter(|&k| {
                let v = trace.at(trace.duration() * (k as f64 + 0.5) / n as f64);
                let t = &table.trims;
                let j = t.partition_point(|q| q.speed <= v).clamp(1, t.len() - 1) - 1;
                let s = ((v - t[j].speed) / (t[j + 1].speed - t[j].speed)).clamp(0.0, 1.0);
                (0..2).any(|i| {
                    let u = t[j].actuator_force[i] + s * (t[j + 1].actuator_force[i] - t[j].actuator_force[i]);
                    lim[i].is_some_and(|l| u.abs() > l)
                })
            })
            .count() as f64
            / n as f64
    };
    let fixed = run(
        car,
        trace,
        &table,
        &GainLaw::fixed(car, at, &fixed_g),
        road,
        o.step,
        format!("fixed gains (designed at {:.1} m/s)", o.design_speed),
    )?;
    progress(1, 2);
    let scheduled = run(
        car,
        trace,
        &table,
        &GainLaw::scheduled(car, at, &sched),
        road,
        o.step,
        format!(
            "scheduled gains ({} design speeds, {:.0}…{:.0} m/s)",
            o.schedule, lo, hi
        ),
    )?;
    progress(2, 2);
    Ok(LapComparison {
        trace_name: trace.name.clone(),
        road: road.map(|r| r.name.clone()),
        options: *o,
        fixed,
        scheduled,
        schedule_speeds: ds,
        feedforward_beyond_limit: beyond,
    })
}
