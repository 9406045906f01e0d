//! The full car with an aero map: [`FullGroundEffectCar`], its file format and the built-in
//! cars.
//!
//! # The model
//!
//! The full car of [`crate::fullcar`] (heave, pitch, roll, four corners, per-corner
//! actuators, tyres, passive springs and dampers, anti-roll bars and heave springs per axle)
//! carries the same [`AeroMap`] as the half-car ([`super::GroundEffectCar`]). The map is a
//! function of two ride heights, so it is evaluated at the **axle ride heights**: the mean of
//! the left and right corners' ride heights from the mean track plane,
//!
//! ```text
//! h_i,corner = h_a,0 + z + x_i·θ + y_i·φ            (corner i on axle a, at (x_i, y_i))
//! h_a = (h_L + h_R)/2 = h_a,0 + z + x_a·θ            (x_f = l_f, x_r = −l_r: roll cancels)
//! ```
//!
//! and each axle's downforce `D_a(h_f, h_r, V)` is **split equally between its left and right
//! corner** (`D_a/2` at `(x_a, ±t_a/2)`): its roll moment `t_a/2·D_a/2 − t_a/2·D_a/2` is zero.
//! The aerodynamics therefore sees no roll and exerts none (no roll-sensitivity term); on a
//! car whose left and right sides are alike the roll is decoupled from heave and pitch by
//! construction, and couples only through what the corners give (asymmetric springs, bars or
//! tyres, a corner's bump stop or skid block).
//!
//! Per corner: the bump stops act on each corner's stroke beyond its axle's
//! `stroke_limit` (`−k_b·(s − s_max)`, `k_b` per corner), the floor's skid block at each
//! corner whose ride height falls below zero (half the axle's contact stiffness and damping
//! per corner), the actuator force limit per corner ([`FullCarParams::force_limit`]) and the
//! actuator bandwidth per corner. The aero lag and the stall hysteresis act per axle, on the
//! axle ride heights, as on the half-car.
//!
//! # The car file
//!
//! A full-car file ([`FullCarParams::from_toml`]) with the `[aero]` table the half-car file
//! takes ([`super::car`]: static ride heights per axle, `map = "floor" | "linear" | FILE`,
//! `[aero.floor]`, density, floor contact, lag length), and three more optional keys in it,
//! which the half-car file takes among its own keys:
//!
//! ```toml
//! [aero]
//! stroke_limit_front = "1 in"     # optional: the bump stops of each front corner (none: no stops)
//! stroke_limit_rear = "1 in"
//! bump_stop_stiffness = "5000 lbf/in"   # optional, per corner (default 10·k_t of the front-left tyre)
//! ```
//!
//! `map = "linear"` is the paper's spring `k_a` at the c.p. as a map; it is refused on a car
//! that gives its aero spring per axle (`k_a_front`, `k_a_rear`).

use super::car::{GroundEffectCar, parse_aero_table, take_aero_table};
use super::linear::LinearMap;
use super::map::{AeroMap, AeroReference, ISA_DENSITY};
use super::{AeroError, map_err};
use crate::fullcar::{FullCarParams, RollGeometry};
use crate::units::{Dimension, parse_quantity};
use serde::Serialize;
use std::path::Path;

/// A full car on an aero map (module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FullGroundEffectCar {
    /// The full car. Its `k_a` and `k_a_axle` are not used by the aero models (the map holds
    /// the aerodynamics).
    pub car: FullCarParams,
    /// The aero map, evaluated at the axle ride heights.
    pub map: AeroMap,
    /// Ride heights at rest `[front, rear]` at the axles (m), the same at both corners.
    pub static_ride_height: [f64; 2],
    /// Air density (kg/m³).
    pub air_density: f64,
    /// Stiffness of the floor's contact with the track per axle (N/m); each corner half.
    pub floor_contact_stiffness: f64,
    /// Damping of that contact per axle (N·s/m); each corner half.
    pub floor_contact_damping: f64,
    /// The aero lag of a map that has none of its own, as a length (m): `τ = lag_length/V`.
    pub lag_length: Option<f64>,
    /// Stroke limits of the corners of each axle `[front, rear]` (m), where the car has bump
    /// stops.
    pub stroke_limit: [Option<f64>; 2],
    /// Bump-stop stiffness at each corner (N/m).
    pub bump_stop_stiffness: f64,
}

/// Sources of the built-in full ground-effect car.
pub const GROUND_EFFECT_FULL_SOURCES: &str = "The built-in ground-effect full car (ILLUSTRATIVE):
  the built-in ground-effect half-car (see `aero show --car builtin:ground-effect`) on four corners,
    each corner carrying half of its axle's unsprung mass, tyre, spring, damper, force limit,
    bump stop and skid block; the same floor, evaluated at the axle ride heights, each axle's
    downforce split equally between its left and right corner
  track, roll inertia, c.g. height, roll centres, no anti-roll bars or heave springs:
    the roll geometry of march-83c-full (see `car show --car builtin:march-83c-full`)";

impl FullGroundEffectCar {
    /// The names of the built-in full cars.
    pub const BUILTIN: &'static [&'static str] = &["ground-effect-full"];

    /// A built-in full car by name: `ground-effect-full` ([`Self::ground_effect`]).
    pub fn builtin(name: &str) -> Result<Self, AeroError> {
        match name {
            "ground-effect-full" => Ok(Self::ground_effect()),
            _ => Err(map_err(
                "built-in full car",
                format!("{name:?}"),
                format!("one of {}", Self::BUILTIN.join(", ")),
            )),
        }
    }

    /// The full car of a half-car on a map: the chassis, corners and passive elements of
    /// [`FullCarParams::from_half_car`] with the roll geometry `g`, the half-car's map, static
    /// ride heights, density and lag; each corner gets half its axle's floor contact and bump
    /// stop (the half-car's bump stop, `10·k_f` by default, is per axle). Driven symmetrically
    /// it moves as the half-car.
    pub fn from_half_car(h: &GroundEffectCar, g: &RollGeometry) -> Result<Self, AeroError> {
        let car = FullCarParams::from_half_car(&h.car, g)?;
        Ok(Self {
            car,
            map: h.map.clone(),
            static_ride_height: h.static_ride_height,
            air_density: h.air_density,
            floor_contact_stiffness: h.floor_contact_stiffness,
            floor_contact_damping: h.floor_contact_damping,
            lag_length: h.lag_length,
            stroke_limit: h.car.stroke_limit,
            bump_stop_stiffness: h.car.bump_stop_stiffness.unwrap_or(10.0 * h.car.k_f) / 2.0,
        })
    }

    /// The built-in `ground-effect-full` ([`GROUND_EFFECT_FULL_SOURCES`]): the built-in
    /// ground-effect half-car on four corners with the roll geometry of `march-83c-full`.
    pub fn ground_effect() -> Self {
        let mut c = Self::from_half_car(&GroundEffectCar::ground_effect(), &RollGeometry::march_83c())
            .expect("the built-in ground-effect car is a valid full car");
        c.car.name =
            "Illustrative ground-effect full car: the ground-effect car on four corners (see `aero show`)".into();
        c
    }

    /// Where a built-in car's values come from (`None` for others).
    pub fn sources(&self) -> Option<&'static str> {
        (*self == Self::ground_effect()).then_some(GROUND_EFFECT_FULL_SOURCES)
    }

    /// The aero lag time constant at speed `v` (s), as the half-car's
    /// ([`GroundEffectCar::lag_time`]).
    pub fn lag_time(&self, v: f64) -> Option<f64> {
        self.map.lag_time(v).or(self.lag_length.map(|l| l / v))
    }

    /// The ride height at the c.p. from the axles' (m): `(p_r·h_f + p_f·h_r)/l`.
    pub fn h_cp(&self, h: [f64; 2]) -> f64 {
        (self.car.p_r * h[0] + self.car.p_f * h[1]) / (self.car.p_f + self.car.p_r)
    }

    /// The half-car of the full car's axles, for what depends only on the map, the axles and
    /// the static ride heights (a page's map figures): per axle the sums of its two corners'
    /// unsprung masses, tyres, springs, dampers and force limits, twice a corner's bump-stop
    /// stiffness, the chassis in heave and pitch, the same map, ride heights, density, floor
    /// contact and lag. For a car whose sides are alike it is the half-car
    /// [`Self::from_half_car`] was given (the sensor noise aside: the default); roll is not
    /// in it, so it is never used for the full car's dynamics.
    pub fn axle_view(&self) -> GroundEffectCar {
        let p = &self.car;
        let sum = |a: [f64; 4], axle: usize| a[2 * axle] + a[2 * axle + 1];
        GroundEffectCar {
            car: crate::HalfCarParams {
                name: p.name.clone(),
                speed: p.speed,
                k_f: sum(p.k_t, 0),
                k_r: sum(p.k_t, 1),
                k_a: p.k_a,
                m_f: sum(p.m_u, 0),
                m_r: sum(p.m_u, 1),
                m_2: p.m_s,
                inertia: p.i_pitch,
                p_f: p.p_f,
                p_r: p.p_r,
                l_f: p.l_f,
                l_r: p.l_r,
                road_pole: p.road_pole,
                k_sf: sum(p.k_s, 0),
                k_sr: sum(p.k_s, 1),
                c_sf: sum(p.c_s, 0),
                c_sr: sum(p.c_s, 1),
                c_tf: sum(p.c_t, 0),
                c_tr: sum(p.c_t, 1),
                ride_height: p.ride_height,
                actuator_bandwidth: p.actuator_bandwidth,
                force_limit: p.force_limit.map(|f| f.map(|f| 2.0 * f)),
                stroke_limit: self.stroke_limit,
                bump_stop_stiffness: Some(2.0 * self.bump_stop_stiffness),
                tyre_contact_length: None,
                sensor_noise: Default::default(),
            },
            map: self.map.clone(),
            static_ride_height: self.static_ride_height,
            air_density: self.air_density,
            floor_contact_stiffness: self.floor_contact_stiffness,
            floor_contact_damping: self.floor_contact_damping,
            lag_length: self.lag_length,
        }
    }

    /// Whether a car file is a full car's (it has one of the keys only a full car has,
    /// [`crate::any_car::FULL_CAR_MARKERS`]), to tell the two kinds of aero car file apart.
    pub fn is_full_car_file(text: &str) -> bool {
        text.parse::<toml::Table>()
            .is_ok_and(|t| crate::any_car::FULL_CAR_MARKERS.iter().any(|k| t.contains_key(*k)))
    }

    /// Reads a full-car file with an `[aero]` table (module docs); `base` is the directory a
    /// map file is relative to.
    pub fn from_toml(text: &str, base: Option<&Path>) -> Result<Self, AeroError> {
        let mut table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| crate::VehicleError::Syntax(e.to_string().trim().replace('\n', " ")))?;
        let mut aero = take_aero_table(&mut table)?;
        let car = FullCarParams::from_toml(&toml::to_string(&table).expect("a TOML table serializes"))?;
        let length = |k: &str, dim: Dimension, v: toml::Value| -> Result<f64, AeroError> {
            let x = match &v {
                toml::Value::Integer(i) => Some(*i as f64),
                toml::Value::Float(f) => Some(*f),
                toml::Value::String(s) => parse_quantity(s, dim).ok(),
                _ => None,
            };
            match x {
                Some(x) if x > 0.0 && x.is_finite() => Ok(x),
                _ => Err(map_err(
                    format!("aero.{k}"),
                    v.to_string(),
                    format!(
                        "a value greater than zero ({dim}; {})",
                        crate::units::allowed_units(dim)
                    ),
                )),
            }
        };
        let mut stroke_limit = [None; 2];
        for (i, k) in ["stroke_limit_front", "stroke_limit_rear"].iter().enumerate() {
            if let Some(v) = aero.remove(*k) {
                stroke_limit[i] = Some(length(k, Dimension::Length, v)?);
            }
        }
        let bump = match aero.remove("bump_stop_stiffness") {
            Some(v) => length("bump_stop_stiffness", Dimension::Stiffness, v)?,
            None => 10.0 * car.k_t[0],
        };
        if aero.get("map").and_then(|v| v.as_str()) == Some("linear") && car.k_a_axle.is_some() {
            return Err(map_err(
                "aero.map",
                "\"linear\"",
                "\"floor\" or a map file on a car with k_a_front, k_a_rear (the linear map is the one spring k_a at the c.p.)",
            ));
        }
        let linear = LinearMap {
            k_a: car.k_a,
            d_0: 0.0,
            h_cp0: car.ride_height.unwrap_or(0.0381),
            p_f: car.p_f,
            p_r: car.p_r,
            reference: AeroReference {
                speed: car.speed,
                density: ISA_DENSITY,
            },
        };
        let t =
            parse_aero_table(&aero, &linear, car.wheelbase(), 10.0 * (car.k_t[0] + car.k_t[1]), base).map_err(|e| {
                match e {
                    AeroError::Map { field, value, allowed }
                        if field.starts_with("aero.") && value == "unknown key" =>
                    {
                        AeroError::Map {
                            field,
                            value,
                            allowed: format!("{allowed}, stroke_limit_front, stroke_limit_rear, bump_stop_stiffness"),
                        }
                    }
                    other => other,
                }
            })?;
        Ok(Self {
            car,
            map: t.map,
            static_ride_height: t.static_ride_height,
            air_density: t.air_density,
            floor_contact_stiffness: t.floor_contact_stiffness,
            floor_contact_damping: t.floor_contact_damping,
            lag_length: t.lag_length,
            stroke_limit,
            bump_stop_stiffness: bump,
        })
    }
}
