//! Result files of `rideheight analyze --out DIR`: the stationary statistics as JSON and CSV
//! for scripts and one HTML page for people, with the Monte Carlo cross-check beside the
//! exact values when it was run; written atomically ([`OutputDir`]).

use crate::StudyError;
use crate::analysis::Analysis;
use crate::html::{self, FileLink};
use crate::output::OutputDir;
use askama::Template;
use rideheight_vehicle::HalfCarParams;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::io_error as io;

/// One quantity of the page.
struct QuantityRow {
    name: String,
    unit: String,
    /// The exact value, formatted (None: unbounded).
    value: Option<String>,
    because: String,
    /// The Monte Carlo cell where a cross-check was run.
    mc: Option<String>,
}

#[derive(Template)]
#[template(path = "analyze.html")]
struct AnalyzePage<'a> {
    car: &'a str,
    design: &'a str,
    road: &'a str,
    road_rms: String,
    tracks: &'a str,
    warnings: &'a [String],
    mc_header: Option<String>,
    quantities: Vec<QuantityRow>,
    files: &'a [FileLink],
}

/// A Monte Carlo cross-check to show beside the exact values.
#[derive(Clone, Copy, Debug)]
pub struct MonteCarloRun<'a> {
    /// `(name, mean, standard error)` per quantity.
    pub rows: &'a [(String, f64, f64)],
    /// Number of seeded runs.
    pub runs: usize,
    /// Length of each run (s).
    pub seconds: f64,
    /// Seed of the first run (run k uses seed + k).
    pub seed: u64,
}

/// Writes `analyze.json`, `analyze.csv` and `analyze.html` into `dest` (replaced atomically),
/// with the Monte Carlo cross-check if one was made.
pub fn write_analysis(
    p: &HalfCarParams,
    an: &Analysis,
    mc: Option<MonteCarloRun<'_>>,
    dest: &Path,
) -> Result<PathBuf, StudyError> {
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let mc_rows = mc.map(|m| m.rows);
    let json = serde_json::json!({
        "car": p,
        "analysis": an,
        "monte_carlo": mc.map(|m| serde_json::json!({
            "runs": m.runs,
            "seconds_each": m.seconds,
            "first_seed": m.seed,
            "quantities": m.rows.iter().map(|(n, mean, se)| serde_json::json!({"name": n, "mean": mean, "standard_error": se})).collect::<Vec<_>>(),
        })),
    });
    out.write(
        "analyze.json",
        &serde_json::to_string_pretty(&json).expect("serializable"),
    )
    .map_err(|e| io(&out.path("analyze.json"), e))?;
    let mut csv = String::from("name,unit,value,unbounded_because,monte_carlo_mean,monte_carlo_standard_error\n");
    for q in &an.quantities {
        let m = mc_rows.and_then(|rows| rows.iter().find(|r| r.0 == q.name));
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{}",
            q.name,
            q.unit,
            q.value.map_or(String::new(), |v| format!("{v:e}")),
            q.unbounded_because.as_deref().unwrap_or("").replace(',', ";"),
            m.map_or(String::new(), |r| format!("{:e}", r.1)),
            m.map_or(String::new(), |r| format!("{:e}", r.2)),
        );
    }
    out.write("analyze.csv", &csv)
        .map_err(|e| io(&out.path("analyze.csv"), e))?;
    let files = [
        FileLink::new(
            "analyze.csv",
            "every quantity with its unit, exact value or why it is unbounded, and the Monte Carlo mean and standard error where run",
        ),
        FileLink::new("analyze.json", "the same with the car and the design"),
    ];
    let html = html::render(&AnalyzePage {
        car: &p.name,
        design: &an.design,
        road: &an.road,
        road_rms: format!("{:.4}", an.road_rms),
        tracks: &an.tracks,
        warnings: &an.warnings,
        mc_header: mc.map(|m| format!("Monte Carlo ({} seeded runs of {} s): mean ± standard error (its distance from the exact value in standard errors)", m.runs, html::human(m.seconds))),
        quantities: an
            .quantities
            .iter()
            .map(|q| QuantityRow {
                name: q.name.clone(),
                unit: q.unit.clone(),
                value: q.value.map(|v| html::sci(v, 6)),
                because: q.unbounded_because.clone().unwrap_or_default(),
                mc: mc.map(|_| {
                    mc_rows
                        .and_then(|rows| rows.iter().find(|r| r.0 == q.name))
                        .map_or("—".to_string(), |r| {
                            let off = match q.value {
                                Some(0.0) => " (exactly 0: the sample is the simulation's rounding)".into(),
                                Some(v) if r.2 > 0.0 => format!(" ({:+.1} s.e.)", (r.1 - v) / r.2),
                                Some(_) => String::new(),
                                None => " (grows with the run)".into(),
                            };
                            format!("{} ± {}{off}", html::sci(r.1, 6), html::sci(r.2, 1))
                        })
                }),
            })
            .collect(),
        files: &files,
    });
    out.write("analyze.html", &html)
        .map_err(|e| io(&out.path("analyze.html"), e))?;
    out.commit().map_err(|e| io(dest, e))
}
