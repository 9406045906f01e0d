//! `rideheight aero show|trim|stability|porpoise` on a full car
//! ([`rideheight_vehicle::aero::FullGroundEffectCar`]: `--car builtin:ground-effect-full` or a
//! full-car file with an `[aero]` table). The same options and JSON field names as the
//! half-car's, with roll and the corners' ride heights added; the passive car and the active
//! car with fixed gains ([`design_at`]) or gains scheduled on speed. What the full car does not
//! have (the held loop, the LQG, `aero road`, `aero lap`) is refused by name with exit code 2. The pages of `--out` are the
//! half-car's, drawn from the full car's results; their map figures from the car's axles
//! ([`FullGroundEffectCar::axle_view`]).

use super::{
    AeroCommand, Common, PorpoiseOptions, bryson, curve_json, curve_text, pretty, print, show_text, speed_list,
};
use crate::Failure;
use crate::args::{out_dir, positive, write_dir};
use rideheight_study::aero::fullcar::{FullTrimSweep, design_at, stability_curve, stability_curve_with, trim_sweep};
use rideheight_study::aero::platform::{Platform, continue_on};
use rideheight_study::aero::porpoise::{self, MapCell, SweepStep};
use rideheight_study::aero::report;
use rideheight_study::aero::schedule::Schedule;
use rideheight_study::aero::speed_grid;
use rideheight_study::aero::stability::{DesignModel, FixedGains, StabilityCurve};
use rideheight_vehicle::aero::grid::GridMap;
use rideheight_vehicle::aero::{AeroMap, FullGroundEffectCar};
use rideheight_vehicle::units::Dimension;
use serde_json::json;

/// Whether `--car` names a full car: a built-in full car, or a car file with a full car's keys.
fn is_full(spec: &str) -> bool {
    match spec.strip_prefix("builtin:") {
        Some(name) => FullGroundEffectCar::BUILTIN.contains(&name),
        None => std::fs::read_to_string(spec).is_ok_and(|t| FullGroundEffectCar::is_full_car_file(&t)),
    }
}

/// The full car of `--car` (and `--map`).
fn load(c: &Common) -> Result<FullGroundEffectCar, Failure> {
    let mut car = match c.car.strip_prefix("builtin:") {
        Some(name) => {
            FullGroundEffectCar::builtin(name).map_err(|e| Failure::input(format!("--car {}: {e}", c.car)))?
        }
        None => {
            let path = std::path::Path::new(&c.car);
            let text = std::fs::read_to_string(path)
                .map_err(|e| Failure::input(format!("--car {}: cannot read the car file: {e}", c.car)))?;
            FullGroundEffectCar::from_toml(&text, path.parent())
                .map_err(|e| Failure::input(format!("--car {}: {e}", c.car)))?
        }
    };
    if let Some(m) = &c.map {
        let text = std::fs::read_to_string(m).map_err(|e| Failure::input(format!("--map {}: {e}", m.display())))?;
        let g = if m.extension().is_some_and(|x| x == "toml") {
            GridMap::from_toml(&text)
        } else {
            GridMap::from_csv(&text)
        }
        .map_err(|e| Failure::input(format!("--map {}: {e}", m.display())))?;
        car.map = AeroMap::Grid(g);
    }
    Ok(car)
}

fn refused(flag: &str, why: &str) -> Failure {
    Failure::input(format!("{flag}: not available on a full car ({why})"))
}

/// The active full car's gains: the LQR at `design_speed` on `model` ([`design_at`]).
fn design(
    car: &FullGroundEffectCar,
    design_speed: f64,
    b: [f64; 3],
    model: DesignModel,
) -> Result<FixedGains, Failure> {
    let t = continue_on(car, &car.rest()?, design_speed)?;
    Ok(design_at(car, &t, b, model)?)
}

/// Runs `c` if its `--car` is a full car (`None`: a half-car, for [`super::run`]).
pub fn run(c: &AeroCommand) -> Option<Result<(), Failure>> {
    let common = match c {
        AeroCommand::Show(a) => &a.common,
        AeroCommand::Trim(a) => &a.common,
        AeroCommand::Stability(a) => &a.common,
        AeroCommand::Porpoise(a) => &a.common,
        AeroCommand::Road(a) => &a.common,
        AeroCommand::Lap(a) => &a.common,
    };
    if !is_full(&common.car) {
        return None;
    }
    Some(match c {
        AeroCommand::Show(a) => show(&a.common),
        AeroCommand::Trim(a) => trim(a),
        AeroCommand::Stability(a) => stability(a),
        AeroCommand::Porpoise(a) => porpoise_cmd(a),
        AeroCommand::Road(_) => Err(refused(
            "aero road",
            "the local-track comparison designs the half-car's regulator; run it on a half-car",
        )),
        AeroCommand::Lap(_) => Err(refused(
            "aero lap",
            "the non-linear lap runs the half-car's held loop (set point, integral action, road); run it on a half-car",
        )),
    })
}

/// What a full car's page says first: which car, and what its active car is.
fn notes(car: &FullGroundEffectCar) -> Vec<String> {
    vec![format!(
        "A full car (heave, pitch and roll on four corners; track {:.0} mm front, {:.0} mm rear): the map at the axle ride heights, the mean of each axle's corners, each axle's downforce split equally left and right. The active car: the quasi-steady LQR over the four corners (Bryson's force per axle, shared by its corners). The map figures are drawn for the car's axles.",
        car.car.track[0] * 1e3,
        car.car.track[1] * 1e3
    )]
}

/// The destination of `--out`, checked before any work.
fn dest(c: &Common) -> Result<Option<rideheight_study::output::Destination>, Failure> {
    c.out.as_ref().map(|d| out_dir(d, c.force)).transpose()
}

fn show(c: &Common) -> Result<(), Failure> {
    let dest = dest(c)?;
    let car = load(c)?;
    let extra = format!(
        "full car: track {:.1} mm front, {:.1} mm rear, roll inertia {:.1} kg*m^2; the map at the axle ride heights (mean of the axle's corners), each axle's downforce split equally left and right\n",
        car.car.track[0] * 1e3,
        car.car.track[1] * 1e3,
        car.car.i_roll
    );
    let (mut json, t) = show_text(
        &car.car.name,
        &car.map,
        car.static_ride_height,
        car.air_density,
        car.h_cp(car.static_ride_height),
        car.sources(),
        &extra,
    );
    json["track_front"] = json!(car.car.track[0]);
    json["track_rear"] = json!(car.car.track[1]);
    json["i_roll"] = json!(car.car.i_roll);
    json["downforce_split"] = json!(
        "each axle's downforce half at its left and half at its right corner; the map at the axle ride heights (the mean of the axle's corners)"
    );
    if let Some(d) = &dest {
        let dir = write_dir(d, |p| {
            report::write_show_noted(&car.axle_view(), &json, p, &notes(&car))
        })?;
        eprintln!("wrote {}", dir.join("aero-show.html").display());
    }
    if c.json {
        return print(&pretty(&json));
    }
    print(&t)
}

fn trim_json(sw: &FullTrimSweep) -> serde_json::Value {
    json!({
        "speeds": sw.points,
        "bottoming_speed": sw.bottoming_speed,
        "divergence_speed": sw.divergence_speed,
        "stopped": sw.stopped,
        "units": {"speed": "m/s", "ride_height_*": "m", "downforce_*": "N", "roll": "rad"},
    })
}

fn trim(a: &super::SweepArgs) -> Result<(), Failure> {
    let speeds = speed_list(&a.speeds)?;
    if a.hold.is_some() {
        return Err(refused(
            "--hold",
            "the held trim (the static feedforward at a set point) is the half-car's",
        ));
    }
    let dest = dest(&a.common)?;
    let car = load(&a.common)?;
    let sw = trim_sweep(&car, &speeds)?;
    let json = trim_json(&sw);
    let rows = report::TrimRows::from(&sw);
    if let Some(d) = &dest {
        let dir = write_dir(d, |p| {
            report::write_trim_rows(&car.axle_view(), &rows, None, &json, p, &notes(&car))
        })?;
        eprintln!("wrote {}", dir.join("aero-trim.html").display());
    }
    if a.common.json {
        return print(&pretty(&json));
    }
    let roll: Vec<f64> = sw.points.iter().map(|p| p.roll).collect();
    print(&super::trim_text(
        &car.car.name,
        &car.map,
        &rows,
        Some(&roll),
        "bottoming speed (lowest corner)",
    ))
}

fn stability(a: &super::StabilityArgs) -> Result<(), Failure> {
    let speeds = speed_list(&a.speeds)?;
    let vd = positive("design-speed", &a.design_speed, Dimension::Speed)?;
    let b = bryson(&a.bryson)?;
    let model = if a.design_model.as_deref() == Some("lagged") {
        DesignModel::Lagged
    } else {
        DesignModel::QuasiSteady
    };
    if a.controller != "state" || a.sensors.is_some() {
        return Err(refused(
            "--controller lqg / --sensors",
            "the aero LQG is the half-car's (its estimator's sensor rows are the half-car's); the full car takes full-state feedback",
        ));
    }
    if a.schedule == 1 || a.schedule > 50 {
        return Err(Failure::input(format!(
            "--schedule {}: 0 (no schedule) or 2 to 50 design speeds",
            a.schedule
        )));
    }
    if a.export.is_some() && a.schedule < 2 {
        return Err(Failure::input("--export needs --schedule N (2 to 50 design speeds)"));
    }
    let dest = dest(&a.common)?;
    let export = a
        .export
        .as_ref()
        .map(|d| crate::args::flag_dir("export", d, a.common.force))
        .transpose()?;
    let car = load(&a.common)?;
    let prog = crate::progress::Progress::new(
        "aero stability (full car): trims, eigenvalues, crossings",
        None,
        speeds.len() > 400,
    );
    let sw = trim_sweep(&car, &speeds)?;
    let p = stability_curve(&car, &sw)?;
    let g = design(&car, vd, b, model)?;
    let act = stability_curve_with(
        &car,
        &sw,
        Some(&g),
        &format!("active (LQR at {vd:.1} m/s, fixed gains)"),
    )?;
    let sched = if a.schedule >= 2 {
        let ds = speed_grid(speeds[0], speeds[speeds.len() - 1], a.schedule)?;
        let s = Schedule::design_full(&car, &ds, b, model)?;
        let c = s.check_full(&car, &sw)?;
        Some((s, c))
    } else {
        None
    };
    prog.finish();
    let mut json = curve_json(&p);
    json["units"] = json!({"speed": "m/s", "eigenvalues": "[re (1/s), im (rad/s)]", "hopf_frequency": "Hz"});
    json["active"] = curve_json(&act);
    json["active"]["gains"] = serde_json::to_value(&g).expect("serializable");
    json["active"]["design_model"] = json!(model);
    json["trim_stopped"] = json!(sw.stopped);
    let mut all: Vec<&StabilityCurve> = vec![&p, &act];
    if let Some((s, c)) = &sched {
        json["scheduled"] = curve_json(c);
        json["scheduled"]["schedule"] = serde_json::to_value(s).expect("serializable");
        all.push(c);
    }
    if let (Some(e), Some((s, c))) = (&export, &sched) {
        super::export_schedule(e, s, c)?;
    }
    if let Some(d) = &dest {
        let dir = write_dir(d, |pth| {
            report::write_stability_noted(&car.axle_view(), &all, &json, pth, &notes(&car))
        })?;
        eprintln!("wrote {}", dir.join("aero-stability.html").display());
    }
    if a.common.json {
        return print(&pretty(&json));
    }
    let mut t = format!(
        "{}\nmap: {}\nspeeds {:.1} … {:.1} m/s ({} points)\n",
        car.car.name,
        car.map.describe(),
        speeds[0],
        speeds[speeds.len() - 1],
        speeds.len(),
    );
    for c in all {
        t.push_str(&curve_text(c));
    }
    print(&t)
}

fn porpoise_cmd(a: &super::PorpoiseArgs) -> Result<(), Failure> {
    let PorpoiseOptions {
        speeds,
        step,
        dwell,
        design_speed: vd,
        bryson: b,
        map: mo,
        run: opts,
        ramp: ramp_t,
        speed: v_run,
    } = PorpoiseOptions::parse(a)?;
    let act = &a.active;
    for (flag, given) in [
        ("--hold", act.hold != "trim"),
        (
            "--integral",
            crate::args::non_negative("integral", &act.integral, Dimension::Time)? != 0.0,
        ),
        ("--road", act.road.is_some()),
        ("--floor", act.floor != "local"),
    ] {
        if given {
            return Err(refused(
                flag,
                "the held loop (set point, integral action, a road under the car) is the half-car's; on the full car the active car holds its passive trim",
            ));
        }
    }
    let dest = dest(&a.common)?;
    let car = load(&a.common)?;
    let sw = trim_sweep(&car, &speeds)?;
    let p = stability_curve(&car, &sw)?;
    let g = design(&car, vd, b, DesignModel::QuasiSteady)?;
    let v_run = v_run.unwrap_or_else(|| {
        p.hopf_speed()
            .map_or(speeds[speeds.len() - 1], |h| (h * 1.05).min(speeds[speeds.len() - 1]))
    });
    let t_run = continue_on(&car, &car.rest()?, v_run)?;
    let (rp, tp) = porpoise::run_on(&car, &t_run, None, &opts)?;
    let (ra, ta) = porpoise::run_on(&car, &t_run, Some(&g), &opts)?;
    let trims: Vec<_> = sw.points.iter().map(|q| q.trim.clone()).collect();
    let prog = crate::progress::Progress::new("aero porpoise (full car): bifurcation sweep", None, true);
    let bp: Vec<SweepStep> = porpoise::bifurcation_on(&car, &trims, None, &opts)?;
    let ba: Vec<SweepStep> = porpoise::bifurcation_on(&car, &trims, Some(&g), &opts)?;
    prog.finish();
    let mut ramps = Vec::new();
    if ramp_t > 0.0 {
        let down: Vec<_> = trims.iter().rev().cloned().collect();
        for (label, g) in [("passive", None), ("active", Some(&g))] {
            for (dir, tr) in [("up", &trims), ("down", &down)] {
                ramps.push((
                    format!("{label}, speed {dir}"),
                    porpoise::ramp_on(&car, tr, g, ramp_t, step, 1e-3)?,
                ));
            }
        }
    }
    let map: Option<Vec<MapCell>> = mo.compute(&car, &speeds, Some(&g), &opts)?;
    // Each step's fields (the half-car's names: speed, amplitude, frequency, outcome, …).
    let json = json!({
        "units": {"speed": "m/s", "amplitude": "m (peak-to-peak c.p. ride height in the limit cycle, 0 if none)", "frequency": "Hz"},
        "options": opts,
        "passive_hopf_speed": p.hopf_speed(),
        "speeds": super::dwells(&bp, "up"),
        "speeds_down": super::dwells(&bp, "down"),
        "onset_speed_up": super::onset(&bp, "up"),
        "lowest_porpoising_speed_down": super::onset(&bp, "down"),
        "active": {"design_speed": vd, "speeds": super::dwells(&ba, "up"), "speeds_down": super::dwells(&ba, "down"), "onset_speed_up": super::onset(&ba, "up")},
        "run": {"speed": v_run, "passive": rp, "active": ra},
        "map": map,
        "ramps": ramps.iter().map(|(l, r)| json!({"label": l, "duration": ramp_t, "envelope": r.envelope.iter().map(|p| json!({"speed": p.0, "peak_to_peak": p.1})).collect::<Vec<_>>()})).collect::<Vec<_>>(),
    });
    if let Some(d) = &dest {
        let summary = super::porpoise_summary(p.hopf_speed(), &bp, &ba, v_run, &rp, &ra, None);
        let res = report::PorpoiseResults {
            speed: v_run,
            traces: vec![("passive".into(), &tp), (format!("active (LQR at {vd:.0} m/s)"), &ta)],
            sweeps: vec![("passive".into(), &bp[..]), ("active".into(), &ba[..])],
            map: map.as_deref().map(|m| (m, mo.axis)),
            ramps: ramps.iter().map(|(l, r)| (l.clone(), r)).collect(),
            summary,
        };
        let dir = write_dir(d, |pth| {
            report::write_porpoise_noted(&car.axle_view(), &res, &json, pth, &notes(&car))
        })?;
        eprintln!("wrote {}", dir.join("aero-porpoise.html").display());
    }
    if a.common.json {
        return print(&pretty(&json));
    }
    let mut t = format!("{}\nmap: {}\n", car.car.name, car.map.describe());
    t.push_str(&format!(
        "run at {v_run:.2} m/s, {dwell} s: passive {:?}, amplitude {:.3} mm at {:.3} Hz (floor contact {:.0} %, stalled {:.0} %); active {:?}, amplitude {:.3} mm (saturated {:.0} %)\n",
        rp.outcome,
        rp.amplitude * 1e3,
        rp.frequency,
        rp.contact_fraction * 100.0,
        rp.stalled_fraction * 100.0,
        ra.outcome,
        ra.amplitude * 1e3,
        ra.saturated_fraction * 100.0
    ));
    t.push_str("bifurcation (peak-to-peak c.p. ride height, mm):\n  speed (m/s)  passive up  passive down  active up  active down\n");
    let n = trims.len();
    let amp = |s: &[SweepStep], k: usize| s[k].result.amplitude * 1e3;
    for i in 0..n {
        t.push_str(&format!(
            "  {:11.2} {:11.3} {:13.3} {:10.3} {:12.3}\n",
            FullGroundEffectCar::speed(&trims[i]),
            amp(&bp, i),
            amp(&bp, 2 * n - 1 - i),
            amp(&ba, i),
            amp(&ba, 2 * n - 1 - i)
        ));
    }
    if !ramps.is_empty() {
        t.push_str(&format!(
            "ramps over {ramp_t} s (passive and active, up and down): the peak-to-peak envelope per half second in --json (ramps[].envelope) and on the --out page\n"
        ));
    }
    if let Some(m) = &map {
        let count = |f: &dyn Fn(&MapCell) -> bool| m.iter().filter(|c| f(c)).count();
        t.push_str(&format!(
            "porpoising map: {} cells; porpoising passive {}, active {}\n",
            m.len(),
            count(&|c| c.passive.as_ref().is_some_and(|r| r.amplitude > 0.0)),
            count(&|c| c.active.as_ref().is_some_and(|r| r.amplitude > 0.0))
        ));
    }
    print(&t)
}
