//! Writes a study: figures (SVG and PNG), tables (CSV, JSON, Markdown), time series (CSV),
//! `claims.json` and one self-contained `report.html`.

use crate::StudyError;
use crate::claims::Claim;
use crate::html::{self, Figure, FileLink, Label, Matrix, ModeLine, csv_cell, csv_column};
use crate::output::{OutputDir, csv};
use crate::paper::{PAPER_RHOS, PaperStudy};
use askama::Template;
use rideheight_control::{Mat, Signal};
use rideheight_vehicle::MatrixSource;
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::io_error as io;

/// The closed-loop chassis poles (the modes the car's model marks as chassis modes,
/// [`rideheight_control::StateSpace::chassis_flags`]; one of each conjugate pair) as text.
fn chassis_poles(sys: &rideheight_control::StateSpace, reg: &rideheight_control::Regulator) -> Vec<String> {
    let flags = sys.chassis_flags(&(&sys.a - &sys.b * &reg.f1), &reg.closed_loop_poles);
    reg.closed_loop_poles
        .iter()
        .zip(flags)
        .filter(|(e, chassis)| *chassis && e.1 >= 0.0)
        .map(|(e, _)| {
            if e.1 == 0.0 {
                html::fixed(e.0, 4)
            } else {
                format!("{} ± {}i", html::fixed(e.0, 4), html::fixed(e.1, 4))
            }
        })
        .collect()
}

fn rho_label(r: f64) -> String {
    format!("ρ = 1e{}", r.log10().round() as i32)
}

struct Figures {
    /// From [`crate::paper_figures::write_paper_figures`].
    items: Vec<Figure>,
}

/// How long the run took, as the page says it.
#[derive(Clone, Copy)]
enum Timing {
    /// The computation's time (s) only.
    Computed(f64),
    /// The computation's time (s) and when the run started (the page measures to itself).
    Run { computed: f64, started: Instant },
}

/// Writes everything into `dest` atomically and returns the path of `report.html`;
/// `elapsed_s` is the computation's time (designs, simulations, claims), and the page says
/// so ([`write_study_timed`] measures the whole run).
pub fn write_study(study: &PaperStudy, dest: &Path, elapsed_s: f64) -> Result<PathBuf, StudyError> {
    write(study, dest, Timing::Computed(elapsed_s))
}

/// As [`write_study`], for a run that started at `started` and spent `computed_s` in the
/// computation: the page gives the run time from `started` to the writing of the page, as
/// `rideheight paper` measures it, and the computation's part of it.
pub fn write_study_timed(
    study: &PaperStudy,
    dest: &Path,
    started: Instant,
    computed_s: f64,
) -> Result<PathBuf, StudyError> {
    write(
        study,
        dest,
        Timing::Run {
            computed: computed_s,
            started,
        },
    )
}

fn write(study: &PaperStudy, dest: &Path, timing: Timing) -> Result<PathBuf, StudyError> {
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let w = |name: &str, text: &str| out.write(name, text).map_err(|e| io(&out.path(name), e));
    let mut figs = Figures { items: Vec::new() };
    let d0 = &study.designs;
    let t = &d0[0].initial.t;
    // Figures 8–12 and the road figures, with their captions.
    for f in crate::paper_figures::write_paper_figures(&out, study)? {
        figs.items.push(Figure::new(&f.stem, &f.svg, f.caption));
    }
    // The time column of the CSV files.
    let time = Signal::new("t", "s", "time");
    let mut road_files = Vec::new();
    // Road responses at ρ = 1e6.
    if let Some(d) = d0.iter().find(|d| (d.rho / 1e6 - 1.0).abs() < 1e-9) {
        for (sc, r) in &d.road_examples {
            let stem = crate::paper_figures::road_stem(sc);
            let sys = &study.sys;
            let header: Vec<String> = [
                (&time, ""),
                (&sys.disturbances[0], ""),
                (&sys.disturbances[1], ""),
                (&sys.states[0], ""),
                (&sys.states[4], ""),
                (&sys.outputs[0], ""),
                (&sys.outputs[1], ""),
                (&sys.inputs[0], ""),
                (&sys.inputs[1], ""),
            ]
            .iter()
            .map(|(s, suffix)| csv_column(s, suffix))
            .collect();
            road_files.push(format!("{stem}-rho1e6.csv"));
            w(
                &format!("{stem}-rho1e6.csv"),
                &csv(
                    &header,
                    (0..r.t.len()).map(|k| {
                        vec![
                            r.t[k],
                            r.w[(0, k)],
                            r.w[(1, k)],
                            r.x[(0, k)],
                            r.x[(4, k)],
                            r.y[(0, k)],
                            r.y[(1, k)],
                            r.u[(0, k)],
                            r.u[(1, k)],
                        ]
                    }),
                ),
            )?;
        }
    }
    // Time series of the initial-pitch case.
    let sys = &study.sys;
    let mut header = vec![csv_column(&time, "")];
    for what in [&sys.outputs[1], &sys.outputs[0], &sys.inputs[0], &sys.inputs[1]] {
        for d in d0 {
            header.push(csv_column(what, &format!(" at rho = {}", html::power(d.rho))));
        }
    }
    w(
        "initial_pitch.csv",
        &csv(
            &header,
            (0..t.len()).map(|k| {
                let mut row = vec![t[k]];
                for sel in 0..4 {
                    for d in d0 {
                        row.push(match sel {
                            0 => d.initial.y[(1, k)],
                            1 => d.initial.y[(0, k)],
                            2 => d.initial.u[(0, k)],
                            _ => d.initial.u[(1, k)],
                        });
                    }
                }
                row
            }),
        ),
    )?;
    // Gains and poles.
    let states: Vec<String> = study.sys.states.iter().map(|s| s.name.clone()).collect();
    let inputs: Vec<String> = study.sys.inputs.iter().map(|s| s.name.clone()).collect();
    let gain_unit = |u: &Signal, x: &Signal| {
        if x.unit.contains('/') {
            format!("{}/({})", u.unit, x.unit)
        } else {
            format!("{}/{}", u.unit, x.unit)
        }
    };
    let gain_column = |f: &str, u: &Signal, x: &Signal| {
        csv_cell(&format!(
            "{f} from {} {} to {} {} ({})",
            x.name,
            x.description,
            u.name,
            u.description,
            gain_unit(u, x)
        ))
    };
    let mut gh = vec!["rho".to_string()];
    for u in &study.sys.inputs {
        for x in &study.sys.states {
            gh.push(gain_column("F1", u, x));
        }
    }
    for u in &study.sys.inputs {
        for x in &study.sys.disturbances {
            gh.push(gain_column("F2", u, x));
        }
    }
    let gain_row = |rho: f64, f1: &Mat, f2: &Mat| {
        let mut r = vec![rho];
        r.extend(
            (0..f1.nrows())
                .flat_map(|i| (0..f1.ncols()).map(move |j| (i, j)))
                .map(|(i, j)| f1[(i, j)]),
        );
        r.extend(
            (0..f2.nrows())
                .flat_map(|i| (0..f2.ncols()).map(move |j| (i, j)))
                .map(|(i, j)| f2[(i, j)]),
        );
        r
    };
    w(
        "gains.csv",
        &csv(&gh, d0.iter().map(|d| gain_row(d.rho, &d.reg.f1, &d.reg.f2))),
    )?;
    w(
        "sweep_gains.csv",
        &csv(
            &gh,
            study.sweep.iter().map(|p| {
                let mut r = vec![p.rho];
                r.extend(p.f1.iter().flatten());
                r.extend(p.f2.iter().flatten());
                r
            }),
        ),
    )?;
    let mut poles = String::from("rho,index,re,im\n");
    for p in &study.sweep {
        for (k, e) in p.poles.iter().enumerate() {
            let _ = writeln!(poles, "{:.10e},{k},{:.10e},{:.10e}", p.rho, e[0], e[1]);
        }
    }
    w("sweep_poles.csv", &poles)?;
    let mut md = String::from("| ρ | input |");
    for x in &study.sys.states {
        let _ = write!(md, " {} |", Label::of(x).text());
    }
    let _ = write!(
        md,
        " F2 ({}) | closed-loop chassis poles |\n|---|---|",
        study
            .sys
            .disturbances
            .iter()
            .map(|w| w.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    for _ in &states {
        md.push_str("---|");
    }
    md.push_str("---|---|\n");
    for d in d0 {
        let chassis = chassis_poles(&study.sys, &d.reg);
        for i in 0..inputs.len() {
            let _ = write!(
                md,
                "| {} | {} |",
                if i == 0 {
                    format!("1e{}", d.rho.log10().round() as i32)
                } else {
                    String::new()
                },
                Label::of(&study.sys.inputs[i]).text()
            );
            for j in 0..states.len() {
                let _ = write!(md, " {:.6e} |", d.reg.f1[(i, j)]);
            }
            let _ = writeln!(
                md,
                " {:.1e}, {:.1e} | {} |",
                d.reg.f2[(i, 0)],
                d.reg.f2[(i, 1)],
                if i == 0 { chassis.join("; ") } else { String::new() }
            );
        }
    }
    w("gains.md", &md)?;
    let designs_json: Vec<serde_json::Value> = d0
        .iter()
        .map(|d| {
            json!({
                "rho": d.rho,
                "F1": crate::sweep::rows(&d.reg.f1),
                "F2": crate::sweep::rows(&d.reg.f2),
                "closed_loop_poles": d.reg.closed_loop_poles.iter().map(|e| [e.0, e.1]).collect::<Vec<_>>(),
                "riccati": d.reg.riccati,
                "sylvester_relative_residual": d.reg.sylvester_residual,
                "initial_pitch_metrics": d.metrics,
                "road": d.road,
            })
        })
        .collect();
    w(
        "gains.json",
        &serde_json::to_string_pretty(&json!({
            "states": states,
            "inputs": inputs,
            "state_signals": study.sys.states,
            "input_signals": study.sys.inputs,
            "disturbance_signals": study.sys.disturbances,
            "designs": designs_json,
        }))
        .expect("serializable"),
    )?;
    w(
        "claims.json",
        &serde_json::to_string_pretty(&study.claims).expect("serializable"),
    )?;
    w("car.toml", &study.car.to_toml_commented())?;
    // The HTML page.
    let mut files = vec![
        FileLink::new(
            "gains.csv",
            format!("F1 and F2 at the paper's four ρ ({})", html::power_list(&PAPER_RHOS)),
        ),
        FileLink::new(
            "gains.json",
            "the same with the closed-loop poles, the Riccati reports and the initial-pitch metrics",
        ),
        FileLink::new("gains.md", "the gains and chassis poles as a Markdown table"),
        FileLink::new(
            "sweep_gains.csv",
            format!("F1 and F2 at the {} ρ of the sweep", study.sweep.len()),
        ),
        FileLink::new(
            "sweep_poles.csv",
            format!("the closed-loop poles at the {} ρ of the sweep", study.sweep.len()),
        ),
        FileLink::new(
            "initial_pitch.csv",
            format!(
                "the initial-pitch response, {} at {} steps: pitch, CPDP and both forces at each ρ",
                html::duration(study.options.duration),
                html::duration(study.options.step)
            ),
        ),
    ];
    files.extend(
        road_files
            .iter()
            .map(|f| FileLink::new(f.clone(), "a road response at ρ = 1e6 (road, wheels, chassis, forces)")),
    );
    files.push(FileLink::new(
        "claims.json",
        "the claims with their evidence and verdicts",
    ));
    files.push(FileLink::new("car.toml", "the car as run"));
    let html = page(study, &figs, &files, timing);
    w("report.html", &html)?;
    let final_dir = out.commit().map_err(|e| io(dest, e))?;
    Ok(final_dir.join("report.html"))
}

/// One row of the car table.
struct CarRow {
    key: &'static str,
    given: String,
    si: String,
    description: &'static str,
}

/// What the regulator leaves alone.
struct LeftAlone {
    statement: String,
    modes: Vec<ModeLine>,
    mirrored: Vec<ModeLine>,
}

/// One of the paper's four designs.
struct DesignView {
    title: String,
    f1: Matrix,
    f2_max: String,
    chassis: String,
    residual: String,
    method: String,
}

#[derive(Template)]
#[template(path = "report.html")]
struct ReportPage<'a> {
    version: &'static str,
    car_name: &'a str,
    source: &'static str,
    passed: usize,
    total: usize,
    timing: String,
    sources: Option<&'static str>,
    car: Vec<CarRow>,
    a: Matrix,
    b: Matrix,
    left_alone: Option<LeftAlone>,
    designs: Vec<DesignView>,
    figures: &'a [Figure],
    claims: &'a [Claim],
    files: &'a [FileLink],
}

/// The statement of a Riccati report without its lists of modes (the page lists them once,
/// with names).
fn statement_without_lists(r: &rideheight_equations::RiccatiReport) -> String {
    let mut s = r.statement.clone();
    for modes in [&r.boundary_modes, &r.mirrored_modes] {
        if !modes.is_empty() {
            s = s.replace(&format!(" ({})", rideheight_equations::mode::list(modes)), "");
        }
    }
    s
}

fn page(study: &PaperStudy, figs: &Figures, files: &[FileLink], timing: Timing) -> String {
    let sys = &study.sys;
    let timing = match timing {
        Timing::Computed(s) => format!(
            "Computation time {s:.2} s (designs, simulations and claims; not drawing the figures and writing the files)."
        ),
        Timing::Run { computed, started } => format!(
            "Run time {:.2} s from the start to the writing of this page ({computed:.2} s computing, the rest drawing the figures and writing the files).",
            started.elapsed().as_secs_f64()
        ),
    };
    let left_alone = study
        .designs
        .first()
        .and_then(|d| d.reg.riccati.as_ref())
        .map(|r| LeftAlone {
            statement: statement_without_lists(r),
            modes: html::continuous_modes(&r.unmoved_modes, &sys.states),
            mirrored: html::continuous_modes(&r.mirrored_modes, &sys.states),
        });
    let designs = study
        .designs
        .iter()
        .map(|d| DesignView {
            title: rho_label(d.rho),
            f1: html::matrix(&d.reg.f1, &sys.inputs, &sys.states),
            f2_max: html::sci(d.reg.f2.amax(), 1),
            chassis: chassis_poles(&study.sys, &d.reg).join("; "),
            residual: html::sci(d.reg.riccati.as_ref().map_or(0.0, |r| r.relative_residual), 1),
            method: d.reg.riccati.as_ref().map_or(String::new(), |r| r.method.clone()),
        })
        .collect();
    html::render(&ReportPage {
        version: env!("CARGO_PKG_VERSION"),
        car_name: &study.car.name,
        source: match study.source {
            MatrixSource::Derived => "derived from the parameters (eqs. 9–16)",
            MatrixSource::Printed => "as printed in the paper (rounded, without the (k_a/I)·d² term)",
        },
        passed: study.claims.iter().filter(|c| c.passed).count(),
        total: study.claims.len(),
        timing,
        sources: study.car.sources(),
        car: study
            .car
            .values()
            .into_iter()
            .map(|v| CarRow {
                key: v.key,
                given: format!("{} {}", rideheight_vehicle::car::trim_float(v.given), v.given_unit),
                si: format!("{:.6} {}", v.si, v.si_unit),
                description: v.description,
            })
            .collect(),
        a: html::matrix(&sys.a, &sys.states, &sys.states),
        b: html::matrix(&sys.b, &sys.states, &sys.inputs),
        left_alone,
        designs,
        figures: &figs.items,
        claims: &study.claims,
        files,
    })
}
