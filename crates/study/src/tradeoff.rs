//! Trade-off studies: sweeps over the weight ratio ρ and over the ratio of the pitch weight to
//! the CPDP weight, each design analysed exactly ([`crate::analysis`]), with Pareto plots that
//! mark the passive car.

use crate::StudyError;
use crate::analysis::{Analysis, analyze, design_for_road, passive};
use crate::figures::{ScatterChart, write_scatter};
use crate::html::{self, Figure, FileLink};
use crate::output::{OutputDir, csv};
use crate::sweep::logspace;
use askama::Template;
use rayon::prelude::*;
use rideheight_control::{Mat, Regulator, StateSpace, Weights};
use rideheight_vehicle::HalfCarParams;
use rideheight_vehicle::road::RoadModel;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One design of a trade-off study.
#[derive(Clone, Debug, Serialize)]
pub struct TradeoffPoint {
    /// Which sweep: `rho` or `pitch-weight`.
    pub family: String,
    /// Output weights (CPDP, pitch).
    pub q: [f64; 2],
    /// The analysis.
    pub analysis: Analysis,
    /// Peak actuator force (N, the larger axle) in the paper's 10 s, 1 ms, 0.1 rad
    /// initial-pitch response of the design.
    pub peak_force: f64,
}

/// Peak force of the initial-pitch response (both axles). The road is at rest in it
/// (`x_r = 0`), so only `F1` acts and the road filter `a_d` plays no part.
fn peak_force(sys: &StateSpace, _a_d: &Mat, reg: &Regulator) -> Result<f64, StudyError> {
    // Streamed: `run(…).u.amax()` without the trajectory (F2 does not act: no road).
    Ok(crate::scenario::initial_pitch_peak_force(sys, reg, 0.1, 10.0, 1e-3)?)
}

/// Designs and analyses `points` values of ρ in [1e0, 1e9], `points` pitch/CPDP weight
/// ratios in [1e-3, 1e3] at ρ = 1e6 and, for a car with ideal actuators, `points` actuator
/// bandwidths in [1, 100] Hz at ρ = 1e6, in parallel; plus the passive car. Every design is
/// made for `road` ([`design_for_road`]); `a_d` is the filter of the initial-pitch response
/// that gives the peak force. (The paper's range: [`tradeoff_range`] takes another.)
pub fn tradeoff(
    p: &HalfCarParams,
    sys: &StateSpace,
    a_d: &Mat,
    points: usize,
    road: &RoadModel,
) -> Result<(Vec<TradeoffPoint>, Analysis), StudyError> {
    tradeoff_range(p, sys, a_d, points, road, [1e0, 1e9])
}

/// As [`tradeoff`] with ρ in `rho` (`R = I`); the pitch-weight and bandwidth sweeps are made
/// at `ρ_base = rho[1]·1e-3` (1e6 for the paper's range). A car on passive springs needs a
/// larger ρ than the paper's car before the actuators do anything (in metres and newtons its
/// designs at ρ = 1e9 are within 1 % of the passive car): e.g. up to 1e14.
pub fn tradeoff_range(
    p: &HalfCarParams,
    sys: &StateSpace,
    a_d: &Mat,
    points: usize,
    road: &RoadModel,
    rho: [f64; 2],
) -> Result<(Vec<TradeoffPoint>, Analysis), StudyError> {
    if !(rho[0] > 0.0 && rho[1] > rho[0] && rho[1].is_finite()) {
        return Err(rideheight_control::ControlError::Invalid {
            what: "ρ range".into(),
            value: format!("{rho:?}"),
            allowed: "0 < ρ_min < ρ_max, finite".into(),
        }
        .into());
    }
    let base = rho[1] * 1e-3;
    let mut jobs: Vec<(String, [f64; 2])> = logspace(rho[0], rho[1], points)
        .into_iter()
        .map(|r| ("rho".to_string(), [r, r]))
        .collect();
    jobs.extend(
        logspace(1e-3, 1e3, points)
            .into_iter()
            .map(|k| ("pitch-weight".to_string(), [base, base * k])),
    );
    let pts = jobs
        .par_iter()
        .map(|(fam, q)| -> Result<TradeoffPoint, StudyError> {
            let w = Weights {
                q: q.to_vec(),
                r: vec![1.0, 1.0],
            };
            let reg = design_for_road(sys, road, &w)?;
            let a = analyze(p, sys, &reg, &format!("{fam} q = {q:?}"), Some(&w), road)?;
            Ok(TradeoffPoint {
                family: fam.clone(),
                q: *q,
                analysis: a,
                peak_force: peak_force(sys, a_d, &reg)?,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    // Actuator bandwidth from 1 Hz to 100 Hz at ρ_base (first-order lag, 10-state plant).
    let bw: Vec<f64> = logspace(1.0, 100.0, points);
    let lagged = bw
        .par_iter()
        .map(|&f| -> Result<TradeoffPoint, StudyError> {
            let mut car = p.clone();
            car.actuator_bandwidth = Some(2.0 * std::f64::consts::PI * f);
            let s = rideheight_vehicle::model(&car);
            let w = Weights::rho(base, 2, 2);
            let reg = design_for_road(&s, road, &w)?;
            let a = analyze(
                &car,
                &s,
                &reg,
                &format!("bandwidth {f:.3} Hz, rho {base:e}"),
                Some(&w),
                road,
            )?;
            Ok(TradeoffPoint {
                family: format!("bandwidth-{f:.6}Hz"),
                q: [base, base],
                analysis: a,
                peak_force: peak_force(&s, a_d, &reg)?,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut pts = pts;
    if p.actuator_bandwidth.is_none() {
        pts.extend(lagged);
    }
    let pas = analyze(p, sys, &passive(sys), "passive car", None, road)?;
    Ok((pts, pas))
}

/// Why a Pareto plot has no point: the analysis' own reason for the first quantity of its
/// axes that has no value, and what would change that on this car.
fn empty_plot_cause(p: &HalfCarParams, pts: &[TradeoffPoint], pas: &Analysis, stem: &str) -> String {
    let quantities: &[&str] = if stem == "pareto-cpdp-power" {
        &["rms_cpdp", "mean_abs_power_front", "mean_abs_power_rear"]
    } else {
        &["rms_pitch", "rms_dynamic_tyre_load_front", "rms_dynamic_tyre_load_rear"]
    };
    let a = pts.first().map_or(pas, |t| &t.analysis);
    let Some(q) = quantities
        .iter()
        .filter_map(|n| a.quantities.iter().find(|q| q.name == *n))
        .find(|q| q.value.is_none())
    else {
        return "(every design's values are missing for another reason)".into();
    };
    let because = q.unbounded_because.clone().unwrap_or_default();
    let fix = if because.contains("tyre damper passes the road velocity") {
        "Fix: analyse on a band-limited road, the tyres' contact-patch enveloping (car key tyre_contact_length, or --contact-length); the spring part of the tyre load is finite and listed as rms_dynamic_tyre_load_spring_*."
            .to_string()
    } else if because.contains("x1") || because.contains("x5") {
        if p.c_tf == 0.0 || p.c_tr == 0.0 {
            "Fix: this car file has undamped tyres, so the wheel-hop modes sit on the imaginary axis and the road excites them; add tyre damping (c_tf, c_tr), or springs and dampers the regulator can act through (k_sf, k_sr, c_sf, c_sr), e.g. --car builtin:march-83c-active.".to_string()
        } else {
            "Fix: the wheel-hop modes are not damped in closed loop; add passive dampers (c_sf, c_sr).".to_string()
        }
    } else if because.contains("not stable") {
        "Fix: the car is not stable under these designs; check the car file.".to_string()
    } else {
        String::new()
    };
    format!("{} has none: {because}. {fix}", q.name)
}

const COLUMNS: [&str; 9] = [
    "rms_cpdp",
    "rms_pitch",
    "rms_suspension_travel_front",
    "rms_suspension_travel_rear",
    "rms_dynamic_tyre_load_front",
    "rms_dynamic_tyre_load_rear",
    "rms_actuator_force_front",
    "rms_actuator_force_rear",
    "mean_abs_power_front",
];

fn total_power(a: &Analysis) -> Option<f64> {
    Some(a.value("mean_abs_power_front")? + a.value("mean_abs_power_rear")?)
}

fn tyre_load(a: &Analysis) -> Option<f64> {
    Some((a.value("rms_dynamic_tyre_load_front")?.powi(2) + a.value("rms_dynamic_tyre_load_rear")?.powi(2)).sqrt())
}

/// The swept parameter of a design: ρ, the pitch/CPDP weight ratio, or the actuator
/// bandwidth (Hz), by family.
fn swept(t: &TradeoffPoint) -> (usize, f64) {
    match t.family.as_str() {
        "rho" => (0, t.q[0]),
        "pitch-weight" => (1, t.q[1] / t.q[0]),
        f => (
            2,
            f.strip_prefix("bandwidth-")
                .and_then(|s| s.strip_suffix("Hz"))
                .and_then(|s| s.parse().ok())
                .unwrap_or(f64::NAN),
        ),
    }
}

/// A Pareto plot of `fy` against `fx` over the designs `pts`, with the passive car `pas`
/// marked; `None` if no design has both values. Each sweep has its own marker and colour
/// map, coloured by its swept parameter with a colour bar; the ρ sweep's points are labelled
/// with ρ at each decade.
pub fn pareto_chart(
    pts: &[TradeoffPoint],
    pas: &Analysis,
    xl: &str,
    yl: &str,
    fx: fn(&Analysis) -> Option<f64>,
    fy: fn(&Analysis) -> Option<f64>,
) -> Option<ScatterChart> {
    use crate::figures::{ColourBar, Marker, PointGroup, Ramp, decade_ticks};
    let mut fams: [Vec<(f64, f64, f64)>; 3] = Default::default();
    for t in pts {
        if let (Some(x), Some(y)) = (fx(&t.analysis), fy(&t.analysis)) {
            let (f, v) = swept(t);
            fams[f].push((x, y, v));
        }
    }
    if fams.iter().all(|f| f.is_empty()) {
        return None;
    }
    let base = pts.iter().find(|t| t.family != "rho").map(|t| t.q[0]);
    let at = base.map_or(String::new(), |b| format!(" at ρ = 1e{}", b.log10().round()));
    let ranges = [
        (
            Ramp::Blues,
            Marker::Circle,
            "ρ sweep (Q = ρ·I, R = I)".to_string(),
            "ρ".to_string(),
        ),
        (
            Ramp::Oranges,
            Marker::Triangle,
            format!("pitch-weight sweep{at}"),
            format!("pitch weight / CPDP weight{at}"),
        ),
        (
            Ramp::Greens,
            Marker::Square,
            format!("actuator-bandwidth sweep{at}"),
            format!("actuator bandwidth (Hz){at}"),
        ),
    ];
    let mut groups = Vec::new();
    let mut bars = Vec::new();
    let n_all: usize = fams.iter().map(|f| f.len()).sum();
    for (f, (ramp, marker, label, bar)) in ranges.into_iter().enumerate() {
        let fam = &fams[f];
        if fam.is_empty() {
            continue;
        }
        let (lo, hi) = fam
            .iter()
            .filter(|p| p.2 > 0.0)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.2), b.max(p.2)));
        let (l0, l1) = (lo.log10(), hi.log10());
        let pos = |v: f64| (v.log10() - l0) / (l1 - l0).max(1e-12);
        let points: Vec<(f64, f64, f64)> = fam.iter().map(|&(x, y, v)| (x, y, pos(v))).collect();
        // The ρ sweep: the point nearest each decade of ρ, labelled with it.
        let labels = if f == 0 {
            (l0.ceil() as i32..=l1.floor() as i32)
                .filter_map(|e| {
                    let i = fam
                        .iter()
                        .enumerate()
                        .min_by(|a, b| {
                            (a.1.2.log10() - e as f64)
                                .abs()
                                .total_cmp(&(b.1.2.log10() - e as f64).abs())
                        })?
                        .0;
                    ((fam[i].2.log10() - e as f64).abs() < 0.5 * (l1 - l0) / fam.len().max(1) as f64 + 1e-9)
                        .then(|| (i, format!("1e{e}")))
                })
                .collect()
        } else {
            Vec::new()
        };
        let ticks = if f == 2 {
            [1.0f64, 10.0, 100.0, 1000.0]
                .iter()
                .filter(|v| **v >= lo * (1.0 - 1e-9) && **v <= hi * (1.0 + 1e-9))
                .map(|v| (pos(*v), format!("{v}")))
                .collect()
        } else {
            decade_ticks(lo, hi, if l1 - l0 > 8.0 { 2 } else { 1 })
        };
        groups.push(PointGroup {
            label: format!("{label}: {} designs", fam.len()),
            points,
            ramp,
            marker,
            labels,
        });
        bars.push(ColourBar {
            label: bar,
            ramp,
            ticks,
        });
    }
    let marked = match (fx(pas), fy(pas)) {
        (Some(x), Some(y)) => vec![("passive car".to_string(), vec![(x, y)])],
        _ => Vec::new(),
    };
    // Every design at one point: say so (the chart alone would show one dot).
    let spread = |get: fn(&(f64, f64, f64)) -> f64| {
        let (a, b) = fams
            .iter()
            .flatten()
            .map(get)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        b - a <= 1e-12 * a.abs().max(b.abs())
    };
    let note = (spread(|p| p.0) && spread(|p| p.1)).then(|| {
        let p0 = fams.iter().flatten().next().expect("a point");
        format!(
            "All {n_all} designs lie at one point ({:.3e}, {:.3e}): the swept weights change nothing either axis shows.",
            p0.0, p0.1
        )
    });
    Some(ScatterChart {
        title: format!("{yl} against {xl}"),
        x_label: xl.into(),
        y_label: yl.into(),
        groups,
        marked,
        colour_bars: bars,
        insets: Vec::new(),
        note,
        colour_note: "each sweep has its own marker and colour map, coloured by its swept parameter (colour bars); the ρ sweep's points are labelled with ρ at each decade".into(),
        size: (1150, 560),
    })
}

/// A Pareto plot: file stem, x label, y label, x and y quantities.
type Plot = (
    &'static str,
    &'static str,
    &'static str,
    fn(&Analysis) -> Option<f64>,
    fn(&Analysis) -> Option<f64>,
);

/// Writes the study (CSV, JSON, Pareto plots, HTML) into `dest` atomically; returns the
/// path of `tradeoff.html`.
pub fn write_tradeoff(
    p: &HalfCarParams,
    pts: &[TradeoffPoint],
    pas: &Analysis,
    dest: &Path,
) -> Result<PathBuf, StudyError> {
    let io = crate::io_error;
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let mut header = vec!["family".to_string(), "q_cpdp".into(), "q_pitch".into()];
    header.extend(COLUMNS.iter().map(|s| s.to_string()));
    header.push("mean_abs_power_total".into());
    header.push("peak_force_initial_pitch".into());
    // Text column first, numbers after: build by hand.
    let mut text = header.join(",") + "\n";
    let body = csv(
        &header[1..],
        pts.iter().map(|t| {
            let mut r = vec![t.q[0], t.q[1]];
            r.extend(COLUMNS.iter().map(|c| t.analysis.value(c).unwrap_or(f64::NAN)));
            r.push(total_power(&t.analysis).unwrap_or(f64::NAN));
            r.push(t.peak_force);
            r
        }),
    );
    for (t, line) in pts.iter().zip(body.lines().skip(1)) {
        let _ = writeln!(text, "{},{line}", t.family);
    }
    out.write("tradeoff.csv", &text)
        .map_err(|e| io(&out.path("tradeoff.csv"), e))?;
    let json = serde_json::json!({"car": p, "passive": pas, "designs": pts});
    out.write(
        "tradeoff.json",
        &serde_json::to_string_pretty(&json).expect("serializable"),
    )
    .map_err(|e| io(&out.path("tradeoff.json"), e))?;
    let plots: [Plot; 2] = [
        (
            "pareto-cpdp-power",
            "mean actuator power |F·ṡ|, front + rear (W)",
            "RMS CPDP (m)",
            total_power,
            |a| a.value("rms_cpdp"),
        ),
        (
            "pareto-pitch-tyreload",
            "RMS dynamic tyre load (front, rear combined) (N)",
            "RMS pitch (rad)",
            tyre_load,
            |a| a.value("rms_pitch"),
        ),
    ];
    let mut figures = Vec::new();
    let mut empty = Vec::new();
    for (stem, xl, yl, fx, fy) in plots {
        let Some(chart) = pareto_chart(pts, pas, xl, yl, fx, fy) else {
            empty.push((format!("{yl} against {xl}"), empty_plot_cause(p, pts, pas, stem)));
            continue;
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
            "every design: its sweep, weights, RMS values, actuator power and initial-pitch peak force",
        ),
        FileLink::new(
            "tradeoff.json",
            "the same with the car, the passive car and every analysis in full",
        ),
    ];
    let html = html::render(&TradeoffPage {
        car: &p.name,
        road: &pas.road,
        figures,
        empty,
        files: &files,
        passive: "the cross is the passive car (where it has a stationary value on both axes).",
    });
    out.write("tradeoff.html", &html)
        .map_err(|e| io(&out.path("tradeoff.html"), e))?;
    let d = out.commit().map_err(|e| io(dest, e))?;
    Ok(d.join("tradeoff.html"))
}

/// The trade-off page (either car's).
#[derive(Template)]
#[template(path = "tradeoff.html")]
pub(crate) struct TradeoffPage<'a> {
    pub(crate) car: &'a str,
    pub(crate) road: &'a str,
    pub(crate) figures: Vec<Figure>,
    /// `(plot title, why it has no point)`.
    pub(crate) empty: Vec<(String, String)>,
    pub(crate) files: &'a [FileLink],
    /// What the page says of the passive car.
    pub(crate) passive: &'a str,
}
