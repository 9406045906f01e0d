//! Full-car files: TOML with units, as the half-car's ([`crate::car`]).
//!
//! Per-axle keys (`m_u_front`, `k_t_rear`, …) give both corners of an axle; a per-corner key
//! (`k_t_fl`, `c_s_rr`, …) overrides one corner. Values are numbers in SI or strings with a
//! unit (`"3500 lbf/in"`, `"68 in"`, `"160 kg*m^2"`). Unknown keys are errors; so are missing
//! required keys, a unit of the wrong dimension, and the values [`FullCarParams::check`]
//! refuses (a zero track among them).

use crate::VehicleError;
use crate::car::{Key, trim_float, value_si};
use crate::fullcar::{CORNERS, FullCarParams, MARCH_83C_FULL_SOURCES};
use crate::units::{Dimension, to_unit_of, units_for};

const fn key(key: &'static str, dim: Dimension, paper_unit: &'static str, description: &'static str) -> Key {
    Key {
        key,
        dim,
        paper_unit,
        description,
    }
}

/// The required keys of a full-car file.
pub const FULL_KEYS: &[Key] = &[
    key(
        "speed",
        Dimension::Speed,
        "mph",
        "forward speed; k_a is the aero stiffness at this speed",
    ),
    key("m_s", Dimension::Mass, "lbm", "sprung (chassis) mass"),
    key(
        "i_pitch",
        Dimension::Inertia,
        "lbm*in^2",
        "chassis pitch inertia about the c.g.",
    ),
    key(
        "i_roll",
        Dimension::Inertia,
        "kg*m^2",
        "chassis roll inertia about the c.g.",
    ),
    key("l_f", Dimension::Length, "in", "centre of gravity to front axle"),
    key("l_r", Dimension::Length, "in", "centre of gravity to rear axle"),
    key("p_f", Dimension::Length, "in", "centre of pressure to front axle"),
    key("p_r", Dimension::Length, "in", "centre of pressure to rear axle"),
    key(
        "track_front",
        Dimension::Length,
        "in",
        "front track width (wheel centre to wheel centre)",
    ),
    key("track_rear", Dimension::Length, "in", "rear track width"),
    key("h_cg", Dimension::Length, "m", "height of the c.g. above the ground"),
    key(
        "m_u_front",
        Dimension::Mass,
        "lbm",
        "unsprung mass of each front corner",
    ),
    key("m_u_rear", Dimension::Mass, "lbm", "unsprung mass of each rear corner"),
    key(
        "k_t_front",
        Dimension::Stiffness,
        "lbf/in",
        "tyre stiffness of each front corner",
    ),
    key(
        "k_t_rear",
        Dimension::Stiffness,
        "lbf/in",
        "tyre stiffness of each rear corner",
    ),
    key(
        "k_a",
        Dimension::Stiffness,
        "lbf/in",
        "aerodynamic stiffness at the centre of pressure: the magnitude of a NEGATIVE spring (or give k_a_front and k_a_rear instead)",
    ),
];

/// The optional keys (absent: 0, or the default named).
pub const FULL_OPTIONAL_KEYS: &[Key] = &[
    key(
        "k_a_front",
        Dimension::Stiffness,
        "lbf/in",
        "aerodynamic stiffness at the front axle (a NEGATIVE spring's magnitude), with k_a_rear instead of k_a at the c.p.",
    ),
    key(
        "k_a_rear",
        Dimension::Stiffness,
        "lbf/in",
        "aerodynamic stiffness at the rear axle, with k_a_front instead of k_a",
    ),
    key(
        "c_t_front",
        Dimension::Damping,
        "N*s/m",
        "tyre damping of each front corner (default 0)",
    ),
    key(
        "c_t_rear",
        Dimension::Damping,
        "N*s/m",
        "tyre damping of each rear corner (default 0)",
    ),
    key(
        "k_s_front",
        Dimension::Stiffness,
        "lbf/in",
        "passive spring in parallel with each front actuator (default 0)",
    ),
    key(
        "k_s_rear",
        Dimension::Stiffness,
        "lbf/in",
        "passive spring in parallel with each rear actuator (default 0)",
    ),
    key(
        "c_s_front",
        Dimension::Damping,
        "N*s/m",
        "passive damper in parallel with each front actuator (default 0)",
    ),
    key(
        "c_s_rear",
        Dimension::Damping,
        "N*s/m",
        "passive damper in parallel with each rear actuator (default 0)",
    ),
    key(
        "k_arb_front",
        Dimension::Stiffness,
        "lbf/in",
        "front anti-roll bar: force at each wheel per metre of left-right stroke difference; roll stiffness k_arb*t^2 (default 0)",
    ),
    key(
        "k_arb_rear",
        Dimension::Stiffness,
        "lbf/in",
        "rear anti-roll bar (default 0)",
    ),
    key(
        "k_heave_front",
        Dimension::Stiffness,
        "lbf/in",
        "front heave (third) spring: force per metre of the axle's mean stroke (default 0)",
    ),
    key(
        "k_heave_rear",
        Dimension::Stiffness,
        "lbf/in",
        "rear heave (third) spring (default 0)",
    ),
    key(
        "h_rc_front",
        Dimension::Length,
        "m",
        "front roll-centre height (default 0: on the ground)",
    ),
    key(
        "h_rc_rear",
        Dimension::Length,
        "m",
        "rear roll-centre height (default 0)",
    ),
    key(
        "accel_pole",
        Dimension::Rate,
        "rad/s",
        "pole of the measured accelerations' disturbance model (default 1 rad/s)",
    ),
    key(
        "actuator_bandwidth",
        Dimension::Rate,
        "Hz",
        "actuator bandwidth: a first-order lag from commanded to actual force at each corner (default: ideal)",
    ),
    key(
        "force_limit_front",
        Dimension::Force,
        "N",
        "largest force of each front corner's actuator (the exported controller's clamp; default: unknown)",
    ),
    key(
        "force_limit_rear",
        Dimension::Force,
        "N",
        "largest force of each rear corner's actuator",
    ),
    key(
        "ride_height",
        Dimension::Length,
        "in",
        "static ride height of the floor at the c.p. (default: unknown; kept with the car, not yet used by the full car's analysis)",
    ),
    key(
        "road_pole",
        Dimension::Rate,
        "rad/s",
        "the paper's road filter pole per track, for fullcar::disturbance_filter only (default 10 rad/s; the fullcar and lap commands design on the ISO tracks instead)",
    ),
];

/// The per-corner keys: each overrides one corner of its axle's value.
pub const CORNER_KEYS: &[Key] = &[
    key(
        "m_u_fl",
        Dimension::Mass,
        "lbm",
        "unsprung mass of the front left corner (overrides the axle's)",
    ),
    key(
        "m_u_fr",
        Dimension::Mass,
        "lbm",
        "unsprung mass of the front right corner (overrides the axle's)",
    ),
    key(
        "m_u_rl",
        Dimension::Mass,
        "lbm",
        "unsprung mass of the rear left corner (overrides the axle's)",
    ),
    key(
        "m_u_rr",
        Dimension::Mass,
        "lbm",
        "unsprung mass of the rear right corner (overrides the axle's)",
    ),
    key(
        "k_t_fl",
        Dimension::Stiffness,
        "lbf/in",
        "tyre stiffness of the front left corner (overrides the axle's)",
    ),
    key(
        "k_t_fr",
        Dimension::Stiffness,
        "lbf/in",
        "tyre stiffness of the front right corner (overrides the axle's)",
    ),
    key(
        "k_t_rl",
        Dimension::Stiffness,
        "lbf/in",
        "tyre stiffness of the rear left corner (overrides the axle's)",
    ),
    key(
        "k_t_rr",
        Dimension::Stiffness,
        "lbf/in",
        "tyre stiffness of the rear right corner (overrides the axle's)",
    ),
    key(
        "c_t_fl",
        Dimension::Damping,
        "N*s/m",
        "tyre damping of the front left corner (overrides the axle's)",
    ),
    key(
        "c_t_fr",
        Dimension::Damping,
        "N*s/m",
        "tyre damping of the front right corner (overrides the axle's)",
    ),
    key(
        "c_t_rl",
        Dimension::Damping,
        "N*s/m",
        "tyre damping of the rear left corner (overrides the axle's)",
    ),
    key(
        "c_t_rr",
        Dimension::Damping,
        "N*s/m",
        "tyre damping of the rear right corner (overrides the axle's)",
    ),
    key(
        "k_s_fl",
        Dimension::Stiffness,
        "lbf/in",
        "passive spring of the front left corner (overrides the axle's)",
    ),
    key(
        "k_s_fr",
        Dimension::Stiffness,
        "lbf/in",
        "passive spring of the front right corner (overrides the axle's)",
    ),
    key(
        "k_s_rl",
        Dimension::Stiffness,
        "lbf/in",
        "passive spring of the rear left corner (overrides the axle's)",
    ),
    key(
        "k_s_rr",
        Dimension::Stiffness,
        "lbf/in",
        "passive spring of the rear right corner (overrides the axle's)",
    ),
    key(
        "c_s_fl",
        Dimension::Damping,
        "N*s/m",
        "passive damper of the front left corner (overrides the axle's)",
    ),
    key(
        "c_s_fr",
        Dimension::Damping,
        "N*s/m",
        "passive damper of the front right corner (overrides the axle's)",
    ),
    key(
        "c_s_rl",
        Dimension::Damping,
        "N*s/m",
        "passive damper of the rear left corner (overrides the axle's)",
    ),
    key(
        "c_s_rr",
        Dimension::Damping,
        "N*s/m",
        "passive damper of the rear right corner (overrides the axle's)",
    ),
];

/// The per-corner quantities, in the order of [`CORNER_KEYS`].
const PER_CORNER: [&str; 5] = ["m_u", "k_t", "c_t", "k_s", "c_s"];

fn corner_key(prefix: &str, corner: &str) -> Option<&'static Key> {
    let name = format!("{prefix}_{corner}");
    CORNER_KEYS.iter().find(|k| k.key == name)
}

impl FullCarParams {
    /// Reads a full-car file (module docs).
    pub fn from_toml(text: &str) -> Result<Self, VehicleError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| VehicleError::Syntax(e.message().to_string()))?;
        let mut known: Vec<String> = FULL_KEYS
            .iter()
            .chain(FULL_OPTIONAL_KEYS)
            .map(|k| k.key.to_string())
            .collect();
        known.extend(CORNER_KEYS.iter().map(|k| k.key.to_string()));
        known.push("name".into());
        known.extend(["anti_front".to_string(), "anti_rear".to_string()]);
        for k in table.keys() {
            if !known.contains(k) {
                return Err(VehicleError::UnknownKey {
                    key: k.clone(),
                    allowed: known.join(", "),
                });
            }
        }
        let get =
            |k: &Key| -> Result<Option<f64>, VehicleError> { table.get(k.key).map(|v| value_si(k, v)).transpose() };
        let need = |name: &str| -> Result<f64, VehicleError> {
            let k = FULL_KEYS.iter().find(|k| k.key == name).expect("a required key");
            get(k)?.ok_or_else(|| VehicleError::MissingKey {
                key: name.into(),
                what: format!("{} ({}, e.g. in {})", k.description, k.dim, units_for(k.dim).join(", ")),
            })
        };
        let opt = |name: &str| -> Result<Option<f64>, VehicleError> {
            let k = FULL_OPTIONAL_KEYS
                .iter()
                .find(|k| k.key == name)
                .expect("an optional key");
            get(k)
        };
        let axle = |prefix: &str, required: bool| -> Result<[f64; 4], VehicleError> {
            let (f, r) = if required {
                (need(&format!("{prefix}_front"))?, need(&format!("{prefix}_rear"))?)
            } else {
                (
                    opt(&format!("{prefix}_front"))?.unwrap_or(0.0),
                    opt(&format!("{prefix}_rear"))?.unwrap_or(0.0),
                )
            };
            let mut v = [f, f, r, r];
            for (i, c) in CORNERS.iter().enumerate() {
                let k = corner_key(prefix, c).expect("a per-corner quantity");
                if let Some(x) = get(k)? {
                    v[i] = x;
                }
            }
            Ok(v)
        };
        let name = match table.get("name") {
            None => "full car from a file".to_string(),
            Some(toml::Value::String(s)) => s.clone(),
            Some(other) => {
                return Err(VehicleError::BadValue {
                    key: "name".into(),
                    value: other.to_string(),
                    allowed: "a string".into(),
                });
            }
        };
        let fraction = |key: &str| -> Result<f64, VehicleError> {
            match table.get(key) {
                None => Ok(0.0),
                Some(toml::Value::Integer(i)) => Ok(*i as f64),
                Some(toml::Value::Float(f)) => Ok(*f),
                Some(other) => Err(VehicleError::BadValue {
                    key: key.into(),
                    value: other.to_string(),
                    allowed: "a fraction from 0 to 1 (a plain number)".into(),
                }),
            }
        };
        let anti = [fraction("anti_front")?, fraction("anti_rear")?];
        // The aero spring at the c.p. (k_a) or per axle (k_a_front and k_a_rear), not both.
        let k_a_axle = match (opt("k_a_front")?, opt("k_a_rear")?) {
            (None, None) => None,
            (Some(f), Some(r)) => {
                if table.contains_key("k_a") {
                    return Err(VehicleError::Inconsistent {
                        detail: "the file gives k_a and k_a_front/k_a_rear: give the aero spring either at the centre of pressure (k_a) or per axle (k_a_front and k_a_rear)".into(),
                    });
                }
                Some([f, r])
            }
            (Some(_), None) => {
                return Err(VehicleError::MissingKey {
                    key: "k_a_rear".into(),
                    what: "the rear axle's aero stiffness beside k_a_front (or leave both out and give k_a)".into(),
                });
            }
            (None, Some(_)) => {
                return Err(VehicleError::MissingKey {
                    key: "k_a_front".into(),
                    what: "the front axle's aero stiffness beside k_a_rear (or leave both out and give k_a)".into(),
                });
            }
        };
        let car = Self {
            name,
            anti,
            speed: need("speed")?,
            m_s: need("m_s")?,
            i_pitch: need("i_pitch")?,
            i_roll: need("i_roll")?,
            l_f: need("l_f")?,
            l_r: need("l_r")?,
            p_f: need("p_f")?,
            p_r: need("p_r")?,
            track: [need("track_front")?, need("track_rear")?],
            h_cg: need("h_cg")?,
            h_rc: [opt("h_rc_front")?.unwrap_or(0.0), opt("h_rc_rear")?.unwrap_or(0.0)],
            m_u: axle("m_u", true)?,
            k_t: axle("k_t", true)?,
            c_t: axle("c_t", false)?,
            k_s: axle("k_s", false)?,
            c_s: axle("c_s", false)?,
            k_arb: [opt("k_arb_front")?.unwrap_or(0.0), opt("k_arb_rear")?.unwrap_or(0.0)],
            k_heave: [
                opt("k_heave_front")?.unwrap_or(0.0),
                opt("k_heave_rear")?.unwrap_or(0.0),
            ],
            k_a: match k_a_axle {
                Some([f, r]) => f + r,
                None => need("k_a")?,
            },
            k_a_axle,
            road_pole: opt("road_pole")?.unwrap_or(10.0),
            accel_pole: opt("accel_pole")?.unwrap_or(1.0),
            actuator_bandwidth: opt("actuator_bandwidth")?,
            ride_height: opt("ride_height")?,
            force_limit: [opt("force_limit_front")?, opt("force_limit_rear")?],
        };
        car.check()?;
        Ok(car)
    }

    fn value_of(&self, key: &str) -> Option<f64> {
        let corner = |v: &[f64; 4], axle: usize| v[2 * axle];
        Some(match key {
            "speed" => self.speed,
            "m_s" => self.m_s,
            "i_pitch" => self.i_pitch,
            "i_roll" => self.i_roll,
            "l_f" => self.l_f,
            "l_r" => self.l_r,
            "p_f" => self.p_f,
            "p_r" => self.p_r,
            "track_front" => self.track[0],
            "track_rear" => self.track[1],
            "h_cg" => self.h_cg,
            "m_u_front" => corner(&self.m_u, 0),
            "m_u_rear" => corner(&self.m_u, 1),
            "k_t_front" => corner(&self.k_t, 0),
            "k_t_rear" => corner(&self.k_t, 1),
            "c_t_front" => corner(&self.c_t, 0),
            "c_t_rear" => corner(&self.c_t, 1),
            "k_s_front" => corner(&self.k_s, 0),
            "k_s_rear" => corner(&self.k_s, 1),
            "c_s_front" => corner(&self.c_s, 0),
            "c_s_rear" => corner(&self.c_s, 1),
            "k_arb_front" => self.k_arb[0],
            "k_arb_rear" => self.k_arb[1],
            "k_heave_front" => self.k_heave[0],
            "k_heave_rear" => self.k_heave[1],
            "h_rc_front" => self.h_rc[0],
            "h_rc_rear" => self.h_rc[1],
            "k_a" if self.k_a_axle.is_some() => return None,
            "k_a" => self.k_a,
            "k_a_front" => return self.k_a_axle.map(|k| k[0]),
            "k_a_rear" => return self.k_a_axle.map(|k| k[1]),
            "road_pole" => self.road_pole,
            "accel_pole" => self.accel_pole,
            "actuator_bandwidth" => return self.actuator_bandwidth,
            "ride_height" => return self.ride_height,
            "force_limit_front" => return self.force_limit[0],
            "force_limit_rear" => return self.force_limit[1],
            _ => return None,
        })
    }

    /// An editable, commented full-car file holding these parameters (per axle; the file
    /// says how to set one corner).
    pub fn to_toml_commented(&self) -> String {
        let mut s = String::new();
        s.push_str("# rideheight full-car file: heave, pitch and roll on four corners.\n");
        s.push_str("# A value is a number in SI units or a string with a unit, e.g. \"3500 lbf/in\", \"68 in\", \"160 kg*m^2\".\n");
        s.push_str("# Per-axle keys give both corners of an axle; a per-corner key overrides one corner:\n");
        s.push_str("# m_u_fl, k_t_fr, c_t_rl, k_s_rr, c_s_fl, ... (fl, fr, rl, rr).\n");
        let last = FULL_KEYS.last().map_or("", |k| k.key);
        s.push_str(&format!(
            "# The keys down to `{last}` are required; those under \"Optional keys\" may be left out; unknown keys are errors.\n\n"
        ));
        if self.name.contains("March 83C") {
            for line in MARCH_83C_FULL_SOURCES.lines() {
                s.push_str(&format!("# {line}\n"));
            }
            s.push('\n');
        }
        s.push_str(&format!("name = {:?}\n\n", self.name));
        let write = |s: &mut String, k: &Key, v: Option<f64>| {
            let units = units_for(k.dim).join(", ");
            s.push_str(&format!("# {} [{}]\n", k.description, units));
            match v {
                Some(v) => {
                    let shown = to_unit_of(v, k.paper_unit, k.dim).expect("a known unit");
                    s.push_str(&format!("{} = \"{} {}\"\n\n", k.key, trim_float(shown), k.paper_unit));
                }
                None => s.push_str(&format!("# {} = \"...\"\n\n", k.key)),
            }
        };
        for k in FULL_KEYS {
            write(&mut s, k, self.value_of(k.key));
        }
        s.push_str("# Optional keys: each may be left out (its default is given).\n");
        for k in FULL_OPTIONAL_KEYS {
            let v = self
                .value_of(k.key)
                .filter(|v| *v != 0.0 || k.key == "accel_pole" || k.key == "road_pole");
            write(&mut s, k, v);
        }
        s.push_str("# anti-pitch geometry: the fraction (0 to 1) of each axle's longitudinal load transfer the\n# suspension links carry straight to the wheels (anti-dive front, anti-squat rear; default 0)\n");
        for (a, axle) in ["front", "rear"].iter().enumerate() {
            if self.anti[a] != 0.0 {
                s.push_str(&format!("anti_{axle} = {}\n", self.anti[a]));
            } else {
                s.push_str(&format!("# anti_{axle} = 0.3\n"));
            }
        }
        s.push('\n');
        // Corners that differ from their axle's first corner.
        let mut extra = String::new();
        for p in PER_CORNER {
            let v = match p {
                "m_u" => self.m_u,
                "k_t" => self.k_t,
                "c_t" => self.c_t,
                "k_s" => self.k_s,
                _ => self.c_s,
            };
            for (i, c) in CORNERS.iter().enumerate() {
                if v[i] != v[2 * (i / 2)] {
                    let k = corner_key(p, c).expect("per corner");
                    write(&mut extra, k, Some(v[i]));
                }
            }
        }
        s.push_str(&extra);
        s
    }
}
