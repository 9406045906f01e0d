//! The study's files: every figure, table and series written, the HTML self-contained, and a
//! failed run leaves nothing behind.

use rideheight_study::paper::{StudyOptions, run_study};
use rideheight_study::report::write_study;
use rideheight_vehicle::HalfCarParams;

#[test]
fn writes_every_file_and_a_self_contained_page() {
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("paper");
    let car = HalfCarParams::march_83c();
    let s = run_study(
        &car,
        &StudyOptions {
            sweep_points: 20,
            ..StudyOptions::default()
        },
        &|_, _| {},
    )
    .unwrap();
    let html = write_study(&s, &dest, 0.1).unwrap();
    for f in [
        "fig08-pitch.svg",
        "fig08-pitch.png",
        "fig09-cpdp.svg",
        "fig10-front-force.png",
        "fig11-rear-force.svg",
        "fig12-poles.svg",
        "fig12-poles.png",
        "gains.csv",
        "gains.json",
        "gains.md",
        "sweep_gains.csv",
        "sweep_poles.csv",
        "initial_pitch.csv",
        "claims.json",
        "car.toml",
        "report.html",
    ] {
        let p = dest.join(f);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{f} missing or empty"
        );
    }
    let png = std::fs::read(dest.join("fig08-pitch.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("<svg") && page.contains("claims, checked") && page.contains("26.19"));
    assert!(!page.contains("src=\"http"), "self-contained: no external resources");
    let claims: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dest.join("claims.json")).unwrap()).unwrap();
    for c in claims.as_array().unwrap() {
        for k in ["id", "statement", "evidence", "passed"] {
            assert!(c.get(k).is_some(), "claims.json entry lacks {k}");
        }
    }
    // The time series has one row per 1 ms step over 10 s, plus the header.
    let rows = std::fs::read_to_string(dest.join("initial_pitch.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 10_002);
    // No partial directory left beside it.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn a_failed_run_leaves_no_files() {
    let dir = tempfile::tempdir().unwrap();
    // The destination's parent is a file: creating the output fails.
    let blocker = dir.path().join("blocker");
    std::fs::write(&blocker, "x").unwrap();
    let car = HalfCarParams::march_83c();
    let s = run_study(
        &car,
        &StudyOptions {
            sweep_points: 5,
            ..StudyOptions::default()
        },
        &|_, _| {},
    )
    .unwrap();
    assert!(write_study(&s, &blocker.join("paper"), 0.0).is_err());
    let entries: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(entries.len(), 1, "only the blocker remains");
}
