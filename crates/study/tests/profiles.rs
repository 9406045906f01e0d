//! Road profiles: the rear axle sees exactly the front's road, `delay` later; measured CSV
//! profiles are read with clear errors.

use rideheight_study::scenario::Scenario;
use rideheight_vehicle::road::{IsoClass, RoadModel};

#[test]
fn rear_follows_the_front_track_exactly() {
    let road = RoadModel::iso(IsoClass::C, 89.4, 0.01);
    let delay = 2.4384 / 89.4;
    let sc = Scenario::random_profile(&road, 89.4, 500.0, 0.05, delay, 7).unwrap();
    for k in 0..2000 {
        let t = 0.05 + k as f64 * 1e-3;
        let now = sc.road_at(t);
        let later = sc.road_at(t + delay);
        assert!(
            (later[1] - now[0]).abs() < 1e-12,
            "at t = {t}: rear {} vs front {}",
            later[1],
            now[0]
        );
    }
    // The profile is not flat.
    let h: Vec<f64> = (0..1000).map(|k| sc.road_at(k as f64 * 1e-2)[0]).collect();
    assert!(h.iter().any(|v| v.abs() > 1e-3));
}

#[test]
fn measured_profile_from_csv() {
    let text = "distance_m,height_m\n0,0\n10,0\n10.5,0.02\n11,0\n";
    let sc = Scenario::profile_from_csv("bump.csv", text, 10.0, 0.2).unwrap();
    // At 10 m/s the front reaches 10.25 m at t = 1.025 s: halfway up the ramp.
    assert!((sc.road_at(1.025)[0] - 0.01).abs() < 1e-12);
    assert!((sc.road_at(1.225)[1] - 0.01).abs() < 1e-12);
    assert_eq!(sc.road_at(5.0)[0], 0.0, "beyond the profile the road is level");
    let e = Scenario::profile_from_csv("bad.csv", "0,0\n5,oops\n", 10.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.csv line 2") && e.contains("oops"), "{e}");
    let e = Scenario::profile_from_csv("back.csv", "0,0\n5,0\n4,0\n", 10.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("line 3") && e.contains("increasing"), "{e}");
}
