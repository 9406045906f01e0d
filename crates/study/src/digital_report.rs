//! Result files of `rideheight digital` and `rideheight lqg`: CSV and JSON for scripts, SVG
//! and PNG figures and one HTML page for people, written atomically ([`OutputDir`]).

use crate::StudyError;
use crate::digital::{DelayStudy, LqgAnalysis, LqgDesign};
use crate::html::{self, Figure, FileLink, ModeLine, csv_column};
use crate::output::{OutputDir, csv};
use askama::Template;
use rideheight_control::Signal;
use rideheight_control::margins::Margins;
use rideheight_control::sampled::SampledRun;
use rideheight_vehicle::HalfCarParams;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::io_error as io;

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) => html::fixed(x, digits),
        None => "—".into(),
    }
}

/// The design at the chosen `(h, τ)`, summarised for the page and the JSON.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DelayDesignSummary {
    /// Sample period (s).
    pub h: f64,
    /// Computation delay (s).
    pub tau: f64,
    /// The gain on `z = [x; u_{k−1}]` (row-major).
    pub k: Vec<Vec<f64>>,
    /// The design-model state names of `z`.
    pub states: Vec<String>,
    /// Spectral radius of the delay-aware closed loop.
    pub aware_radius: f64,
    /// Its cost over the continuous optimum.
    pub aware_cost_ratio: Option<f64>,
    /// Spectral radius of the naive loop.
    pub naive_radius: f64,
    /// Its cost over the continuous optimum.
    pub naive_cost_ratio: Option<f64>,
    /// Why the run is legitimate but degraded (shown at the top of the page).
    pub warnings: Vec<String>,
}

/// Writes the delay study of either car (`p`: its parameters, recorded in the JSON; `name`:
/// its name) into `dest` (replaced atomically); returns the directory.
pub fn write_delay_study<C: serde::Serialize>(
    p: &C,
    name: &str,
    design: &DelayDesignSummary,
    st: &DelayStudy,
    dest: &Path,
) -> Result<PathBuf, StudyError> {
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let header: Vec<String> = [
        "h_s",
        "tau_over_h",
        "naive_spectral_radius",
        "naive_cost_ratio",
        "aware_spectral_radius",
        "aware_cost_ratio",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let text = csv(
        &header,
        st.points.iter().map(|pt| {
            vec![
                pt.h,
                pt.tau_fraction,
                pt.naive_radius,
                pt.naive_cost_ratio.unwrap_or(f64::NAN),
                pt.aware_radius,
                pt.aware_cost_ratio.unwrap_or(f64::NAN),
            ]
        }),
    );
    out.write("digital.csv", &text)
        .map_err(|e| io(&out.path("digital.csv"), e))?;
    let json = serde_json::json!({"car": p, "design": design, "study": st});
    out.write(
        "digital.json",
        &serde_json::to_string_pretty(&json).expect("serializable"),
    )
    .map_err(|e| io(&out.path("digital.json"), e))?;
    let crate::digital_figures::DelayFigures {
        cost_svg,
        radius_svg,
        shown,
    } = crate::digital_figures::write_delay_figures(&out, st)?;
    let shown_text = shown.iter().map(|f| f.to_string()).collect::<Vec<_>>().join(", ");
    let figures = vec![
        Figure::new(
            "digital-cost",
            &cost_svg,
            format!(
                "Extra cost in % over the continuous optimum; a naive line ends where its loop goes unstable. Shown: τ/h = {shown_text}; digital.csv has every fraction."
            ),
        ),
        Figure::new("digital-radius", &radius_svg, "Spectral radius of Φ_z − Γ_z·K."),
    ];
    let files = [
        FileLink::new(
            "digital.csv",
            "spectral radius and cost of both designs at every sample period and delay fraction of the grid",
        ),
        FileLink::new(
            "digital.json",
            "the same with the car, the design at the chosen h and τ (its gain and state names) and the naive design's limits",
        ),
    ];
    let html = html::render(&DigitalPage {
        car: name,
        theta0: st.theta0.to_string(),
        continuous_cost: html::sci(st.continuous_cost, 6),
        states: st.states,
        warnings: &design.warnings,
        h_ms: html::human(design.h * 1e3),
        tau_ms: html::human(design.tau * 1e3),
        aware_radius: html::fixed(design.aware_radius, 6),
        aware_cost: fmt_opt(design.aware_cost_ratio, 6),
        naive_radius: html::fixed(design.naive_radius, 6),
        naive_cost: fmt_opt(design.naive_cost_ratio, 6),
        limits: st
            .naive_limits
            .iter()
            .map(|l| (l.tau_fraction.to_string(), st.describe_naive_limit(l)))
            .collect(),
        aware_stable: st.points.iter().all(|pt| pt.aware_radius < 1.0),
        figures,
        files: &files,
    });
    out.write("digital.html", &html)
        .map_err(|e| io(&out.path("digital.html"), e))?;
    out.commit().map_err(|e| io(dest, e))
}

/// Writes the LQG design and analysis into `dest` (replaced atomically).
pub fn write_lqg(
    p: &HalfCarParams,
    d: &LqgDesign,
    a: &LqgAnalysis,
    run: &SampledRun,
    dest: &Path,
) -> Result<PathBuf, StudyError> {
    let out = OutputDir::create(dest).map_err(|e| io(dest, e))?;
    let sensors: Vec<&str> = d.sensors.sensors.iter().map(|s| s.name()).collect();
    let mat = |m: &rideheight_control::Mat| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
            .collect()
    };
    let json = serde_json::json!({
        "car": p,
        "sample_period": d.h,
        "delay": d.tau,
        "sensors": sensors,
        "sensor_sigma": d.sensors.sigma,
        "states": crate::digital::z_states(&d.plant).iter().map(|s| &s.name).collect::<Vec<_>>(),
        "state_signals": crate::digital::z_states(&d.plant),
        "phi": mat(&d.design.phi), "gamma": mat(&d.design.gamma), "c": mat(&d.design.c),
        "k": mat(&d.design.k), "l": mat(&d.design.l),
        "unobservable": d.detectability.unobservable,
        "analysis": a,
    });
    out.write("lqg.json", &serde_json::to_string_pretty(&json).expect("serializable"))
        .map_err(|e| io(&out.path("lqg.json"), e))?;
    // Time series of the simulation.
    let periods = run.u.ncols();
    let y = &d.plant.full_cost * &run.x;
    // The signals of the car's model: its outputs (the rows of `full_cost`) and the commanded
    // forces the controller sends.
    let sys = rideheight_vehicle::model(p);
    let header: Vec<String> = [
        &Signal::new("t", "s", "time"),
        &sys.outputs[0],
        &sys.outputs[1],
        &sys.inputs[0],
        &sys.inputs[1],
    ]
    .iter()
    .map(|s| csv_column(s, ""))
    .collect();
    let text = csv(
        &header,
        (0..periods).map(|k| vec![k as f64 * d.h, y[(0, k)], y[(1, k)], run.u[(0, k)], run.u[(1, k)]]),
    );
    out.write("lqg-sim.csv", &text)
        .map_err(|e| io(&out.path("lqg-sim.csv"), e))?;
    let ka_text = csv(
        &["ka_change_percent".to_string(), "spectral_radius".to_string()],
        a.ka.sweep.iter().map(|s| vec![s.0, s.1]),
    );
    out.write("lqg-ka.csv", &ka_text)
        .map_err(|e| io(&out.path("lqg-ka.csv"), e))?;
    // Figures.
    let crate::digital_figures::LqgFigures {
        sim_svg,
        force_svg,
        ka_svg,
        loops_svg,
        phase_svg,
    } = crate::digital_figures::write_lqg_figures(&out, d, a, run)?;
    let loop_csv = {
        let mut t = String::from("actuator,frequency_hz,gain_db,phase_deg\n");
        for (name, r) in &a.loop_response {
            for p in r {
                let _ = writeln!(t, "{},{:e},{:e},{:e}", name.replace(' ', "_"), p.0, p.1, p.2);
            }
        }
        t
    };
    out.write("lqg-loops.csv", &loop_csv)
        .map_err(|e| io(&out.path("lqg-loops.csv"), e))?;
    let zs = crate::digital::z_states(&d.plant);
    let unmoved: Vec<crate::html::SampledMode> = a
        .unmoved
        .iter()
        .zip(&d.regulator.riccati.report.unmoved_modes)
        .map(|(s, m)| (s.z, s.s, s.frequency_hz, m.states.iter().map(|x| x.0).collect()))
        .collect();
    let limits = match p.force_limit {
        [Some(f), Some(r)] => format!("±{f:.0} N front, ±{r:.0} N rear"),
        [Some(f), None] => format!("±{f:.0} N front"),
        [None, Some(r)] => format!("±{r:.0} N rear"),
        [None, None] => "none (the car file sets none)".into(),
    };
    let saturation = if p.force_limit == [None, None] {
        "The car has no force limits (the car file sets none): no force was clipped.".to_string()
    } else {
        format!(
            "Forces at a limit ({limits}) in {} % of the samples.",
            html::fixed(100.0 * a.saturated_fraction, 2)
        )
    };
    let loop_note = if a.margins.iter().any(|(_, m)| m.gain_low > 0.0) {
        "The open loop is unstable (the aero spring), so the loop needs a minimum gain as well as tolerating a maximum."
    } else {
        "Each loop stays stable down to zero gain (the open loop is stable at both actuators), so only a maximum gain limits it."
    };
    let files = [
        FileLink::new(
            "lqg.json",
            "the design (sampled plant, gains, estimator, state names) and this analysis",
        ),
        FileLink::new(
            "lqg-sim.csv",
            format!(
                "the seeded simulation at every sample ({} s): CPDP, pitch and both force commands",
                html::human(periods as f64 * d.h)
            ),
        ),
        FileLink::new(
            "lqg-ka.csv",
            "the closed loop's spectral radius against the change of k_a",
        ),
        FileLink::new("lqg-loops.csv", "loop gain and phase at each actuator"),
    ];
    let html = html::render(&LqgPage {
        car: &p.name,
        h_ms: html::human(d.h * 1e3),
        tau_ms: html::human(d.tau * 1e3),
        sensor_names: sensors.join(", "),
        design_states: d.plant.states.len(),
        full_states: d.plant.full_a.nrows(),
        warnings: &a.warnings,
        sensors: d
            .sensors
            .sensors
            .iter()
            .zip(&d.sensors.sigma)
            .map(|(s, sig)| SensorRow {
                name: s.name(),
                description: s.description(),
                sigma: html::sci(*sig, 3),
                unit: s.unit(),
            })
            .collect(),
        unobservable: d
            .detectability
            .unobservable
            .iter()
            .map(|m| format!("{} Hz", html::fixed(m.frequency_hz, 3)))
            .collect::<Vec<_>>()
            .join(", "),
        closed_loop_radius: html::fixed(a.closed_loop_radius, 6),
        acting_radius: html::fixed(a.acting_radius, 6),
        unmoved: html::sampled_modes(&unmoved, &zs),
        margins: a.margins.iter().map(|(name, m)| MarginRow::new(name, m)).collect(),
        loop_note,
        margin_note: margin_note(&a.margins),
        loops: Figure::new(
            "lqg-loops",
            &loops_svg,
            "Loop gain; the phase margin is read where a line crosses 0 dB.",
        ),
        phase: Figure::new("lqg-loops-phase", &phase_svg, "Loop phase at each actuator."),
        ka_range: a.ka.describe(),
        ka_percent: html::human(a.ka.percent),
        ka_stable: a.ka.stable_over_range,
        ka: Figure::new(
            "lqg-ka",
            &ka_svg,
            "Spectral radius of the closed loop on a car whose k_a differs from the design's.",
        ),
        loss: a
            .loss
            .iter()
            .map(|r| {
                let ratio = match (r.lqg, r.full_state) {
                    (Some(l), Some(f)) if f > 0.0 => Some(l / f),
                    _ => None,
                };
                LossView {
                    name: r.name.clone(),
                    unit: r.unit.clone(),
                    full_state: fmt_opt(r.full_state, 6),
                    lqg: fmt_opt(r.lqg, 6),
                    ratio: fmt_opt(ratio, 3),
                    simulated: fmt_opt(r.simulated, 6),
                }
            })
            .collect(),
        loss_note: a.loss_note.as_deref(),
        limits,
        saturation,
        sim: Figure::new(
            "lqg-sim",
            &sim_svg,
            "CPDP and pitch of the seeded run on the truth model, from an initial pitch.",
        ),
        forces: Figure::new("lqg-forces", &force_svg, "The force commands of the same run."),
        files: &files,
    });
    out.write("lqg.html", &html).map_err(|e| io(&out.path("lqg.html"), e))?;
    out.commit().map_err(|e| io(dest, e))
}

#[derive(Template)]
#[template(path = "digital.html")]
struct DigitalPage<'a> {
    car: &'a str,
    theta0: String,
    continuous_cost: String,
    states: usize,
    warnings: &'a [String],
    h_ms: String,
    tau_ms: String,
    aware_radius: String,
    aware_cost: String,
    naive_radius: String,
    naive_cost: String,
    /// `(τ/h, the naive design's limit in words)`.
    limits: Vec<(String, String)>,
    aware_stable: bool,
    figures: Vec<Figure>,
    files: &'a [FileLink],
}

/// One sensor of the LQG page.
struct SensorRow {
    name: &'static str,
    description: &'static str,
    sigma: String,
    unit: &'static str,
}

/// One loop's margins, formatted for people (`0`, `∞` and `—` where the loop has no limit
/// or no crossover, not `inf`, `NaN` or `-inf dB`; [`margin_note`] says what they mean).
struct MarginRow {
    name: String,
    gain_low: String,
    gain_high: String,
    phase: String,
    at: String,
    delay: String,
    disk_alpha: String,
    disk_gains: String,
    disk_phase: String,
}

impl MarginRow {
    fn new(name: &str, m: &Margins) -> Self {
        let gain = |g: f64, db: f64| format!("{} ({} dB)", html::fixed(g, 3), html::fixed(db, 1));
        Self {
            name: name.to_string(),
            gain_low: if m.gain_low == 0.0 {
                "0".into()
            } else {
                gain(m.gain_low, m.gain_low_db)
            },
            gain_high: if m.gain_high.is_infinite() {
                "∞".into()
            } else {
                gain(m.gain_high, m.gain_high_db)
            },
            phase: if m.phase_deg.is_infinite() {
                "∞".into()
            } else {
                format!("{}°", html::fixed(m.phase_deg, 1))
            },
            at: if m.phase_crossover_hz.is_finite() {
                format!("{} Hz", html::fixed(m.phase_crossover_hz, 2))
            } else {
                "—".into()
            },
            delay: if m.delay.is_infinite() {
                "∞".into()
            } else {
                format!("{} ms", html::fixed(m.delay * 1e3, 2))
            },
            disk_alpha: html::fixed(m.disk_alpha, 3),
            disk_gains: format!("[{}, {}]", html::fixed(m.disk_gain.0, 3), html::fixed(m.disk_gain.1, 3)),
            disk_phase: format!("±{}°", html::fixed(m.disk_phase_deg, 1)),
        }
    }
}

/// One row of the price-of-estimation table.
struct LossView {
    name: String,
    unit: String,
    full_state: String,
    lqg: String,
    ratio: String,
    simulated: String,
}

/// What the `0`, `∞` and `—` of the margins table mean, where it has any.
fn margin_note(margins: &[(String, Margins)]) -> String {
    let mut parts = Vec::new();
    if margins.iter().any(|(_, m)| m.gain_low == 0.0) {
        parts.push("a lower gain margin of 0: the loop stays stable down to zero gain");
    }
    if margins.iter().any(|(_, m)| m.gain_high.is_infinite()) {
        parts.push("an upper gain margin of ∞: no gain makes it unstable");
    }
    if margins.iter().any(|(_, m)| m.phase_deg.is_infinite()) {
        parts.push("phase and delay margins of ∞ (at —): |L| never crosses 0 dB");
    }
    if parts.is_empty() {
        String::new()
    } else {
        let mut s = parts.join("; ");
        s[..1].make_ascii_uppercase();
        s + "."
    }
}

#[derive(Template)]
#[template(path = "lqg.html")]
struct LqgPage<'a> {
    car: &'a str,
    h_ms: String,
    tau_ms: String,
    sensor_names: String,
    design_states: usize,
    full_states: usize,
    warnings: &'a [String],
    sensors: Vec<SensorRow>,
    unobservable: String,
    closed_loop_radius: String,
    acting_radius: String,
    unmoved: Vec<ModeLine>,
    margins: Vec<MarginRow>,
    loop_note: &'static str,
    margin_note: String,
    loops: Figure,
    phase: Figure,
    ka_range: String,
    ka_percent: String,
    ka_stable: bool,
    ka: Figure,
    loss: Vec<LossView>,
    loss_note: Option<&'a str>,
    limits: String,
    saturation: String,
    sim: Figure,
    forces: Figure,
    files: &'a [FileLink],
}
