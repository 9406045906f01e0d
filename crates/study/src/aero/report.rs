//! The pages of `rideheight aero show|trim|stability|porpoise --out DIR`: one self-contained
//! HTML page each (`aero.html` template: figures inline as SVG, every axis and column with its
//! name and unit), the JSON the command prints, a CSV of the main table, and every figure as
//! SVG and PNG, written atomically ([`crate::output::OutputDir`]).

use super::contour::{ContourChart, write_contour};
use super::porpoise::{MapCell, SweepStep, Trace};
use super::stability::StabilityCurve;
use super::trim::TrimSweep;
use crate::StudyError;
use crate::figures::{
    ColourBar, LineChart, LineStyle, Marker, PointGroup, Ramp, RefLine, ScatterChart, Series, write_line, write_scatter,
};
use crate::html::{self, Figure, FileLink};
use crate::io_error as io;
use crate::output::OutputDir;
use rideheight_vehicle::aero::{FlowState, GroundEffectCar};
use std::path::{Path, PathBuf};

/// A table of a page.
pub(crate) struct Table {
    pub(crate) caption: String,
    pub(crate) header: Vec<String>,
    pub(crate) rows: Vec<Vec<String>>,
}

#[derive(askama::Template)]
#[template(path = "aero.html")]
pub(crate) struct AeroPage<'a> {
    pub(crate) command: &'a str,
    pub(crate) heading: &'a str,
    pub(crate) car: &'a str,
    pub(crate) map: String,
    pub(crate) intro: Vec<String>,
    pub(crate) warnings: Vec<String>,
    /// `(name, value, unit, what)`.
    pub(crate) summary: Vec<(String, String, String, String)>,
    pub(crate) figures: Vec<Figure>,
    pub(crate) tables: Vec<Table>,
    pub(crate) files: Vec<FileLink>,
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("none in range".into(), |x| html::fixed(x, digits))
}

/// The map sampled on a grid at speed `v`: `(h_f axis, h_r axis, front, rear)` (m, N).
pub fn map_grid(car: &GroundEffectCar, v: f64, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let (rf, rr) = car.map.grid_range().unwrap_or_else(|| {
        let top = car.static_ride_height[0].max(car.static_ride_height[1]) * 1.6;
        ([0.0, top.max(0.06)], [0.0, top.max(0.06)])
    });
    let ax = |r: [f64; 2]| {
        (0..n)
            .map(|i| r[0] + (r[1] - r[0]) * i as f64 / (n - 1) as f64)
            .collect::<Vec<_>>()
    };
    let (x, y) = (ax(rf), ax(rr));
    let mut f = Vec::with_capacity(n * n);
    let mut r = Vec::with_capacity(n * n);
    for &a in &x {
        for &b in &y {
            let s = car.map.sample([a, b], v, car.air_density, FlowState::Attached);
            f.push(s.force[0]);
            r.push(s.force[1]);
        }
    }
    (x, y, f, r)
}

fn contour(
    title: &str,
    z_label: &str,
    x: &[f64],
    y: &[f64],
    z: Vec<f64>,
    overlay: Vec<(String, Vec<(f64, f64)>)>,
) -> ContourChart {
    ContourChart {
        title: title.into(),
        x_label: "front ride height h_f (mm)".into(),
        y_label: "rear ride height h_r (mm)".into(),
        z_label: z_label.into(),
        x: x.iter().map(|v| v * 1e3).collect(),
        y: y.iter().map(|v| v * 1e3).collect(),
        z,
        levels: 9,
        overlay,
        note: None,
    }
}

pub(crate) fn page_files(extra: &[(&str, &str)], figs: &[Figure]) -> Vec<FileLink> {
    let mut v: Vec<FileLink> = extra.iter().map(|(n, w)| FileLink::new(*n, *w)).collect();
    for f in figs {
        v.push(FileLink::new(format!("{}.svg", f.id), "figure (SVG)"));
        v.push(FileLink::new(format!("{}.png", f.id), "figure (PNG)"));
    }
    v
}

pub(crate) fn finish(
    out: OutputDir,
    name: &str,
    page: AeroPage<'_>,
    json: &serde_json::Value,
    csv: Option<String>,
    dest: &Path,
) -> Result<PathBuf, StudyError> {
    out.write(
        &format!("{name}.json"),
        &serde_json::to_string_pretty(json).expect("serializable"),
    )
    .map_err(|e| io(&out.path(&format!("{name}.json")), e))?;
    if let Some(c) = csv {
        out.write(&format!("{name}.csv"), &c)
            .map_err(|e| io(&out.path(&format!("{name}.csv")), e))?;
    }
    out.write(&format!("{name}.html"), &html::render(&page))
        .map_err(|e| io(&out.path(&format!("{name}.html")), e))?;
    out.commit().map_err(|e| io(dest, e))
}

/// `aero show --out DIR`: the map as contours at the car's reference speed and the floor's
/// curve over the c.p. ride height.
pub fn write_show(car: &GroundEffectCar, json: &serde_json::Value, dest: &Path) -> Result<PathBuf, StudyError> {
    write_show_noted(car, json, dest, &[])
}

/// [`write_show`] with `notes` shown at the top of the page (what the page's car is).
pub fn write_show_noted(
    car: &GroundEffectCar,
    json: &serde_json::Value,
    dest: &Path,
    notes: &[String],
) -> Result<PathBuf, StudyError> {
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let v = car.map.reference().speed;
    let (x, y, f, r) = map_grid(car, v, 61);
    let mut figures = Vec::new();
    let stat = vec![(
        "static ride heights at rest".to_string(),
        vec![(car.static_ride_height[0] * 1e3, car.static_ride_height[1] * 1e3)],
    )];
    for (stem, name, z) in [("map-front", "front", f), ("map-rear", "rear", r)] {
        let c = contour(
            &format!("{name} downforce at {v:.1} m/s"),
            &format!("{name} downforce (N)"),
            &x,
            &y,
            z,
            stat.clone(),
        );
        let svg = write_contour(&out, stem, &c)?;
        figures.push(Figure::new(stem, &svg, format!("Downforce at the {name} axle over front and rear ride height at the map's reference speed, {v:.2} m/s (colour; white lines: 9 evenly spaced levels); the dot: the static ride heights at rest.")));
    }
    // The curve over the c.p. ride height along the static rake.
    let rake = car.static_ride_height[1] - car.static_ride_height[0];
    let hs: Vec<f64> = (0..=200).map(|i| i as f64 * 0.0004).collect();
    let curve = |flow: FlowState| -> Vec<f64> {
        hs.iter()
            .map(|&h| {
                // h_f, h_r with h_cp = h at the static rake.
                let l = car.car.wheelbase();
                let hf = h - rake * car.car.p_f / l;
                let s = car.map.sample([hf, hf + rake], v, car.air_density, flow);
                (s.force[0] + s.force[1]) / 1e3
            })
            .collect()
    };
    let mut series = vec![Series::new(
        "attached flow",
        hs.iter().map(|h| h * 1e3).collect(),
        curve(FlowState::Attached),
    )];
    if car.map.has_stall() {
        series.push(
            Series::new(
                "stalled flow",
                hs.iter().map(|h| h * 1e3).collect(),
                curve(FlowState::Stalled),
            )
            .styled(LineStyle {
                dashed: true,
                ..LineStyle::default()
            }),
        );
    }
    let mut v_lines = vec![RefLine {
        at: car.h_cp(car.static_ride_height) * 1e3,
        label: "at rest".into(),
        colour: None,
    }];
    if let rideheight_vehicle::aero::AeroMap::Floor(fl) = &car.map {
        v_lines.push(RefLine {
            at: fl.critical_height * 1e3,
            label: "critical".into(),
            colour: Some(2),
        });
        if fl.stall_loss > 0.0 {
            v_lines.push(RefLine {
                at: fl.stall_height * 1e3,
                label: "stall".into(),
                colour: Some(3),
            });
            v_lines.push(RefLine {
                at: fl.reattach_height * 1e3,
                label: "reattach".into(),
                colour: Some(4),
            });
        }
    }
    let chart = LineChart {
        title: format!("total downforce against c.p. ride height at {v:.1} m/s (static rake)"),
        x_label: "c.p. ride height h_cp (mm)".into(),
        y_label: "total downforce (kN)".into(),
        series,
        v_lines,
        ..LineChart::default()
    };
    let svg = write_line(&out, "map-curve", &chart)?;
    figures.push(Figure::new("map-curve", &svg, "Total downforce along the static rake against the c.p. ride height: the attached branch and, with stall, the stalled branch of the hysteresis."));
    let files = page_files(
        &[
            ("aero-show.json", "the car and the map (SI units)"),
            (
                "aero-show.csv",
                "the map sampled on a 61 × 61 grid (mm, N), a map file that --map reads back",
            ),
        ],
        &figures,
    );
    // A map file in the format of `rideheight_vehicle::aero::grid` (`--map` reads it back).
    let mut csv = format!(
        "# rideheight aero map: {} sampled on 61 x 61 ride heights\n# reference_speed = {v:?} m/s\n# air_density = {:?} kg/m^3\nride_height_front (mm),ride_height_rear (mm),downforce_front (N),downforce_rear (N)\n",
        car.map.describe(),
        car.map.reference().density
    );
    let (_, _, f, r) = map_grid(car, v, 61);
    for (i, a) in x.iter().enumerate() {
        for (j, b) in y.iter().enumerate() {
            csv.push_str(&format!(
                "{},{},{},{}\n",
                a * 1e3,
                b * 1e3,
                f[i * 61 + j],
                r[i * 61 + j]
            ));
        }
    }
    let page = AeroPage {
        command: "show",
        heading: "The aero map",
        car: &car.car.name,
        map: car.map.describe(),
        intro: vec![format!(
            "Downforce at the front and rear axle over the ride heights at the axles (from the mean track plane), at the reference speed {v:.2} m/s and density {:.4} kg/m³; at another speed it scales with the dynamic pressure ρV². {}",
            car.map.reference().density,
            car.sources().unwrap_or("")
        )],
        warnings: notes.to_vec(),
        summary: vec![
            (
                "static_ride_height_front".into(),
                html::fixed(car.static_ride_height[0] * 1e3, 2),
                "mm".into(),
                "at rest, at the front axle".into(),
            ),
            (
                "static_ride_height_rear".into(),
                html::fixed(car.static_ride_height[1] * 1e3, 2),
                "mm".into(),
                "at rest, at the rear axle".into(),
            ),
            (
                "reference_speed".into(),
                html::fixed(v, 3),
                "m/s".into(),
                "the speed the map's values hold at".into(),
            ),
        ],
        figures,
        tables: Vec::new(),
        files,
    };
    finish(out, "aero-show", page, json, Some(csv), dest)
}

/// `aero trim --out DIR`: ride heights and downforce against speed, the trim path on the map.
pub fn write_trim(
    car: &GroundEffectCar,
    sw: &TrimSweep,
    held: Option<&super::trim::HeldSweep>,
    json: &serde_json::Value,
    dest: &Path,
) -> Result<PathBuf, StudyError> {
    write_trim_rows(car, &TrimRows::from(sw), held, json, dest, &[])
}

/// One speed of a trim page, from either car's sweep.
#[derive(Clone, Debug)]
pub struct TrimRow {
    /// Speed (m/s).
    pub speed: f64,
    /// Front axle ride height (m).
    pub ride_height_front: f64,
    /// Rear axle ride height (m).
    pub ride_height_rear: f64,
    /// c.p. ride height (m).
    pub ride_height_cp: f64,
    /// Front downforce (N).
    pub downforce_front: f64,
    /// Rear downforce (N).
    pub downforce_rear: f64,
    /// Flow state.
    pub flow: FlowState,
    /// Whether a steady flow exists.
    pub flow_consistent: bool,
    /// Whether the floor touches the track.
    pub floor_contact: bool,
    /// `det K_s`.
    pub static_stiffness_det: f64,
}

/// A trim page's rows and speeds, from either car's sweep.
#[derive(Clone, Debug)]
pub struct TrimRows {
    /// The rows, in speed order.
    pub points: Vec<TrimRow>,
    /// Bottoming speed (m/s).
    pub bottoming_speed: Option<f64>,
    /// Divergence speed (m/s).
    pub divergence_speed: Option<f64>,
    /// Why the sweep stopped, if it did.
    pub stopped: Option<String>,
}

/// The rows of a sweep whose points have the fields of [`TrimRow`] (either car's).
macro_rules! trim_rows {
    ($sw:expr) => {
        TrimRows {
            points: $sw
                .points
                .iter()
                .map(|p| TrimRow {
                    speed: p.speed,
                    ride_height_front: p.ride_height_front,
                    ride_height_rear: p.ride_height_rear,
                    ride_height_cp: p.ride_height_cp,
                    downforce_front: p.downforce_front,
                    downforce_rear: p.downforce_rear,
                    flow: p.flow,
                    flow_consistent: p.flow_consistent,
                    floor_contact: p.floor_contact,
                    static_stiffness_det: p.static_stiffness_det,
                })
                .collect(),
            bottoming_speed: $sw.bottoming_speed,
            divergence_speed: $sw.divergence_speed,
            stopped: $sw.stopped.clone(),
        }
    };
}

impl From<&TrimSweep> for TrimRows {
    fn from(sw: &TrimSweep) -> Self {
        trim_rows!(sw)
    }
}

impl From<&super::fullcar::FullTrimSweep> for TrimRows {
    fn from(sw: &super::fullcar::FullTrimSweep) -> Self {
        trim_rows!(sw)
    }
}

/// [`write_trim`] of the rows `sw` (either car's), with `notes` at the top of the page.
pub fn write_trim_rows(
    car: &GroundEffectCar,
    sw: &TrimRows,
    held: Option<&super::trim::HeldSweep>,
    json: &serde_json::Value,
    dest: &Path,
    notes: &[String],
) -> Result<PathBuf, StudyError> {
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let sp: Vec<f64> = sw.points.iter().map(|p| p.speed).collect();
    let mm = |f: &dyn Fn(&TrimRow) -> f64| sw.points.iter().map(|p| f(p) * 1e3).collect::<Vec<_>>();
    let mut v_lines = Vec::new();
    if let Some(b) = sw.bottoming_speed {
        v_lines.push(RefLine {
            at: b,
            label: "bottoming".into(),
            colour: Some(3),
        });
    }
    if let Some(d) = sw.divergence_speed {
        v_lines.push(RefLine {
            at: d,
            label: "divergence".into(),
            colour: Some(4),
        });
    }
    let rh = LineChart {
        title: "trim ride heights against speed".into(),
        x_label: "speed V (m/s)".into(),
        y_label: "ride height (mm)".into(),
        series: vec![
            Series::new("front axle h_f", sp.clone(), mm(&|p| p.ride_height_front)),
            Series::new("rear axle h_r", sp.clone(), mm(&|p| p.ride_height_rear)),
            Series::new("centre of pressure h_cp", sp.clone(), mm(&|p| p.ride_height_cp)),
        ],
        h_lines: vec![RefLine {
            at: 0.0,
            label: "track".into(),
            colour: None,
        }],
        v_lines: v_lines.clone(),
        ..LineChart::default()
    };
    let df = LineChart {
        title: "trim downforce against speed".into(),
        x_label: "speed V (m/s)".into(),
        y_label: "downforce (kN)".into(),
        series: vec![
            Series::new(
                "front",
                sp.clone(),
                sw.points.iter().map(|p| p.downforce_front / 1e3).collect(),
            ),
            Series::new(
                "rear",
                sp.clone(),
                sw.points.iter().map(|p| p.downforce_rear / 1e3).collect(),
            ),
        ],
        v_lines,
        ..LineChart::default()
    };
    let mut figures = vec![
        Figure::new(
            "trim-ride-heights",
            &write_line(&out, "trim-ride-heights", &rh)?,
            "Ride heights at the static equilibrium against speed (continuation from rest).",
        ),
        Figure::new(
            "trim-downforce",
            &write_line(&out, "trim-downforce", &df)?,
            "Downforce at the axles at the static equilibrium against speed.",
        ),
    ];
    let v_ref = car.map.reference().speed;
    let (x, y, f, r) = map_grid(car, v_ref, 61);
    let total: Vec<f64> = f.iter().zip(&r).map(|(a, b)| (a + b) / 1e3).collect();
    let path: Vec<(f64, f64)> = sw
        .points
        .iter()
        .map(|p| (p.ride_height_front * 1e3, p.ride_height_rear * 1e3))
        .collect();
    let c = contour(
        &format!("the trim path on the map (total downforce at {v_ref:.1} m/s)"),
        "total downforce at the reference speed (kN)",
        &x,
        &y,
        total,
        vec![("trim over speed (dots: the speeds of the table)".into(), path)],
    );
    figures.push(Figure::new("trim-path", &write_contour(&out, "trim-path", &c)?, "The trim path over speed drawn on the map's total downforce at its reference speed (the contours' shape is the same at every speed; the values scale with V²)."));
    let mut summary_held = Vec::new();
    if let Some(h) = held {
        let hs: Vec<f64> = h.points.iter().map(|p| p.speed).collect();
        let mut h_lines = Vec::new();
        for (k, lim) in car.car.force_limit.iter().enumerate() {
            if let Some(l) = lim {
                h_lines.push(RefLine {
                    at: -l / 1e3,
                    label: format!("{} force limit", ["front", "rear"][k]),
                    colour: Some(k),
                });
            }
        }
        let fc = LineChart {
            title: format!(
                "actuator forces holding the ride heights {:.1} mm, {:.1} mm",
                h.set_point[0] * 1e3,
                h.set_point[1] * 1e3
            ),
            x_label: "speed V (m/s)".into(),
            y_label: "actuator force (kN; negative holds the chassis up)".into(),
            series: vec![
                Series::new(
                    "front",
                    hs.clone(),
                    h.points.iter().map(|p| p.actuator_force_front / 1e3).collect(),
                ),
                Series::new(
                    "rear",
                    hs.clone(),
                    h.points.iter().map(|p| p.actuator_force_rear / 1e3).collect(),
                ),
            ],
            h_lines,
            v_lines: h
                .hold_limit_speed
                .iter()
                .map(|&v| RefLine {
                    at: v,
                    label: "limit reached".into(),
                    colour: Some(3),
                })
                .collect(),
            ..LineChart::default()
        };
        figures.push(Figure::new("trim-held-forces", &write_line(&out, "trim-held-forces", &fc)?, "The active car holding its ride-height set point: the static actuator forces (the feedforward from the map) against speed, up to the speed at which a force limit is reached."));
        summary_held.push((
            "hold_limit_speed".to_string(),
            opt(h.hold_limit_speed, 3),
            "m/s".to_string(),
            "lowest speed at which the force limits cannot hold the set point".to_string(),
        ));
    }
    let header = [
        "speed (m/s)",
        "h_f (mm)",
        "h_r (mm)",
        "h_cp (mm)",
        "D_f (N)",
        "D_r (N)",
        "flow",
        "floor contact",
        "det K_s sign",
    ]
    .map(String::from)
    .to_vec();
    let rows: Vec<Vec<String>> = sw
        .points
        .iter()
        .map(|p| {
            vec![
                html::fixed(p.speed, 2),
                html::fixed(p.ride_height_front * 1e3, 3),
                html::fixed(p.ride_height_rear * 1e3, 3),
                html::fixed(p.ride_height_cp * 1e3, 3),
                html::fixed(p.downforce_front, 1),
                html::fixed(p.downforce_rear, 1),
                format!(
                    "{:?}{}",
                    p.flow,
                    if p.flow_consistent { "" } else { " (no steady flow)" }
                )
                .to_lowercase(),
                if p.floor_contact { "yes".into() } else { "no".into() },
                if p.static_stiffness_det > 0.0 {
                    "+".into()
                } else {
                    "−".into()
                },
            ]
        })
        .collect();
    let mut csv = String::from(
        "speed (m/s),ride_height_front (m),ride_height_rear (m),ride_height_cp (m),downforce_front (N),downforce_rear (N),flow,floor_contact,static_stiffness_det\n",
    );
    for p in &sw.points {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{:?},{},{:e}\n",
            p.speed,
            p.ride_height_front,
            p.ride_height_rear,
            p.ride_height_cp,
            p.downforce_front,
            p.downforce_rear,
            p.flow,
            p.floor_contact,
            p.static_stiffness_det
        ));
    }
    let files = page_files(
        &[
            (
                "aero-trim.json",
                "per speed: ride heights, downforce (SI); bottoming and divergence speeds",
            ),
            ("aero-trim.csv", "the table below (SI)"),
        ],
        &figures,
    );
    let page = AeroPage {
        command: "trim",
        heading: "Trim over speed",
        car: &car.car.name,
        map: car.map.describe(),
        intro: vec!["The static equilibrium at each speed: springs, bump stops, tyres, floor contact and the map's downforce in balance, found by Newton's method with a line search, continued in speed from rest. Bottoming: the lowest ride height reaches the track. Divergence: the determinant of the static stiffness crosses zero (the aero stiffness overcomes the springs).".into()],
        warnings: notes.iter().chain(&sw.stopped).cloned().collect(),
        summary: vec![
            ("bottoming_speed".into(), opt(sw.bottoming_speed, 3), "m/s".into(), "lowest speed at which no equilibrium clears the ground".into()),
            ("divergence_speed".into(), opt(sw.divergence_speed, 3), "m/s".into(), "speed at which the static stiffness's determinant crosses zero".into()),
        ]
        .into_iter()
        .chain(summary_held)
        .collect(),
        figures,
        tables: vec![Table { caption: "Trim at each speed".into(), header, rows }],
        files,
    };
    finish(out, "aero-trim", page, json, Some(csv), dest)
}

fn crossing_rows(c: &StabilityCurve) -> Vec<(String, String, String, String)> {
    let mut v = vec![
        (
            format!("{}: divergence_speed", c.label),
            opt(c.divergence_speed(), 3),
            "m/s".into(),
            "a real eigenvalue crosses zero".into(),
        ),
        (
            format!("{}: hopf_speed", c.label),
            opt(c.hopf_speed(), 3),
            "m/s".into(),
            "a complex pair crosses the imaginary axis".into(),
        ),
        (
            format!("{}: hopf_frequency", c.label),
            opt(c.hopf_frequency(), 3),
            "Hz".into(),
            "frequency of the crossing pair".into(),
        ),
    ];
    if let Some(h) = &c.hopf {
        v.push((
            format!("{}: Hopf mode", c.label),
            h.mode.name.clone(),
            "".into(),
            format!(
                "heave {:.0} %, pitch {:.0} % (pitch at the axles, phase {:.0}° to heave)",
                h.mode.heave * 100.0,
                h.mode.pitch * 100.0,
                h.mode.pitch_phase.to_degrees()
            ),
        ));
    }
    if c.unstable_at_lowest_speed {
        v.push((
            format!("{}: unstable at the lowest speed", c.label),
            "yes".into(),
            "".into(),
            "no crossing can be located below the range".into(),
        ));
    }
    v
}

/// What the active car's controller is, from the command's JSON (`active.controller`).
fn controller_text(json: &serde_json::Value) -> String {
    if json["active"]["controller"] == "lqg" {
        let sensors: Vec<&str> = json["active"]["lqg"]["sensors"]
            .as_array()
            .map(|a| a.iter().filter_map(|s| s.as_str()).collect())
            .unwrap_or_default();
        format!(
            "the active car with an LQG designed at one speed: the regulator on the lagged model (it feeds back the lagged downforce) and a steady-state Kalman filter that estimates the car's states, the lagged downforce and the road from the sensors {} (noise per the car file, as white noise at 1 kHz), fixed, and where scheduled interpolated in speed",
            sensors.join(", ")
        )
    } else {
        "the active car with an LQR designed at one speed and its gains kept fixed".into()
    }
}

/// `aero stability --out DIR`: eigenvalues against speed, spectral abscissa, crossings.
pub fn write_stability(
    car: &GroundEffectCar,
    curves: &[&StabilityCurve],
    json: &serde_json::Value,
    dest: &Path,
) -> Result<PathBuf, StudyError> {
    write_stability_noted(car, curves, json, dest, &[])
}

/// [`write_stability`] with `notes` shown at the top of the page.
pub fn write_stability_noted(
    car: &GroundEffectCar,
    curves: &[&StabilityCurve],
    json: &serde_json::Value,
    dest: &Path,
    notes: &[String],
) -> Result<PathBuf, StudyError> {
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let (lo, hi) = curves
        .iter()
        .flat_map(|c| c.speeds.iter().map(|s| s.speed))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| (a.0.min(v), a.1.max(v)));
    let ramps = [Ramp::Viridis, Ramp::Oranges, Ramp::Greens];
    let markers = [Marker::Circle, Marker::Triangle, Marker::Square];
    let groups: Vec<PointGroup> = curves
        .iter()
        .enumerate()
        .map(|(k, c)| PointGroup {
            label: format!("{}, coloured by speed", c.label),
            points: c
                .speeds
                .iter()
                .flat_map(|s| {
                    s.eigenvalues
                        .iter()
                        .filter(|e| e[1] >= 0.0 && e[0] > -60.0 && e[1] < 120.0)
                        .map(move |e| (e[0], e[1], (s.speed - lo) / (hi - lo).max(1e-12)))
                })
                .collect(),
            ramp: ramps[k % 3],
            marker: markers[k % 3],
            ..PointGroup::default()
        })
        .collect();
    let ticks: Vec<(f64, String)> = (0..=4)
        .map(|k| (k as f64 / 4.0, html::fixed(lo + (hi - lo) * k as f64 / 4.0, 0)))
        .collect();
    let marked: Vec<(String, Vec<(f64, f64)>)> = curves
        .iter()
        .filter_map(|c| {
            c.hopf.as_ref().map(|h| {
                (
                    format!("{}: Hopf crossing at {:.2} m/s", c.label, h.speed),
                    vec![(h.eigenvalue[0], h.eigenvalue[1])],
                )
            })
        })
        .collect();
    let sc = ScatterChart {
        title: "eigenvalues of the linearised car against speed".into(),
        x_label: "Re λ (1/s)".into(),
        y_label: "Im λ (rad/s)".into(),
        groups,
        marked,
        colour_bars: curves
            .iter()
            .enumerate()
            .map(|(k, c)| ColourBar {
                label: format!("speed (m/s), {}", c.label),
                ramp: ramps[k % 3],
                ticks: ticks.clone(),
            })
            .collect(),
        colour_note: "colour: speed".into(),
        size: (1100, 620),
        ..ScatterChart::default()
    };
    let mut figures = vec![Figure::new(
        "stability-eigenvalues",
        &write_scatter(&out, "stability-eigenvalues", &sc)?,
        "Eigenvalues with Im λ ≥ 0 (the chassis, lag and actuator modes; Re λ > −60 1/s, Im λ < 120 rad/s: the tyre hop at ±165 rad/s is off the chart), one dot per eigenvalue and speed, coloured by speed.",
    )];
    let mut h_lines = vec![RefLine {
        at: 0.0,
        label: "stability boundary".into(),
        colour: None,
    }];
    h_lines.truncate(1);
    let v_lines: Vec<RefLine> = curves
        .iter()
        .enumerate()
        .flat_map(|(k, c)| {
            c.hopf
                .iter()
                .map(move |h| RefLine {
                    at: h.speed,
                    label: format!("Hopf ({})", c.label),
                    colour: Some(k),
                })
                .chain(c.divergence.iter().map(move |d| RefLine {
                    at: d.speed,
                    label: format!("divergence ({})", c.label),
                    colour: Some(k),
                }))
        })
        .collect();
    let ab = LineChart {
        title: "largest real part of the eigenvalues against speed".into(),
        x_label: "speed V (m/s)".into(),
        y_label: "max Re λ (1/s)".into(),
        series: curves
            .iter()
            .map(|c| {
                Series::new(
                    c.label.clone(),
                    c.speeds.iter().map(|s| s.speed).collect(),
                    c.speeds.iter().map(|s| s.spectral_abscissa).collect(),
                )
            })
            .collect(),
        h_lines,
        v_lines,
        ..LineChart::default()
    };
    figures.push(Figure::new("stability-abscissa", &write_line(&out, "stability-abscissa", &ab)?, "The spectral abscissa (the largest real part of the eigenvalues): the car is asymptotically stable where it is below zero."));
    let mut header = vec!["speed (m/s)".to_string()];
    for c in curves {
        header.push(format!("{}: max Re λ (1/s)", c.label));
        header.push(format!("{}: least damped chassis pair (rad/s)", c.label));
    }
    let rows: Vec<Vec<String>> = (0..curves[0].speeds.len())
        .map(|i| {
            let mut r = vec![html::fixed(curves[0].speeds[i].speed, 2)];
            for c in curves {
                let s = &c.speeds[i];
                r.push(html::fixed(s.spectral_abscissa, 4));
                let pair = s
                    .eigenvalues
                    .iter()
                    .filter(|e| e[1] > 1e-6 && e[1] < 120.0)
                    .max_by(|a, b| a[0].total_cmp(&b[0]))
                    .map_or("—".into(), |e| {
                        format!("{} ± {}i", html::fixed(e[0], 3), html::fixed(e[1], 2))
                    });
                r.push(pair);
            }
            r
        })
        .collect();
    let mut csv = String::from("configuration,speed (m/s),re (1/s),im (rad/s)\n");
    for c in curves {
        for s in &c.speeds {
            for e in &s.eigenvalues {
                csv.push_str(&format!("{},{},{},{}\n", c.label, s.speed, e[0], e[1]));
            }
        }
    }
    let files = page_files(
        &[
            (
                "aero-stability.json",
                "divergence and Hopf speeds, Hopf frequency and mode, eigenvalues per speed (SI)",
            ),
            ("aero-stability.csv", "every eigenvalue at every speed"),
        ],
        &figures,
    );
    let page = AeroPage {
        command: "stability",
        heading: "Stability against speed",
        car: &car.car.name,
        map: car.map.describe(),
        intro: vec![format!(
            "The car linearised at its trim at each speed (the map's stiffness matrix, which the moving centre of pressure makes non-symmetric, and the aero lag as two states); {}. Divergence: a real eigenvalue crosses zero; Hopf: a complex pair crosses the imaginary axis, located by bisection to 1e-9 in speed, with its mode shape from the eigenvector (inverse iteration).",
            controller_text(json)
        )],
        warnings: notes.to_vec(),
        summary: curves.iter().flat_map(|c| crossing_rows(c)).collect(),
        figures,
        tables: vec![Table {
            caption: "At each speed".into(),
            header,
            rows,
        }],
        files,
    };
    finish(out, "aero-stability", page, json, Some(csv), dest)
}

/// What `aero porpoise` computed, for its page.
pub struct PorpoiseResults<'a> {
    /// Speed of the time traces (m/s).
    pub speed: f64,
    /// Time traces `(label, trace)`.
    pub traces: Vec<(String, &'a Trace)>,
    /// Bifurcation sweeps `(label, steps)`.
    pub sweeps: Vec<(String, &'a [SweepStep])>,
    /// The porpoising map, if computed, and its second axis.
    pub map: Option<(&'a [MapCell], super::porpoise::MapAxis)>,
    /// Speed ramps `(label, run)`.
    pub ramps: Vec<(String, &'a super::porpoise::RampRun)>,
    /// Summary rows.
    pub summary: Vec<(String, String, String, String)>,
}

/// `aero porpoise --out DIR`: time traces, the bifurcation diagram, the porpoising map.
pub fn write_porpoise(
    car: &GroundEffectCar,
    r: &PorpoiseResults<'_>,
    json: &serde_json::Value,
    dest: &Path,
) -> Result<PathBuf, StudyError> {
    write_porpoise_noted(car, r, json, dest, &[])
}

/// [`write_porpoise`] with `notes` shown at the top of the page.
pub fn write_porpoise_noted(
    car: &GroundEffectCar,
    r: &PorpoiseResults<'_>,
    json: &serde_json::Value,
    dest: &Path,
    notes: &[String],
) -> Result<PathBuf, StudyError> {
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let tr = LineChart {
        title: format!("c.p. ride height after a 1 mm heave kick at {:.1} m/s", r.speed),
        x_label: "time t (s)".into(),
        y_label: "c.p. ride height h_cp (mm)".into(),
        series: r
            .traces
            .iter()
            .map(|(l, t)| Series::new(l.clone(), t.t.clone(), t.h_cp.iter().map(|v| v * 1e3).collect()))
            .collect(),
        h_lines: vec![RefLine {
            at: 0.0,
            label: "track".into(),
            colour: None,
        }],
        ..LineChart::default()
    };
    let mut figures = vec![Figure::new(
        "porpoise-trace",
        &write_line(&out, "porpoise-trace", &tr)?,
        "The non-linear car on its map from its trim perturbed by 1 mm of heave: passive and active.",
    )];
    let spectra: Vec<Series> = r
        .traces
        .iter()
        .map(|(l, t)| {
            let sp = super::porpoise::amplitude_spectrum(&t.t, &t.h_cp, 20.0, 400);
            Series::new(
                l.clone(),
                sp.iter().map(|p| p.0).collect(),
                sp.iter().map(|p| (p.1 * 1e3).max(1e-9)).collect(),
            )
        })
        .collect();
    let spc = LineChart {
        title: format!(
            "amplitude spectrum of the c.p. ride height at {:.1} m/s (second half of the run)",
            r.speed
        ),
        x_label: "frequency f (Hz)".into(),
        y_label: "amplitude of h_cp (mm)".into(),
        series: spectra,
        log_y: true,
        ..LineChart::default()
    };
    figures.push(Figure::new("porpoise-spectrum", &write_line(&out, "porpoise-spectrum", &spc)?, "One-sided amplitude spectrum (direct summation at 400 frequencies up to 20 Hz) of the traces above over their second half, mean removed: a limit cycle shows as a line at its frequency and harmonics."));
    if !r.ramps.is_empty() {
        let series: Vec<Series> = r
            .ramps
            .iter()
            .enumerate()
            .map(|(k, (l, run))| {
                Series::new(
                    l.clone(),
                    run.envelope.iter().map(|p| p.0).collect(),
                    run.envelope.iter().map(|p| p.1 * 1e3).collect(),
                )
                .styled(LineStyle {
                    colour: Some(k / 2),
                    dashed: k % 2 == 1,
                    ..LineStyle::default()
                })
            })
            .collect();
        let rc = LineChart {
            title: "continuous speed ramps: oscillation against speed".into(),
            x_label: "speed V (m/s)".into(),
            y_label: "peak-to-peak h_cp per 0.5 s (mm)".into(),
            series,
            ..LineChart::default()
        };
        figures.push(Figure::new("porpoise-ramp", &write_line(&out, "porpoise-ramp", &rc)?, "The car driven through a continuous speed ramp, up (solid) and down (dashed): the peak-to-peak c.p. ride height over consecutive half seconds against the mean speed in each."));
    }
    let mut series = Vec::new();
    for (k, (label, steps)) in r.sweeps.iter().enumerate() {
        for dir in ["up", "down"] {
            let s: Vec<&SweepStep> = steps.iter().filter(|s| s.direction == dir).collect();
            let mut pts: Vec<(f64, f64)> = s
                .iter()
                .map(|s| (s.result.speed, s.result.late_peak_to_peak * 1e3))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            series.push(
                Series::new(
                    format!("{label}, speed {dir}"),
                    pts.iter().map(|p| p.0).collect(),
                    pts.iter().map(|p| p.1).collect(),
                )
                .styled(LineStyle {
                    colour: Some(k),
                    dashed: dir == "down",
                    ..LineStyle::default()
                }),
            );
        }
    }
    if !series.is_empty() {
        let bif = LineChart {
            title: "bifurcation diagram: oscillation amplitude against speed, stepped up then down".into(),
            x_label: "speed V (m/s)".into(),
            y_label: "peak-to-peak h_cp at the end of each dwell (mm)".into(),
            series,
            ..LineChart::default()
        };
        figures.push(Figure::new("porpoise-bifurcation", &write_line(&out, "porpoise-bifurcation", &bif)?, "Peak-to-peak c.p. ride height at the end of each dwell, the speed stepped up (solid) and then down (dashed), each dwell continuing from the last: where the two differ, the car's state depends on its history (hysteresis)."));
    }
    if let Some((cells, axis)) = r.map {
        let spring = axis == super::porpoise::MapAxis::Spring;
        let yval = |c: &MapCell| {
            if spring {
                c.spring_factor
            } else {
                c.static_ride_height_cp
            }
        };
        let mut sp: Vec<f64> = cells.iter().map(|c| c.speed).collect();
        sp.sort_by(f64::total_cmp);
        sp.dedup();
        let mut hs: Vec<f64> = cells.iter().map(yval).collect();
        hs.sort_by(f64::total_cmp);
        hs.dedup();
        for (stem, name, pick) in [
            (
                "porpoise-map-passive",
                "passive",
                (|c: &MapCell| c.passive.as_ref()) as fn(&MapCell) -> Option<&super::porpoise::RunResult>,
            ),
            ("porpoise-map-active", "active", |c: &MapCell| c.active.as_ref()),
        ] {
            if cells.iter().all(|c| pick(c).is_none()) {
                continue;
            }
            let mut z = vec![f64::NAN; sp.len() * hs.len()];
            for c in cells {
                let i = sp.partition_point(|&v| v < c.speed);
                let j = hs.partition_point(|&v| v < yval(c));
                z[i * hs.len() + j] = pick(c).map_or(f64::NAN, |r| r.amplitude * 1e3);
            }
            let chart = ContourChart {
                title: format!("porpoising map, {name} car: limit-cycle amplitude"),
                x_label: "speed V (m/s)".into(),
                y_label: if spring {
                    "passive springs (× the car's)".into()
                } else {
                    "static c.p. ride height at rest (mm)".into()
                },
                z_label: "peak-to-peak h_cp in the limit cycle (mm; 0: none)".into(),
                x: sp.clone(),
                y: hs.iter().map(|v| if spring { *v } else { v * 1e3 }).collect(),
                z,
                levels: 0,
                overlay: Vec::new(),
                note: None,
            };
            figures.push(Figure::new(stem, &write_contour(&out, stem, &chart)?, format!("The {name} car over speed and {} : the limit cycle's peak-to-peak c.p. ride height after the transient, 0 where a 1 mm kick decays; grey: no trim.", if spring { "the stiffness of both passive springs (one factor on both)" } else { "static ride height (both axles moved together)" })));
        }
    }
    let mut tables = Vec::new();
    for (label, steps) in &r.sweeps {
        let header = [
            "speed (m/s)",
            "direction",
            "outcome",
            "amplitude (mm)",
            "frequency (Hz)",
            "contact (%)",
            "stalled (%)",
            "saturated (%)",
        ]
        .map(String::from)
        .to_vec();
        let rows = steps
            .iter()
            .map(|s| {
                vec![
                    html::fixed(s.result.speed, 2),
                    s.direction.to_string(),
                    format!("{:?}", s.result.outcome),
                    html::fixed(s.result.amplitude * 1e3, 3),
                    html::fixed(s.result.frequency, 3),
                    html::fixed(s.result.contact_fraction * 100.0, 1),
                    html::fixed(s.result.stalled_fraction * 100.0, 1),
                    html::fixed(s.result.saturated_fraction * 100.0, 1),
                ]
            })
            .collect();
        tables.push(Table {
            caption: format!("Bifurcation sweep, {label} car"),
            header,
            rows,
        });
    }
    let mut csv = String::from(
        "configuration,direction,speed (m/s),outcome,amplitude (m),frequency (Hz),late_peak_to_peak (m),contact_fraction,stalled_fraction,saturated_fraction\n",
    );
    for (label, steps) in &r.sweeps {
        for s in steps.iter() {
            let x = &s.result;
            csv.push_str(&format!(
                "{label},{},{},{:?},{},{},{},{},{},{}\n",
                s.direction,
                x.speed,
                x.outcome,
                x.amplitude,
                x.frequency,
                x.late_peak_to_peak,
                x.contact_fraction,
                x.stalled_fraction,
                x.saturated_fraction
            ));
        }
    }
    let files = page_files(
        &[
            (
                "aero-porpoise.json",
                "per speed: amplitude, frequency (SI); the bifurcation sweeps and the map",
            ),
            ("aero-porpoise.csv", "the bifurcation sweeps"),
        ],
        &figures,
    );
    let page = AeroPage {
        command: "porpoise",
        heading: "Porpoising",
        car: &car.car.name,
        map: car.map.describe(),
        intro: vec!["The non-linear car on its map (stall with hysteresis, aero lag, bump stops, the floor's contact with the track, actuator force limits), integrated by fourth-order Runge–Kutta. A limit cycle: the peak-to-peak c.p. ride height over the last sixth of the run above 10 µm and within 3 % of the sixth before it.".into()],
        warnings: notes.to_vec(),
        summary: r.summary.clone(),
        figures,
        tables,
        files,
    };
    finish(out, "aero-porpoise", page, json, Some(csv), dest)
}

/// `aero road --out DIR`: the mean-plane and local-track models side by side.
pub fn write_road(
    car: &GroundEffectCar,
    c: &super::local_track::Comparison,
    json: &serde_json::Value,
    dest: &Path,
) -> Result<PathBuf, StudyError> {
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let mm = |e: &super::local_track::Evaluation, x: Option<f64>| {
        x.map_or(e.status.to_string(), |v| html::fixed(v * 1e3, 4))
    };
    let rows: Vec<Vec<String>> = c
        .evaluations
        .iter()
        .map(|e| {
            vec![
                e.label.clone(),
                html::sci(e.f2_norm, 4),
                mm(e, e.rms_ride_height_mean_plane),
                mm(e, e.rms_ride_height_local_track),
                e.floor_contact_probability.map_or("—".into(), |p| html::sci(p, 3)),
            ]
        })
        .collect();
    let mut csv = String::from(
        "evaluation,f2_norm (N/m),rms_ride_height_mean_plane (m),rms_ride_height_local_track (m),floor_contact_probability\n",
    );
    for e in &c.evaluations {
        let o = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:e}"));
        csv.push_str(&format!(
            "{},{:e},{},{},{}\n",
            html::csv_cell(&e.label),
            e.f2_norm,
            o(e.rms_ride_height_mean_plane),
            o(e.rms_ride_height_local_track),
            o(e.floor_contact_probability)
        ));
    }
    let page = AeroPage {
        command: "road",
        heading: "Ride height to the local track against the mean plane",
        car: &car.car.name,
        map: car.map.describe(),
        intro: vec![format!(
            "At the trim at {:.2} m/s (c.p. ride height {:.2} mm) on the random road ({}): the paper's aero spring acts on the chassis displacement from the mean track plane, so the road never reaches the chassis through the aerodynamics; a real floor feels the gap to the track under it. Each design is evaluated exactly (stationary covariance); the floor-contact probability is measured from the local track in every row.",
            c.speed,
            c.ride_height_cp * 1e3,
            c.road
        )],
        warnings: Vec::new(),
        summary: Vec::new(),
        figures: Vec::new(),
        tables: vec![Table {
            caption: "Designs and plants side by side".into(),
            header: [
                "design and plant",
                "|F2| (N/m)",
                "RMS c.p. ride height from the mean plane (mm)",
                "RMS c.p. ride height from the local track (mm)",
                "floor-contact probability",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }],
        files: page_files(
            &[
                ("aero-road.json", "the comparison (SI)"),
                ("aero-road.csv", "the table (SI)"),
            ],
            &[],
        ),
    };
    finish(out, "aero-road", page, json, Some(csv), dest)
}
