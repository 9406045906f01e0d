//! The embedded controller against the design side: bit for bit in f64, close in f32; the
//! three export formats carry identical numbers.

use rideheight_control::Mat;
use rideheight_control::digital::{SampledLqg, reference_step};
use rideheight_controller::{Controller, Gains};
use rideheight_study::digital::{ChassisLqgOptions, chassis_lqg};
use rideheight_study::export::Export;
use rideheight_vehicle::HalfCarParams;

/// The paper's chassis with lasers front and rear and a pitch-rate gyro, at 1 kHz.
fn design() -> (SampledLqg, Mat) {
    let d = chassis_lqg(&HalfCarParams::march_83c(), &ChassisLqgOptions::default()).unwrap();
    let c = d.c.clone();
    (d, c)
}

fn gains(d: &SampledLqg, lim: f64) -> Gains<4, 2, 3> {
    rideheight_study::export::to_gains(d, [-lim; 2], [lim; 2])
}

#[test]
fn embedded_step_matches_the_design_side_bit_for_bit_and_f32_closely() {
    let (d, c) = design();
    let lim = 1500.0; // saturates early in the pitch transient
    let g = gains(&d, lim);
    let mut ctl64 = Controller::<f64, 4, 2, 3>::new(&g);
    let mut ctl32 = Controller::<f32, 4, 2, 3>::new(&g);
    let mut xhat = vec![0.0; 4];
    // The true plant starts pitched by 0.1 rad; the estimator starts at zero.
    let mut x = Mat::from_column_slice(4, 1, &[0.0, 0.0, 0.1, 0.0]);
    let mut worst32 = 0.0f64;
    let mut saturated = false;
    for _ in 0..8000 {
        let y = &c * &x;
        let yv = [y[0], y[1], y[2]];
        let u_ref = reference_step(&d, &[-lim; 2], &[lim; 2], &mut xhat, &yv);
        let u64 = ctl64.step(&yv);
        assert_eq!(u64[0].to_bits(), u_ref[0].to_bits());
        assert_eq!(u64[1].to_bits(), u_ref[1].to_bits());
        for (a, b) in ctl64.estimate().iter().zip(&xhat) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        let u32v = ctl32.step(&[yv[0] as f32, yv[1] as f32, yv[2] as f32]);
        for i in 0..2 {
            worst32 = worst32.max((u32v[i] as f64 - u64[i]).abs());
        }
        saturated |= u64.iter().any(|v| v.abs() == lim);
        let u = Mat::from_column_slice(2, 1, &u64);
        x = &d.phi * &x + &d.gamma * u;
    }
    assert!(saturated, "the test should exercise the saturation");
    // f32: forces within 1 N of f64 (force scale ~1 kN, f32 has ~7 digits).
    assert!(worst32 < 1.0, "f32 differs by {worst32} N");
    // The loop brought the pitch back.
    assert!(x[2].abs() < 1e-3, "pitch {}", x[2]);
}

#[test]
fn three_export_formats_carry_identical_numbers() {
    let (d, _) = design();
    let e = Export {
        design: &d,
        u_min: vec![-800.0; 2],
        u_max: vec![800.0; 2],
        h: 1e-3,
        description: "test".into(),
    };
    let (rs, js, ch) = (e.rust(), e.json(), e.c_header());
    let v: serde_json::Value = serde_json::from_str(&js).unwrap();
    for (name, m) in [
        ("phi", &d.phi),
        ("gamma", &d.gamma),
        ("c", &d.c),
        ("l", &d.l),
        ("k", &d.k),
    ] {
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                assert_eq!(
                    v[name][i][j].as_f64().unwrap().to_bits(),
                    m[(i, j)].to_bits(),
                    "{name}[{i}][{j}]"
                );
            }
        }
    }
    // The same number text, in the same order, in all three files.
    let numbers = |t: &str| -> Vec<String> {
        let body = &t[t.find("phi").or_else(|| t.find("PHI")).unwrap()..];
        body.split(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+'))
            .filter(|w| w.parse::<f64>().is_ok() && w.contains('e'))
            .map(String::from)
            .collect()
    };
    let (a, b, c) = (numbers(&rs), numbers(&js), numbers(&ch));
    assert!(a.len() >= 16 + 8 + 12 + 12 + 8);
    assert_eq!(a, b);
    assert_eq!(b, c);
    assert!(rs.contains("rideheight_controller::Gains<4, 2, 3>"));
    assert!(ch.contains("#define RH_N 4"));
}
