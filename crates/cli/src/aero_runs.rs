//! The options of the aero platform's non-linear runs that hold a set point, integrate the
//! ride-height error or run on a road (`aero porpoise`, `aero lap`), and `rideheight aero lap`.

use crate::Failure;
use crate::aero::{Common, bryson, load_car, pretty, print};
use crate::args::{non_negative, out_dir, positive, write_dir};
use rideheight_study::aero::held::Hold;
use rideheight_study::aero::lap::{LapComparison, LapOptions, LapRun, SpeedTrace, compare};
use rideheight_study::aero::stability::DesignModel;
use rideheight_study::aero::track::{FloorTrack, Road};
use rideheight_vehicle::aero::{AeroMap, GroundEffectCar};
use rideheight_vehicle::units::Dimension;
use serde_json::json;
use std::path::PathBuf;

/// What the active car holds, its integral action and the road under it.
#[derive(clap::Args)]
pub struct ActiveArgs {
    /// What the active car holds: trim (the passive trim at each speed, no feedforward), rest
    /// (the ride heights at rest) or "front,rear", e.g. "30 mm,42 mm", with the map's static
    /// force at the current speed as feedforward.
    #[arg(long, default_value = "trim")]
    pub hold: String,
    /// Integral action on the front and rear ride heights: the integral time T_I of the
    /// augmented design (an error of Bryson's c.p. ride height held for T_I weighs as much as
    /// that error); 0: none.
    #[arg(long, default_value = "0 s", allow_hyphen_values = true)]
    pub integral: String,
    /// A road under the car: iso:A … iso:H, optionally +delay (the default: the rear on the
    /// front's track) or +independent; a seeded realisation (none: the smooth track).
    #[arg(long)]
    pub road: Option<String>,
    /// Seed of the road's realisation.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// With --road, what the floor's ride height is measured to: local (the track under each
    /// axle), averaged (the local track averaged over the floor's length: the analytic floor's
    /// floor_length, or averaged:LENGTH) or mean-plane (the paper's model).
    #[arg(long, default_value = "local")]
    pub floor: String,
}

/// The parsed [`ActiveArgs`].
pub struct Active {
    /// What the car holds.
    pub hold: Hold,
    /// The integral time (s), if any.
    pub integral: Option<f64>,
    /// The road, if any.
    pub road: Option<Road>,
}

/// `--hold`: trim, rest or two ride heights.
pub fn hold_arg(text: &str) -> Result<Hold, Failure> {
    match text.trim() {
        "trim" => Ok(Hold::Trim),
        "rest" => Ok(Hold::Rest),
        t => {
            let parts: Vec<&str> = t.split(',').map(str::trim).collect();
            if parts.len() != 2 {
                return Err(Failure::input(format!(
                    "--hold {t:?}: write trim, rest or two ride heights, front,rear, e.g. \"30 mm,42 mm\""
                )));
            }
            Ok(Hold::SetPoint([
                positive("hold", parts[0], Dimension::Length)?,
                positive("hold", parts[1], Dimension::Length)?,
            ]))
        }
    }
}

impl ActiveArgs {
    /// Checks and parses every option (before any work).
    pub fn parse(&self, car: &GroundEffectCar) -> Result<Active, Failure> {
        let hold = hold_arg(&self.hold)?;
        let ti = non_negative("integral", &self.integral, Dimension::Time)?;
        let floor = match self.floor.as_str() {
            "local" => FloorTrack::Local,
            "mean-plane" => FloorTrack::MeanPlane,
            "averaged" => match &car.map {
                AeroMap::Floor(f) => FloorTrack::Averaged(f.floor_length),
                _ => {
                    return Err(Failure::input(
                        "--floor averaged: this map has no floor length; write averaged:LENGTH, e.g. averaged:3m",
                    ));
                }
            },
            s => match s.strip_prefix("averaged:") {
                Some(l) => FloorTrack::Averaged(positive("floor", l, Dimension::Length)?),
                None => {
                    return Err(Failure::input(format!(
                        "--floor {s:?}: one of local, averaged, averaged:LENGTH, mean-plane"
                    )));
                }
            },
        };
        if self.road.is_none() && self.floor != "local" {
            return Err(Failure::input(format!(
                "--floor {}: needs --road (on the smooth track every floor sees the same track)",
                self.floor
            )));
        }
        let road = self
            .road
            .as_deref()
            .map(|r| Road::parse(r, self.seed, car.car.wheelbase(), floor))
            .transpose()?;
        Ok(Active {
            hold,
            integral: (ti > 0.0).then_some(ti),
            road,
        })
    }
}

/// Arguments of `aero lap`.
#[derive(clap::Args)]
#[command(after_long_help = concat!(units_help!(), "The non-linear car over a speed trace: the built-in aero lap (--speed-min for 2 s, accelerating to --speed-max over 10 s, 4 s there, braking to --speed-min over 3 s, 5 s there; the built-in lap of `rideheight lap` has no speed trace) or --lap FILE (a lap CSV with a speed column). The active car holds --hold with the feedforward at the current speed, its gains fixed at --design-speed against scheduled on --schedule N design speeds over the trace's range. Prints RMS and peak c.p. ride-height error, lowest ride height, floor-contact and saturation time, and whether the car porpoises, for both. Limits: a step of at most 2 ms, at most 4e6 steps per run.\n\n", out_dir_help!()))]
pub struct LapArgs {
    #[command(flatten)]
    pub(crate) common: Common,
    #[command(flatten)]
    active: ActiveArgs,
    /// Lowest speed of the built-in trace.
    #[arg(long, default_value = "30 m/s", allow_hyphen_values = true)]
    speed_min: String,
    /// Highest speed of the built-in trace.
    #[arg(long, default_value = "90 m/s", allow_hyphen_values = true)]
    speed_max: String,
    /// A lap file with a speed column instead of the built-in trace.
    #[arg(long)]
    lap: Option<PathBuf>,
    /// Integration step.
    #[arg(long, default_value = "0.5 ms", allow_hyphen_values = true)]
    step: String,
    /// Speed the fixed gains are designed at.
    #[arg(long, default_value = "60 m/s", allow_hyphen_values = true)]
    design_speed: String,
    /// Design speeds of the schedule, evenly over the trace's range (2 … 50).
    #[arg(long, default_value_t = 3)]
    schedule: usize,
    /// Bryson's rule for the designs: acceptable c.p. ride height, pitch and actuator force.
    #[arg(long, default_value = "2 mm,0.1 deg,3 kN")]
    bryson: String,
    /// The model the designs see: quasi-steady or lagged (module docs of `aero stability`).
    #[arg(long, default_value = "quasi-steady", value_parser = ["quasi-steady", "lagged"])]
    design_model: String,
}

fn run_json(r: &LapRun) -> serde_json::Value {
    let m = &r.metrics;
    json!({
        "label": r.label,
        "rms_cp_error": m.rms_cp_error,
        "peak_cp_error": m.peak_cp_error,
        "min_ride_height": m.min_ride_height,
        "floor_contact_time": m.floor_contact_time,
        "saturation_time": m.saturation_time,
        "porpoising": m.porpoising,
        "porpoising_judged": m.porpoising_judged,
        "porpoising_onset_time": m.porpoising_onset.map(|p| p.0),
        "porpoising_onset_speed": m.porpoising_onset.map(|p| p.1),
        "diverged_at": m.diverged_at,
    })
}

fn lap_json(c: &LapComparison) -> serde_json::Value {
    json!({
        "units": {"*_error": "m (c.p. ride height minus its reference)", "min_ride_height": "m", "*_time": "s", "porpoising_onset_speed": "m/s"},
        "trace": c.trace_name,
        "road": c.road,
        "options": c.options,
        "schedule_speeds": c.schedule_speeds,
        "feedforward_beyond_limit": c.feedforward_beyond_limit,
        "fixed": run_json(&c.fixed),
        "scheduled": run_json(&c.scheduled),
    })
}

/// `rideheight aero lap`.
pub fn lap(a: LapArgs) -> Result<(), Failure> {
    let step = positive("step", &a.step, Dimension::Time)?;
    let vd = positive("design-speed", &a.design_speed, Dimension::Speed)?;
    let b = bryson(&a.bryson)?;
    if !(2..=50).contains(&a.schedule) {
        return Err(Failure::input(format!(
            "--schedule {}: 2 to 50 design speeds",
            a.schedule
        )));
    }
    let model = if a.design_model == "lagged" {
        DesignModel::Lagged
    } else {
        DesignModel::QuasiSteady
    };
    let trace = match &a.lap {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| Failure::input(format!("--lap {}: {e}", p.display())))?;
            let l = rideheight_study::lap::Lap::from_csv(&p.display().to_string(), &text)
                .map_err(|e| Failure::input(format!("--lap {}: {e}", p.display())))?;
            SpeedTrace::from_lap(&l)?
        }
        None => SpeedTrace::builtin(
            positive("speed-min", &a.speed_min, Dimension::Speed)?,
            positive("speed-max", &a.speed_max, Dimension::Speed)?,
        )?,
    };
    let n = trace.duration() / step;
    if !(step <= 2e-3 && n >= 30.0 && n <= rideheight_study::aero::lap::MAX_STEPS as f64) {
        return Err(Failure::input(format!(
            "--step {}: {n:.3e} steps over the {:.1} s lap; a step of at most 2 ms and 30 to {} steps",
            a.step,
            trace.duration(),
            rideheight_study::aero::lap::MAX_STEPS
        )));
    }
    let dest = a.common.out.as_ref().map(|d| out_dir(d, a.common.force)).transpose()?;
    let car = load_car(&a.common)?;
    let act = a.active.parse(&car)?;
    let o = LapOptions {
        step,
        design_speed: vd,
        schedule: a.schedule,
        bryson: b,
        model,
        integral_time: act.integral,
        hold: act.hold,
    };
    let road = act
        .road
        .map(|r| r.tabulated(trace.range().1 * trace.duration() + 10.0))
        .transpose()?;
    let prog = crate::progress::Progress::new("aero lap: fixed and scheduled runs", Some(2), true);
    let c = compare(&car, &trace, road.as_ref(), &o, &|k, _| prog.set(k as u64))?;
    prog.finish();
    let json = lap_json(&c);
    if let Some(d) = &dest {
        let dir = write_dir(d, |p| rideheight_study::aero::lap_report::write_lap(&car, &c, &json, p))?;
        eprintln!("wrote {}", dir.join("aero-lap.html").display());
    }
    if a.common.json {
        return print(&pretty(&json));
    }
    let mut t = format!(
        "{}\nmap: {}\nlap: {}\nroad: {}\nholding {}; schedule on {} speeds ({} m/s)\n",
        car.car.name,
        car.map.describe(),
        c.trace_name,
        c.road.as_deref().unwrap_or("smooth"),
        o.hold.label(&car),
        c.schedule_speeds.len(),
        c.schedule_speeds
            .iter()
            .map(|v| format!("{v:.1}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if c.feedforward_beyond_limit > 0.0 {
        t.push_str(&format!(
            "note: the feedforward alone is beyond a force limit over {:.0} % of the lap\n",
            c.feedforward_beyond_limit * 100.0
        ));
    }
    t.push_str("                                   fixed      scheduled\n");
    let mm = |f: &dyn Fn(&LapRun) -> f64| format!("{:>12.3} {:>12.3}", f(&c.fixed) * 1e3, f(&c.scheduled) * 1e3);
    let s = |f: &dyn Fn(&LapRun) -> f64| format!("{:>12.3} {:>12.3}", f(&c.fixed), f(&c.scheduled));
    t.push_str(&format!(
        "  RMS c.p. error (mm)      {}\n",
        mm(&|r| r.metrics.rms_cp_error)
    ));
    t.push_str(&format!(
        "  peak c.p. error (mm)     {}\n",
        mm(&|r| r.metrics.peak_cp_error)
    ));
    t.push_str(&format!(
        "  lowest ride height (mm)  {}\n",
        mm(&|r| r.metrics.min_ride_height)
    ));
    t.push_str(&format!(
        "  floor on track (s)       {}\n",
        s(&|r| r.metrics.floor_contact_time)
    ));
    t.push_str(&format!(
        "  at force limit (s)       {}\n",
        s(&|r| r.metrics.saturation_time)
    ));
    let p = |r: &LapRun| match (r.metrics.porpoising_onset, r.metrics.diverged_at) {
        (_, Some(t)) => format!("diverged at {t:.2} s"),
        (Some((t, v)), None) => format!("from {t:.2} s ({v:.1} m/s)"),
        (None, None) if !r.metrics.porpoising_judged => "not judged on a road".into(),
        (None, None) => "no".into(),
    };
    t.push_str(&format!(
        "  porpoising               fixed: {}; scheduled: {}\n",
        p(&c.fixed),
        p(&c.scheduled)
    ));
    print(&t)
}
