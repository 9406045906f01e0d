//! Every command on both cars: a full car (built-in or a file `car init --full` wrote) runs
//! through design, simulate, sweep, analyze, tradeoff, digital, lqg and export with the
//! outputs each documents; the paper's car on four corners gives the half-car's numbers where
//! the two are the same problem; flags that mean nothing for one car are refused by name.

use std::path::Path;
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rideheight"))
}

fn run(dir: &Path, args: &[&str]) -> Output {
    bin().current_dir(dir).args(args).output().unwrap()
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let out = run(dir, args);
    assert!(
        out.status.success(),
        "{args:?}: exit {:?}\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn refused(dir: &Path, args: &[&str], names: &[&str]) {
    let out = run(dir, args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim().lines().count(), 1, "{args:?}: one line: {err}");
    for n in names {
        assert!(err.contains(n), "{args:?}: {err} should name {n}");
    }
    assert!(!err.contains("panicked") && !err.contains("{ "), "{err}");
}

#[test]
fn every_command_runs_on_a_full_car_file_and_a_built_in_full_car() {
    let dir = tempfile_dir("every");
    ok(
        &dir,
        &[
            "car",
            "init",
            "--full",
            "--car",
            "builtin:march-83c-active",
            "full.toml",
        ],
    );
    for car in ["full.toml", "builtin:march-83c-active-full"] {
        let d = ok(&dir, &["design", "--car", car, "--json"]);
        let v: serde_json::Value = serde_json::from_str(&d).unwrap();
        assert_eq!(v["F1"].as_array().unwrap().len(), 4, "four corner forces");
        assert_eq!(
            v["F1"][0].as_array().unwrap().len(),
            v["states"].as_array().unwrap().len()
        );
        assert!(v["riccati"]["relative_residual"].as_f64().unwrap() < 1e-12);
        let csv = ok(
            &dir,
            &[
                "simulate",
                "--car",
                car,
                "--scenario",
                "road-bump",
                "--side",
                "left",
                "--duration",
                "1 s",
            ],
        );
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        for col in [
            "t_s",
            "roll_rad",
            "warp_m",
            "ride_height_fl_m",
            "F_fl_cmd_N",
            "w_fl_m",
            "w_rr_m",
        ] {
            assert!(header.contains(&col), "{col} in {header:?}");
        }
        assert_eq!(csv.lines().count(), 1002);
        let mut unique = header.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), header.len(), "no column twice: {header:?}");
        // A bump under the left wheels only rolls the car.
        let roll = header.iter().position(|h| *h == "roll_rad").unwrap();
        let peak = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(roll).unwrap().parse::<f64>().unwrap().abs())
            .fold(0.0, f64::max);
        assert!(peak > 1e-5, "a one-sided bump rolls the car: {peak}");
        let an = ok(&dir, &["analyze", "--car", car, "--road", "iso:C", "--json"]);
        let v: serde_json::Value = serde_json::from_str(&an).unwrap();
        assert!(
            v["analysis"]["quantities"]
                .as_array()
                .unwrap()
                .iter()
                .any(|q| q["name"] == "rms_roll")
        );
        let tag = if car.ends_with(".toml") { "file" } else { "builtin" };
        ok(
            &dir,
            &["tradeoff", "--car", car, "--points", "5", "--out", &format!("to-{tag}")],
        );
        assert!(dir.join(format!("to-{tag}/tradeoff.html")).is_file());
        for stem in ["pareto-cpdp-force", "pareto-pitch-force", "pareto-roll-force"] {
            assert!(dir.join(format!("to-{tag}/{stem}.svg")).is_file(), "{stem} drawn");
        }
        assert_eq!(
            std::fs::read_to_string(dir.join(format!("to-{tag}/tradeoff.csv")))
                .unwrap()
                .lines()
                .count(),
            7,
            "header, passive, 5 designs"
        );
        ok(
            &dir,
            &[
                "digital",
                "--car",
                car,
                "--points",
                "4",
                "--h-max",
                "8 ms",
                "--sample-period",
                "1 ms",
                "--delay",
                "0.5 ms",
                "--out",
                &format!("dg-{tag}"),
            ],
        );
        assert!(dir.join(format!("dg-{tag}/digital.html")).is_file());
        let l = ok(&dir, &["lqg", "--car", car, "--out", &format!("lqg-{tag}")]);
        assert!(l.contains("asymptotically stable"), "{l}");
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(format!("lqg-{tag}/lqg.json"))).unwrap()).unwrap();
        assert!(j["regulator_spectral_radius"].as_f64().unwrap() < 1.0);
        assert_eq!(j["sensors"].as_array().unwrap().len(), 10);
        ok(&dir, &["export", "--car", car, "--out", &format!("ex-{tag}")]);
        let g: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(format!("ex-{tag}/gains.json"))).unwrap()).unwrap();
        let text = g.to_string();
        assert!(
            text.contains("u_prev_fl") && text.contains("laser_rr") && text.contains("F_rr_cmd"),
            "named columns"
        );
        let sw = ok(&dir, &["sweep", "--car", car, "--points", "3"]);
        assert_eq!(sw.lines().count(), 4);
    }
}

/// The paper's car on four corners is the half-car's problem for the symmetric studies: its
/// delay study's naive limits and costs and its sweep's initial-pitch metrics are the
/// half-car's (the per-corner weight 2 is the per-axle weight 1).
#[test]
fn the_paper_car_on_four_corners_gives_the_half_cars_numbers() {
    let dir = tempfile_dir("paper4");
    ok(
        &dir,
        &[
            "digital",
            "--car",
            "builtin:march-83c",
            "--points",
            "6",
            "--out",
            "half",
        ],
    );
    ok(
        &dir,
        &[
            "digital",
            "--car",
            "builtin:march-83c-full",
            "--points",
            "6",
            "--out",
            "full",
        ],
    );
    let read = |p: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join(p).join("digital.json")).unwrap()).unwrap()
    };
    let (h, f) = (read("half"), read("full"));
    let close_to = |a: &serde_json::Value, b: &serde_json::Value, what: &str, tol: f64| {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        assert!(
            (a - b).abs() <= tol * a.abs().max(1e-300),
            "{what}: half {a} vs full {b}"
        );
    };
    let close = |a: &serde_json::Value, b: &serde_json::Value, what: &str| close_to(a, b, what, 1e-8);
    for (lh, lf) in h["study"]["naive_limits"]
        .as_array()
        .unwrap()
        .iter()
        .zip(f["study"]["naive_limits"].as_array().unwrap())
    {
        if lh["h_max"].is_null() {
            assert!(lf["h_max"].is_null());
        } else {
            // The limit is where a spectral radius crosses 1 by bisection: rounding moves it
            // (measured: 1.1e-8 relative).
            close_to(&lh["h_max"], &lf["h_max"], "naive limit", 1e-7);
        }
    }
    for (ph, pf) in h["study"]["points"]
        .as_array()
        .unwrap()
        .iter()
        .zip(f["study"]["points"].as_array().unwrap())
    {
        close(&ph["aware_radius"], &pf["aware_radius"], "aware radius");
        if !ph["aware_cost_ratio"].is_null() {
            close(&ph["aware_cost_ratio"], &pf["aware_cost_ratio"], "aware cost");
        }
    }
    let tail = |csv: &str| -> Vec<Vec<f64>> {
        csv.lines()
            .skip(1)
            .map(|l| {
                let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
                v[v.len() - 7..].to_vec()
            })
            .collect()
    };
    let sh = tail(&ok(&dir, &["sweep", "--car", "builtin:march-83c", "--points", "4"]));
    let sf = tail(&ok(
        &dir,
        &["sweep", "--car", "builtin:march-83c-full", "--points", "4"],
    ));
    for (a, b) in sh.iter().zip(&sf) {
        // Peak forces per axle, settling times (s), ISEs: the same to rounding (a settling
        // time may land one 1 ms sample apart when the band is crossed at rounding level).
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            let tol = if (2..5).contains(&i) { 1.001e-3 } else { 1e-8 * x.abs() };
            assert!(x == y || (x - y).abs() <= tol, "sweep column {i}: half {x} vs full {y}");
        }
    }
}

/// The sweep's slowest chassis pole is found by participation, whatever the states' units: on
/// the active car (forces in newtons behind the actuators' lag) the half-car's and its full
/// car's agree (it was −inf on the half-car: every mode's largest eigenvector entry was a
/// force).
#[test]
fn the_slowest_chassis_pole_is_the_same_on_both_active_cars() {
    let dir = tempfile_dir("chassis");
    let col = |csv: &str| -> Vec<f64> {
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let c = header.iter().position(|h| *h == "max_re_chassis_pole").unwrap();
        lines.map(|l| l.split(',').nth(c).unwrap().parse().unwrap()).collect()
    };
    let h = col(&ok(
        &dir,
        &["sweep", "--car", "builtin:march-83c-active", "--points", "3"],
    ));
    let f = col(&ok(
        &dir,
        &["sweep", "--car", "builtin:march-83c-active-full", "--points", "3"],
    ));
    for (a, b) in h.iter().zip(&f) {
        assert!(a.is_finite() && *a < 0.0, "a stable chassis pole: {a}");
        assert!((a - b).abs() <= 1e-8 * a.abs(), "half {a} vs full {b}");
    }
}

#[test]
fn flags_one_car_has_no_use_for_are_refused_by_name() {
    let dir = tempfile_dir("flags");
    let f = "builtin:march-83c-active-full";
    refused(&dir, &["design", "--car", f, "--matrices", "printed"], &["--matrices"]);
    refused(&dir, &["design", "--car", f, "--q", "1e6,1e6"], &["--q", "by name"]);
    refused(&dir, &["design", "--car", f, "--q", "yaw=1"], &["yaw", "roll"]);
    refused(&dir, &["design", "--car", f, "--r", "1,2"], &["--r", "corner"]);
    refused(&dir, &["analyze", "--car", f, "--monte-carlo", "4"], &["--monte-carlo"]);
    refused(&dir, &["simulate", "--car", f, "--nonlinear"], &["--nonlinear"]);
    refused(
        &dir,
        &["lqg", "--car", f, "--sensors", "lasers", "--out", "x"],
        &["--sensors"],
    );
    refused(
        &dir,
        &["analyze", "--car", f, "--road", "iso:C+independent"],
        &["--road", "rear"],
    );
    refused(&dir, &["paper", "--car", f], &["--car", "half-car"]);
    refused(&dir, &["simulate", "--side", "left"], &["--side", "full car"]);
    refused(
        &dir,
        &["simulate", "--car", f, "--side", "left"],
        &["--side", "no side"],
    );
    refused(
        &dir,
        &["simulate", "--car", f, "--scenario", "road-bump", "--road", "garbage"],
        &["--road", "garbage"],
    );
    refused(
        &dir,
        &["lqg", "--car", f, "--duration", "NaN", "--out", "x"],
        &["--duration"],
    );
    refused(&dir, &["simulate", "--scenario", "initial-roll"], &["initial-roll"]);
    refused(
        &dir,
        &["design", "--car", "builtin:march-84"],
        &["builtin:march-84", "builtin:march-83c-active-full"],
    );
    assert!(!dir.join("x").exists(), "nothing written for a refused run");
}

#[test]
fn a_measured_profile_per_track_drives_each_side() {
    let dir = tempfile_dir("tracks");
    // A bump under the left track only, 60 m of road at 89.4 m/s is 0.67 s.
    let mut text = String::from("distance (m), left (m), right (m)\n");
    for k in 0..=600 {
        let x = k as f64 * 0.1;
        let left = if (10.0..=12.0).contains(&x) {
            0.01 * (1.0 - (std::f64::consts::PI * (x - 10.0)).cos())
        } else {
            0.0
        };
        text.push_str(&format!("{x},{left},0\n"));
    }
    std::fs::write(dir.join("road.csv"), text).unwrap();
    let csv = ok(
        &dir,
        &[
            "simulate",
            "--car",
            "builtin:march-83c-active-full",
            "--scenario",
            "profile",
            "--profile",
            "road.csv",
            "--duration",
            "0.6 s",
        ],
    );
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (wl, wr, wrl) = (col("w_fl_m"), col("w_fr_m"), col("w_rl_m"));
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let max = |c: usize| rows.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
    assert!((max(wl) - 0.02).abs() < 1e-3, "the left bump is 2 cm high: {}", max(wl));
    assert_eq!(max(wr), 0.0, "the right track is level");
    assert!((max(wrl) - 0.02).abs() < 1e-3, "the rear left wheel follows");
    // A file with one track too many is refused, naming the line.
    std::fs::write(dir.join("bad.csv"), "0,0,0,0\n100,0,0,0\n").unwrap();
    refused(
        &dir,
        &[
            "simulate",
            "--car",
            "builtin:march-83c-active-full",
            "--scenario",
            "profile",
            "--profile",
            "bad.csv",
            "--duration",
            "0.5 s",
        ],
        &["bad.csv line 1", "per track"],
    );
}

fn tempfile_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("rideheight-both-cars-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
