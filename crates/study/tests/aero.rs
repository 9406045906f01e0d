//! The aero studies against independent references: the paper's gains through the linear
//! map, closed-form divergence and bottoming speeds, the Hopf crossing checked on the
//! eigenvalues either side, limit cycles above and not below it, hysteresis of the sweep.

use rideheight_control::{Weights, design_lqr_feedforward};
use rideheight_study::aero::porpoise::{Outcome, RunOptions, bifurcation, porpoising_map, run};
use rideheight_study::aero::stability::{DEFAULT_BRYSON, design_fixed, stability_curve, system_matrix};
use rideheight_study::aero::trim::{continue_to, trim_sweep};
use rideheight_study::aero::{AeroStudyError, speed_grid};
use rideheight_vehicle::aero::linearise::linearise;
use rideheight_vehicle::aero::trim::trim;
use rideheight_vehicle::aero::{AeroMap, GroundEffectCar};
use rideheight_vehicle::{HalfCarParams, halfcar};

/// The paper's regulator at ρ = 1e6 designed on the linear map's model: the 60-digit
/// reference gains of ../shared/paper/NOTES.md to 1e-9, as on today's model.
#[test]
fn the_papers_gains_through_the_linear_map() {
    let p = HalfCarParams::march_83c();
    let car = GroundEffectCar::paper_linear(&p);
    let t = trim(&car, p.speed, [0.0; 2], [0.0; 4]).unwrap();
    let lin = linearise(&car, &t, true);
    let w = Weights::rho(1e6, 2, 2);
    let reg = design_lqr_feedforward(&lin.sys, &halfcar::road_filter(&p), &w).unwrap();
    let today = design_lqr_feedforward(&halfcar::model(&p), &halfcar::road_filter(&p), &w).unwrap();
    let reference = [
        [-42541.7793206474, -4706.2049475787, 6802.9302656352, 134.0791959156],
        [-65574.0926477656, -7042.1132599004, 12307.8277829607, 1884.0335045495],
    ];
    for (i, row) in reference.iter().enumerate() {
        for (k, &j) in [2usize, 3, 6, 7].iter().enumerate() {
            let (g, r) = (reg.f1[(i, j)], row[k]);
            assert!((g - r).abs() < 1e-9 * r.abs(), "F1[{i},{j}] = {g}, reference {r}");
            assert!((g - today.f1[(i, j)]).abs() < 1e-10 * r.abs());
        }
        for j in [0usize, 1, 4, 5] {
            assert_eq!(reg.f1[(i, j)], 0.0, "the tyre states get no gain");
        }
    }
}

/// Divergence where det K_s = 0, closed form σ = 1/(k_a·cᵀK_0⁻¹c) (as in the vehicle test,
/// written again here): the real eigenvalue's crossing found by the stability sweep.
#[test]
fn the_divergence_speed_is_the_closed_form() {
    let mut p = HalfCarParams::march_83c_active();
    p.k_sf = 2.0e5;
    p.k_sr = 2.0e5;
    let car = GroundEffectCar::paper_linear(&p);
    let s = |k_s: f64, k_t: f64| k_s * k_t / (k_s + k_t);
    let (kf, kr) = (s(p.k_sf, p.k_f), s(p.k_sr, p.k_r));
    let d = p.p_f - p.l_f;
    let (a, b, c) = (
        kf + kr,
        kf * p.l_f - kr * p.l_r,
        kf * p.l_f * p.l_f + kr * p.l_r * p.l_r,
    );
    // cᵀK_0⁻¹c with c = (1, −d), K_0 = [[a, b], [b, c]].
    let q = (c + 2.0 * b * d + a * d * d) / (a * c - b * b);
    let v_div = p.speed / (p.k_a * q).sqrt();
    let speeds = speed_grid(0.5 * v_div, 1.5 * v_div, 11).unwrap();
    let sw = trim_sweep(&car, &speeds).unwrap();
    assert!(
        (sw.divergence_speed.unwrap() - v_div).abs() < 1e-8 * v_div,
        "{:?} vs {v_div}",
        sw.divergence_speed
    );
    let st = stability_curve(&car, &sw, None, "passive").unwrap();
    let dv = st.divergence.as_ref().expect("a divergence in range");
    assert!((dv.speed - v_div).abs() < 1e-8 * v_div, "{} vs {v_div}", dv.speed);
    assert_eq!(dv.frequency, 0.0);
}

/// Bottoming of a map without stiffness (k_a = 0: the trim is linear in σ = (V/V_ref)²):
/// the lowest ride height reaches zero at σ* = −h_0/(∂h/∂σ), from the trim at σ = 1.
#[test]
fn the_bottoming_speed_is_the_closed_form() {
    let mut p = HalfCarParams::march_83c_active();
    p.k_sf = 1.5e5;
    p.k_sr = 1.5e5;
    p.stroke_limit = [None; 2];
    let mut car = GroundEffectCar::paper_linear(&p);
    if let AeroMap::Linear(m) = &mut car.map {
        m.k_a = 0.0;
        m.d_0 = 9000.0;
    }
    // At σ = 1/4, clear of the track.
    let t1 = trim(&car, 0.5 * p.speed, [0.0; 2], [0.0; 4]).unwrap();
    assert!(!t1.floor_contact);
    let h0 = car.static_ride_height;
    let slope = [(t1.ride_height[0] - h0[0]) / 0.25, (t1.ride_height[1] - h0[1]) / 0.25];
    let sigma = (0..2)
        .map(|i| -h0[i] / slope[i])
        .filter(|s| *s > 0.0)
        .fold(f64::INFINITY, f64::min);
    let v_b = p.speed * sigma.sqrt();
    let sw = trim_sweep(&car, &speed_grid(0.3 * v_b, 1.3 * v_b, 9).unwrap()).unwrap();
    let b = sw.bottoming_speed.expect("bottoming in range");
    assert!((b - v_b).abs() < 1e-8 * v_b, "{b} vs {v_b}");
}

/// At the Hopf speed the crossing pair sits on the axis; either side of it, the eigenvalues
/// computed afresh from the linearisation say stable below, unstable above.
#[test]
fn the_hopf_crossing_is_where_the_eigenvalues_say() {
    let car = GroundEffectCar::ground_effect();
    let sw = trim_sweep(&car, &speed_grid(40.0, 100.0, 13).unwrap()).unwrap();
    let st = stability_curve(&car, &sw, None, "passive").unwrap();
    let h = st.hopf.as_ref().expect("the built-in car has a Hopf speed in range");
    assert!(h.eigenvalue[0].abs() < 1e-6 * h.eigenvalue[1], "{:?}", h.eigenvalue);
    assert!((h.frequency - h.eigenvalue[1] / (2.0 * std::f64::consts::PI)).abs() < 1e-12);
    let rest = trim(&car, 0.0, [0.0; 2], [0.0; 4]).unwrap();
    let abscissa = |v: f64| {
        let t = continue_to(&car, &rest, v, [0.0; 2]).unwrap();
        let (a, _) = system_matrix(&car, &t, None);
        rideheight_equations::spectral_abscissa(&a).unwrap()
    };
    assert!(abscissa(h.speed * (1.0 - 1e-4)) < 0.0);
    assert!(abscissa(h.speed * (1.0 + 1e-4)) > 0.0);
    assert!((h.mode.heave + h.mode.pitch - 1.0).abs() < 1e-12);
    assert!(h.mode.heave > 0.25, "{:?}", h.mode);
}

/// Below the Hopf speed a small perturbation decays; above it the car porpoises; the
/// up-sweep and the down-sweep differ (the built-in floor's Hopf is subcritical, with stall
/// hysteresis): a speed where the rising car is still and the falling car porpoises.
#[test]
fn porpoising_above_the_hopf_speed_and_hysteresis_of_the_sweep() {
    let car = GroundEffectCar::ground_effect();
    let sw = trim_sweep(&car, &speed_grid(56.0, 92.0, 10).unwrap()).unwrap();
    let st = stability_curve(&car, &sw, None, "passive").unwrap();
    let vh = st.hopf_speed().unwrap();
    let rest = trim(&car, 0.0, [0.0; 2], [0.0; 4]).unwrap();
    let o = RunOptions {
        duration: 20.0,
        kick: 1e-4,
        ..RunOptions::default()
    };
    let below = continue_to(&car, &rest, 0.95 * vh, [0.0; 2]).unwrap();
    let (r, _) = run(&car, &below, None, &o).unwrap();
    assert_eq!(r.outcome, Outcome::Decays, "{r:?}");
    let above = continue_to(&car, &rest, 1.05 * vh, [0.0; 2]).unwrap();
    let (r, _) = run(&car, &above, None, &o).unwrap();
    assert_eq!(r.outcome, Outcome::LimitCycle, "{r:?}");
    assert!(r.amplitude > 1e-3 && r.frequency > 1.0, "{r:?}");
    // The active car with its limits holds the same speed.
    let g = design_fixed(&car, &sw.points[0].trim, DEFAULT_BRYSON).unwrap();
    let (ra, _) = run(&car, &above, Some(&g), &o).unwrap();
    assert_eq!(ra.outcome, Outcome::Decays, "{ra:?}");
    let trims: Vec<_> = sw.points.iter().map(|p| p.trim.clone()).collect();
    let steps = bifurcation(
        &car,
        &trims,
        None,
        &RunOptions {
            duration: 6.0,
            ..RunOptions::default()
        },
    )
    .unwrap();
    let n = trims.len();
    let differ = (0..n).any(|i| steps[i].result.amplitude == 0.0 && steps[2 * n - 1 - i].result.amplitude > 1e-3);
    assert!(
        differ,
        "{:?}",
        steps
            .iter()
            .map(|s| (s.direction, s.result.speed, s.result.amplitude))
            .collect::<Vec<_>>()
    );
}

#[test]
fn work_beyond_the_limits_is_refused_before_it_starts() {
    let car = GroundEffectCar::ground_effect();
    let bad = RunOptions {
        step: 3e-3,
        ..RunOptions::default()
    };
    let t = trim(&car, 50.0, [0.0; 2], [0.0; 4]).unwrap();
    assert!(matches!(run(&car, &t, None, &bad), Err(AeroStudyError::Invalid { .. })));
    let long = RunOptions {
        duration: 2000.0,
        ..RunOptions::default()
    };
    assert!(matches!(
        run(&car, &t, None, &long),
        Err(AeroStudyError::Invalid { .. })
    ));
    let speeds: Vec<f64> = (0..41).map(|i| 10.0 + i as f64).collect();
    let offs: Vec<f64> = (0..40).map(|i| i as f64 * 1e-4).collect();
    let e = porpoising_map(
        &car,
        &speeds,
        rideheight_study::aero::porpoise::MapAxis::RideHeight,
        &offs,
        None,
        &RunOptions::default(),
        &|_, _| (),
    )
    .unwrap_err();
    assert!(e.to_string().contains("1640 cells"), "{e}");
    assert!(speed_grid(10.0, 100.0, 2001).is_err());
}

/// A map built for a supercritical Hopf: the c.p. downforce `D = 10 kN + K·w·tanh((h_cp −
/// h_0)/w)` (a positive aero stiffness `K` that is largest at `h_0` and weakens away from it,
/// so that a larger oscillation sees less of it on average), tabulated on a 1 mm grid, with a
/// 3 m lag length, and `h_0` moved onto the trim at the Hopf speed (a fixed point, five
/// passes).
fn supercritical_car() -> (GroundEffectCar, f64) {
    use rideheight_vehicle::aero::grid::GridMap;
    use rideheight_vehicle::aero::map::AeroReference;
    let make = |h0: f64| {
        let mut car = GroundEffectCar::ground_effect();
        let (pf, pr) = (car.car.p_f, car.car.p_r);
        let l = pf + pr;
        let (k, w) = (2.0e5, 0.004);
        let ax: Vec<f64> = (0..=80).map(|i| i as f64 * 1e-3).collect();
        let (mut f, mut r) = (Vec::new(), Vec::new());
        for &a in &ax {
            for &b in &ax {
                let d = 10e3 + k * w * (((pr * a + pf * b) / l - h0) / w).tanh();
                f.push(d * pr / l);
                r.push(d * pf / l);
            }
        }
        let reference = AeroReference {
            speed: 89.408,
            density: 1.225,
        };
        car.map = AeroMap::Grid(GridMap::new(ax.clone(), ax, f, r, reference).unwrap());
        car.lag_length = Some(3.0);
        car
    };
    let mut h0 = 0.031;
    for _ in 0..5 {
        let car = make(h0);
        let sw = trim_sweep(&car, &speed_grid(20.0, 120.0, 21).unwrap()).unwrap();
        let st = stability_curve(&car, &sw, None, "passive").unwrap();
        let vh = st.hopf_speed().expect("a Hopf speed");
        let rest = trim(&car, 0.0, [0.0; 2], [0.0; 4]).unwrap();
        h0 = continue_to(&car, &rest, vh, [0.0; 2]).unwrap().ride_height_cp;
    }
    let car = make(h0);
    let sw = trim_sweep(&car, &speed_grid(20.0, 120.0, 21).unwrap()).unwrap();
    let vh = stability_curve(&car, &sw, None, "passive")
        .unwrap()
        .hopf_speed()
        .unwrap();
    (car, vh)
}

/// Past a supercritical Hopf the limit cycle's amplitude grows like the square root of the
/// distance in speed (log-log slope 1/2, fitted over 0.5 %, 1 %, 2 % past onset) and its
/// frequency tends to the crossing eigenvalue's; below it a small perturbation decays.
#[test]
fn supercritical_hopf_amplitude_grows_like_the_square_root() {
    let (car, vh) = supercritical_car();
    let sw = trim_sweep(&car, &speed_grid(0.5 * vh, 1.5 * vh, 3).unwrap()).unwrap();
    let st = stability_curve(&car, &sw, None, "passive").unwrap();
    let f_hopf = st.hopf_frequency().unwrap();
    let rest = trim(&car, 0.0, [0.0; 2], [0.0; 4]).unwrap();
    let o = RunOptions {
        duration: 400.0,
        kick: 2e-3,
        step: 1e-3,
    };
    let mut pts = Vec::new();
    let mut freqs = Vec::new();
    for eps in [0.005, 0.01, 0.02] {
        let t = continue_to(&car, &rest, vh * (1.0 + eps), [0.0; 2]).unwrap();
        let (r, _) = run(&car, &t, None, &o).unwrap();
        assert_eq!(r.outcome, Outcome::LimitCycle, "{eps}: {r:?}");
        assert_eq!(r.contact_fraction, 0.0);
        pts.push((f64::ln(eps), r.amplitude.ln()));
        freqs.push(r.frequency);
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let slope =
        pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    assert!((slope - 0.5).abs() < 0.06, "log-log slope {slope}");
    assert!((freqs[0] - f_hopf).abs() < 1e-3 * f_hopf, "{freqs:?} vs {f_hopf}");
    assert!(
        (freqs[0] - f_hopf).abs() <= (freqs[2] - f_hopf).abs(),
        "{freqs:?} vs {f_hopf}"
    );
    let below = continue_to(&car, &rest, 0.97 * vh, [0.0; 2]).unwrap();
    let (r, _) = run(
        &car,
        &below,
        None,
        &RunOptions {
            duration: 60.0,
            kick: 1e-4,
            step: 1e-3,
        },
    )
    .unwrap();
    assert_eq!(r.outcome, Outcome::Decays, "{r:?}");
}

/// Gains scheduled on speed (three design speeds, the lagged model) keep every frozen-speed
/// closed loop stable on a fine grid of 131 speeds over 10–140 m/s; the same LQR designed at
/// 30 m/s alone and kept fixed loses stability in that range (a Hopf crossing), and its
/// crossing is where the eigenvalues either side say.
#[test]
fn scheduled_gains_hold_where_fixed_gains_fail() {
    use rideheight_study::aero::schedule::Schedule;
    use rideheight_study::aero::stability::{DesignModel, design_at};
    let car = GroundEffectCar::ground_effect();
    let fine = trim_sweep(&car, &speed_grid(10.0, 140.0, 131).unwrap()).unwrap();
    assert_eq!(fine.points.len(), 131);
    let s = Schedule::design(&car, &[10.0, 75.0, 140.0], DEFAULT_BRYSON, DesignModel::Lagged).unwrap();
    let c = s.check(&car, &fine).unwrap();
    for p in &c.speeds {
        assert!(
            p.spectral_abscissa < 0.0,
            "scheduled: unstable at {} m/s ({})",
            p.speed,
            p.spectral_abscissa
        );
    }
    assert!(c.hopf.is_none() && c.divergence.is_none());
    // Between the design points the gains are the interpolation, not a design.
    let mid = s.at(42.5);
    let (a, b) = (&s.points[0], &s.points[1]);
    assert!((mid.gains[0][2] - 0.5 * (a.gains[0][2] + b.gains[0][2])).abs() <= 1e-12 * a.gains[0][2].abs().max(1.0));
    let t30 = &fine.points[20].trim;
    assert_eq!(t30.speed, 30.0);
    let g = design_at(&car, t30, DEFAULT_BRYSON, DesignModel::Lagged).unwrap();
    let f = stability_curve(&car, &fine, Some(&g), "fixed at 30 m/s").unwrap();
    let h = f.hopf.as_ref().expect("the fixed gains lose stability in range");
    let rest = trim(&car, 0.0, [0.0; 2], [0.0; 4]).unwrap();
    for (k, sign) in [(1.0 - 1e-4, -1.0), (1.0 + 1e-4, 1.0)] {
        let t = continue_to(&car, &rest, h.speed * k, [0.0; 2]).unwrap();
        let (m, _) = system_matrix(&car, &t, Some(&g));
        let alpha = rideheight_equations::spectral_abscissa(&m).unwrap();
        assert!(alpha * sign > 0.0, "{} m/s: {alpha}", h.speed * k);
    }
}

/// The paper's mean-plane aero spring leaves the road out of the chassis (F2 = 0 exactly on the
/// paper's car, whose road reaches only the tyres); measured to the local track the aero forces
/// see the road and the optimal feedforward is not zero. On the ground-effect car (damped
/// tyres: every RMS bounded) the RMS ride height to the local track differs from the one to the
/// mean plane, and the mean-plane model's own prediction differs from what its design does on
/// the local-track car.
#[test]
fn the_local_track_gives_the_road_to_the_chassis() {
    use rideheight_study::aero::local_track::compare;
    use rideheight_vehicle::road::road_for_car;
    let p = HalfCarParams::march_83c();
    let car = GroundEffectCar::paper_linear(&p);
    let t = trim(&car, p.speed, [0.0; 2], [0.0; 4]).unwrap();
    let road = road_for_car("iso:C", &p, 0.01, None).unwrap();
    let c = compare(&car, &t, &road, DEFAULT_BRYSON).unwrap();
    let e = &c.evaluations;
    assert_eq!(e[0].f2_norm, 0.0, "{e:?}");
    assert!(e[2].f2_norm > 1e3, "{e:?}");
    // The paper's view: the mean-plane design on its own model never feels the road at the c.p.
    assert!(e[0].rms_ride_height_mean_plane.unwrap() < 1e-9, "{e:?}");
    // On the local track the road reaches the chassis, but the chassis still never sees the
    // paper's undamped wheels: bounded, and equal to the Lyapunov solution on the states
    // other than the wheels', picked by name (no staircase), after checking that the
    // chassis and the road rows do not read the wheel states at all.
    for k in [1, 2] {
        assert_eq!(e[k].status, "bounded", "{e:?}");
    }
    {
        use rideheight_study::analysis::{closed_loop_with_road, design_for_road};
        use rideheight_vehicle::aero::linearise::{RideHeightReference, linearise_with};
        let mean = linearise_with(&car, &t, true, RideHeightReference::MeanPlane).sys;
        let local = linearise_with(&car, &t, true, RideHeightReference::LocalTrack).sys;
        let w = Weights::bryson(&DEFAULT_BRYSON[..2], &[DEFAULT_BRYSON[2]; 2]).unwrap();
        let reg = design_for_road(&mean, &road, &w).unwrap();
        let (az, g, wn, _, _) = closed_loop_with_road(&local, &reg, &road).unwrap();
        let wheels: Vec<usize> = ["x1", "x2", "x5", "x6"]
            .iter()
            .map(|s| local.state_index(s).unwrap())
            .collect();
        let keep: Vec<usize> = (0..az.nrows()).filter(|i| !wheels.contains(i)).collect();
        for &i in &keep {
            for &j in &wheels {
                assert_eq!(az[(i, j)], 0.0, "row {i} reads wheel state {j}");
            }
        }
        let k = keep.len();
        let ak = rideheight_control::Mat::from_fn(k, k, |i, j| az[(keep[i], keep[j])]);
        let gk = rideheight_control::Mat::from_fn(k, g.ncols(), |i, j| g[(keep[i], j)]);
        let q = &gk * &wn * gk.transpose();
        let p = rideheight_equations::lyapunov(&ak, &q).unwrap().x;
        let (x3, x7) = (local.state_index("x3").unwrap(), local.state_index("x7").unwrap());
        let (i3, i7) = (
            keep.iter().position(|&i| i == x3).unwrap(),
            keep.iter().position(|&i| i == x7).unwrap(),
        );
        let d = HalfCarParams::march_83c().d();
        let var = p[(i3, i3)] - 2.0 * d * p[(i3, i7)] + d * d * p[(i7, i7)];
        let got = e[1].rms_ride_height_mean_plane.unwrap();
        assert!((got - var.sqrt()).abs() < 1e-9 * got, "{got:e} vs {:e}", var.sqrt());
        assert!(got > 1e-5, "the road reaches the chassis: {got:e}");
    }
    let car = GroundEffectCar::ground_effect();
    let t = trim(&car, 60.0, [0.0; 2], [0.0; 4]).unwrap();
    let mut q = car.car.clone();
    q.speed = 60.0;
    let road = road_for_car("iso:C", &q, 0.01, None).unwrap();
    let c = compare(&car, &t, &road, DEFAULT_BRYSON).unwrap();
    let e = &c.evaluations;
    for x in e {
        assert!(
            x.rms_ride_height_local_track.is_some() && x.floor_contact_probability.is_some(),
            "{x:?}"
        );
    }
    let (m, l) = (
        e[1].rms_ride_height_mean_plane.unwrap(),
        e[1].rms_ride_height_local_track.unwrap(),
    );
    assert!((m - l).abs() > 1e-3 * l, "{e:?}");
    let predicted = e[0].rms_ride_height_mean_plane.unwrap();
    assert!((predicted - m).abs() > 1e-3 * m, "{e:?}");
    assert!(e[2].f2_norm != e[1].f2_norm);
}

/// The spectrum reads a sinusoid's amplitude at its frequency (an independent signal), and a
/// speed ramp through the Hopf speed ends porpoising while one that stays below it does not.
/// (The envelope is the peak-to-peak value per half second, trim drift included.)
#[test]
fn spectrum_and_speed_ramps() {
    use rideheight_study::aero::porpoise::{amplitude_spectrum, ramp};
    let t: Vec<f64> = (0..20_000).map(|i| i as f64 * 1e-3).collect();
    let y: Vec<f64> = t
        .iter()
        .map(|&t| 0.004 * (2.0 * std::f64::consts::PI * 6.0 * t).sin() + 0.01)
        .collect();
    let s = amplitude_spectrum(&t, &y, 20.0, 200);
    let peak = s.iter().copied().fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    assert!((peak.0 - 6.0).abs() < 1e-9 && (peak.1 - 0.004).abs() < 1e-6, "{peak:?}");
    let car = GroundEffectCar::ground_effect();
    let sw = trim_sweep(&car, &speed_grid(40.0, 100.0, 13).unwrap()).unwrap();
    let trims: Vec<_> = sw.points.iter().map(|p| p.trim.clone()).collect();
    let up = ramp(&car, &trims, None, 40.0, 5e-4, 1e-3).unwrap();
    assert!(up.envelope.last().unwrap().1 > 0.02, "{:?}", up.envelope.last());
    let below: Vec<_> = trims.iter().filter(|t| t.speed <= 70.0).cloned().collect();
    let calm = ramp(&car, &below, None, 40.0, 5e-4, 1e-3).unwrap();
    // The trim itself moves by about 0.15 mm per half second on this ramp: no oscillation
    // beyond that drift, against tens of millimetres when porpoising.
    assert!(calm.envelope.last().unwrap().1 < 3e-4, "{:?}", calm.envelope.last());
}

/// The exported schedule: the `no_std` controller's interpolation equals the design side's bit
/// for bit at design points, between them and beyond the ends, and the Rust and C tables hold
/// every gain digit for digit.
#[test]
fn the_exported_schedule_is_the_designed_one() {
    use rideheight_study::aero::schedule::Schedule;
    use rideheight_study::aero::stability::DesignModel;
    let car = GroundEffectCar::ground_effect();
    let s = Schedule::design(
        &car,
        &[10.0, 40.0, 75.0, 140.0],
        DEFAULT_BRYSON,
        DesignModel::QuasiSteady,
    )
    .unwrap();
    let n = s.states().len();
    assert_eq!(n, 10, "{:?}", s.states());
    let t = s.to_controller::<4, 2, 10>().unwrap();
    for v in [0.0, 10.0, 12.5, 40.0, 41.0, 74.999, 75.0, 100.0, 140.0, 200.0] {
        let a = s.at(v);
        let b = t.gains_at(v);
        for i in 0..2 {
            for j in 0..n {
                assert_eq!(a.gains[i][j].to_bits(), b[i][j].to_bits(), "{v} m/s, K[{i}][{j}]");
            }
        }
    }
    let (rs, ch) = (s.rust(), s.c_header());
    for p in &s.points {
        for row in &p.gains {
            for g in row {
                let lit = format!("{g:e}");
                let lit = if lit.contains('.') {
                    lit
                } else {
                    lit.replacen('e', ".0e", 1)
                };
                assert!(rs.contains(&lit) && ch.contains(&lit), "{lit}");
                assert_eq!(lit.parse::<f64>().unwrap().to_bits(), g.to_bits());
            }
        }
    }
}

/// Gains designed on the quasi-steady model keep every gain when applied to the lagged model:
/// the states match by name (the actuator states are named alike in both).
#[test]
fn gains_keep_their_states_across_models() {
    use rideheight_vehicle::aero::linearise::linearise;
    let car = GroundEffectCar::ground_effect();
    let t = trim(&car, 60.0, [0.0; 2], [0.0; 4]).unwrap();
    let g = design_fixed(&car, &t, DEFAULT_BRYSON).unwrap();
    let lagged = linearise(&car, &t, true).sys;
    let f = g.over(&lagged);
    let total: f64 = g.gains.iter().flatten().map(|v| v.abs()).sum();
    assert!((f.iter().map(|v| v.abs()).sum::<f64>() - total).abs() <= 1e-12 * total);
    for nm in ["D_f", "D_r"] {
        let j = lagged.state_index(nm).unwrap();
        assert_eq!(f.column(j).amax(), 0.0);
    }
}

/// The exported `schedule.h` compiles as C99 with every warning an error and gives the design
/// side's gains bit for bit (printed with 17 significant digits, read back exactly).
#[test]
fn the_c_schedule_equals_the_design_bit_for_bit() {
    use rideheight_study::aero::schedule::Schedule;
    use rideheight_study::aero::stability::DesignModel;
    use std::process::Command;
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    if Command::new(&cc).arg("--version").output().is_err() {
        assert!(
            std::env::var_os("CI").is_none(),
            "no C compiler ({cc}) on the CI machine"
        );
        eprintln!("skipped: no C compiler ({cc}) found");
        return;
    }
    let car = GroundEffectCar::ground_effect();
    let s = Schedule::design(&car, &[10.0, 55.0, 100.0], DEFAULT_BRYSON, DesignModel::Lagged).unwrap();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("schedule.h"), s.c_header()).unwrap();
    let speeds = [0.0, 10.0, 33.3, 55.0, 77.7, 100.0, 150.0];
    let main = format!(
        "#include <stdio.h>\n#include \"schedule.h\"\nint main(void) {{\n  static const double v[] = {{{}}};\n  double k[RH_SCHED_M][RH_SCHED_N]; unsigned a; int i, j;\n  for (a = 0; a < sizeof v / sizeof v[0]; a++) {{ rh_sched_gains_at(v[a], k);\n    for (i = 0; i < RH_SCHED_M; i++) for (j = 0; j < RH_SCHED_N; j++) printf(\"%.17g\\n\", k[i][j]); }}\n  return 0;\n}}\n",
        speeds.map(|v| format!("{v:?}")).join(", ")
    );
    std::fs::write(dir.path().join("main.c"), main).unwrap();
    let exe = dir.path().join("sched");
    let out = Command::new(&cc)
        .current_dir(dir.path())
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-pedantic",
            "-Werror",
            "-O2",
            "main.c",
            "-o",
        ])
        .arg(&exe)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let run = Command::new(&exe).output().unwrap();
    let got: Vec<f64> = String::from_utf8(run.stdout)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    let mut k = 0;
    for v in speeds {
        let g = s.at(v);
        for row in &g.gains {
            for x in row {
                assert_eq!(got[k].to_bits(), x.to_bits(), "{v} m/s, entry {k}");
                k += 1;
            }
        }
    }
    assert_eq!(k, got.len());
}
