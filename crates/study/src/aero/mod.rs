//! The aero platform's studies: the trim over speed ([`trim`]), stability against speed with
//! the divergence and Hopf speeds ([`stability`]), gains scheduled on speed ([`schedule`]),
//! LQG with an estimator of the lagged downforce, fixed or scheduled ([`lqg`]), porpoising of
//! the non-linear car ([`porpoise`]) through the one closed loop of [`held`] (a held set point
//! with feedforward, integral action), the non-linear lap over a speed trace ([`lap`]), a road
//! under the car ([`track`]), the local track in the linear analysis ([`local_track`]) and
//! their pages and figures ([`report`], [`lap_report`], [`contour`]); the trim, stability and
//! porpoising studies on the full car too ([`fullcar`]) through what both cars share
//! ([`platform`]).
//!
//! Every study works on a [`rideheight_vehicle::aero::GroundEffectCar`] (the full-car ones on a
//! [`rideheight_vehicle::aero::FullGroundEffectCar`]) and refuses work
//! beyond the limits below before starting.

pub mod contour;
pub mod fullcar;
pub mod held;
pub mod lap;
pub mod lap_report;
pub mod local_track;
pub mod lqg;
pub mod platform;
pub mod porpoise;
pub mod report;
pub mod rk4;
pub mod schedule;
pub mod stability;
pub mod track;
pub mod trim;

/// At most this many speeds in a sweep.
pub const MAX_SPEEDS: usize = 2000;

/// Errors of the aero studies.
#[derive(Debug, thiserror::Error)]
pub enum AeroStudyError {
    /// The vehicle layer refused (a map, a car, a trim).
    #[error(transparent)]
    Aero(#[from] rideheight_vehicle::aero::AeroError),
    /// An option beyond its stated limits, or invalid.
    #[error("{what} = {value} is not allowed: {allowed}")]
    Invalid {
        /// Which option.
        what: String,
        /// The value.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// An eigenvalue computation or a design failed.
    #[error(transparent)]
    Study(#[from] crate::StudyError),
    /// A result that is not finite or cannot be resolved.
    #[error("{0}")]
    Unresolved(String),
}

impl From<rideheight_control::ControlError> for AeroStudyError {
    fn from(e: rideheight_control::ControlError) -> Self {
        Self::Study(e.into())
    }
}

impl From<rideheight_equations::EquationError> for AeroStudyError {
    fn from(e: rideheight_equations::EquationError) -> Self {
        Self::Study(e.into())
    }
}

/// `n` evenly spaced speeds from `lo` to `hi` (m/s), checked: `0 < lo < hi`, `2 ≤ n ≤`
/// [`MAX_SPEEDS`].
pub fn speed_grid(lo: f64, hi: f64, n: usize) -> Result<Vec<f64>, AeroStudyError> {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Err(AeroStudyError::Invalid {
            what: "speed range".into(),
            value: format!("{lo}…{hi} m/s"),
            allowed: "0 < lowest < highest speed, finite".into(),
        });
    }
    if !(2..=MAX_SPEEDS).contains(&n) {
        return Err(AeroStudyError::Invalid {
            what: "speed points".into(),
            value: n.to_string(),
            allowed: format!("2 to {MAX_SPEEDS}"),
        });
    }
    Ok((0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect())
}

impl From<rideheight_control::UnknownSignal> for AeroStudyError {
    fn from(e: rideheight_control::UnknownSignal) -> Self {
        Self::Study(e.into())
    }
}
