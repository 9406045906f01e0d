//! The page of `rideheight aero lap --out DIR`: the speed, the ride heights and the actuator
//! forces over the lap, fixed against scheduled gains, the metrics side by side, the JSON the
//! command prints and the traces as CSV (the pages of [`super::report`]).

use super::lap::{LapComparison, LapRun};
use super::report::{AeroPage, Table, finish, page_files};
use crate::StudyError;
use crate::figures::{LineChart, LineStyle, RefLine, Series, write_line};
use crate::html::{self, Figure};
use crate::io_error as io;
use crate::output::OutputDir;
use rideheight_vehicle::aero::GroundEffectCar;
use std::path::{Path, PathBuf};

fn series(r: &LapRun, label: &str, colour: usize, dashed: bool, f: impl Fn(usize) -> f64) -> Series {
    Series::new(
        format!("{label}, {}", r.label),
        r.trace.t.clone(),
        (0..r.trace.t.len()).map(f).collect(),
    )
    .styled(LineStyle {
        colour: Some(colour),
        dashed,
        ..LineStyle::default()
    })
}

/// The metrics of a run as table cells.
fn metric_rows(c: &LapComparison) -> Vec<Vec<String>> {
    let mm = |v: f64| html::fixed(v * 1e3, 3);
    let row = |name: &str, unit: &str, f: &dyn Fn(&LapRun) -> String| {
        vec![name.to_string(), unit.to_string(), f(&c.fixed), f(&c.scheduled)]
    };
    vec![
        row("RMS c.p. ride-height error", "mm", &|r| mm(r.metrics.rms_cp_error)),
        row("peak c.p. ride-height error", "mm", &|r| mm(r.metrics.peak_cp_error)),
        row("lowest ride height (either axle)", "mm", &|r| {
            mm(r.metrics.min_ride_height)
        }),
        row("floor on the track", "s", &|r| {
            html::fixed(r.metrics.floor_contact_time, 3)
        }),
        row("an actuator at its force limit", "s", &|r| {
            html::fixed(r.metrics.saturation_time, 3)
        }),
        row(
            "porpoising",
            "",
            &|r| match (r.metrics.porpoising_onset, r.metrics.diverged_at) {
                (_, Some(t)) => format!("diverged at {t:.2} s"),
                (Some((t, v)), None) => format!("yes, from {t:.2} s ({v:.1} m/s)"),
                (None, None) if !r.metrics.porpoising_judged => "not judged on a road".into(),
                (None, None) => "no".into(),
            },
        ),
    ]
}

/// Writes `aero-lap.html`, `aero-lap.json`, `aero-lap.csv` and the figures into `dest`.
pub fn write_lap(
    car: &GroundEffectCar,
    c: &LapComparison,
    json: &serde_json::Value,
    dest: &Path,
) -> Result<PathBuf, StudyError> {
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let runs = [&c.fixed, &c.scheduled];
    let speed = LineChart {
        title: "speed over the lap".into(),
        x_label: "time t (s)".into(),
        y_label: "speed V (m/s)".into(),
        series: vec![Series::new(
            "speed",
            c.fixed.trace.t.clone(),
            c.fixed.trace.speed.clone(),
        )],
        ..LineChart::default()
    };
    let mut rh = Vec::new();
    let mut fs = Vec::new();
    for (k, r) in runs.iter().enumerate() {
        for (axle, name) in ["front", "rear"].iter().enumerate() {
            rh.push(series(r, name, 2 * axle + k, k == 1, |i| {
                r.trace.ride_height[i][axle] * 1e3
            }));
            fs.push(series(r, name, 2 * axle + k, k == 1, |i| r.trace.force[i][axle]));
        }
    }
    for (axle, name) in ["front", "rear"].iter().enumerate() {
        rh.push(
            Series::new(
                format!("{name} reference"),
                c.fixed.trace.t.clone(),
                c.fixed.trace.ride_height_ref.iter().map(|h| h[axle] * 1e3).collect(),
            )
            .styled(LineStyle {
                colour: Some(4 + axle),
                dashed: true,
                ..LineStyle::default()
            }),
        );
    }
    let rhc = LineChart {
        title: "ride heights at the axles over the lap".into(),
        x_label: "time t (s)".into(),
        y_label: "ride height h (mm)".into(),
        series: rh,
        h_lines: vec![RefLine {
            at: 0.0,
            label: "track".into(),
            colour: None,
        }],
        ..LineChart::default()
    };
    let lim = car.car.force_limit;
    let fc = LineChart {
        title: "actuator force commands (clipped) over the lap".into(),
        x_label: "time t (s)".into(),
        y_label: "actuator force F (N)".into(),
        series: fs,
        h_lines: lim
            .iter()
            .flatten()
            .flat_map(|l| {
                [
                    RefLine {
                        at: *l,
                        label: "force limit".into(),
                        colour: None,
                    },
                    RefLine {
                        at: -*l,
                        label: String::new(),
                        colour: None,
                    },
                ]
            })
            .collect(),
        ..LineChart::default()
    };
    let figures = vec![
        Figure::new(
            "lap-speed",
            &write_line(&out, "lap-speed", &speed)?,
            format!("The speed trace: {}.", c.trace_name),
        ),
        Figure::new(
            "lap-ride-height",
            &write_line(&out, "lap-ride-height", &rhc)?,
            "Front and rear ride heights (to the track the floor sees), fixed gains solid, scheduled dashed; the reference (held set point or passive trim at the current speed) dashed.",
        ),
        Figure::new(
            "lap-force",
            &write_line(&out, "lap-force", &fc)?,
            "Front and rear actuator force commands after clipping to the limits: fixed gains solid, scheduled dashed.",
        ),
    ];
    let mut csv = String::from(
        "t (s),speed (m/s),h_f_ref (m),h_r_ref (m),h_f_fixed (m),h_r_fixed (m),F_f_fixed (N),F_r_fixed (N),h_f_scheduled (m),h_r_scheduled (m),F_f_scheduled (N),F_r_scheduled (N)\n",
    );
    let (a, b) = (&c.fixed.trace, &c.scheduled.trace);
    for i in 0..a.t.len().max(b.t.len()) {
        let g = |t: &super::lap::LapTrace, f: &dyn Fn(usize) -> f64| {
            if i < t.t.len() {
                format!("{:e}", f(i))
            } else {
                String::new()
            }
        };
        let base = if i < a.t.len() { a } else { b };
        csv.push_str(&format!(
            "{:e},{:e},{:e},{:e},{},{},{},{},{},{},{},{}\n",
            base.t[i],
            base.speed[i],
            base.ride_height_ref[i][0],
            base.ride_height_ref[i][1],
            g(a, &|k| a.ride_height[k][0]),
            g(a, &|k| a.ride_height[k][1]),
            g(a, &|k| a.force[k][0]),
            g(a, &|k| a.force[k][1]),
            g(b, &|k| b.ride_height[k][0]),
            g(b, &|k| b.ride_height[k][1]),
            g(b, &|k| b.force[k][0]),
            g(b, &|k| b.force[k][1]),
        ));
    }
    let mut warnings = Vec::new();
    if c.feedforward_beyond_limit > 0.0 {
        warnings.push(format!(
            "The feedforward alone is beyond a force limit over {:.0} % of the lap: the set point cannot be held there, and the command is clipped.",
            c.feedforward_beyond_limit * 100.0
        ));
    }
    let files = page_files(
        &[
            ("aero-lap.json", "the metrics and options (SI)"),
            ("aero-lap.csv", "the time traces (SI)"),
        ],
        &figures,
    );
    let page = AeroPage {
        command: "lap",
        heading: "The non-linear car over a lap: scheduled against fixed gains",
        car: &car.car.name,
        map: car.map.describe(),
        intro: vec![format!(
            "Speed trace: {}. Road: {}. The active car holds {} with the feedforward at the current speed; {} design model{}. Gains fixed at {:.1} m/s against gains scheduled on {} design speeds ({}). RK4 at {} ms.",
            c.trace_name,
            c.road.as_deref().unwrap_or("smooth"),
            c.options.hold.label(car),
            match c.options.model {
                super::stability::DesignModel::QuasiSteady => "quasi-steady",
                super::stability::DesignModel::Lagged => "lagged",
            },
            c.options.integral_time.map_or(String::new(), |t| format!(
                ", integral action on the ride heights (T_I = {t} s)"
            )),
            c.options.design_speed,
            c.schedule_speeds.len(),
            c.schedule_speeds
                .iter()
                .map(|v| format!("{v:.1}"))
                .collect::<Vec<_>>()
                .join(", "),
            c.options.step * 1e3
        )],
        warnings,
        summary: Vec::new(),
        figures,
        tables: vec![Table {
            caption: "Fixed against scheduled gains over the lap".into(),
            header: ["metric", "unit", "fixed gains", "scheduled gains"]
                .map(String::from)
                .to_vec(),
            rows: metric_rows(c),
        }],
        files,
    };
    finish(out, "aero-lap", page, json, Some(csv), dest)
}
