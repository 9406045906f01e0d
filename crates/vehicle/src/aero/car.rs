//! The half-car with an aero map: [`GroundEffectCar`], its file format and the built-in cars.
//!
//! # The car file
//!
//! A half-car file ([`HalfCarParams::from_toml`]: every key of the paper's model, optional
//! keys for springs, dampers, limits, …) with one more table, `[aero]`:
//!
//! ```toml
//! [aero]
//! static_ride_height_front = "30 mm"   # at rest (V = 0), floor to track at the front axle
//! static_ride_height_rear = "45 mm"
//! air_density = "1.225 kg/m^3"         # optional (default: the map's reference density)
//! floor_contact_stiffness = "5000 N/mm"   # optional: the skid block on the track (default 10·k_f)
//! floor_contact_damping = "5000 N*s/m"    # optional (default 5000 N·s/m)
//! lag_length = "3 m"   # optional, for a map without its own lag: τ = lag_length/V
//! map = "floor"        # "floor" (the [aero.floor] table), "linear" (the paper's k_a at the c.p.),
//!                      # or a map file, CSV or TOML (grid::GridMap), relative to the car file
//!
//! [aero.floor]         # with map = "floor": the analytic floor (floor::GroundEffectFloor)
//! reference_speed = "200 mph"
//! peak_downforce = "14 kN"
//! critical_height = "25 mm"
//! cp_shift = 0.5
//! stall_height = "15 mm"
//! reattach_height = "20 mm"
//! stall_loss = 0.3
//! floor_length = "3 m"
//! lag_factor = 1.0
//! wing_front = "2 kN"
//! wing_rear = "3 kN"
//! ```
//!
//! The half-car's `k_a` is the paper's spring; on a car with a map it is not used (the map's
//! stiffness replaces it), except by `map = "linear"`, which is that spring as a map.

use super::floor::GroundEffectFloor;
use super::grid::GridMap;
use super::linear::LinearMap;
use super::map::{AeroMap, AeroReference, ISA_DENSITY, parse_density};
use super::{AeroError, map_err};
use crate::car::HalfCarParams;
use crate::units::{Dimension, parse_quantity};
use serde::Serialize;
use std::path::Path;

/// A half-car on an aero map.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GroundEffectCar {
    /// The half-car: masses, geometry, tyres, springs, dampers, actuators, limits. Its `k_a`
    /// is not used by the aero models (the map holds the aerodynamics).
    pub car: HalfCarParams,
    /// The aero map.
    pub map: AeroMap,
    /// Ride heights at rest `[front, rear]` at the axles (m).
    pub static_ride_height: [f64; 2],
    /// Air density (kg/m³).
    pub air_density: f64,
    /// Stiffness of the floor's contact with the track (skid block) at each axle (N/m).
    pub floor_contact_stiffness: f64,
    /// Damping of that contact (N·s/m), acting only while in contact and compressing.
    pub floor_contact_damping: f64,
    /// The aero lag of a map that has none of its own (a tabulated or the linear map), as the
    /// distance the flow travels in one time constant (m): `τ = lag_length/V` (None: no lag).
    pub lag_length: Option<f64>,
}

/// Sources of the built-in ground-effect car, as `aero show` prints them.
pub const GROUND_EFFECT_SOURCES: &str =
    "The built-in ground-effect car (ILLUSTRATIVE: a demonstration car, not a measured one):
  masses, inertia, geometry, tyres: the paper's March 83C (Metz & Maddock 1986, section 2)
  springs 10000 lbf/in per axle, tyre damping, 15 Hz actuators, 5 kN force and 1 in stroke limits:
    the built-in march-83c-active (see `car show --car builtin:march-83c-active`)
  dampers 2500 N*s/m per axle: ASSUMPTION (lighter than march-83c-active's 8000, as stiff ground-effect cars ran)
  static ride heights 32 mm front, 44 mm rear at rest: ASSUMPTION (c.p. at about 40 mm, the paper's 1.5 in)
  floor: 15 kN peak at h_cp = 25 mm at 200 mph, c.p. shift 0.5 m/m of rake, stall below 16 mm with 25 % loss,
    reattachment above 21 mm, lag one floor length (3 m) per speed; wings 2 kN front, 3 kN rear at 200 mph:
    ASSUMPTION, of the order of a 1983 Indy car's 20 kN at 200 mph, chosen so that the car shows trim,
    divergence-free sinking, a Hopf (porpoising) speed and stall hysteresis within 10..100 m/s";

impl GroundEffectCar {
    /// The names of the built-in cars.
    pub const BUILTIN: &'static [&'static str] = &["ground-effect", "march-83c-linear", "march-83c-active-linear"];

    /// A built-in car by name: `ground-effect` ([`Self::ground_effect`], the default of the
    /// `aero` commands), `march-83c-linear` (the paper's car with its `k_a` as a linear map:
    /// [`Self::paper_linear`]) and `march-83c-active-linear` (the same on the springs of
    /// `march-83c-active`).
    pub fn builtin(name: &str) -> Result<Self, AeroError> {
        match name {
            "ground-effect" => Ok(Self::ground_effect()),
            "march-83c-linear" => Ok(Self::paper_linear(&HalfCarParams::march_83c())),
            "march-83c-active-linear" => Ok(Self::paper_linear(&HalfCarParams::march_83c_active())),
            _ => Err(map_err(
                "built-in car",
                format!("{name:?}"),
                format!("one of {}", Self::BUILTIN.join(", ")),
            )),
        }
    }

    /// A half-car with its own `k_a` as the paper's linear map ([`LinearMap::paper`]), at rest
    /// at its `ride_height` (or 1.5 in) at both axles.
    pub fn paper_linear(p: &HalfCarParams) -> Self {
        let h = p.ride_height.unwrap_or(0.0381);
        Self {
            car: p.clone(),
            map: AeroMap::Linear(LinearMap::paper(p)),
            static_ride_height: [h, h],
            air_density: ISA_DENSITY,
            floor_contact_stiffness: 10.0 * p.k_f,
            floor_contact_damping: 5000.0,
            lag_length: None,
        }
    }

    /// The built-in ground-effect car ([`GROUND_EFFECT_SOURCES`]).
    pub fn ground_effect() -> Self {
        let mut car = HalfCarParams::march_83c_active();
        car.name =
            "Illustrative ground-effect car: the March 83C on springs with an analytic floor (see `aero show`)".into();
        car.c_sf = 2500.0;
        car.c_sr = 2500.0;
        car.ride_height = None;
        let q = |s: &str, d| parse_quantity(s, d).expect("built-in value");
        let h = [q("32 mm", Dimension::Length), q("44 mm", Dimension::Length)];
        let floor = GroundEffectFloor {
            peak_downforce: 15e3,
            critical_height: 0.025,
            cp_shift: 0.5,
            reference_rake: h[1] - h[0],
            stall_height: 0.016,
            reattach_height: 0.021,
            stall_loss: 0.25,
            floor_length: 3.0,
            lag_factor: 1.0,
            wing_front: 2e3,
            wing_rear: 3e3,
            p_f: car.p_f,
            p_r: car.p_r,
            reference: AeroReference {
                speed: car.speed,
                density: ISA_DENSITY,
            },
        };
        Self {
            floor_contact_stiffness: 10.0 * car.k_f,
            floor_contact_damping: 5000.0,
            lag_length: None,
            car,
            map: AeroMap::Floor(floor),
            static_ride_height: h,
            air_density: ISA_DENSITY,
        }
    }

    /// Where a built-in car's values come from (`None` for others).
    pub fn sources(&self) -> Option<&'static str> {
        (*self == Self::ground_effect()).then_some(GROUND_EFFECT_SOURCES)
    }

    /// The aero lag time constant at speed `v` (s): the map's own ([`AeroMap::lag_time`]), or
    /// `lag_length/v` for a map without one, or none.
    pub fn lag_time(&self, v: f64) -> Option<f64> {
        self.map.lag_time(v).or(self.lag_length.map(|l| l / v))
    }

    /// The ride height at the centre of pressure from the axles' (m): `(p_r·h_f + p_f·h_r)/l`.
    pub fn h_cp(&self, h: [f64; 2]) -> f64 {
        (self.car.p_r * h[0] + self.car.p_f * h[1]) / (self.car.p_f + self.car.p_r)
    }

    /// Reads a car file (module docs); `base` is the directory a map file is relative to.
    pub fn from_toml(text: &str, base: Option<&Path>) -> Result<Self, AeroError> {
        let mut table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| crate::VehicleError::Syntax(e.to_string().trim().replace('\n', " ")))?;
        let aero = take_aero_table(&mut table)?;
        let car = HalfCarParams::from_toml(&toml::to_string(&table).expect("a TOML table serializes"))?;
        let t = parse_aero_table(&aero, &LinearMap::paper(&car), car.wheelbase(), 10.0 * car.k_f, base)?;
        Ok(Self {
            car,
            map: t.map,
            static_ride_height: t.static_ride_height,
            air_density: t.air_density,
            floor_contact_stiffness: t.floor_contact_stiffness,
            floor_contact_damping: t.floor_contact_damping,
            lag_length: t.lag_length,
        })
    }
}

/// An `[aero]` table read (module docs): what a half-car and a full-car file share.
pub(crate) struct AeroTable {
    pub map: AeroMap,
    pub static_ride_height: [f64; 2],
    pub air_density: f64,
    pub floor_contact_stiffness: f64,
    pub floor_contact_damping: f64,
    pub lag_length: Option<f64>,
}

/// Removes the `[aero]` table from a car file's table (an error naming it when missing).
pub(crate) fn take_aero_table(table: &mut toml::Table) -> Result<toml::Table, AeroError> {
    match table.remove("aero") {
        Some(toml::Value::Table(t)) => Ok(t),
        Some(other) => Err(map_err("aero", other.to_string(), "a table [aero]")),
        None => Err(map_err(
            "[aero]",
            "missing",
            "a table [aero] with static_ride_height_front, static_ride_height_rear and map",
        )),
    }
}

/// Reads an `[aero]` table (module docs): `linear` is the paper's map of the car (its `k_a`,
/// c.p. and reference speed; `map = "linear"` moves its `h_cp0` to the static ride heights),
/// `wheelbase` the car's `l_f + l_r`, `default_contact_stiffness` the skid block's stiffness
/// when the table gives none.
pub(crate) fn parse_aero_table(
    aero: &toml::Table,
    linear: &LinearMap,
    wheelbase: f64,
    default_contact_stiffness: f64,
    base: Option<&Path>,
) -> Result<AeroTable, AeroError> {
    const KEYS: [&str; 8] = [
        "lag_length",
        "static_ride_height_front",
        "static_ride_height_rear",
        "air_density",
        "floor_contact_stiffness",
        "floor_contact_damping",
        "map",
        "floor",
    ];
    if let Some(k) = aero.keys().find(|k| !KEYS.contains(&k.as_str())) {
        return Err(map_err(
            format!("aero.{k}"),
            "unknown key",
            format!("one of {}", KEYS.join(", ")),
        ));
    }
    let num =
        |t: &toml::Table, prefix: &str, k: &str, dim: Dimension, default: Option<f64>| -> Result<f64, AeroError> {
            let field = format!("{prefix}.{k}");
            match t.get(k) {
                None => default.ok_or_else(|| map_err(field.clone(), "missing", format!("required ({dim})"))),
                Some(toml::Value::Integer(i)) => Ok(*i as f64),
                Some(toml::Value::Float(f)) if f.is_finite() => Ok(*f),
                Some(toml::Value::String(s)) => parse_quantity(s, dim).map_err(|e| {
                    map_err(
                        field.clone(),
                        format!("{s:?}"),
                        format!("{dim}: {e}; {}", crate::units::allowed_units(dim)),
                    )
                }),
                Some(v) => Err(map_err(
                    field,
                    v.to_string(),
                    format!("a number or a string with a unit ({dim})"),
                )),
            }
        };
    let plain = |t: &toml::Table, prefix: &str, k: &str, default: f64| -> Result<f64, AeroError> {
        match t.get(k) {
            None => Ok(default),
            Some(toml::Value::Integer(i)) => Ok(*i as f64),
            Some(toml::Value::Float(f)) if f.is_finite() => Ok(*f),
            Some(v) => Err(map_err(format!("{prefix}.{k}"), v.to_string(), "a plain finite number")),
        }
    };
    let h = [
        num(aero, "aero", "static_ride_height_front", Dimension::Length, None)?,
        num(aero, "aero", "static_ride_height_rear", Dimension::Length, None)?,
    ];
    for (k, v) in ["static_ride_height_front", "static_ride_height_rear"].iter().zip(h) {
        if !(v > 0.0) {
            return Err(map_err(
                format!("aero.{k}"),
                format!("{v} m"),
                "a ride height greater than zero",
            ));
        }
    }
    let map = match aero.get("map").and_then(|v| v.as_str()) {
        Some("linear") => AeroMap::Linear(LinearMap {
            h_cp0: (linear.p_r * h[0] + linear.p_f * h[1]) / wheelbase,
            ..linear.clone()
        }),
        Some("floor") => {
            let f = match aero.get("floor") {
                Some(toml::Value::Table(t)) => t,
                _ => {
                    return Err(map_err(
                        "aero.floor",
                        "missing",
                        "a table [aero.floor] with map = \"floor\"",
                    ));
                }
            };
            const FLOOR: [&str; 12] = [
                "reference_speed",
                "peak_downforce",
                "critical_height",
                "cp_shift",
                "stall_height",
                "reattach_height",
                "stall_loss",
                "floor_length",
                "lag_factor",
                "wing_front",
                "wing_rear",
                "reference_density",
            ];
            if let Some(k) = f.keys().find(|k| !FLOOR.contains(&k.as_str())) {
                return Err(map_err(
                    format!("aero.floor.{k}"),
                    "unknown key",
                    format!("one of {}", FLOOR.join(", ")),
                ));
            }
            let p = "aero.floor";
            let hc = num(f, p, "critical_height", Dimension::Length, None)?;
            let stall = num(f, p, "stall_height", Dimension::Length, Some(0.0))?;
            let floor = GroundEffectFloor {
                peak_downforce: num(f, p, "peak_downforce", Dimension::Force, None)?,
                critical_height: hc,
                cp_shift: plain(f, p, "cp_shift", 0.0)?,
                reference_rake: h[1] - h[0],
                stall_height: stall,
                reattach_height: num(f, p, "reattach_height", Dimension::Length, Some(stall))?,
                stall_loss: plain(f, p, "stall_loss", 0.0)?,
                floor_length: num(f, p, "floor_length", Dimension::Length, None)?,
                lag_factor: plain(f, p, "lag_factor", 1.0)?,
                wing_front: num(f, p, "wing_front", Dimension::Force, Some(0.0))?,
                wing_rear: num(f, p, "wing_rear", Dimension::Force, Some(0.0))?,
                p_f: linear.p_f,
                p_r: linear.p_r,
                reference: AeroReference {
                    speed: num(f, p, "reference_speed", Dimension::Speed, None)?,
                    density: match f.get("reference_density") {
                        Some(toml::Value::String(s)) => parse_density("aero.floor.reference_density", s)?,
                        Some(v) => plain(f, p, "reference_density", v.as_float().unwrap_or(f64::NAN))?,
                        None => ISA_DENSITY,
                    },
                },
            };
            floor.check()?;
            AeroMap::Floor(floor)
        }
        Some(file) => {
            let path = match base {
                Some(b) => b.join(file),
                None => Path::new(file).to_path_buf(),
            };
            let text = std::fs::read_to_string(&path).map_err(|e| {
                map_err(
                    "aero.map",
                    format!("{:?}", path.display().to_string()),
                    format!("a readable map file ({e})"),
                )
            })?;
            let m = if file.ends_with(".toml") {
                GridMap::from_toml(&text)
            } else {
                GridMap::from_csv(&text)
            }
            .map_err(|e| map_err("aero.map", file.to_string(), e.to_string()))?;
            AeroMap::Grid(m)
        }
        None => {
            return Err(map_err(
                "aero.map",
                "missing",
                "\"floor\", \"linear\" or the path of a map file (CSV or TOML)",
            ));
        }
    };
    let density = match aero.get("air_density") {
        Some(toml::Value::String(s)) => parse_density("aero.air_density", s)?,
        Some(v) => plain(aero, "aero", "air_density", v.as_float().unwrap_or(f64::NAN))?,
        None => map.reference().density,
    };
    if !(density > 0.0) {
        return Err(map_err(
            "aero.air_density",
            density.to_string(),
            "a density greater than zero",
        ));
    }
    let kc = num(
        aero,
        "aero",
        "floor_contact_stiffness",
        Dimension::Stiffness,
        Some(default_contact_stiffness),
    )?;
    let cc = num(aero, "aero", "floor_contact_damping", Dimension::Damping, Some(5000.0))?;
    if !(kc > 0.0) || !(cc >= 0.0) {
        return Err(map_err(
            "aero.floor_contact_stiffness",
            format!("{kc} N/m, damping {cc} N*s/m"),
            "a stiffness greater than zero and a damping of zero or more",
        ));
    }
    let lag_length = match aero.get("lag_length") {
        None => None,
        Some(_) => {
            let l = num(aero, "aero", "lag_length", Dimension::Length, None)?;
            if !(l > 0.0) {
                return Err(map_err(
                    "aero.lag_length",
                    format!("{l} m"),
                    "a length greater than zero",
                ));
            }
            Some(l)
        }
    };
    Ok(AeroTable {
        map,
        static_ride_height: h,
        air_density: density,
        floor_contact_stiffness: kc,
        floor_contact_damping: cc,
        lag_length,
    })
}
