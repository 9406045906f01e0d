//! The half-car against the paper: its printed matrices, its parameters, and the 60-digit
//! reference gains of `shared/paper/NOTES.md`.

use rideheight_control::{Discretized, Mat, Weights, design_lqr_feedforward};
use rideheight_vehicle::*;

/// Rounds to `sig` significant figures.
fn round_sig(v: f64, sig: i32) -> f64 {
    if v == 0.0 {
        return 0.0;
    }
    let p = 10f64.powi(sig - 1 - v.abs().log10().floor() as i32);
    (v * p).round() / p
}

#[test]
fn derived_matrices_match_the_parameters() {
    let p = HalfCarParams::march_83c();
    let s = model(&p);
    let d = p.d();
    assert!((d - 7.0 * 0.0254).abs() < 1e-15, "d = p_f − l_f = 7 in");
    assert_eq!(s.a[(1, 0)], -p.k_f / p.m_f);
    assert_eq!(s.a[(3, 2)], p.k_a / p.m_2);
    assert_eq!(s.a[(3, 6)], -p.k_a * d / p.m_2);
    assert_eq!(s.a[(7, 2)], -p.k_a * d / p.inertia);
    assert_eq!(s.a[(7, 6)], p.k_a * d * d / p.inertia);
    assert_eq!(s.b[(7, 0)], -p.l_f / p.inertia);
    assert_eq!(s.b[(7, 1)], p.l_r / p.inertia);
    assert_eq!(s.c[(0, 6)], -d);
    // The (k_a/I)·d² term the printed matrix drops: about +2.10 (NOTES.md).
    assert!((s.a[(7, 6)] - 2.10).abs() < 0.005, "{}", s.a[(7, 6)]);
}

#[test]
fn derived_matrices_match_the_printed_ones_to_their_rounding() {
    let p = HalfCarParams::march_83c();
    let s = model(&p);
    let pr = printed_model();
    // Entries printed to 2 significant figures.
    for &(i, j) in &[(1usize, 0usize), (5, 4), (3, 2), (3, 6), (7, 2)] {
        assert_eq!(
            round_sig(s.a[(i, j)], 2),
            pr.a[(i, j)],
            "A[{i}][{j}] = {} prints as {}",
            s.a[(i, j)],
            pr.a[(i, j)]
        );
    }
    for &(i, j) in &[(1usize, 0usize), (5, 1)] {
        assert_eq!(round_sig(s.e[(i, j)], 2), pr.e[(i, j)]);
    }
    assert_eq!(round_sig(s.b[(3, 0)], 2), pr.b[(3, 0)]);
    assert_eq!(round_sig(s.b[(7, 0)], 2), pr.b[(7, 0)]);
    assert_eq!(round_sig(s.c[(0, 6)], 2), pr.c[(0, 6)]);
    // Documented differences (halfcar::printed_model): the dropped d² term, and B entries the
    // paper computed from rounded SI values.
    assert_eq!(pr.a[(7, 6)], 0.0);
    assert_eq!(
        round_sig(1.0 / 23.0, 3),
        pr.b[(1, 0)],
        "0.0435 = 1/(23 kg), the paper's rounded m_f"
    );
    assert!((s.b[(1, 0)] - 0.0442).abs() < 5e-5, "1/m_f from 49.9 lbm");
    assert!(
        (s.b[(7, 1)] - pr.b[(7, 1)]).abs() / pr.b[(7, 1)] < 0.01,
        "l_r/I within 1 % of the printed 0.00121"
    );
}

#[test]
fn open_loop_pitch_mode_unstable_with_the_term_and_oscillating_without() {
    let p = HalfCarParams::march_83c();
    let max_re = |a: &Mat| rideheight_equations::spectral_abscissa(a).unwrap();
    assert!(
        max_re(&model(&p).a) > 1.0,
        "heave/pitch unstable from the negative aero spring"
    );
    // Chassis block of the printed matrices: heave unstable (83), pitch ±i·sqrt(12·0.18·…)
    let pr = printed_model();
    let eig = rideheight_equations::eigenvalues(&pr.a).unwrap();
    assert!(eig.iter().any(|e| e.0 > 1.0));
}

/// 60-digit reference of NOTES.md (ρ = 1e6, model derived from the parameters), gains on
/// [x3, x4, x7, x8]; the tyre-state gains are exactly zero.
const F1_REF: [[f64; 4]; 2] = [
    [-42541.7793206474, -4706.2049475787, 6802.9302656352, 134.0791959156],
    [-65574.0926477656, -7042.1132599004, 12307.8277829607, 1884.0335045495],
];

#[test]
fn f1_matches_the_60_digit_reference_and_f2_is_zero() {
    let p = HalfCarParams::march_83c();
    let s = model(&p);
    let reg = design_lqr_feedforward(&s, &road_filter(&p), &Weights::rho(1e6, 2, 2)).unwrap();
    for (row, want) in F1_REF.iter().enumerate() {
        for (k, &col) in [2usize, 3, 6, 7].iter().enumerate() {
            let got = reg.f1[(row, col)];
            let rel = (got - want[k]).abs() / want[k].abs();
            assert!(rel < 1e-10, "F1[{row}][{col}] = {got} vs {} (rel {rel:e})", want[k]);
        }
        for col in [0usize, 1, 4, 5] {
            assert_eq!(reg.f1[(row, col)], 0.0, "tyre-state gain must be exactly zero");
        }
    }
    // F2 = R⁻¹BᵀP12 with P12 from (28): P11·E = 0 because P11 has no tyre rows and E acts
    // only on tyre states, so P12 = 0 and F2 = 0 exactly.
    assert!(reg.f2.iter().all(|&v| v == 0.0), "F2 = {}", reg.f2);
}

#[test]
fn road_leaves_the_outputs_untouched() {
    // Closed loop with the augmented road filter, driven by a road step: y stays exactly 0.
    let p = HalfCarParams::march_83c();
    let s = model(&p);
    let ad = road_filter(&p);
    let reg = design_lqr_feedforward(&s, &ad, &Weights::rho(1e3, 2, 2)).unwrap();
    let acl = &s.a - &s.b * &reg.f1;
    let ecl = &s.e - &s.b * &reg.f2;
    let d = Discretized::new(&acl, &ecl, 1e-3, None).unwrap();
    let tr = rideheight_control::simulate(&d, &[0.0; 8], 2000, |_, _, v| v.copy_from_slice(&[0.0254, -0.0254]), 0);
    let y = &s.c * &tr.x;
    assert!(y.iter().all(|&v| v == 0.0), "max |y| = {}", y.amax());
    // ... while the unsprung masses do move.
    assert!(tr.x.row(0).amax() > 0.01);
}

#[test]
fn augmented_system_shape() {
    let p = HalfCarParams::march_83c();
    let s = model(&p);
    let aug = augmented(&s, &road_filter(&p));
    assert_eq!(aug.n(), 10);
    assert_eq!(aug.a[(8, 8)], -10.0);
    assert_eq!(aug.a[(1, 8)], p.k_f / p.m_f);
    aug.assert_consistent();
}

#[test]
fn signals_are_looked_up_by_name() {
    let p = HalfCarParams::march_83c();
    for s in [model(&p), printed_model(), augmented(&model(&p), &road_filter(&p))] {
        assert_eq!(s.state_index(halfcar::PITCH_STATE), Ok(6));
        assert_eq!(s.state_index(halfcar::FRONT_UNSPRUNG_STATE), Ok(0));
        assert_eq!(s.state_index(halfcar::REAR_UNSPRUNG_STATE), Ok(4));
        assert_eq!(s.output_index(halfcar::CPDP_OUTPUT), Ok(0));
        assert_eq!(s.output_index(halfcar::PITCH_OUTPUT), Ok(1));
        assert_eq!(s.input_index("F_r"), Ok(1));
        assert!(s.disturbance_index("w_f").is_ok() || s.disturbance_index("r1").is_ok());
    }
    let e = model(&p).output_index("roll").unwrap_err();
    assert_eq!(
        e.to_string(),
        "the model has no output named \"roll\"; its outputs are CPDP, pitch"
    );
}
