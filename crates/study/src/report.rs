//! Writes a study: figures (SVG and PNG), tables (CSV, JSON, Markdown), time series (CSV),
//! `claims.json` and one self-contained `report.html`.

use crate::StudyError;
use crate::output::{OutputDir, csv};
use crate::paper::{PAPER_RHOS, PaperStudy};
use rideheight_control::Mat;
use rideheight_vehicle::MatrixSource;
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::io_error as io;

/// The closed-loop chassis poles (below 100 rad/s, one of each conjugate pair) as text.
fn chassis_poles(reg: &rideheight_control::Regulator) -> Vec<String> {
    reg.closed_loop_poles
        .iter()
        .filter(|e| e.1.abs() < 100.0 && e.1 >= 0.0)
        .map(|e| {
            if e.1 == 0.0 {
                format!("{:.4}", e.0)
            } else {
                format!("{:.4} ± {:.4}i", e.0, e.1)
            }
        })
        .collect()
}

fn rho_label(r: f64) -> String {
    format!("ρ = 1e{}", r.log10().round() as i32)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

fn mat_html(m: &Mat, rows: &[String], cols: &[String]) -> String {
    let mut s = String::from("<table class=\"mat\"><tr><th></th>");
    for c in cols {
        let _ = write!(s, "<th>{}</th>", esc(c));
    }
    s.push_str("</tr>");
    for i in 0..m.nrows() {
        let _ = write!(s, "<tr><th>{}</th>", esc(&rows[i]));
        for j in 0..m.ncols() {
            let v = m[(i, j)];
            let _ = write!(s, "<td>{}</td>", if v == 0.0 { "0".into() } else { format!("{v:.6e}") });
        }
        s.push_str("</tr>");
    }
    s.push_str("</table>");
    s
}

struct Figures {
    /// (file stem, caption, svg), from [`crate::paper_figures::write_paper_figures`]
    items: Vec<(String, String, String)>,
}

/// Writes everything into `dest` atomically and returns the path of `report.html`.
pub fn write_study(study: &PaperStudy, dest: &Path, elapsed_s: f64) -> Result<PathBuf, StudyError> {
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let w = |name: &str, text: &str| out.write(name, text).map_err(|e| io(&out.path(name), e));
    let mut figs = Figures { items: Vec::new() };
    let d0 = &study.designs;
    let t = &d0[0].initial.t;
    // Figures 8–12 and the road figures, with their captions.
    for f in crate::paper_figures::write_paper_figures(&out, study)? {
        figs.items.push((f.stem, f.caption, f.svg));
    }
    // Road responses at ρ = 1e6.
    if let Some(d) = d0.iter().find(|d| (d.rho / 1e6 - 1.0).abs() < 1e-9) {
        for (sc, r) in &d.road_examples {
            let stem = crate::paper_figures::road_stem(sc);
            let mut header = vec![
                "t_s".to_string(),
                "w_f_m".into(),
                "w_r_m".into(),
                "x1_m".into(),
                "x5_m".into(),
                "cpdp_m".into(),
                "pitch_rad".into(),
                "F_f_N".into(),
                "F_r_N".into(),
            ];
            header.truncate(9);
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
    let mut header = vec!["t_s".to_string()];
    for what in ["pitch_rad", "cpdp_m", "F_f_N", "F_r_N"] {
        for d in d0 {
            header.push(format!("{what}_rho1e{}", d.rho.log10().round() as i32));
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
    let mut gh = vec!["rho".to_string()];
    for i in &inputs {
        for s in &states {
            gh.push(format!("F1_{i}_{s}"));
        }
    }
    for i in &inputs {
        for s in ["w_f", "w_r"] {
            gh.push(format!("F2_{i}_{s}"));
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
    for s in &states {
        let _ = write!(md, " {s} |");
    }
    md.push_str(" F2 (w_f, w_r) | closed-loop chassis poles |\n|---|---|");
    for _ in &states {
        md.push_str("---|");
    }
    md.push_str("---|---|\n");
    for d in d0 {
        let chassis = chassis_poles(&d.reg);
        for (i, name) in inputs.iter().enumerate() {
            let _ = write!(
                md,
                "| {} | {name} |",
                if i == 0 {
                    format!("1e{}", d.rho.log10().round() as i32)
                } else {
                    String::new()
                }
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
        &serde_json::to_string_pretty(&json!({"states": states, "inputs": inputs, "designs": designs_json}))
            .expect("serializable"),
    )?;
    w(
        "claims.json",
        &serde_json::to_string_pretty(&study.claims).expect("serializable"),
    )?;
    w("car.toml", &study.car.to_toml_commented())?;
    // The HTML page.
    let html = html(study, &figs, &md, elapsed_s);
    w("report.html", &html)?;
    let final_dir = out.commit().map_err(|e| io(dest, e))?;
    Ok(final_dir.join("report.html"))
}

fn html(study: &PaperStudy, figs: &Figures, _md: &str, elapsed_s: f64) -> String {
    let passed = study.claims.iter().filter(|c| c.passed).count();
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>rideheight: Metz &amp; Maddock (1986), end to end</title>
<style>body{{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}}
h1{{font-size:1.6em}}h2{{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}}table{{border-collapse:collapse;margin:.8em 0}}
td,th{{border:1px solid #ccc;padding:.25em .5em;font-size:.9em;text-align:right}}th{{background:#f4f4f4}}
.mat td{{font-family:monospace;font-size:.8em}}pre{{background:#f7f7f7;padding:.8em;overflow-x:auto}}
.pass{{color:#0a0;font-weight:bold}}.fail{{color:#c00;font-weight:bold}}td.l{{text-align:left}}figure{{margin:1.5em 0}}figcaption{{font-size:.9em;color:#555}}
.note{{background:#fff8e0;border-left:4px solid #e0b000;padding:.6em 1em}}</style></head><body>
<h1>Optimal ride height and pitch control: Metz &amp; Maddock (1986), end to end</h1>
<p>D. Metz and J. Maddock, “Optimal ride height and pitch control for championship race cars”, <i>Automatica</i> 22(5), 509–520, 1986 — recomputed by rideheight {ver}. Car: <b>{name}</b>. Matrices: <b>{src}</b>. Claims supported by the computation: <b>{passed} of {total}</b>. Run time {elapsed:.2} s.</p>
"#,
        ver = env!("CARGO_PKG_VERSION"),
        name = esc(&study.car.name),
        src = match study.source {
            MatrixSource::Derived => "derived from the parameters (eqs. 9–16)",
            MatrixSource::Printed => "as printed in the paper (rounded, without the (k_a/I)·d² term)",
        },
        total = study.claims.len(),
        elapsed = elapsed_s,
    );
    // Car.
    s.push_str("<h2>The car</h2><pre>");
    s.push_str(&esc(&study.car.show()));
    s.push_str("</pre>");
    // Equations.
    s.push_str(
        r#"<h2>The model and the regulator</h2><pre>x1' = x2                       x2' = (k_f/m_f)(w_f − x1) + F_f/m_f
x3' = x4                       x4' = (k_a/m_2)(x3 − d·x7) − (F_f + F_r)/m_2
x5' = x6                       x6' = (k_r/m_r)(w_r − x5) + F_r/m_r
x7' = x8                       x8' = −(k_a/I)·d·(x3 − d·x7) + (F_r·l_r − F_f·l_f)/I        (9)–(16)
y1 = x3 − d·x7 (CPDP),  y2 = x7 (pitch),  d = p_f − l_f                                         (17)
road: w = x_d,  x_d' = A_d·x_d + r,  A_d = −road_pole·I, r white                               (21)–(22)
cost: J = E{∫ yᵀQy + uᵀRu dt},  R = I,  Q = ρ·I
u = −F1·x − F2·x_d,  F1 = R⁻¹BᵀP11,  F2 = R⁻¹BᵀP12
(27) 0 = CᵀQC − P11·B·R⁻¹·Bᵀ·P11 + AᵀP11 + P11·A         (CARE: Schur method + Newton refinement)
(28) 0 = P11·E + (A − B·F1)ᵀP12 + P12·A_d                (Sylvester: Bartels–Stewart)</pre>"#,
    );
    let states: Vec<String> = study.sys.states.iter().map(|x| x.name.clone()).collect();
    let inputs: Vec<String> = study.sys.inputs.iter().map(|x| x.name.clone()).collect();
    let _ = write!(
        s,
        "<p>State matrix A:</p>{}<p>Input matrix B:</p>{}",
        mat_html(&study.sys.a, &states, &states),
        mat_html(&study.sys.b, &states, &inputs)
    );
    if let Some(d) = study.designs.first() {
        let tyres: Vec<String> = d.reg.unmoved_modes().iter().map(|m| esc(&m.to_string())).collect();
        let _ = write!(
            s,
            r#"<p class="note"><b>What the regulator leaves alone.</b> {}<br>Modes left where they are: {}.</p>"#,
            esc(d.reg.riccati.as_ref().map_or("", |r| r.statement.as_str())),
            tyres.join("; ")
        );
    }
    // Gains.
    s.push_str("<h2>Gains and poles at the paper's four ρ</h2>");
    for d in &study.designs {
        let chassis = chassis_poles(&d.reg);
        let _ = write!(
            s,
            "<h3>{}</h3><p>F1 (N per state unit):</p>{}<p>F2: max |F2| = {:.1e}. Closed-loop chassis poles: {}. CARE relative residual {:.1e}, {}.</p>",
            rho_label(d.rho),
            mat_html(&d.reg.f1, &inputs, &states),
            d.reg.f2.amax(),
            chassis.join("; "),
            d.reg.riccati.as_ref().map_or(0.0, |r| r.relative_residual),
            esc(d.reg.riccati.as_ref().map_or("", |r| r.method.as_str()))
        );
    }
    // Figures.
    s.push_str("<h2>Figures</h2>");
    for (stem, title, svg) in &figs.items {
        let body = svg.find("<svg").map_or(svg.as_str(), |i| &svg[i..]);
        let _ = write!(
            s,
            "<figure id=\"{stem}\">{body}<figcaption>{} — <a href=\"{stem}.svg\">SVG</a>, <a href=\"{stem}.png\">PNG</a></figcaption></figure>",
            esc(title)
        );
    }
    // Claims.
    s.push_str(
        "<h2>The paper's claims, checked</h2><table><tr><th>claim</th><th>evidence (computed)</th><th>result</th></tr>",
    );
    for c in &study.claims {
        let _ = write!(
            s,
            "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"{}\">{}</td></tr>",
            esc(&c.statement),
            esc(&c.evidence),
            if c.passed { "pass" } else { "fail" },
            if c.passed { "pass" } else { "FAIL" }
        );
    }
    s.push_str("</table>");
    let _ = write!(
        s,
        "<h2>Files</h2><p>gains.csv, gains.json, gains.md (the four ρ); sweep_gains.csv, sweep_poles.csv ({} ρ); initial_pitch.csv (10 s at {} s steps); road-*.csv; claims.json; car.toml (the car as run). Paper ρ: {:?}.</p></body></html>",
        study.sweep.len(),
        study.options.step,
        PAPER_RHOS
    );
    s
}
