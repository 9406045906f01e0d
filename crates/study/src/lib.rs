//! # rideheight-study
//!
//! The Metz & Maddock study end to end: [`paper::run_study`] designs the regulator at the
//! paper's four weight ratios and over a dense sweep, simulates the initial-pitch and road
//! responses ([`scenario`]), checks the paper's claims ([`claims`]), and [`report`] writes
//! figures ([`figures`]), tables, CSV/JSON and one self-contained HTML page
//! ([`output::OutputDir`] makes that atomic).

#![deny(missing_docs)]

pub mod aero;
pub mod analysis;
pub mod analysis_report;
pub mod claims;
pub mod digital;
pub mod digital_figures;
pub mod digital_report;
pub mod export;
pub mod figures;
pub mod fullcar;
pub mod fullcar_digital;
pub mod fullcar_report;
pub mod fullcar_sim;
pub mod fullcar_sweep;
pub mod fullcar_tradeoff;
pub(crate) mod html;
pub mod lap;
pub mod nonlinear;
pub mod output;
pub mod paper;
pub mod paper_figures;
pub mod report;
pub mod scenario;
pub mod sweep;
pub mod tradeoff;
pub mod weights;

/// The error for a file or directory that could not be written.
pub(crate) fn io_error(path: &std::path::Path, e: std::io::Error) -> StudyError {
    StudyError::Io {
        path: path.display().to_string(),
        source: e,
    }
}

/// A failed matrix equation is a failed computation of the control layer (the CLI maps both
/// the same way).
impl From<rideheight_equations::EquationError> for StudyError {
    fn from(e: rideheight_equations::EquationError) -> Self {
        StudyError::Control(e.into())
    }
}

impl From<rideheight_control::UnknownSignal> for StudyError {
    fn from(e: rideheight_control::UnknownSignal) -> Self {
        StudyError::Control(e.into())
    }
}

/// Errors of the study layer.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A design or simulation failed.
    #[error(transparent)]
    Control(#[from] rideheight_control::ControlError),
    /// Writing results failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// A sensor set cannot support an estimator.
    #[error("the sensor set {sensors} cannot be used: {detail}")]
    Sensors {
        /// The sensors.
        sensors: String,
        /// What they cannot see, and why it matters.
        detail: String,
    },
    /// A car or road the vehicle layer refuses.
    #[error(transparent)]
    Vehicle(#[from] rideheight_vehicle::VehicleError),
    /// Drawing a figure failed.
    #[error("drawing {figure}: {reason}")]
    Figure {
        /// Which figure.
        figure: String,
        /// Why.
        reason: String,
    },
}
