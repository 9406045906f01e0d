//! Every command on either car. `--car` is read as a half-car or a full car
//! ([`rideheight_vehicle::AnyCar`]: a file is a full car's when it has `track_front`,
//! `track_rear` or `i_roll`); a half-car goes the way it always went, a full car to its path
//! here: the same flags turned into the full car's typed options, the study layer's full-car
//! stage ([`rideheight_study::fullcar`], [`rideheight_study::fullcar_sim`],
//! [`rideheight_study::fullcar_tradeoff`], [`rideheight_study::fullcar_digital`]), printing.
//! A flag that means nothing for a full car is refused by name, never ignored.

use crate::Failure;
use crate::args::{count, length, out_dir, positive, quantity, time, write_dir, write_failure};
use crate::design::{AnalyzeArgs, CarArgs, DesignArgs, Matrices, ScenarioKind, SimulateArgs, TradeoffArgs, WeightArgs};
use crate::digital::{DigitalArgs, ExportArgs, LqgArgs, LqgCommand};
use crate::fullcar::print;
use crate::progress::Progress;
use rideheight_control::{StateSpace, Weights};
use rideheight_study::fullcar::{FullCarDesign, analyze, closed_loop_modes, design, weights_by_name};
use rideheight_vehicle::AnyCar;
use rideheight_vehicle::four_tracks::{FourTracks, for_full_car};
use rideheight_vehicle::fullcar::FullCarParams;
use rideheight_vehicle::units::Dimension;
use serde_json::json;
use std::fmt::Write as _;
use std::io::Write as _;

/// Reads `--car` (a file of either kind, `builtin:NAME` or the built-in March 83C) at
/// `--speed` if given.
pub(crate) fn load_any(c: &CarArgs) -> Result<AnyCar, Failure> {
    let car = match c.car.as_deref() {
        None => AnyCar::Half(rideheight_vehicle::HalfCarParams::march_83c()),
        Some(p) => match p.to_str().and_then(|s| s.strip_prefix("builtin:")) {
            Some(name) => AnyCar::builtin(name).map_err(|_| {
                Failure::input(format!(
                    "--car \"builtin:{name}\" is not a built-in car; use {}",
                    AnyCar::builtin_names()
                        .iter()
                        .map(|b| format!("builtin:{b}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })?,
            None => {
                let text = std::fs::read_to_string(p)
                    .map_err(|e| Failure::input(format!("--car {}: cannot read the car file: {e}", p.display())))?;
                AnyCar::from_toml(&text).map_err(|e| Failure::input(format!("--car {}: {e}", p.display())))?
            }
        },
    };
    let car = match &c.speed {
        None => car,
        Some(s) => car
            .at_speed(positive("speed", s, Dimension::Speed)?)
            .map_err(|e| Failure::input(format!("--speed \"{s}\": {e}")))?,
    };
    if matches!(car, AnyCar::Full(_)) && matches!(c.matrices, Matrices::Printed) {
        return Err(Failure::input(
            "--matrices printed: the paper printed the half-car's matrices; a full car has only its derived model (leave --matrices out)",
        ));
    }
    Ok(car)
}

/// A flag of the half-car that a full car has no use for, refused by name.
fn half_car_only(flag: &str, why: &str) -> Failure {
    Failure::input(format!(
        "{flag}: {why} (it applies to the half-car; this --car is a full car)"
    ))
}

/// The full car's weights from the shared weight flags ([`rideheight_study::weights::full_car`]).
pub(crate) fn full_weights(sys: &StateSpace, w: &WeightArgs) -> Result<Weights, Failure> {
    rideheight_study::weights::full_car(sys, w.rho, w.q.as_deref(), w.r.as_deref(), w.bryson.as_deref())
        .map_err(crate::args::weights_failure)
}

/// The road `spec` (`paper` with `rms`, or `iso:A` … `iso:H`) as the full car's four tracks.
fn tracks(car: &FullCarParams, spec: &str, rms: &str, contact: Option<&str>) -> Result<FourTracks, Failure> {
    if contact.is_some() {
        return Err(half_car_only(
            "--contact-length",
            "the tyre's enveloping filter is the half-car road's",
        ));
    }
    let r = if spec == "paper" {
        length("road-rms", rms)?
    } else {
        f64::NAN
    };
    for_full_car(spec, car, r).map_err(|e| Failure::input(format!("--road \"{spec}\": {e}")))
}

/// The full car, its model and its design with the shared weight flags on `road`.
fn designed(car: &FullCarParams, w: &WeightArgs, road: &FourTracks) -> Result<FullCarDesign, Failure> {
    let sys = rideheight_vehicle::fullcar::model(car)?;
    let weights = full_weights(&sys, w)?;
    Ok(design(car, road, &weights)?)
}

/// The design's gains and closed-loop modes as text.
fn design_text(car: &FullCarParams, d: &FullCarDesign, road: &FourTracks) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{}", car.name);
    let _ = writeln!(
        o,
        "{}; designed for {} (F2 on its {} states and on a_x, a_y)",
        d.describe(),
        road.describe(),
        d.road_states
    );
    crate::fullcar::gains_and_modes(d, &closed_loop_modes(d), &mut o);
    if let Some(ric) = &d.regulator.riccati {
        let _ = writeln!(o, "{}", ric.statement);
        let _ = writeln!(
            o,
            "CARE relative residual {:.2e}; Sylvester relative residual {:.2e}",
            ric.relative_residual, d.regulator.sylvester_residual
        );
    }
    o
}

/// `rideheight design` on a full car.
pub(crate) fn design_full(car: &FullCarParams, a: &DesignArgs) -> Result<(), Failure> {
    let road = tracks(car, "paper", "1 cm", None)?;
    let d = designed(car, &a.weights, &road)?;
    if a.json {
        let sys = &d.sys;
        let mut f2_columns: Vec<String> = (0..d.road_states).map(|i| format!("road{}", i + 1)).collect();
        f2_columns.extend(["a_x".to_string(), "a_y".to_string()]);
        let v = json!({
            "car": car,
            "road": road.describe(),
            "outputs": sys.outputs.iter().zip(&d.weights.q).map(|(s, q)| json!({"name": s.name, "unit": s.unit, "weight": q})).collect::<Vec<_>>(),
            "inputs": sys.inputs.iter().zip(&d.weights.r).map(|(s, r)| json!({"name": s.name, "unit": s.unit, "weight": r})).collect::<Vec<_>>(),
            "states": sys.states.iter().map(|s| json!({"name": s.name, "unit": s.unit})).collect::<Vec<_>>(),
            "F1": (0..d.regulator.f1.nrows()).map(|i| (0..d.regulator.f1.ncols()).map(|j| d.regulator.f1[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "F2_columns": f2_columns,
            "F2": (0..d.regulator.f2.nrows()).map(|i| (0..d.regulator.f2.ncols()).map(|j| d.regulator.f2[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "closed_loop_modes": closed_loop_modes(&d),
            "riccati": d.regulator.riccati,
            "sylvester_relative_residual": d.regulator.sylvester_residual,
        });
        return print(&format!(
            "{}\n",
            serde_json::to_string_pretty(&v).expect("serializable")
        ));
    }
    print(&design_text(car, &d, &road))
}

/// `rideheight analyze` on a full car.
pub(crate) fn analyze_full(car: &FullCarParams, a: &AnalyzeArgs) -> Result<(), Failure> {
    if a.monte_carlo > 0 {
        return Err(half_car_only(
            "--monte-carlo",
            "the full car's check of the exact values by simulation is `rideheight simulate --scenario white-noise` (a seeded run on the same four tracks)",
        ));
    }
    let road = tracks(car, &a.road, &a.road_rms, a.contact_length.as_deref())?;
    let dest = match &a.out {
        Some(d) => Some(out_dir(d, a.force)?),
        None => None,
    };
    let mut d = designed(car, &a.weights, &road)?;
    if a.passive {
        d = rideheight_study::fullcar_tradeoff::passive_design(&d);
    }
    let an = analyze(car, &d, &road)?;
    let json = crate::fullcar::to_json(car, &d, &an);
    if let Some(dest) = &dest {
        let label = if a.passive {
            "passive car".to_string()
        } else {
            d.describe()
        };
        let dir = write_dir(dest, |p| {
            rideheight_study::fullcar_report::write_fullcar(&car.name, &label, &d, &an, &json, p)
        })?;
        eprintln!("wrote {}", dir.join("fullcar.html").display());
    }
    if a.json {
        return print(&format!(
            "{}\n",
            serde_json::to_string_pretty(&json).expect("serializable")
        ));
    }
    print(&crate::fullcar::table(car, &d, &an))
}

/// `rideheight tradeoff` on a full car.
pub(crate) fn tradeoff_full(car: &FullCarParams, a: &TradeoffArgs) -> Result<(), Failure> {
    use rideheight_study::fullcar_tradeoff::{MAX_POINTS, tradeoff, write_tradeoff};
    count(
        "points",
        a.points,
        2,
        MAX_POINTS,
        "each design of the full car is an 18-state CARE and a 30-state Lyapunov equation",
    )?;
    if !(a.rho_max > 1.0 && a.rho_max.is_finite()) {
        return Err(Failure::input(format!(
            "--rho-max {} must be a finite number > 1",
            a.rho_max
        )));
    }
    let road = tracks(car, &a.road, &a.road_rms, a.contact_length.as_deref())?;
    let dest = out_dir(&a.out, a.force)?;
    let sys = rideheight_vehicle::fullcar::model(car)?;
    // The base weights: Q = ρ on CPDP, pitch and roll, R = 2 per corner (the half-car's ρ
    // sweep on the full car).
    let base = {
        let mut w = weights_by_name(&sys, &[("CPDP", 1.0), ("pitch", 1.0), ("roll", 1.0)], 2.0)?;
        w.r = vec![2.0; sys.m()];
        w
    };
    let t0 = std::time::Instant::now();
    let bar = Progress::new(
        &format!("tradeoff: {} full-car designs", a.points),
        Some(a.points as u64),
        a.points > 50,
    );
    let (pts, passive) = tradeoff(car, &road, &base, (1.0, a.rho_max), a.points, &|k| bar.set(k as u64))?;
    bar.finish();
    if passive.is_none() {
        eprintln!(
            "note: the passive car is unstable (its negative aero spring has too little spring against it); it is left out"
        );
    }
    let path = write_dir(&dest, |d| write_tradeoff(car, &road, &base, &pts, passive.as_ref(), d))?;
    print(&format!(
        "report: {} ({} designs, ρ from 1 to {:e} on CPDP, pitch and roll, R = 2 per corner; {:.2} s)\n",
        path.display(),
        pts.len(),
        a.rho_max,
        t0.elapsed().as_secs_f64()
    ))
}

/// `rideheight simulate` on a full car.
pub(crate) fn simulate_full(car: &FullCarParams, a: &SimulateArgs) -> Result<(), Failure> {
    use rideheight_study::fullcar_sim::{FullScenario, csv_header, stream};
    use rideheight_study::scenario::Scenario;
    if a.nonlinear {
        return Err(half_car_only(
            "--nonlinear",
            "force limits and bump stops are simulated on the half-car",
        ));
    }
    let (duration, step) = crate::design::duration_and_step(&a.duration, &a.step)?;
    let amp = length("amplitude", &a.amplitude)?;
    let delay = car.wheelbase() / car.speed;
    let frequency = positive("frequency", &a.frequency, Dimension::Frequency)?;
    if let Some(out) = &a.out {
        crate::args::check_out_file(
            out,
            a.force,
            &[("--profile", a.profile.as_deref()), ("--car", a.car.car.as_deref())],
        )?;
    }
    let side = |s: Scenario| -> FullScenario {
        match a.side {
            crate::design::Side::Both => FullScenario::Road {
                left: Some(s.clone()),
                right: Some(s),
            },
            crate::design::Side::Left => FullScenario::Road {
                left: Some(s),
                right: None,
            },
            crate::design::Side::Right => FullScenario::Road {
                left: None,
                right: Some(s),
            },
        }
    };
    let design_road = tracks(car, "paper", "1 cm", None)?;
    // --road is checked whatever the scenario (a typo is refused, not ignored).
    let spec_road = tracks(car, &a.road, &a.road_rms, None)?;
    let one_track = matches!(
        a.scenario,
        ScenarioKind::RoadSine | ScenarioKind::RoadStep | ScenarioKind::RoadBump | ScenarioKind::Profile
    );
    if !matches!(a.side, crate::design::Side::Both) && !one_track {
        return Err(Failure::input(
            "--side: only a road-sine, road-step, road-bump or one-track profile runs under one side; this scenario has no side to choose",
        ));
    }
    let (sc, road) = match a.scenario {
        ScenarioKind::InitialPitch | ScenarioKind::InitialRoll => {
            let theta0 = quantity("theta0", &a.theta0, Dimension::Angle)?;
            let state = if matches!(a.scenario, ScenarioKind::InitialRoll) {
                "roll"
            } else {
                "pitch"
            };
            if theta0.abs() > 0.2 {
                eprintln!(
                    "warning: --theta0 \"{}\" is {:.1}°; the model is linear in {state} (small angles), so the response only scales",
                    a.theta0,
                    theta0.to_degrees()
                );
            }
            (
                FullScenario::Initial {
                    state: state.into(),
                    value: theta0,
                },
                design_road,
            )
        }
        ScenarioKind::RoadSine => {
            if frequency >= 0.5 / step {
                return Err(Failure::input(format!(
                    "--frequency \"{}\" is at or above the Nyquist frequency {} Hz of --step \"{}\"",
                    a.frequency,
                    0.5 / step,
                    a.step
                )));
            }
            (
                side(Scenario::RoadSine {
                    amplitude: amp,
                    frequency,
                    delay,
                }),
                design_road,
            )
        }
        ScenarioKind::RoadStep => (side(Scenario::RoadStep { height: amp, delay }), design_road),
        ScenarioKind::RoadBump => {
            let bump = time("bump", &a.bump)?;
            if bump < 2.0 * step {
                return Err(Failure::input(format!(
                    "--bump \"{}\" is shorter than two steps of --step \"{}\": the bump would not be resolved",
                    a.bump, a.step
                )));
            }
            (
                side(Scenario::RoadBump {
                    height: amp,
                    duration: bump,
                    delay,
                }),
                design_road,
            )
        }
        ScenarioKind::WhiteNoise => {
            // The design's own random road: --road's four tracks (paper: --road-rms), said on
            // stderr.
            eprintln!("note: the full car's random road is --road's: {}", spec_road.describe());
            (FullScenario::WhiteNoiseRoad { seed: a.seed }, spec_road.clone())
        }
        ScenarioKind::RandomProfile => {
            let base = spec_road.clone();
            let len = car.speed * duration + car.wheelbase() + 1.0;
            if len / 0.05 > 2e6 {
                return Err(Failure::input(format!(
                    "--duration \"{}\" of random-profile at {:.1} m/s needs {:.0} km of road; at most 100 km",
                    a.duration,
                    car.speed,
                    len / 1e3
                )));
            }
            // Left and right from the four-track model (their coherence), the rear exactly
            // on the front's tracks.
            let (l, r) = rideheight_study::fullcar_sim::random_track_profiles(&base, len, 0.05, delay, a.seed)?;
            (
                FullScenario::Road {
                    left: Some(l),
                    right: Some(r),
                },
                design_road,
            )
        }
        ScenarioKind::Profile => {
            let f = a
                .profile
                .as_ref()
                .ok_or_else(|| Failure::input("--scenario profile needs --profile FILE.csv"))?;
            let text = std::fs::read_to_string(f)
                .map_err(|e| Failure::input(format!("--profile {}: cannot read it: {e}", f.display())))?;
            let mut v = Scenario::profiles_from_csv(&f.display().to_string(), &text, car.speed, delay, 1..=2)
                .map_err(|e| Failure::input(format!("--profile {}: {e}", f.display())))?;
            if let Scenario::Profile { distance, .. } = &v[0] {
                let (first, last) = (distance[0], distance[distance.len() - 1]);
                let need = car.speed * duration;
                if first > 0.0 || last < need {
                    return Err(Failure::input(format!(
                        "--profile {} covers {first} m to {last} m, but --duration \"{}\" at {:.2} m/s takes the front axle from 0 m to {need:.1} m (the road is never padded)",
                        f.display(),
                        a.duration,
                        car.speed
                    )));
                }
            }
            let sc = if v.len() == 2 {
                if !matches!(a.side, crate::design::Side::Both) {
                    return Err(Failure::input(format!(
                        "--side: --profile {} gives both tracks (two height columns); --side is for a one-track profile",
                        f.display()
                    )));
                }
                let right = v.pop();
                FullScenario::Road { left: v.pop(), right }
            } else {
                side(v.remove(0))
            };
            (sc, design_road)
        }
    };
    let d = design(car, &road, &{
        let sys = rideheight_vehicle::fullcar::model(car)?;
        full_weights(&sys, &a.weights)?
    })?;
    let (header, kept) = csv_header(&d);
    let samples = (duration / step).round() as u64 + 1;
    let mut file = match &a.out {
        Some(path) => Some(crate::args::open_out_file(path, a.force)?),
        None => None,
    };
    let stdout = std::io::stdout();
    let mut lock = std::io::BufWriter::with_capacity(1 << 20, stdout.lock());
    let sink: &mut dyn std::io::Write = match &mut file {
        Some(f) => f,
        None => &mut lock,
    };
    let io_fail = |e: std::io::Error| -> Failure {
        match &a.out {
            Some(p) => write_failure("out", p, &e),
            None => Failure::compute(format!("cannot write to standard output: {e}")),
        }
    };
    let bar = Progress::new(
        &format!("simulate: {samples} samples of the full car"),
        Some(samples),
        samples > 100_000,
    );
    let mut line = header.join(",");
    line.push('\n');
    let mut row = Vec::with_capacity(header.len());
    sink.write_all(line.as_bytes()).map_err(io_fail)?;
    let result = stream::<Failure>(&d, &road, &sc, duration, step, |s| {
        s.csv_row(&kept, &mut row);
        line.clear();
        rideheight_study::output::csv_line(&row, &mut line);
        sink.write_all(line.as_bytes()).map_err(io_fail)?;
        if s.k.is_multiple_of(4096) {
            bar.set(s.k as u64);
        }
        Ok(())
    });
    match result {
        Ok(_) => {}
        Err(f) if a.out.is_none() && f.message.contains("Broken pipe") => return Ok(()),
        Err(f) => return Err(f),
    }
    match file {
        Some(mut f) => {
            let path = a.out.as_ref().expect("file output");
            f.flush().map_err(io_fail)?;
            f.commit().map_err(io_fail)?;
            bar.finish();
            eprintln!(
                "wrote {} ({samples} samples of {} on {})",
                path.display(),
                sc.label(),
                car.name
            );
        }
        None => {
            if let Err(e) = lock.flush()
                && e.kind() != std::io::ErrorKind::BrokenPipe
            {
                return Err(io_fail(e));
            }
            bar.finish();
        }
    }
    if matches!(sc, FullScenario::Road { .. }) {
        eprintln!(
            "note: on a given road profile the full car is fed back alone (u = −F1·x): the road feedforward F2 acts on the random road model's states"
        );
    }
    Ok(())
}

/// The sampling rule of a full-car design: `h·|λ| < π` for its fastest controlled mode; a
/// warning below 10 samples per period.
fn check_sample_period(flag: &str, text: &str, h: f64, d: &FullCarDesign) -> Result<Option<String>, Failure> {
    let (mag, _) = rideheight_study::fullcar_digital::fastest_controlled_mode(d)?;
    if mag == 0.0 {
        return Ok(None);
    }
    let limit = std::f64::consts::PI / mag;
    if h >= limit {
        return Err(Failure::input(format!(
            "--{flag} \"{text}\" is too long for the fastest open-loop mode the design must control (|λ| = {mag:.3} rad/s): sampling must be faster than twice that mode, h < π/|λ| = {:.2} ms",
            limit * 1e3
        )));
    }
    let per = 2.0 * std::f64::consts::PI / (mag * h);
    if per < 10.0 {
        let w = format!(
            "--{flag} \"{text}\" gives only {per:.1} samples per period of the fastest open-loop mode the design must control (|λ| = {mag:.3} rad/s); the design is degraded below 10"
        );
        eprintln!("warning: {w}");
        return Ok(Some(w));
    }
    Ok(None)
}

/// `rideheight digital` on a full car.
pub(crate) fn digital_full(car: &FullCarParams, a: &DigitalArgs, grid: &crate::digital::Grid) -> Result<(), Failure> {
    use rideheight_study::digital_report::{DelayDesignSummary, write_delay_study};
    use rideheight_study::fullcar_digital::{delay_design, delay_study};
    let road = tracks(car, "paper", "1 cm", None)?;
    let d = designed(car, &a.weights, &road)?;
    let warning = check_sample_period("sample-period", &a.sample_period, grid.h, &d)?;
    let (mag, _) = rideheight_study::fullcar_digital::fastest_controlled_mode(&d)?;
    if mag > 0.0 && grid.h_max >= std::f64::consts::PI / mag {
        return Err(Failure::input(format!(
            "--h-max \"{}\" is not below π/|λ| = {:.2} ms of the fastest open-loop mode the design must control",
            a.h_max,
            std::f64::consts::PI / mag * 1e3
        )));
    }
    let dest = out_dir(&a.out, a.force)?;
    let bar = Progress::new(
        &format!(
            "digital: {} sample periods × {} delay fractions on the full car",
            grid.hs.len(),
            grid.fracs.len()
        ),
        None,
        grid.hs.len() * grid.fracs.len() > 50,
    );
    let st = delay_study(&d, &grid.hs, &grid.fracs, grid.theta0)?;
    let one = delay_study(&d, &[grid.h], &[grid.tau / grid.h], grid.theta0)?;
    bar.finish();
    let pt = &one.points[0];
    let (reg, states) = delay_design(&d, grid.h, grid.tau)?;
    let k = &reg.riccati.k;
    let summary = DelayDesignSummary {
        h: grid.h,
        tau: grid.tau,
        k: (0..k.nrows())
            .map(|i| (0..k.ncols()).map(|j| k[(i, j)]).collect())
            .collect(),
        states: states.iter().map(|s| s.name.clone()).collect(),
        aware_radius: pt.aware_radius,
        aware_cost_ratio: pt.aware_cost_ratio,
        naive_radius: pt.naive_radius,
        naive_cost_ratio: pt.naive_cost_ratio,
        warnings: warning.into_iter().collect(),
    };
    let dir = write_dir(&dest, |p| write_delay_study(car, &car.name, &summary, &st, p))?;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{}: delay-aware design at h = {} ms, τ = {} ms on {} design states + {} held forces",
        car.name,
        grid.h * 1e3,
        grid.tau * 1e3,
        st.states,
        d.sys.m()
    );
    let ratio = |r: Option<f64>| match r {
        Some(v) => format!("cost {v:.6} × the continuous optimum"),
        None => "UNSTABLE".into(),
    };
    let _ = writeln!(
        o,
        "  delay-aware: spectral radius {:.6}, {}",
        pt.aware_radius,
        ratio(pt.aware_cost_ratio)
    );
    let _ = writeln!(
        o,
        "  naive (continuous gain at the samples): spectral radius {:.6}, {}",
        pt.naive_radius,
        ratio(pt.naive_cost_ratio)
    );
    for l in &st.naive_limits {
        match l.h_max {
            Some(hm) => {
                let _ = writeln!(
                    o,
                    "  naive design goes unstable beyond h = {:.2} ms at τ/h = {}",
                    hm * 1e3,
                    l.tau_fraction
                );
            }
            None => {
                let _ = writeln!(
                    o,
                    "  naive design at τ/h = {}: {}",
                    l.tau_fraction,
                    st.describe_naive_limit(l)
                );
            }
        }
    }
    let _ = writeln!(o, "wrote {}", dir.join("digital.html").display());
    print(&o)
}

/// The full car's LQG from the shared LQG flags: its own ten sensors (the `--sensors` flag is
/// the half-car's), the road of `--road`.
fn lqg_full_design(
    car: &FullCarParams,
    a: &LqgArgs,
) -> Result<
    (
        FullCarDesign,
        rideheight_study::fullcar::FullCarLqg,
        FourTracks,
        Option<String>,
    ),
    Failure,
> {
    if a.sensors != "lasers,gyro" {
        return Err(half_car_only(
            "--sensors",
            "the full car's LQG has its own ten sensors: a laser at each corner, pitch and roll gyros, a stroke at each corner",
        ));
    }
    let fd = crate::args::non_negative(
        "force-disturbance",
        &a.force_disturbance,
        Dimension::ForceNoiseIntensity,
    )?;
    if (fd - 100.0).abs() > 1e-9 {
        return Err(half_car_only(
            "--force-disturbance",
            "the full car's estimator assumes 100 N²·s per corner",
        ));
    }
    let road = tracks(car, &a.road, &a.road_rms, a.contact_length.as_deref())?;
    let d = designed(car, &a.weights, &road)?;
    let (h, tau) = crate::digital::timing(&a.sample_period, &a.delay)?;
    let warning = check_sample_period("sample-period", &a.sample_period, h, &d)?;
    let l = rideheight_study::fullcar::lqg(car, &road, &d.weights, h, tau)?;
    Ok((d, l, road, warning))
}

/// `rideheight lqg` on a full car: the design, its loops' spectral radii, and lqg.json with
/// every matrix named.
pub(crate) fn lqg_full(car: &FullCarParams, a: &LqgCommand) -> Result<(), Failure> {
    let dest = out_dir(&a.out, a.force)?;
    let (d, l, road, warning) = lqg_full_design(car, &a.lqg)?;
    if !(a.ka_percent > 0.0 && a.ka_percent < 100.0) {
        return Err(Failure::input(format!(
            "--ka-percent {} must be in (0, 100)",
            a.ka_percent
        )));
    }
    let seconds = time("duration", &a.duration)?;
    let periods = (seconds / l.h).round();
    if !(1.0..=5e6).contains(&periods) {
        return Err(Failure::input(format!(
            "--duration \"{}\" is {periods} samples at --sample-period {} ms; give 1 to 5000000",
            a.duration,
            l.h * 1e3
        )));
    }
    let scan = rideheight_study::fullcar_digital::ka_scan(car, &l, a.ka_percent, 41)?;
    let bar = Progress::new(
        &format!("lqg: {periods:.0} samples of the full car's simulation"),
        None,
        periods > 2e5,
    );
    // From rest on the road (a 0.1 rad release with a zero initial estimate and no force limits
    // would ask for hundreds of kN: the run is about the road).
    let run = rideheight_study::fullcar::simulate_lqg(&d.sys, &l, &road, periods as usize, 0.0, a.seed)?;
    bar.finish();
    let exact = rideheight_study::fullcar::stationary(car, &d, &road)?;
    let e = rideheight_study::fullcar_digital::export(&l, &d, [5e3; 4], String::new());
    let json = json!({
        "ka_scan": scan,
        "simulation": run,
        "full_state_exact": exact,
        "car": car,
        "h_s": l.h,
        "delay_s": l.tau,
        "regulator_spectral_radius": l.regulator_radius,
        "estimator_spectral_radius": l.estimator_radius,
        "warnings": warning,
        "states": e.states.iter().map(|s| json!({"name": s.name, "unit": s.unit})).collect::<Vec<_>>(),
        "sensors": e.sensors.iter().map(|s| json!({"name": s.name, "unit": s.unit, "description": s.description})).collect::<Vec<_>>(),
        "actuators": e.actuators.iter().map(|s| json!({"name": s.name, "unit": s.unit})).collect::<Vec<_>>(),
        "K": rows(&l.design.k),
        "L": rows(&l.design.l),
        "Phi": rows(&l.design.phi),
        "Gamma": rows(&l.design.gamma),
        "C": rows(&l.design.c),
    });
    let dir = write_dir(&dest, |p| {
        let out = rideheight_study::output::OutputDir::create(p).map_err(|e| rideheight_study::StudyError::Io {
            path: p.display().to_string(),
            source: e,
        })?;
        out.write("lqg.json", &serde_json::to_string_pretty(&json).expect("serializable"))
            .map_err(|e| rideheight_study::StudyError::Io {
                path: out.path("lqg.json").display().to_string(),
                source: e,
            })?;
        out.commit().map_err(|e| rideheight_study::StudyError::Io {
            path: p.display().to_string(),
            source: e,
        })
    })?;
    let stable = l.regulator_radius < 1.0 && l.estimator_radius < 1.0;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{}: sampled LQG, h = {} ms, τ = {} ms, sensors {}; {} states + {} held forces",
        car.name,
        l.h * 1e3,
        l.tau * 1e3,
        rideheight_study::fullcar::LQG_SENSORS.join(", "),
        d.sys.n(),
        d.sys.m()
    );
    let _ = writeln!(
        o,
        "  regulator spectral radius {:.6}, estimator {:.6}: the closed loop (their union) is {}",
        l.regulator_radius,
        l.estimator_radius,
        if stable { "asymptotically stable" } else { "NOT stable" }
    );
    let worst = scan
        .points
        .iter()
        .fold((0.0, 0.0f64), |w, p| if p.1 > w.1 { *p } else { w });
    let _ = writeln!(
        o,
        "  aero stiffness off by up to ±{} %: {} (largest spectral radius {:.6} at {:+.1} %)",
        scan.percent,
        if scan.stable_over_range { "stable" } else { "NOT stable" },
        worst.1,
        worst.0
    );
    let pick = |n: &str| run.rms.iter().find(|r| r.0 == n).map_or(f64::NAN, |r| r.2);
    let full = |n: &str| {
        exact
            .iter()
            .find(|q| q.name == format!("rms_{n}"))
            .and_then(|q| q.value)
            .unwrap_or(f64::NAN)
    };
    let _ = writeln!(
        o,
        "  seeded run on {} ({:.1} s from rest, seed {}; RMS after the first second): CPDP {:.3} mm, pitch {:.4}°, roll {:.4}°, front-left ride height {:.3} mm; peak force {:.2} kN",
        road.road.name,
        run.periods as f64 * l.h,
        run.seed,
        pick("CPDP") * 1e3,
        pick("pitch").to_degrees(),
        pick("roll").to_degrees(),
        pick("ride_height_fl") * 1e3,
        run.peak_force / 1e3
    );
    let _ = writeln!(
        o,
        "  against full-state feedback with the road feedforward (exact, same road): CPDP {:.3} mm, pitch {:.4}°, roll {:.4}°, front-left ride height {:.3} mm",
        full("CPDP") * 1e3,
        full("pitch").to_degrees(),
        full("roll").to_degrees(),
        full("ride_height_fl") * 1e3
    );
    let _ = writeln!(
        o,
        "  (the estimator models the road heights as white noise, not the tracks' coloured spectrum; the half-car's loop margins are not computed for the full car)"
    );
    let _ = writeln!(o, "wrote {}", dir.join("lqg.json").display());
    print(&o)?;
    if !stable {
        return Err(Failure::compute("the full car's sampled LQG is not stable"));
    }
    Ok(())
}

fn rows(m: &rideheight_control::Mat) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// `rideheight export` on a full car.
pub(crate) fn export_full(car: &FullCarParams, a: &ExportArgs) -> Result<(), Failure> {
    // The clamp per corner: --force-limit, else the car's per-corner limits, else 5 kN (the
    // half-car's default of 10 kN per axle, halved: each corner carries half).
    let lim = match &a.force_limit {
        Some(s) => {
            let v = positive("force-limit", s, Dimension::Force)?;
            [v, v]
        }
        None => [car.force_limit[0].unwrap_or(5e3), car.force_limit[1].unwrap_or(5e3)],
    };
    let dest = out_dir(&a.out, a.force)?;
    let (d, l, _, _) = lqg_full_design(car, &a.lqg)?;
    if !(l.regulator_radius < 1.0 && l.estimator_radius < 1.0) {
        return Err(Failure::compute(format!(
            "the full car's sampled LQG is not stable (regulator {:.6}, estimator {:.6}); nothing exported",
            l.regulator_radius, l.estimator_radius
        )));
    }
    let e = rideheight_study::fullcar_digital::export(
        &l,
        &d,
        [lim[0], lim[0], lim[1], lim[1]],
        format!(
            "{}; full-car sampled LQG, {}, h = {} s, delay {} s, sensors {}",
            car.name,
            d.describe(),
            l.h,
            l.tau,
            rideheight_study::fullcar::LQG_SENSORS.join(", ")
        ),
    );
    let out = rideheight_study::output::OutputDir::create_with(&dest.path, dest.force)
        .map_err(|err| write_failure("out", &a.out, &err))?;
    for (name, text) in e.files() {
        out.write(name, &text)
            .map_err(|err| Failure::compute(format!("cannot write {name}: {err}")))?;
    }
    let dir = out.commit().map_err(|err| write_failure("out", &a.out, &err))?;
    print(&format!(
        "exported: {} (gains.rs, gains.json, gains.h, rideheight_controller.c/.h; {} states, {} actuators, {} sensors, h = {} s)\n",
        dir.display(),
        l.design.phi.nrows(),
        d.sys.m(),
        l.design.c.nrows(),
        l.h
    ))
}

/// The most designs of one full-car sweep: each an 18-state CARE and a 10 001-sample
/// simulation, a few ms (about half a minute for the lot on two cores).
const MAX_FULL_SWEEP: usize = 10_000;

/// `rideheight sweep` on a full car: the same columns as the half-car's, one `F1` column per
/// corner force and state, the forces of the metrics summed per axle.
pub(crate) fn sweep_full(car: &FullCarParams, a: &crate::design::SweepArgs) -> Result<(), Failure> {
    use rideheight_study::fullcar_sweep::sweep;
    use rideheight_study::sweep::InitialPitch;
    count(
        "points",
        a.points,
        1,
        MAX_FULL_SWEEP,
        "each is a full-car design and a 10 s initial-pitch simulation",
    )?;
    if let Some(out) = &a.out {
        crate::args::check_out_file(out, a.force, &[("--car", a.car.car.as_deref())])?;
    }
    let road = tracks(car, "paper", "1 cm", None)?;
    let sys = rideheight_vehicle::fullcar::model(car)?;
    crate::design::stream_sweep(
        a,
        &sys,
        ["peak_F_front_axle_N", "peak_F_rear_axle_N"],
        "full-car designs",
        200,
        256,
        |chunk, tick| {
            let pts = sweep(car, &road, chunk, InitialPitch::PAPER, tick)?;
            Ok(pts
                .into_iter()
                .map(|pt| {
                    let row = crate::design::sweep_row(pt.rho, &pt.f1, pt.max_re_chassis_pole, &pt.metrics);
                    (pt, row)
                })
                .collect())
        },
    )
}
