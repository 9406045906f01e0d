//! The full car's trade-off: the output weights scaled by `ρ` over a range of decades (the
//! input weight per corner kept), every design on the four-track road analysed exactly
//! ([`crate::fullcar::stationary`]); the passive car beside them where it is stable. Written
//! as CSV, JSON, Pareto plots of the RMS chassis motions against the RMS force per corner, and
//! one HTML page (the half-car's trade-off page, [`crate::tradeoff`]).

use crate::StudyError;
use crate::figures::{ColourBar, Marker, PointGroup, Ramp, ScatterChart, decade_ticks, write_scatter};
use crate::fullcar::{FullCarDesign, FullCarQuantity, design, stationary};
use crate::html::{self, Figure, FileLink};
use crate::output::OutputDir;
use crate::sweep::logspace;
use rayon::prelude::*;
use rideheight_control::{Mat, Regulator, Weights};
use rideheight_vehicle::four_tracks::FourTracks;
use rideheight_vehicle::fullcar::FullCarParams;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One design of the full car's trade-off.
#[derive(Clone, Debug, Serialize)]
pub struct FullTradeoffPoint {
    /// The scale of the output weights (`Q = ρ·Q_base`); `None` for the passive car.
    pub rho: Option<f64>,
    /// Every stationary RMS value of the design (named, with units).
    pub quantities: Vec<FullCarQuantity>,
    /// The largest RMS actuator force of the four corners (N), if every one is bounded.
    pub rms_force: Option<f64>,
}

impl FullTradeoffPoint {
    /// The RMS value named `name` (e.g. `rms_CPDP`), if bounded.
    pub fn value(&self, name: &str) -> Option<f64> {
        self.quantities.iter().find(|q| q.name == name).and_then(|q| q.value)
    }
}

/// The point of a design: its RMS values and the largest RMS force of its actuators (the
/// model's inputs, by name).
fn point(rho: Option<f64>, d: &FullCarDesign, quantities: Vec<FullCarQuantity>) -> FullTradeoffPoint {
    let rms_force = d.sys.inputs.iter().try_fold(0.0f64, |m, u| {
        quantities
            .iter()
            .find(|q| q.name == format!("rms_{}", u.name))
            .and_then(|q| q.value)
            .map(|v| m.max(v))
    });
    FullTradeoffPoint {
        rho,
        quantities,
        rms_force,
    }
}

/// The most designs of one full-car trade-off.
pub const MAX_POINTS: usize = 2000;

/// Designs and analyses `points` log-spaced `ρ` in `[rho.0, rho.1]` with `Q = ρ·base.q` and
/// `R = base.r`, in parallel, on `road`; and the passive car (no force) if it is stable.
/// `progress` is called with the number of designs done.
pub fn tradeoff(
    car: &FullCarParams,
    road: &FourTracks,
    base: &Weights,
    rho: (f64, f64),
    points: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<(Vec<FullTradeoffPoint>, Option<FullTradeoffPoint>), StudyError> {
    if !(rho.0 > 0.0 && rho.1 > rho.0 && rho.1.is_finite()) {
        return Err(StudyError::Vehicle(rideheight_vehicle::VehicleError::BadValue {
            key: "ρ range".into(),
            value: format!("{:e} to {:e}", rho.0, rho.1),
            allowed: "0 < ρ_min < ρ_max, finite".into(),
        }));
    }
    if !(1..=MAX_POINTS).contains(&points) {
        return Err(StudyError::Vehicle(rideheight_vehicle::VehicleError::BadValue {
            key: "points".into(),
            value: points.to_string(),
            allowed: format!("1 to {MAX_POINTS} designs"),
        }));
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let rhos = if points == 1 {
        vec![rho.0]
    } else {
        logspace(rho.0, rho.1, points)
    };
    let pts = rhos
        .par_iter()
        .map(|&r| -> Result<FullTradeoffPoint, StudyError> {
            let w = Weights {
                q: base.q.iter().map(|q| q * r).collect(),
                r: base.r.clone(),
            };
            let d = design(car, road, &w)?;
            let quantities = stationary(car, &d, road)?;
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            Ok(point(Some(r), &d, quantities))
        })
        .collect::<Result<Vec<_>, _>>()?;
    // The passive car: the same model with no force.
    let any = design(
        car,
        road,
        &Weights {
            q: base.q.clone(),
            r: base.r.clone(),
        },
    )?;
    let passive = passive_design(&any);
    let stable = rideheight_equations::eigenvalues(&passive.sys.a)
        .map_err(rideheight_control::ControlError::from)?
        .iter()
        .all(|e| e.0 < 0.0);
    let passive = if stable {
        Some(point(None, &passive, stationary(car, &passive, road)?))
    } else {
        None
    };
    Ok((pts, passive))
}

/// The design `d` with every gain zero (the passive car on the same road).
pub fn passive_design(d: &FullCarDesign) -> FullCarDesign {
    let r = &d.regulator;
    FullCarDesign {
        regulator: Regulator {
            f1: Mat::zeros(r.f1.nrows(), r.f1.ncols()),
            f2: Mat::zeros(r.f2.nrows(), r.f2.ncols()),
            riccati: None,
            ..r.clone()
        },
        ..d.clone()
    }
}

/// The plots: file stem, x label, y label, the y quantity.
const PLOTS: [(&str, &str, &str); 3] = [
    ("pareto-cpdp-force", "RMS CPDP (m)", "rms_CPDP"),
    ("pareto-pitch-force", "RMS pitch (rad)", "rms_pitch"),
    ("pareto-roll-force", "RMS roll (rad)", "rms_roll"),
];

/// Writes the trade-off (CSV, JSON, plots, HTML) into `dest` atomically; returns the path of
/// `tradeoff.html`.
pub fn write_tradeoff(
    car: &FullCarParams,
    road: &FourTracks,
    base: &Weights,
    pts: &[FullTradeoffPoint],
    passive: Option<&FullTradeoffPoint>,
    dest: &Path,
) -> Result<PathBuf, StudyError> {
    let io = crate::io_error;
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let names: Vec<(String, String)> = pts
        .first()
        .map(|p| p.quantities.iter().map(|q| (q.name.clone(), q.unit.clone())).collect())
        .unwrap_or_default();
    let mut text = String::from("design,rho");
    for (n, u) in &names {
        text.push_str(&format!(",{n}_{}", u.replace('/', "per")));
    }
    text.push('\n');
    for p in passive.into_iter().chain(pts) {
        let mut row = vec![p.rho.map_or(f64::NAN, |r| r)];
        row.extend(p.quantities.iter().map(|q| q.value.unwrap_or(f64::NAN)));
        let mut line = String::new();
        crate::output::csv_line(&row, &mut line);
        text.push_str(if p.rho.is_some() { "active," } else { "passive," });
        text.push_str(&line);
    }
    out.write("tradeoff.csv", &text)
        .map_err(|e| io(&out.path("tradeoff.csv"), e))?;
    let json = serde_json::json!({
        "car": car,
        "road": road.describe(),
        "base_weights": {"outputs": base.q, "input_per_corner": base.r},
        "passive": passive,
        "designs": pts,
    });
    out.write(
        "tradeoff.json",
        &serde_json::to_string_pretty(&json).expect("serializable"),
    )
    .map_err(|e| io(&out.path("tradeoff.json"), e))?;
    let mut figures = Vec::new();
    let mut empty = Vec::new();
    for (stem, yl, q) in PLOTS {
        let xl = "largest RMS actuator force of the four corners (N)";
        let pts_xy: Vec<(f64, f64, f64)> = pts
            .iter()
            .filter_map(|p| Some((p.rms_force?, p.value(q)?, p.rho?)))
            .collect();
        if pts_xy.is_empty() {
            empty.push((
                format!("{yl} against {xl}"),
                "Each design sees a mode that is not asymptotically stable (tradeoff.csv has NaN where a value is unbounded).".to_string(),
            ));
            continue;
        }
        let (lo, hi) = pts_xy
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.2), b.max(p.2)));
        let (l0, l1) = (lo.log10(), hi.log10());
        let pos = |v: f64| (v.log10() - l0) / (l1 - l0).max(1e-12);
        let marked = passive
            .and_then(|p| Some((p.rms_force?, p.value(q)?)))
            .map(|xy| vec![("passive car".to_string(), vec![xy])])
            .unwrap_or_default();
        let chart = ScatterChart {
            title: format!("{yl} against the RMS force per corner"),
            x_label: xl.into(),
            y_label: yl.into(),
            groups: vec![PointGroup {
                label: format!("ρ sweep (Q = ρ·Q_base): {} designs", pts_xy.len()),
                points: pts_xy.iter().map(|&(x, y, r)| (x, y, pos(r))).collect(),
                ramp: Ramp::Blues,
                marker: Marker::Circle,
                labels: Vec::new(),
            }],
            marked,
            colour_bars: vec![ColourBar {
                label: "ρ".into(),
                ramp: Ramp::Blues,
                ticks: decade_ticks(lo, hi, if l1 - l0 > 8.0 { 2 } else { 1 }),
            }],
            colour_note: "colour: ρ, the scale of the output weights".into(),
            ..ScatterChart::default()
        };
        let svg = write_scatter(&out, stem, &chart)?;
        figures.push(Figure::new(
            stem,
            &svg,
            format!("{} ({})", chart.title, chart.colour_note),
        ));
    }
    let files = [
        FileLink::new(
            "tradeoff.csv",
            "every design (and the passive car): ρ and every stationary RMS value, named with its unit",
        ),
        FileLink::new("tradeoff.json", "the same with the car, the road and the base weights"),
    ];
    let road_text = road.describe();
    let html = html::render(&crate::tradeoff::TradeoffPage {
        car: &car.name,
        road: &road_text,
        figures,
        empty,
        files: &files,
        passive: if passive.is_some() {
            "the cross is the passive car."
        } else {
            "the passive car is not drawn: it is unstable (its negative aero spring has too little spring against it)."
        },
    });
    out.write("tradeoff.html", &html)
        .map_err(|e| io(&out.path("tradeoff.html"), e))?;
    let d = out.commit().map_err(|e| io(dest, e))?;
    Ok(d.join("tradeoff.html"))
}
