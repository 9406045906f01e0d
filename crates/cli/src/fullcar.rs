//! `rideheight fullcar`: the full car's design and stationary analysis on four wheel tracks.
//! Parse → typed options → [`rideheight_study::fullcar`] → print.

use crate::Failure;
use rideheight_study::fullcar::{FullCarAnalysis, FullCarDesign, analyze, design, weights_by_name};
use rideheight_vehicle::four_tracks::FourTracks;
use rideheight_vehicle::fullcar::FullCarParams;
use rideheight_vehicle::road::{DEFAULT_PADE_ORDER, IsoClass, RoadModel};
use serde_json::json;

/// Arguments of `rideheight fullcar`.
#[derive(clap::Args)]
#[command(after_long_help = concat!(
    "The full car: heave, pitch and roll on four corners, per-corner actuators (the half-car's per-axle values split between the two corners), designed by (27)–(28) on four ISO 8608 wheel tracks with a left–right coherence, the rear on the front's tracks wheelbase/speed later, and analysed exactly (one Lyapunov equation). Prints the gains, the closed-loop modes with what moves in them, and every RMS value (or --json).\n\n",
    "The weights: by default Bryson's rule on acceptable RMS values (--bryson \"CPDP,pitch,roll,force per corner\", default \"2 mm,0.1 deg,0.1 deg,1.5 kN\"): Q = diag(1/CPDP², 1/pitch², 1/roll²), R = I/force². Or --q on named outputs (CPDP, pitch, roll, heave, warp, ride_height_fl|fr|rl|rr, ride_height_front|rear; others 0) with --r per corner (2 per corner is the half-car's R = 1 per axle: each corner carries half the axle's force)."
))]
pub struct FullCarArgs {
    /// The car: a full-car file (TOML; `rideheight car init --full FILE` writes one),
    /// builtin:march-83c-full (the paper's car on four corners) or
    /// builtin:march-83c-active-full (the second built-in car on four corners).
    #[arg(long, default_value = "builtin:march-83c-active-full")]
    car: String,
    /// ISO 8608 road class A … H at the car's speed.
    #[arg(long, default_value = "C")]
    road: String,
    /// Bryson's rule: acceptable RMS CPDP, pitch, roll and force per corner, with units.
    #[arg(long, default_value = "2 mm,0.1 deg,0.1 deg,1.5 kN", conflicts_with = "q")]
    bryson: String,
    /// Output weights by name instead, e.g. "CPDP=1e6,pitch=1e6,roll=1e6" (others 0).
    #[arg(long)]
    q: Option<String>,
    /// Input weight per corner force with --q (> 0).
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true, requires = "q")]
    r: f64,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
}

/// Arguments of `rideheight fullcar`: the design's, and where to write the results.
#[derive(clap::Args)]
pub struct FullCarCommand {
    #[command(flatten)]
    design: FullCarArgs,
    /// Also write fullcar.html, fullcar.csv and fullcar.json into this directory.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// With --out: write beside files rideheight did not write (never replacing them).
    #[arg(long)]
    force: bool,
}

/// The typed options of the command.
struct Options {
    car: FullCarParams,
    road: FourTracks,
    q: Vec<(String, f64)>,
    r: f64,
    json: bool,
}

fn options(a: FullCarArgs) -> Result<Options, Failure> {
    let car = match a.car.strip_prefix("builtin:") {
        Some(name) => FullCarParams::builtin(name)?,
        None => {
            let text = std::fs::read_to_string(&a.car)
                .map_err(|e| Failure::input(format!("--car {}: cannot read the car file: {e}", a.car)))?;
            FullCarParams::from_toml(&text).map_err(|e| Failure::input(format!("--car {}: {e}", a.car)))?
        }
    };
    let class = IsoClass::parse(a.road.trim_start_matches("iso:"))?;
    let base = RoadModel::iso(class, car.speed, 0.01);
    let tau = car.wheelbase() / car.speed;
    let road = FourTracks::new(base, car.track[0], car.speed, Some((tau, DEFAULT_PADE_ORDER)))?;
    let (q, r) = match &a.q {
        Some(text) => {
            if !(a.r > 0.0 && a.r.is_finite()) {
                return Err(Failure::input(format!(
                    "--r {}: the input weight must be a finite number greater than zero",
                    a.r
                )));
            }
            (named_q(text)?, a.r)
        }
        None => bryson(&a.bryson)?,
    };
    Ok(Options {
        car,
        road,
        q,
        r,
        json: a.json,
    })
}

/// Output weights by name from "NAME=WEIGHT,…" ([`rideheight_study::weights::named`]).
pub(crate) fn named_q(text: &str) -> Result<Vec<(String, f64)>, Failure> {
    rideheight_study::weights::named(text).map_err(crate::args::weights_failure)
}

/// Bryson's rule from "CPDP,pitch,roll,force" ([`rideheight_study::weights::bryson_full`]).
pub(crate) fn bryson(text: &str) -> Result<(Vec<(String, f64)>, f64), Failure> {
    rideheight_study::weights::bryson_full(text).map_err(crate::args::weights_failure)
}

/// Runs `rideheight fullcar`.
pub fn fullcar(c: FullCarCommand) -> Result<(), Failure> {
    let dest = match &c.out {
        Some(d) => Some(crate::args::out_dir(d, c.force)?),
        None => None,
    };
    let o = options(c.design)?;
    let sys = rideheight_vehicle::fullcar::model(&o.car)?;
    let q: Vec<(&str, f64)> = o.q.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    let w = weights_by_name(&sys, &q, o.r)?;
    let d = design(&o.car, &o.road, &w)?;
    let an = analyze(&o.car, &d, &o.road)?;
    let json = to_json(&o.car, &d, &an);
    if let Some(dest) = &dest {
        let label = d.describe();
        let dir = crate::args::write_dir(dest, |p| {
            rideheight_study::fullcar_report::write_fullcar(&o.car.name, &label, &d, &an, &json, p)
        })?;
        eprintln!("wrote {}", dir.join("fullcar.html").display());
    }
    if o.json {
        print(&format!(
            "{}\n",
            serde_json::to_string_pretty(&json).expect("serializable")
        ))?;
    } else {
        print(&table(&o.car, &d, &an))?;
    }
    Ok(())
}

pub(crate) fn to_json(car: &FullCarParams, d: &FullCarDesign, an: &FullCarAnalysis) -> serde_json::Value {
    let sys = &d.sys;
    let gains: Vec<serde_json::Value> = sys
        .inputs
        .iter()
        .enumerate()
        .map(|(i, u)| {
            json!({
                "input": u.name,
                "unit": format!("{} per state unit", u.unit),
                "gains": sys.states.iter().enumerate().map(|(j, s)| json!({"state": s.name, "unit": s.unit, "gain": d.regulator.f1[(i, j)]})).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({
        "car": car,
        "outputs": sys.outputs.iter().zip(&d.weights.q).map(|(s, q)| json!({"name": s.name, "unit": s.unit, "weight": q})).collect::<Vec<_>>(),
        "input_weight_per_corner": d.weights.r.first(),
        "F1": gains,
        "riccati": d.regulator.riccati,
        "analysis": an,
    })
}

/// The design's `F1` by corner and state (zero gains left out) and its closed-loop modes, as
/// text lines appended to `o`.
pub(crate) fn gains_and_modes(d: &FullCarDesign, modes: &[rideheight_study::fullcar::NamedMode], o: &mut String) {
    use std::fmt::Write as _;
    let sys = &d.sys;
    let _ = writeln!(o, "F1 (N per state unit), u = −F1·x − F2·x_d:");
    for (i, u) in sys.inputs.iter().enumerate() {
        let row: Vec<String> = sys
            .states
            .iter()
            .enumerate()
            .filter(|(j, _)| d.regulator.f1[(i, *j)] != 0.0)
            .map(|(j, s)| format!("{} {:.4e}", s.name, d.regulator.f1[(i, j)]))
            .collect();
        let _ = writeln!(o, "  {}: {}", u.name, row.join(", "));
    }
    let _ = writeln!(o, "closed-loop modes:");
    for m in modes {
        let _ = writeln!(
            o,
            "  {:>10.4} {:>+10.4}i  {:7.2} Hz  damping {:6.3}  {}",
            m.eigenvalue[0], m.eigenvalue[1], m.frequency_hz, m.damping_ratio, m.kind
        );
    }
}

pub(crate) fn table(car: &FullCarParams, d: &FullCarDesign, an: &FullCarAnalysis) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let _ = writeln!(o, "{}", car.name);
    let _ = writeln!(o, "{}; road: {}", d.describe(), an.road);
    gains_and_modes(d, &an.modes, &mut o);
    let _ = writeln!(o, "stationary RMS values on the random road (exact):");
    for q in &an.quantities {
        match q.value {
            Some(v) => {
                let _ = writeln!(o, "  {:28} {:>14.6e} {}", q.name, v, q.unit);
            }
            None => {
                let _ = writeln!(
                    o,
                    "  {:28} {:>14} ({})",
                    q.name,
                    "unbounded",
                    q.unbounded_because.as_deref().unwrap_or("")
                );
            }
        }
    }
    o
}

/// Arguments of `rideheight lap`.
#[derive(clap::Args)]
#[command(after_long_help = concat!(
    "The full car over a lap: the lap's measured accelerations (braking, traction, cornering) drive the car on a smooth road, and three runs are compared: the passive car, the active car with feedback alone, and with the optimal feedforward of the measured accelerations as well. The design is `rideheight fullcar`'s (same --car, --bryson, --q, --r; the road's design on ISO --road).\n\n",
    "A lap file (--lap) is CSV with the header `time (s), a_x (g), a_y (g)` or `time (s), speed (km/h), a_x (g), a_y (g)` (any units, in brackets), times increasing; with a speed column the aero stiffness follows the speed (the gains stay those of the design speed); without it the built-in synthetic lap runs (straight, braking at 2.5 g, a corner at 3 g, exit at 0.8 g; 12 s). Writes lap.html, lap.csv, lap.json and the figures (SVG, PNG) into --out.\n\n",
    "Limits: at most 2e5 steps over the lap (200 s at 1 ms), a step of at most 1/100 of the lap and a tenth of the period of the car's fastest mode, accelerations up to 20 g, lap files up to 50 MB.\n\n",
    out_dir_help!()
))]
pub struct LapArgs {
    #[command(flatten)]
    design: FullCarArgs,
    /// Lap file (CSV: time, a_x, a_y with units in the header); default: the built-in lap.
    #[arg(long)]
    lap: Option<std::path::PathBuf>,
    /// Simulation step, e.g. "1 ms" (bare number: s).
    #[arg(long, default_value = "1 ms", allow_hyphen_values = true)]
    step: String,
    /// Output directory.
    #[arg(long, default_value = "results/lap")]
    out: std::path::PathBuf,
    /// Write beside files rideheight did not write (never replacing or removing them).
    #[arg(long)]
    force: bool,
}

/// Runs `rideheight lap`.
pub fn lap(a: LapArgs) -> Result<(), Failure> {
    use rideheight_study::lap::{Lap, LapControl, run_lap, write_lap};
    let h = crate::args::time("step", &a.step)?;
    let lap = match &a.lap {
        Some(path) => {
            let size = std::fs::metadata(path)
                .map_err(|e| Failure::input(format!("--lap {}: {e}", path.display())))?
                .len();
            if size > rideheight_study::lap::MAX_LAP_FILE_BYTES {
                return Err(Failure::input(format!(
                    "--lap {}: {size} bytes; a lap file is at most {} bytes",
                    path.display(),
                    rideheight_study::lap::MAX_LAP_FILE_BYTES
                )));
            }
            let text =
                std::fs::read_to_string(path).map_err(|e| Failure::input(format!("--lap {}: {e}", path.display())))?;
            Lap::from_csv(&path.display().to_string(), &text)?
        }
        None => Lap::synthetic(),
    };
    let steps = lap.duration() / h;
    if !(1.0..=rideheight_study::lap::MAX_LAP_STEPS as f64).contains(&steps.round()) {
        return Err(Failure::input(format!(
            "--step \"{}\" gives {steps:.3e} steps over the {:.3e} s lap; at most {:e}",
            a.step,
            lap.duration(),
            rideheight_study::lap::MAX_LAP_STEPS as f64
        )));
    }
    let dest = crate::args::out_dir(&a.out, a.force)?;
    let json = a.design.json;
    let o = options(a.design)?;
    let sys = rideheight_vehicle::fullcar::model(&o.car)?;
    let q: Vec<(&str, f64)> = o.q.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    let w = weights_by_name(&sys, &q, o.r)?;
    let d = design(&o.car, &o.road, &w)?;
    let mut controls = vec![LapControl::Feedback, LapControl::FeedbackAndFeedforward];
    if rideheight_study::lap::lap_run_is_stable(&d, &lap, LapControl::Passive)? {
        controls.insert(0, LapControl::Passive);
    } else {
        eprintln!(
            "note: the passive car is unstable on this lap (its negative aero spring has too little spring against it); it is left out of the lap"
        );
    }
    let runs = controls
        .iter()
        .map(|&c| run_lap(&d, &lap, c, h))
        .collect::<Result<Vec<_>, _>>()?;
    let label = format!("{}, designed on {}", d.describe(), o.road.describe());
    let dir = crate::args::write_dir(&dest, |p| write_lap(&o.car.name, &label, &d, &lap, &runs, h, p))?;
    let idx = |n: &str| sys.outputs.iter().position(|s| s.name == n).expect("output");
    use std::fmt::Write as _;
    let mut text = String::new();
    if json {
        let v: Vec<serde_json::Value> = runs
            .iter()
            .map(|r| json!({"run": r.control.label(), "peak_pitch_rad": r.peak(idx("pitch")), "peak_roll_rad": r.peak(idx("roll")), "peak_ride_height_fl_m": r.peak(idx("ride_height_fl")), "peak_force_N": r.u.amax()}))
            .collect();
        let _ = writeln!(
            text,
            "{}",
            serde_json::to_string_pretty(&json!({"lap": lap.name, "runs": v})).expect("serializable")
        );
    } else {
        let _ = writeln!(text, "{} over {} ({:.1} s):", o.car.name, lap.name, lap.duration());
        for r in &runs {
            let _ = writeln!(
                text,
                "  {:40} peak pitch {:6.3} deg, roll {:6.3} deg, front-left ride height {:6.2} mm, force {:6.2} kN",
                r.control.label(),
                r.peak(idx("pitch")).to_degrees(),
                r.peak(idx("roll")).to_degrees(),
                r.peak(idx("ride_height_fl")) * 1e3,
                r.u.amax() / 1e3
            );
        }
    }
    print(&text)?;
    eprintln!("wrote {}", dir.join("lap.html").display());
    Ok(())
}

/// Writes `text` to standard output; a reader that stopped reading (a closed pipe, `| head`)
/// is not an error.
pub(crate) fn print(text: &str) -> Result<(), Failure> {
    use std::io::Write as _;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(Failure::compute(format!("writing to standard output: {e}")))
        }
        _ => Ok(()),
    }
}
