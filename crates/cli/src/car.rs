//! `rideheight car show|init`.

use crate::Failure;
use clap::Subcommand;
use rideheight_vehicle::HalfCarParams;
use std::path::{Path, PathBuf};

/// Car subcommands.
#[derive(Subcommand)]
pub enum CarCommand {
    /// Print the car (the built-in 1983 March 83C, builtin:NAME, or --car FILE) with units.
    Show {
        /// A car file (TOML, half-car or full car) or builtin:march-83c,
        /// builtin:march-83c-active, builtin:march-83c-full, builtin:march-83c-active-full;
        /// default: the built-in March 83C.
        #[arg(long)]
        car: Option<PathBuf>,
    },
    /// Write a built-in car as an editable, commented TOML file.
    #[command(
        after_help = "Writes FILE through a temporary name beside it, renamed into place when complete, and records it in its directory's .rideheight-output.json. An existing FILE is refused unless --force (a car file is yours to edit once written, so even one rideheight wrote is kept); a directory is always refused."
    )]
    Init {
        /// Where to write it.
        file: PathBuf,
        /// Replace an existing FILE.
        #[arg(long)]
        force: bool,
        /// Which built-in car: builtin:march-83c (the paper's, default) or
        /// builtin:march-83c-active (on springs, dampers, tyre damping, 15 Hz actuators).
        #[arg(long, default_value = "builtin:march-83c")]
        car: String,
        /// Write the full car (four corners, roll) of that car instead, for `rideheight
        /// fullcar --car FILE` and `rideheight lap --car FILE`.
        #[arg(long)]
        full: bool,
    },
}

/// Loads `--car FILE`, `--car builtin:NAME` or the built-in March 83C.
pub fn load(car: Option<&Path>) -> Result<HalfCarParams, Failure> {
    match car {
        None => Ok(HalfCarParams::march_83c()),
        Some(p) if p.to_str().is_some_and(|s| s.starts_with("builtin:")) => builtin(p.to_str().unwrap_or_default()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| Failure::input(format!("--car {}: cannot read the car file: {e}", p.display())))?;
            HalfCarParams::from_toml(&text).map_err(|e| Failure::input(format!("--car {}: {e}", p.display())))
        }
    }
}

fn builtin(name: &str) -> Result<HalfCarParams, Failure> {
    let n = name.strip_prefix("builtin:").unwrap_or(name);
    HalfCarParams::builtin(n).map_err(|_| {
        Failure::input(format!(
            "--car {name:?} is not a built-in car; use {}",
            HalfCarParams::BUILTIN
                .iter()
                .map(|b| format!("builtin:{b}"))
                .collect::<Vec<_>>()
                .join(" or ")
        ))
    })
}

/// Runs a car subcommand.
pub fn run(c: CarCommand) -> Result<(), Failure> {
    match c {
        CarCommand::Show { car } => {
            let args = crate::design::CarArgs {
                car: car.clone(),
                matrices: crate::design::Matrices::Derived,
                speed: None,
            };
            match crate::anycar::load_any(&args)? {
                rideheight_vehicle::AnyCar::Full(f) => crate::fullcar::print(&f.to_toml_commented()),
                rideheight_vehicle::AnyCar::Half(_) => crate::fullcar::print(&load(car.as_deref())?.show()),
            }
        }
        CarCommand::Init { file, force, car, full } => {
            // A built-in full car's name asks for the full car, with or without --full.
            let full = full || car.ends_with("-full");
            let text = if full {
                let name = car.strip_prefix("builtin:").unwrap_or(&car);
                let name = if name.ends_with("-full") {
                    name.to_string()
                } else {
                    format!("{name}-full")
                };
                rideheight_vehicle::fullcar::FullCarParams::builtin(&name)?.to_toml_commented()
            } else {
                builtin(&car)?.to_toml_commented()
            };
            // A car file is there to be edited: even one rideheight wrote is kept unless --force.
            if std::fs::symlink_metadata(&file).is_ok_and(|m| m.is_file()) && !force {
                return Err(Failure::input(format!(
                    "car init {} exists; refusing to replace it (a car file is yours to edit once written); pass --force to replace it",
                    file.display()
                )));
            }
            rideheight_study::output::FileOutput::write_all_to(&file, force, &text).map_err(|e| {
                match rideheight_study::output::refusal(&e) {
                    Some(r) => Failure::input(format!("car init {r}")),
                    None => Failure::compute(format!("cannot write {}: {e}", file.display())),
                }
            })?;
            eprintln!("wrote {} (edit it and pass it with --car)", file.display());
            Ok(())
        }
    }
}
