//! The full car over a lap: the measured longitudinal and lateral accelerations of a lap
//! (braking, cornering) drive the car, and the ride heights and the chassis motion are
//! compared between the passive car, the active car with feedback alone and the active car
//! with the optimal feedforward of the measured accelerations as well (the `a_x`, `a_y`
//! columns of `F2` from (28) with their first-order disturbance model).
//!
//! Model: the full car linearized at its one speed ([`rideheight_vehicle::fullcar`]; the
//! aero spring does not change with the lap's speed), on a smooth road (the lap's load
//! transfer alone), from rest in its static equilibrium. The accelerations are held over each
//! step of `h` (exact zero-order-hold sampling, [`rideheight_control::Discretized`]).

use crate::StudyError;
use crate::fullcar::FullCarDesign;
use rideheight_control::{Discretized, Mat};
use rideheight_vehicle::VehicleError;
use rideheight_vehicle::units::{Dimension, parse_quantity};
use serde::Serialize;

/// Standard gravity (m/s²).
pub const G: f64 = 9.80665;

/// The largest acceleration a lap file may give (m/s²): 20 g, beyond any car's.
pub const MAX_ACCELERATION: f64 = 20.0 * G;

/// The largest lap file read (bytes).
pub const MAX_LAP_FILE_BYTES: u64 = 50_000_000;

/// Accelerations over a lap, sampled (linear between samples).
#[derive(Clone, Debug, Serialize)]
pub struct Lap {
    /// What it is.
    pub name: String,
    /// Time (s), increasing.
    pub t: Vec<f64>,
    /// Longitudinal acceleration (m/s², braking negative).
    pub a_x: Vec<f64>,
    /// Lateral acceleration (m/s², to the left positive).
    pub a_y: Vec<f64>,
}

impl Lap {
    /// The built-in synthetic lap: a straight, a braking zone at 2.5 g, a left-hand corner at
    /// 3 g, the exit under 0.8 g of traction, each change ramped over 0.25 s (12 s).
    pub fn synthetic() -> Self {
        // (time s, a_x g, a_y g) corners of a piecewise-linear profile.
        let pts = [
            (0.0, 0.0, 0.0),
            (2.0, 0.0, 0.0),
            (2.25, -2.5, 0.0),
            (4.0, -2.5, 0.0),
            (4.25, -0.5, 1.0),
            (4.5, 0.0, 3.0),
            (7.5, 0.0, 3.0),
            (7.75, 0.8, 1.5),
            (8.0, 0.8, 0.0),
            (10.0, 0.8, 0.0),
            (10.25, 0.0, 0.0),
            (12.0, 0.0, 0.0),
        ];
        Self {
            name: "built-in synthetic lap: straight, braking at 2.5 g, a left-hand corner at 3 g, exit at 0.8 g".into(),
            t: pts.iter().map(|p| p.0).collect(),
            a_x: pts.iter().map(|p| p.1 * G).collect(),
            a_y: pts.iter().map(|p| p.2 * G).collect(),
        }
    }

    /// A lap from CSV text with a header naming three columns and their units in brackets,
    /// `time (s), a_x (g), a_y (g)` (or `m/s^2`; any unit of time and acceleration the car
    /// files know), one sample per line, times increasing.
    pub fn from_csv(name: &str, text: &str) -> Result<Self, VehicleError> {
        let bad = |line: usize, what: String| {
            VehicleError::BadValue {
            key: format!("{name} line {line}"),
            value: what,
            allowed: "a CSV with the header `time (s), a_x (g), a_y (g)` (units in brackets) and then one line of three numbers per sample, times increasing".into(),
        }
        };
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or_else(|| bad(1, "an empty file".into()))?;
        let cols: Vec<&str> = header.split(',').map(str::trim).collect();
        if cols.len() != 3 {
            return Err(bad(1, format!("{header:?}")));
        }
        let unit = |c: &str| -> Option<String> {
            let (a, b) = (c.find('(')?, c.rfind(')')?);
            Some(c[a + 1..b].trim().to_string())
        };
        let dims = [Dimension::Time, Dimension::Acceleration, Dimension::Acceleration];
        for (c, want) in cols.iter().zip(["time", "a_x", "a_y"]) {
            let name = c.split('(').next().unwrap_or("").trim();
            if !name.eq_ignore_ascii_case(want) {
                return Err(bad(
                    1,
                    format!("column {c:?} where {want:?} belongs (the columns are time, a_x, a_y, in that order)"),
                ));
            }
        }
        let mut units = Vec::new();
        for (c, d) in cols.iter().zip(dims) {
            let u = unit(c).ok_or_else(|| bad(1, format!("column {c:?} has no unit in brackets")))?;
            parse_quantity(&format!("1 {u}"), d).map_err(|e| bad(1, format!("column {c:?}: {e}")))?;
            units.push((u, d));
        }
        let (mut t, mut ax, mut ay) = (Vec::new(), Vec::new(), Vec::new());
        for (i, l) in lines {
            let v: Vec<&str> = l.split(',').map(str::trim).collect();
            if v.len() != 3 {
                return Err(bad(i + 1, format!("{l:?}")));
            }
            let mut row = [0.0; 3];
            for (k, ((u, d), s)) in units.iter().zip(&v).enumerate() {
                let x = parse_quantity(&format!("{s} {u}"), *d).map_err(|e| bad(i + 1, format!("{s:?}: {e}")))?;
                if !x.is_finite() || (k > 0 && x.abs() > MAX_ACCELERATION) {
                    return Err(bad(
                        i + 1,
                        format!("{s:?} (an acceleration is at most {} g here)", MAX_ACCELERATION / G),
                    ));
                }
                row[k] = x;
            }
            if t.last().is_some_and(|&p: &f64| row[0] <= p) {
                return Err(bad(i + 1, format!("time {} s after {} s", row[0], t.last().unwrap())));
            }
            t.push(row[0]);
            ax.push(row[1]);
            ay.push(row[2]);
        }
        if t.len() < 2 {
            return Err(bad(1, "fewer than two samples".into()));
        }
        Ok(Self {
            name: name.into(),
            t,
            a_x: ax,
            a_y: ay,
        })
    }

    /// Length of the lap (s).
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0) - self.t[0]
    }

    /// `[a_x, a_y]` at time `s` from the lap's start (linear between samples, held after).
    pub fn at(&self, s: f64) -> [f64; 2] {
        let t = self.t[0] + s;
        let k = self.t.partition_point(|&x| x <= t);
        if k == 0 {
            return [self.a_x[0], self.a_y[0]];
        }
        if k >= self.t.len() {
            return [*self.a_x.last().unwrap(), *self.a_y.last().unwrap()];
        }
        let f = (t - self.t[k - 1]) / (self.t[k] - self.t[k - 1]);
        [
            self.a_x[k - 1] + f * (self.a_x[k] - self.a_x[k - 1]),
            self.a_y[k - 1] + f * (self.a_y[k] - self.a_y[k - 1]),
        ]
    }
}

/// How the car is controlled over the lap.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum LapControl {
    /// No actuator force (the passive springs and dampers alone).
    Passive,
    /// The regulator's feedback `−F1·x` alone.
    Feedback,
    /// Feedback and the feedforward of the measured accelerations `−F2_a·[a_x; a_y]`.
    FeedbackAndFeedforward,
}

impl LapControl {
    /// A short tag for column names: `passive`, `feedback`, `feedback+feedforward`.
    pub fn tag(self) -> &'static str {
        match self {
            Self::Passive => "passive",
            Self::Feedback => "feedback",
            Self::FeedbackAndFeedforward => "feedback+feedforward",
        }
    }

    /// In words.
    pub fn label(self) -> &'static str {
        match self {
            Self::Passive => "passive",
            Self::Feedback => "active, feedback",
            Self::FeedbackAndFeedforward => "active, feedback + a_x/a_y feedforward",
        }
    }
}

/// One run over the lap: the car's outputs (its named outputs' order) and forces at each
/// sample.
#[derive(Clone, Debug)]
pub struct LapRun {
    /// How the car was controlled.
    pub control: LapControl,
    /// Times (s).
    pub t: Vec<f64>,
    /// Outputs (one row per output of the model).
    pub y: Mat,
    /// Actuator forces or commands (one row per input).
    pub u: Mat,
}

impl LapRun {
    /// Largest magnitude of output `i` over the lap.
    pub fn peak(&self, i: usize) -> f64 {
        self.y.row(i).amax()
    }
}

/// Most samples of a lap run (a bound on the work and on `lap.csv`, about 40 MB: 2·10⁵ steps,
/// 200 s at 1 ms).
pub const MAX_LAP_STEPS: usize = 200_000;

/// The modes of `a` that grow (`Re λ > 100·n·ε·‖A‖`), in words, or `None`.
fn growing_modes(a: &Mat) -> Result<Option<String>, StudyError> {
    let tol = 1e2 * (a.nrows() as f64) * f64::EPSILON * a.norm();
    let list: Vec<String> = rideheight_equations::eigenvalues(a)
        .map_err(rideheight_control::ControlError::from)?
        .iter()
        .filter(|e| e.0 > tol && e.1 >= 0.0)
        .map(|e| format!("λ = {:.4e} ± {:.4e}i", e.0, e.1))
        .collect();
    Ok((!list.is_empty()).then(|| list.join(", ")))
}

/// Whether the car run with `control` is stable (no growing mode): the passive car on the
/// paper's ideal actuators is not (its negative aero spring has nothing to resist it).
pub fn lap_run_is_stable(d: &FullCarDesign, control: LapControl) -> Result<bool, StudyError> {
    let f1 = match control {
        LapControl::Passive => Mat::zeros(d.sys.m(), d.sys.n()),
        _ => d.regulator.f1.clone(),
    };
    Ok(growing_modes(&(&d.sys.a - &d.sys.b * &f1))?.is_none())
}

/// Runs the design `d` over `lap` at step `h` (s) with `control`; a loop with a growing
/// mode (the passive paper car) is refused rather than run.
pub fn run_lap(d: &FullCarDesign, lap: &Lap, control: LapControl, h: f64) -> Result<LapRun, StudyError> {
    let steps = (lap.duration() / h).round() as usize;
    if !(h > 0.0 && h.is_finite()) || steps == 0 || steps > MAX_LAP_STEPS {
        return Err(StudyError::Vehicle(VehicleError::BadValue {
            key: "lap step".into(),
            value: format!("{h} s over a {} s lap ({steps} steps)", lap.duration()),
            allowed: format!("a step giving 1 to {MAX_LAP_STEPS} steps over the lap"),
        }));
    }
    let sys = &d.sys;
    let (n, m) = (sys.n(), sys.m());
    let nr = d.road_states;
    // Enough samples to see the lap and the car: at most 1/100 of the lap, and at least ten
    // samples per period of the fastest closed-loop mode (the ZOH step is exact; a coarser
    // step would report the peaks of samples that miss them).
    let fastest = rideheight_equations::eigenvalues(&(&sys.a - &sys.b * &d.regulator.f1))
        .map_err(rideheight_control::ControlError::from)?
        .iter()
        .fold(0.0f64, |acc, e| acc.max(e.0.hypot(e.1)));
    let h_max = (lap.duration() / 100.0).min(2.0 * std::f64::consts::PI / (10.0 * fastest.max(1e-12)));
    if h > h_max {
        return Err(StudyError::Vehicle(VehicleError::BadValue {
            key: "lap step".into(),
            value: format!("{h} s"),
            allowed: format!(
                "at most {h_max:.3e} s: 1/100 of the {:.3e} s lap and a tenth of the period of the car's fastest mode ({:.1} Hz)",
                lap.duration(),
                fastest / (2.0 * std::f64::consts::PI)
            ),
        }));
    }
    let f1 = match control {
        LapControl::Passive => Mat::zeros(m, n),
        _ => d.regulator.f1.clone(),
    };
    let f2a = match control {
        LapControl::FeedbackAndFeedforward => d.regulator.f2.columns(nr, 2).into_owned(),
        _ => Mat::zeros(m, 2),
    };
    let acl = &sys.a - &sys.b * &f1;
    if let Some(growing) = growing_modes(&acl)? {
        return Err(StudyError::Vehicle(VehicleError::BadValue {
            key: "lap run".into(),
            value: control.label().into(),
            allowed: format!(
                "a car that is stable this way: this loop has growing modes ({growing}), so its response over the lap is no number at all"
            ),
        }));
    }
    let ea = sys.e.columns(4, 2).into_owned() - &sys.b * &f2a;
    let disc = Discretized::new(&acl, &ea, h, None)?;
    let tr = rideheight_control::sim::simulate(&disc, &vec![0.0; n], steps, |_, t, v| v.copy_from_slice(&lap.at(t)), 0);
    let t: Vec<f64> = (0..=steps).map(|k| k as f64 * h).collect();
    let y = &sys.c * &tr.x;
    let mut u = -(&f1 * &tr.x);
    for k in 0..=steps {
        let a = lap.at(t[k]);
        for i in 0..m {
            u[(i, k)] -= f2a[(i, 0)] * a[0] + f2a[(i, 1)] * a[1];
        }
    }
    Ok(LapRun { control, t, y, u })
}

/// The page of a lap study.
#[derive(askama::Template)]
#[template(path = "lap.html")]
struct LapPage<'a> {
    car: &'a str,
    lap: &'a str,
    duration: String,
    step_ms: String,
    design: &'a str,
    passive_unstable: bool,
    columns: Vec<String>,
    rows: Vec<(String, Vec<String>)>,
    figures: Vec<crate::html::Figure>,
    files: &'a [crate::html::FileLink],
}

/// The outputs the lap's table and figures show: `(output name, what, scale to the shown
/// unit, shown unit)`.
const SHOWN: &[(&str, &str, f64, &str)] = &[
    ("ride_height_fl", "ride height front left", 1e3, "mm"),
    ("ride_height_fr", "ride height front right", 1e3, "mm"),
    ("ride_height_rl", "ride height rear left", 1e3, "mm"),
    ("ride_height_rr", "ride height rear right", 1e3, "mm"),
    ("CPDP", "CPDP", 1e3, "mm"),
    ("pitch", "pitch", 180.0 / std::f64::consts::PI, "deg"),
    ("roll", "roll", 180.0 / std::f64::consts::PI, "deg"),
    ("heave", "heave", 1e3, "mm"),
    ("warp", "warp (stroke s_fl − s_fr − s_rl + s_rr)", 1e3, "mm"),
];

/// Writes `lap.csv`, `lap.json`, the figures and `lap.html` into `dest` (atomically) from the
/// runs of [`run_lap`] and returns the directory; `design` says which design.
pub fn write_lap(
    car: &str,
    design: &str,
    d: &FullCarDesign,
    lap: &Lap,
    runs: &[LapRun],
    h: f64,
    dest: &std::path::Path,
) -> Result<std::path::PathBuf, StudyError> {
    use crate::figures::{LineChart, LineStyle, Series, write_line};
    use crate::html::{Figure, FileLink};
    use crate::io_error as io;
    let out = crate::output::OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let sys = &d.sys;
    let index = |name: &str| {
        sys.outputs
            .iter()
            .position(|s| s.name == name)
            .expect("a full-car output")
    };
    // CSV: time, the accelerations, then every output and force of every run.
    let mut header = vec!["time (s)".to_string(), "a_x (m/s^2)".into(), "a_y (m/s^2)".into()];
    for r in runs {
        let tag = r.control.tag();
        header.extend(sys.outputs.iter().map(|s| format!("{} ({}) [{tag}]", s.name, s.unit)));
        header.extend(sys.inputs.iter().map(|s| format!("{} ({}) [{tag}]", s.name, s.unit)));
    }
    let t = &runs[0].t;
    let csv = crate::output::csv(
        &header,
        (0..t.len()).map(|k| {
            let a = lap.at(t[k]);
            let mut row = vec![t[k], a[0], a[1]];
            for r in runs {
                row.extend(r.y.column(k).iter());
                row.extend(r.u.column(k).iter());
            }
            row
        }),
    );
    out.write("lap.csv", &csv).map_err(|e| io(&out.path("lap.csv"), e))?;
    // Summary: the peak of each shown output and force, per run.
    let mut columns: Vec<String> = SHOWN.iter().map(|s| format!("peak |{}| ({})", s.1, s.3)).collect();
    columns.push("peak |force| (kN)".into());
    let rows: Vec<(String, Vec<String>)> = runs
        .iter()
        .map(|r| {
            let mut cells: Vec<String> = SHOWN
                .iter()
                .map(|s| format!("{:.3}", r.peak(index(s.0)) * s.2))
                .collect();
            cells.push(format!("{:.3}", r.u.amax() / 1e3));
            (r.control.label().to_string(), cells)
        })
        .collect();
    let json = serde_json::json!({
        "car": car,
        "design": design,
        "lap": lap,
        "step_s": h,
        "peaks": runs.iter().map(|r| serde_json::json!({
            "run": r.control.label(),
            "outputs": sys.outputs.iter().enumerate().map(|(i, s)| serde_json::json!({"name": s.name, "unit": s.unit, "peak": r.peak(i)})).collect::<Vec<_>>(),
            "peak_force_N": r.u.amax(),
        })).collect::<Vec<_>>(),
    });
    out.write("lap.json", &serde_json::to_string_pretty(&json).expect("serializable"))
        .map_err(|e| io(&out.path("lap.json"), e))?;
    // Figures: the accelerations; the ride heights at two opposite corners; pitch and roll.
    let mut figures = Vec::new();
    let accel = LineChart {
        title: "The lap's accelerations".into(),
        x_label: "time (s)".into(),
        y_label: "acceleration (g)".into(),
        series: vec![
            Series::new(
                "a_x (braking negative)",
                t.clone(),
                t.iter().map(|&s| lap.at(s)[0] / G).collect(),
            ),
            Series::new(
                "a_y (to the left positive)",
                t.clone(),
                t.iter().map(|&s| lap.at(s)[1] / G).collect(),
            ),
        ],
        ..LineChart::default()
    };
    let svg = write_line(&out, "lap-accelerations", &accel)?;
    figures.push(Figure::new(
        "lap-accelerations",
        &svg,
        "The measured accelerations that drive the car (g).",
    ));
    for (stem, title, outs) in [
        (
            "lap-ride-heights",
            "Ride height change at the front left (solid) and rear right (dashed) corners",
            &["ride_height_fl", "ride_height_rr"][..],
        ),
        (
            "lap-pitch-roll",
            "Pitch (solid) and roll (dashed)",
            &["pitch", "roll"][..],
        ),
        (
            "lap-heave-warp",
            "Heave (solid) and stroke warp (dashed)",
            &["heave", "warp"][..],
        ),
    ] {
        let mut series = Vec::new();
        for (c, r) in runs.iter().enumerate() {
            for (k, name) in outs.iter().enumerate() {
                let s = SHOWN.iter().find(|s| s.0 == *name).expect("shown");
                let i = index(name);
                series.push(Series {
                    label: format!("{} — {}", s.1, r.control.label()),
                    x: r.t.clone(),
                    y: r.y.row(i).iter().map(|v| v * s.2).collect(),
                    style: LineStyle {
                        colour: Some(c),
                        dashed: k == 1,
                        ..LineStyle::default()
                    },
                });
            }
        }
        let unit = SHOWN.iter().find(|s| s.0 == outs[0]).map_or("", |s| s.3);
        let chart = LineChart {
            title: title.into(),
            x_label: "time (s)".into(),
            y_label: if unit == "mm" {
                "change from static (mm)".into()
            } else {
                "angle (deg)".into()
            },
            series,
            size: (1100, 520),
            ..LineChart::default()
        };
        let svg = write_line(&out, stem, &chart)?;
        figures.push(Figure::new(
            stem,
            &svg,
            format!("{title}: passive, feedback alone, feedback and feedforward."),
        ));
    }
    let files = [
        FileLink::new(
            "lap.csv",
            "every sample: time, a_x, a_y, then each run's outputs and forces, each column named with its unit and run",
        ),
        FileLink::new(
            "lap.json",
            "the lap, the car and each run's peak of every output and force",
        ),
    ];
    let html = crate::html::render(&LapPage {
        car,
        lap: &lap.name,
        duration: format!("{:.2}", lap.duration()),
        step_ms: format!("{}", h * 1e3),
        design,
        passive_unstable: !runs.iter().any(|r| r.control == LapControl::Passive),
        columns,
        rows,
        figures,
        files: &files,
    });
    out.write("lap.html", &html).map_err(|e| io(&out.path("lap.html"), e))?;
    out.commit().map_err(|e| io(dest, e))
}
