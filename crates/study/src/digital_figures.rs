//! The figures of `rideheight digital` and `rideheight lqg` (SVG and PNG); the pages that show
//! them are written by [`crate::digital_report`].

use crate::StudyError;
use crate::digital::{DelayStudy, LqgAnalysis, LqgDesign};
use crate::figures::{LineChart, LineStyle, RefLine, Series, write_line};
use crate::output::OutputDir;
use rideheight_control::sampled::SampledRun;

/// The delay study's figures as written.
#[derive(Clone, Debug)]
pub struct DelayFigures {
    /// `digital-cost`: extra cost over the continuous optimum.
    pub cost_svg: String,
    /// `digital-radius`: spectral radius of the sampled loop.
    pub radius_svg: String,
    /// The delay fractions shown (the CSV has them all).
    pub shown: Vec<f64>,
}

/// The delay fractions a figure shows: all of up to three, else the first, middle and last.
pub fn shown_fractions(st: &DelayStudy) -> Vec<f64> {
    let mut fracs: Vec<f64> = st.points.iter().map(|pt| pt.tau_fraction).collect();
    fracs.dedup();
    if fracs.len() <= 3 {
        fracs
    } else {
        vec![fracs[0], fracs[fracs.len() / 2], fracs[fracs.len() - 1]]
    }
}

/// Writes `digital-cost` and `digital-radius` (SVG, PNG) into `out`: one colour per τ/h, the
/// naive design dashed and the delay-aware one solid in it; a cross where a naive curve ends
/// because its loop goes unstable, and a vertical line at the largest stable `h` found
/// between the grid points.
pub fn write_delay_figures(out: &OutputDir, st: &DelayStudy) -> Result<DelayFigures, StudyError> {
    let shown = shown_fractions(st);
    let mut cost_series = Vec::new();
    let mut radius_series = Vec::new();
    let mut limits = Vec::new();
    for (ci, &f) in shown.iter().enumerate() {
        let row: Vec<_> = st.points.iter().filter(|pt| pt.tau_fraction == f).collect();
        for (name, naive) in [("naive", true), ("delay-aware", false)] {
            let (x, y): (Vec<f64>, Vec<f64>) = row
                .iter()
                .filter_map(|pt| {
                    let c = if naive {
                        pt.naive_cost_ratio
                    } else {
                        pt.aware_cost_ratio
                    };
                    c.map(|c| (pt.h * 1e3, 100.0 * (c - 1.0)))
                })
                .unzip();
            let ends_unstable = naive && row.last().is_some_and(|pt| pt.naive_cost_ratio.is_none());
            let style = LineStyle {
                colour: Some(ci),
                dashed: naive,
                ..LineStyle::default()
            };
            let label = format!("τ/h = {f}, {name}");
            cost_series.push(Series::new(label.clone(), x, y).styled(LineStyle {
                end_marker: ends_unstable,
                ..style.clone()
            }));
            radius_series.push(
                Series::new(
                    label,
                    row.iter().map(|pt| pt.h * 1e3).collect(),
                    row.iter()
                        .map(|pt| if naive { pt.naive_radius } else { pt.aware_radius })
                        .collect(),
                )
                .styled(style),
            );
        }
        if let Some(h) = st
            .naive_limits
            .iter()
            .find(|l| l.tau_fraction == f)
            .and_then(|l| l.h_max)
        {
            limits.push(RefLine {
                at: h * 1e3,
                label: format!("naive, τ/h = {f}: unstable beyond {:.1} ms", h * 1e3),
                colour: Some(ci),
            });
        }
    }
    let cost_svg = write_line(
        out,
        "digital-cost",
        &LineChart {
            log_x: true,
            log_y: true,
            title: "Extra cost over the continuous optimum (initial-pitch response)".into(),
            x_label: "sample period h (ms)".into(),
            y_label: "extra cost (%)".into(),
            series: cost_series,
            v_lines: limits.clone(),
            end_marker_note: Some("last grid point where the naive loop is stable".into()),
            size: (1000, 520),
            ..LineChart::default()
        },
    )?;
    let radius_svg = write_line(
        out,
        "digital-radius",
        &LineChart {
            log_x: true,
            title: "Spectral radius of the sampled closed loop (above 1: unstable)".into(),
            x_label: "sample period h (ms)".into(),
            y_label: "spectral radius".into(),
            series: radius_series,
            h_lines: vec![RefLine {
                at: 1.0,
                label: "stability limit".into(),
                colour: None,
            }],
            v_lines: limits,
            size: (1000, 520),
            ..LineChart::default()
        },
    )?;
    Ok(DelayFigures {
        cost_svg,
        radius_svg,
        shown,
    })
}

/// The LQG figures as written.
#[derive(Clone, Debug)]
pub struct LqgFigures {
    /// `lqg-sim`: CPDP and pitch of the seeded simulation.
    pub sim_svg: String,
    /// `lqg-forces`: the force commands.
    pub force_svg: String,
    /// `lqg-ka`: the decay rate of the slowest mode against the aero stiffness.
    pub ka_svg: String,
    /// `lqg-loops`: loop gain.
    pub loops_svg: String,
    /// `lqg-loops-phase`: loop phase.
    pub phase_svg: String,
}

/// One line per actuator of the loop frequency response against frequency; `pick` chooses
/// gain or phase from `(Hz, dB, degrees)`.
fn loop_series(a: &LqgAnalysis, pick: fn(&(f64, f64, f64)) -> f64) -> Vec<Series> {
    a.loop_response
        .iter()
        .map(|(name, r)| {
            Series::new(
                name.clone(),
                r.iter().map(|p| p.0).collect(),
                r.iter().map(pick).collect(),
            )
        })
        .collect()
}

/// The decay rate `−ln(r)/h` (1/s) of the slowest mode of a sampled loop whose spectral
/// radius is `r`: the distance of its least-damped continuous-time eigenvalue from the
/// imaginary axis (`|z| = e^{Re s·h}`); 0 or below is unstable.
pub fn decay_rate(radius: f64, h: f64) -> f64 {
    -radius.ln() / h
}

/// Writes the LQG figures (SVG, PNG) into `out`.
pub fn write_lqg_figures(
    out: &OutputDir,
    d: &LqgDesign,
    a: &LqgAnalysis,
    run: &SampledRun,
) -> Result<LqgFigures, StudyError> {
    let periods = run.u.ncols();
    let y = &d.plant.full_cost * &run.x;
    let stride = (periods / 4000).max(1);
    let t: Vec<f64> = (0..periods).step_by(stride).map(|k| k as f64 * d.h).collect();
    let every = |row: &dyn Fn(usize) -> f64| (0..periods).step_by(stride).map(row).collect::<Vec<f64>>();
    let sim_svg = write_line(
        out,
        "lqg-sim",
        &LineChart {
            title: "Sampled LQG against the continuous plant (seeded noise)".into(),
            x_label: "time (s)".into(),
            y_label: "CPDP (mm), pitch (mrad)".into(),
            series: vec![
                Series::new("CPDP (mm)", t.clone(), every(&|k| y[(0, k)] * 1e3)),
                Series::new("pitch (mrad)", t.clone(), every(&|k| y[(1, k)] * 1e3)),
            ],
            ..LineChart::default()
        },
    )?;
    let force_svg = write_line(
        out,
        "lqg-forces",
        &LineChart {
            title: "Actuator force commands".into(),
            x_label: "time (s)".into(),
            y_label: "force (N)".into(),
            series: vec![
                Series::new("front", t.clone(), every(&|k| run.u[(0, k)])),
                Series::new("rear", t, every(&|k| run.u[(1, k)])),
            ],
            ..LineChart::default()
        },
    )?;
    let ka_svg = write_line(
        out,
        "lqg-ka",
        &LineChart {
            title: "Stability against a wrong aero stiffness k_a: how fast the slowest mode decays".into(),
            x_label: "k_a of the car relative to the design (%)".into(),
            y_label: "decay rate of the slowest mode (1/s)".into(),
            series: vec![Series::new(
                "closed loop: −ln(spectral radius)/h, the modes the controller acts on",
                a.ka.sweep.iter().map(|s| s.0).collect(),
                a.ka.sweep.iter().map(|s| decay_rate(s.1, d.h)).collect(),
            )],
            h_lines: vec![RefLine {
                at: 0.0,
                label: "stability limit: 0 (below it the loop is unstable)".into(),
                colour: Some(3),
            }],
            v_lines: vec![RefLine {
                at: 0.0,
                label: "design k_a".into(),
                colour: None,
            }],
            note: Some(format!("The loop is {}.", a.ka.describe())),
            size: (1000, 520),
            ..LineChart::default()
        },
    )?;
    let f_lo = a
        .loop_response
        .first()
        .map_or(0.01, |r| r.1.first().map_or(0.01, |p| p.0));
    let f_hi = a
        .loop_response
        .first()
        .map_or(500.0, |r| r.1.last().map_or(500.0, |p| p.0));
    let loops_svg = write_line(
        out,
        "lqg-loops",
        &LineChart {
            log_x: true,
            title: "Loop gain at each actuator, the other loop closed".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "|L| (dB)".into(),
            series: loop_series(a, |p| p.1)
                .into_iter()
                .chain(std::iter::once(
                    Series::new("0 dB", vec![f_lo, f_hi], vec![0.0, 0.0]).styled(LineStyle {
                        colour: Some(7),
                        dashed: true,
                        ..LineStyle::default()
                    }),
                ))
                .collect(),
            ..LineChart::default()
        },
    )?;
    let phase_svg = write_line(
        out,
        "lqg-loops-phase",
        &LineChart {
            log_x: true,
            title: "Loop phase at each actuator".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "∠L (degrees)".into(),
            series: loop_series(a, |p| p.2),
            ..LineChart::default()
        },
    )?;
    Ok(LqgFigures {
        sim_svg,
        force_svg,
        ka_svg,
        loops_svg,
        phase_svg,
    })
}
