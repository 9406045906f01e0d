//! The aero studies on the full car: the symmetric full car against the half-car (trim,
//! Hopf speed and frequency), its separate roll modes, and porpoising above the Hopf speed.

use rideheight_study::aero::fullcar::{stability_curve as full_curve, trim_sweep as full_sweep};
use rideheight_study::aero::platform::{Platform, continue_on};
use rideheight_study::aero::porpoise::{Outcome, RunOptions, run_on};
use rideheight_study::aero::speed_grid;
use rideheight_study::aero::stability::{stability_curve, system_matrix_of};
use rideheight_study::aero::trim::trim_sweep;
use rideheight_vehicle::aero::{FullGroundEffectCar, GroundEffectCar};

fn eigenvalues(a: &rideheight_control::Mat) -> Vec<[f64; 2]> {
    rideheight_equations::eigenvalues(a)
        .unwrap()
        .into_iter()
        .map(|e| [e.0, e.1])
        .collect()
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The symmetric full car's trim sweep and stability curve are the half-car's: ride heights to
/// 1e-9 m at every speed, the Hopf speed and frequency to 1e-6 relative, no divergence in
/// either, and the Hopf mode has no roll in it.
#[test]
fn the_symmetric_full_car_has_the_half_cars_hopf_speed_and_frequency() {
    let half = GroundEffectCar::ground_effect();
    let full = FullGroundEffectCar::ground_effect();
    let speeds = speed_grid(10.0, 100.0, 19).unwrap();
    let (hs, fs) = (trim_sweep(&half, &speeds).unwrap(), full_sweep(&full, &speeds).unwrap());
    assert_eq!(hs.points.len(), fs.points.len());
    for (h, f) in hs.points.iter().zip(&fs.points) {
        assert!(
            (h.ride_height_front - f.ride_height_front).abs() < 1e-9,
            "{} m/s",
            h.speed
        );
        assert!(
            (h.ride_height_rear - f.ride_height_rear).abs() < 1e-9,
            "{} m/s",
            h.speed
        );
        assert!(f.roll.abs() < 1e-12);
    }
    assert_eq!(hs.divergence_speed, None);
    assert_eq!(fs.divergence_speed, None);
    let hc = stability_curve(&half, &hs, None, "passive").unwrap();
    let fc = full_curve(&full, &fs).unwrap();
    let (hh, fh) = (hc.hopf.as_ref().unwrap(), fc.hopf.as_ref().unwrap());
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(
        rel(fh.speed, hh.speed) < 1e-6,
        "Hopf {} against {} m/s",
        fh.speed,
        hh.speed
    );
    assert!(
        rel(fh.frequency, hh.frequency) < 1e-6,
        "Hopf {} against {} Hz",
        fh.frequency,
        hh.frequency
    );
    assert!((fh.mode.heave - hh.mode.heave).abs() < 1e-6);
    assert!(
        fh.mode.roll.unwrap() < 1e-12,
        "roll in the Hopf mode: {:?}",
        fh.mode.roll
    );
    assert!(hc.divergence.is_none() && fc.divergence.is_none());
}

/// The full car's eigenvalues are the half-car's and eight more, the same at every speed (the
/// aerodynamics does not reach roll), whose oscillatory modes are roll: every eigenvalue of the
/// half-car is found among the full car's to 1e-7 of its size (with multiplicity), and the
/// roll modes' chassis
/// motion is all roll.
#[test]
fn the_roll_modes_are_separate_and_do_not_change_with_speed() {
    let half = GroundEffectCar::ground_effect();
    let full = FullGroundEffectCar::ground_effect();
    let (mut th, mut tf) = (half.rest().unwrap(), full.rest().unwrap());
    let mut extra_at: Vec<Vec<[f64; 2]>> = Vec::new();
    for v in [30.0, 60.0, 80.0] {
        th = continue_on(&half, &th, v).unwrap();
        tf = continue_on(&full, &tf, v).unwrap();
        let (ah, _) = system_matrix_of(&half, &th, None).unwrap();
        let (af, sys) = system_matrix_of(&full, &tf, None).unwrap();
        let (eh, ef) = (eigenvalues(&ah), eigenvalues(&af));
        let close = |a: [f64; 2], b: [f64; 2]| dist(a, b) <= 1e-7 * a[0].hypot(a[1]).max(1.0);
        // Match each of the half-car's eigenvalues to one of the full car's (with multiplicity:
        // the actuators' −ω appears on both).
        let mut extra = ef.clone();
        for &e in &eh {
            let k = extra.iter().position(|&f| close(e, f));
            assert!(k.is_some(), "{v} m/s: {e:?} of the half-car not among the full car's");
            extra.swap_remove(k.unwrap_or(0));
        }
        assert_eq!(extra.len(), ef.len() - eh.len(), "{v} m/s: {extra:?}");
        assert_eq!(extra.len(), 8);
        extra.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        // None of the extra modes moves the chassis in heave or pitch (every such state's
        // eigenvector entry below 1e-9 of its largest); the one of them with the chassis in it
        // (the slowest oscillatory one) is all roll. The others are the wheels' antisymmetric
        // hop, roll and warp of the unsprung masses.
        let mut rolling = 0;
        for &e in extra.iter().filter(|e| e[1] > 1e-6) {
            let m = full.mode(&af, &sys, e).unwrap();
            for (name, mag) in &m.states {
                if ["heave", "heave_rate", "pitch", "pitch_rate", "D_f", "D_r"].contains(&name.as_str()) {
                    assert!(*mag < 1e-9, "{v} m/s: {e:?} moves {name}: {mag:e}");
                }
            }
            let roll = m.states.iter().find(|s| s.0 == "roll_rate").map_or(0.0, |s| s.1);
            if roll > 1e-3 {
                assert!(m.roll.unwrap() > 1.0 - 1e-9, "{v} m/s: {e:?}: {m:?}");
                assert_eq!(m.name, "roll");
                rolling += 1;
            }
        }
        assert!(rolling >= 1, "{v} m/s: no roll mode among {extra:?}");
        extra_at.push(extra);
    }
    for e in &extra_at[1..] {
        for (a, b) in e.iter().zip(&extra_at[0]) {
            assert!(
                dist(*a, *b) <= 1e-7 * b[0].hypot(b[1]),
                "roll modes move with speed: {a:?} {b:?}"
            );
        }
    }
}

/// Porpoising on the full car: from the trim with 1 mm of heave, 8 s at 0.5 ms, no limit
/// cycle at 80 % of the Hopf speed (the kick decays), a limit cycle of more than a millimetre
/// at 15 % above it; the symmetric car porpoises as the half-car does (amplitude and
/// frequency to 1e-3 relative: the two runs differ by round-off only).
#[test]
fn the_full_car_porpoises_above_its_hopf_speed_and_not_below() {
    let half = GroundEffectCar::ground_effect();
    let full = FullGroundEffectCar::ground_effect();
    let speeds = speed_grid(10.0, 100.0, 10).unwrap();
    let fs = full_sweep(&full, &speeds).unwrap();
    let hopf = full_curve(&full, &fs).unwrap().hopf.unwrap();
    let o = RunOptions::default();
    let rest = full.rest().unwrap();
    let below = continue_on(&full, &rest, 0.8 * hopf.speed).unwrap();
    let (r, _) = run_on(&full, &below, None, &o).unwrap();
    assert_eq!(r.outcome, Outcome::Decays, "{r:?}");
    assert_eq!(r.amplitude, 0.0);
    let v = 1.15 * hopf.speed;
    let above = continue_on(&full, &rest, v).unwrap();
    let (r, _) = run_on(&full, &above, None, &o).unwrap();
    assert_eq!(r.outcome, Outcome::LimitCycle, "{r:?}");
    assert!(r.amplitude > 1e-3, "{r:?}");
    assert!(
        r.frequency > 0.5 * hopf.frequency && r.frequency < 2.0 * hopf.frequency,
        "{r:?} against {hopf:?}"
    );
    let th = continue_on(&half, &half.rest().unwrap(), v).unwrap();
    let (rh, _) = run_on(&half, &th, None, &o).unwrap();
    assert!(
        (r.amplitude - rh.amplitude).abs() < 1e-3 * rh.amplitude,
        "{r:?} against {rh:?}"
    );
    assert!(
        (r.frequency - rh.frequency).abs() < 1e-3 * rh.frequency,
        "{r:?} against {rh:?}"
    );
}

/// The active symmetric full car (LQR at 60 m/s by the half-car's Bryson rule, the force
/// weight shared by each axle's corners) has the half-car's active eigenvalues among its own at
/// every speed, to 1e-5 of their size (the two Riccati solutions, of order 10 and 18, give
/// symmetric gains that agree to 3e-6 of each row's largest: measured, 2026-12-23), is stable
/// over 10–100 m/s as the half-car is, and does not porpoise at 15 % above the passive Hopf
/// speed.
#[test]
fn the_active_symmetric_full_car_has_the_half_cars_active_eigenvalues() {
    use rideheight_study::aero::fullcar::{design_fixed as design_full, stability_curve_with};
    use rideheight_study::aero::stability::{DEFAULT_BRYSON, design_fixed};
    let half = GroundEffectCar::ground_effect();
    let full = FullGroundEffectCar::ground_effect();
    let th = continue_on(&half, &half.rest().unwrap(), 60.0).unwrap();
    let tf = continue_on(&full, &full.rest().unwrap(), 60.0).unwrap();
    let gh = design_fixed(&half, &th, DEFAULT_BRYSON).unwrap();
    let gf = design_full(&full, &tf, DEFAULT_BRYSON).unwrap();
    let (mut th, mut tf) = (half.rest().unwrap(), full.rest().unwrap());
    for v in [20.0, 60.0, 95.0] {
        th = continue_on(&half, &th, v).unwrap();
        tf = continue_on(&full, &tf, v).unwrap();
        let (ah, _) = system_matrix_of(&half, &th, Some(&gh)).unwrap();
        let (af, _) = system_matrix_of(&full, &tf, Some(&gf)).unwrap();
        let (eh, ef) = (eigenvalues(&ah), eigenvalues(&af));
        for &e in &eh {
            assert!(
                ef.iter().any(|&f| dist(e, f) <= 1e-5 * e[0].hypot(e[1]).max(1.0)),
                "{v} m/s: the half-car's active {e:?} is not the full car's"
            );
        }
        assert!(ef.iter().all(|e| e[0] < 0.0), "{v} m/s: {ef:?}");
    }
    let speeds = speed_grid(10.0, 100.0, 10).unwrap();
    let fs = full_sweep(&full, &speeds).unwrap();
    let c = stability_curve_with(&full, &fs, Some(&gf), "active").unwrap();
    assert!(c.hopf.is_none() && c.divergence.is_none() && !c.unstable_at_lowest_speed);
    let hopf = full_curve(&full, &fs).unwrap().hopf.unwrap();
    let above = continue_on(&full, &full.rest().unwrap(), 1.15 * hopf.speed).unwrap();
    let (r, _) = run_on(&full, &above, Some(&gf), &RunOptions::default()).unwrap();
    assert_eq!(r.outcome, Outcome::Decays, "{r:?}");
}

/// The porpoising map of the symmetric full car is the half-car's: over 2 speeds × 2 spring
/// factors (0.5 and 1), passive, every cell's outcome the same and its amplitude to 1e-3.
#[test]
fn the_symmetric_full_cars_porpoising_map_is_the_half_cars() {
    use rideheight_study::aero::porpoise::{MapAxis, porpoising_map_on};
    let half = GroundEffectCar::ground_effect();
    let full = FullGroundEffectCar::ground_effect();
    let o = RunOptions::default();
    let (speeds, factors) = ([70.0, 90.0], [0.5, 1.0]);
    let mh = porpoising_map_on(&half, &speeds, MapAxis::Spring, &factors, None, &o, &|_, _| {}).unwrap();
    let mf = porpoising_map_on(&full, &speeds, MapAxis::Spring, &factors, None, &o, &|_, _| {}).unwrap();
    assert_eq!(mh.len(), 4);
    let mut porpoising = 0;
    for (h, f) in mh.iter().zip(&mf) {
        let (h, f) = (h.passive.as_ref().unwrap(), f.passive.as_ref().unwrap());
        assert_eq!(h.outcome, f.outcome, "{h:?} against {f:?}");
        assert!(
            (h.amplitude - f.amplitude).abs() <= 1e-3 * h.amplitude,
            "{h:?} against {f:?}"
        );
        porpoising += usize::from(h.amplitude > 0.0);
    }
    assert!(porpoising >= 1, "{mh:?}");
}

/// Gains scheduled on speed on the full car: three lagged designs keep every frozen-speed loop
/// of the symmetric full car stable over 10–140 m/s where the design fixed at 30 m/s reaches
/// the half-car's Hopf speed; the schedule's worst loop is the half-car schedule's (its modes
/// are the half-car's and the roll modes, which the schedule holds too), and the exported
/// table holds four inputs.
#[test]
fn scheduled_gains_on_the_full_car() {
    use rideheight_study::aero::fullcar::{design_at, stability_curve_with};
    use rideheight_study::aero::schedule::Schedule;
    use rideheight_study::aero::stability::{DEFAULT_BRYSON, DesignModel};
    let half = GroundEffectCar::ground_effect();
    let full = FullGroundEffectCar::ground_effect();
    let speeds = speed_grid(10.0, 140.0, 27).unwrap();
    let fs = full_sweep(&full, &speeds).unwrap();
    let ds = [10.0, 75.0, 140.0];
    let s = Schedule::design_full(&full, &ds, DEFAULT_BRYSON, DesignModel::Lagged).unwrap();
    let c = s.check_full(&full, &fs).unwrap();
    let worst = |c: &rideheight_study::aero::stability::StabilityCurve| {
        c.speeds
            .iter()
            .map(|x| x.spectral_abscissa)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    assert!(worst(&c) < 0.0 && c.hopf.is_none() && c.divergence.is_none());
    let sh = Schedule::design(&half, &ds, DEFAULT_BRYSON, DesignModel::Lagged).unwrap();
    let ch = sh.check(&half, &trim_sweep(&half, &speeds).unwrap()).unwrap();
    assert!(
        (worst(&c) - worst(&ch)).abs() <= 1e-5 * worst(&ch).abs(),
        "{} vs {}",
        worst(&c),
        worst(&ch)
    );
    let t30 = continue_on(&full, &full.rest().unwrap(), 30.0).unwrap();
    let g30 = design_at(&full, &t30, DEFAULT_BRYSON, DesignModel::Lagged).unwrap();
    let fixed = stability_curve_with(&full, &fs, Some(&g30), "fixed").unwrap();
    let h = fixed.hopf_speed().expect("the fixed design loses stability in range");
    assert!((125.0..140.0).contains(&h), "{h}");
    assert_eq!(s.inputs().len(), 4);
    assert!(s.json().contains("front-left actuator force command (N)"));
}
