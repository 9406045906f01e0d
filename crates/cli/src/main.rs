//! `rideheight`: the command-line front end. It parses arguments, dispatches to the library
//! crates and maps errors to exit codes; nothing else happens here.
//!
//! Exit codes: 0 success; 1 the computation failed (no solution of the kind asked, not
//! stabilizable, a file could not be written, …); 2 bad input (unreadable or invalid file,
//! invalid option value); 3 a result was computed but the computation cannot vouch for it
//! (not certified: residual, forward-error estimate or closed-loop stability check failed),
//! or no method could compute a solution that exists.

/// Help text shared by every command that takes physical values.
macro_rules! units_help {
    () => {
        "Values with units: a bare number is SI (s, m, rad, Hz, N, N²·s, m/s); or write the unit, e.g. \"1 ms\", \"500 us\", \"1 in\", \"5 deg\", \"5 Hz\", \"2 kN\", \"100 N^2*s\", \"150 mph\". Negative numbers are read as values (--rho -1), so that the check of the value answers.\n\n"
    };
}

/// Help text on what `--out DIR` does and refuses.
macro_rules! out_dir_help {
    () => {
        "Output: the results go into --out DIR through a private staging directory, and only when everything succeeded (a failed run leaves nothing); DIR gets a manifest, .rideheight-output.json, of the files rideheight wrote. A DIR holding only rideheight's own, unchanged files is replaced atomically. A DIR holding anything else, or a file named DIR, is refused before any work, naming what is in the way; with --force rideheight's files are written beside the others, file by file, and nobody else's file is removed or replaced (a foreign file with the name of one rideheight writes is refused even then). The current directory is never replaced, only written into."
    };
}

/// Help text on what `--out FILE` does and refuses.
macro_rules! out_file_help {
    () => {
        "Output: --out FILE is written to a temporary name beside it and renamed into place when complete, and recorded in its directory's .rideheight-output.json. An existing FILE that rideheight did not write (or that was changed since) is refused unless --force; a directory, or a file the run reads, is always refused. Without --out the results go to standard output."
    };
}

mod aero;
mod aero_runs;
mod anycar;
mod args;
mod car;
mod design;
mod digital;
mod fullcar;
mod progress;
mod solve;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Active ride-height and pitch control for ground-effect race cars.
#[derive(Parser)]
#[command(name = "rideheight", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// No progress bars or progress lines on standard error.
    #[arg(long, global = true)]
    quiet: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Run Metz & Maddock (1986) end to end: designs, figures, claims, report.html.
    Paper(design::PaperArgs),
    /// Show or write a car file.
    #[command(subcommand)]
    Car(car::CarCommand),
    /// One regulator design: gains, poles, the modes left alone.
    Design(design::DesignArgs),
    /// Simulate one scenario of one design; CSV out.
    Simulate(design::SimulateArgs),
    /// Sweep N log-spaced ρ in [1e0, 1e9]: design, poles, 10 s initial-pitch metrics.
    Sweep(design::SweepArgs),
    /// Stationary statistics of one design on the random road (exact, by Lyapunov equation).
    Analyze(design::AnalyzeArgs),
    /// Trade-off sweeps (ρ, pitch weight) with Pareto plots; the passive car marked.
    Tradeoff(design::TradeoffArgs),
    /// Digital control with computation delay: the delay-aware design and the h/τ study
    /// against the naive one.
    Digital(digital::DigitalArgs),
    /// Sampled LQG with a sensor set: observability, margins, k_a robustness, loss, simulation.
    Lqg(digital::LqgCommand),
    /// Export a sampled LQG design for the embedded controller: Rust constants, JSON, C header.
    Export(digital::ExportArgs),
    /// The full car (heave, pitch, roll on four corners) on four wheel tracks: design, modes,
    /// stationary RMS values.
    Fullcar(fullcar::FullCarCommand),
    /// The full car over a lap (braking, cornering): passive, feedback, feedback with the
    /// feedforward of the measured accelerations; lap.html, lap.csv, figures.
    Lap(fullcar::LapArgs),
    /// The aero platform: maps over ride height, trim over speed, stability against speed
    /// (divergence, Hopf), porpoising.
    #[command(subcommand)]
    Aero(aero::AeroCommand),
    /// Solve one matrix equation from a JSON file and print the solution as JSON.
    Solve(solve::SolveArgs),
}

/// An error with the exit code it maps to.
pub struct Failure {
    /// 1: computation failed; 2: bad input; 3: not certified.
    pub code: u8,
    /// One line for stderr.
    pub message: String,
}

impl Failure {
    /// Bad input (exit 2).
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            code: 2,
            message: message.into(),
        }
    }
    /// A failed computation (exit 1).
    pub fn compute(message: impl Into<String>) -> Self {
        Self {
            code: 1,
            message: message.into(),
        }
    }
    /// A result the computation cannot vouch for (exit 3).
    pub fn uncertified(message: impl Into<String>) -> Self {
        Self {
            code: 3,
            message: message.into(),
        }
    }
}

impl From<rideheight_vehicle::VehicleError> for Failure {
    fn from(e: rideheight_vehicle::VehicleError) -> Self {
        Failure::input(e.to_string())
    }
}

impl From<rideheight_control::ControlError> for Failure {
    fn from(e: rideheight_control::ControlError) -> Self {
        match e {
            rideheight_control::ControlError::Invalid { .. }
            | rideheight_control::ControlError::UnknownSignal(_)
            | rideheight_control::ControlError::Model(_) => Failure::input(e.to_string()),
            rideheight_control::ControlError::Equation(eq) => solve::eq_err(eq),
        }
    }
}

impl From<rideheight_study::StudyError> for Failure {
    fn from(e: rideheight_study::StudyError) -> Self {
        match e {
            rideheight_study::StudyError::Control(c) => c.into(),
            rideheight_study::StudyError::Vehicle(v) => v.into(),
            rideheight_study::StudyError::Io { ref path, ref source } => {
                args::write_failure("out", std::path::Path::new(path), source)
            }
            other => Failure::compute(other.to_string()),
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            // One line: clap's first line, with a pointer to the help.
            let text = e.to_string();
            let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
            let mut first = lines
                .next()
                .unwrap_or("invalid arguments")
                .trim_start_matches("error: ")
                .to_string();
            // "the following required arguments were not provided:" names them on the next lines.
            if first.ends_with(':') {
                let named: Vec<&str> = lines
                    .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("tip:"))
                    .collect();
                first = format!("{} {}", first, named.join(", "));
            }
            let tip = text
                .lines()
                .map(str::trim)
                .find(|l| l.starts_with("tip:"))
                .map(|t| format!(" ({t})"))
                .unwrap_or_default();
            let sub = std::env::args()
                .nth(1)
                .filter(|a| !a.starts_with('-') && a.chars().all(|c| c.is_ascii_lowercase()) && a.len() < 12)
                .map(|a| format!("{a} "))
                .unwrap_or_default();
            eprintln!("error: {first}{tip}; see rideheight {sub}--help");
            return ExitCode::from(2);
        }
    };
    progress::set_quiet(cli.quiet);
    let result = match cli.command {
        Command::Paper(a) => design::paper(a),
        Command::Car(c) => car::run(c),
        Command::Design(a) => design::design(a),
        Command::Simulate(a) => design::simulate(a),
        Command::Sweep(a) => design::sweep(a),
        Command::Analyze(a) => design::analyze(a),
        Command::Fullcar(a) => fullcar::fullcar(a),
        Command::Lap(a) => fullcar::lap(a),
        Command::Tradeoff(a) => design::tradeoff(a),
        Command::Digital(a) => digital::digital(a),
        Command::Lqg(a) => digital::lqg(a),
        Command::Export(a) => digital::export(a),
        Command::Aero(a) => aero::run(a),
        Command::Solve(args) => solve::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message.replace('\n', " "));
            ExitCode::from(f.code)
        }
    }
}
