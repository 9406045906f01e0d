//! Half-car parameters: the built-in 1983 March 83C, and car files in TOML with units.

use crate::VehicleError;
use crate::units::{Dimension, UnitError, parse_quantity, to_unit_of, units_for};
use serde::Serialize;

/// Parameters of the Metz & Maddock half-car (section 2 of the paper). All SI.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HalfCarParams {
    /// A name for reports.
    pub name: String,
    /// Forward speed (m/s); the aero stiffness `k_a` is the value at this speed.
    pub speed: f64,
    /// Front tyre stiffness, both tyres of the axle (N/m).
    pub k_f: f64,
    /// Rear tyre stiffness, both tyres of the axle (N/m).
    pub k_r: f64,
    /// Magnitude of the aerodynamic "negative spring" at the centre of pressure (N/m).
    pub k_a: f64,
    /// Front unsprung mass (kg).
    pub m_f: f64,
    /// Rear unsprung mass (kg).
    pub m_r: f64,
    /// Sprung (chassis) mass (kg).
    pub m_2: f64,
    /// Chassis pitch inertia about the c.g. (kg·m²).
    pub inertia: f64,
    /// Centre of pressure to front axle (m).
    pub p_f: f64,
    /// Centre of pressure to rear axle (m).
    pub p_r: f64,
    /// Centre of gravity to front axle (m).
    pub l_f: f64,
    /// Centre of gravity to rear axle (m).
    pub l_r: f64,
    /// Road shaping-filter pole: `A_d = −road_pole·I` (rad/s).
    pub road_pole: f64,
    /// Passive suspension spring in parallel with the front actuator (N/m; 0 in the paper).
    pub k_sf: f64,
    /// Passive suspension spring in parallel with the rear actuator (N/m; 0 in the paper).
    pub k_sr: f64,
    /// Passive damper in parallel with the front actuator (N·s/m; 0 in the paper).
    pub c_sf: f64,
    /// Passive damper in parallel with the rear actuator (N·s/m; 0 in the paper).
    pub c_sr: f64,
    /// Front tyre damping, both tyres (N·s/m; 0 in the paper).
    pub c_tf: f64,
    /// Rear tyre damping, both tyres (N·s/m; 0 in the paper).
    pub c_tr: f64,
    /// Static ride height of the floor at the centre of pressure (m), if known: the floor
    /// touches the track when the c.p. comes down by this much.
    pub ride_height: Option<f64>,
    /// Actuator bandwidth (rad/s), if the actuators are not ideal: a first-order lag, the
    /// force follows the command as `Ḟ = ω_bw·(F_cmd − F)`.
    pub actuator_bandwidth: Option<f64>,
    /// Actuator force limits `[front, rear]` (N), for the non-linear simulation.
    pub force_limit: [Option<f64>; 2],
    /// Suspension stroke limits `[front, rear]` (m): beyond ±limit a bump stop engages.
    pub stroke_limit: [Option<f64>; 2],
    /// Bump-stop stiffness (N/m; default 10× the front tyre stiffness when a stroke limit is set).
    pub bump_stop_stiffness: Option<f64>,
    /// Tyre contact-patch length (m), if known: the roads built for this car are then seen
    /// through the tyre's enveloping filter ([`crate::road::RoadModel::with_enveloping`]).
    pub tyre_contact_length: Option<f64>,
    /// Sensor noise standard deviations per sample, for state estimation (None: the
    /// documented default of [`SensorNoise`]).
    pub sensor_noise: SensorNoise,
}

/// Noise standard deviations (per sample, SI) of the sensors a race car carries, used by the
/// state estimator. Defaults are typical of motorsport instrumentation and are documented per
/// field; the car file overrides them (`laser_noise`, `gyro_noise`, `accel_noise`,
/// `stroke_noise`, `force_noise`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SensorNoise {
    /// Ride-height laser, each (m; default 0.25 mm: sensor noise plus track texture).
    pub laser: f64,
    /// Pitch-rate gyro (rad/s; default 0.05 deg/s).
    pub gyro: f64,
    /// Vertical accelerometer on the chassis at each axle (m/s²; default 0.02 g).
    pub accel: f64,
    /// Actuator stroke (suspension travel) sensor, each (m; default 0.05 mm: a linear
    /// potentiometer).
    pub stroke: f64,
    /// Actuator force (load cell), each (N; default 20 N).
    pub force: f64,
}

impl Default for SensorNoise {
    fn default() -> Self {
        Self {
            laser: 0.25e-3,
            gyro: 0.05f64.to_radians(),
            accel: 0.02 * 9.80665,
            stroke: 0.05e-3,
            force: 20.0,
        }
    }
}

/// Optional keys: absent means the paper's value (zero, or unknown); values ≥ 0, and > 0 for
/// the limits, bandwidth, ride height and noise levels.
pub const OPTIONAL_KEYS: &[Key] = &[
    Key {
        key: "c_tf",
        dim: Dimension::Damping,
        paper_unit: "lbf*s/in",
        description: "front tyre damping, both tyres (default 0: the paper's undamped tyres)",
    },
    Key {
        key: "c_tr",
        dim: Dimension::Damping,
        paper_unit: "lbf*s/in",
        description: "rear tyre damping, both tyres (default 0)",
    },
    Key {
        key: "k_sf",
        dim: Dimension::Stiffness,
        paper_unit: "lbf/in",
        description: "passive spring in parallel with the front actuator (default 0: the paper's ideal actuators; 1980s cars ran about 10000 lbf/in)",
    },
    Key {
        key: "k_sr",
        dim: Dimension::Stiffness,
        paper_unit: "lbf/in",
        description: "passive spring in parallel with the rear actuator (default 0)",
    },
    Key {
        key: "c_sf",
        dim: Dimension::Damping,
        paper_unit: "lbf*s/in",
        description: "passive damper in parallel with the front actuator (default 0)",
    },
    Key {
        key: "c_sr",
        dim: Dimension::Damping,
        paper_unit: "lbf*s/in",
        description: "passive damper in parallel with the rear actuator (default 0)",
    },
    Key {
        key: "ride_height",
        dim: Dimension::Length,
        paper_unit: "in",
        description: "static ride height of the floor at the centre of pressure (default: unknown; needed for the floor-contact probability)",
    },
    Key {
        key: "force_limit_front",
        dim: Dimension::Force,
        paper_unit: "lbf",
        description: "front actuator force limit, for the non-linear simulation (default: none)",
    },
    Key {
        key: "force_limit_rear",
        dim: Dimension::Force,
        paper_unit: "lbf",
        description: "rear actuator force limit, for the non-linear simulation (default: none)",
    },
    Key {
        key: "stroke_limit_front",
        dim: Dimension::Length,
        paper_unit: "in",
        description: "front suspension stroke (rattle space) limit; a bump stop engages beyond it (default: none)",
    },
    Key {
        key: "stroke_limit_rear",
        dim: Dimension::Length,
        paper_unit: "in",
        description: "rear suspension stroke (rattle space) limit; a bump stop engages beyond it (default: none)",
    },
    Key {
        key: "bump_stop_stiffness",
        dim: Dimension::Stiffness,
        paper_unit: "lbf/in",
        description: "bump-stop stiffness beyond the stroke limit (default: 10 x k_f)",
    },
    Key {
        key: "laser_noise",
        dim: Dimension::Length,
        paper_unit: "mm",
        description: "ride-height laser noise, standard deviation per sample (default 0.25 mm)",
    },
    Key {
        key: "gyro_noise",
        dim: Dimension::AngularRate,
        paper_unit: "deg/s",
        description: "pitch-rate gyro noise, standard deviation per sample (default 0.05 deg/s)",
    },
    Key {
        key: "accel_noise",
        dim: Dimension::Acceleration,
        paper_unit: "g",
        description: "chassis accelerometer noise, standard deviation per sample (default 0.02 g)",
    },
    Key {
        key: "stroke_noise",
        dim: Dimension::Length,
        paper_unit: "mm",
        description: "actuator stroke sensor noise, standard deviation per sample (default 0.05 mm)",
    },
    Key {
        key: "force_noise",
        dim: Dimension::Force,
        paper_unit: "lbf",
        description: "actuator load-cell noise, standard deviation per sample (default 20 N)",
    },
    Key {
        key: "actuator_bandwidth",
        dim: Dimension::Rate,
        paper_unit: "Hz",
        description: "actuator (servo-valve) bandwidth: a first-order lag from commanded to actual force (default: ideal actuators)",
    },
    Key {
        key: "tyre_contact_length",
        dim: Dimension::Length,
        paper_unit: "in",
        description: "tyre contact-patch length: the tyres envelop the road over it, a low-pass at 2V/L (default: point contact, the paper's)",
    },
];

/// Sources of [`HalfCarParams::march_83c_active`], as `car show` and `car init` print them.
pub const MARCH_83C_ACTIVE_SOURCES: &str = "Values and where they come from:
  masses, inertia, geometry, k_f, k_r, k_a, 200 mph: Metz & Maddock (1986), section 2
  k_sf = k_sr = 10000 lbf/in: the paper, section 2 (\"suspension stiffness coefficients on today's
    Championship cars approach 10 000 lbf/in\"), read per axle like its k_f
  c_sf = c_sr = 8000 N*s/m: ASSUMPTION, about 0.3 of critical in heave (5.9 Hz on springs and tyres)
  c_tf = c_tr = 370 N*s/m: ASSUMPTION, 5 % of critical for the wheel on its tyre, 0.1*sqrt(k_t*m_u)
  actuator_bandwidth = 15 Hz: ASSUMPTION, a hydraulic servo-valve actuator under load (the paper,
    section 5.1, names the bandwidth limit, not a number)
  ride_height = 1.5 in at the c.p.: ASSUMPTION, of the order of the skirt clearances of the paper's fig. 5
  force_limit = 5 kN per axle: ASSUMPTION (the springs carry the static load, the actuators the rest)
  stroke_limit = 1 in per axle: ASSUMPTION (the small travel of stiffly sprung ground-effect cars)
  tyre_contact_length = 0.16 m: ESTIMATE, the chord 2*sqrt(2*R*d) of a 27 in tyre (R = 0.34 m) under
    its static deflection d = 9.5 mm";

/// One key of the car file: name, dimension, paper unit, description.
pub struct Key {
    /// The key as written in the file.
    pub key: &'static str,
    /// Its dimension.
    pub dim: Dimension,
    /// The unit the paper uses (for `car show` and `car init`).
    pub paper_unit: &'static str,
    /// What it is.
    pub description: &'static str,
}

/// Every numeric key, in file order.
pub const KEYS: &[Key] = &[
    Key {
        key: "speed",
        dim: Dimension::Speed,
        paper_unit: "mph",
        description: "forward speed; k_a is the aero stiffness at this speed",
    },
    Key {
        key: "k_f",
        dim: Dimension::Stiffness,
        paper_unit: "lbf/in",
        description: "front tyre stiffness (both tyres of the axle)",
    },
    Key {
        key: "k_r",
        dim: Dimension::Stiffness,
        paper_unit: "lbf/in",
        description: "rear tyre stiffness (both tyres of the axle)",
    },
    Key {
        key: "k_a",
        dim: Dimension::Stiffness,
        paper_unit: "lbf/in",
        description: "aerodynamic stiffness at the centre of pressure: the magnitude of a NEGATIVE spring (downforce grows as the floor nears the track)",
    },
    Key {
        key: "m_f",
        dim: Dimension::Mass,
        paper_unit: "lbm",
        description: "front unsprung mass",
    },
    Key {
        key: "m_r",
        dim: Dimension::Mass,
        paper_unit: "lbm",
        description: "rear unsprung mass",
    },
    Key {
        key: "m_2",
        dim: Dimension::Mass,
        paper_unit: "lbm",
        description: "sprung (chassis) mass",
    },
    Key {
        key: "I",
        dim: Dimension::Inertia,
        paper_unit: "lbm*in^2",
        description: "chassis pitch inertia about the centre of gravity",
    },
    Key {
        key: "p_f",
        dim: Dimension::Length,
        paper_unit: "in",
        description: "centre of pressure to front axle",
    },
    Key {
        key: "p_r",
        dim: Dimension::Length,
        paper_unit: "in",
        description: "centre of pressure to rear axle",
    },
    Key {
        key: "l_f",
        dim: Dimension::Length,
        paper_unit: "in",
        description: "centre of gravity to front axle",
    },
    Key {
        key: "l_r",
        dim: Dimension::Length,
        paper_unit: "in",
        description: "centre of gravity to rear axle",
    },
    Key {
        key: "road_pole",
        dim: Dimension::Rate,
        paper_unit: "rad/s",
        description: "road shaping filter pole: A_d = -road_pole * I (the paper's -10 I)",
    },
];

impl HalfCarParams {
    /// The paper's car: a 1983 March 83C Championship (Indy) car at 200 mph (Metz & Maddock
    /// 1986, section 2; values in the paper's imperial units, converted exactly).
    pub fn march_83c() -> Self {
        let q = |s: &str, d| parse_quantity(s, d).expect("built-in value");
        Self {
            name: "1983 March 83C Championship car at 200 mph (Metz & Maddock 1986)".into(),
            speed: q("200 mph", Dimension::Speed),
            k_f: q("3500 lbf/in", Dimension::Stiffness),
            k_r: q("3500 lbf/in", Dimension::Stiffness),
            k_a: q("300 lbf/in", Dimension::Stiffness),
            m_f: q("49.9 lbm", Dimension::Mass),
            m_r: q("49.9 lbm", Dimension::Mass),
            m_2: q("1400.7 lbm", Dimension::Mass),
            inertia: q("2.7e6 lbm*in^2", Dimension::Inertia),
            p_f: q("65 in", Dimension::Length),
            p_r: q("31 in", Dimension::Length),
            l_f: q("58 in", Dimension::Length),
            l_r: q("38 in", Dimension::Length),
            road_pole: 10.0,
            k_sf: 0.0,
            k_sr: 0.0,
            c_sf: 0.0,
            c_sr: 0.0,
            c_tf: 0.0,
            c_tr: 0.0,
            ride_height: None,
            actuator_bandwidth: None,
            force_limit: [None; 2],
            stroke_limit: [None; 2],
            bump_stop_stiffness: None,
            tyre_contact_length: None,
            sensor_noise: SensorNoise::default(),
        }
    }

    /// The built-in cars by name: `march-83c` (the paper's, [`Self::march_83c`]) and
    /// `march-83c-active` ([`Self::march_83c_active`]).
    pub const BUILTIN: &'static [&'static str] = &["march-83c", "march-83c-active"];

    /// A built-in car by name (one of [`Self::BUILTIN`]).
    pub fn builtin(name: &str) -> Result<Self, VehicleError> {
        match name {
            "march-83c" => Ok(Self::march_83c()),
            "march-83c-active" => Ok(Self::march_83c_active()),
            _ => Err(VehicleError::BadValue {
                key: "built-in car".into(),
                value: format!("{name:?}"),
                allowed: format!("one of {}", Self::BUILTIN.join(", ")),
            }),
        }
    }

    /// The March 83C with the hardware an active car would carry: the paper's masses,
    /// geometry, tyres and aero stiffness (section 2), on its passive springs, with dampers,
    /// tyre damping, 15 Hz actuators, a ride height, force and stroke limits and a tyre
    /// contact length, so that every analysis has something to show.
    ///
    /// | value | source |
    /// |---|---|
    /// | masses, inertia, geometry, `k_f`, `k_r`, `k_a`, 200 mph | the paper, section 2 |
    /// | `k_sf = k_sr = 10 000 lbf/in` (1.75e6 N/m) | the paper, section 2: "suspension stiffness coefficients on today's Championship cars approach 10 000 lbf/in"; read per axle, like its `k_f` |
    /// | `c_sf = c_sr = 8000 N·s/m` | **assumption**: about 0.3 of critical in heave (heave on springs and tyres in series: 5.9 Hz) |
    /// | `c_tf = c_tr = 370 N·s/m` | **assumption**: 5 % of critical for the wheel on its tyre, `0.1·√(k_t·m_u)` (radial racing tyres have little damping; the paper calls it future work, section 5.3) |
    /// | `actuator_bandwidth = 15 Hz` | **assumption**: a hydraulic servo-valve actuator under load (the paper, section 5.1, names the bandwidth limit, not a number) |
    /// | `ride_height = 1.5 in` (38 mm) at the c.p. | **assumption**, of the order of the skirt clearances of the paper's fig. 5 |
    /// | `force_limit = 5 kN` per axle | **assumption**: the springs carry the static load; the actuators only the dynamic part |
    /// | `stroke_limit = 1 in` (25.4 mm) per axle | **assumption**: the small travel of stiffly sprung ground-effect cars |
    /// | `tyre_contact_length = 0.16 m` | **estimate**: the chord `2·√(2·R·δ)` of a 27 in tyre (R = 0.34 m) under its static deflection δ ≈ 9.5 mm (a quarter of the car's 6.2 kN weight on half the axle's 613 kN/m) |
    pub fn march_83c_active() -> Self {
        let q = |s: &str, d| parse_quantity(s, d).expect("built-in value");
        Self {
            name: "1983 March 83C on 10000 lbf/in springs with dampers, tyre damping and 15 Hz actuators (paper's car; hardware values assumed: see `car show`)".into(),
            k_sf: q("10000 lbf/in", Dimension::Stiffness),
            k_sr: q("10000 lbf/in", Dimension::Stiffness),
            c_sf: 8000.0,
            c_sr: 8000.0,
            c_tf: 370.0,
            c_tr: 370.0,
            actuator_bandwidth: Some(2.0 * std::f64::consts::PI * 15.0),
            ride_height: Some(q("1.5 in", Dimension::Length)),
            force_limit: [Some(5000.0); 2],
            stroke_limit: [Some(q("1 in", Dimension::Length)); 2],
            tyre_contact_length: Some(0.16),
            ..Self::march_83c()
        }
    }

    /// `d = p_f − l_f`: how far the centre of pressure lies behind the c.g. (m).
    pub fn d(&self) -> f64 {
        self.p_f - self.l_f
    }

    /// Wheelbase `l_f + l_r` (m).
    pub fn wheelbase(&self) -> f64 {
        self.l_f + self.l_r
    }

    fn get(&self, key: &str) -> f64 {
        match key {
            "speed" => self.speed,
            "k_f" => self.k_f,
            "k_r" => self.k_r,
            "k_a" => self.k_a,
            "m_f" => self.m_f,
            "m_r" => self.m_r,
            "m_2" => self.m_2,
            "I" => self.inertia,
            "p_f" => self.p_f,
            "p_r" => self.p_r,
            "l_f" => self.l_f,
            "l_r" => self.l_r,
            "road_pole" => self.road_pole,
            _ => unreachable!("unknown key {key}"),
        }
    }

    fn set(&mut self, key: &str, v: f64) {
        match key {
            "speed" => self.speed = v,
            "k_f" => self.k_f = v,
            "k_r" => self.k_r = v,
            "k_a" => self.k_a = v,
            "m_f" => self.m_f = v,
            "m_r" => self.m_r = v,
            "m_2" => self.m_2 = v,
            "I" => self.inertia = v,
            "p_f" => self.p_f = v,
            "p_r" => self.p_r = v,
            "l_f" => self.l_f = v,
            "l_r" => self.l_r = v,
            "road_pole" => self.road_pole = v,
            _ => unreachable!("unknown key {key}"),
        }
    }

    /// Reads a car file. Every key of [`KEYS`] and `name` are required; a value is a number
    /// (SI) or a string with a unit. Errors name the key, the value and what is allowed.
    pub fn from_toml(text: &str) -> Result<Self, VehicleError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| VehicleError::Syntax(e.to_string().trim().replace('\n', " ")))?;
        let mut allowed: Vec<&str> = KEYS.iter().map(|k| k.key).collect();
        allowed.extend(OPTIONAL_KEYS.iter().map(|k| k.key));
        allowed.push("name");
        for k in table.keys() {
            if !allowed.contains(&k.as_str()) {
                return Err(VehicleError::UnknownKey {
                    key: k.clone(),
                    allowed: allowed.join(", "),
                });
            }
        }
        let mut p = Self::march_83c();
        p.name = match table.get("name") {
            Some(toml::Value::String(s)) => s.clone(),
            Some(other) => {
                return Err(VehicleError::BadValue {
                    key: "name".into(),
                    value: other.to_string(),
                    allowed: "a string".into(),
                });
            }
            None => {
                return Err(VehicleError::MissingKey {
                    key: "name".into(),
                    what: "a name for reports".into(),
                });
            }
        };
        for k in KEYS {
            let v = table.get(k.key).ok_or_else(|| VehicleError::MissingKey {
                key: k.key.into(),
                what: format!("{} ({}), e.g. \"{}\"", k.description, k.dim, example(k)),
            })?;
            let si = value_si(k, v)?;
            if !(si > 0.0) {
                return Err(VehicleError::BadValue {
                    key: k.key.into(),
                    value: v.to_string(),
                    allowed: format!("{} greater than zero", k.dim),
                });
            }
            p.set(k.key, si);
        }
        for k in OPTIONAL_KEYS {
            let Some(v) = table.get(k.key) else { continue };
            let si = value_si(k, v)?;
            let ride = matches!(
                k.key,
                "ride_height"
                    | "actuator_bandwidth"
                    | "force_limit_front"
                    | "force_limit_rear"
                    | "stroke_limit_front"
                    | "stroke_limit_rear"
                    | "bump_stop_stiffness"
                    | "tyre_contact_length"
                    | "laser_noise"
                    | "gyro_noise"
                    | "accel_noise"
                    | "stroke_noise"
                    | "force_noise"
            );
            if !(si >= 0.0) || (ride && si == 0.0) {
                return Err(VehicleError::BadValue {
                    key: k.key.into(),
                    value: v.to_string(),
                    allowed: if ride {
                        format!("{} greater than zero", k.dim)
                    } else {
                        format!("{} of zero or more", k.dim)
                    },
                });
            }
            match k.key {
                "k_sf" => p.k_sf = si,
                "k_sr" => p.k_sr = si,
                "c_sf" => p.c_sf = si,
                "c_sr" => p.c_sr = si,
                "c_tf" => p.c_tf = si,
                "c_tr" => p.c_tr = si,
                "actuator_bandwidth" => p.actuator_bandwidth = Some(si),
                "force_limit_front" => p.force_limit[0] = Some(si),
                "force_limit_rear" => p.force_limit[1] = Some(si),
                "stroke_limit_front" => p.stroke_limit[0] = Some(si),
                "stroke_limit_rear" => p.stroke_limit[1] = Some(si),
                "bump_stop_stiffness" => p.bump_stop_stiffness = Some(si),
                "tyre_contact_length" => p.tyre_contact_length = Some(si),
                "laser_noise" => p.sensor_noise.laser = si,
                "gyro_noise" => p.sensor_noise.gyro = si,
                "accel_noise" => p.sensor_noise.accel = si,
                "stroke_noise" => p.sensor_noise.stroke = si,
                "force_noise" => p.sensor_noise.force = si,
                _ => p.ride_height = Some(si),
            }
        }
        p.check()?;
        Ok(p)
    }

    /// The car at another forward speed `v` (m/s): the aero stiffness scales with dynamic
    /// pressure, `k_a(V) = k_a·(V/V_ref)²`, with `V_ref` the file's `speed`; everything else
    /// is unchanged.
    pub fn at_speed(&self, v: f64) -> Result<Self, VehicleError> {
        if !(v > 0.0 && v.is_finite()) {
            return Err(VehicleError::BadValue {
                key: "speed".into(),
                value: format!("{v} m/s"),
                allowed: "a speed greater than zero".into(),
            });
        }
        let mut p = self.clone();
        p.k_a = self.k_a * (v / self.speed).powi(2);
        p.speed = v;
        Ok(p)
    }

    /// Whether the car has passive elements in parallel with the actuators.
    pub fn has_passive_suspension(&self) -> bool {
        self.k_sf > 0.0 || self.k_sr > 0.0 || self.c_sf > 0.0 || self.c_sr > 0.0
    }

    /// Checks the geometry: `p_f + p_r` and `l_f + l_r` are both the wheelbase.
    pub fn check(&self) -> Result<(), VehicleError> {
        let wb1 = self.p_f + self.p_r;
        let wb2 = self.l_f + self.l_r;
        if (wb1 - wb2).abs() > 1e-6 * wb2.max(wb1) {
            return Err(VehicleError::Inconsistent {
                detail: format!(
                    "p_f + p_r = {:.4} m but l_f + l_r = {:.4} m; both must equal the wheelbase (the c.p. and the c.g. lie between the same two axles)",
                    wb1, wb2
                ),
            });
        }
        Ok(())
    }

    /// An editable, commented TOML file holding these parameters in the paper's units.
    pub fn to_toml_commented(&self) -> String {
        let mut s = String::new();
        s.push_str("# rideheight car file: the Metz & Maddock half-car (Automatica 22(5), 1986).\n");
        s.push_str("# A value is a number in SI units or a string with a unit, e.g. \"3500 lbf/in\",\n");
        s.push_str("# \"612.9 N/mm\", \"49.9 lbm\", \"22.6 kg\", \"2.7e6 lbm*in^2\", \"790 kg*m^2\", \"58 in\".\n");
        let last = KEYS.last().map_or("", |k| k.key);
        s.push_str(&format!(
            "# The keys down to `{last}` are required; those under \"Optional keys\" may be\n"
        ));
        s.push_str("# left out (each says its default); unknown keys are errors.\n\n");
        if let Some(notes) = self.sources() {
            for line in notes.lines() {
                s.push_str(&format!("# {line}\n"));
            }
            s.push('\n');
        }
        s.push_str(&format!("name = {:?}\n\n", self.name));
        for k in KEYS {
            let units = units_for(k.dim).join(", ");
            s.push_str(&format!("# {} [{}]\n", k.description, units));
            let v = to_unit_of(self.get(k.key), k.paper_unit, k.dim).expect("paper unit known");
            s.push_str(&format!("{} = \"{} {}\"\n\n", k.key, trim_float(v), k.paper_unit));
        }
        s.push_str("# Optional keys: each may be left out (its default is given; absent, the paper's model).\n");
        for k in OPTIONAL_KEYS {
            let units = units_for(k.dim).join(", ");
            s.push_str(&format!("# {} [{}]\n", k.description, units));
            match self.optional(k.key) {
                Some(v) => s.push_str(&format!(
                    "{} = \"{} {}\"\n\n",
                    k.key,
                    trim_float(to_unit_of(v, k.paper_unit, k.dim).expect("known")),
                    k.paper_unit
                )),
                None => s.push_str(&format!("# {} = \"...\"\n\n", k.key)),
            }
        }
        s
    }

    /// Where the values of a built-in car come from (`None` for other cars).
    pub fn sources(&self) -> Option<&'static str> {
        if *self == Self::march_83c() {
            Some("Values: Metz & Maddock (1986), section 2 (imperial units, converted exactly).")
        } else if *self == Self::march_83c_active() {
            Some(MARCH_83C_ACTIVE_SOURCES)
        } else {
            None
        }
    }

    fn optional(&self, key: &str) -> Option<f64> {
        let v = match key {
            "k_sf" => self.k_sf,
            "k_sr" => self.k_sr,
            "c_sf" => self.c_sf,
            "c_sr" => self.c_sr,
            "c_tf" => self.c_tf,
            "c_tr" => self.c_tr,
            "actuator_bandwidth" => return self.actuator_bandwidth,
            "force_limit_front" => return self.force_limit[0],
            "force_limit_rear" => return self.force_limit[1],
            "stroke_limit_front" => return self.stroke_limit[0],
            "stroke_limit_rear" => return self.stroke_limit[1],
            "bump_stop_stiffness" => return self.bump_stop_stiffness,
            "tyre_contact_length" => return self.tyre_contact_length,
            // Sensor noise levels always have a value; shown when not the default.
            "laser_noise" | "gyro_noise" | "accel_noise" | "stroke_noise" | "force_noise" => {
                let (n, d) = (&self.sensor_noise, SensorNoise::default());
                let (v, dv) = match key {
                    "laser_noise" => (n.laser, d.laser),
                    "gyro_noise" => (n.gyro, d.gyro),
                    "accel_noise" => (n.accel, d.accel),
                    "stroke_noise" => (n.stroke, d.stroke),
                    _ => (n.force, d.force),
                };
                return (v != dv).then_some(v);
            }
            _ => return self.ride_height,
        };
        (v > 0.0).then_some(v)
    }

    /// The parameters as rows of a table: every key of the paper's model, then `d`, then the
    /// optional keys this car sets (what [`HalfCarParams::show`] prints, one row each).
    pub fn values(&self) -> Vec<CarValue> {
        let row = |k: &Key, si: f64| CarValue {
            key: k.key,
            given: to_unit_of(si, k.paper_unit, k.dim).expect("paper unit known"),
            given_unit: k.paper_unit,
            si,
            si_unit: k.dim.si(),
            description: k.description,
        };
        let mut v: Vec<CarValue> = KEYS.iter().map(|k| row(k, self.get(k.key))).collect();
        v.push(CarValue {
            key: "d",
            given: self.d() / 0.0254,
            given_unit: "in",
            si: self.d(),
            si_unit: "m",
            description: "c.p. behind the c.g.",
        });
        v.extend(
            OPTIONAL_KEYS
                .iter()
                .filter_map(|k| self.optional(k.key).map(|si| row(k, si))),
        );
        v
    }

    /// A table of the parameters with units, for `car show`.
    pub fn show(&self) -> String {
        let mut s = format!("{}\n", self.name);
        if let Some(notes) = self.sources() {
            s.push_str(notes);
            s.push('\n');
        }
        for v in self.values() {
            s.push_str(&format!(
                "  {:10} = {:>14} {:9} = {:>14} {:7}  {}\n",
                v.key,
                trim_float(v.given),
                v.given_unit,
                format!("{:.6}", v.si),
                v.si_unit,
                v.description
            ));
        }
        s
    }
}

/// One parameter of a car as [`HalfCarParams::values`] lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct CarValue {
    /// The key as written in the car file (`d`: the derived c.p. offset).
    pub key: &'static str,
    /// The value in the paper's unit.
    pub given: f64,
    /// The paper's unit.
    pub given_unit: &'static str,
    /// The value in SI.
    pub si: f64,
    /// The SI unit.
    pub si_unit: &'static str,
    /// What it is.
    pub description: &'static str,
}

fn example(k: &Key) -> String {
    let v = to_unit_of(HalfCarParams::march_83c().get(k.key), k.paper_unit, k.dim).expect("known");
    format!("{} {}", trim_float(v), k.paper_unit)
}

/// The SI value of one key's TOML value: a number (SI) or a string with a unit.
pub(crate) fn value_si(k: &Key, v: &toml::Value) -> Result<f64, VehicleError> {
    match v {
        toml::Value::Integer(i) => Ok(*i as f64),
        toml::Value::Float(f) if f.is_finite() => Ok(*f),
        toml::Value::Float(f) => Err(VehicleError::BadValue {
            key: k.key.into(),
            value: f.to_string(),
            allowed: "a finite number".into(),
        }),
        toml::Value::String(s) => parse_quantity(s, k.dim).map_err(|e| unit_error(k, s, e)),
        other => Err(VehicleError::BadValue {
            key: k.key.into(),
            value: other.to_string(),
            allowed: format!(
                "a number in {} or a string with a unit ({})",
                k.dim.si(),
                units_for(k.dim).join(", ")
            ),
        }),
    }
}

fn unit_error(k: &Key, s: &str, e: UnitError) -> VehicleError {
    let allowed = format!("{} in one of: {}", k.dim, units_for(k.dim).join(", "));
    match e {
        UnitError::NoNumber => VehicleError::BadValue {
            key: k.key.into(),
            value: format!("{s:?}"),
            allowed: format!("a number followed by a unit, {allowed}"),
        },
        UnitError::NotFinite => VehicleError::BadValue {
            key: k.key.into(),
            value: format!("{s:?}"),
            allowed: "a finite number".into(),
        },
        UnitError::UnknownUnit(u) => VehicleError::BadValue {
            key: k.key.into(),
            value: format!("{s:?}"),
            allowed: format!("unit {u:?} is unknown; use {allowed}"),
        },
        UnitError::WrongDimension { unit, found } => VehicleError::BadValue {
            key: k.key.into(),
            value: format!("{s:?}"),
            allowed: format!("{unit:?} is {found}, but {} needs {allowed}", k.key),
        },
    }
}

/// Shortest decimal form that round-trips at 10 significant digits.
pub fn trim_float(v: f64) -> String {
    let s = format!("{:.10e}", v);
    let parsed: f64 = s.parse().unwrap_or(v);
    let mut out = format!("{}", parsed);
    if out.len() > 14 {
        out = format!("{:.6e}", parsed);
    }
    out
}
