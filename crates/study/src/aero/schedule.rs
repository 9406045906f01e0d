//! Gains scheduled on speed: the LQR of [`super::stability`] designed at the trim of each of a
//! grid of design speeds, interpolated linearly in speed between neighbouring design points
//! (element by element, the gains matched by state name; held constant beyond the first and
//! the last point), and checked on a fine grid of speeds between the design points, not only
//! at them: a schedule is only as good as its worst frozen-speed closed loop (W. J. Rugh and
//! J. S. Shamma, "Research on gain scheduling", *Automatica* 36(10), 1401–1425, 2000, §3: the
//! frozen-parameter design and its checks).

use super::AeroStudyError;
use super::stability::{DesignModel, FixedGains, StabilityCurve, design_at, stability_curve_with};
use super::trim::{TrimSweep, continue_to};
use rideheight_vehicle::aero::GroundEffectCar;
use serde::Serialize;

/// A schedule: the design speeds and their gains.
#[derive(Clone, Debug, Serialize)]
pub struct Schedule {
    /// The design points, in increasing speed.
    pub points: Vec<FixedGains>,
}

impl Schedule {
    /// The design at each of `speeds` (increasing) on `model`, trims by continuation from rest.
    pub fn design(
        car: &GroundEffectCar,
        speeds: &[f64],
        bryson: [f64; 3],
        model: DesignModel,
    ) -> Result<Self, AeroStudyError> {
        if speeds.len() < 2 || speeds.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(AeroStudyError::Invalid {
                what: "schedule design speeds".into(),
                value: format!("{speeds:?}"),
                allowed: "two or more increasing speeds".into(),
            });
        }
        let mut t = rideheight_vehicle::aero::trim::trim(car, 0.0, [0.0; 2], [0.0; 4])?;
        let mut points = Vec::with_capacity(speeds.len());
        for &v in speeds {
            t = continue_to(car, &t, v, [0.0; 2])?;
            points.push(design_at(car, &t, bryson, model)?);
        }
        Ok(Self { points })
    }

    /// The gains at speed `v`: linear interpolation between the neighbouring design points
    /// `F(V) = (1 − s)·F_k + s·F_{k+1}`, `s = (V − V_k)/(V_{k+1} − V_k)`, clamped at the ends.
    pub fn at(&self, v: f64) -> FixedGains {
        let p = &self.points;
        let k = p.partition_point(|g| g.design_speed <= v).clamp(1, p.len() - 1) - 1;
        let (a, b) = (&p[k], &p[k + 1]);
        let s = ((v - a.design_speed) / (b.design_speed - a.design_speed)).clamp(0.0, 1.0);
        FixedGains {
            design_speed: v,
            states: a.states.clone(),
            gains: a
                .gains
                .iter()
                .zip(&b.gains)
                .map(|(ra, rb)| ra.iter().zip(rb).map(|(x, y)| (1.0 - s) * x + s * y).collect())
                .collect(),
            bryson: a.bryson,
        }
    }

    /// The frozen-speed closed loops of the schedule over the trims of `sweep` (a fine grid).
    pub fn check(&self, car: &GroundEffectCar, sweep: &TrimSweep) -> Result<StabilityCurve, AeroStudyError> {
        let label = format!("scheduled ({} design speeds)", self.points.len());
        stability_curve_with(car, sweep, &|v| Some(self.at(v)), &label)
    }
}
