//! The aero LQG (an estimator of the lagged downforce): the separation principle at the
//! design speed, checked on eigenvalues computed separately; fixed against scheduled LQG over
//! speed.

use rideheight_study::aero::lqg::{DEFAULT_SENSORS, LqgSchedule, design, sensors, stability_curve};
use rideheight_study::aero::speed_grid;
use rideheight_study::aero::stability::{DEFAULT_BRYSON, DesignModel, design_at, system_matrix};
use rideheight_study::aero::trim::{continue_to, trim_sweep};
use rideheight_vehicle::aero::GroundEffectCar;
use rideheight_vehicle::aero::trim::trim;

/// At the design speed, in the coordinates `[x; e]` with `e = [x; 0] − ẑ` (the estimation
/// error; the loop's truth carries no road), the loop is block triangular: the car's block is
/// `A − B·F1` of the state-feedback design (built by its own path, `design_at`), the error's
/// block the filter's `A_z − L·C_z`, stable, and the block coupling the car into the error is
/// zero to rounding (the separation principle).
#[test]
fn separation_at_the_design_speed() {
    use rideheight_control::Mat;
    let car = GroundEffectCar::ground_effect();
    let rest = trim(&car, 0.0, [0.0; 2], [0.0; 4]).unwrap();
    let t = continue_to(&car, &rest, 60.0, [0.0; 2]).unwrap();
    let set = sensors(DEFAULT_SENSORS).unwrap();
    let lqg = design(&car, &t, DEFAULT_BRYSON, &set).unwrap();
    assert!(
        lqg.regulator_abscissa.unwrap() < 0.0 && lqg.filter_abscissa.unwrap() < 0.0,
        "{lqg:?}"
    );
    let (a, sys) = lqg.loop_matrix(&car, &t).unwrap();
    let (n, nt) = (sys.n(), a.nrows());
    // T = [[I, 0], [J, −I]], J = [I_n; 0]: its own inverse.
    let mut tr = Mat::zeros(nt, nt);
    for i in 0..n {
        tr[(i, i)] = 1.0;
        tr[(n + i, i)] = 1.0;
    }
    for i in n..nt {
        tr[(i, i)] = -1.0;
    }
    let m = &tr * &a * &tr;
    let scale = a.norm();
    let coupling = m.view((n, 0), (nt - n, n)).norm();
    assert!(
        coupling < 1e3 * f64::EPSILON * scale,
        "coupling {coupling:e}, ‖A‖ {scale:e}"
    );
    let g = design_at(&car, &t, DEFAULT_BRYSON, DesignModel::Lagged).unwrap();
    let (a_reg, _) = system_matrix(&car, &t, Some(&g));
    let d = (&m.view((0, 0), (n, n)).into_owned() - &a_reg).norm();
    assert!(d < 1e-9 * a_reg.norm(), "car block differs from A − B·F1 by {d:e}");
    let filter = m.view((n, n), (nt - n, nt - n)).into_owned();
    let worst = rideheight_equations::eigenvalues(&filter)
        .unwrap()
        .iter()
        .map(|e| e.0)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(worst < 0.0 && (worst - lqg.filter_abscissa.unwrap()).abs() < 1e-9 * scale.max(1.0));
}

/// Over 10–140 m/s the LQG fixed at 30 m/s is measured against the schedule of three designs;
/// the schedule's every frozen-speed loop is stable on the fine grid.
#[test]
fn scheduled_lqg_over_speed() {
    let car = GroundEffectCar::ground_effect();
    let speeds = speed_grid(10.0, 140.0, 66).unwrap();
    let sw = trim_sweep(&car, &speeds).unwrap();
    let set = sensors(DEFAULT_SENSORS).unwrap();
    let rest = trim(&car, 0.0, [0.0; 2], [0.0; 4]).unwrap();
    let td = continue_to(&car, &rest, 30.0, [0.0; 2]).unwrap();
    let fixed = design(&car, &td, DEFAULT_BRYSON, &set).unwrap();
    let cf = stability_curve(&car, &sw, &|_| fixed.clone(), "fixed").unwrap();
    let ds = speed_grid(10.0, 140.0, 3).unwrap();
    let s = LqgSchedule::design(&car, &ds, DEFAULT_BRYSON, &set).unwrap();
    let cs = stability_curve(&car, &sw, &|v| s.at(v), "scheduled").unwrap();
    let worst = |c: &rideheight_study::aero::stability::StabilityCurve| {
        c.speeds
            .iter()
            .map(|x| x.spectral_abscissa)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    eprintln!(
        "fixed: worst {:.4}, hopf {:?}, divergence {:?}; scheduled: worst {:.4}, hopf {:?}",
        worst(&cf),
        cf.hopf_speed(),
        cf.divergence_speed(),
        worst(&cs),
        cs.hopf_speed()
    );
    // Measured: fixed at 30 m/s the LQG reaches a Hopf at 132.9 m/s; the schedule stays
    // stable everywhere (largest real part −3.33 1/s).
    let h = cf.hopf_speed().expect("the fixed LQG loses stability in range");
    assert!(h > 100.0 && h < 140.0, "{h}");
    assert!(
        cf.speeds
            .iter()
            .filter(|x| x.speed <= 100.0)
            .all(|x| x.spectral_abscissa < 0.0)
    );
    assert!(worst(&cs) < 0.0 && cs.hopf.is_none() && cs.divergence.is_none());
}
