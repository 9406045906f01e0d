//! One type for every aero map, [`AeroMap`], and the scaling with dynamic pressure:
//!
//! ```text
//! D(h_f, h_r, V, ρ) = D_ref(h_f, h_r) · ρ·V² / (ρ_ref·V_ref²)
//! ```
//!
//! (the downforce coefficient does not depend on speed: Reynolds-number effects are left
//! out). Ride heights are at the front and rear axle, from the mean track plane; downforce is
//! positive downwards, at the axles.

use super::floor::GroundEffectFloor;
use super::grid::GridMap;
use super::linear::LinearMap;
use super::{AeroError, map_err};
use serde::Serialize;

/// ISA sea-level air density (kg/m³; ISO 2533:1975).
pub const ISA_DENSITY: f64 = 1.225;

/// The speed and density at which a map's values hold.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AeroReference {
    /// Reference speed (m/s).
    pub speed: f64,
    /// Reference air density (kg/m³).
    pub density: f64,
}

impl AeroReference {
    /// Checks both are finite and positive.
    pub fn check(&self) -> Result<(), AeroError> {
        if !(self.speed > 0.0 && self.speed.is_finite()) {
            return Err(map_err(
                "reference_speed",
                format!("{} m/s", self.speed),
                "a speed greater than zero",
            ));
        }
        if !(self.density > 0.0 && self.density.is_finite()) {
            return Err(map_err(
                "air_density",
                format!("{} kg/m^3", self.density),
                "a density greater than zero",
            ));
        }
        Ok(())
    }

    /// The dynamic pressure ratio `ρV²/(ρ_ref·V_ref²)` at speed `v` and density `rho`.
    pub fn scale(&self, v: f64, rho: f64) -> f64 {
        rho * v * v / (self.density * self.speed * self.speed)
    }
}

/// Reads an air density: a number (kg/m³) or a string `"1.225 kg/m^3"` (also `kg/m3`,
/// `g/cm^3`, `lbm/ft^3`).
pub fn parse_density(field: &str, text: &str) -> Result<f64, AeroError> {
    let t = text.trim();
    let cut = t
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '+' | '-' | 'e' | 'E')))
        .unwrap_or(t.len());
    let unit = t[cut..]
        .trim()
        .replace('³', "^3")
        .replace("m3", "m^3")
        .replace("ft3", "ft^3");
    let factor = match unit.as_str() {
        "" | "kg/m^3" => 1.0,
        "g/cm^3" => 1000.0,
        "lbm/ft^3" | "lb/ft^3" => 0.45359237 / 0.3048f64.powi(3),
        _ => {
            return Err(map_err(
                field,
                format!("{text:?}"),
                "a density in kg/m^3, g/cm^3 or lbm/ft^3 (a bare number is kg/m^3)",
            ));
        }
    };
    let v: f64 = t[..cut]
        .parse()
        .map_err(|_| map_err(field, format!("{text:?}"), "a number followed by a density unit"))?;
    if !(v > 0.0 && v.is_finite()) {
        return Err(map_err(
            field,
            format!("{text:?}"),
            "a finite density greater than zero",
        ));
    }
    Ok(v * factor)
}

/// The flow under the floor: attached, or stalled (separated) on the low branch of the
/// hysteresis ([`super::floor`]). Maps without stall are always attached.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FlowState {
    /// Attached flow (the quasi-steady map).
    #[default]
    Attached,
    /// Stalled flow (the floor's reduced branch).
    Stalled,
}

/// The map's quasi-steady downforce at one point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AeroSample {
    /// Downforce at the front and rear axle (N, downwards positive).
    pub force: [f64; 2],
    /// The aero stiffness `K_ij = ∂D_i/∂h_j` (N/m); row `i` the axle of the force, column `j`
    /// the axle of the ride height.
    pub stiffness: [[f64; 2]; 2],
    /// Whether the point lies outside a tabulated map's grid (linear continuation).
    pub outside: bool,
}

/// An aero map: downforce at the axles over front and rear ride height (module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum AeroMap {
    /// The paper's negative spring at the c.p. ([`LinearMap`]).
    Linear(LinearMap),
    /// A tabulated map ([`GridMap`]).
    Grid(GridMap),
    /// The analytic ground-effect floor ([`GroundEffectFloor`]).
    Floor(GroundEffectFloor),
}

impl AeroMap {
    /// The speed and density at which the map's values hold.
    pub fn reference(&self) -> AeroReference {
        match self {
            Self::Linear(m) => m.reference,
            Self::Grid(m) => m.reference,
            Self::Floor(m) => m.reference,
        }
    }

    /// What the map is, for reports.
    pub fn describe(&self) -> String {
        match self {
            Self::Linear(m) => format!(
                "the paper's linear aero spring, k_a = {:.0} N/m at the c.p. at {:.2} m/s",
                m.k_a, m.reference.speed
            ),
            Self::Grid(m) => format!(
                "a tabulated map, {} × {} ride heights (bicubic Hermite with PCHIP slopes), at {:.2} m/s",
                m.front.x().len(),
                m.front.y().len(),
                m.reference.speed
            ),
            Self::Floor(f) => format!(
                "the analytic ground-effect floor: {:.0} N peak at h_cp = {:.1} mm at {:.2} m/s{}",
                f.peak_downforce,
                f.critical_height * 1e3,
                f.reference.speed,
                if f.stall_loss > 0.0 {
                    format!(
                        ", stall below {:.1} mm ({:.0} % loss), reattachment above {:.1} mm",
                        f.stall_height * 1e3,
                        f.stall_loss * 100.0,
                        f.reattach_height * 1e3
                    )
                } else {
                    String::new()
                }
            ),
        }
    }

    /// The quasi-steady downforce and stiffness at ride heights `h = [h_f, h_r]` (m), speed
    /// `v` (m/s), density `rho` (kg/m³) and flow state `flow`: the map's reference values
    /// scaled by the dynamic pressure ratio.
    pub fn sample(&self, h: [f64; 2], v: f64, rho: f64, flow: FlowState) -> AeroSample {
        let s = self.reference().scale(v, rho);
        let (force, stiffness, outside) = match self {
            Self::Linear(m) => {
                let (f, k) = m.eval(h);
                (f, k, false)
            }
            Self::Grid(m) => {
                let a = m.front.eval(h[0], h[1]);
                let b = m.rear.eval(h[0], h[1]);
                ([a.f, b.f], [[a.fx, a.fy], [b.fx, b.fy]], a.outside || b.outside)
            }
            Self::Floor(f) => {
                let (d, k) = f.eval(h, flow == FlowState::Stalled);
                (d, k, false)
            }
        };
        AeroSample {
            force: force.map(|x| x * s),
            stiffness: stiffness.map(|r| r.map(|x| x * s)),
            outside,
        }
    }

    /// The quasi-steady downforce alone (N): [`Self::sample`]'s `force`, without the
    /// stiffness where that saves work.
    pub fn force(&self, h: [f64; 2], v: f64, rho: f64, flow: FlowState) -> [f64; 2] {
        match self {
            Self::Floor(f) => {
                let s = self.reference().scale(v, rho);
                f.force(h, flow == FlowState::Stalled).map(|x| x * s)
            }
            _ => self.sample(h, v, rho, flow).force,
        }
    }

    /// The aero lag time constant at speed `v` (s), if the map has one.
    pub fn lag_time(&self, v: f64) -> Option<f64> {
        match self {
            Self::Floor(f) if f.lag_factor > 0.0 => Some(f.lag_factor * f.floor_length / v),
            _ => None,
        }
    }

    /// The flow state after the ride heights became `h` (the floor's hysteresis rule).
    pub fn next_flow(&self, flow: FlowState, h: [f64; 2]) -> FlowState {
        match self {
            Self::Floor(f) => {
                if f.next_stalled(flow == FlowState::Stalled, f.h_cp(h)) {
                    FlowState::Stalled
                } else {
                    FlowState::Attached
                }
            }
            _ => FlowState::Attached,
        }
    }

    /// Whether the map has a stalled branch.
    pub fn has_stall(&self) -> bool {
        matches!(self, Self::Floor(f) if f.stall_loss > 0.0)
    }

    /// The grid's ride-height ranges `([h_f min, max], [h_r min, max])`, for a tabulated map.
    pub fn grid_range(&self) -> Option<([f64; 2], [f64; 2])> {
        match self {
            Self::Grid(m) => {
                let (x, y) = (m.front.x(), m.front.y());
                Some(([x[0], x[x.len() - 1]], [y[0], y[y.len() - 1]]))
            }
            _ => None,
        }
    }
}
