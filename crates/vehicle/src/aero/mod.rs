//! The aero platform: downforce as a function of ride height and speed, the ground-effect
//! car that carries it, its static equilibrium (trim) and its linearisation there.
//!
//! The paper (Metz & Maddock 1986) reduces the floor to one number, a negative spring `k_a`
//! at the centre of pressure at one speed. Here the downforce at the front and rear axle is
//! a function of the front and rear ride heights, scaled with dynamic pressure:
//!
//! ```text
//! D_f,r(h_f, h_r, V) = D_f,r,ref(h_f, h_r) · ρV² / (ρ_ref·V_ref²)
//! ```
//!
//! with the ride heights measured at the axles from the mean track plane (the paper's model)
//! and the downforce positive downwards. One stage per file:
//!
//! | file | what |
//! |---|---|
//! | [`pchip`] | one-dimensional monotone cubic slopes (Fritsch–Carlson, Fritsch–Butland) |
//! | [`grid`] | a tabulated map on a non-uniform rectilinear grid: bicubic Hermite interpolation, CSV and TOML files |
//! | [`linear`] | the paper's `k_a` at its c.p. as an exact linear map |
//! | [`floor`] | an analytic ground-effect floor: a downforce peak at a critical ride height, stall below it, hysteresis, lag |
//! | [`map`] | the three behind one type, [`AeroMap`], with the speed scaling |
//! | [`car`] | the half-car with a map: [`GroundEffectCar`], its file format and the built-in cars |
//! | [`dynamics`] | the non-linear equations of motion on the map (bump stops, floor contact, actuator limits) |
//! | [`trim`] | the static equilibrium at a speed (damped Newton) |
//! | [`linearise`] | the linear model at a trim: the aero stiffness matrix and the lag as states |
//! | [`fullcar`] | the full car with a map: [`FullGroundEffectCar`] (the map at the axle ride heights, each axle's downforce split equally left and right), its file format, the built-in car |
//! | [`fullcar_dynamics`] | the full car's non-linear equations on the map (per corner: bump stops, floor contact, actuator limits and bandwidth; per axle: lag, hysteresis) |
//! | [`fullcar_trim`] | the full car's static equilibrium in heave, pitch and roll (damped Newton) |
//! | [`fullcar_linearise`] | the full car's linear model at a trim, with named states |

pub mod car;
pub mod dynamics;
pub mod floor;
pub mod fullcar;
pub mod fullcar_dynamics;
pub mod fullcar_linearise;
pub mod fullcar_trim;
pub mod grid;
pub mod linear;
pub mod linearise;
pub mod map;
pub mod pchip;
pub mod trim;

pub use car::GroundEffectCar;
pub use fullcar::FullGroundEffectCar;
pub use map::{AeroMap, AeroSample, FlowState};

/// Errors of the aero layer: every variant names the field or the speed and says why.
#[derive(Debug, Clone, thiserror::Error)]
pub enum AeroError {
    /// A map file or a map parameter that cannot be used.
    #[error("aero map {field}: {value} is not allowed: {allowed}")]
    Map {
        /// The field (column, key, row).
        field: String,
        /// The value as written.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The static equilibrium was not found.
    #[error("no trim at {speed:.3} m/s: {reason}")]
    Trim {
        /// The speed (m/s).
        speed: f64,
        /// Why (the Newton iteration's last residual, or what it met).
        reason: String,
    },
    /// The car file's aero part or the car is invalid.
    #[error(transparent)]
    Vehicle(#[from] crate::VehicleError),
}

/// Shorthand for a map error.
pub(crate) fn map_err(field: impl Into<String>, value: impl Into<String>, allowed: impl Into<String>) -> AeroError {
    AeroError::Map {
        field: field.into(),
        value: value.into(),
        allowed: allowed.into(),
    }
}
