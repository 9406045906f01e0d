//! `rideheight aero …` on a full car: the half-car's JSON fields (and roll), the symmetric
//! full car agreeing with the half-car, a full-car file, and the options without meaning on
//! the full car refused by name with one line and exit code 2.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rideheight"))
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = bin().args(args).arg("--json").arg("--quiet").output().unwrap();
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

const FULL: &str = "builtin:ground-effect-full";

#[test]
fn full_car_trim_and_stability_print_the_half_cars_fields_and_values() {
    let f = json(&["aero", "trim", "--car", FULL, "--points", "10"]);
    let h = json(&["aero", "trim", "--points", "10"]);
    let (fp, hp) = (f["speeds"].as_array().unwrap(), h["speeds"].as_array().unwrap());
    assert_eq!(fp.len(), 10);
    for (a, b) in fp.iter().zip(hp) {
        for k in [
            "speed",
            "ride_height_front",
            "ride_height_rear",
            "downforce_front",
            "downforce_rear",
        ] {
            let (x, y) = (a[k].as_f64().unwrap(), b[k].as_f64().unwrap());
            let tol = if k.starts_with("ride") {
                1e-9
            } else {
                1e-9 * y.abs().max(1.0)
            };
            assert!((x - y).abs() <= tol, "{k}: {x} against {y}");
        }
        for k in [
            "roll",
            "ride_height_fl",
            "ride_height_fr",
            "ride_height_rl",
            "ride_height_rr",
        ] {
            assert!(a[k].is_number(), "{k}: {a}");
        }
    }
    let fs = json(&["aero", "stability", "--car", FULL, "--points", "19"]);
    let hs = json(&["aero", "stability", "--points", "19"]);
    for k in ["hopf_speed", "hopf_frequency"] {
        let (x, y) = (fs[k].as_f64().unwrap(), hs[k].as_f64().unwrap());
        assert!((x - y).abs() <= 1e-6 * y, "{k}: {x} against {y}");
    }
    assert!(fs["divergence_speed"].is_null());
    assert!(fs["hopf"]["mode"]["roll"].as_f64().is_some_and(|r| r < 1e-9));
    assert!(
        hs["hopf"]["mode"].get("roll").is_none(),
        "the half-car's JSON has no roll"
    );
    assert_eq!(fs["speeds"].as_array().unwrap().len(), 19);
    assert!(fs["speeds"][0]["eigenvalues"].as_array().unwrap().len() == 20);
    let (fa, ha) = (&fs["active"]["speeds"], &hs["active"]["speeds"]);
    let worst = |s: &serde_json::Value| {
        s.as_array()
            .unwrap()
            .iter()
            .map(|x| x["spectral_abscissa"].as_f64().unwrap())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    assert!(
        worst(fa) < 0.0 && (worst(fa) - worst(ha)).abs() < 1e-4 * worst(ha).abs(),
        "{} against {}",
        worst(fa),
        worst(ha)
    );
}

/// The lagged design at 30 m/s reaches a Hopf crossing of its fixed gains at the half-car's
/// speed and frequency (to 1e-5: the two Riccati solutions differ by a few 1e-6).
#[test]
fn the_full_cars_lagged_design_has_the_half_cars_hopf_speed() {
    let args = [
        "aero",
        "stability",
        "--design-model",
        "lagged",
        "--design-speed",
        "30 m/s",
        "--speed-max",
        "140 m/s",
        "--points",
        "14",
    ];
    let h = json(&args);
    let mut full = args.to_vec();
    full.extend(["--car", FULL]);
    let f = json(&full);
    for k in ["hopf_speed", "hopf_frequency"] {
        let (x, y) = (f["active"][k].as_f64().unwrap(), h["active"][k].as_f64().unwrap());
        assert!((x - y).abs() <= 1e-5 * y, "{k}: {x} against {y}");
    }
    assert_eq!(f["active"]["design_model"], "lagged");
}

#[test]
fn full_car_porpoise_prints_speed_amplitude_frequency() {
    let p = json(&[
        "aero",
        "porpoise",
        "--car",
        FULL,
        "--speed-min",
        "60 m/s",
        "--speed-max",
        "90 m/s",
        "--points",
        "2",
        "--dwell",
        "8 s",
        "--map-size",
        "0,0",
        "--ramp",
        "0",
    ]);
    let up = p["speeds"].as_array().unwrap();
    assert_eq!(up.len(), 2);
    for s in up {
        for k in ["speed", "amplitude", "frequency"] {
            assert!(s[k].is_number(), "{k}: {s}");
        }
    }
    assert_eq!(up[0]["amplitude"].as_f64(), Some(0.0), "60 m/s: {}", up[0]);
    assert!(up[1]["amplitude"].as_f64().unwrap() > 1e-3, "90 m/s: {}", up[1]);
    assert!(p["run"]["passive"]["amplitude"].is_number());
    // The active car at 60 m/s holds its trim; (stepping straight to 90 m/s from there it
    // saturates and can porpoise: no claim about that step here).
    let active = p["active"]["speeds"].as_array().unwrap();
    assert_eq!(active.len(), 2);
    assert_eq!(active[0]["amplitude"].as_f64(), Some(0.0), "{}", active[0]);
    assert!(p["run"]["active"]["amplitude"].is_number());
}

#[test]
fn a_full_car_file_with_an_aero_table_runs() {
    let dir = tempfile::tempdir().unwrap();
    let dir = dir.path();
    let mut text = rideheight_vehicle::fullcar::FullCarParams::builtin("march-83c-active-full")
        .unwrap()
        .to_toml_commented();
    text.push_str("\n[aero]\nstatic_ride_height_front = \"32 mm\"\nstatic_ride_height_rear = \"44 mm\"\nmap = \"floor\"\n[aero.floor]\nreference_speed = \"200 mph\"\npeak_downforce = \"15 kN\"\ncritical_height = \"25 mm\"\nfloor_length = \"3 m\"\ncp_shift = 0.5\n");
    let path = dir.join("full.toml");
    std::fs::write(&path, &text).unwrap();
    let t = json(&["aero", "trim", "--car", path.to_str().unwrap(), "--points", "4"]);
    assert_eq!(t["speeds"].as_array().unwrap().len(), 4);
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, text.replace("map = \"floor\"", "map = \"flor\"")).unwrap();
    let o = bin()
        .args(["aero", "trim", "--car", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// `--schedule N --export DIR` on the full car: the schedule is checked on the grid and
/// written with the four corners' inputs.
#[test]
fn the_full_cars_schedule_is_checked_and_exported() {
    let dir = tempfile::tempdir().unwrap();
    let e = dir.path().join("sched");
    let o = bin()
        .args([
            "aero",
            "stability",
            "--car",
            FULL,
            "--points",
            "14",
            "--speed-max",
            "140 m/s",
        ])
        .args([
            "--design-model",
            "lagged",
            "--design-speed",
            "30 m/s",
            "--schedule",
            "3",
            "--json",
            "--export",
        ])
        .arg(&e)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        j["active"]["hopf_speed"].as_f64().is_some_and(|v| v < 140.0),
        "{}",
        j["active"]["hopf_speed"]
    );
    assert!(j["scheduled"]["hopf_speed"].is_null());
    let rs = std::fs::read_to_string(e.join("schedule.rs")).unwrap();
    assert!(
        rs.contains("SpeedSchedule<3, 4, 20>") && rs.contains("roll_rate"),
        "{rs}"
    );
}

#[test]
fn options_without_meaning_on_the_full_car_are_refused_by_name() {
    for (args, flag) in [
        (vec!["aero", "trim", "--hold", "rest"], "--hold"),
        (vec!["aero", "stability", "--controller", "lqg"], "--controller lqg"),
        (vec!["aero", "porpoise", "--hold", "rest"], "--hold"),
        (vec!["aero", "porpoise", "--road", "iso:C"], "--road"),
        (vec!["aero", "road"], "aero road"),
        (vec!["aero", "lap"], "aero lap"),
    ] {
        let o = bin().args(&args).args(["--car", FULL]).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: {e}");
        assert!(e.contains(flag) && e.contains("full car"), "{args:?}: {e}");
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn full_car_pages_are_written_with_their_note() {
    let dir = tempfile::tempdir().unwrap();
    for (cmd, page) in [
        ("show", "aero-show.html"),
        ("stability", "aero-stability.html"),
        ("trim", "aero-trim.html"),
    ] {
        let out = dir.path().join(cmd);
        let o = bin()
            .args(["aero", cmd, "--car", FULL, "--quiet", "--out"])
            .arg(&out)
            .args(if cmd == "show" { vec![] } else { vec!["--points", "6"] })
            .output()
            .unwrap();
        assert!(o.status.success(), "{cmd}: {}", String::from_utf8_lossy(&o.stderr));
        let html = std::fs::read_to_string(out.join(page)).unwrap();
        assert!(html.contains("A full car (heave, pitch and roll"), "{cmd}");
        assert!(html.contains("ground-effect full car"), "{cmd}");
    }
}
