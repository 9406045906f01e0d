//! `rideheight aero …` end to end: the JSON fields scripts rely on, the pages written, and
//! bad input refused with one line and exit code 2 before any work.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rideheight"))
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = bin().args(args).arg("--json").arg("--quiet").output().unwrap();
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn trim_and_stability_print_their_named_fields() {
    let t = json(&["aero", "trim", "--points", "10"]);
    let p = &t["speeds"][3];
    for k in [
        "speed",
        "ride_height_front",
        "ride_height_rear",
        "downforce_front",
        "downforce_rear",
    ] {
        assert!(p[k].is_number(), "{k}: {p}");
    }
    assert!(t.get("bottoming_speed").is_some() && t.get("divergence_speed").is_some());
    let h = json(&["aero", "trim", "--points", "10", "--hold", "rest"]);
    assert!(
        h["held"]["hold_limit_speed"].as_f64().is_some_and(|v| v > 10.0),
        "{}",
        h["held"]
    );
    assert!(
        h["held"]["points"][0]["actuator_force_front"]
            .as_f64()
            .is_some_and(|f| f < 0.0)
    );
    let s = json(&["aero", "stability", "--points", "10"]);
    assert!(
        s["hopf_speed"].as_f64().is_some_and(|v| (70.0..85.0).contains(&v)),
        "{}",
        s["hopf_speed"]
    );
    assert!(s["hopf_frequency"].is_number());
    assert!(s["divergence_speed"].is_null());
    assert!(
        s["speeds"][0]["eigenvalues"][0]
            .as_array()
            .is_some_and(|e| e.len() == 2)
    );
    assert!(s["active"]["hopf_speed"].is_null());
    // The LQG: fixed at 30 m/s it reaches a Hopf below 140 m/s, scheduled it does not.
    let l = json(&[
        "aero",
        "stability",
        "--points",
        "27",
        "--speed-max",
        "140 m/s",
        "--controller",
        "lqg",
        "--design-speed",
        "30 m/s",
        "--schedule",
        "3",
    ]);
    assert_eq!(l["active"]["controller"], "lqg");
    assert!(
        l["active"]["lqg"]["filter_abscissa"].as_f64().is_some_and(|x| x < 0.0),
        "{}",
        l["active"]["lqg"]
    );
    assert!(
        l["active"]["hopf_speed"]
            .as_f64()
            .is_some_and(|v| (100.0..140.0).contains(&v))
    );
    assert!(l["scheduled"]["hopf_speed"].is_null() && l["scheduled"]["divergence_speed"].is_null());
    assert_eq!(l["scheduled"]["schedule"].as_array().map(Vec::len), Some(3));
}

#[test]
fn every_command_writes_its_page() {
    let d = tempfile::tempdir().unwrap();
    for (cmd, extra) in [
        ("show", vec![]),
        ("trim", vec!["--points", "8"]),
        ("stability", vec!["--points", "8"]),
        ("porpoise", vec!["--points", "4", "--map-size", "3,2", "--dwell", "2 s"]),
        ("road", vec![]),
    ] {
        let out = d.path().join(cmd);
        let o = bin()
            .args(["aero", cmd, "--quiet", "--out"])
            .arg(&out)
            .args(&extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{cmd}: {}", String::from_utf8_lossy(&o.stderr));
        let page = std::fs::read_to_string(out.join(format!("aero-{cmd}.html"))).unwrap();
        roxmltree::Document::parse(page.trim_start_matches("<!DOCTYPE html>")).unwrap();
        assert!(cmd == "road" || page.contains("<svg"), "{cmd}: no inline figure");
        assert!(!page.contains("src=\"http"), "{cmd}: fetches something");
        assert!(out.join(format!("aero-{cmd}.json")).exists());
    }
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    let d = tempfile::tempdir().unwrap();
    let gap = d.path().join("gap.csv");
    std::fs::write(
        &gap,
        "# reference_speed = 60 m/s\nride_height_front (mm),ride_height_rear (mm),downforce_front (N),downforce_rear (N)\n10,20,1,2\n10,30,1,2\n20,20,1,2\n",
    )
    .unwrap();
    let g = gap.display().to_string();
    for (args, needle) in [
        (vec!["aero", "trim", "--points", "5000"], "speed points"),
        (vec!["aero", "show", "--map", g.as_str()], "gap"),
        (vec!["aero", "trim", "--car", "builtin:nothing"], "built-in car"),
        (vec!["aero", "porpoise", "--step", "5 ms"], "step"),
        (vec!["aero", "porpoise", "--map-size", "41,40"], "1640"),
        (vec!["aero", "stability", "--speed-min", "-3 m/s"], "speed-min"),
        (
            vec!["aero", "stability", "--controller", "lqg", "--sensors", "sonar"],
            "\"sonar\"",
        ),
        (vec!["aero", "stability", "--sensors", "gyro"], "--controller lqg"),
        (
            vec![
                "aero",
                "stability",
                "--controller",
                "lqg",
                "--design-model",
                "quasi-steady",
            ],
            "lagged model",
        ),
        (
            vec![
                "aero",
                "stability",
                "--controller",
                "lqg",
                "--schedule",
                "2",
                "--export",
                "x",
            ],
            "state-feedback",
        ),
    ] {
        let o = bin().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// The map `aero show` writes is a map file: read back with `--map` (bicubic Hermite on the
/// 61 × 61 samples of the analytic floor, 1.2 mm spacing) it gives the analytic floor's trims
/// to within the interpolation error (a few µm).
#[test]
fn the_shown_map_reads_back_as_a_map_file() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("show");
    let o = bin()
        .args(["aero", "show", "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let map = out.join("aero-show.csv");
    let a = json(&["aero", "trim", "--points", "5", "--speed-max", "80 m/s"]);
    let b = json(&[
        "aero",
        "trim",
        "--points",
        "5",
        "--speed-max",
        "80 m/s",
        "--map",
        map.to_str().unwrap(),
    ]);
    for i in 0..5 {
        for k in ["ride_height_front", "ride_height_rear"] {
            let (x, y) = (a["speeds"][i][k].as_f64().unwrap(), b["speeds"][i][k].as_f64().unwrap());
            assert!((x - y).abs() < 2e-5, "{k} at {}: {x} vs {y}", a["speeds"][i]["speed"]);
        }
    }
}

/// A schedule whose check finds an unstable frozen-speed loop is never exported: exit 3, the
/// speed named, nothing written (two designs over 10–200 m/s fail at 116 m/s).
#[test]
fn an_unstable_schedule_is_not_exported() {
    let d = tempfile::tempdir().unwrap();
    let dest = d.path().join("sched");
    let o = bin()
        .args([
            "aero",
            "stability",
            "--speed-max",
            "200 m/s",
            "--points",
            "96",
            "--schedule",
            "2",
            "--export",
        ])
        .arg(&dest)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("not stable at") && err.contains("nothing was written"),
        "{err}"
    );
    assert!(!dest.exists());
    // A folder holding someone else's file is refused by the flag that named it.
    let foreign = d.path().join("foreign");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    let o = bin()
        .args(["aero", "stability", "--points", "5", "--schedule", "2", "--export"])
        .arg(&foreign)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with("error: --export ") && err.contains("notes.txt"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(&foreign).unwrap().count(), 1);
}
