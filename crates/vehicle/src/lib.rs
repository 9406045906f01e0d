//! # rideheight-vehicle
//!
//! Vehicle models and their parameters: [`units`] reads quantities written with units,
//! [`car`] holds the half-car parameters (the built-in 1983 March 83C, car files in TOML),
//! [`halfcar`] builds the Metz & Maddock model (9)–(17), its printed variant and the road
//! shaping filter with the augmented system (21)–(22); [`road`] the road models; [`sensors`]
//! the sensors a race car carries as measurement rows; [`fullcar`] the full car on four
//! corners (heave, pitch, roll, warp, braking and cornering); [`aero`] the aero platform (maps
//! over ride height, the ground-effect car, trim and linearisation at trim).

#![deny(missing_docs)]

pub mod aero;
pub mod any_car;
pub mod car;
pub mod four_tracks;
pub mod fullcar;
pub mod fullcar_file;
pub mod halfcar;
pub mod road;
pub mod sensors;
pub mod units;

pub use any_car::AnyCar;
pub use car::HalfCarParams;
pub use halfcar::{MatrixSource, augmented, model, model_from, printed_model, road_filter};

/// A car file could not be used. Every variant names the key and says what is allowed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum VehicleError {
    /// The file is not valid TOML.
    #[error("the car file is not valid TOML: {0}")]
    Syntax(String),
    /// A key the file may not have.
    #[error("unknown key {key:?} in the car file; allowed keys: {allowed}")]
    UnknownKey {
        /// The key.
        key: String,
        /// The allowed keys.
        allowed: String,
    },
    /// A required key is absent.
    #[error("the car file has no {key:?}: it must give {what}")]
    MissingKey {
        /// The key.
        key: String,
        /// What it must give.
        what: String,
    },
    /// A value of the wrong kind, unit or range.
    #[error("{key} = {value} is not allowed: {allowed}")]
    BadValue {
        /// The key.
        key: String,
        /// The value as written.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// Values that contradict each other.
    #[error("inconsistent car geometry: {detail}")]
    Inconsistent {
        /// Why.
        detail: String,
    },
}
