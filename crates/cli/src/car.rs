//! `rideheight car show|init`.

use crate::Failure;
use clap::Subcommand;
use rideheight_vehicle::HalfCarParams;
use std::path::{Path, PathBuf};

/// Car subcommands.
#[derive(Subcommand)]
pub enum CarCommand {
    /// Print the car (the built-in 1983 March 83C, or --car FILE) with units.
    Show {
        /// A car file (TOML); default: the built-in March 83C.
        #[arg(long)]
        car: Option<PathBuf>,
    },
    /// Write the built-in car as an editable, commented TOML file.
    Init {
        /// Where to write it.
        file: PathBuf,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
}

/// Loads `--car FILE` or the built-in car.
pub fn load(car: Option<&Path>) -> Result<HalfCarParams, Failure> {
    match car {
        None => Ok(HalfCarParams::march_83c()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| Failure::input(format!("cannot read the car file {}: {e}", p.display())))?;
            HalfCarParams::from_toml(&text).map_err(|e| Failure::input(format!("{}: {e}", p.display())))
        }
    }
}

/// Runs a car subcommand.
pub fn run(c: CarCommand) -> Result<(), Failure> {
    match c {
        CarCommand::Show { car } => {
            print!("{}", load(car.as_deref())?.show());
            Ok(())
        }
        CarCommand::Init { file, force } => {
            if file.exists() && !force {
                return Err(Failure::input(format!(
                    "{} exists; pass --force to overwrite it",
                    file.display()
                )));
            }
            let text = HalfCarParams::march_83c().to_toml_commented();
            let tmp = file.with_extension("toml.partial");
            std::fs::write(&tmp, &text)
                .and_then(|_| std::fs::rename(&tmp, &file))
                .map_err(|e| Failure::compute(format!("cannot write {}: {e}", file.display())))?;
            eprintln!("wrote {} (edit it and pass it with --car)", file.display());
            Ok(())
        }
    }
}
