//! Car files: units, the commented template, and every error path.

use rideheight_vehicle::{HalfCarParams, VehicleError};

fn base() -> String {
    HalfCarParams::march_83c().to_toml_commented()
}

fn with(key: &str, value: &str) -> String {
    base()
        .lines()
        .map(|l| {
            if l.starts_with(&format!("{key} =")) {
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn without(key: &str) -> String {
    base()
        .lines()
        .filter(|l| !l.starts_with(&format!("{key} =")))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn template_round_trips_to_the_built_in_car() {
    let p = HalfCarParams::from_toml(&base()).unwrap();
    let q = HalfCarParams::march_83c();
    for (a, b) in [
        (p.k_f, q.k_f),
        (p.k_a, q.k_a),
        (p.m_2, q.m_2),
        (p.inertia, q.inertia),
        (p.l_f, q.l_f),
        (p.speed, q.speed),
    ] {
        assert!((a - b).abs() <= 1e-9 * b, "{a} vs {b}");
    }
    assert_eq!(p.name, q.name);
}

#[test]
fn si_numbers_and_other_units_accepted() {
    let p = HalfCarParams::from_toml(&with("k_f", "612944.0")).unwrap();
    assert_eq!(p.k_f, 612944.0);
    let p = HalfCarParams::from_toml(&with("k_f", "\"612.944 N/mm\"")).unwrap();
    assert!((p.k_f - 612944.0).abs() < 1e-6);
    let p = HalfCarParams::from_toml(&with("m_2", "\"635.35 kg\"")).unwrap();
    assert_eq!(p.m_2, 635.35);
    let p = HalfCarParams::from_toml(&with("I", "\"790.13 kg*m^2\"")).unwrap();
    assert_eq!(p.inertia, 790.13);
    let p = HalfCarParams::from_toml(&with("m_f", "23")).unwrap();
    assert_eq!(p.m_f, 23.0);
}

fn err(text: &str) -> String {
    let e = HalfCarParams::from_toml(text).unwrap_err();
    e.to_string()
}

#[test]
fn unknown_key() {
    let e = err(&format!("{}\nk_x = 1\n", base()));
    assert!(e.contains("unknown key \"k_x\"") && e.contains("k_f"), "{e}");
}

#[test]
fn missing_key() {
    let e = HalfCarParams::from_toml(&without("k_a")).unwrap_err();
    assert!(
        matches!(e, VehicleError::MissingKey { ref key, .. } if key == "k_a"),
        "{e}"
    );
    assert!(e.to_string().contains("lbf/in"));
    assert!(err(&without("name")).contains("\"name\""));
}

#[test]
fn unknown_unit() {
    let e = err(&with("k_f", "\"3500 lbf/furlong\""));
    assert!(
        e.contains("k_f") && e.contains("3500 lbf/furlong") && e.contains("unknown") && e.contains("N/mm"),
        "{e}"
    );
}

#[test]
fn wrong_dimension() {
    let e = err(&with("k_f", "\"58 in\""));
    assert!(
        e.contains("k_f") && e.contains("a length") && e.contains("a stiffness"),
        "{e}"
    );
}

#[test]
fn non_positive_values() {
    for (k, v) in [
        ("m_2", "0"),
        ("k_r", "-3500.0"),
        ("I", "\"-1 kg*m^2\""),
        ("speed", "\"0 mph\""),
    ] {
        let e = err(&with(k, v));
        assert!(e.contains(k) && e.contains("greater than zero"), "{k}: {e}");
    }
}

#[test]
fn non_finite_values() {
    let e = err(&with("k_a", "nan"));
    assert!(e.contains("k_a") && e.contains("finite"), "{e}");
    let e = err(&with("k_a", "\"inf lbf/in\""));
    assert!(e.contains("k_a") && e.contains("finite"), "{e}");
}

#[test]
fn wrong_kinds() {
    let e = err(&with("k_a", "true"));
    assert!(e.contains("k_a") && e.contains("a number"), "{e}");
    let e = err(&with("name", "3"));
    assert!(e.contains("name") && e.contains("string"), "{e}");
    let e = err(&with("k_a", "\"lots\""));
    assert!(e.contains("a number followed by a unit"), "{e}");
}

#[test]
fn syntax_error() {
    let e = err("name = \"x\"\nk_f = = 3\n");
    assert!(e.contains("not valid TOML"), "{e}");
}

#[test]
fn inconsistent_geometry() {
    let e = err(&with("p_r", "\"40 in\""));
    assert!(e.contains("p_f + p_r") && e.contains("wheelbase"), "{e}");
}

#[test]
fn optional_passive_suspension_and_ride_height() {
    let text = format!(
        "{}\nk_sf = \"10000 lbf/in\"\nc_sr = \"30 lbf*s/in\"\nride_height = \"1.5 in\"\n",
        base()
    );
    let p = HalfCarParams::from_toml(&text).unwrap();
    assert!((p.k_sf - 1.751e6).abs() < 1e3);
    assert_eq!(p.k_sr, 0.0);
    assert!((p.c_sr - 30.0 * 4.4482216152605 / 0.0254).abs() < 1e-9);
    assert!((p.ride_height.unwrap() - 0.0381).abs() < 1e-12);
    assert!(p.has_passive_suspension());
    // The template of a car with them round-trips.
    let q = HalfCarParams::from_toml(&p.to_toml_commented()).unwrap();
    assert!((q.k_sf - p.k_sf).abs() < 1e-6 * p.k_sf && q.ride_height.is_some());
    // Negative damping, zero ride height, wrong dimension: errors naming the key.
    let e = err(&format!("{}\nc_sf = \"-3 N*s/m\"\n", base()));
    assert!(e.contains("c_sf") && e.contains("zero or more"), "{e}");
    let e = err(&format!("{}\nride_height = 0\n", base()));
    assert!(e.contains("ride_height") && e.contains("greater than zero"), "{e}");
    let e = err(&format!("{}\nk_sr = \"3 in\"\n", base()));
    assert!(e.contains("k_sr") && e.contains("a length"), "{e}");
}

#[test]
fn actuator_bandwidth_key() {
    let p = HalfCarParams::from_toml(&format!("{}\nactuator_bandwidth = \"10 Hz\"\n", base())).unwrap();
    assert!((p.actuator_bandwidth.unwrap() - 20.0 * std::f64::consts::PI).abs() < 1e-12);
    let s = rideheight_vehicle::model(&p);
    assert_eq!(s.n(), 10);
    assert_eq!(s.inputs[0].name, "F_f_cmd");
    let e = err(&format!("{}\nactuator_bandwidth = \"0 Hz\"\n", base()));
    assert!(
        e.contains("actuator_bandwidth") && e.contains("greater than zero"),
        "{e}"
    );
    let e = err(&format!("{}\nactuator_bandwidth = \"10 in\"\n", base()));
    assert!(e.contains("a rate"), "{e}");
}

#[test]
fn aero_stiffness_scales_with_speed_squared() {
    let p = HalfCarParams::march_83c();
    let q = p.at_speed(p.speed / 2.0).unwrap();
    assert!((q.k_a - p.k_a / 4.0).abs() < 1e-9 * p.k_a);
    assert_eq!(q.k_f, p.k_f);
    assert!(p.at_speed(0.0).is_err());
    assert!(p.at_speed(f64::NAN).is_err());
}

#[test]
fn per_axle_limits() {
    let text = format!(
        "{}\nforce_limit_front = \"500 lbf\"\nstroke_limit_rear = \"25 mm\"\nbump_stop_stiffness = \"1e7 N/m\"\n",
        base()
    );
    let p = HalfCarParams::from_toml(&text).unwrap();
    assert!((p.force_limit[0].unwrap() - 500.0 * 4.4482216152605).abs() < 1e-9);
    assert_eq!(p.force_limit[1], None);
    assert_eq!(p.stroke_limit, [None, Some(0.025)]);
    assert_eq!(p.bump_stop_stiffness, Some(1e7));
    let e = err(&format!("{}\nforce_limit_rear = \"-5 N\"\n", base()));
    assert!(e.contains("force_limit_rear") && e.contains("greater than zero"), "{e}");
    let e = err(&format!("{}\nstroke_limit_front = \"5 N\"\n", base()));
    assert!(e.contains("stroke_limit_front") && e.contains("a force"), "{e}");
}

#[test]
fn tyre_damping_keys() {
    let p = HalfCarParams::from_toml(&format!("{}\nc_tf = \"8 lbf*s/in\"\nc_tr = 1400\n", base())).unwrap();
    assert!((p.c_tf - 8.0 * 4.4482216152605 / 0.0254).abs() < 1e-9);
    assert_eq!(p.c_tr, 1400.0);
    let s = rideheight_vehicle::model(&p);
    assert!(s.a[(1, 1)] < 0.0 && s.e_rate[(1, 0)] > 0.0);
    let e = err(&format!("{}\nc_tf = \"-1 N*s/m\"\n", base()));
    assert!(e.contains("c_tf") && e.contains("zero or more"), "{e}");
}

#[test]
fn every_optional_key_refuses_bad_values() {
    use rideheight_vehicle::car::OPTIONAL_KEYS;
    for k in OPTIONAL_KEYS {
        for bad in ["-1", "\"12 furlongs\"", "true", "nan"] {
            let e = err(&format!("{}\n{} = {bad}\n", base(), k.key));
            assert!(e.contains(k.key), "{}: {e}", k.key);
        }
        // A unit of the wrong dimension (a mass where anything else belongs).
        let e = err(&format!("{}\n{} = \"3 kg\"\n", base(), k.key));
        assert!(e.contains(k.key) && e.contains("a mass"), "{}: {e}", k.key);
    }
}

#[test]
fn sensor_noise_keys_take_units() {
    let p = HalfCarParams::from_toml(&format!(
        "{}\nlaser_noise = \"0.1 mm\"\ngyro_noise = \"0.2 deg/s\"\naccel_noise = \"0.05 g\"\nstroke_noise = \"0.01 mm\"\nforce_noise = \"5 lbf\"\n",
        base()
    ))
    .unwrap();
    let n = p.sensor_noise;
    assert!((n.laser - 1e-4).abs() < 1e-18);
    assert!((n.gyro - 0.2f64.to_radians()).abs() < 1e-15);
    assert!((n.accel - 0.05 * 9.80665).abs() < 1e-12);
    assert!((n.stroke - 1e-5).abs() < 1e-18);
    assert!((n.force - 5.0 * 4.4482216152605).abs() < 1e-12);
    // Absent: the documented defaults; a frequency is not an angular velocity.
    assert_eq!(
        HalfCarParams::from_toml(&base()).unwrap().sensor_noise,
        Default::default()
    );
    let e = err(&format!("{}\ngyro_noise = \"1 Hz\"\n", base()));
    assert!(e.contains("gyro_noise") && e.contains("angular velocity"), "{e}");
    let e = err(&format!("{}\nlaser_noise = 0\n", base()));
    assert!(e.contains("laser_noise") && e.contains("greater than zero"), "{e}");
}
