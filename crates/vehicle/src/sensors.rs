//! The sensors a race car carries, as measurement rows on the half-car model.
//!
//! A sensor reads `y = c·x + d·u_applied + v`: `c` on the model's states (8, or 10 with
//! actuator lag), `d` on the force being applied (accelerometers feel it at once; with ideal
//! actuators a load cell reads it directly), `v` white with the car file's noise level
//! ([`crate::car::SensorNoise`]). Geometry: pitch nose-up raises the front.
//!
//! | sensor | reads |
//! |---|---|
//! | `laser_front`, `laser_rear` | ride height of the floor at the axle above the mean track plane, `x3 + l_f·x7`, `x3 − l_r·x7` (the paper's aero model uses that plane; track texture is in the noise level) |
//! | `gyro` | pitch rate `x8` |
//! | `accel_front`, `accel_rear` | chassis vertical acceleration at the axle, `ẋ4 + l_f·ẋ8`, `ẋ4 − l_r·ẋ8` |
//! | `stroke_front`, `stroke_rear` | actuator stroke (suspension travel), unsprung minus chassis at the axle |
//! | `force_front`, `force_rear` | actuator force (the lagged force state with actuator dynamics, else the applied command) |

use crate::VehicleError;
use crate::car::HalfCarParams;
use crate::halfcar::suspension_travel_rows;
use rideheight_control::{Mat, StateSpace};
use serde::Serialize;

/// One sensor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sensor {
    /// Ride-height laser at the front axle.
    LaserFront,
    /// Ride-height laser at the rear axle.
    LaserRear,
    /// Pitch-rate gyro.
    Gyro,
    /// Chassis vertical accelerometer at the front axle.
    AccelFront,
    /// Chassis vertical accelerometer at the rear axle.
    AccelRear,
    /// Front actuator stroke.
    StrokeFront,
    /// Rear actuator stroke.
    StrokeRear,
    /// Front actuator load cell.
    ForceFront,
    /// Rear actuator load cell.
    ForceRear,
}

/// Every sensor, in the order sets are reported.
pub const ALL: [Sensor; 9] = [
    Sensor::LaserFront,
    Sensor::LaserRear,
    Sensor::Gyro,
    Sensor::AccelFront,
    Sensor::AccelRear,
    Sensor::StrokeFront,
    Sensor::StrokeRear,
    Sensor::ForceFront,
    Sensor::ForceRear,
];

const GROUPS: &[(&str, &[Sensor])] = &[
    ("lasers", &[Sensor::LaserFront, Sensor::LaserRear]),
    ("accels", &[Sensor::AccelFront, Sensor::AccelRear]),
    ("strokes", &[Sensor::StrokeFront, Sensor::StrokeRear]),
    ("forces", &[Sensor::ForceFront, Sensor::ForceRear]),
    ("all", &ALL),
];

impl Sensor {
    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::LaserFront => "laser_front",
            Self::LaserRear => "laser_rear",
            Self::Gyro => "gyro",
            Self::AccelFront => "accel_front",
            Self::AccelRear => "accel_rear",
            Self::StrokeFront => "stroke_front",
            Self::StrokeRear => "stroke_rear",
            Self::ForceFront => "force_front",
            Self::ForceRear => "force_rear",
        }
    }

    /// SI unit of the reading.
    pub fn unit(self) -> &'static str {
        match self {
            Self::LaserFront | Self::LaserRear | Self::StrokeFront | Self::StrokeRear => "m",
            Self::Gyro => "rad/s",
            Self::AccelFront | Self::AccelRear => "m/s^2",
            Self::ForceFront | Self::ForceRear => "N",
        }
    }

    /// What the sensor measures, in words (for exported controllers and reports).
    pub fn description(self) -> &'static str {
        match self {
            Self::LaserFront => "ride height at the front axle (laser), up positive",
            Self::LaserRear => "ride height at the rear axle (laser), up positive",
            Self::Gyro => "chassis pitch rate (gyro), nose up positive",
            Self::AccelFront => "chassis vertical acceleration at the front axle, up positive",
            Self::AccelRear => "chassis vertical acceleration at the rear axle, up positive",
            Self::StrokeFront => "front actuator stroke (wheel minus chassis displacement)",
            Self::StrokeRear => "rear actuator stroke (wheel minus chassis displacement)",
            Self::ForceFront => "front actuator force (load cell)",
            Self::ForceRear => "rear actuator force (load cell)",
        }
    }

    /// Noise standard deviation per sample from the car's sensor noise levels.
    pub fn sigma(self, p: &HalfCarParams) -> f64 {
        let n = &p.sensor_noise;
        match self {
            Self::LaserFront | Self::LaserRear => n.laser,
            Self::Gyro => n.gyro,
            Self::AccelFront | Self::AccelRear => n.accel,
            Self::StrokeFront | Self::StrokeRear => n.stroke,
            Self::ForceFront | Self::ForceRear => n.force,
        }
    }
}

/// Parses a comma-separated sensor set: names (`laser_front`, `gyro`, …) and groups
/// (`lasers`, `accels`, `strokes`, `forces`, `all`). Duplicates are merged; the result is
/// in the order of [`ALL`].
pub fn parse_set(text: &str) -> Result<Vec<Sensor>, VehicleError> {
    let mut chosen = Vec::new();
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if let Some((_, g)) = GROUPS.iter().find(|(n, _)| *n == item) {
            chosen.extend_from_slice(g);
        } else if let Some(s) = ALL.iter().find(|s| s.name() == item) {
            chosen.push(*s);
        } else {
            let mut names: Vec<&str> = GROUPS.iter().map(|g| g.0).collect();
            names.extend(ALL.iter().map(|s| s.name()));
            return Err(VehicleError::BadValue {
                key: "sensors".into(),
                value: format!("{item:?}"),
                allowed: format!("a comma-separated list of {}", names.join(", ")),
            });
        }
    }
    if chosen.is_empty() {
        return Err(VehicleError::BadValue {
            key: "sensors".into(),
            value: format!("{text:?}"),
            allowed: "at least one sensor, e.g. lasers,gyro".into(),
        });
    }
    Ok(ALL.iter().copied().filter(|s| chosen.contains(s)).collect())
}

/// Measurement rows of a sensor set on the model `sys` of the car `p` (`model(p)`).
#[derive(Clone, Debug)]
pub struct SensorRows {
    /// The sensors, in row order.
    pub sensors: Vec<Sensor>,
    /// Rows on the states (p×n).
    pub c: Mat,
    /// Rows on the applied force (p×m).
    pub d: Mat,
    /// Noise standard deviations per sample (p).
    pub sigma: Vec<f64>,
}

/// The rows of `set` (module docs) on the states of `sys`: a half-car model of
/// [`crate::halfcar`] or one built on it (the paper's `x1 … x8` by name, then any further
/// states, e.g. the actuator lag's or the aero lag's). A load cell reads the actual force
/// where the actuator has a lag (the input then enters one state only, its lag state:
/// found from `B`, whatever it is named), else the applied command.
pub fn rows(p: &HalfCarParams, sys: &StateSpace, set: &[Sensor]) -> SensorRows {
    let (n, m) = (sys.n(), sys.m());
    let at = |name: &str| {
        sys.state_index(name)
            .unwrap_or_else(|e| panic!("sensor rows need the half-car's states: {e}"))
    };
    let (x3, x4, x7, x8) = (at("x3"), at("x4"), at("x7"), at("x8"));
    // The paper's states x1 … x8 in order, for the stroke rows (over those 8 states).
    let paper: Vec<usize> = (1..=8).map(|k| at(&format!("x{k}"))).collect();
    let lag_state = |i: usize| -> Option<usize> {
        let hit: Vec<usize> = (0..n).filter(|&j| sys.b[(j, i)] != 0.0).collect();
        (hit.len() == 1).then(|| hit[0])
    };
    let mut c = Mat::zeros(set.len(), n);
    let mut d = Mat::zeros(set.len(), m);
    let (sf, sr) = suspension_travel_rows(p);
    for (r, s) in set.iter().enumerate() {
        match s {
            Sensor::LaserFront => {
                c[(r, x3)] = 1.0;
                c[(r, x7)] = p.l_f;
            }
            Sensor::LaserRear => {
                c[(r, x3)] = 1.0;
                c[(r, x7)] = -p.l_r;
            }
            Sensor::Gyro => c[(r, x8)] = 1.0,
            Sensor::AccelFront | Sensor::AccelRear => {
                let arm = if *s == Sensor::AccelFront { p.l_f } else { -p.l_r };
                for j in 0..n {
                    c[(r, j)] = sys.a[(x4, j)] + arm * sys.a[(x8, j)];
                }
                for j in 0..m {
                    d[(r, j)] = sys.b[(x4, j)] + arm * sys.b[(x8, j)];
                }
            }
            Sensor::StrokeFront | Sensor::StrokeRear => {
                let row = if *s == Sensor::StrokeFront { &sf } else { &sr };
                for (j, &k) in paper.iter().enumerate() {
                    c[(r, k)] = row[(0, j)];
                }
            }
            Sensor::ForceFront | Sensor::ForceRear => {
                let i = if *s == Sensor::ForceFront { 0 } else { 1 };
                match lag_state(i) {
                    Some(k) => c[(r, k)] = 1.0,
                    None => d[(r, i)] = 1.0,
                }
            }
        }
    }
    SensorRows {
        sensors: set.to_vec(),
        c,
        d,
        sigma: set.iter().map(|s| s.sigma(p)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model;

    #[test]
    fn sets_parse_and_bad_names_are_named() {
        let s = parse_set("gyro, lasers").unwrap();
        assert_eq!(s, vec![Sensor::LaserFront, Sensor::LaserRear, Sensor::Gyro]);
        assert_eq!(parse_set("all").unwrap().len(), 9);
        let e = parse_set("lasers,sonar").unwrap_err().to_string();
        assert!(e.contains("\"sonar\"") && e.contains("laser_front"), "{e}");
        assert!(parse_set(" , ").is_err());
    }

    #[test]
    fn an_accelerometer_reads_the_model_acceleration() {
        let p = HalfCarParams::march_83c();
        let sys = model(&p);
        let r = rows(&p, &sys, &[Sensor::AccelFront]);
        let x = Mat::from_fn(8, 1, |i, _| 0.01 * (i as f64 + 1.0));
        let u = Mat::from_column_slice(2, 1, &[300.0, -200.0]);
        let xdot = &sys.a * &x + &sys.b * &u;
        let want = xdot[(3, 0)] + p.l_f * xdot[(7, 0)];
        let got = (&r.c * &x + &r.d * &u)[(0, 0)];
        assert!((got - want).abs() < 1e-12 * want.abs());
        assert_eq!(r.sigma, vec![p.sensor_noise.accel]);
    }
}
