//! Digital control of the car: the delay study (naive against delay-aware designs over the
//! sample period `h` and the computation delay `τ`), and the sampled LQG controller with a
//! sensor set — observability, margins, robustness to the aero stiffness, the loss against
//! full-state feedback, and a seeded simulation against the continuous plant.
//!
//! # The models
//!
//! The *truth* is the car's model ([`rideheight_vehicle::model`]: 8 states, 10 with actuator
//! lag) driven by the road ([`RoadModel`], its filter states appended) and by white force
//! disturbances at both axles (intensity `force_intensity` in N²·s, entering like the actuator
//! forces: aero buffeting and everything else the model leaves out — a tuning knob of the
//! estimator, documented in [`Disturbances`]). The *design model* keeps only the states the
//! cost and the sensors need: starting from the states the cost outputs (CPDP, pitch) and the
//! sensor rows touch, it adds every state those states' equations depend on, until nothing
//! changes. With ideal actuators and no passive suspension the chassis equations do not depend
//! on the wheels, so lasers, gyro and accelerometers need the chassis only (4 states, 6 with
//! actuator lag) and the reduction is exact; a stroke sensor brings in the wheels and the road.
//!
//! The stages, one file each: [`model`] (the truth and design models), [`delay_study`],
//! [`lqg_design`] and [`lqg_analysis`]; their items are re-exported here.

pub mod delay_study;
pub mod lqg_analysis;
pub mod lqg_design;
pub mod model;

pub use delay_study::*;
pub use lqg_analysis::*;
pub use lqg_design::*;
pub use model::*;
