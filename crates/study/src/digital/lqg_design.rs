//! The sampled LQG design for a sensor set, and the modes of its loop.

use crate::StudyError;
use rideheight_control::delay::DigitalRegulator;
use rideheight_control::digital::{DelayAwareLqg, SampledLqg, delay_aware_lqg};
use rideheight_control::kalman::{Detectability, Kalman, detectability};
use rideheight_control::{Mat, Signal, Weights};
use rideheight_equations::Mode;
use rideheight_vehicle::sensors::{Sensor, SensorRows, rows};
use rideheight_vehicle::{HalfCarParams, model};
use serde::Serialize;

use super::model::*;

/// Options of the LQG design and analysis.
#[derive(Clone, Debug)]
pub struct LqgOptions {
    /// Cost weights on CPDP and pitch, and on the forces.
    pub weights: Weights,
    /// Sample period (s).
    pub h: f64,
    /// Computation delay (s).
    pub tau: f64,
    /// The sensor set.
    pub sensors: Vec<Sensor>,
    /// Disturbances of the truth and the estimator.
    pub dist: Disturbances,
}

impl LqgOptions {
    /// The defaults of `rideheight lqg` for a car and a sensor set: the paper's weights at
    /// ρ = 1e6, h = 1 ms, τ = 0.5 ms, [`Disturbances::default_for`].
    pub fn new(p: &HalfCarParams, sensors: Vec<Sensor>) -> Self {
        Self {
            weights: Weights::rho(1e6, 2, 2),
            h: 1e-3,
            tau: 0.5e-3,
            sensors,
            dist: Disturbances::default_for(p),
        }
    }
}

/// A sampled LQG design for the car.
#[derive(Clone, Debug)]
pub struct LqgDesign {
    /// The models.
    pub plant: DigitalPlant,
    /// The sensor rows on the design model's states.
    pub sensors: SensorRows,
    /// The sensor rows on the truth's states.
    pub full_sensors: SensorRows,
    /// The controller (on `z = [x; u_{k−1}]`).
    pub design: SampledLqg,
    /// The regulator half.
    pub regulator: DigitalRegulator,
    /// The filter half.
    pub kalman: Kalman,
    /// What the sensors cannot see (all asymptotically stable, or the design fails).
    pub detectability: Detectability,
    /// Options used.
    pub h: f64,
    /// Computation delay used.
    pub tau: f64,
}

pub(super) fn names(states: &[Signal], m: &Mode) -> Vec<String> {
    m.states
        .iter()
        .map(|(i, _)| {
            states
                .get(*i)
                .map(|s| format!("{} ({})", s.name, s.description))
                .unwrap_or_else(|| format!("state {i}"))
        })
        .collect()
}

/// A continuous-time mode in words: eigenvalue, frequency, damping and the states it lives in.
pub(super) fn describe_continuous(m: &Mode, states: &[Signal]) -> String {
    if m.im == 0.0 {
        return format!(
            "the real mode λ = {:.3e} rad/s{} in {}",
            m.re,
            if m.re.abs() < 1e-6 {
                " (a free offset: a pole at the origin)"
            } else {
                ""
            },
            names(states, m).join(", ")
        );
    }
    format!(
        "the mode λ = {:.4} {} {:.4}i rad/s ({:.3} Hz, damping ratio {:.3}) in {}",
        m.re,
        if m.im < 0.0 { "−" } else { "+" },
        m.im.abs(),
        m.frequency_hz,
        m.damping_ratio,
        names(states, m).join(", ")
    )
}

/// A mode of the sampled loop, with its continuous-time equivalent `s = ln(z)/h`.
#[derive(Clone, Debug, Serialize)]
pub struct SampledMode {
    /// The discrete eigenvalue `z` as `[re, im]`.
    pub z: [f64; 2],
    /// `|z|` (1: on the unit circle).
    pub magnitude: f64,
    /// `s = ln(z)/h` as `[re, im]` (rad/s).
    pub s: [f64; 2],
    /// `|s|/(2π)` (Hz).
    pub frequency_hz: f64,
    /// `−Re s/|s|`.
    pub damping_ratio: f64,
    /// The states it lives in.
    pub states: Vec<String>,
}

impl SampledMode {
    pub(super) fn new(m: &Mode, h: f64, states: &[Signal]) -> Self {
        let mag = m.re.hypot(m.im);
        // z = 0 to rounding: a state that is gone after one sample (the held forces).
        let (sre, sim) = if mag > 1e-12 {
            (mag.ln() / h, m.im.atan2(m.re) / h)
        } else {
            (f64::NEG_INFINITY, 0.0)
        };
        let w = sre.hypot(sim);
        Self {
            z: [m.re, m.im],
            magnitude: mag,
            s: [sre, sim],
            frequency_hz: if w.is_finite() {
                w / (2.0 * std::f64::consts::PI)
            } else {
                f64::INFINITY
            },
            damping_ratio: if w > 0.0 && w.is_finite() { -sre / w } else { 1.0 },
            states: names(states, m),
        }
    }
}

impl std::fmt::Display for SampledMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if !self.s[0].is_finite() {
            return write!(f, "z = 0 (gone after one sample) in {}", self.states.join(", "));
        }
        write!(
            f,
            "|z| = {:.6} at {:.2} Hz (s = {:.3} {} {:.2}i rad/s) in {}",
            self.magnitude,
            self.frequency_hz,
            self.s[0],
            if self.s[1] < 0.0 { "−" } else { "+" },
            self.s[1].abs(),
            self.states.join(", ")
        )
    }
}

pub(super) fn pad_rows(r: &SensorRows, nf: usize) -> SensorRows {
    let mut c = Mat::zeros(r.c.nrows(), nf);
    c.view_mut((0, 0), (r.c.nrows(), r.c.ncols())).copy_from(&r.c);
    SensorRows { c, ..r.clone() }
}

/// Designs the sampled LQG controller with delay for the car `p` (module docs): the sensor
/// set is checked first, and a set that cannot see an unstable or undamped mode is refused
/// with the mode and its states named.
pub fn lqg_design(p: &HalfCarParams, o: &LqgOptions) -> Result<LqgDesign, StudyError> {
    let sys = model(p);
    let car_rows = rows(p, &sys, &o.sensors);
    let plant = digital_plant(p, &car_rows.c, &o.dist);
    let nf = plant.full_a.nrows();
    let full_sensors = pad_rows(&car_rows, nf);
    let c = Mat::from_fn(car_rows.c.nrows(), plant.keep.len(), |i, j| {
        full_sensors.c[(i, plant.keep[j])]
    });
    let sensors = SensorRows { c, ..car_rows.clone() };
    let margin = -1e-9 * (1.0 + plant.a.norm());
    let det = detectability(&plant.a, &sensors.c, margin)?;
    let set = o.sensors.iter().map(|s| s.name()).collect::<Vec<_>>().join(", ");
    if !det.detectable {
        let bad: Vec<String> = det
            .unobservable
            .iter()
            .filter(|m| m.re >= margin)
            .map(|m| describe_continuous(m, &plant.states))
            .collect();
        return Err(StudyError::Sensors {
            sensors: set,
            detail: format!(
                "they cannot see {}, which is not asymptotically stable, so no estimator can track it — add a sensor that sees those states (e.g. lasers for ride height and pitch)",
                bad.join("; ")
            ),
        });
    }
    let (q, r) = weights_matrices(&plant, &o.weights);
    let v = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_iterator(
        sensors.sigma.len(),
        sensors.sigma.iter().map(|s| s * s),
    ));
    let DelayAwareLqg {
        design,
        regulator,
        kalman,
    } = delay_aware_lqg(
        &plant.a,
        &plant.b,
        &sensors.c,
        &sensors.d,
        (&q, &r),
        &plant.gwg,
        &v,
        o.h,
        o.tau,
    )?;
    Ok(LqgDesign {
        plant,
        sensors,
        full_sensors,
        design,
        regulator,
        kalman,
        detectability: det,
        h: o.h,
        tau: o.tau,
    })
}
