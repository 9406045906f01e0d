//! # rideheight-control
//!
//! The control layer: state-space systems with named states, inputs, disturbances and
//! outputs ([`StateSpace`]); the linear quadratic regulator with disturbance feedforward of
//! Metz & Maddock (1986) eqs. (25)–(28) ([`design_lqr_feedforward`]); and exact sampled
//! simulation of linear systems ([`simulate`]).

#![deny(missing_docs)]

pub mod delay;
pub mod digital;
pub mod kalman;
pub mod lqr;
pub mod margins;
pub mod pade;
pub mod sampled;
pub mod sim;
pub mod statespace;
pub mod stochastic;

pub use lqr::{Regulator, Weights, design_lqr_feedforward, design_lqr_feedforward_model};
pub use rideheight_equations::{self as equations, Mat};
pub use sim::{Discretized, Stepper, Trajectory, apply_columns, output_states, simulate, stream_outputs};
pub use statespace::{ModelError, Signal, SignalKind, StateSpace, UnknownSignal, signal_index};

/// Errors of the control layer.
#[derive(Debug, thiserror::Error)]
pub enum ControlError {
    /// A matrix equation failed.
    #[error(transparent)]
    Equation(#[from] rideheight_equations::EquationError),
    /// A signal looked up by a name the model does not have.
    #[error(transparent)]
    UnknownSignal(#[from] UnknownSignal),
    /// A model whose matrices and signal lists do not fit together.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A weight or option is invalid.
    #[error("{what} = {value} is not allowed: {allowed}")]
    Invalid {
        /// What was wrong.
        what: String,
        /// The value.
        value: String,
        /// What is allowed.
        allowed: String,
    },
}
