//! Result files of `rideheight digital` and `rideheight lqg`: CSV and JSON for scripts, SVG
//! and PNG figures and one HTML page for people, written atomically ([`OutputDir`]).

use crate::StudyError;
use crate::digital::{DelayStudy, LqgAnalysis, LqgDesign};
use crate::output::{OutputDir, csv};
use rideheight_control::sampled::SampledRun;
use rideheight_vehicle::HalfCarParams;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::io_error as io;

const STYLE: &str = "<style>body{font-family:system-ui,sans-serif;max-width:1000px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}th{background:#f4f4f4}figcaption{color:#555;font-size:.9em}.bad{color:#a00}</style>";

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.digits$}"),
        Some(x) => format!("{x}"),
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

/// The warnings of a run as a highlighted paragraph (empty if none).
fn warnings_html(w: &[String]) -> String {
    w.iter()
        .map(|m| {
            format!(
                "<p style=\"border-left:4px solid #c60;padding-left:.5em\"><b>Warning:</b> {}</p>",
                m.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
            )
        })
        .collect()
}

/// Writes the delay study into `dest` (replaced atomically); returns the directory.
pub fn write_delay_study(
    p: &HalfCarParams,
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
    let mut html = format!(
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>rideheight digital</title>{STYLE}</head><body><h1>Digital control with computation delay</h1><p>Car: {}. Cost: the paper's, sampled exactly; its value is that of the initial-pitch response θ0 = {} rad over [0, ∞), against the continuous optimum {:.6e}. Design model: {} states plus the held forces.</p>",
        p.name, st.theta0, st.continuous_cost, st.states
    );
    html.push_str(&warnings_html(&design.warnings));
    let _ = write!(
        html,
        "<h2>The design at h = {} ms, τ = {} ms</h2><table><tr><th></th><th>spectral radius</th><th>cost / continuous optimum</th></tr><tr><td>delay-aware (DARE on [x; u<sub>k−1</sub>])</td><td>{:.6}</td><td>{}</td></tr><tr><td>naive (continuous F1 at the samples)</td><td>{:.6}</td><td>{}</td></tr></table>",
        design.h * 1e3,
        design.tau * 1e3,
        design.aware_radius,
        fmt_opt(design.aware_cost_ratio, 6),
        design.naive_radius,
        fmt_opt(design.naive_cost_ratio, 6)
    );
    html.push_str("<h2>Where the naive design fails</h2><table><tr><th>τ/h</th><th>largest stable h (naive)</th></tr>");
    for l in &st.naive_limits {
        let _ = write!(
            html,
            "<tr><td>{}</td><td>{}</td></tr>",
            l.tau_fraction,
            match l.h_max {
                Some(h) => format!("{:.2} ms", h * 1e3),
                None => "stable over the whole grid, or unstable at its first point: see the figure".into(),
            }
        );
    }
    let _ = write!(
        html,
        "</table><p>The delay-aware design stays asymptotically stable at every grid point: {}.</p>",
        if st.points.iter().all(|pt| pt.aware_radius < 1.0) {
            "yes"
        } else {
            "<span class=\"bad\">no</span>"
        }
    );
    let _ = write!(
        html,
        "<figure>{cost_svg}<figcaption>Extra cost in % over the continuous optimum; a naive line ends where its loop goes unstable. Shown: τ/h = {}; digital.csv has every fraction.</figcaption></figure><figure>{radius_svg}<figcaption>Spectral radius of Φ_z − Γ_z·K.</figcaption></figure><p>Data: digital.csv, digital.json.</p></body></html>",
        shown.iter().map(|f| f.to_string()).collect::<Vec<_>>().join(", ")
    );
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
    let header: Vec<String> = ["t_s", "cpdp_m", "pitch_rad", "force_front_n", "force_rear_n"]
        .iter()
        .map(|s| s.to_string())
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
    let mut html = format!(
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>rideheight lqg</title>{STYLE}</head><body><h1>Sampled LQG controller</h1><p>Car: {}. Sample period {} ms, computation delay {} ms. Sensors: {}. Design model: {} states plus the two held forces; the estimator and the controller run on it, the simulation on the full model ({} states with the road).</p>",
        p.name,
        d.h * 1e3,
        d.tau * 1e3,
        sensors.join(", "),
        d.plant.states.len(),
        d.plant.full_a.nrows()
    );
    html.push_str(&warnings_html(&a.warnings));
    html.push_str("<h2>Sensors</h2><table><tr><th>sensor</th><th>noise (σ per sample, SI)</th></tr>");
    for (s, sig) in d.sensors.sensors.iter().zip(&d.sensors.sigma) {
        let _ = write!(html, "<tr><td>{}</td><td>{sig:.3e} {}</td></tr>", s.name(), s.unit());
    }
    html.push_str("</table>");
    if d.detectability.unobservable.is_empty() {
        html.push_str("<p>Every state of the design model is observable from these sensors.</p>");
    } else {
        let _ = write!(
            html,
            "<p>Unobservable but asymptotically stable (the estimator runs open loop on them): {}.</p>",
            d.detectability
                .unobservable
                .iter()
                .map(|m| format!("{:.3} Hz", m.frequency_hz))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let _ = write!(
        html,
        "<h2>Stability and margins</h2><p>Spectral radius of the closed loop (plant, estimator, controller): {:.6}; without the modes the regulator leaves on the unit circle: {:.6}.</p>",
        a.closed_loop_radius, a.acting_radius
    );
    if !a.unmoved.is_empty() {
        html.push_str("<p>Left where they are (the cost does not see them):</p><ul>");
        for m in a.unmoved.iter().filter(|m| m.s[1] >= 0.0) {
            let _ = write!(html, "<li>{m}</li>");
        }
        html.push_str("</ul>");
    }
    html.push_str("<table><tr><th>loop broken at</th><th>gain margin low</th><th>gain margin high</th><th>phase margin</th><th>at</th><th>delay margin</th><th>disk margin α</th><th>disk gains</th><th>disk phase</th></tr>");
    for (name, m) in &a.margins {
        let _ = write!(
            html,
            "<tr><td>{name}</td><td>{:.3} ({:.1} dB)</td><td>{:.3} ({:.1} dB)</td><td>{:.1}°</td><td>{:.2} Hz</td><td>{:.2} ms</td><td>{:.3}</td><td>[{:.3}, {:.3}]</td><td>±{:.1}°</td></tr>",
            m.gain_low,
            m.gain_low_db,
            m.gain_high,
            m.gain_high_db,
            m.phase_deg,
            m.phase_crossover_hz,
            m.delay * 1e3,
            m.disk_alpha,
            m.disk_gain.0,
            m.disk_gain.1,
            m.disk_phase_deg
        );
    }
    let _ = write!(
        html,
        "</table><p>Loop at a time: the other actuator's loop closed. The open loop is unstable (the aero spring), so the loop needs a minimum gain as well as tolerating a maximum.</p><figure>{loops_svg}<figcaption>Loop gain; the phase margin is read where a line crosses 0 dB.</figcaption></figure><figure>{phase_svg}</figure><h2>Aero stiffness</h2><p>The loop is {}; over ±{} %: {}.</p><figure>{ka_svg}</figure>",
        a.ka.describe(),
        a.ka.percent,
        if a.ka.stable_over_range {
            "stable throughout"
        } else {
            "<span class=\"bad\">not stable throughout</span>"
        }
    );
    html.push_str("<h2>The price of estimation</h2><table><tr><th>RMS at the samples</th><th>full-state (delay-aware)</th><th>LQG</th><th>LQG / full-state</th><th>LQG, simulated</th></tr>");
    for r in &a.loss {
        let ratio = match (r.lqg, r.full_state) {
            (Some(l), Some(f)) if f > 0.0 => Some(l / f),
            _ => None,
        };
        let _ = write!(
            html,
            "<tr><td>{} ({})</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            r.name,
            r.unit,
            fmt_opt(r.full_state, 6),
            fmt_opt(r.lqg, 6),
            fmt_opt(ratio, 3),
            fmt_opt(r.simulated, 6)
        );
    }
    html.push_str("</table>");
    if let Some(n) = &a.loss_note {
        let _ = write!(html, "<p>{n}</p>");
    }
    let _ = write!(
        html,
        "<p>Stationary values from the discrete Lyapunov equation of each loop with the same process noise; the LQG adds the sensor noise. The simulated column is the second half of the seeded run below, on the truth model with force limits: {}; it scatters around the stationary value by the run's length.</p><h2>Simulation</h2><p>Forces at a limit in {:.2} % of the samples.</p><figure>{sim_svg}</figure><figure>{force_svg}</figure><p>Data: lqg.json, lqg-sim.csv, lqg-ka.csv, lqg-loops.csv.</p></body></html>",
        match p.force_limit {
            [Some(f), Some(r)] => format!("±{f:.0} N front, ±{r:.0} N rear"),
            [Some(f), None] => format!("±{f:.0} N front"),
            [None, Some(r)] => format!("±{r:.0} N rear"),
            [None, None] => "none (the car file sets none)".into(),
        },
        100.0 * a.saturated_fraction
    );
    out.write("lqg.html", &html).map_err(|e| io(&out.path("lqg.html"), e))?;
    out.commit().map_err(|e| io(dest, e))
}
