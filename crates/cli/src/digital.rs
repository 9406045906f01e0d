//! `rideheight digital`, `rideheight lqg`, `rideheight export`.

use crate::Failure;
use crate::args::{count, non_negative, out_dir, positive, quantity, time, write_dir, write_failure};
use crate::design::{CarArgs, WeightArgs, load_car, road_model};
use crate::progress::Progress;
use clap::Args;
use rideheight_control::Weights;
use rideheight_study::digital::{Disturbances, LqgOptions, delay_study, lqg_analysis, lqg_design};
use rideheight_study::digital_report::{DelayDesignSummary, write_delay_study, write_lqg};
use rideheight_vehicle::HalfCarParams;
use rideheight_vehicle::sensors::parse_set;
use rideheight_vehicle::units::Dimension;
use std::path::PathBuf;

/// The fastest open-loop mode the half-car design must control
/// ([`rideheight_study::digital::fastest_controlled_mode`]).
pub(crate) fn fastest_controlled_mode(p: &HalfCarParams, w: &Weights) -> Result<(f64, (f64, f64)), Failure> {
    Ok(rideheight_study::digital::fastest_controlled_mode(p, w)?)
}

/// The rule for a sample period `h` of a design: the sampling must be faster than twice the
/// fastest mode the design must control (h·|λ| < π, its Nyquist rate), or that mode cannot
/// be controlled at all; below 10 samples per period of that mode (h·|λ| > 2π/10) the
/// design is degraded, which is warned about.
pub(crate) fn check_sample_period(
    flag: &str,
    text: &str,
    h: f64,
    p: &HalfCarParams,
    w: &Weights,
) -> Result<Option<String>, Failure> {
    let (mag, (re, im)) = fastest_controlled_mode(p, w)?;
    if mag == 0.0 {
        return Ok(None);
    }
    let mode = if im.abs() > 0.0 {
        format!("λ = {re:.3} ± {:.3}i rad/s, |λ| = {mag:.3} rad/s", im.abs())
    } else {
        format!("λ = {re:.3} rad/s")
    };
    let limit = std::f64::consts::PI / mag;
    if h >= limit {
        return Err(Failure::input(format!(
            "--{flag} \"{text}\" is too long for the fastest open-loop mode the design must control ({mode}): sampling must be faster than twice that mode, h < π/|λ| = {:.2} ms",
            limit * 1e3
        )));
    }
    let per = 2.0 * std::f64::consts::PI / (mag * h);
    if per < 10.0 {
        let w = format!(
            "--{flag} \"{text}\" gives only {per:.1} samples per period of the fastest open-loop mode the design must control ({mode}); the design is degraded below 10 (h ≤ {:.2} ms)",
            0.2 * std::f64::consts::PI / mag * 1e3
        );
        eprintln!("warning: {w}");
        return Ok(Some(w));
    }
    Ok(None)
}

pub(crate) fn timing(h: &str, tau: &str) -> Result<(f64, f64), Failure> {
    let hv = time("sample-period", h)?;
    let t = non_negative("delay", tau, Dimension::Time)?;
    if t > hv {
        return Err(Failure::input(format!(
            "--delay \"{tau}\" ({} ms) is longer than --sample-period \"{h}\" ({} ms): the computation must finish within one period (0 ≤ τ ≤ h)",
            t * 1e3,
            hv * 1e3
        )));
    }
    Ok((hv, t))
}

fn checked_weights(w: &WeightArgs) -> Result<Weights, Failure> {
    w.weights()
}

/// Arguments of `rideheight digital`.
#[derive(Args)]
#[command(after_help = concat!(
    "Writes digital.csv, digital.json, the figures (SVG, PNG) and digital.html into --out.\n\n",
    "Limits and rules: --sample-period must be shorter than π/|λ| for the fastest open-loop mode the design must control (its Nyquist rate; the March 83C's fastest is its unstable pitch mode), and below 10 samples per period of that mode it is warned about; 0 ≤ --delay ≤ --sample-period; the grid from --h-min to --h-max (at most 1 s, and below π/|λ| too) with 2 to 1000 --points and at most 21 --fractions, each in [0, 1].\n\n",
    units_help!(),
    out_dir_help!()
))]
pub struct DigitalArgs {
    #[command(flatten)]
    pub(crate) car: CarArgs,
    #[command(flatten)]
    pub(crate) weights: WeightArgs,
    /// Sample period of the design, e.g. "2 ms" (bare number: s).
    #[arg(long, default_value = "2 ms", allow_hyphen_values = true)]
    pub(crate) sample_period: String,
    /// Computation delay of the design (0 ≤ τ ≤ h), e.g. "1 ms" or 0 (bare number: s).
    #[arg(long, default_value = "1 ms", allow_hyphen_values = true)]
    pub(crate) delay: String,
    /// Shortest sample period of the study grid (bare number: s).
    #[arg(long, default_value = "0.5 ms", allow_hyphen_values = true)]
    pub(crate) h_min: String,
    /// Longest sample period of the study grid, at most 1 s (bare number: s).
    #[arg(long, default_value = "100 ms", allow_hyphen_values = true)]
    pub(crate) h_max: String,
    /// Number of log-spaced sample periods in the grid (2 to 1000).
    #[arg(long, default_value_t = 25, allow_hyphen_values = true)]
    pub(crate) points: usize,
    /// Delay fractions τ/h of the grid, each in [0, 1] (at most 21).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0,0.25,0.5,0.75,1",
        allow_hyphen_values = true
    )]
    pub(crate) fractions: Vec<f64>,
    /// Initial pitch of the cost's response, e.g. 0.1 or "5 deg" (bare number: rad).
    #[arg(long, default_value = "0.1", allow_hyphen_values = true)]
    theta0: String,
    /// Output directory (see Output below).
    #[arg(long, default_value = "results/digital")]
    pub(crate) out: PathBuf,
    /// Write into --out even if it holds files rideheight did not write (they are kept).
    #[arg(long)]
    pub(crate) force: bool,
}

/// The grid and the design point of `rideheight digital`, checked.
pub(crate) struct Grid {
    /// The design's sample period and delay (s).
    pub(crate) h: f64,
    pub(crate) tau: f64,
    /// The grid's longest sample period (s).
    pub(crate) h_max: f64,
    /// The grid's sample periods, log-spaced (s).
    pub(crate) hs: Vec<f64>,
    /// The delay fractions τ/h.
    pub(crate) fracs: Vec<f64>,
    /// Initial pitch of the cost's response (rad).
    pub(crate) theta0: f64,
}

fn grid(a: &DigitalArgs) -> Result<Grid, Failure> {
    let (h, tau) = timing(&a.sample_period, &a.delay)?;
    let h_min = time("h-min", &a.h_min)?;
    let h_max = time("h-max", &a.h_max)?;
    count(
        "points",
        a.points,
        2,
        1000,
        "each grid point is a delay-aware and a naive design per fraction",
    )?;
    if !(h_max > h_min) {
        return Err(Failure::input(format!(
            "--h-min \"{}\" and --h-max \"{}\": need h-min < h-max",
            a.h_min, a.h_max
        )));
    }
    if h_max > 1.0 {
        return Err(Failure::input(format!(
            "--h-max \"{}\" is longer than 1 s; a ride-height controller samples far faster",
            a.h_max
        )));
    }
    if let Some(f) = a.fractions.iter().find(|f| !(**f >= 0.0 && **f <= 1.0)) {
        return Err(Failure::input(format!(
            "--fractions contains {f}: each τ/h must be in [0, 1]"
        )));
    }
    if a.fractions.is_empty() || a.fractions.len() > 21 {
        return Err(Failure::input(format!(
            "--fractions gives {} values; give 1 to 21",
            a.fractions.len()
        )));
    }
    let theta0 = quantity("theta0", &a.theta0, Dimension::Angle)?;
    if !(theta0 != 0.0) {
        return Err(Failure::input(format!(
            "--theta0 \"{}\" must be a non-zero angle",
            a.theta0
        )));
    }
    let hs: Vec<f64> = (0..a.points)
        .map(|i| h_min * (h_max / h_min).powf(i as f64 / (a.points - 1) as f64))
        .collect();
    let mut fracs = a.fractions.clone();
    fracs.dedup();
    Ok(Grid {
        h,
        tau,
        h_max,
        hs,
        fracs,
        theta0,
    })
}

/// Runs `rideheight digital`.
pub fn digital(a: DigitalArgs) -> Result<(), Failure> {
    let g = grid(&a)?;
    if let rideheight_vehicle::AnyCar::Full(car) = crate::anycar::load_any(&a.car)? {
        return crate::anycar::digital_full(&car, &a, &g);
    }
    let p = load_car(&a.car)?;
    let w = checked_weights(&a.weights)?;
    let Grid {
        h,
        tau,
        h_max,
        hs,
        fracs,
        theta0,
    } = g;
    let warning = check_sample_period("sample-period", &a.sample_period, h, &p, &w)?;
    let nyquist = std::f64::consts::PI / fastest_controlled_mode(&p, &w)?.0;
    if h_max >= nyquist {
        return Err(Failure::input(format!(
            "--h-max \"{}\" is not below π/|λ| = {:.2} ms of the fastest open-loop mode the design must control: no design can control it at that sample period",
            a.h_max,
            nyquist * 1e3
        )));
    }
    let dest = out_dir(&a.out, a.force)?;
    let bar = Progress::new(
        &format!("digital: {} sample periods × {} delay fractions", a.points, fracs.len()),
        None,
        a.points * fracs.len() > 500,
    );
    let st = delay_study(&p, &w, &hs, &fracs, theta0)?;
    let one = delay_study(&p, &w, &[h], &[tau / h], theta0)?;
    bar.finish();
    let pt = &one.points[0];
    let reg = rideheight_study::digital::delay_design(&p, &w, h, tau)?;
    let k = &reg.0.riccati.k;
    let summary = DelayDesignSummary {
        h,
        tau,
        k: (0..k.nrows())
            .map(|i| (0..k.ncols()).map(|j| k[(i, j)]).collect())
            .collect(),
        states: reg.1.iter().map(|s| s.name.clone()).collect(),
        aware_radius: pt.aware_radius,
        aware_cost_ratio: pt.aware_cost_ratio,
        naive_radius: pt.naive_radius,
        naive_cost_ratio: pt.naive_cost_ratio,
        warnings: warning.into_iter().collect(),
    };
    let dir = write_dir(&dest, |d| write_delay_study(&p, &p.name, &summary, &st, d))?;
    println!(
        "delay-aware design at h = {} ms, τ = {} ms on {} design states + 2 held forces",
        h * 1e3,
        tau * 1e3,
        st.states
    );
    println!("  u_k = −K·[x_k; u_k−1], K (N per state unit):");
    for (i, row) in summary.k.iter().enumerate() {
        let cells: Vec<String> = row
            .iter()
            .zip(&summary.states)
            .map(|(v, s)| format!("{s} {v:.4e}"))
            .collect();
        println!("    {}: {}", ["F_f", "F_r"][i], cells.join(", "));
    }
    let ratio = |r: Option<f64>| match r {
        Some(v) => format!("cost {v:.6} × the continuous optimum"),
        None => "UNSTABLE".into(),
    };
    println!(
        "  delay-aware: spectral radius {:.6}, {}",
        pt.aware_radius,
        ratio(pt.aware_cost_ratio)
    );
    println!(
        "  naive (continuous gain at the samples): spectral radius {:.6}, {}",
        pt.naive_radius,
        ratio(pt.naive_cost_ratio)
    );
    for l in &st.naive_limits {
        match l.h_max {
            Some(hm) => println!(
                "  naive design goes unstable beyond h = {:.2} ms at τ/h = {}",
                hm * 1e3,
                l.tau_fraction
            ),
            None => println!(
                "  naive design at τ/h = {}: {}",
                l.tau_fraction,
                st.describe_naive_limit(l)
            ),
        }
    }
    println!("wrote {}", dir.join("digital.html").display());
    Ok(())
}

/// Arguments shared by `lqg` and `export`.
#[derive(Args)]
pub struct LqgArgs {
    #[command(flatten)]
    pub(crate) car: CarArgs,
    #[command(flatten)]
    pub(crate) weights: WeightArgs,
    /// Sample period, e.g. "1 ms" (bare number: s); shorter than π/|λ| of the fastest
    /// open-loop mode the design must control.
    #[arg(long, default_value = "1 ms", allow_hyphen_values = true)]
    pub(crate) sample_period: String,
    /// Computation delay (0 ≤ τ ≤ h), e.g. "0.5 ms" (bare number: s).
    #[arg(long, default_value = "0.5 ms", allow_hyphen_values = true)]
    pub(crate) delay: String,
    /// Sensor set: names (laser_front, laser_rear, gyro, accel_front, accel_rear,
    /// stroke_front, stroke_rear, force_front, force_rear) or groups (lasers, accels,
    /// strokes, forces, all). Noise levels come from the car file.
    #[arg(long, default_value = "lasers,gyro")]
    pub(crate) sensors: String,
    /// White force disturbance at each axle for the estimator and the simulation, e.g. 100
    /// or "100 N^2*s" (bare number: N²·s).
    #[arg(long, default_value = "100 N^2*s", allow_hyphen_values = true)]
    pub(crate) force_disturbance: String,
    /// The road: `paper` or `iso:A` … `iso:H` (rear on the front's track), optionally
    /// `+independent` or `+delay`.
    #[arg(long, default_value = "paper")]
    pub(crate) road: String,
    /// RMS road height of the paper's road (bare number: m).
    #[arg(long, default_value = "1 cm", allow_hyphen_values = true)]
    pub(crate) road_rms: String,
    /// Tyre contact-patch length for a band-limited road (default: the car's
    /// tyre_contact_length; 0: point contact).
    #[arg(long)]
    pub(crate) contact_length: Option<String>,
}

fn lqg_options(p: &HalfCarParams, a: &LqgArgs) -> Result<(LqgOptions, Option<String>), Failure> {
    let w = checked_weights(&a.weights)?;
    let (h, tau) = timing(&a.sample_period, &a.delay)?;
    let sensors = parse_set(&a.sensors).map_err(|e| Failure::input(format!("--{e}")))?;
    let fd = non_negative(
        "force-disturbance",
        &a.force_disturbance,
        Dimension::ForceNoiseIntensity,
    )?;
    let warning = check_sample_period("sample-period", &a.sample_period, h, p, &w)?;
    Ok((
        LqgOptions {
            weights: w,
            h,
            tau,
            sensors,
            dist: Disturbances {
                force_intensity: fd,
                road: road_model(p, &a.road, &a.road_rms, a.contact_length.as_deref())?,
            },
        },
        warning,
    ))
}

/// Arguments of `rideheight lqg`.
#[derive(Args)]
#[command(after_help = concat!(
    "Writes lqg.json, lqg-sim.csv, lqg-ka.csv, lqg-loops.csv, the figures (SVG, PNG) and lqg.html into --out.\n\n",
    "Limits and rules: --sample-period must be shorter than π/|λ| for the fastest open-loop mode the design must control (its Nyquist rate), and below 10 samples per period of that mode it is warned about; 0 ≤ --delay ≤ --sample-period; --duration at most 5000000 samples; --ka-percent in (0, 100).\n\n",
    units_help!(),
    out_dir_help!()
))]
pub struct LqgCommand {
    #[command(flatten)]
    pub(crate) lqg: LqgArgs,
    /// Check stability for the aero stiffness off by up to ± this many percent, in (0, 100).
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true)]
    pub(crate) ka_percent: f64,
    /// Length of the seeded simulation, e.g. "30 s" (bare number: s); at most 5000000 samples.
    #[arg(long, default_value = "30 s", allow_hyphen_values = true)]
    pub(crate) duration: String,
    /// Seed of the simulation's noise.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub(crate) seed: u64,
    /// Output directory (see Output below).
    #[arg(long, default_value = "results/lqg")]
    pub(crate) out: PathBuf,
    /// Write into --out even if it holds files rideheight did not write (they are kept).
    #[arg(long)]
    pub(crate) force: bool,
}

/// Runs `rideheight lqg`.
pub fn lqg(a: LqgCommand) -> Result<(), Failure> {
    if let rideheight_vehicle::AnyCar::Full(car) = crate::anycar::load_any(&a.lqg.car)? {
        return crate::anycar::lqg_full(&car, &a);
    }
    let p = load_car(&a.lqg.car)?;
    let (o, warning) = lqg_options(&p, &a.lqg)?;
    if !(a.ka_percent > 0.0 && a.ka_percent < 100.0) {
        return Err(Failure::input(format!(
            "--ka-percent {} must be in (0, 100)",
            a.ka_percent
        )));
    }
    let seconds = time("duration", &a.duration)?;
    if seconds / o.h > 5e6 {
        return Err(Failure::input(format!(
            "--duration \"{}\" is {} samples at --sample-period {} ms; at most 5000000",
            a.duration,
            (seconds / o.h).round(),
            o.h * 1e3
        )));
    }
    if seconds < o.h {
        return Err(Failure::input(format!(
            "--duration \"{}\" is shorter than one sample period",
            a.duration
        )));
    }
    let dest = out_dir(&a.out, a.force)?;
    let d = lqg_design(&p, &o).map_err(|e| match e {
        rideheight_study::StudyError::Sensors { .. } => Failure::input(format!("--sensors {}: {e}", a.lqg.sensors)),
        other => other.into(),
    })?;
    let bar = Progress::new(
        &format!("lqg: margins, k_a scan, {:.0} samples of simulation", seconds / o.h),
        None,
        seconds / o.h > 1e6,
    );
    let (mut an, run) = lqg_analysis(
        &p,
        &d,
        &o,
        a.ka_percent,
        seconds,
        rideheight_study::paper::THETA0,
        a.seed,
    )?;
    bar.finish();
    an.warnings.extend(warning);
    let dir = write_dir(&dest, |dd| write_lqg(&p, &d, &an, &run, dd))?;
    println!(
        "sampled LQG: h = {} ms, τ = {} ms, sensors {}; {} design states + 2 held forces",
        o.h * 1e3,
        o.tau * 1e3,
        o.sensors.iter().map(|s| s.name()).collect::<Vec<_>>().join(", "),
        d.plant.states.len()
    );
    println!(
        "  closed-loop spectral radius {:.6} ({:.6} without the modes left on the unit circle)",
        an.closed_loop_radius, an.acting_radius
    );
    for (name, m) in &an.margins {
        println!(
            "  {name}: gain margin {:.3}..{:.3} ({:+.1}/{:+.1} dB), phase margin {:.1}° at {:.2} Hz, delay margin {:.2} ms, disk margin α = {:.3}",
            m.gain_low,
            m.gain_high,
            m.gain_low_db,
            m.gain_high_db,
            m.phase_deg,
            m.phase_crossover_hz,
            m.delay * 1e3,
            m.disk_alpha
        );
    }
    println!(
        "  aero stiffness: {} ({} over ±{} %)",
        an.ka.describe(),
        if an.ka.stable_over_range {
            "stable"
        } else {
            "NOT stable"
        },
        an.ka.percent
    );
    for r in &an.loss {
        let f = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.4e}"));
        println!(
            "  RMS {} ({}): full-state {}, LQG {}, simulated {}",
            r.name,
            r.unit,
            f(r.full_state),
            f(r.lqg),
            f(r.simulated)
        );
    }
    if let Some(n) = &an.loss_note {
        println!("  {n}");
    }
    println!("wrote {}", dir.join("lqg.html").display());
    Ok(())
}

/// Arguments of `rideheight export`.
#[derive(Args)]
#[command(after_help = concat!(
    "Writes gains.rs, gains.json, gains.h, rideheight_controller.c and rideheight_controller.h into --out (only those: the rest of a firmware folder is left alone, see Output).\n\n",
    "Limits and rules: --sample-period must be shorter than π/|λ| for the fastest open-loop mode the design must control (its Nyquist rate), and below 10 samples per period of that mode it is warned about; 0 ≤ --delay ≤ --sample-period; --force-limit > 0.\n\n",
    units_help!(),
    out_dir_help!()
))]
pub struct ExportArgs {
    #[command(flatten)]
    pub(crate) lqg: LqgArgs,
    /// Force limit per actuator, e.g. "2 kN" (bare number: N; default: the car's force
    /// limits, else 10 kN).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) force_limit: Option<String>,
    /// Output directory for gains.rs, gains.json, gains.h and rideheight_controller.c/.h (see
    /// Output below).
    #[arg(long, default_value = "results/export")]
    pub(crate) out: PathBuf,
    /// Write into --out even if it holds files rideheight did not write (they are kept).
    #[arg(long)]
    pub(crate) force: bool,
}

/// Runs `rideheight export`.
pub fn export(a: ExportArgs) -> Result<(), Failure> {
    if let rideheight_vehicle::AnyCar::Full(car) = crate::anycar::load_any(&a.lqg.car)? {
        return crate::anycar::export_full(&car, &a);
    }
    let p = load_car(&a.lqg.car)?;
    let (o, _warning) = lqg_options(&p, &a.lqg)?;
    let lim = match &a.force_limit {
        Some(s) => {
            let v = positive("force-limit", s, Dimension::Force)?;
            [v, v]
        }
        None => [p.force_limit[0].unwrap_or(1e4), p.force_limit[1].unwrap_or(1e4)],
    };
    let dest = out_dir(&a.out, a.force)?;
    let d = lqg_design(&p, &o).map_err(|e| match e {
        rideheight_study::StudyError::Sensors { .. } => Failure::input(format!("--sensors {}: {e}", a.lqg.sensors)),
        other => other.into(),
    })?;
    let sensors = o.sensors.iter().map(|s| s.name()).collect::<Vec<_>>().join(", ");
    let inputs = rideheight_vehicle::model(&p).inputs;
    let e = rideheight_study::export::Export::from_lqg(
        &d,
        &inputs,
        vec![-lim[0], -lim[1]],
        vec![lim[0], lim[1]],
        format!(
            "{}; sampled LQG, Q = diag({:?}), R = diag({:?}), h = {} s, delay {} s, sensors {sensors}",
            p.name, o.weights.q, o.weights.r, o.h, o.tau
        ),
    );
    let out = rideheight_study::output::OutputDir::create_with(&dest.path, dest.force)
        .map_err(|err| write_failure("out", &a.out, &err))?;
    for (name, text) in e.files() {
        out.write(name, &text)
            .map_err(|err| Failure::compute(format!("cannot write {name}: {err}")))?;
    }
    let dir = out.commit().map_err(|err| write_failure("out", &a.out, &err))?;
    println!(
        "exported: {} (gains.rs, gains.json, gains.h, rideheight_controller.c/.h; {} states, 2 actuators, {} sensors ({sensors}), h = {} s)",
        dir.display(),
        d.design.phi.nrows(),
        d.design.c.nrows(),
        o.h
    );
    Ok(())
}
