//! Either car: the half-car of the paper ([`HalfCarParams`]) or the full car on four corners
//! ([`FullCarParams`]), read from one `--car` value. A file is a full car when it gives the
//! keys only a full car has (`track_front`, `track_rear`, `i_roll`); otherwise a half-car.
//! Built-in names: [`HalfCarParams::BUILTIN`] and [`FullCarParams::BUILTIN`].

use crate::VehicleError;
use crate::car::HalfCarParams;
use crate::fullcar::FullCarParams;

/// A car of either kind (read once per command: the size of a variant does not matter).
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
pub enum AnyCar {
    /// The half-car (front and rear axle, heave and pitch).
    Half(HalfCarParams),
    /// The full car (four corners, heave, pitch and roll).
    Full(FullCarParams),
}

/// The keys that make a car file a full car's.
pub const FULL_CAR_MARKERS: [&str; 3] = ["track_front", "track_rear", "i_roll"];

impl AnyCar {
    /// Every built-in car by name (without `builtin:`), half-cars first.
    pub fn builtin_names() -> Vec<&'static str> {
        HalfCarParams::BUILTIN
            .iter()
            .chain(FullCarParams::BUILTIN)
            .copied()
            .collect()
    }

    /// A built-in car of either kind by name (without `builtin:`).
    pub fn builtin(name: &str) -> Result<Self, VehicleError> {
        if FullCarParams::BUILTIN.contains(&name) {
            return Ok(Self::Full(FullCarParams::builtin(name)?));
        }
        if HalfCarParams::BUILTIN.contains(&name) {
            return Ok(Self::Half(HalfCarParams::builtin(name)?));
        }
        Err(VehicleError::BadValue {
            key: "car".into(),
            value: format!("builtin:{name}"),
            allowed: format!(
                "a built-in car: {}",
                Self::builtin_names()
                    .iter()
                    .map(|b| format!("builtin:{b}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        })
    }

    /// Reads a car file of either kind (module docs say which is which).
    pub fn from_toml(text: &str) -> Result<Self, VehicleError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| VehicleError::Syntax(e.message().to_string()))?;
        if FULL_CAR_MARKERS.iter().any(|k| table.contains_key(*k)) {
            Ok(Self::Full(FullCarParams::from_toml(text)?))
        } else {
            Ok(Self::Half(HalfCarParams::from_toml(text)?))
        }
    }

    /// The car's name.
    pub fn name(&self) -> &str {
        match self {
            Self::Half(p) => &p.name,
            Self::Full(p) => &p.name,
        }
    }

    /// The same car at forward speed `v` (m/s): `k_a` scales with `(V/V_ref)²`.
    pub fn at_speed(&self, v: f64) -> Result<Self, VehicleError> {
        Ok(match self {
            Self::Half(p) => Self::Half(p.at_speed(v)?),
            Self::Full(p) => Self::Full(p.at_speed(v)?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_of_both_kinds_are_told_apart() {
        let half = HalfCarParams::march_83c().to_toml_commented();
        assert!(matches!(AnyCar::from_toml(&half), Ok(AnyCar::Half(p)) if p == HalfCarParams::march_83c()));
        let full = FullCarParams::builtin("march-83c-full").unwrap().to_toml_commented();
        assert!(
            matches!(AnyCar::from_toml(&full), Ok(AnyCar::Full(p)) if p == FullCarParams::builtin("march-83c-full").unwrap())
        );
        for n in AnyCar::builtin_names() {
            let c = AnyCar::builtin(n).unwrap();
            assert_eq!(matches!(c, AnyCar::Full(_)), n.ends_with("-full"), "{n}");
        }
        let e = AnyCar::builtin("march-84").unwrap_err().to_string();
        assert!(e.contains("builtin:march-83c-active-full"), "{e}");
    }

    #[test]
    fn speed_scales_the_aero_spring_of_either_car() {
        let AnyCar::Full(f) = AnyCar::builtin("march-83c-full").unwrap().at_speed(44.704).unwrap() else {
            panic!("a full car")
        };
        let base = FullCarParams::builtin("march-83c-full").unwrap();
        assert!((f.k_a - base.k_a * (44.704 / base.speed).powi(2)).abs() <= 1e-12 * base.k_a);
        assert!(AnyCar::builtin("march-83c").unwrap().at_speed(-1.0).is_err());
    }
}
