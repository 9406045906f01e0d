//! `rideheight aero show|trim|stability|porpoise`: the aero platform. Parse → typed options →
//! [`rideheight_study::aero`] → print (a table, or `--json` in SI units with named fields);
//! `--out DIR` writes the HTML page with its figures, JSON and CSV.

use crate::Failure;
use crate::args::{out_dir, positive, write_dir};
use rideheight_study::aero::held::Hold;
use rideheight_study::aero::porpoise::{self, MapCell, RunOptions, SweepStep};
use rideheight_study::aero::report::{self, PorpoiseResults};
use rideheight_study::aero::schedule::Schedule;
use rideheight_study::aero::stability::{DesignModel, FixedGains, StabilityCurve, design_at, stability_curve};
use rideheight_study::aero::trim::{TrimSweep, continue_to, trim_sweep};
use rideheight_study::aero::{AeroStudyError, speed_grid};
use rideheight_vehicle::aero::grid::GridMap;
use rideheight_vehicle::aero::{AeroMap, GroundEffectCar};
use rideheight_vehicle::units::Dimension;
use serde_json::json;
use std::path::PathBuf;

#[path = "aero_full.rs"]
mod full;

/// The `aero` commands.
#[derive(clap::Subcommand)]
pub enum AeroCommand {
    /// The aero map as contours over front and rear ride height (and the floor's curve).
    Show(ShowArgs),
    /// The static equilibrium over speed: ride heights, downforce, bottoming and divergence speeds.
    Trim(SweepArgs),
    /// Eigenvalues against speed, passive and active (LQR or LQG, fixed or scheduled on speed): divergence and Hopf speeds.
    Stability(StabilityArgs),
    /// The non-linear car on the map: limit cycles, the bifurcation diagram, the porpoising map.
    Porpoise(PorpoiseArgs),
    /// The ride height to the local track against the paper's mean plane, on a random road:
    /// F2, RMS ride heights, floor-contact probability, side by side.
    Road(RoadArgs),
    /// The non-linear car over a lap's speed trace: gains fixed at one speed against gains
    /// scheduled on speed, about a held set point with the feedforward at the current speed.
    Lap(crate::aero_runs::LapArgs),
}

/// Arguments of `aero road`.
#[derive(clap::Args)]
#[command(after_long_help = concat!(units_help!(), "At the trim at --speed, the regulator ((27)-(28), full state on the lagged model, Bryson's rule) is designed on the paper's mean-plane aero model and on the local-track one, and both are evaluated exactly (stationary covariance) on the random --road (the grammar of `analyze --road`: iso:A … iso:H, paper, +delay, +independent): F2, RMS c.p. ride height from the mean plane and from the local track, and the probability that the floor touches the local track.\n\n", out_dir_help!()))]
pub struct RoadArgs {
    #[command(flatten)]
    common: Common,
    /// Speed of the trim.
    #[arg(long, default_value = "60 m/s", allow_hyphen_values = true)]
    speed: String,
    /// The random road.
    #[arg(long, default_value = "iso:C")]
    road: String,
    /// Bryson's rule for the design: acceptable c.p. ride height, pitch and actuator force.
    #[arg(long, default_value = "2 mm,0.1 deg,3 kN")]
    bryson: String,
}

/// The car and where results go, shared by every `aero` command.
#[derive(clap::Args)]
pub struct Common {
    /// The car: a car file with an [aero] table (TOML), or builtin:ground-effect (the default,
    /// an illustrative car with an analytic floor), builtin:march-83c-linear (the paper's car,
    /// its k_a as a linear map), builtin:march-83c-active-linear; a full car:
    /// builtin:ground-effect-full or a full-car file with an [aero] table.
    #[arg(long, default_value = "builtin:ground-effect")]
    pub(crate) car: String,
    /// Replace the car's map with a map file: CSV (`ride_height_front (mm),ride_height_rear
    /// (mm),downforce_front (N),downforce_rear (N)`, `# reference_speed = …`) or TOML.
    #[arg(long)]
    pub(crate) map: Option<PathBuf>,
    /// Print JSON (SI units, named fields) instead of the table.
    #[arg(long)]
    pub(crate) json: bool,
    /// Also write the HTML page, its figures (SVG, PNG), JSON and CSV into this directory.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// With --out: write beside files rideheight did not write (never replacing them).
    #[arg(long)]
    pub(crate) force: bool,
}

/// Arguments of `aero show`.
#[derive(clap::Args)]
#[command(after_long_help = concat!(units_help!(), out_dir_help!()))]
pub struct ShowArgs {
    #[command(flatten)]
    common: Common,
}

/// A speed range.
#[derive(clap::Args)]
pub struct Speeds {
    /// Lowest speed of the sweep.
    #[arg(long, default_value = "10 m/s", allow_hyphen_values = true)]
    speed_min: String,
    /// Highest speed of the sweep.
    #[arg(long, default_value = "100 m/s", allow_hyphen_values = true)]
    speed_max: String,
    /// Number of evenly spaced speeds (2 … 2000).
    #[arg(long, default_value_t = 46)]
    points: usize,
}

/// Arguments of `aero trim`.
#[derive(clap::Args)]
#[command(after_long_help = concat!(units_help!(), "With --hold the active car holds a ride-height set point (\"rest\": the static ride heights at rest; or \"front,rear\" with units): the actuator forces that balance the map's downforce there at each speed (the static feedforward), and the lowest speed at which the force limits cannot hold it. Limits: at most 2000 speeds.\n\n", out_dir_help!()))]
pub struct SweepArgs {
    #[command(flatten)]
    common: Common,
    #[command(flatten)]
    speeds: Speeds,
    /// The active car's ride-height set point: "rest" or "front,rear", e.g. "30 mm,42 mm".
    #[arg(long)]
    hold: Option<String>,
}

/// Arguments of `aero stability`.
#[derive(clap::Args)]
#[command(after_long_help = concat!(units_help!(), "The active car: full-state LQR designed at --design-speed on the quasi-steady linearisation (Bryson's rule: --bryson \"c.p. ride height, pitch, force per actuator\"), the gains kept fixed at every speed. Limits: at most 2000 speeds.\n\n", out_dir_help!()))]
pub struct StabilityArgs {
    #[command(flatten)]
    common: Common,
    #[command(flatten)]
    speeds: Speeds,
    /// Speed the active car's gains are designed at.
    #[arg(long, default_value = "60 m/s", allow_hyphen_values = true)]
    design_speed: String,
    /// Bryson's rule for the design: acceptable c.p. ride height, pitch and actuator force.
    #[arg(long, default_value = "2 mm,0.1 deg,3 kN")]
    bryson: String,
    /// The model the designs see: quasi-steady (no lag states: gains on what a controller
    /// measures) or lagged (the aero lag as states: gains on the lagged downforce too).
    /// Default quasi-steady; with --controller lqg the lagged model (its estimator supplies
    /// the lagged downforce).
    #[arg(long, value_parser = ["quasi-steady", "lagged"])]
    design_model: Option<String>,
    /// The active car's controller: state (full-state feedback) or lqg (the regulator on the
    /// lagged model with a steady-state Kalman filter that estimates the lagged downforce and
    /// the road from --sensors).
    #[arg(long, default_value = "state", value_parser = ["state", "lqg"])]
    controller: String,
    /// With --controller lqg: the sensors (laser_front, laser_rear, gyro, accel_front,
    /// accel_rear, stroke_front, stroke_rear, force_front, force_rear; groups lasers,
    /// accels, strokes, forces, all).
    #[arg(long)]
    sensors: Option<String>,
    /// Also schedule the gains on speed: N design speeds evenly over the range (2 … 50),
    /// interpolated linearly, checked at every speed of the sweep (0: no schedule).
    #[arg(long, default_value_t = 0)]
    schedule: usize,
    /// With --schedule: write the schedule for the embedded controller into this directory:
    /// schedule.rs (rideheight_controller::schedule::SpeedSchedule), schedule.h (C99),
    /// schedule.json; only if every frozen-speed loop of the check is stable (else exit 3,
    /// nothing written).
    #[arg(long, requires = "schedule")]
    export: Option<PathBuf>,
}

/// Arguments of `aero porpoise`.
#[derive(clap::Args)]
#[command(after_long_help = concat!(units_help!(), "Runs: one constant-speed run at --speed (passive and active) from the trim with 1 mm of heave added; the bifurcation diagram over the sweep's speeds, up then down, --dwell at each; with --map-size N,M the porpoising map over N speeds × M static ride-height offsets within ±--offset (passive and active, in parallel). The active car holds --hold (the passive trim, or a set point with the map's static force at the current speed as feedforward), with integral action on the ride heights if --integral is given; --road puts a seeded ISO 8608 realisation under the tyres (runs, sweeps and ramps), the floor measured to --floor (on a road the classification includes the road's response). Limits: a step of at most 2 ms, at most 2e6 steps per run, at most 40 × 40 map cells, at most 50 km of road per run.\n\n", out_dir_help!()))]
pub struct PorpoiseArgs {
    #[command(flatten)]
    common: Common,
    #[command(flatten)]
    speeds: Speeds,
    /// Speed of the constant-speed run (default: 5 % above the passive car's Hopf speed, or the
    /// highest speed).
    #[arg(long, allow_hyphen_values = true)]
    speed: Option<String>,
    /// Integration step.
    #[arg(long, default_value = "0.5 ms", allow_hyphen_values = true)]
    step: String,
    /// Duration of the constant-speed run and of each dwell of the bifurcation diagram.
    #[arg(long, default_value = "8 s", allow_hyphen_values = true)]
    dwell: String,
    /// The porpoising map's size: speeds,ride heights (e.g. 40,40); 0,0: no map.
    #[arg(long, default_value = "12,9")]
    map_size: String,
    /// The map's static ride-height offsets span ±this (both axles together).
    #[arg(long, default_value = "12 mm", allow_hyphen_values = true)]
    offset: String,
    /// The map's second axis: ride-height (offsets within ±--offset) or spring (both passive
    /// springs scaled by factors within --spring-range, log-spaced).
    #[arg(long, default_value = "ride-height", value_parser = ["ride-height", "spring"])]
    map_axis: String,
    /// With --map-axis spring: the range of spring factors, "lowest,highest" (× the car's).
    #[arg(long, default_value = "0.25,2")]
    spring_range: String,
    /// Speed the active car's gains are designed at.
    #[arg(long, default_value = "60 m/s", allow_hyphen_values = true)]
    design_speed: String,
    /// Bryson's rule for the design: acceptable c.p. ride height, pitch and actuator force.
    #[arg(long, default_value = "2 mm,0.1 deg,3 kN")]
    bryson: String,
    /// Duration of each continuous speed ramp over the sweep's range, up and then down
    /// (passive and active; 0: no ramps).
    #[arg(long, default_value = "60 s", allow_hyphen_values = true)]
    ramp: String,
    #[command(flatten)]
    active: crate::aero_runs::ActiveArgs,
}

impl From<AeroStudyError> for Failure {
    fn from(e: AeroStudyError) -> Self {
        match e {
            AeroStudyError::Invalid { .. } => Failure::input(e.to_string()),
            AeroStudyError::Aero(rideheight_vehicle::aero::AeroError::Map { .. })
            | AeroStudyError::Aero(rideheight_vehicle::aero::AeroError::Vehicle(_)) => Failure::input(e.to_string()),
            AeroStudyError::Study(s) => s.into(),
            other => Failure::compute(other.to_string()),
        }
    }
}

impl From<rideheight_vehicle::aero::AeroError> for Failure {
    fn from(e: rideheight_vehicle::aero::AeroError) -> Self {
        AeroStudyError::from(e).into()
    }
}

pub(crate) fn load_car(c: &Common) -> Result<GroundEffectCar, Failure> {
    let mut car = match c.car.strip_prefix("builtin:") {
        Some(name) => GroundEffectCar::builtin(name).map_err(|e| Failure::input(format!("--car {}: {e}", c.car)))?,
        None => {
            let path = std::path::Path::new(&c.car);
            let text = std::fs::read_to_string(path)
                .map_err(|e| Failure::input(format!("--car {}: cannot read the car file: {e}", c.car)))?;
            GroundEffectCar::from_toml(&text, path.parent())
                .map_err(|e| Failure::input(format!("--car {}: {e}", c.car)))?
        }
    };
    if let Some(m) = &c.map {
        let text = std::fs::read_to_string(m).map_err(|e| Failure::input(format!("--map {}: {e}", m.display())))?;
        let is_toml = m.extension().is_some_and(|x| x == "toml");
        let g = if is_toml {
            GridMap::from_toml(&text)
        } else {
            GridMap::from_csv(&text)
        }
        .map_err(|e| Failure::input(format!("--map {}: {e}", m.display())))?;
        car.map = AeroMap::Grid(g);
    }
    Ok(car)
}

fn speed_list(s: &Speeds) -> Result<Vec<f64>, Failure> {
    let lo = positive("speed-min", &s.speed_min, Dimension::Speed)?;
    let hi = positive("speed-max", &s.speed_max, Dimension::Speed)?;
    Ok(speed_grid(lo, hi, s.points)?)
}

pub(crate) fn bryson(text: &str) -> Result<[f64; 3], Failure> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(Failure::input(format!(
            "--bryson {text:?}: give three values, c.p. ride height, pitch and force, e.g. \"2 mm,0.1 deg,3 kN\""
        )));
    }
    Ok([
        positive("bryson", parts[0], Dimension::Length)?,
        positive("bryson", parts[1], Dimension::Angle)?,
        positive("bryson", parts[2], Dimension::Force)?,
    ])
}

pub(crate) fn print(text: &str) -> Result<(), Failure> {
    use std::io::Write as _;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(Failure::compute(format!("writing to standard output: {e}")))
        }
        _ => Ok(()),
    }
}

pub(crate) fn pretty(v: &serde_json::Value) -> String {
    format!("{}\n", serde_json::to_string_pretty(v).expect("serializable"))
}

/// Runs an `aero` command.
pub fn run(c: AeroCommand) -> Result<(), Failure> {
    if let Some(r) = full::run(&c) {
        return r;
    }
    match c {
        AeroCommand::Show(a) => show(a),
        AeroCommand::Trim(a) => trim(a),
        AeroCommand::Stability(a) => stability(a),
        AeroCommand::Porpoise(a) => porpoise_cmd(a),
        AeroCommand::Road(a) => road(a),
        AeroCommand::Lap(a) => crate::aero_runs::lap(a),
    }
}

fn road(a: RoadArgs) -> Result<(), Failure> {
    let v = positive("speed", &a.speed, Dimension::Speed)?;
    let b = bryson(&a.bryson)?;
    let dest = a.common.out.as_ref().map(|d| out_dir(d, a.common.force)).transpose()?;
    let car = load_car(&a.common)?;
    let mut at = car.car.clone();
    at.speed = v;
    let road = rideheight_vehicle::road::road_for_car(&a.road, &at, 0.01, None)
        .map_err(|e| Failure::input(format!("--road {:?}: {e}", a.road)))?;
    let rest = rideheight_vehicle::aero::trim::trim(&car, 0.0, [0.0; 2], [0.0; 4])?;
    let t = continue_to(&car, &rest, v, [0.0; 2])?;
    let c = rideheight_study::aero::local_track::compare(&car, &t, &road, b)?;
    let json = json!({
        "units": {"speed": "m/s", "f2_norm": "N/m", "rms_*": "m", "floor_contact_probability": "1"},
        "road_spec": a.road,
        "comparison": c,
    });
    if let Some(d) = &dest {
        let dir = write_dir(d, |p| report::write_road(&car, &c, &json, p))?;
        eprintln!("wrote {}", dir.join("aero-road.html").display());
    }
    if a.common.json {
        return print(&pretty(&json));
    }
    let mut txt = format!(
        "{}\nat {v:.2} m/s (c.p. ride height {:.2} mm), road {} ({})\n  {:62} {:>12} {:>14} {:>14} {:>12}\n",
        car.car.name,
        t.ride_height_cp * 1e3,
        a.road,
        c.road,
        "",
        "|F2| (N/m)",
        "RMS mean (mm)",
        "RMS local (mm)",
        "P(contact)"
    );
    for e in &c.evaluations {
        txt.push_str(&format!(
            "  {:62} {:>12.4e} {:>14} {:>14} {:>12}\n",
            e.label,
            e.f2_norm,
            e.mm(e.rms_ride_height_mean_plane, 4),
            e.mm(e.rms_ride_height_local_track, 4),
            e.floor_contact_probability.map_or("—".into(), |p| format!("{p:.3e}"))
        ));
    }
    print(&txt)
}

/// The trim table of `aero trim` on either car (`roll`: the full car's roll per row, rad),
/// with the bottoming and divergence speeds (`bottoming`: how the bottoming speed is named)
/// and why the sweep stopped, if it did.
fn trim_text(name: &str, map: &AeroMap, rows: &report::TrimRows, roll: Option<&[f64]>, bottoming: &str) -> String {
    let mut t = format!(
        "{name}\nmap: {}\n  speed (m/s)   h_f (mm)   h_r (mm)  h_cp (mm)     D_f (N)     D_r (N){}  flow\n",
        map.describe(),
        if roll.is_some() { "  roll (mrad)" } else { "" }
    );
    for (i, p) in rows.points.iter().enumerate() {
        t.push_str(&format!(
            "  {:11.2} {:10.3} {:10.3} {:10.3} {:11.1} {:11.1}{}  {:?}{}{}\n",
            p.speed,
            p.ride_height_front * 1e3,
            p.ride_height_rear * 1e3,
            p.ride_height_cp * 1e3,
            p.downforce_front,
            p.downforce_rear,
            roll.map_or(String::new(), |r| format!(" {:12.4}", r[i] * 1e3)),
            p.flow,
            if p.flow_consistent { "" } else { " (no steady flow)" },
            if p.floor_contact { ", floor on the track" } else { "" }
        ));
    }
    let o = |v: Option<f64>| v.map_or("none in range".into(), |x| format!("{x:.3} m/s"));
    t.push_str(&format!(
        "{bottoming}: {}\ndivergence speed: {}\n",
        o(rows.bottoming_speed),
        o(rows.divergence_speed)
    ));
    if let Some(s) = &rows.stopped {
        t.push_str(&format!("note: {s}\n"));
    }
    t
}

fn show(a: ShowArgs) -> Result<(), Failure> {
    let dest = a.common.out.as_ref().map(|d| out_dir(d, a.common.force)).transpose()?;
    let car = load_car(&a.common)?;
    let (json, t) = show_text(
        &car.car.name,
        &car.map,
        car.static_ride_height,
        car.air_density,
        car.h_cp(car.static_ride_height),
        car.sources(),
        "",
    );
    if let Some(d) = &dest {
        let dir = write_dir(d, |p| report::write_show(&car, &json, p))?;
        eprintln!("wrote {}", dir.join("aero-show.html").display());
    }
    if a.common.json {
        return print(&pretty(&json));
    }
    print(&t)
}

/// `aero show`'s JSON and text for a car (either kind) of name `name` on `map`, at rest at
/// `static_h` (c.p. `h_cp`), with its sources and `extra` (lines) before the ride heights.
fn show_text(
    name: &str,
    map: &AeroMap,
    static_h: [f64; 2],
    density: f64,
    h_cp: f64,
    sources: Option<&str>,
    extra: &str,
) -> (serde_json::Value, String) {
    let r = map.reference();
    let s = map.sample(static_h, r.speed, density, Default::default());
    let json = json!({
        "car": name,
        "map": map.describe(),
        "reference_speed": r.speed,
        "reference_density": r.density,
        "air_density": density,
        "static_ride_height_front": static_h[0],
        "static_ride_height_rear": static_h[1],
        "at_static_ride_heights_and_reference_speed": {"downforce_front": s.force[0], "downforce_rear": s.force[1], "stiffness": s.stiffness},
        "model": map,
    });
    let mut t = format!("{}\nmap: {}\n", name, map.describe());
    if let Some(src) = sources {
        t.push_str(src);
        t.push('\n');
    }
    t.push_str(extra);
    t.push_str(&format!(
        "static ride heights at rest: front {:.2} mm, rear {:.2} mm (c.p. {:.2} mm)\nat rest heights and {:.2} m/s: downforce front {:.1} N, rear {:.1} N; stiffness dD_i/dh_j [[{:.4e}, {:.4e}], [{:.4e}, {:.4e}]] N/m\n",
        static_h[0] * 1e3,
        static_h[1] * 1e3,
        h_cp * 1e3,
        r.speed,
        s.force[0],
        s.force[1],
        s.stiffness[0][0],
        s.stiffness[0][1],
        s.stiffness[1][0],
        s.stiffness[1][1]
    ));
    (json, t)
}

fn trim_json(sw: &TrimSweep) -> serde_json::Value {
    json!({
        "speeds": sw.points,
        "bottoming_speed": sw.bottoming_speed,
        "divergence_speed": sw.divergence_speed,
        "stopped": sw.stopped,
        "units": {"speed": "m/s", "ride_height_*": "m", "downforce_*": "N"},
    })
}

fn trim(a: SweepArgs) -> Result<(), Failure> {
    let speeds = speed_list(&a.speeds)?;
    let hold_spec = match a.hold.as_deref() {
        None => None,
        Some("rest") => Some(None),
        Some(t) => {
            let parts: Vec<&str> = t.split(',').map(str::trim).collect();
            if parts.len() != 2 {
                return Err(Failure::input(format!(
                    "--hold {t:?}: write \"rest\" or two ride heights, front,rear, e.g. \"30 mm,42 mm\""
                )));
            }
            Some(Some([
                positive("hold", parts[0], Dimension::Length)?,
                positive("hold", parts[1], Dimension::Length)?,
            ]))
        }
    };
    let dest = a.common.out.as_ref().map(|d| out_dir(d, a.common.force)).transpose()?;
    let car = load_car(&a.common)?;
    let sw = trim_sweep(&car, &speeds)?;
    let held = match hold_spec {
        Some(sp) => Some(rideheight_study::aero::trim::held_sweep(
            &car,
            &speeds,
            sp.unwrap_or(car.static_ride_height),
        )?),
        None => None,
    };
    let mut json = trim_json(&sw);
    if let Some(h) = &held {
        json["held"] = serde_json::to_value(h).expect("serializable");
    }
    if let Some(d) = &dest {
        let dir = write_dir(d, |p| report::write_trim(&car, &sw, held.as_ref(), &json, p))?;
        eprintln!("wrote {}", dir.join("aero-trim.html").display());
    }
    if a.common.json {
        return print(&pretty(&json));
    }
    let mut t = trim_text(
        &car.car.name,
        &car.map,
        &report::TrimRows::from(&sw),
        None,
        "bottoming speed",
    );
    let o = |v: Option<f64>| v.map_or("none in range".into(), |x| format!("{x:.3} m/s"));
    if let Some(h) = &held {
        t.push_str(&format!(
            "active car holding {:.2} mm, {:.2} mm: speed (m/s), actuator force front, rear (N)\n",
            h.set_point[0] * 1e3,
            h.set_point[1] * 1e3
        ));
        for p in &h.points {
            t.push_str(&format!(
                "  {:11.2} {:11.1} {:11.1}\n",
                p.speed, p.actuator_force_front, p.actuator_force_rear
            ));
        }
        t.push_str(&format!(
            "the force limits cannot hold it from: {}\n",
            o(h.hold_limit_speed)
        ));
    }
    print(&t)
}

/// The passive and active stability curves over the trims of a sweep.
fn curves(
    car: &GroundEffectCar,
    sw: &TrimSweep,
    design_speed: f64,
    b: [f64; 3],
    model: DesignModel,
) -> Result<(StabilityCurve, FixedGains, StabilityCurve), Failure> {
    let rest = rideheight_vehicle::aero::trim::trim(car, 0.0, [0.0; 2], [0.0; 4])?;
    let td = continue_to(car, &rest, design_speed, [0.0; 2])?;
    let g = design_at(car, &td, b, model)?;
    let p = stability_curve(car, sw, None, "passive")?;
    let label = format!("active (LQR at {design_speed:.1} m/s, fixed gains)");
    let act = stability_curve(car, sw, Some(&g), &label)?;
    Ok((p, g, act))
}

/// Writes the schedule `s` for the embedded controller into `dest`, only if its check `c` on
/// the grid found every frozen-speed loop asymptotically stable (else exit 3, nothing written).
fn export_schedule(
    dest: &rideheight_study::output::Destination,
    s: &Schedule,
    c: &StabilityCurve,
) -> Result<(), Failure> {
    if let Some(w) = c.speeds.iter().find(|x| !(x.spectral_abscissa < 0.0)) {
        return Err(Failure::uncertified(format!(
            "--export: the scheduled loop is not stable at {:.3} m/s (largest real part {:.4} 1/s); nothing was written (more design speeds with --schedule, or a narrower speed range)",
            w.speed, w.spectral_abscissa
        )));
    }
    let dir = write_dir(dest, |pth| s.write(pth))?;
    eprintln!("wrote {}", dir.join("schedule.rs").display());
    Ok(())
}

/// The LQG of `rideheight_study::aero::lqg` fixed at `design_speed` over the sweep, and,
/// with `schedule ≥ 2`, scheduled on that many design speeds: the fixed curve, the designs
/// (JSON: design speeds, sensors, the regulator's and filter's largest real parts) and the
/// scheduled curve.
fn lqg_curves(
    car: &GroundEffectCar,
    sw: &TrimSweep,
    design_speed: f64,
    b: [f64; 3],
    set: &[rideheight_vehicle::sensors::Sensor],
    schedule: usize,
) -> Result<(StabilityCurve, serde_json::Value, Option<StabilityCurve>), Failure> {
    use rideheight_study::aero::lqg;
    let rest = rideheight_vehicle::aero::trim::trim(car, 0.0, [0.0; 2], [0.0; 4])?;
    let td = continue_to(car, &rest, design_speed, [0.0; 2])?;
    let fixed = lqg::design(car, &td, b, set)?;
    let label = format!("active (LQG at {design_speed:.1} m/s, fixed)");
    let act = lqg::stability_curve(car, sw, &|_| fixed.clone(), &label)?;
    let mut designs = json!({"fixed": fixed});
    let sc = if schedule >= 2 {
        let v = &sw.points;
        let ds = speed_grid(v[0].speed, v[v.len() - 1].speed, schedule)?;
        let s = lqg::LqgSchedule::design(car, &ds, b, set)?;
        designs["points"] = serde_json::to_value(&s.points).expect("serializable");
        let label = format!("scheduled LQG ({schedule} designs)");
        Some(lqg::stability_curve(car, sw, &|v| s.at(v), &label)?)
    } else {
        None
    };
    Ok((act, designs, sc))
}

fn curve_json(c: &StabilityCurve) -> serde_json::Value {
    json!({
        "label": c.label,
        "divergence_speed": c.divergence_speed(),
        "hopf_speed": c.hopf_speed(),
        "hopf_frequency": c.hopf_frequency(),
        "hopf": c.hopf,
        "divergence": c.divergence,
        "unstable_at_lowest_speed": c.unstable_at_lowest_speed,
        "speeds": c.speeds,
    })
}

fn stability(a: StabilityArgs) -> Result<(), Failure> {
    let speeds = speed_list(&a.speeds)?;
    let vd = positive("design-speed", &a.design_speed, Dimension::Speed)?;
    let b = bryson(&a.bryson)?;
    let lqg = a.controller == "lqg";
    let model = match (a.design_model.as_deref(), lqg) {
        (Some("quasi-steady"), true) => {
            return Err(Failure::input(
                "--design-model quasi-steady with --controller lqg: the LQG feeds back the lagged downforce its filter estimates, so it is designed on the lagged model (leave --design-model out, or give lagged)",
            ));
        }
        (Some("lagged"), _) | (None, true) => DesignModel::Lagged,
        _ => DesignModel::QuasiSteady,
    };
    if a.sensors.is_some() && !lqg {
        return Err(Failure::input(
            "--sensors with --controller state: full-state feedback reads no sensors (give --controller lqg)",
        ));
    }
    let sensor_set = if lqg {
        let text = a
            .sensors
            .as_deref()
            .unwrap_or(rideheight_study::aero::lqg::DEFAULT_SENSORS);
        Some(rideheight_vehicle::sensors::parse_set(text).map_err(|e| Failure::input(format!("--{e}")))?)
    } else {
        None
    };
    if lqg && a.export.is_some() {
        return Err(Failure::input(
            "--export with --controller lqg: the embedded schedule holds state-feedback gains only (export the state-feedback schedule, or leave --export out)",
        ));
    }
    if a.schedule == 1 || a.schedule > 50 {
        return Err(Failure::input(format!(
            "--schedule {}: 0 (no schedule) or 2 to 50 design speeds",
            a.schedule
        )));
    }
    if a.export.is_some() && a.schedule < 2 {
        return Err(Failure::input("--export needs --schedule N (2 to 50 design speeds)"));
    }
    let dest = a.common.out.as_ref().map(|d| out_dir(d, a.common.force)).transpose()?;
    let export = a
        .export
        .as_ref()
        .map(|d| crate::args::flag_dir("export", d, a.common.force))
        .transpose()?;
    let car = load_car(&a.common)?;
    let prog = crate::progress::Progress::new(
        "aero stability: trims, eigenvalues, crossings",
        None,
        speeds.len() > 400,
    );
    let sw = trim_sweep(&car, &speeds)?;
    let (p, g, act) = curves(&car, &sw, vd, b, model)?;
    let lqg_curves = match &sensor_set {
        Some(set) => Some(lqg_curves(&car, &sw, vd, b, set, a.schedule)?),
        None => None,
    };
    let sched = if a.schedule >= 2 && !lqg {
        let ds = speed_grid(speeds[0], speeds[speeds.len() - 1], a.schedule)?;
        let s = Schedule::design(&car, &ds, b, model)?;
        let c = s.check(&car, &sw)?;
        Some((serde_json::to_value(&s).expect("serializable"), Some(s), c))
    } else {
        None
    };
    prog.finish();
    let mut gains = serde_json::to_value(&g).expect("serializable");
    let (act, sched) = match lqg_curves {
        Some((act, designs, sc)) => {
            gains = designs["fixed"].clone();
            (act, sc.map(|c| (designs["points"].clone(), None, c)))
        }
        None => (act, sched),
    };
    let mut json = curve_json(&p);
    json["units"] = json!({"speed": "m/s", "eigenvalues": "[re (1/s), im (rad/s)]", "hopf_frequency": "Hz"});
    json["active"] = curve_json(&act);
    json["active"]["controller"] = json!(a.controller);
    json["active"][if lqg { "lqg" } else { "gains" }] = gains;
    json["active"]["design_model"] = json!(model);
    json["trim_stopped"] = json!(sw.stopped);
    if let Some((s, _, c)) = &sched {
        json["scheduled"] = curve_json(c);
        json["scheduled"]["schedule"] = s.clone();
        json["scheduled"]["worst_spectral_abscissa"] = json!(
            c.speeds
                .iter()
                .map(|x| x.spectral_abscissa)
                .fold(f64::NEG_INFINITY, f64::max)
        );
    }
    if let (Some(e), Some((_, Some(sc), c))) = (&export, &sched) {
        export_schedule(e, sc, c)?;
    }
    let mut all: Vec<&StabilityCurve> = vec![&p, &act];
    if let Some((_, _, c)) = &sched {
        all.push(c);
    }
    if let Some(d) = &dest {
        let dir = write_dir(d, |pth| report::write_stability(&car, &all, &json, pth))?;
        eprintln!("wrote {}", dir.join("aero-stability.html").display());
    }
    if a.common.json {
        return print(&pretty(&json));
    }
    let mut t = format!(
        "{}\nmap: {}\nspeeds {:.1} … {:.1} m/s ({} points)\n",
        car.car.name,
        car.map.describe(),
        speeds[0],
        speeds[speeds.len() - 1],
        speeds.len()
    );
    if let Some(set) = &sensor_set {
        t.push_str(&format!(
            "LQG: regulator on the lagged model, Kalman filter from {}\n",
            set.iter().map(|s| s.name()).collect::<Vec<_>>().join(", ")
        ));
    }
    for c in &all {
        t.push_str(&curve_text(c));
    }
    print(&t)
}

/// The text of one stability curve: divergence, largest real part, Hopf crossing and its mode
/// (with its roll share on the full car).
fn curve_text(c: &StabilityCurve) -> String {
    let mut t = format!("{}:\n", c.label);
    if c.unstable_at_lowest_speed {
        t.push_str("  unstable already at the lowest speed\n");
    }
    match &c.divergence {
        Some(d) => t.push_str(&format!(
            "  divergence speed {:.3} m/s ({} mode)\n",
            d.speed, d.mode.name
        )),
        None => t.push_str("  divergence speed: none in range\n"),
    }
    let worst = c
        .speeds
        .iter()
        .map(|x| x.spectral_abscissa)
        .fold(f64::NEG_INFINITY, f64::max);
    t.push_str(&format!("  largest real part over the sweep: {worst:.4} 1/s\n"));
    match &c.hopf {
        Some(h) => t.push_str(&format!(
            "  Hopf speed {:.3} m/s at {:.3} Hz, λ = {:.2e} ± {:.3}i; mode: {} (heave {:.0} %, pitch {:.0} %, {}pitch phase {:.0}°)\n",
            h.speed,
            h.frequency,
            h.eigenvalue[0],
            h.eigenvalue[1],
            h.mode.name,
            h.mode.heave * 100.0,
            h.mode.pitch * 100.0,
            h.mode.roll.map_or(String::new(), |r| format!("roll {:.0} %, ", r * 100.0)),
            h.mode.pitch_phase.to_degrees()
        )),
        None => t.push_str("  Hopf speed: none in range\n"),
    }
    t
}

fn parse_pair(text: &str) -> Result<(usize, usize), Failure> {
    let v: Vec<usize> = text
        .split([',', 'x', '×'])
        .map(|s| s.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            Failure::input(format!(
                "--map-size {text:?}: write two counts, speeds,ride heights (e.g. 40,40), or 0,0"
            ))
        })?;
    match v[..] {
        [a, b] if (a == 0) == (b == 0) && a != 1 && b != 1 => Ok((a, b)),
        _ => Err(Failure::input(format!(
            "--map-size {text:?}: two counts of 2 or more (or 0,0 for no map)"
        ))),
    }
}

/// `aero porpoise`'s options, parsed and checked before any work (for either car).
struct PorpoiseOptions {
    speeds: Vec<f64>,
    step: f64,
    dwell: f64,
    design_speed: f64,
    bryson: [f64; 3],
    map: MapOptions,
    run: RunOptions,
    ramp: f64,
    speed: Option<f64>,
}

impl PorpoiseOptions {
    fn parse(a: &PorpoiseArgs) -> Result<Self, Failure> {
        let speeds = speed_list(&a.speeds)?;
        let step = positive("step", &a.step, Dimension::Time)?;
        let dwell = positive("dwell", &a.dwell, Dimension::Time)?;
        let vd = positive("design-speed", &a.design_speed, Dimension::Speed)?;
        let b = bryson(&a.bryson)?;
        let mo = MapOptions::parse(a)?;
        let opts = RunOptions {
            step,
            duration: dwell,
            kick: 1e-3,
        };
        opts.check()?;
        let ramp_t = crate::args::non_negative("ramp", &a.ramp, Dimension::Time)?;
        if ramp_t > 0.0 {
            RunOptions {
                duration: ramp_t,
                ..opts
            }
            .check()?;
        }
        if mo.speeds * mo.values > porpoise::MAX_CELLS {
            return Err(Failure::input(format!(
                "--map-size {}: {} cells; at most {} (40 × 40)",
                a.map_size,
                mo.speeds * mo.values,
                porpoise::MAX_CELLS
            )));
        }
        let v_run = a
            .speed
            .as_deref()
            .map(|s| positive("speed", s, Dimension::Speed))
            .transpose()?;
        Ok(Self {
            speeds,
            step,
            dwell,
            design_speed: vd,
            bryson: b,
            map: mo,
            run: opts,
            ramp: ramp_t,
            speed: v_run,
        })
    }
}

/// A porpoising map's speeds and values on its second axis.
type MapGrid = (Vec<f64>, Vec<f64>);

/// The porpoising map's grid: `--map-size` (speeds × values; 0,0: none), `--map-axis`, and the
/// values on it, `--offset` (ride-height offsets evenly within ±offset) or `--spring-range`
/// (spring factors log-spaced over the range).
struct MapOptions {
    speeds: usize,
    values: usize,
    axis: porpoise::MapAxis,
    offset: f64,
    spring: (f64, f64),
}

impl MapOptions {
    fn parse(a: &PorpoiseArgs) -> Result<Self, Failure> {
        let (nm, nh) = parse_pair(&a.map_size)?;
        let off = positive("offset", &a.offset, Dimension::Length)?;
        let axis = if a.map_axis == "spring" {
            porpoise::MapAxis::Spring
        } else {
            porpoise::MapAxis::RideHeight
        };
        let v: Vec<f64> = a
            .spring_range
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                Failure::input(format!(
                    "--spring-range {:?}: write two factors, lowest,highest, e.g. 0.25,2",
                    a.spring_range
                ))
            })?;
        let spring = match v[..] {
            [lo, hi] if lo > 0.0 && hi > lo && hi.is_finite() => (lo, hi),
            _ => {
                return Err(Failure::input(format!(
                    "--spring-range {:?}: two factors with 0 < lowest < highest",
                    a.spring_range
                )));
            }
        };
        Ok(Self {
            speeds: nm,
            values: nh,
            axis,
            offset: off,
            spring,
        })
    }

    /// The map's speeds (over the sweep's range) and values, None for 0,0.
    fn grid(&self, speeds: &[f64]) -> Result<Option<MapGrid>, Failure> {
        let (nm, nh, off, (spring_lo, spring_hi)) = (self.speeds, self.values, self.offset, self.spring);
        if nm == 0 {
            return Ok(None);
        }
        let ms: Vec<f64> = speed_grid(speeds[0], speeds[speeds.len() - 1], nm)?;
        let offs: Vec<f64> = match self.axis {
            porpoise::MapAxis::RideHeight => (0..nh).map(|j| -off + 2.0 * off * j as f64 / (nh - 1) as f64).collect(),
            porpoise::MapAxis::Spring => (0..nh)
                .map(|j| spring_lo * (spring_hi / spring_lo).powf(j as f64 / (nh - 1) as f64))
                .collect(),
        };
        Ok(Some((ms, offs)))
    }

    /// The map on either car, the active car holding its passive trim (None for 0,0), with a
    /// progress bar.
    fn compute<P: rideheight_study::aero::platform::Platform>(
        &self,
        car: &P,
        speeds: &[f64],
        gains: Option<&FixedGains>,
        opts: &RunOptions,
    ) -> Result<Option<Vec<MapCell>>, Failure> {
        let Some((ms, offs)) = self.grid(speeds)? else {
            return Ok(None);
        };
        let prog = map_progress(&ms, &offs);
        let r = porpoise::porpoising_map_on(car, &ms, self.axis, &offs, gains, opts, &|k, _| prog.set(k as u64))?;
        prog.finish();
        Ok(Some(r))
    }
}

fn map_progress(ms: &[f64], offs: &[f64]) -> crate::progress::Progress {
    crate::progress::Progress::new(
        "aero porpoise: porpoising map",
        Some((ms.len() * offs.len()) as u64),
        true,
    )
}

/// The dwells of a bifurcation sweep in direction `dir` (`"up"` or `"down"`).
fn dwells(steps: &[SweepStep], dir: &str) -> Vec<SweepStep> {
    steps.iter().filter(|s| s.direction == dir).cloned().collect()
}

/// The lowest speed of a limit cycle among the dwells in direction `dir`.
fn onset(steps: &[SweepStep], dir: &str) -> Option<f64> {
    steps
        .iter()
        .filter(|s| s.direction == dir && s.result.amplitude > 0.0)
        .map(|s| s.result.speed)
        .reduce(f64::min)
}

/// The porpoise page's summary rows on either car: the passive Hopf speed, the onsets of the
/// sweeps (`bp` passive, `ba` active), what the active car holds (`holds`: value and what it
/// is, the half-car's held loop) and the constant-speed runs at `v_run`.
fn porpoise_summary(
    hopf: Option<f64>,
    bp: &[SweepStep],
    ba: &[SweepStep],
    v_run: f64,
    rp: &porpoise::RunResult,
    ra: &porpoise::RunResult,
    holds: Option<(String, String)>,
) -> Vec<(String, String, String, String)> {
    let o = |v: Option<f64>, digits: usize| v.map_or("none".to_string(), |v| format!("{v:.digits$}"));
    let mut rows = vec![
        (
            "passive: hopf_speed".into(),
            hopf.map_or("none in range".into(), |v| format!("{v:.3}")),
            "m/s".into(),
            "linear stability (aero stability)".into(),
        ),
        (
            "passive: onset, speed up".into(),
            o(onset(bp, "up"), 2),
            "m/s".into(),
            "lowest speed of a limit cycle on the way up".into(),
        ),
        (
            "passive: lowest limit cycle, speed down".into(),
            o(onset(bp, "down"), 2),
            "m/s".into(),
            "lowest speed of a limit cycle on the way down".into(),
        ),
    ];
    if let Some((value, what)) = holds {
        rows.push(("active: holds".into(), value, String::new(), what));
    }
    rows.push((
        "active: onset, speed up".into(),
        o(onset(ba, "up"), 2),
        "m/s".into(),
        "with its force limits and actuator bandwidth".into(),
    ));
    for (label, r) in [("passive", rp), ("active", ra)] {
        rows.push((
            format!("run at {v_run:.2} m/s: {label} amplitude"),
            format!("{:.3}", r.amplitude * 1e3),
            "mm".into(),
            format!("{:?}, {:.3} Hz", r.outcome, r.frequency),
        ));
    }
    rows
}

fn porpoise_cmd(a: PorpoiseArgs) -> Result<(), Failure> {
    let PorpoiseOptions {
        speeds,
        step,
        dwell,
        design_speed: vd,
        bryson: b,
        map: mo,
        run: opts,
        ramp: ramp_t,
        speed: v_run,
    } = PorpoiseOptions::parse(&a)?;
    let dest = a.common.out.as_ref().map(|d| out_dir(d, a.common.force)).transpose()?;
    let car = load_car(&a.common)?;
    let act = a.active.parse(&car)?;
    let road_len = speeds[speeds.len() - 1].max(v_run.unwrap_or(0.0)) * dwell.max(ramp_t) + 10.0;
    let road = act.road.clone().map(|r| r.tabulated(road_len)).transpose()?;
    let road = road.as_ref();
    let sw = trim_sweep(&car, &speeds)?;
    let (p, g, _) = curves(&car, &sw, vd, b, DesignModel::QuasiSteady)?;
    let g = if act.hold == Hold::Trim && act.integral.is_none() {
        g
    } else {
        let td = rideheight_study::aero::held::reference_trim(&car, act.hold, vd)?;
        rideheight_study::aero::held::design(&car, &td, b, DesignModel::QuasiSteady, act.integral)?
    };
    let active = porpoise::Active {
        gains: &g,
        hold: act.hold,
        controller: None,
    };
    let hold_label = act.hold.label(&car);
    let v_run = v_run.unwrap_or_else(|| {
        p.hopf_speed()
            .map_or(speeds[speeds.len() - 1], |h| (h * 1.05).min(speeds[speeds.len() - 1]))
    });
    let rest = rideheight_vehicle::aero::trim::trim(&car, 0.0, [0.0; 2], [0.0; 4])?;
    let t_run = continue_to(&car, &rest, v_run, [0.0; 2])?;
    let (rp, tp) = porpoise::run_active(&car, &t_run, None, road, &opts)?;
    let (ra, ta) = porpoise::run_active(&car, &t_run, Some(&active), road, &opts)?;
    let trims: Vec<_> = sw.points.iter().map(|q| q.trim.clone()).collect();
    let prog = crate::progress::Progress::new("aero porpoise: bifurcation sweeps", None, true);
    let bp: Vec<SweepStep> = porpoise::bifurcation_active(&car, &trims, None, road, &opts)?;
    let ba: Vec<SweepStep> = porpoise::bifurcation_active(&car, &trims, Some(&active), road, &opts)?;
    prog.finish();
    let mut ramps = Vec::new();
    if ramp_t > 0.0 {
        let down: Vec<_> = trims.iter().rev().cloned().collect();
        for (label, g) in [("passive", None), ("active", Some(&active))] {
            for (dir, tr) in [("up", &trims), ("down", &down)] {
                let r = porpoise::ramp_active(&car, tr, g, road, ramp_t, step, 1e-3)?;
                ramps.push((format!("{label}, speed {dir}"), r));
            }
        }
    }
    let map: Option<Vec<MapCell>> = match mo.grid(&speeds)? {
        Some((ms, offs)) => {
            let prog = map_progress(&ms, &offs);
            let r =
                porpoise::porpoising_map_held(&car, &ms, mo.axis, &offs, Some(&g), act.hold, road, &opts, &|k, _| {
                    prog.set(k as u64)
                })?;
            prog.finish();
            Some(r)
        }
        None => None,
    };
    let json = json!({
        "units": {"speed": "m/s", "amplitude": "m (peak-to-peak c.p. ride height in the limit cycle, 0 if none)", "frequency": "Hz"},
        "options": opts,
        "passive_hopf_speed": p.hopf_speed(),
        "speeds": dwells(&bp, "up"),
        "speeds_down": dwells(&bp, "down"),
        "onset_speed_up": onset(&bp, "up"),
        "lowest_porpoising_speed_down": onset(&bp, "down"),
        "active": {"design_speed": vd, "hold": act.hold, "integral_time": act.integral, "speeds": dwells(&ba, "up"), "speeds_down": dwells(&ba, "down"), "onset_speed_up": onset(&ba, "up"), "lowest_porpoising_speed_down": onset(&ba, "down")},
        "road": road.map(|r| json!({"name": r.name, "floor": r.floor, "rms": r.front.rms()})),
        "run": {"speed": v_run, "passive": rp, "active": ra},
        "ramps": ramps.iter().map(|(l, r)| json!({"label": l, "duration": ramp_t, "envelope": r.envelope.iter().map(|p| json!({"speed": p.0, "peak_to_peak": p.1})).collect::<Vec<_>>()})).collect::<Vec<_>>(),
        "map": map,
    });
    if let Some(d) = &dest {
        let holds = (
            hold_label.clone(),
            act.integral.map_or("no integral action".into(), |ti| {
                format!("integral action on the ride heights, T_I = {ti} s")
            }),
        );
        let summary = porpoise_summary(p.hopf_speed(), &bp, &ba, v_run, &rp, &ra, Some(holds));
        let res = PorpoiseResults {
            speed: v_run,
            traces: vec![
                ("passive".into(), &tp),
                (format!("active (LQR at {vd:.0} m/s, holding {hold_label})"), &ta),
            ],
            sweeps: vec![("passive".into(), &bp[..]), ("active".into(), &ba[..])],
            map: map.as_deref().map(|m| (m, mo.axis)),
            ramps: ramps.iter().map(|(l, r)| (l.clone(), r)).collect(),
            summary,
        };
        let dir = write_dir(d, |pth| report::write_porpoise(&car, &res, &json, pth))?;
        eprintln!("wrote {}", dir.join("aero-porpoise.html").display());
    }
    if a.common.json {
        return print(&pretty(&json));
    }
    let mut t = format!("{}\nmap: {}\n", car.car.name, car.map.describe());
    t.push_str(&format!(
        "active: LQR at {vd:.1} m/s holding {hold_label}{}; road: {}\n",
        act.integral
            .map_or(String::new(), |ti| format!(", integral action (T_I = {ti} s)")),
        road.map_or("smooth".into(), |r| format!(
            "{} (RMS {:.2} mm), floor to {}",
            r.name,
            r.front.rms() * 1e3,
            r.floor.describe()
        ))
    ));
    t.push_str(&format!(
        "active onset, speed up: {}; lowest active limit cycle, speed down: {}\n",
        onset(&ba, "up").map_or("none".into(), |v| format!("{v:.2} m/s")),
        onset(&ba, "down").map_or("none".into(), |v| format!("{v:.2} m/s"))
    ));
    t.push_str(&format!(
        "run at {v_run:.2} m/s, {dwell} s: passive {:?}, amplitude {:.3} mm at {:.3} Hz (floor contact {:.0} %, stalled {:.0} %); active {:?}, amplitude {:.3} mm (saturated {:.0} %)\n",
        rp.outcome, rp.amplitude * 1e3, rp.frequency, rp.contact_fraction * 100.0, rp.stalled_fraction * 100.0, ra.outcome, ra.amplitude * 1e3, ra.saturated_fraction * 100.0
    ));
    t.push_str("bifurcation (peak-to-peak c.p. ride height, mm):\n  speed (m/s)  passive up  passive down  active up  active down\n");
    let n = trims.len();
    for i in 0..n {
        let amp = |s: &[SweepStep], k: usize| s[k].result.amplitude * 1e3;
        t.push_str(&format!(
            "  {:11.2} {:11.3} {:13.3} {:10.3} {:12.3}\n",
            trims[i].speed,
            amp(&bp, i),
            amp(&bp, 2 * n - 1 - i),
            amp(&ba, i),
            amp(&ba, 2 * n - 1 - i)
        ));
    }
    if let Some(m) = &map {
        let count = |f: &dyn Fn(&MapCell) -> bool| m.iter().filter(|c| f(c)).count();
        t.push_str(&format!(
            "porpoising map: {} cells; porpoising passive {}, active {}\n",
            m.len(),
            count(&|c| c.passive.as_ref().is_some_and(|r| r.amplitude > 0.0)),
            count(&|c| c.active.as_ref().is_some_and(|r| r.amplitude > 0.0))
        ));
    }
    print(&t)
}
