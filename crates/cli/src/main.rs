//! `rideheight`: the command-line front end. It parses arguments, dispatches to the library
//! crates and maps errors to exit codes; nothing else happens here.
//!
//! Exit codes: 0 success; 1 the computation failed (no solution, not stabilizable, …);
//! 2 bad input (unreadable file, malformed JSON/TOML, invalid value).

mod solve;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Active ride-height and pitch control for ground-effect race cars.
#[derive(Parser)]
#[command(name = "rideheight", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve one matrix equation from a JSON file and print the solution as JSON.
    Solve(solve::SolveArgs),
}

/// An error with the exit code it maps to.
pub struct Failure {
    /// 1: computation failed; 2: bad input.
    pub code: u8,
    /// One line for stderr.
    pub message: String,
}

impl Failure {
    /// Bad input (exit 2).
    pub fn input(message: impl Into<String>) -> Self {
        Self { code: 2, message: message.into() }
    }
    /// A failed computation (exit 1).
    pub fn compute(message: impl Into<String>) -> Self {
        Self { code: 1, message: message.into() }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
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
