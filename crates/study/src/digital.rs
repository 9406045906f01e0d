//! A sampled LQG design for the car's chassis, ready for export to the embedded controller.
//!
//! The estimator runs on the chassis states `[x3, x4, x7, x8]` (the tyre modes do not reach
//! the chassis through ideal force actuators, so they need no estimate): sensors are
//! ride-height lasers at the front and rear axle (`x3 + l_f·x7`, `x3 − l_r·x7`) and a pitch-rate
//! gyro (`x8`), each with a noise standard deviation per sample. The cost is the paper's
//! (`Q = ρ·CᵀC` on CPDP and pitch, `R = I`), sampled exactly; process noise is a small
//! intensity on the velocity states (a tuning knob, documented in [`ChassisLqgOptions`]).

use crate::StudyError;
use rideheight_control::Mat;
use rideheight_control::digital::{SampledLqg, sampled_lqg};
use rideheight_vehicle::{HalfCarParams, model};

/// Options of [`chassis_lqg`]; `Default` gives the documented values.
#[derive(Clone, Debug)]
pub struct ChassisLqgOptions {
    /// QR ratio ρ (default 1e6).
    pub rho: f64,
    /// Sample period (s; default 1 ms).
    pub h: f64,
    /// Laser noise standard deviation (m; default 0.1 mm).
    pub laser_sigma: f64,
    /// Gyro noise standard deviation (rad/s; default 1 mrad/s).
    pub gyro_sigma: f64,
    /// Process-noise intensity on the heave and pitch velocities (default 1e-4).
    pub process: f64,
}

impl Default for ChassisLqgOptions {
    fn default() -> Self {
        Self {
            rho: 1e6,
            h: 1e-3,
            laser_sigma: 1e-4,
            gyro_sigma: 1e-3,
            process: 1e-4,
        }
    }
}

/// The chassis LQG design and its measurement matrix.
pub fn chassis_lqg(p: &HalfCarParams, o: &ChassisLqgOptions) -> Result<SampledLqg, StudyError> {
    let s = model(&HalfCarParams {
        actuator_bandwidth: None,
        ..p.clone()
    });
    let idx = [2usize, 3, 6, 7];
    let a = Mat::from_fn(4, 4, |i, j| s.a[(idx[i], idx[j])]);
    let b = Mat::from_fn(4, 2, |i, j| s.b[(idx[i], j)]);
    let cy = Mat::from_fn(2, 4, |i, j| s.c[(i, idx[j])]);
    let q = cy.transpose() * &cy * o.rho;
    let c = Mat::from_row_slice(3, 4, &[1.0, 0.0, p.l_f, 0.0, 1.0, 0.0, -p.l_r, 0.0, 0.0, 0.0, 0.0, 1.0]);
    let w = Mat::from_fn(4, 4, |i, j| {
        if i == j {
            if i % 2 == 1 { o.process } else { 1e-4 * o.process }
        } else {
            0.0
        }
    });
    let v = Mat::from_fn(3, 3, |i, j| {
        if i == j {
            if i < 2 {
                o.laser_sigma.powi(2)
            } else {
                o.gyro_sigma.powi(2)
            }
        } else {
            0.0
        }
    });
    Ok(sampled_lqg(&a, &b, &c, &q, &Mat::identity(2, 2), &w, &v, o.h)?)
}
