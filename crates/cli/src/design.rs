//! `rideheight paper`, `design`, `simulate`, `sweep`.

use crate::Failure;
use crate::args::{
    check_out_file, check_weights, count, length, open_out_file, out_dir, positive, quantity, time, write_dir,
    write_failure,
};
use crate::car::load;
use crate::progress::Progress;
use clap::{Args, ValueEnum};
use rideheight_control::{Regulator, Weights, design_lqr_feedforward};
use rideheight_study::paper::{StudyOptions, run_study};
use rideheight_study::scenario::{MAX_STEPS, Metrics, Scenario};
use rideheight_study::sweep::{logspace, rows, sweep as run_sweep};
use rideheight_vehicle::units::Dimension;
use rideheight_vehicle::{MatrixSource, model_from, road_filter};
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;

/// Which matrices to use.
#[derive(Clone, Copy, ValueEnum)]
pub enum Matrices {
    /// Derived from the parameters by eqs. (9)–(16).
    Derived,
    /// The paper's rounded matrices as printed (without the (k_a/I)·d² term).
    Printed,
}

impl From<Matrices> for MatrixSource {
    fn from(m: Matrices) -> Self {
        match m {
            Matrices::Derived => MatrixSource::Derived,
            Matrices::Printed => MatrixSource::Printed,
        }
    }
}

/// The car and model options shared by every command.
#[derive(Args, Clone)]
pub struct CarArgs {
    /// Car file (TOML, a half-car or a full car: `rideheight car init [--full]` writes one),
    /// or builtin:march-83c, builtin:march-83c-active, builtin:march-83c-full,
    /// builtin:march-83c-active-full; default: the built-in 1983 March 83C at 200 mph.
    #[arg(long)]
    pub(crate) car: Option<PathBuf>,
    /// Model matrices (the half-car's: a full car has only its derived model).
    #[arg(long, value_enum, default_value_t = Matrices::Derived)]
    pub(crate) matrices: Matrices,
    /// Run the car at another speed, e.g. "150 mph" (bare number: m/s): k_a scales with
    /// (V/V_ref)².
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) speed: Option<String>,
}

/// Loads the car of `--car`, at `--speed` if given.
pub(crate) fn load_car(c: &CarArgs) -> Result<rideheight_vehicle::HalfCarParams, Failure> {
    let p = load(c.car.as_deref())?;
    match &c.speed {
        None => Ok(p),
        Some(s) => {
            let v = positive("speed", s, Dimension::Speed)?;
            Ok(p.at_speed(v)?)
        }
    }
}

/// Weights: ρ (Q = ρ·I, R = I), explicit diagonals, or Bryson's rule.
#[derive(Args, Clone)]
pub struct WeightArgs {
    /// QR ratio ρ ≥ 0: Q = ρ·I, R = I (full car: ρ on CPDP, pitch and roll, R = 2 per
    /// corner, the half-car's R = 1 per axle).
    #[arg(long, default_value_t = 1e6, conflicts_with = "q", allow_hyphen_values = true)]
    pub(crate) rho: f64,
    /// Output weights "q_cpdp,q_pitch" (diagonal of Q, each ≥ 0); overrides --rho. Full car:
    /// by name, "CPDP=1e6,pitch=1e6,roll=1e6" (others 0).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) q: Option<String>,
    /// Input weights "r_front,r_rear" (diagonal of R, each > 0; default 1,1). Full car: one
    /// weight per corner force (default 2).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub(crate) r: Option<Vec<f64>>,
    /// Bryson's rule instead: acceptable RMS "CPDP,pitch,force" or "CPDP,pitch,front
    /// force,rear force" with units, e.g. "2 mm,0.1 deg,1 kN": Q = diag(1/CPDP², 1/pitch²),
    /// R = diag(1/force²). Full car: "CPDP,pitch,roll,force per corner", e.g. "2 mm,0.1
    /// deg,0.1 deg,1.5 kN".
    #[arg(long, conflicts_with_all = ["rho", "q", "r"])]
    pub(crate) bryson: Option<String>,
}

impl WeightArgs {
    /// The weights, checked (naming the flag and the value).
    pub(crate) fn weights(&self) -> Result<Weights, Failure> {
        if let Some(b) = &self.bryson {
            return bryson(b);
        }
        let q = match &self.q {
            None => None,
            Some(text) => Some(
                rideheight_study::weights::numbers(
                    "q",
                    text,
                    "give two output weights, CPDP and pitch, e.g. --q 1e6,1e6 (named weights are the full car's)",
                )
                .map_err(crate::args::weights_failure)?,
            ),
        };
        check_weights(self.rho, q.as_deref(), self.r.as_deref())
    }
}

/// `--bryson "2 mm,0.1 deg,1 kN[,1 kN]"` as weights ([`rideheight_study::weights::bryson_half`]).
fn bryson(text: &str) -> Result<Weights, Failure> {
    rideheight_study::weights::bryson_half(text).map_err(crate::args::weights_failure)
}

/// The paper study's step: its claims compare settling times (to 2 %, printed to 0.01 s),
/// the first force extremum within 0.2 s and responses to road sines up to 20 Hz. At most
/// 5 ms keeps 10 samples per period of the 20 Hz sine, and every settling time and verdict
/// the same as at 1 ms to the 0.01 s the claims print (measured at 0.1, 0.5, 1, 2 and 5 ms;
/// at 10 ms a settling time moves by 0.01 s, at 500 ms a verdict flips). Below 0.1 ms the
/// 40 stored responses and the figures grow past 100 MB for no change.
pub(crate) const PAPER_STEP: (f64, f64) = (1e-4, 5e-3);

/// The most designs of one sweep (`paper --sweep-points`, `sweep --points`): about a minute
/// on two cores.
pub(crate) const MAX_SWEEP: usize = 100_000;

/// Arguments of `rideheight paper`.
#[derive(Args)]
#[command(after_help = concat!(
    "Writes report.html, the figures (SVG, PNG), gains.csv|json|md, sweep_gains.csv, sweep_poles.csv, initial_pitch.csv, road-*.csv, claims.json and car.toml into --out.\n\n",
    "Limits: --step from 0.1 ms to 5 ms (the claims are judged on settling times printed to 0.01 s, the first force extremum within 0.2 s and road sines up to 20 Hz: a coarser step moves the evidence and at last the verdicts, a finer one only costs memory); --sweep-points from 2 to 100000.\n\n",
    units_help!(),
    out_dir_help!()
))]
pub struct PaperArgs {
    /// Output directory (see Output below).
    #[arg(long, default_value = "results/paper")]
    out: PathBuf,
    /// Write into --out even if it holds files rideheight did not write (they are kept).
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    car: CarArgs,
    /// Simulation time step, 0.1 ms to 5 ms, e.g. 1e-3 or "1 ms" (bare number: s).
    #[arg(long, default_value = "1 ms", allow_hyphen_values = true)]
    step: String,
    /// Number of ρ in the dense sweep for the pole map (2 to 100000).
    #[arg(long, default_value_t = 200, allow_hyphen_values = true)]
    sweep_points: usize,
}

/// Runs `rideheight paper`.
pub fn paper(a: PaperArgs) -> Result<(), Failure> {
    if let rideheight_vehicle::AnyCar::Full(car) = crate::anycar::load_any(&a.car)? {
        return Err(Failure::input(format!(
            "--car: the paper's study is of its half-car (Metz & Maddock's model, every claim checked on it); {} is a full car: run `rideheight fullcar`, `lap`, `design`, `simulate`, `analyze`, `tradeoff`, `sweep`, `digital`, `lqg` or `export` on it",
            car.name
        )));
    }
    let car = load_car(&a.car)?;
    let step = time("step", &a.step)?;
    if !(PAPER_STEP.0..=PAPER_STEP.1).contains(&step) {
        return Err(Failure::input(format!(
            "--step \"{}\" is {} ms; the paper study needs a step from {} ms to {} ms (its claims compare settling times printed to 0.01 s, the first force extremum within 0.2 s and road sines up to 20 Hz; a coarser step moves the evidence and then the verdicts)",
            a.step,
            step * 1e3,
            PAPER_STEP.0 * 1e3,
            PAPER_STEP.1 * 1e3
        )));
    }
    count(
        "sweep-points",
        a.sweep_points,
        2,
        MAX_SWEEP,
        "about a minute of designs on two cores",
    )?;
    let dest = out_dir(&a.out, a.force)?;
    let opts = StudyOptions {
        source: a.car.matrices.into(),
        step,
        sweep_points: a.sweep_points,
        ..StudyOptions::default()
    };
    let t0 = std::time::Instant::now();
    let bar = Progress::new(
        &format!("paper: 40 simulations, sweep of {} ρ", a.sweep_points),
        Some(a.sweep_points as u64),
        a.sweep_points > 2000 || step < 5e-4,
    );
    let study = run_study(&car, &opts, &|d, _| bar.set(d as u64))?;
    bar.finish();
    let elapsed = t0.elapsed().as_secs_f64();
    let path = write_dir(&dest, |p| {
        rideheight_study::report::write_study_timed(&study, p, t0, elapsed)
    })?;
    let passed = study.claims.iter().filter(|c| c.passed).count();
    println!(
        "report: {} ({passed} of {} claims supported; {:.2} s)",
        path.display(),
        study.claims.len(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Arguments of `rideheight design`.
#[derive(Args)]
#[command(after_help = concat!("Prints the design (or --json) to standard output; writes no file.\n\n", units_help!()))]
pub struct DesignArgs {
    #[command(flatten)]
    pub(crate) car: CarArgs,
    #[command(flatten)]
    pub(crate) weights: WeightArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub(crate) json: bool,
}

fn make(
    car: &CarArgs,
    w: &WeightArgs,
) -> Result<(rideheight_control::StateSpace, rideheight_control::Mat, Regulator), Failure> {
    let p = load_car(car)?;
    let weights = w.weights()?;
    let sys = model_from(&p, car.matrices.into());
    let ad = road_filter(&p);
    let reg = design_lqr_feedforward(&sys, &ad, &weights)?;
    Ok((sys, ad, reg))
}

/// Runs `rideheight design`.
pub fn design(a: DesignArgs) -> Result<(), Failure> {
    if let rideheight_vehicle::AnyCar::Full(car) = crate::anycar::load_any(&a.car)? {
        return crate::anycar::design_full(&car, &a);
    }
    let (sys, _, reg) = make(&a.car, &a.weights)?;
    let w = a.weights.weights()?;
    if a.json {
        let v = json!({
            "weights": {"Q_diag": w.q, "R_diag": w.r},
            "states": sys.states.iter().map(|s| &s.name).collect::<Vec<_>>(),
            "inputs": sys.inputs.iter().map(|s| &s.name).collect::<Vec<_>>(),
            "F1": rows(&reg.f1),
            "F2": rows(&reg.f2),
            "closed_loop_poles": reg.closed_loop_poles.iter().map(|e| [e.0, e.1]).collect::<Vec<_>>(),
            "riccati": reg.riccati,
            "sylvester_relative_residual": reg.sylvester_residual,
        });
        return crate::fullcar::print(&format!(
            "{}\n",
            serde_json::to_string_pretty(&v).expect("serializable")
        ));
    }
    use std::fmt::Write as _;
    let mut o = String::new();
    let _ = writeln!(o, "weights: Q = diag({:?}), R = diag({:?})", w.q, w.r);
    let _ = write!(o, "F1      ");
    for s in &sys.states {
        let _ = write!(o, "{:>14}", s.name);
    }
    let _ = writeln!(o);
    for (i, u) in sys.inputs.iter().enumerate() {
        let _ = write!(o, "{:8}", u.name);
        for j in 0..sys.n() {
            let _ = write!(o, "{:>14.6e}", reg.f1[(i, j)]);
        }
        let _ = writeln!(o);
    }
    let _ = writeln!(o, "F2 (on w_f, w_r): {:?}", rows(&reg.f2));
    let _ = writeln!(o, "closed-loop poles:");
    for e in &reg.closed_loop_poles {
        let m = rideheight_equations::Mode::from_eigenvalue(e.0, e.1);
        let _ = writeln!(
            o,
            "  {:>14.6e} {:+14.6e}i   {:9.4} Hz  damping {:.4}",
            e.0, e.1, m.frequency_hz, m.damping_ratio
        );
    }
    if let Some(ric) = &reg.riccati {
        let _ = writeln!(o, "{}", ric.statement);
        for m in &ric.mirrored_modes {
            let states: Vec<String> = m.states.iter().map(|(i, _)| sys.states[*i].name.clone()).collect();
            let _ = writeln!(
                o,
                "  moved (unstable, unseen by the cost): {:.6e}{:+.6e}i ({:.3} Hz) in {}",
                m.re,
                m.im,
                m.frequency_hz,
                states.join(", ")
            );
        }
    }
    for m in reg.unmoved_modes() {
        let states: Vec<String> = m.states.iter().map(|(i, _)| sys.states[*i].name.clone()).collect();
        let _ = writeln!(
            o,
            "  left alone: {:.6e}{:+.6e}i ({:.3} Hz) in {}",
            m.re,
            m.im,
            m.frequency_hz,
            states.join(", ")
        );
    }
    let _ = writeln!(
        o,
        "CARE relative residual {:.2e}; Sylvester relative residual {:.2e}",
        reg.riccati.as_ref().map_or(0.0, |r| r.relative_residual),
        reg.sylvester_residual
    );
    crate::fullcar::print(&o)
}

/// Scenario kinds for `simulate`.
#[derive(Clone, Copy, ValueEnum)]
pub enum ScenarioKind {
    /// Initial pitch θ0 (the paper's 0.1 rad).
    InitialPitch,
    /// Initial roll of --theta0 (a full car only).
    InitialRoll,
    /// Road sine under both axles (rear delayed by wheelbase/speed).
    RoadSine,
    /// Road step.
    RoadStep,
    /// (1 − cos) road bump.
    RoadBump,
    /// The paper's random road: white noise through A_d.
    WhiteNoise,
    /// A seeded random road profile (`--road paper` or `iso:A`…`iso:H`), rear on the front's
    /// track, delayed exactly by wheelbase/speed.
    RandomProfile,
    /// A measured road profile from `--profile FILE.csv` (distance m, height m), rear on the
    /// front's track, delayed exactly.
    Profile,
}

/// Which wheels a full car's road runs under.
#[derive(Clone, Copy, ValueEnum)]
pub enum Side {
    /// Both sides (the half-car's road).
    Both,
    /// The left wheels only (the right track level).
    Left,
    /// The right wheels only.
    Right,
}

/// The longest generated random-profile road (points every 5 cm).
const MAX_PROFILE_POINTS: f64 = 2e6;

/// Arguments of `rideheight simulate`.
#[derive(Args)]
#[command(after_help = concat!(
    "Writes one CSV (a header, then one line per sample: t, the states, CPDP, pitch, the forces, the road) to standard output or --out FILE, streamed as it is computed.\n\n",
    "Limits and rules: at most 10000000 steps (duration/step, e.g. 10 s at 1 µs; about 3 GB of CSV); a road sine at or above the Nyquist frequency 1/(2·step) is refused, and below 10 samples per period warned about; a bump shorter than two steps is refused; a measured profile must cover the front axle's whole path, 0 to speed·duration (it is never padded with flat road); a random profile is at most 100 km; |θ0| above 0.2 rad is warned about (the model is linear in pitch).\n\n",
    units_help!(),
    out_file_help!()
))]
pub struct SimulateArgs {
    #[command(flatten)]
    pub(crate) car: CarArgs,
    #[command(flatten)]
    pub(crate) weights: WeightArgs,
    /// What to simulate.
    #[arg(long, value_enum, default_value_t = ScenarioKind::InitialPitch)]
    pub(crate) scenario: ScenarioKind,
    /// Initial pitch for initial-pitch (initial roll for initial-roll), e.g. 0.1 or "5 deg"
    /// (bare number: rad).
    #[arg(long, default_value = "0.1", allow_hyphen_values = true)]
    pub(crate) theta0: String,
    /// A full car's road under both sides, or the left or right wheels only (a measured
    /// profile with two height columns gives left and right itself).
    #[arg(long, value_enum, default_value_t = Side::Both)]
    pub(crate) side: Side,
    /// Road amplitude / step height / bump height / random-road RMS, e.g. "1 in" (bare number: m).
    #[arg(long, default_value = "1 in", allow_hyphen_values = true)]
    pub(crate) amplitude: String,
    /// Sine frequency, e.g. 5 or "5 Hz" (bare number: Hz); below 1/(2·step).
    #[arg(long, default_value = "5 Hz", allow_hyphen_values = true)]
    pub(crate) frequency: String,
    /// Bump duration under one axle, e.g. "50 ms" (bare number: s); at least two steps.
    #[arg(long, default_value = "50 ms", allow_hyphen_values = true)]
    pub(crate) bump: String,
    /// Seed of the random road.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub(crate) seed: u64,
    /// Road model for random-profile (a full car: and white-noise): `paper` or `iso:A` …
    /// `iso:H`.
    #[arg(long, default_value = "iso:C")]
    pub(crate) road: String,
    /// RMS of the paper's road for random-profile (a full car: and white-noise), e.g. "1 cm"
    /// (bare number: m).
    #[arg(long, default_value = "1 cm", allow_hyphen_values = true)]
    pub(crate) road_rms: String,
    /// CSV file of the measured profile (distance m, height m) for `--scenario profile`; it
    /// must cover 0 to speed·duration.
    #[arg(long)]
    pub(crate) profile: Option<PathBuf>,
    /// Duration, e.g. "10 s" (bare number: s).
    #[arg(long, default_value = "10 s", allow_hyphen_values = true)]
    pub(crate) duration: String,
    /// Time step, e.g. "1 ms" (bare number: s); duration/step at most 10000000.
    #[arg(long, default_value = "1 ms", allow_hyphen_values = true)]
    pub(crate) step: String,
    /// Write the CSV here instead of standard output (see Output below).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Replace --out even if rideheight did not write it.
    #[arg(long)]
    pub(crate) force: bool,
    /// Non-linear: clip forces to the car's force_limit_front/rear and engage bump stops
    /// beyond its stroke_limit_front/rear; prints what the limits did to standard error.
    #[arg(long)]
    pub(crate) nonlinear: bool,
}

/// `--duration` at `--step`, within [`MAX_STEPS`].
pub(crate) fn duration_and_step(duration: &str, step: &str) -> Result<(f64, f64), Failure> {
    let (d, h) = (time("duration", duration)?, time("step", step)?);
    if h > d {
        return Err(Failure::input(format!(
            "--step \"{step}\" is longer than --duration \"{duration}\""
        )));
    }
    let steps = (d / h).round();
    if steps > MAX_STEPS as f64 {
        return Err(Failure::input(format!(
            "--duration \"{duration}\" at --step \"{step}\" is {steps:.0} steps; at most {MAX_STEPS} (a step of at least {:.3e} s, or a duration of at most {:.6} s)",
            d / MAX_STEPS as f64,
            h * MAX_STEPS as f64
        )));
    }
    Ok((d, h))
}

fn warn(msg: String) {
    eprintln!("warning: {msg}");
}

/// Runs `rideheight simulate`.
pub fn simulate(a: SimulateArgs) -> Result<(), Failure> {
    if let rideheight_vehicle::AnyCar::Full(car) = crate::anycar::load_any(&a.car)? {
        return crate::anycar::simulate_full(&car, &a);
    }
    if !matches!(a.side, Side::Both) {
        return Err(Failure::input(
            "--side: a half-car has one wheel track (left and right are a full car's; pass a full car, e.g. --car builtin:march-83c-active-full)",
        ));
    }
    if matches!(a.scenario, ScenarioKind::InitialRoll) {
        return Err(Failure::input(
            "--scenario initial-roll: a half-car does not roll (pass a full car, e.g. --car builtin:march-83c-active-full)",
        ));
    }
    let p = load_car(&a.car)?;
    let (duration, step) = duration_and_step(&a.duration, &a.step)?;
    let amp = length("amplitude", &a.amplitude)?;
    let delay = p.wheelbase() / p.speed;
    let theta0 = quantity("theta0", &a.theta0, Dimension::Angle)?;
    if theta0.abs() > 0.2 {
        warn(format!(
            "--theta0 \"{}\" is {:.1}°; the model is linear in pitch (small angles), so the response only scales",
            a.theta0,
            theta0.to_degrees()
        ));
    }
    let frequency = positive("frequency", &a.frequency, Dimension::Frequency)?;
    if let Some(out) = &a.out {
        check_out_file(
            out,
            a.force,
            &[("--profile", a.profile.as_deref()), ("--car", a.car.car.as_deref())],
        )?;
    }
    let (sys, ad, reg) = make(&a.car, &a.weights)?;
    let sc = match a.scenario {
        ScenarioKind::InitialPitch => Scenario::InitialPitch { theta0 },
        ScenarioKind::InitialRoll => {
            return Err(Failure::input("--scenario initial-roll: a half-car does not roll"));
        }
        ScenarioKind::RoadSine => {
            let nyquist = 0.5 / step;
            if frequency >= nyquist {
                return Err(Failure::input(format!(
                    "--frequency \"{}\" is at or above the Nyquist frequency {} Hz of --step \"{}\": the held road would alias; use a step shorter than {:.3e} s or a lower frequency",
                    a.frequency,
                    nyquist,
                    a.step,
                    0.5 / frequency
                )));
            }
            if frequency * step > 0.1 {
                warn(format!(
                    "--frequency \"{}\" has only {:.1} samples per period at --step \"{}\"; the held road is a coarse staircase",
                    a.frequency,
                    1.0 / (frequency * step),
                    a.step
                ));
            }
            Scenario::RoadSine {
                amplitude: amp,
                frequency,
                delay,
            }
        }
        ScenarioKind::RoadStep => Scenario::RoadStep { height: amp, delay },
        ScenarioKind::RoadBump => {
            let bump = time("bump", &a.bump)?;
            if bump < 2.0 * step {
                return Err(Failure::input(format!(
                    "--bump \"{}\" is shorter than two steps of --step \"{}\": the bump would not be resolved",
                    a.bump, a.step
                )));
            }
            Scenario::RoadBump {
                height: amp,
                duration: bump,
                delay,
            }
        }
        ScenarioKind::WhiteNoise => Scenario::WhiteNoiseRoad {
            rms: amp.abs(),
            seed: a.seed,
        },
        ScenarioKind::RandomProfile => {
            let road = road_model(&p, &a.road, &a.road_rms, None)?;
            let len = p.speed * duration + p.wheelbase() + 1.0;
            if len / 0.05 > MAX_PROFILE_POINTS {
                return Err(Failure::input(format!(
                    "--duration \"{}\" of random-profile at {:.1} m/s needs {:.0} km of road; at most {:.0} km (a duration of at most {:.0} s)",
                    a.duration,
                    p.speed,
                    len / 1e3,
                    MAX_PROFILE_POINTS * 0.05 / 1e3,
                    (MAX_PROFILE_POINTS * 0.05 - p.wheelbase() - 1.0) / p.speed
                )));
            }
            Scenario::random_profile(&road, p.speed, len, 0.05, delay, a.seed)?
        }
        ScenarioKind::Profile => {
            let f = a
                .profile
                .as_ref()
                .ok_or_else(|| Failure::input("--scenario profile needs --profile FILE.csv"))?;
            let text = std::fs::read_to_string(f)
                .map_err(|e| Failure::input(format!("--profile {}: cannot read it: {e}", f.display())))?;
            let sc = Scenario::profile_from_csv(&f.display().to_string(), &text, p.speed, delay)
                .map_err(|e| Failure::input(format!("--profile {}: {e}", f.display())))?;
            if let Scenario::Profile { distance, .. } = &sc {
                let (first, last) = (distance[0], distance[distance.len() - 1]);
                let need = p.speed * duration;
                if first > 0.0 || last < need {
                    return Err(Failure::input(format!(
                        "--profile {} covers {first} m to {last} m, but --duration \"{}\" at {:.2} m/s takes the front axle from 0 m to {need:.1} m; give a profile that covers it or a duration of at most {:.4} s (the road is never padded)",
                        f.display(),
                        a.duration,
                        p.speed,
                        (last / p.speed).max(0.0)
                    )));
                }
            }
            sc
        }
    };
    let header = rideheight_study::scenario::csv_header(&sys);
    let samples = (duration / step).round() as u64 + 1;
    // The sink: a file written under the ownership rules, or standard output.
    let mut file = match &a.out {
        Some(path) => Some(open_out_file(path, a.force)?),
        None => None,
    };
    let stdout = std::io::stdout();
    let mut lock = std::io::BufWriter::with_capacity(1 << 20, stdout.lock());
    let sink: &mut dyn Write = match &mut file {
        Some(f) => f,
        None => &mut lock,
    };
    let target = a
        .out
        .as_ref()
        .map_or("standard output".to_string(), |p| p.display().to_string());
    let io_fail = |e: std::io::Error| -> Failure {
        match &a.out {
            Some(p) => write_failure("out", p, &e),
            None => Failure::compute(format!("cannot write to standard output: {e}")),
        }
    };
    let bar = Progress::new(
        &format!("simulate: {samples} samples to {target}"),
        Some(samples),
        samples > 200_000,
    );
    let mut line = header.join(",");
    line.push('\n');
    let mut row = Vec::with_capacity(header.len());
    let mut pending: Result<(), std::io::Error> = sink.write_all(line.as_bytes());
    let mut write_sample = |s: &rideheight_study::scenario::Sample| -> Result<(), Failure> {
        if let Err(e) = std::mem::replace(&mut pending, Ok(())) {
            return Err(io_fail(e));
        }
        s.csv_row(&mut row);
        line.clear();
        rideheight_study::output::csv_line(&row, &mut line);
        sink.write_all(line.as_bytes()).map_err(io_fail)?;
        if s.k.is_multiple_of(4096) {
            bar.set(s.k as u64);
        }
        Ok(())
    };
    let result = if a.nonlinear {
        rideheight_study::nonlinear::stream_nonlinear(&p, &sys, &ad, &reg, &sc, duration, step, &mut write_sample)
            .map(Some)
    } else {
        rideheight_study::scenario::stream(&sys, &ad, &reg, &sc, duration, step, &mut write_sample).map(|_| None)
    };
    let rep = match result {
        Ok(r) => r,
        // A reader that went away (`| head`) is not a failure of the run.
        Err(f) if a.out.is_none() && f.message.contains("Broken pipe") => return Ok(()),
        Err(f) => return Err(f),
    };
    match file {
        Some(mut f) => {
            let path = a.out.as_ref().expect("file output");
            f.flush().map_err(io_fail)?;
            f.commit().map_err(io_fail)?;
            bar.finish();
            eprintln!("wrote {} ({samples} samples of {})", path.display(), sc.label());
        }
        None => {
            if let Err(e) = lock.flush()
                && e.kind() != std::io::ErrorKind::BrokenPipe
            {
                return Err(io_fail(e));
            }
            bar.finish();
        }
    }
    if let Some(rep) = rep {
        eprintln!(
            "limits: saturated {:.3} s front, {:.3} s rear; bump stops {} + {} contacts, {:.3} s + {:.3} s; max stroke {:.4} m, {:.4} m; max force {:.1} N, {:.1} N",
            rep.time_saturated[0],
            rep.time_saturated[1],
            rep.bump_stop_contacts[0],
            rep.bump_stop_contacts[1],
            rep.bump_stop_time[0],
            rep.bump_stop_time[1],
            rep.max_stroke[0],
            rep.max_stroke[1],
            rep.max_force[0],
            rep.max_force[1]
        );
    }
    Ok(())
}

/// Arguments of `rideheight sweep`.
#[derive(Args)]
#[command(after_help = concat!(
    "Writes one CSV (or with --json one JSON array) with a line (an element) per ρ to standard output or --out FILE, streamed as the designs finish (in order).\n\n",
    "Limits: --points from 1 to 100000 (about a minute on two cores).\n\n",
    units_help!(),
    out_file_help!()
))]
pub struct SweepArgs {
    #[command(flatten)]
    pub(crate) car: CarArgs,
    /// Number of log-spaced ρ in [1e0, 1e9] (1 to 100000).
    #[arg(long, default_value_t = 200, allow_hyphen_values = true)]
    pub(crate) points: usize,
    /// Print JSON instead of CSV.
    #[arg(long)]
    pub(crate) json: bool,
    /// Write here instead of standard output (see Output below).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Replace --out even if rideheight did not write it.
    #[arg(long)]
    pub(crate) force: bool,
}

/// Runs `rideheight sweep`.
pub fn sweep(a: SweepArgs) -> Result<(), Failure> {
    if let rideheight_vehicle::AnyCar::Full(car) = crate::anycar::load_any(&a.car)? {
        return crate::anycar::sweep_full(&car, &a);
    }
    count(
        "points",
        a.points,
        1,
        MAX_SWEEP,
        "about a minute of designs on two cores",
    )?;
    let p = load_car(&a.car)?;
    if let Some(out) = &a.out {
        check_out_file(out, a.force, &[("--car", a.car.car.as_deref())])?;
    }
    let sys = model_from(&p, a.car.matrices.into());
    let ad = road_filter(&p);
    let chassis_max_re = |pt: &rideheight_study::sweep::SweepPoint, reg: &Regulator| {
        let chassis = sys.chassis_flags(&(&sys.a - &sys.b * &reg.f1), &reg.closed_loop_poles);
        pt.poles
            .iter()
            .zip(&chassis)
            .filter(|(_, c)| **c)
            .map(|(e, _)| e[0])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    // Chunks in order, each designed in parallel, written as it finishes: memory stays flat.
    stream_sweep(
        &a,
        &sys,
        ["peak_F_f_N", "peak_F_r_N"],
        "designs",
        2000,
        512,
        |chunk, tick| {
            let pts = run_sweep(
                &sys,
                &ad,
                chunk,
                Some(rideheight_study::sweep::InitialPitch::PAPER),
                tick,
            )?;
            Ok(pts
                .into_iter()
                .map(|(pt, reg)| {
                    let m: &Metrics = pt.metrics.as_ref().expect("simulated");
                    let row = sweep_row(pt.rho, &pt.f1, chassis_max_re(&pt, &reg), m);
                    (pt, row)
                })
                .collect())
        },
    )
}

/// One CSV row of a sweep: ρ, `F1` row by row, the slowest chassis pole, the metrics.
pub(crate) fn sweep_row(rho: f64, f1: &[Vec<f64>], max_re_chassis: f64, m: &Metrics) -> Vec<f64> {
    let mut row = vec![rho];
    row.extend(f1.iter().flatten());
    row.extend([
        max_re_chassis,
        m.peak_front_force,
        m.peak_rear_force,
        m.pitch_settling,
        m.cpdp_settling,
        m.force_settling,
        m.pitch_ise,
        m.cpdp_ise,
    ]);
    row
}

/// Streams a ρ sweep of either car to standard output or `--out` (CSV, or with `--json` one
/// JSON array), chunk by chunk as `compute` designs them (in order), with progress beyond
/// `slow_above` designs: the header names `F1` by input and state and the two force columns
/// `force_columns` (the half-car's per axle, the full car's summed per axle).
pub(crate) fn stream_sweep<P: serde::Serialize>(
    a: &SweepArgs,
    sys: &rideheight_control::StateSpace,
    force_columns: [&str; 2],
    what: &str,
    slow_above: usize,
    chunk: usize,
    mut compute: impl FnMut(&[f64], &(dyn Fn() + Sync)) -> Result<Vec<(P, Vec<f64>)>, Failure>,
) -> Result<(), Failure> {
    let rhos = logspace(1e0, 1e9, a.points);
    let mut file = match &a.out {
        Some(path) => Some(open_out_file(path, a.force)?),
        None => None,
    };
    let stdout = std::io::stdout();
    let mut lock = std::io::BufWriter::new(stdout.lock());
    let sink: &mut dyn Write = match &mut file {
        Some(f) => f,
        None => &mut lock,
    };
    let io_fail = |e: std::io::Error| -> Failure {
        match &a.out {
            Some(p) => write_failure("out", p, &e),
            None => Failure::compute(format!("cannot write to standard output: {e}")),
        }
    };
    let bar = Progress::new(
        &format!("sweep: {} {what}", a.points),
        Some(a.points as u64),
        a.points > slow_above,
    );
    let mut head = String::new();
    if a.json {
        head.push('[');
    } else {
        let mut header: Vec<String> = vec!["rho".into()];
        for u in &sys.inputs {
            for s in &sys.states {
                header.push(format!("F1_{}_{}", u.name, s.name));
            }
        }
        header.push("max_re_chassis_pole".into());
        header.extend(force_columns.iter().map(|s| s.to_string()));
        header.extend(
            [
                "pitch_settling_s",
                "cpdp_settling_s",
                "force_settling_s",
                "pitch_ise",
                "cpdp_ise",
            ]
            .iter()
            .map(|s| s.to_string()),
        );
        head = header.join(",") + "\n";
    }
    sink.write_all(head.as_bytes()).map_err(io_fail)?;
    let mut first = true;
    let mut text = String::new();
    for rhos in rhos.chunks(chunk) {
        let pts = compute(rhos, &|| bar.inc(1))?;
        text.clear();
        for (pt, row) in &pts {
            if a.json {
                let el = serde_json::to_string_pretty(pt).expect("serializable");
                text.push_str(if first { "\n" } else { ",\n" });
                for (i, l) in el.lines().enumerate() {
                    if i > 0 {
                        text.push('\n');
                    }
                    text.push_str("  ");
                    text.push_str(l);
                }
            } else {
                rideheight_study::output::csv_line(row, &mut text);
            }
            first = false;
        }
        match sink.write_all(text.as_bytes()) {
            Err(e) if a.out.is_none() && e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
            r => r.map_err(io_fail)?,
        }
    }
    if a.json {
        sink.write_all(if first { b"]\n" } else { b"\n]\n" }).map_err(io_fail)?;
    }
    bar.finish();
    match file {
        Some(mut f) => {
            f.flush().map_err(io_fail)?;
            let path = f.commit().map_err(io_fail)?;
            eprintln!("wrote {} ({} {what})", path.display(), a.points);
        }
        None => match lock.flush() {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => return Err(io_fail(e)),
            _ => {}
        },
    }
    Ok(())
}

/// The most simulated steps of one Monte Carlo check (runs × (burn-in + duration) / 1 ms):
/// about a minute on two cores at 13 million steps per second per core.
const MAX_MC_STEPS: f64 = 1e9;

/// Arguments of `rideheight analyze`.
#[derive(Args)]
#[command(after_help = concat!(
    "Prints a table (or --json); with --out DIR also writes analyze.json, analyze.csv and analyze.html into DIR.\n\n",
    "Limits: --monte-carlo at most 10000 runs, and runs × (10 s burn-in + --mc-duration) at most 1e9 steps of 1 ms (about a minute on two cores).\n\n",
    units_help!(),
    out_dir_help!()
))]
pub struct AnalyzeArgs {
    #[command(flatten)]
    pub(crate) car: CarArgs,
    #[command(flatten)]
    pub(crate) weights: WeightArgs,
    /// Analyse the passive car (springs and dampers only, no actuator force) instead.
    #[arg(long)]
    pub(crate) passive: bool,
    /// The road: `paper` (the paper's filtered white noise, independent tracks) or `iso:A` …
    /// `iso:H` (ISO 8608 class at the car's speed, the rear wheels on the front's track);
    /// append `+independent` or `+delay` (`+delay:N`: Padé order N) to choose the tracks.
    #[arg(long, default_value = "paper")]
    pub(crate) road: String,
    /// RMS road height of the paper's road, e.g. "1 cm" (bare number: m).
    #[arg(long, default_value = "1 cm", allow_hyphen_values = true)]
    pub(crate) road_rms: String,
    /// Tyre contact-patch length for a band-limited road, e.g. "160 mm" (default: the car's
    /// tyre_contact_length; 0: point contact).
    #[arg(long)]
    pub(crate) contact_length: Option<String>,
    /// Also run this many seeded Monte Carlo simulations (in parallel) and compare (at most
    /// 10000).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    pub(crate) monte_carlo: usize,
    /// Length of each Monte Carlo run, e.g. "100 s" (bare number: s).
    #[arg(long, default_value = "100 s", allow_hyphen_values = true)]
    pub(crate) mc_duration: String,
    /// First seed of the Monte Carlo runs (run k uses seed + k): change it to draw fresh noise,
    /// e.g. when comparing two roads.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub(crate) seed: u64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub(crate) json: bool,
    /// Also write analyze.json, analyze.csv and analyze.html into this directory (see Output
    /// below).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Write into --out even if it holds files rideheight did not write (they are kept).
    #[arg(long)]
    pub(crate) force: bool,
}

/// The road of `--road` with `--road-rms` for the paper's and `--contact-length`
/// ([`rideheight_vehicle::road::road_for_car`]: ISO roads put the rear wheels on the front's
/// track by default, the paper's road keeps the paper's independent tracks).
pub(crate) fn road_model(
    p: &rideheight_vehicle::HalfCarParams,
    road: &str,
    rms: &str,
    contact: Option<&str>,
) -> Result<rideheight_vehicle::road::RoadModel, Failure> {
    let r = if road.starts_with("paper") {
        let r = length("road-rms", rms)?;
        if !(r > 0.0) {
            return Err(Failure::input(format!("--road-rms {rms:?} must be greater than zero")));
        }
        r
    } else {
        f64::NAN
    };
    let contact = match contact {
        None => None,
        Some(c) => {
            let l = length("contact-length", c)?;
            if !(l >= 0.0 && l.is_finite()) {
                return Err(Failure::input(format!("--contact-length {c:?} must be zero or more")));
            }
            Some(l)
        }
    };
    rideheight_vehicle::road::road_for_car(road, p, r, contact)
        .map_err(|e| Failure::input(format!("--road \"{road}\": {e}")))
}

/// Runs `rideheight analyze`.
pub fn analyze(a: AnalyzeArgs) -> Result<(), Failure> {
    use rideheight_study::analysis::{analyze as run_analysis, design_for_road, monte_carlo_weighted, passive};
    if let rideheight_vehicle::AnyCar::Full(car) = crate::anycar::load_any(&a.car)? {
        return crate::anycar::analyze_full(&car, &a);
    }
    let p = load_car(&a.car)?;
    let w = a.weights.weights()?;
    let sys = model_from(&p, a.car.matrices.into());
    // Design for the road analysed: its own model is the disturbance model of (28).
    let road = road_model(&p, &a.road, &a.road_rms, a.contact_length.as_deref())?;
    let mc_seconds = if a.monte_carlo > 0 {
        count(
            "monte-carlo",
            a.monte_carlo,
            1,
            10_000,
            "a Monte Carlo check, not a batch job",
        )?;
        let secs = time("mc-duration", &a.mc_duration)?;
        if secs < 1e-3 {
            return Err(Failure::input(format!(
                "--mc-duration \"{}\" is shorter than the 1 ms step",
                a.mc_duration
            )));
        }
        let steps = a.monte_carlo as f64 * ((secs + 10.0) / 1e-3).round();
        if steps > MAX_MC_STEPS {
            return Err(Failure::input(format!(
                "--monte-carlo {} with --mc-duration \"{}\" is {steps:.3e} steps of 1 ms (with the 10 s burn-in of each run); at most {MAX_MC_STEPS:.0e} (about a minute on two cores): at most {:.0} s per run at this count",
                a.monte_carlo,
                a.mc_duration,
                (MAX_MC_STEPS / a.monte_carlo as f64 * 1e-3 - 10.0).max(0.0)
            )));
        }
        Some((secs, steps))
    } else {
        None
    };
    let dest = match &a.out {
        Some(d) => Some(out_dir(d, a.force)?),
        None => None,
    };
    let (reg, label) = if a.passive {
        (passive(&sys), "passive car".to_string())
    } else {
        (
            design_for_road(&sys, &road, &w)?,
            format!("LQR, Q = diag({}), R = diag({})", numbers(&w.q), numbers(&w.r)),
        )
    };
    let an = run_analysis(&p, &sys, &reg, &label, (!a.passive).then_some(&w), &road)?;
    for warning in &an.warnings {
        eprintln!("warning: {warning}");
    }
    let mc = match mc_seconds {
        Some((secs, steps)) => {
            let bar = Progress::new(
                &format!(
                    "Monte Carlo: {} runs of {} ({steps:.2e} steps)",
                    a.monte_carlo, a.mc_duration
                ),
                None,
                steps > 2e7,
            );
            let r = monte_carlo_weighted(
                &p,
                &sys,
                &reg,
                &road,
                (!a.passive).then_some(&w),
                a.monte_carlo,
                secs,
                1e-3,
                a.seed,
            )?;
            bar.finish();
            Some(r)
        }
        None => None,
    };
    if let Some(dest) = &dest {
        let secs = mc_seconds.map_or(0.0, |m| m.0);
        let dir = write_dir(dest, |d| {
            rideheight_study::analysis_report::write_analysis(
                &p,
                &an,
                mc.as_ref().map(|m| rideheight_study::analysis_report::MonteCarloRun {
                    rows: m.as_slice(),
                    runs: a.monte_carlo,
                    seconds: secs,
                    seed: a.seed,
                }),
                d,
            )
        })?;
        eprintln!("wrote {}", dir.join("analyze.html").display());
    }
    if a.json {
        let v = json!({"analysis": an, "monte_carlo": mc.as_ref().map(|m| m.iter().map(|(n, mean, se)| json!({"name": n, "mean": mean, "standard_error": se})).collect::<Vec<_>>())});
        println!("{}", serde_json::to_string_pretty(&v).expect("serializable"));
        return Ok(());
    }
    println!(
        "{} on {} ({:.4} m RMS), stationary, exact:",
        an.design, an.road, an.road_rms
    );
    for q in &an.quantities {
        match q.value {
            Some(v) => println!("  {:32} {:>14.6e} {}", q.name, v, q.unit),
            None => println!(
                "  {:32} {:>14} ({})",
                q.name,
                "unbounded",
                q.unbounded_because.as_deref().unwrap_or("")
            ),
        }
    }
    if let Some(mc) = mc {
        println!("Monte Carlo ({} seeded runs of {}):", a.monte_carlo, a.mc_duration);
        for (n, mean, se) in mc {
            let exact = an.value(&n).map_or_else(
                || "unbounded: the sample value grows with the run".into(),
                |v| {
                    if v == 0.0 {
                        format!("{v:.6e}: exactly zero, the sample value is the simulation's rounding")
                    } else {
                        let z = if se > 0.0 { (mean - v) / se } else { 0.0 };
                        format!("{v:.6e}, {z:+.1} standard errors")
                    }
                },
            );
            println!("  {:36} {:>14.6e} ± {:.1e}   (Lyapunov {exact})", n, mean, se);
        }
    }
    Ok(())
}

/// Arguments of `rideheight tradeoff`.
#[derive(Args)]
#[command(after_help = concat!(
    "Writes tradeoff.csv, tradeoff.json, the Pareto plots (SVG, PNG) and tradeoff.html into --out.\n\n",
    "Limits: --points from 2 to 10000 per sweep (three sweeps; about half a minute on two cores).\n\n",
    units_help!(),
    out_dir_help!()
))]
pub struct TradeoffArgs {
    #[command(flatten)]
    pub(crate) car: CarArgs,
    /// Designs per sweep (ρ in [1e0, 1e9]; pitch/CPDP weight ratio in [1e-3, 1e3]; actuator
    /// bandwidth in [1, 100] Hz); 2 to 10000.
    #[arg(long, default_value_t = 100, allow_hyphen_values = true)]
    pub(crate) points: usize,
    /// The road: `paper` or `iso:A` … `iso:H` (ISO 8608 class at the car's speed, rear on
    /// the front's track), optionally with `+independent` or `+delay`.
    #[arg(long, default_value = "paper")]
    pub(crate) road: String,
    /// RMS road height of the paper's road, e.g. "1 cm" (bare number: m).
    #[arg(long, default_value = "1 cm", allow_hyphen_values = true)]
    pub(crate) road_rms: String,
    /// Tyre contact-patch length for a band-limited road (default: the car's
    /// tyre_contact_length; 0: point contact).
    #[arg(long)]
    pub(crate) contact_length: Option<String>,
    /// Largest ρ of the ρ sweep (from 1); the other sweeps run at ρ_max·1e-3. A car on
    /// passive springs needs about 1e14 before its actuators matter.
    #[arg(long, default_value_t = 1e9)]
    pub(crate) rho_max: f64,
    /// Output directory (see Output below).
    #[arg(long, default_value = "results/tradeoff")]
    pub(crate) out: PathBuf,
    /// Write into --out even if it holds files rideheight did not write (they are kept).
    #[arg(long)]
    pub(crate) force: bool,
}

/// Runs `rideheight tradeoff`.
pub fn tradeoff(a: TradeoffArgs) -> Result<(), Failure> {
    if let rideheight_vehicle::AnyCar::Full(car) = crate::anycar::load_any(&a.car)? {
        return crate::anycar::tradeoff_full(&car, &a);
    }
    count(
        "points",
        a.points,
        2,
        10_000,
        "three sweeps of that many designs, about half a minute",
    )?;
    let p = load_car(&a.car)?;
    let sys = model_from(&p, a.car.matrices.into());
    // Every design is for the road analysed (tradeoff::tradeoff); `ad` is the filter of the
    // initial-pitch response.
    let road = road_model(&p, &a.road, &a.road_rms, a.contact_length.as_deref())?;
    if !(a.rho_max > 1.0 && a.rho_max.is_finite()) {
        return Err(Failure::input(format!(
            "--rho-max {} must be a finite number > 1",
            a.rho_max
        )));
    }
    let dest = out_dir(&a.out, a.force)?;
    let ad = road_filter(&p);
    let t0 = std::time::Instant::now();
    let bar = Progress::new(
        &format!("tradeoff: sweeps of {} designs", a.points),
        None,
        a.points > 1000,
    );
    let (pts, pas) = rideheight_study::tradeoff::tradeoff_range(&p, &sys, &ad, a.points, &road, [1.0, a.rho_max])?;
    bar.finish();
    let path = write_dir(&dest, |d| rideheight_study::tradeoff::write_tradeoff(&p, &pts, &pas, d))?;
    println!(
        "report: {} ({} designs; {:.2} s)",
        path.display(),
        pts.len(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Numbers for a label: `1e6, 1` (shortest form; a power of ten written as one).
fn numbers(v: &[f64]) -> String {
    v.iter()
        .map(|&x| {
            if x != 0.0 && !(1e-3..1e5).contains(&x.abs()) {
                format!("{x:e}")
            } else {
                format!("{x}")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}
