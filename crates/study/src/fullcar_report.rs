//! Result files of `rideheight fullcar --out DIR`: `fullcar.json` and `fullcar.csv` for
//! scripts, `fullcar.html` for people (the modes, every RMS value, the gains), written
//! atomically ([`crate::output::OutputDir`]).

use crate::StudyError;
use crate::fullcar::{FullCarAnalysis, FullCarDesign};
use crate::html::{self, FileLink, Matrix};
use crate::io_error as io;
use std::path::{Path, PathBuf};

#[derive(askama::Template)]
#[template(path = "fullcar.html")]
struct FullCarPage<'a> {
    car: &'a str,
    design: &'a str,
    road: &'a str,
    /// `(Re, Im, Hz, damping, what)`.
    modes: Vec<(String, String, String, String, String)>,
    /// `(name, unit, value, why unbounded)`.
    quantities: Vec<(String, String, String, String)>,
    gains: Matrix,
    files: &'a [FileLink],
}

/// Writes the full car's design and analysis into `dest` and returns the directory.
pub fn write_fullcar(
    car: &str,
    design: &str,
    d: &FullCarDesign,
    an: &FullCarAnalysis,
    json: &serde_json::Value,
    dest: &Path,
) -> Result<PathBuf, StudyError> {
    let out = crate::output::OutputDir::create(dest).map_err(|e| io(dest, e))?;
    out.write(
        "fullcar.json",
        &serde_json::to_string_pretty(json).expect("serializable"),
    )
    .map_err(|e| io(&out.path("fullcar.json"), e))?;
    let mut csv = String::from("name,unit,rms,unbounded_because\n");
    for q in &an.quantities {
        csv.push_str(&format!(
            "{},{},{},{}\n",
            q.name,
            q.unit,
            q.value.map_or(String::new(), |v| format!("{v:e}")),
            q.unbounded_because.as_deref().unwrap_or("").replace(',', ";")
        ));
    }
    out.write("fullcar.csv", &csv)
        .map_err(|e| io(&out.path("fullcar.csv"), e))?;
    let files = [
        FileLink::new("fullcar.csv", "every RMS value with its unit, or why it is unbounded"),
        FileLink::new(
            "fullcar.json",
            "the car, the weights, the gains by state name, the Riccati report, the analysis and the modes",
        ),
    ];
    let page = FullCarPage {
        car,
        design,
        road: &an.road,
        modes: an
            .modes
            .iter()
            .map(|m| {
                (
                    html::fixed(m.eigenvalue[0], 4),
                    html::fixed(m.eigenvalue[1], 4),
                    html::fixed(m.frequency_hz, 2),
                    html::fixed(m.damping_ratio, 3),
                    m.kind.clone(),
                )
            })
            .collect(),
        quantities: an
            .quantities
            .iter()
            .map(|q| {
                (
                    q.name.clone(),
                    q.unit.clone(),
                    q.value.map_or(String::new(), |v| html::sci(v, 6)),
                    q.unbounded_because.clone().unwrap_or_default(),
                )
            })
            .collect(),
        gains: html::matrix(&d.regulator.f1, &d.sys.inputs, &d.sys.states),
        files: &files,
    };
    out.write("fullcar.html", &html::render(&page))
        .map_err(|e| io(&out.path("fullcar.html"), e))?;
    out.commit().map_err(|e| io(dest, e))
}
