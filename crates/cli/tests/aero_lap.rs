//! `rideheight aero lap` and the held/road options of `aero porpoise` end to end: the JSON
//! fields, the page, and bad input refused with one line and exit code 2 before any work.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rideheight"))
}

#[test]
fn the_lap_prints_both_runs_and_writes_its_page() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("lap");
    let o = bin()
        .args(["aero", "lap", "--json", "--quiet", "--speed-max", "70 m/s", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for run in ["fixed", "scheduled"] {
        for k in [
            "rms_cp_error",
            "peak_cp_error",
            "min_ride_height",
            "floor_contact_time",
            "saturation_time",
        ] {
            assert!(j[run][k].is_number(), "{run}.{k}: {}", j[run]);
        }
        assert_eq!(j[run]["porpoising"], serde_json::json!(false), "{}", j[run]);
    }
    let page = std::fs::read_to_string(out.join("aero-lap.html")).unwrap();
    roxmltree::Document::parse(page.trim_start_matches("<!DOCTYPE html>")).unwrap();
    assert!(page.contains("<svg"));
    for f in [
        "aero-lap.json",
        "aero-lap.csv",
        "lap-speed.svg",
        "lap-ride-height.png",
        "lap-force.svg",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
}

#[test]
fn porpoise_holds_a_set_point_on_a_road() {
    let o = bin()
        .args([
            "aero",
            "porpoise",
            "--json",
            "--quiet",
            "--points",
            "3",
            "--map-size",
            "0,0",
            "--ramp",
            "0 s",
            "--dwell",
            "1 s",
            "--hold",
            "rest",
            "--integral",
            "0.5 s",
            "--road",
            "iso:C",
            "--floor",
            "averaged",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["active"]["hold"], serde_json::json!("rest"));
    assert!(
        j["active"]["integral_time"]
            .as_f64()
            .is_some_and(|t| (t - 0.5).abs() < 1e-12)
    );
    assert!(j["road"]["rms"].as_f64().is_some_and(|r| r > 1e-4));
}

/// A lap file with a speed column gives the trace; one without is refused by name.
#[test]
fn a_lap_file_gives_its_speed_trace() {
    let d = tempfile::tempdir().unwrap();
    let with = d.path().join("with.csv");
    std::fs::write(
        &with,
        "time (s), speed (m/s), a_x (g), a_y (g)\n0,40,0,0\n5,80,0.8,0\n10,80,0,0\n12,40,-2,0\n15,40,0,3\n",
    )
    .unwrap();
    let o = bin()
        .args(["aero", "lap", "--json", "--quiet", "--lap"])
        .arg(&with)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let s = j["schedule_speeds"].as_array().unwrap();
    assert!((s[0].as_f64().unwrap() - 40.0).abs() < 1e-9 && (s[2].as_f64().unwrap() - 80.0).abs() < 1e-9);
    let without = d.path().join("without.csv");
    std::fs::write(&without, "time (s), a_x (g), a_y (g)\n0,0,0\n5,0,0\n").unwrap();
    let o = bin().args(["aero", "lap", "--lap"]).arg(&without).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("speed column"));
}

#[test]
fn bad_lap_and_hold_input_is_one_line_and_exit_2() {
    for (args, needle) in [
        (vec!["aero", "lap", "--hold", "30 mm"], "--hold"),
        (vec!["aero", "lap", "--schedule", "1"], "--schedule"),
        (vec!["aero", "lap", "--step", "5 ms"], "--step"),
        (vec!["aero", "lap", "--floor", "averaged"], "--road"),
        (vec!["aero", "lap", "--road", "iso:Z"], "road"),
        (vec!["aero", "lap", "--speed-max", "300 m/s"], "lap speeds"),
        (
            vec!["aero", "porpoise", "--floor", "sideways", "--road", "iso:C"],
            "--floor",
        ),
        (vec!["aero", "porpoise", "--integral", "-1 s"], "integral"),
    ] {
        let o = bin().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
