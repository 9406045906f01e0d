//! The non-linear runs over a lap's speed trace (fixed against scheduled gains) and on a road
//! (the floor measured to the local track, averaged over its length).

use rideheight_study::aero::held::{FeedforwardTable, Hold, Loop, reference_trim};
use rideheight_study::aero::lap::{LapOptions, SpeedTrace, compare};
use rideheight_study::aero::stability::{DEFAULT_BRYSON, DesignModel};
use rideheight_study::aero::track::{FloorTrack, Profile, Road};
use rideheight_vehicle::aero::GroundEffectCar;
use rideheight_vehicle::road::IsoClass;

fn options(model: DesignModel, design_speed: f64, hold: Hold) -> LapOptions {
    LapOptions {
        step: 5e-4,
        design_speed,
        schedule: 3,
        bryson: DEFAULT_BRYSON,
        model,
        integral_time: None,
        hold,
    }
}

/// The built-in lap runs and its figures are finite; on the default 30…90 m/s trace neither
/// run porpoises.
#[test]
fn the_builtin_lap_runs() {
    let car = GroundEffectCar::ground_effect();
    let tr = SpeedTrace::builtin(30.0, 90.0).unwrap();
    let c = compare(
        &car,
        &tr,
        None,
        &options(DesignModel::QuasiSteady, 60.0, Hold::Trim),
        &|_, _| (),
    )
    .unwrap();
    for r in [&c.fixed, &c.scheduled] {
        let m = &r.metrics;
        println!("{}: {m:?}", r.label);
        assert!(m.rms_cp_error.is_finite() && m.peak_cp_error >= m.rms_cp_error);
        assert!(m.min_ride_height > 0.0 && m.min_ride_height < car.static_ride_height[1]);
        assert!(m.diverged_at.is_none());
        assert_eq!(r.trace.t.len(), r.trace.force.len());
        assert!(r.trace.t.last().is_some_and(|&t| (t - tr.duration()).abs() < 0.01));
    }
}

/// `aero stability --design-model lagged --design-speed 30m/s --speed-max 140m/s --schedule 3`
/// finds the fixed gains' Hopf at 138.4 m/s and the schedule stable to 140 m/s: on a trace
/// that climbs to 140 m/s and stays there, the fixed gains porpoise and the schedule does not.
#[test]
fn scheduled_gains_stay_bounded_where_fixed_gains_porpoise() {
    let car = GroundEffectCar::ground_effect();
    let tr = SpeedTrace {
        name: "30 to 140 m/s, then 20 s at 140 m/s".into(),
        t: vec![0.0, 2.0, 12.0, 32.0],
        v: vec![30.0, 30.0, 140.0, 140.0],
    };
    let c = compare(
        &car,
        &tr,
        None,
        &options(DesignModel::Lagged, 30.0, Hold::Trim),
        &|_, _| (),
    )
    .unwrap();
    for r in [&c.fixed, &c.scheduled] {
        println!("{}: {:?}", r.label, r.metrics);
    }
    assert!(c.fixed.metrics.porpoising, "fixed gains: {:?}", c.fixed.metrics);
    assert!(!c.scheduled.metrics.porpoising, "scheduled: {:?}", c.scheduled.metrics);
    assert!(c.scheduled.metrics.peak_cp_error < c.fixed.metrics.peak_cp_error);
}

fn passive_on(car: &GroundEffectCar, road: &Road, v: f64, secs: f64) -> (f64, f64) {
    let t = reference_trim(car, Hold::Trim, v).unwrap();
    let lp = Loop {
        car,
        table: None,
        gains: None,
        road: Some(road),
    };
    let h = 5e-4;
    let n = (secs / h) as usize;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut mlo, mut mhi) = (f64::INFINITY, f64::NEG_INFINITY);
    let _ = FeedforwardTable::single(&t);
    lp.simulate(&t.x, [0.0; 2], t.flow, h, n, &|_| v, &mut |s| {
        if s.i >= n / 2 {
            let hcp = car.h_cp(s.ride_height);
            lo = lo.min(hcp);
            hi = hi.max(hcp);
            let mut x = [0.0; 2];
            x[0] = car.static_ride_height[0] + s.x[2] + car.car.l_f * s.x[6];
            x[1] = car.static_ride_height[1] + s.x[2] - car.car.l_r * s.x[6];
            let m = car.h_cp(x);
            mlo = mlo.min(m);
            mhi = mhi.max(m);
        }
    });
    (hi - lo, mhi - mlo)
}

/// A 200 m undulation (74 wheelbases) at 60 m/s: the car rides over it, so the ride height to
/// the local track hardly moves while the ride height to the mean plane moves with the road;
/// the floor measured to the mean plane (the paper's model) sees the road as a ride-height
/// change and the c.p. ride height moves by about the road's peak-to-peak.
#[test]
fn a_long_undulation_leaves_the_local_track_ride_height_unchanged() {
    let car = GroundEffectCar::ground_effect();
    let a = 0.01;
    let wb = car.car.wheelbase();
    let local = Road::new("sine".into(), Profile::sine(a, 200.0), None, wb, FloorTrack::Local);
    let plane = Road::new("sine".into(), Profile::sine(a, 200.0), None, wb, FloorTrack::MeanPlane);
    let (local_p2p, local_plane_p2p) = passive_on(&car, &local, 60.0, 12.0);
    let (plane_p2p, _) = passive_on(&car, &plane, 60.0, 12.0);
    println!(
        "road peak-to-peak {:.2} mm: local-track floor, h_cp to the local track {:.4} mm (to the mean plane {:.3} mm); mean-plane floor, h_cp {:.3} mm",
        2.0 * a * 1e3,
        local_p2p * 1e3,
        local_plane_p2p * 1e3,
        plane_p2p * 1e3
    );
    assert!(local_p2p < 0.05 * 2.0 * a, "{local_p2p}");
    assert!(local_plane_p2p > 0.9 * 2.0 * a, "{local_plane_p2p}");
    assert!(plane_p2p > 0.9 * 2.0 * a, "{plane_p2p}");
}

/// The floor's moving average against a numerical average of the realisation (composite
/// Simpson, 4000 intervals over the window), and a wavelength equal to the floor's length
/// averaged to zero: `sinc(π) = 0`.
#[test]
fn the_floor_average_is_the_moving_average_and_removes_its_own_wavelength() {
    let l = 3.0;
    let p = Profile::iso(IsoClass::C, 7);
    let avg = p.averaged(l);
    let rms = p.rms();
    for x in [0.0, 13.7, 250.0, 1234.5] {
        let m = 4000;
        let hstep = l / m as f64;
        let mut s = 0.0;
        for k in 0..=m {
            let w = if k == 0 || k == m {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += w * p.at(x - l / 2.0 + k as f64 * hstep).0;
        }
        let numeric = s * hstep / 3.0 / l;
        let closed = avg.at(x).0;
        assert!(
            (numeric - closed).abs() < 1e-9 * rms,
            "x = {x}: {numeric:e} against {closed:e}"
        );
    }
    let sine = Profile::sine(0.01, l).averaged(l);
    for x in [0.0, 0.4, 1.1] {
        assert!(sine.at(x).0.abs() < 1e-15, "{:e}", sine.at(x).0);
    }
    // Half the wavelength of the floor: 2/π of the amplitude.
    let half = Profile::sine(0.01, 2.0 * l).averaged(l);
    assert!((half.waves[0].amplitude - 0.01 * 2.0 / std::f64::consts::PI).abs() < 1e-15);
    // A realisation carries the class's variance: ∫ G_d over the band.
    let var: f64 = 16e-6 * 4f64.powi(2) * 0.01 * (1.0 / 0.011 - 1.0 / 2.83);
    assert!((rms * rms / var - 1.0).abs() < 0.01, "{} against {}", rms * rms, var);
}

/// The tabulated road (cubic Hermite on 5 cm samples of the exact heights and slopes) against
/// the summed cosines, within 10⁻³ of the road's RMS height, on both tracks and the floor's.
#[test]
fn the_tabulated_road_is_the_realisation() {
    let wb = 2.7;
    let exact = Road::parse("iso:C+independent", 3, wb, FloorTrack::Averaged(3.0)).unwrap();
    let fast = exact.clone().tabulated(500.0).unwrap();
    let rms = exact.front.rms();
    let mut worst: f64 = 0.0;
    for k in 0..997 {
        let s = k as f64 * 0.4999;
        let (a, b) = (exact.tracks(s, 50.0), fast.tracks(s, 50.0));
        for (ta, tb) in a.iter().zip(&b) {
            for i in 0..2 {
                worst = worst.max((ta[0][i] - tb[0][i]).abs());
            }
        }
    }
    println!("tabulated against summed: {worst:.2e} m (RMS {rms:.2e} m)");
    assert!(worst < 1e-3 * rms, "{worst:e}");
    assert!(exact.clone().tabulated(1e6).is_err());
}
