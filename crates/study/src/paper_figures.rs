//! The figures of `rideheight paper`: figures 8–12 of the paper recomputed and the road
//! responses at ρ = 1e6, each with its file stem and its caption (which the report shows
//! under the figure).

use crate::StudyError;
use crate::figures::{
    ColourBar, Inset, LineChart, LineStyle, PointGroup, Ramp, ScatterChart, Series, Zoom, decade_ticks, write_line,
    write_scatter,
};
use crate::output::OutputDir;
use crate::paper::{DesignRun, PaperStudy};
use crate::scenario::{Response, Scenario};
use rideheight_control::Mat;

/// One written figure: `stem.svg` and `stem.png`, its caption and the SVG text.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File stem.
    pub stem: String,
    /// Caption (title and what to read in it).
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

/// The window of the zoomed panel of figures 10 and 11 (s): the forces act in it.
pub const FORCE_ZOOM: f64 = 1.0;
/// The window of the zoomed panel of the road figures (s).
pub const ROAD_ZOOM: f64 = 0.25;

fn rho_label(r: f64) -> String {
    format!("ρ = 1e{}", r.log10().round() as i32)
}

/// The file stem of a road figure and its CSV (`road-sine-5Hz`, `road-step`, `road-bump`,
/// `road-white-noise-seed1983`): "road" once.
pub fn road_stem(sc: &Scenario) -> String {
    match sc {
        Scenario::WhiteNoiseRoad { seed, .. } => format!("road-white-noise-seed{seed}"),
        _ => {
            let l = sc.label();
            if l.starts_with("road-") { l } else { format!("road-{l}") }
        }
    }
}

fn mm(v: f64) -> String {
    let v = v * 1e3;
    if (v - v.round()).abs() < 1e-9 {
        format!("{v:.0} mm")
    } else {
        format!("{v:.1} mm")
    }
}

/// What the road of a scenario is, in words ("25.4 mm road step").
pub fn road_title(sc: &Scenario) -> String {
    match sc {
        Scenario::RoadSine {
            amplitude, frequency, ..
        } => format!("{frequency} Hz road sine of ±{}", mm(*amplitude)),
        Scenario::RoadStep { height, .. } => format!("{} road step", mm(*height)),
        Scenario::RoadBump { height, duration, .. } => {
            format!("{} (1 − cos) road bump, {:.0} ms long", mm(*height), duration * 1e3)
        }
        Scenario::WhiteNoiseRoad { rms, seed } => format!("random road of {} RMS (seed {seed})", mm(*rms)),
        Scenario::InitialPitch { theta0 } => format!("initial pitch of {theta0} rad"),
        Scenario::Profile { name, .. } => format!("road profile {name}"),
    }
}

/// Undamped wheel-hop frequencies (Hz) the design leaves alone: modes on the imaginary axis.
fn undamped_hop(d: &DesignRun) -> Vec<f64> {
    let mut f: Vec<f64> = d
        .reg
        .unmoved_modes()
        .iter()
        .filter(|m| m.im > 0.0 && m.re.abs() <= 1e-9 * m.im.abs().max(1.0))
        .map(|m| m.frequency_hz)
        .collect();
    f.sort_by(f64::total_cmp);
    f.dedup_by(|a, b| (*a - *b).abs() < 1e-6 * b.abs());
    f
}

/// Figures 8–11: one line per ρ of the initial-pitch response.
fn initial_chart(d0: &[DesignRun], title: &str, y_label: &str, pick: &dyn Fn(&Response, usize) -> f64) -> LineChart {
    LineChart {
        title: title.into(),
        x_label: "time (s)".into(),
        y_label: y_label.into(),
        series: d0
            .iter()
            .map(|d| {
                Series::new(
                    rho_label(d.rho),
                    d.initial.t.clone(),
                    (0..d.initial.t.len()).map(|k| pick(&d.initial, k)).collect(),
                )
            })
            .collect(),
        ..LineChart::default()
    }
}

fn force_chart(d0: &[DesignRun], which: &str, row: usize) -> LineChart {
    let end = d0.first().and_then(|d| d.initial.t.last().copied()).unwrap_or(10.0);
    LineChart {
        zoom: Some(Zoom {
            from: 0.0,
            to: FORCE_ZOOM.min(end),
            title: format!("the first {FORCE_ZOOM} s, where the forces act"),
            overview_title: format!("the whole response, 0–{end:.0} s"),
        }),
        size: (1150, 520),
        ..initial_chart(
            d0,
            &format!(
                "Fig. {}: {which} suspension force {}",
                10 + row,
                if row == 0 { "F_f" } else { "F_r" }
            ),
            if row == 0 { "F_f (N)" } else { "F_r (N)" },
            &|r, k| r.u[(row, k)],
        )
    }
}

/// The pole map (figure 12): the sweep's chassis poles coloured by ρ with a colour bar, the
/// paper's four ρ as crosses, and zoomed windows where their crosses pile up.
fn pole_chart(study: &PaperStudy) -> ScatterChart {
    let d0 = &study.designs;
    let sys = &study.sys;
    let lo = study.sweep.first().map_or(1.0, |p| p.rho);
    let hi = study.sweep.last().map_or(10.0, |p| p.rho);
    let (l0, l1) = (lo.log10(), hi.log10());
    let pts: Vec<(f64, f64, f64)> = study
        .sweep
        .iter()
        .flat_map(|p| {
            // The chassis modes as the car's model marks them (not a frequency threshold).
            let f1 = Mat::from_fn(sys.m(), sys.n(), |i, j| p.f1[i][j]);
            let poles: Vec<(f64, f64)> = p.poles.iter().map(|e| (e[0], e[1])).collect();
            let flags = sys.chassis_flags(&(&sys.a - &sys.b * f1), &poles);
            p.poles
                .iter()
                .zip(flags)
                .filter(|(_, chassis)| *chassis)
                .map(move |(e, _)| (e[0], e[1], (p.rho.log10() - l0) / (l1 - l0).max(1e-12)))
                .collect::<Vec<_>>()
        })
        .collect();
    let marked: Vec<(String, Vec<(f64, f64)>)> = d0
        .iter()
        .map(|d| {
            (
                rho_label(d.rho),
                d.reg
                    .closed_loop_poles
                    .iter()
                    .zip(sys.chassis_flags(&(&sys.a - &sys.b * &d.reg.f1), &d.reg.closed_loop_poles))
                    .filter(|(_, chassis)| *chassis)
                    .map(|(e, _)| (e.0, e.1))
                    .collect(),
            )
        })
        .collect();
    ScatterChart {
        title: "Fig. 12: closed-loop chassis poles against ρ".into(),
        x_label: "Re λ (1/s)".into(),
        y_label: "Im λ (rad/s)".into(),
        insets: pile_ups(&pts, &marked),
        groups: vec![PointGroup {
            label: format!("the sweep: {} log-spaced ρ, coloured by ρ", study.sweep.len()),
            points: pts,
            ramp: Ramp::Viridis,
            ..PointGroup::default()
        }],
        marked,
        colour_bars: vec![ColourBar {
            label: "ρ of the sweep's dots (Q = ρ·I, R = I)".into(),
            ramp: Ramp::Viridis,
            ticks: decade_ticks(lo, hi, if l1 - l0 > 10.0 { 3 } else { 1 }),
        }],
        note: None,
        colour_note: format!(
            "dots: {} log-spaced ρ from 1e{} to 1e{}, coloured by ρ (colour bar); crosses: the paper's four ρ; the four tyre poles at ±164.6i rad/s are off the chart, unmoved",
            study.sweep.len(),
            l0.round(),
            l1.round()
        ),
        size: (1150, 620),
    }
}

/// Zoomed windows around crosses of the two smallest ρ that lie within a few pixels of each
/// other on the whole chart: around the slow poles near the origin, and around the fast
/// ones (the pair near −9.2 on the March 83C).
fn pile_ups(pts: &[(f64, f64, f64)], marked: &[(String, Vec<(f64, f64)>)]) -> Vec<Inset> {
    let span = |f: &dyn Fn(&(f64, f64, f64)) -> f64| {
        let (a, b) = pts
            .iter()
            .map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        (b - a).max(1e-300)
    };
    let (sx, sy) = (span(&|p| p.0), span(&|p| p.1));
    let first: Vec<(f64, f64)> = marked.iter().take(2).flat_map(|m| m.1.iter().copied()).collect();
    if first.is_empty() {
        return Vec::new();
    }
    let scale = first.iter().fold(0.0f64, |m, p| m.max(p.0.hypot(p.1)));
    let mut out = Vec::new();
    for (name, slow) in [("A: near the origin", true), ("B: the fast pair", false)] {
        let group: Vec<(f64, f64)> = first
            .iter()
            .copied()
            .filter(|p| (p.0.hypot(p.1) < 0.2 * scale) == slow)
            .collect();
        if group.is_empty() {
            continue;
        }
        let (x0, x1) = group
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let ym = group.iter().fold(0.0f64, |m, p| m.max(p.1.abs()));
        // Only where the crosses pile up: within 5 % of the chart.
        if x1 - x0 > 0.05 * sx || 2.0 * ym > 0.05 * sy {
            continue;
        }
        let (x0, x1) = if slow { (x0.min(0.0), x1.max(0.0)) } else { (x0, x1) };
        let half_y = (1.3 * ym).max(1e-6 * scale);
        let half_x = (0.65 * (x1 - x0)).max(half_y);
        let cx = 0.5 * (x0 + x1);
        out.push(Inset {
            title: format!("{name} (zoomed)"),
            x: (cx - half_x, cx + half_x),
            y: (-half_y, half_y),
        });
    }
    out
}

/// Writes the study's figures (SVG and PNG) into `out`, in the order of the report.
pub fn write_paper_figures(out: &OutputDir, study: &PaperStudy) -> Result<Vec<Figure>, StudyError> {
    let d0 = &study.designs;
    let mut figs = Vec::new();
    let mut line = |stem: &str, chart: LineChart, caption: String| -> Result<(), StudyError> {
        let svg = write_line(out, stem, &chart)?;
        figs.push(Figure {
            stem: stem.into(),
            caption,
            svg,
        });
        Ok(())
    };
    let c8 = initial_chart(
        d0,
        "Fig. 8: pitch after an initial pitch of 0.1 rad",
        "pitch x7 (rad)",
        &|r, k| r.y[(1, k)],
    );
    let t8 = c8.title.clone();
    line("fig08-pitch", c8, t8)?;
    let c9 = initial_chart(
        d0,
        "Fig. 9: centre-of-pressure displacement (CPDP)",
        "CPDP y1 = x3 − d·x7 (m)",
        &|r, k| r.y[(0, k)],
    );
    let t9 = c9.title.clone();
    line("fig09-cpdp", c9, t9)?;
    for (stem, which, row) in [("fig10-front-force", "front", 0), ("fig11-rear-force", "rear", 1)] {
        let c = force_chart(d0, which, row);
        let caption = format!(
            "{}. Left: the whole response; right: the first {FORCE_ZOOM} s, where the forces act (after it they are within a few per cent of zero).",
            c.title
        );
        line(stem, c, caption)?;
    }
    let pc = pole_chart(study);
    let svg = write_scatter(out, "fig12-poles", &pc)?;
    figs.push(Figure {
        stem: "fig12-poles".into(),
        caption: format!("{} ({})", pc.title, pc.colour_note),
        svg,
    });
    // Road figures at ρ = 1e6.
    if let Some(d) = d0.iter().find(|d| (d.rho / 1e6 - 1.0).abs() < 1e-9) {
        for (sc, r) in &d.road_examples {
            let (chart, caption) = road_chart(d, sc, r);
            let stem = road_stem(sc);
            let svg = write_line(out, &stem, &chart)?;
            figs.push(Figure { stem, caption, svg });
        }
    }
    Ok(figs)
}

/// A road figure and its caption: the road, the wheels and the chassis, the whole run and
/// its first [`ROAD_ZOOM`] s.
fn road_chart(d: &DesignRun, sc: &Scenario, r: &Response) -> (LineChart, String) {
    let mm_of = |row: &dyn Fn(usize) -> f64| (0..r.t.len()).map(row).map(|v| v * 1e3).collect::<Vec<f64>>();
    let hop = undamped_hop(d);
    let period = hop.first().map(|f| 1.0 / f);
    let wheel = LineStyle {
        band: period,
        ..LineStyle::default()
    };
    let series = vec![
        Series::new("road under the front axle w_f", r.t.clone(), mm_of(&|k| r.w[(0, k)])),
        Series::new("front wheel x1", r.t.clone(), mm_of(&|k| r.x[(0, k)])).styled(LineStyle {
            colour: Some(1),
            ..wheel.clone()
        }),
        Series::new("rear wheel x5", r.t.clone(), mm_of(&|k| r.x[(4, k)])).styled(LineStyle {
            colour: Some(2),
            ..wheel
        }),
        Series::new("CPDP y1 (chassis)", r.t.clone(), mm_of(&|k| r.y[(0, k)])).styled(LineStyle {
            colour: Some(3),
            ..LineStyle::default()
        }),
    ];
    let road_peak = r.w.amax();
    let chassis_peak = r.y.row(0).amax();
    let wheel_peak = r.x.row(0).amax().max(r.x.row(4).amax());
    let still = chassis_peak <= 1e-9 * road_peak.max(1e-300);
    let random = matches!(sc, Scenario::WhiteNoiseRoad { .. });
    let chassis = if still {
        "the chassis stays still".to_string()
    } else {
        format!("CPDP up to {:.3} mm", chassis_peak * 1e3)
    };
    let wheels = match (period.is_some(), random) {
        (false, _) => "the wheels follow the road",
        (true, false) => "the wheels hop for ever",
        (true, true) => "the wheel hop grows without bound",
    };
    let road = road_title(sc);
    let road = road[..1].to_uppercase() + &road[1..];
    let title = format!("{road} at {}: {chassis}, {wheels}", rho_label(d.rho));
    let end = r.t.last().copied().unwrap_or(0.0);
    let zoom = ROAD_ZOOM.min(end);
    let mut caption = format!("{title}. ");
    if random {
        caption.push_str(
            "The road is the paper's: white noise through its first-order filter, independent under the two axles. ",
        );
    }
    let chart = LineChart {
        title: title.clone(),
        x_label: "time (s)".into(),
        y_label: "displacement (mm)".into(),
        series,
        zoom: Some(Zoom {
            from: 0.0,
            to: zoom,
            title: format!("the first {zoom} s"),
            overview_title: match period {
                Some(p) => format!("0–{end:.0} s; wheels: the range swept in each {:.0} ms hop", p * 1e3),
                None => format!("0–{end:.0} s"),
            },
        }),
        size: (1150, 520),
        ..LineChart::default()
    };
    match hop.first() {
        Some(f) => {
            caption.push_str(&format!(
                "Left: the whole {end:.0} s, each wheel drawn as the range it sweeps in every {:.1} ms hop period (the {f:.1} Hz oscillation would fill the panel); right: the first {zoom} s as computed. ",
                1e3 / f
            ));
            caption.push_str(&format!(
                "The wheel motion is unbounded in this model: the tyres are undamped springs (no tyre damping, no passive spring or damper in this car), and the regulator leaves the {f:.1} Hz wheel-hop modes on the imaginary axis, because its cost does not see them (ideal force actuators, so the wheels do not move the chassis). A hop the road starts never decays{}; on a random road every bump adds to it, so its variance grows in proportion to time without bound{}. Tyre damping (car keys c_tf, c_tr) or a passive suspension (k_sf, c_sf, …) would bound it.",
                if random {
                    String::new()
                } else {
                    format!(" (here the wheels swing up to {:.0} mm from a {} road input, for ever)", wheel_peak * 1e3, mm(road_peak))
                },
                if random {
                    format!(
                        " (here x1 and x5 reach ±{:.0} mm from a road of {} RMS within {end:.0} s, and would keep growing)",
                        wheel_peak * 1e3,
                        match sc {
                            Scenario::WhiteNoiseRoad { rms, .. } => mm(*rms),
                            _ => String::new(),
                        }
                    )
                } else {
                    String::new()
                }
            ));
        }
        None => caption.push_str(&format!(
            "Left: the whole {end:.0} s; right: the first {zoom} s. The wheels' largest excursion is {:.1} mm.",
            wheel_peak * 1e3
        )),
    }
    (chart, caption)
}
