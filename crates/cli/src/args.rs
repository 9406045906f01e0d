//! Shared parsing of physical values and weights, and where results go.

use crate::Failure;
use rideheight_control::Weights;
use rideheight_study::StudyError;
use rideheight_study::output::{Destination, FileOutput, ViaError, refusal};
use rideheight_vehicle::units::{Dimension, allowed_units, parse_quantity};
use std::path::{Path, PathBuf};

/// A value with a unit (a bare number is SI), as `--flag`.
pub(crate) fn quantity(flag: &str, text: &str, dim: Dimension) -> Result<f64, Failure> {
    parse_quantity(text, dim).map_err(|e| {
        Failure::input(format!(
            "--{flag} \"{text}\" is not {dim}: {e}; write {}",
            allowed_units(dim)
        ))
    })
}

/// A value with a unit that must be greater than zero.
pub(crate) fn positive(flag: &str, text: &str, dim: Dimension) -> Result<f64, Failure> {
    let v = quantity(flag, text, dim)?;
    if !(v > 0.0) {
        return Err(Failure::input(format!("--{flag} \"{text}\" must be greater than zero")));
    }
    Ok(v)
}

/// A value with a unit that must be zero or more.
pub(crate) fn non_negative(flag: &str, text: &str, dim: Dimension) -> Result<f64, Failure> {
    let v = quantity(flag, text, dim)?;
    if !(v >= 0.0) {
        return Err(Failure::input(format!("--{flag} \"{text}\" must be zero or more")));
    }
    Ok(v)
}

/// A time (s) > 0.
pub(crate) fn time(flag: &str, s: &str) -> Result<f64, Failure> {
    positive(flag, s, Dimension::Time)
}

/// A length (m).
pub(crate) fn length(flag: &str, s: &str) -> Result<f64, Failure> {
    quantity(flag, s, Dimension::Length)
}

/// Checks the weights of `--rho`, `--q`, `--r` ([`rideheight_study::weights::checked`]).
pub(crate) fn check_weights(rho: f64, q: Option<&[f64]>, r: Option<&[f64]>) -> Result<Weights, Failure> {
    rideheight_study::weights::checked(rho, q, r).map_err(weights_failure)
}

/// A weight error as the command line's: the field as its flag.
pub(crate) fn weights_failure(e: rideheight_study::weights::WeightsError) -> Failure {
    Failure::input(format!("--{e}"))
}

/// A count within `lo..=hi`.
pub(crate) fn count(flag: &str, n: usize, lo: usize, hi: usize, why: &str) -> Result<usize, Failure> {
    if n < lo {
        return Err(Failure::input(format!("--{flag} {n} is too few; use at least {lo}")));
    }
    if n > hi {
        return Err(Failure::input(format!(
            "--{flag} {n} is too many; at most {hi} ({why})"
        )));
    }
    Ok(n)
}

/// An I/O error while writing `path` (a refusal is bad input, naming `--flag`).
pub(crate) fn write_failure(flag: &str, path: &Path, e: &std::io::Error) -> Failure {
    match refusal(e) {
        Some(r) => Failure::input(format!("--{flag} {r}")),
        None => Failure::compute(format!("cannot write {}: {e}", path.display())),
    }
}

/// Where a directory output goes; checked before any work.
pub(crate) fn out_dir(path: &Path, force: bool) -> Result<Destination, Failure> {
    flag_dir("out", path, force)
}

/// [`out_dir`] for a directory given by another flag (`--export`), named in the refusal.
pub(crate) fn flag_dir(flag: &str, path: &Path, force: bool) -> Result<Destination, Failure> {
    let d = Destination::new(path, force);
    d.check().map_err(|e| write_failure(flag, path, &e))?;
    Ok(d)
}

/// Runs a study writer into `dest` (staged, then installed under the ownership rules).
pub(crate) fn write_dir(
    dest: &Destination,
    write: impl FnOnce(&Path) -> Result<PathBuf, StudyError>,
) -> Result<PathBuf, Failure> {
    dest.write_via(write).map_err(|e| match e {
        ViaError::Write(e) => e.into(),
        ViaError::Install(e) => write_failure("out", &dest.path, &e),
    })
}

/// Checks, before any work, that a single-file output may go to `path`, and that it is not
/// one of the run's inputs.
pub(crate) fn check_out_file(path: &Path, force: bool, inputs: &[(&str, Option<&Path>)]) -> Result<(), Failure> {
    for (flag, input) in inputs {
        if let Some(i) = input {
            let same = match (std::fs::canonicalize(i), std::fs::canonicalize(path)) {
                (Ok(a), Ok(b)) => a == b,
                _ => false,
            };
            if same {
                return Err(Failure::input(format!(
                    "--out {} is the {flag} file this run reads; refusing to overwrite it, even with --force",
                    path.display()
                )));
            }
        }
    }
    rideheight_study::output::check_file(path, force).map_err(|e| write_failure("out", path, &e))
}

/// Opens a single-file output (after [`check_out_file`]).
pub(crate) fn open_out_file(path: &Path, force: bool) -> Result<FileOutput, Failure> {
    FileOutput::create(path, force).map_err(|e| write_failure("out", path, &e))
}
