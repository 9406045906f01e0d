//! Gains scheduled on speed: the LQR of [`super::stability`] designed at the trim of each of a
//! grid of design speeds, interpolated linearly in speed between neighbouring design points
//! (element by element, the gains matched by state name; held constant beyond the first and
//! the last point), and checked on a fine grid of speeds between the design points, not only
//! at them: a schedule is only as good as its worst frozen-speed closed loop (W. J. Rugh and
//! J. S. Shamma, "Research on gain scheduling", *Automatica* 36(10), 1401–1425, 2000, §3: the
//! frozen-parameter design and its checks).

use super::AeroStudyError;
use super::platform::{Platform, continue_on};
use super::stability::{DesignModel, FixedGains, StabilityCurve, design_at, stability_curve_with};
use super::trim::TrimSweep;
use rideheight_vehicle::aero::FullGroundEffectCar;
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
        Ok(Self {
            points: at_design_speeds(car, speeds, |t| design_at(car, t, bryson, model))?,
        })
    }

    /// The gains at speed `v`: linear interpolation between the neighbouring design points
    /// `F(V) = (1 − s)·F_k + s·F_{k+1}`, `s = (V − V_k)/(V_{k+1} − V_k)`, clamped at the ends.
    pub fn at(&self, v: f64) -> FixedGains {
        let p = &self.points;
        let (k, s) = bracket(&p.iter().map(|g| g.design_speed).collect::<Vec<_>>(), v);
        let (a, b) = (&p[k], &p[k + 1]);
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

    /// The schedule of the full car: [`super::fullcar::design_at`] at each of `speeds`.
    pub fn design_full(
        car: &FullGroundEffectCar,
        speeds: &[f64],
        bryson: [f64; 3],
        model: DesignModel,
    ) -> Result<Self, AeroStudyError> {
        Ok(Self {
            points: at_design_speeds(car, speeds, |t| super::fullcar::design_at(car, t, bryson, model))?,
        })
    }

    /// [`Schedule::check`] on the full car.
    pub fn check_full(
        &self,
        car: &FullGroundEffectCar,
        sweep: &super::fullcar::FullTrimSweep,
    ) -> Result<StabilityCurve, AeroStudyError> {
        let label = format!("scheduled ({} design speeds)", self.points.len());
        let trims: Vec<_> = sweep.points.iter().map(|p| &p.trim).collect();
        super::stability::stability_over(car, &trims, &|v| Some(self.at(v)), &label)
    }

    /// The inputs the gains' rows command: the half-car's two axles or the full car's four
    /// corners (by the number of rows).
    pub fn inputs(&self) -> Vec<String> {
        let names: &[&str] = if self.points[0].gains.len() == 4 {
            &["front-left", "front-right", "rear-left", "rear-right"]
        } else {
            &["front", "rear"]
        };
        names
            .iter()
            .map(|n| format!("{n} actuator force command (N)"))
            .collect()
    }

    /// The frozen-speed closed loops of the schedule over the trims of `sweep` (a fine grid).
    pub fn check(&self, car: &GroundEffectCar, sweep: &TrimSweep) -> Result<StabilityCurve, AeroStudyError> {
        let label = format!("scheduled ({} design speeds)", self.points.len());
        stability_curve_with(car, sweep, &|v| Some(self.at(v)), &label)
    }
}

/// `design(trim)` at the trim of each of `speeds` (two or more, increasing), the trims by
/// continuation in speed from rest, on either car.
pub fn at_design_speeds<P: Platform, T>(
    car: &P,
    speeds: &[f64],
    design: impl Fn(&P::Trim) -> Result<T, AeroStudyError>,
) -> Result<Vec<T>, AeroStudyError> {
    if speeds.len() < 2 || speeds.windows(2).any(|w| !(w[1] > w[0])) {
        return Err(AeroStudyError::Invalid {
            what: "schedule design speeds".into(),
            value: format!("{speeds:?}"),
            allowed: "two or more increasing speeds".into(),
        });
    }
    let mut t = car.rest()?;
    let mut points = Vec::with_capacity(speeds.len());
    for &v in speeds {
        t = continue_on(car, &t, v)?;
        points.push(design(&t)?);
    }
    Ok(points)
}

/// The interval `[V_k, V_{k+1}]` of the design speeds `speeds` (two or more, increasing) that
/// holds `v`, and where in it: `(k, s)`, `s = (V − V_k)/(V_{k+1} − V_k)` clamped to `[0, 1]`
/// (held beyond the ends).
pub fn bracket(speeds: &[f64], v: f64) -> (usize, f64) {
    let k = speeds.partition_point(|&x| x <= v).clamp(1, speeds.len() - 1) - 1;
    let s = ((v - speeds[k]) / (speeds[k + 1] - speeds[k])).clamp(0.0, 1.0);
    (k, s)
}

fn num(v: f64) -> String {
    // `{:e}` round-trips an f64 exactly; make it a float literal in Rust and C.
    let s = format!("{v:e}");
    if s.contains('.') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        s.replacen('e', ".0e", 1)
    }
}

impl Schedule {
    /// The states the gains act on (their names, in order).
    pub fn states(&self) -> &[String] {
        &self.points[0].states
    }

    fn sizes(&self) -> (usize, usize, usize) {
        (self.points.len(), self.points[0].gains.len(), self.states().len())
    }

    /// The table as Rust constants for [`rideheight_controller::schedule::SpeedSchedule`].
    pub fn rust(&self) -> String {
        let (s, m, n) = self.sizes();
        let mut o = String::from(
            "//! Gains scheduled on speed, written by `rideheight aero stability --schedule N --export DIR`.\n//! u = -K(V)·x, K interpolated linearly in the measured speed V (m/s) between the design\n//! speeds, held beyond the ends (rideheight_controller::schedule).\n",
        );
        o.push_str(&format!("//! States (x, in order): {}\n", self.states().join(", ")));
        o.push_str(&format!("//! Inputs (u, in order): {}.\n\n", self.inputs().join(", ")));
        o.push_str(&format!(
            "/// The schedule: {s} design speeds, {m} inputs, {n} states.\npub const SCHEDULE: rideheight_controller::schedule::SpeedSchedule<{s}, {m}, {n}> = rideheight_controller::schedule::SpeedSchedule {{\n    speeds: [{}],\n    gains: [\n",
            self.points.iter().map(|p| num(p.design_speed)).collect::<Vec<_>>().join(", ")
        ));
        for p in &self.points {
            o.push_str("        [\n");
            for row in &p.gains {
                o.push_str(&format!(
                    "            [{}],\n",
                    row.iter().map(|v| num(*v)).collect::<Vec<_>>().join(", ")
                ));
            }
            o.push_str("        ],\n");
        }
        o.push_str("    ],\n};\n");
        o
    }

    /// The table as C99 (`static const` arrays and the interpolation).
    pub fn c_header(&self) -> String {
        let (s, m, n) = self.sizes();
        let mut o = String::from(
            "/* Gains scheduled on speed, written by `rideheight aero stability --schedule N --export DIR`.\n   u = -K(V) x, K interpolated linearly in the measured speed V (m/s) between the design\n   speeds, held beyond the ends. */\n#ifndef RIDEHEIGHT_SCHEDULE_H\n#define RIDEHEIGHT_SCHEDULE_H\n",
        );
        o.push_str(&format!("/* States (x, in order): {} */\n", self.states().join(", ")));
        o.push_str(&format!(
            "#define RH_SCHED_S {s}\n#define RH_SCHED_M {m}\n#define RH_SCHED_N {n}\nstatic const double rh_sched_speeds[RH_SCHED_S] = {{{}}};\nstatic const double rh_sched_gains[RH_SCHED_S][RH_SCHED_M][RH_SCHED_N] = {{\n",
            self.points.iter().map(|p| num(p.design_speed)).collect::<Vec<_>>().join(", ")
        ));
        for p in &self.points {
            o.push_str("  {\n");
            for row in &p.gains {
                o.push_str(&format!(
                    "    {{{}}},\n",
                    row.iter().map(|v| num(*v)).collect::<Vec<_>>().join(", ")
                ));
            }
            o.push_str("  },\n");
        }
        o.push_str(
            "};\n/* K(V) into k; the same arithmetic as the Rust controller. */\nstatic inline void rh_sched_gains_at(double v, double k[RH_SCHED_M][RH_SCHED_N]) {\n  int s0 = 0, i, j; double s = 0.0;\n  if (!(v > rh_sched_speeds[0])) { s0 = 0; s = 0.0; }\n  else if (v >= rh_sched_speeds[RH_SCHED_S - 1]) { s0 = RH_SCHED_S - 2; s = 1.0; }\n  else { while (s0 + 2 < RH_SCHED_S && rh_sched_speeds[s0 + 1] <= v) s0++;\n         s = (v - rh_sched_speeds[s0]) / (rh_sched_speeds[s0 + 1] - rh_sched_speeds[s0]); }\n  for (i = 0; i < RH_SCHED_M; i++) for (j = 0; j < RH_SCHED_N; j++)\n    k[i][j] = s == 1.0 ? rh_sched_gains[s0 + 1][i][j] : (s == 0.0 ? rh_sched_gains[s0][i][j]\n            : (1.0 - s) * rh_sched_gains[s0][i][j] + s * rh_sched_gains[s0 + 1][i][j]);\n}\n#endif\n",
        );
        o
    }

    /// The table as JSON: design speeds, state names, gains (N per state unit).
    pub fn json(&self) -> String {
        serde_json::to_string_pretty(&serde_json::json!({
            "interpolation": "linear in the measured speed between design speeds, held beyond the ends; u = -K(V) x",
            "units": {"speeds": "m/s", "gains": "N per state unit"},
            "states": self.states(),
            "inputs": self.inputs(),
            "speeds": self.points.iter().map(|p| p.design_speed).collect::<Vec<_>>(),
            "gains": self.points.iter().map(|p| &p.gains).collect::<Vec<_>>(),
        }))
        .expect("serializable")
    }

    /// Writes `schedule.rs`, `schedule.h` and `schedule.json` into `dest` (atomically).
    pub fn write(&self, dest: &std::path::Path) -> Result<std::path::PathBuf, crate::StudyError> {
        let out = crate::output::OutputDir::create(dest).map_err(|e| crate::io_error(dest, e))?;
        for (name, text) in [
            ("schedule.rs", self.rust()),
            ("schedule.h", self.c_header()),
            ("schedule.json", self.json()),
        ] {
            out.write(name, &text)
                .map_err(|e| crate::io_error(&out.path(name), e))?;
        }
        out.commit().map_err(|e| crate::io_error(dest, e))
    }

    /// The table for the controller crate (`S` design speeds, `M` inputs, `N` states), if the
    /// sizes match.
    pub fn to_controller<const S: usize, const M: usize, const N: usize>(
        &self,
    ) -> Option<rideheight_controller::schedule::SpeedSchedule<S, M, N>> {
        let (s, m, n) = self.sizes();
        if (s, m, n) != (S, M, N) {
            return None;
        }
        let mut t = rideheight_controller::schedule::SpeedSchedule {
            speeds: [0.0; S],
            gains: [[[0.0; N]; M]; S],
        };
        for (k, p) in self.points.iter().enumerate() {
            t.speeds[k] = p.design_speed;
            for i in 0..M {
                t.gains[k][i].copy_from_slice(&p.gains[i]);
            }
        }
        Some(t)
    }
}
