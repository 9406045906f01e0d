//! The binary as a user meets it: exit codes, one-line errors, the JSON formats.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rideheight"))
}

fn carex(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../equations/tests/data/carex")
        .join(format!("{name}.json"))
}

#[test]
fn solve_care_prints_the_documented_json() {
    let out = bin()
        .args(["solve", "care", "--input"])
        .arg(carex("paper_halfcar_rho1e+06"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["X"].as_array().unwrap().len(), 8);
    assert_eq!(v["K"].as_array().unwrap().len(), 2);
    assert_eq!(v["closed_loop_eigenvalues"].as_array().unwrap().len(), 8);
    let r = &v["report"];
    assert_eq!(r["closed_loop_asymptotically_stable"], false);
    assert_eq!(r["kind"], "strong");
    assert_eq!(v["certified"], true);
    assert!(r["relative_residual"].as_f64().unwrap() < 1e-14);
    assert_eq!(r["unmoved_modes"].as_array().unwrap().len(), 4);
    // F1 front on x3 against NOTES.md's reference.
    let k = v["K"][0][2].as_f64().unwrap();
    assert!((k + 42541.7793206474).abs() < 1e-6);
}

#[test]
fn solve_other_equations() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("s.json");
    std::fs::write(
        &f,
        r#"{"A": [[-1, 0], [0, -2]], "B": [[-3]], "C": [[1], [1]], "Q": [[1, 0], [0, 1]]}"#,
    )
    .unwrap();
    for (eq, x00) in [("lyap", 0.5), ("sylvester", -0.25)] {
        let out = bin().args(["solve", eq, "-i"]).arg(&f).output().unwrap();
        assert!(out.status.success(), "{eq}: {}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!((v["X"][0][0].as_f64().unwrap() - x00).abs() < 1e-15, "{eq}");
    }
    std::fs::write(&f, r#"{"A": [[0.5]], "B": [[1]], "Q": [[1]], "R": [[1]]}"#).unwrap();
    let out = bin().args(["solve", "dlyap", "-i"]).arg(&f).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["X"][0][0].as_f64().unwrap() - 4.0 / 3.0).abs() < 1e-15);
    let out = bin().args(["solve", "dare", "-i"]).arg(&f).output().unwrap();
    assert!(out.status.success());
}

fn fails(args: &[&str], input: &str, code: i32, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("in.json");
    std::fs::write(&f, input).unwrap();
    let out = bin().args(args).arg(&f).output().unwrap();
    assert_eq!(out.status.code(), Some(code), "{args:?} {input}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.contains(needle), "{err} lacks {needle}");
    assert!(out.stdout.is_empty());
}

#[test]
fn solve_errors_are_one_line_and_name_the_problem() {
    fails(&["solve", "care", "-i"], "{", 2, "not valid JSON");
    fails(
        &["solve", "care", "-i"],
        r#"{"A": [[1]], "B": [[1]], "Q": [[1]]}"#,
        2,
        "field R is missing",
    );
    fails(
        &["solve", "care", "-i"],
        r#"{"A": [[1, 2]], "B": [[1]], "Q": [[1]], "R": [[1]]}"#,
        2,
        "A must be square",
    );
    fails(
        &["solve", "care", "-i"],
        r#"{"A": [[1]], "B": [[1]], "Q": [[1]], "R": [[0]]}"#,
        2,
        "R must be symmetric positive definite",
    );
    fails(
        &["solve", "care", "-i"],
        r#"{"A": [[1]], "B": [["x"]], "Q": [[1]], "R": [[1]]}"#,
        2,
        "B[0][0] must be a number",
    );
    fails(
        &["solve", "care", "-i"],
        r#"{"A": [[1, 0], [0, 2]], "B": [[1], [0]], "Q": [[1, 0], [0, 1]], "R": [[1]]}"#,
        1,
        "not stabilizable",
    );
    fails(
        &["solve", "lyap", "-i"],
        r#"{"A": [[0, 1], [-1, 0]], "Q": [[1, 0], [0, 1]]}"#,
        1,
        "singular",
    );
}

#[test]
fn carex_2_5_eps0_needs_the_flag_and_is_flagged() {
    let out = bin()
        .args(["solve", "care", "-i"])
        .arg(carex("carex_2_5_eps0"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("positive semidefinite"));
    let out = bin()
        .args(["solve", "care", "--allow-indefinite-q", "-i"])
        .arg(carex("carex_2_5_eps0"))
        .output()
        .unwrap();
    // Returned (the gain stabilizes the loop as computed), with the margin flagged as
    // unresolved in the report and a warning on stderr: the exact closed loop lies on the axis.
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["report"]["margin_resolved"], false);
    assert!(String::from_utf8_lossy(&out.stderr).contains("warning"));
}

#[test]
fn uncertified_solutions_exit_3_with_the_json_and_the_reason() {
    // CAREX 2.2's data with ε = 2⁻⁵⁰ (cond(R) ≈ 4.5e15, cond(R)·ε ≈ 1): the residual of the
    // CARE cannot be brought down (its quadratic term cancels to the last digit).
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("r.json");
    std::fs::write(
        &f,
        r#"{"A": [[-0.1, 0], [0, -0.02]], "B": [[0.1, 0], [0.001, 0.01]], "R": [[1.0000000000000009, 1], [1, 1]], "Q": [[100, 1000], [1000, 10000]]}"#,
    )
    .unwrap();
    let out = bin().args(["solve", "care", "-i"]).arg(&f).output().unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("not certified") && err.contains("residual"), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["certified"], false);
    assert_eq!(v["certificate_failures"][0]["check"], "residual");
    // The same with a big A: X overflows; still exit 3 and one line, never X = 0 with exit 0.
    std::fs::write(&f, r#"{"A": [[1e308]], "B": [[1]], "Q": [[1]], "R": [[1]]}"#).unwrap();
    let out = bin().args(["solve", "care", "-i"]).arg(&f).output().unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(String::from_utf8_lossy(&out.stderr).trim().lines().count(), 1);
}

#[test]
fn dare_with_an_unseen_unstable_mode_is_solved() {
    // The review's case: A = 1.1, B = 1, Q = 0, R = 1 was refused; X = 0.21 exists.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("d.json");
    std::fs::write(&f, r#"{"A": [[1.1]], "B": [[1]], "Q": [[0]], "R": [[1]]}"#).unwrap();
    let out = bin().args(["solve", "dare", "-i"]).arg(&f).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["X"][0][0].as_f64().unwrap() - 0.21).abs() < 1e-15);
    assert_eq!(v["report"]["mirrored_modes"].as_array().unwrap().len(), 1);
}

#[test]
fn car_files_errors_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("car.toml");
    let out = bin().args(["car", "init"]).arg(&f).output().unwrap();
    assert!(out.status.success());
    let out = bin().args(["car", "init"]).arg(&f).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "refuses to overwrite");
    let text = std::fs::read_to_string(&f)
        .unwrap()
        .replace("k_f = \"3500 lbf/in\"", "k_f = \"58 in\"");
    std::fs::write(&f, text).unwrap();
    let out = bin().args(["car", "show", "--car"]).arg(&f).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("k_f") && err.contains("58 in") && err.contains("stiffness"),
        "{err}"
    );
}

#[test]
fn paper_writes_a_report_and_says_where() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args(["paper", "--sweep-points", "10", "--out"])
        .arg(dir.path().join("p"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let line = String::from_utf8_lossy(&out.stdout);
    assert_eq!(line.trim_end().lines().count(), 1);
    assert!(line.contains("report.html"));
    assert!(dir.path().join("p/report.html").exists());
}

#[test]
fn design_and_sweep_and_simulate() {
    let out = bin().args(["design", "--json", "--rho", "1000"]).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["F1"][0][0], 0.0);
    let out = bin().args(["sweep", "--points", "3", "--json"]).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 3);
    assert!(v[0]["metrics"]["peak_front_force"].as_f64().unwrap() > 0.0);
    let out = bin()
        .args([
            "simulate",
            "--scenario",
            "road-sine",
            "--duration",
            "0.1 s",
            "--amplitude",
            "1 in",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = String::from_utf8_lossy(&out.stdout);
    assert_eq!(csv.lines().count(), 102);
    let out = bin().args(["simulate", "--step", "-1 ms"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = bin().args(["design", "--q", "1,2,3"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("output weights"));
}

#[test]
fn analyze_reports_unbounded_tyre_quantities_on_the_paper_car() {
    let out = bin().args(["analyze", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let qs = v["analysis"]["quantities"].as_array().unwrap();
    let find = |n: &str| qs.iter().find(|q| q["name"] == n).unwrap().clone();
    assert_eq!(find("rms_cpdp")["value"], 0.0);
    assert!(find("rms_suspension_travel_front")["value"].is_null());
    assert!(
        find("rms_suspension_travel_front")["unbounded_because"]
            .as_str()
            .unwrap()
            .contains("26.19 Hz")
    );
    let out = bin().args(["analyze", "--road-rms", "3 furlongs"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn speed_option_scales_the_aero_spring() {
    let json = |args: &[&str]| -> serde_json::Value {
        let out = bin().args(args).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let a = json(&["design", "--json"]);
    let b = json(&["design", "--json", "--speed", "100 mph"]);
    assert_ne!(a["F1"][0][2], b["F1"][0][2]);
    let out = bin().args(["design", "--speed=0 mph"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("speed"));
}

#[test]
fn export_writes_three_formats() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args(["export", "--force-limit", "2 kN", "--out"])
        .arg(dir.path().join("e"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in [
        "gains.rs",
        "gains.json",
        "gains.h",
        "rideheight_controller.c",
        "rideheight_controller.h",
    ] {
        assert!(dir.path().join("e").join(f).exists(), "{f}");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("e/gains.json")).unwrap()).unwrap();
    assert_eq!(v["u_max"][0], 2000.0);
    let out = bin().args(["export", "--force-limit", "2 in"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn zero_weights_give_the_least_effort_stabilizing_design() {
    // ρ = 0 and --q 0,0 (the Riccati issue): no cost on the outputs, so the regulator moves
    // the unstable aero mode (+9.21 rad/s) to its mirror image and leaves the rest.
    for args in [&["design", "--rho", "0"][..], &["design", "--q", "0,0"][..]] {
        let out = bin().args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("moved (unstable, unseen by the cost): 9.208"), "{text}");
    }
    let out = bin().args(["design", "--rho", "0", "--json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Every pole stable but those left on the axis (tyres, the rigid-body pair at 0), whose
    // computed real parts are rounding.
    for p in v["closed_loop_poles"].as_array().unwrap() {
        assert!(p[0].as_f64().unwrap() <= 1e-12, "{p}");
    }
    let left = v["riccati"]["boundary_modes"].as_array().unwrap().len();
    let on_axis = v["closed_loop_poles"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| !(p[0].as_f64().unwrap() < -1e-12))
        .count();
    assert_eq!(left, on_axis);
}

#[test]
fn the_firmware_example_holds_the_default_export() {
    // examples/firmware (built by .ci/run) includes gains.rs as `rideheight export` writes it
    // with the defaults: a fresh export must be the same file, so the example cannot drift.
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args(["export", "--out"])
        .arg(dir.path().join("e"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fresh = std::fs::read_to_string(dir.path().join("e/gains.rs")).unwrap();
    let committed = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/firmware/src/gains.rs"),
    )
    .unwrap();
    assert!(
        fresh == committed,
        "examples/firmware/src/gains.rs is stale: regenerate it with `rideheight export --out DIR` and copy DIR/gains.rs"
    );
}

#[test]
fn digital_writes_the_study_and_refuses_bad_timing() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args(["digital", "--points", "6", "--fractions", "0,1", "--out"])
        .arg(dir.path().join("d"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("naive design goes unstable beyond h ="), "{text}");
    for f in [
        "digital.html",
        "digital.csv",
        "digital.json",
        "digital-cost.svg",
        "digital-radius.png",
    ] {
        assert!(dir.path().join("d").join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(dir.path().join("d/digital.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6 * 2);
    for (args, needle) in [
        (
            vec!["digital", "--sample-period", "2 ms", "--delay", "3 ms"],
            "longer than",
        ),
        (vec!["digital", "--fractions", "0,1.5"], "[0, 1]"),
        (vec!["digital", "--sample-period", "0"], "sample-period"),
        (vec!["digital", "--rho=-1"], "weight"),
    ] {
        let out = bin().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle) && err.lines().count() == 1, "{args:?}: {err}");
    }
}

#[test]
fn lqg_reports_margins_and_names_what_a_sensor_set_cannot_see() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args(["lqg", "--duration", "3 s", "--out"])
        .arg(dir.path().join("l"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("phase margin") && text.contains("aero stiffness"),
        "{text}"
    );
    for f in [
        "lqg.html",
        "lqg.json",
        "lqg-sim.csv",
        "lqg-ka.csv",
        "lqg-sim.svg",
        "lqg-ka.png",
        "lqg-loops.svg",
        "lqg-loops.csv",
    ] {
        assert!(dir.path().join("l").join(f).exists(), "{f}");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("l/lqg.json")).unwrap()).unwrap();
    assert_eq!(v["sensors"].as_array().unwrap().len(), 3);
    assert_eq!(v["analysis"]["margins"].as_array().unwrap().len(), 2);
    // A gyro alone cannot see the pitch angle: exit 2, the mode and the state named, and no
    // results left behind.
    let out = bin()
        .args(["lqg", "--sensors", "gyro", "--out"])
        .arg(dir.path().join("g"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("x7") && err.contains("cannot see"), "{err}");
    assert!(!dir.path().join("g").exists());
    let out = bin().args(["lqg", "--sensors", "lasers,sonar"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("sonar"));
}

#[test]
fn analyze_writes_a_page_with_the_monte_carlo_beside_the_exact_values() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args([
            "analyze",
            "--road",
            "iso:C",
            "--monte-carlo",
            "2",
            "--mc-duration",
            "5 s",
            "--out",
        ])
        .arg(dir.path().join("a"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let html = std::fs::read_to_string(dir.path().join("a/analyze.html")).unwrap();
    assert!(
        html.contains("rms_cpdp") && html.contains("Monte Carlo (2 seeded runs"),
        "{html}"
    );
    assert!(
        html.contains("unbounded"),
        "the paper's undamped tyres make stroke unbounded"
    );
    let csv = std::fs::read_to_string(dir.path().join("a/analyze.csv")).unwrap();
    let row = csv.lines().find(|l| l.starts_with("rms_pitch,")).unwrap();
    assert_eq!(row.split(',').count(), 6, "{row}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("a/analyze.json")).unwrap()).unwrap();
    assert_eq!(v["monte_carlo"]["runs"], 2);
}

/// Issue 10: the report says which wheel tracks ran (ISO roads: the rear follows the front
/// by default), `+independent` asks for the paper's tracks, bad suffixes are input errors.
#[test]
fn analyze_says_which_tracks_ran() {
    let out = bin().args(["analyze", "--road", "iso:C"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("rear wheels on the front's track 27.3 ms later (Padé order 6)"),
        "{text}"
    );
    let out = bin()
        .args(["analyze", "--road", "iso:C+independent", "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        v["analysis"]["tracks"],
        "independent tracks under the front and rear wheels"
    );
    let out = bin().args(["analyze", "--road", "paper"]).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("independent tracks"));
    let out = bin().args(["analyze", "--road", "iso:C+sideways"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// Issue 10: the active built-in car, the negligible-force warning on the paper's weights,
/// Bryson weights that silence it, and `car init` writing the car with its sources.
#[test]
fn active_car_bryson_and_car_init() {
    let out = bin()
        .args(["analyze", "--car", "builtin:march-83c-active", "--road", "iso:A"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("this design is the passive car"));
    let out = bin()
        .args([
            "analyze",
            "--car",
            "builtin:march-83c-active",
            "--road",
            "iso:A",
            "--bryson",
            "2 mm,0.1 deg,3 kN",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for q in v["analysis"]["quantities"].as_array().unwrap() {
        assert!(q["value"].is_number(), "{q}");
    }
    let out = bin().args(["analyze", "--bryson", "2 mm,3 kN"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = bin()
        .args(["analyze", "--bryson", "2 mm,0.1 furlong,3 kN"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = bin().args(["analyze", "--car", "builtin:gt"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("active.toml");
    let out = bin()
        .args(["car", "init"])
        .arg(&f)
        .args(["--car", "builtin:march-83c-active"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&f).unwrap();
    assert!(text.contains("ASSUMPTION") && text.contains("tyre_contact_length"));
    let out = bin().args(["car", "show", "--car"]).arg(&f).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let shown = String::from_utf8_lossy(&out.stdout);
    assert!(
        shown.contains("actuator_bandwidth") && shown.contains("k_sf"),
        "{shown}"
    );
}

/// Issue 10: the k_a range is reported as searched, not as the old −99.9 % floor.
#[test]
fn lqg_reports_the_ka_search_honestly() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args(["lqg", "--duration", "1 s", "--out"])
        .arg(dir.path().join("l"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("stable over the whole range searched below") && !text.contains("-99.9"),
        "{text}"
    );
}

#[test]
fn fullcar_designs_and_analyses_the_full_car() {
    let out = bin().args(["fullcar", "--road", "A", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["F1"].as_array().unwrap().len(), 4);
    let qs = v["analysis"]["quantities"].as_array().unwrap();
    let roll = qs.iter().find(|q| q["name"] == "rms_roll").unwrap();
    assert!(roll["value"].as_f64().unwrap() > 0.0);
    let kinds: Vec<&str> = v["analysis"]["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["kind"].as_str().unwrap())
        .collect();
    assert!(kinds.iter().any(|k| k.starts_with("roll")), "{kinds:?}");
    // Bad input: one line, exit 2, naming the value.
    for (args, needle) in [
        (&["fullcar", "--q", "yaw=1"][..], "yaw"),
        (&["fullcar", "--bryson", "2 mm,0.1 deg"][..], "four"),
        (&["fullcar", "--car", "no-such-car.toml"][..], "no-such-car.toml"),
        (&["fullcar", "--road", "Z"][..], "Z"),
    ] {
        let out = bin().args(args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(needle) && err.trim().lines().count() == 1,
            "{args:?}: {err}"
        );
    }
}

#[test]
fn lap_writes_the_three_runs_and_refuses_a_bad_lap_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args(["lap", "--quiet", "--out"])
        .arg(dir.path().join("l"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("passive") && text.contains("feedforward"), "{text}");
    for f in [
        "lap.html",
        "lap.csv",
        "lap.json",
        "lap-ride-heights.svg",
        "lap-pitch-roll.png",
    ] {
        assert!(dir.path().join("l").join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(dir.path().join("l/lap.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("time (s),a_x (m/s^2),a_y (m/s^2),CPDP (m) [passive]"),
        "{header}"
    );
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "t,ax,ay\n0,0,0\n").unwrap();
    let out = bin()
        .args(["lap", "--lap"])
        .arg(&bad)
        .arg("--out")
        .arg(dir.path().join("m"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("bad.csv") && err.trim().lines().count() == 1, "{err}");
    assert!(!dir.path().join("m").exists(), "a refused run writes nothing");
}

#[test]
fn car_init_full_writes_a_full_car_file_that_fullcar_reads() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("full.toml");
    let out = bin()
        .args(["car", "init", "--full", "--car", "builtin:march-83c-active"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("track_front") && text.contains("ASSUMPTION"), "{text}");
    let run = |f: &std::path::Path| {
        bin()
            .args(["fullcar", "--road", "A", "--json", "--car"])
            .arg(f)
            .output()
            .unwrap()
    };
    let a = run(&file);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let b = bin().args(["fullcar", "--road", "A", "--json"]).output().unwrap();
    let (va, vb): (serde_json::Value, serde_json::Value) = (
        serde_json::from_slice(&a.stdout).unwrap(),
        serde_json::from_slice(&b.stdout).unwrap(),
    );
    let roll = |v: &serde_json::Value| {
        v["analysis"]["quantities"]
            .as_array()
            .unwrap()
            .iter()
            .find(|q| q["name"] == "rms_roll")
            .unwrap()["value"]
            .as_f64()
            .unwrap()
    };
    assert!(
        (roll(&va) - roll(&vb)).abs() <= 1e-9 * roll(&vb),
        "the file is the built-in car"
    );
    std::fs::write(&file, text.replace("track_front = \"68 in\"", "track_front = \"0 in\"")).unwrap();
    let e = run(&file);
    let err = String::from_utf8_lossy(&e.stderr);
    assert_eq!(e.status.code(), Some(2), "{err}");
    assert!(err.contains("track_front") && err.trim().lines().count() == 1, "{err}");
}
