//! Non-linear simulation: actuator force saturation and suspension stroke limits with bump
//! stops.
//!
//! The plant between samples is linear and is sampled exactly (zero-order hold, [`zoh`]);
//! the non-linear parts act through inputs held over each step, as they would in a digital
//! controller running at the step rate: the commanded force `u = −F1·x − F2·w` is clipped to
//! `±force_limit_{front,rear}`, and beyond `±stroke_limit_{front,rear}` a bump stop pushes back with
//! `−k_bs·(s ∓ stroke_limit)` between the unsprung mass and the chassis. The road enters as a
//! held input (for the random road, a seeded time history of the paper's road filter,
//! sampled exactly). With no limits set, the result differs from the exact linear closed
//! loop only by the sampling of the feedback (first order in the step).

use crate::StudyError;
use crate::scenario::{Response, Sample, Scenario};
use rideheight_control::{ControlError, Discretized, Mat, Regulator, StateSpace, Stepper};
use rideheight_equations::zoh;
use rideheight_vehicle::HalfCarParams;
use rideheight_vehicle::halfcar::{PITCH_STATE, suspension_travel_rows};
use serde::Serialize;

/// What the limits did.
#[derive(Clone, Debug, Serialize)]
pub struct LimitReport {
    /// Time each actuator spent saturated (s), front and rear.
    pub time_saturated: [f64; 2],
    /// Time each bump stop was in contact (s).
    pub bump_stop_time: [f64; 2],
    /// Number of bump-stop contacts (rising edges).
    pub bump_stop_contacts: [usize; 2],
    /// max |stroke| (m).
    pub max_stroke: [f64; 2],
    /// max |applied force| (N).
    pub max_force: [f64; 2],
}

/// Simulates `scenario` with the car's force and stroke limits (see the module docs).
pub fn run_nonlinear(
    p: &HalfCarParams,
    sys: &StateSpace,
    a_d: &Mat,
    reg: &Regulator,
    scenario: &Scenario,
    duration: f64,
    h: f64,
) -> Result<(Response, LimitReport), StudyError> {
    let steps = crate::scenario::step_count(duration, h)?;
    let n = sys.n();
    let mut x = Mat::zeros(n, steps + 1);
    let mut y = Mat::zeros(sys.c.nrows(), steps + 1);
    let mut u = Mat::zeros(2, steps + 1);
    let mut w = Mat::zeros(2, steps + 1);
    let rep = stream_nonlinear(p, sys, a_d, reg, scenario, duration, h, |s| -> Result<(), StudyError> {
        x.column_mut(s.k).copy_from_slice(s.x);
        y.column_mut(s.k).copy_from_slice(s.y);
        u.column_mut(s.k).copy_from_slice(s.u);
        w.column_mut(s.k).copy_from_slice(s.w);
        Ok(())
    })?;
    let t = (0..=steps).map(|k| k as f64 * h).collect();
    Ok((Response { t, y, u, w, x }, rep))
}

/// [`run_nonlinear`], streamed: each sample is handed to `sink` instead of stored (at most
/// [`crate::scenario::MAX_STEPS`] steps); returns what the limits did.
pub fn stream_nonlinear<E: From<ControlError>>(
    p: &HalfCarParams,
    sys: &StateSpace,
    a_d: &Mat,
    reg: &Regulator,
    scenario: &Scenario,
    duration: f64,
    h: f64,
    mut sink: impl FnMut(&Sample) -> Result<(), E>,
) -> Result<LimitReport, E> {
    let n = sys.n();
    let steps = crate::scenario::check_samples(duration, h)?;
    // Force columns: the ideal-actuator B of the 8-state car, padded to n rows.
    let base = rideheight_vehicle::model(&HalfCarParams {
        actuator_bandwidth: None,
        ..p.clone()
    });
    let mut bf = Mat::zeros(n, 2);
    bf.view_mut((0, 0), (8, 2)).copy_from(&base.b);
    let mut inputs = Mat::zeros(n, 8);
    inputs.view_mut((0, 0), (n, 2)).copy_from(&sys.b);
    inputs.view_mut((0, 2), (n, 2)).copy_from(&bf);
    inputs.view_mut((0, 4), (n, 2)).copy_from(&sys.e);
    inputs.view_mut((0, 6), (n, 2)).copy_from(&sys.e_rate);
    let (phi, gam) = zoh(&sys.a, &inputs, h).map_err(ControlError::from)?;
    // The road, one sample ahead (the forward difference needs the next one): a seeded
    // history of the road filter for the random road, sampled exactly, else the profile.
    let noise = match scenario {
        Scenario::WhiteNoiseRoad { rms, seed } => {
            let w = Mat::from_fn(2, 2, |i, j| {
                if i == j {
                    2.0 * (-a_d[(i, i)]).max(0.0) * rms * rms
                } else {
                    0.0
                }
            });
            Some((Discretized::new(a_d, &Mat::zeros(2, 0), h, Some(&w))?, *seed))
        }
        _ => None,
    };
    let mut stepper = noise.as_ref().map(|(d, seed)| Stepper::new(d, *seed));
    let mut road_k = match scenario {
        Scenario::WhiteNoiseRoad { .. } => [0.0, 0.0],
        _ => scenario.road_at(0.0),
    };
    let mut next_road = |k: usize, cur: &[f64; 2]| -> [f64; 2] {
        match &mut stepper {
            Some(st) => {
                let mut nx = [0.0; 2];
                st.step(k, cur, &mut nx, |_, _, _| {});
                nx
            }
            None => scenario.road_at((k + 1) as f64 * h),
        }
    };
    let (s8f, s8r) = suspension_travel_rows(p);
    let mut srow = Mat::zeros(2, n);
    srow.view_mut((0, 0), (1, 8)).copy_from(&s8f);
    srow.view_mut((1, 0), (1, 8)).copy_from(&s8r);
    let k_bs = p.bump_stop_stiffness.unwrap_or(10.0 * p.k_f);
    let mut xk = rideheight_control::Mat::zeros(n, 1);
    if let Scenario::InitialPitch { theta0 } = scenario {
        xk[(sys.state_index(PITCH_STATE).map_err(ControlError::from)?, 0)] = *theta0;
    }
    let mut rep = LimitReport {
        time_saturated: [0.0; 2],
        bump_stop_time: [0.0; 2],
        bump_stop_contacts: [0; 2],
        max_stroke: [0.0; 2],
        max_force: [0.0; 2],
    };
    let mut in_contact = [false; 2];
    let mut v = vec![0.0; 8];
    let mut uk = [0.0; 2];
    for k in 0..=steps {
        let wk = rideheight_control::Mat::from_column_slice(2, 1, &road_k);
        let road_next = if k < steps { next_road(k, &road_k) } else { road_k };
        let cmd = -(&reg.f1 * &xk) - &reg.f2 * &wk;
        let s = &srow * &xk;
        for i in 0..2 {
            let mut f = cmd[i];
            if let Some(lim) = p.force_limit[i]
                && f.abs() > lim
            {
                f = lim.copysign(f);
                if k < steps {
                    rep.time_saturated[i] += h;
                }
            }
            uk[i] = f;
            rep.max_force[i] = rep.max_force[i].max(f.abs());
            rep.max_stroke[i] = rep.max_stroke[i].max(s[i].abs());
            let mut fb = 0.0;
            let touching = p.stroke_limit[i].is_some_and(|lim| s[i].abs() > lim);
            if let (true, Some(lim)) = (touching, p.stroke_limit[i]) {
                fb = -k_bs * (s[i] - lim.copysign(s[i]));
                if k < steps {
                    rep.bump_stop_time[i] += h;
                }
                if !in_contact[i] {
                    rep.bump_stop_contacts[i] += 1;
                }
            }
            in_contact[i] = touching;
            v[i] = f;
            v[2 + i] = fb;
            v[4 + i] = road_k[i];
            // Road rate over the step (forward difference of the road history).
            v[6 + i] = if k < steps { (road_next[i] - road_k[i]) / h } else { 0.0 };
        }
        let yk = &sys.c * &xk;
        sink(&Sample {
            k,
            t: k as f64 * h,
            x: xk.as_slice(),
            y: yk.as_slice(),
            u: &uk,
            w: &road_k,
        })?;
        if k == steps {
            break;
        }
        let vv = rideheight_control::Mat::from_column_slice(8, 1, &v);
        xk = &phi * &xk + &gam * vv;
        road_k = road_next;
    }
    Ok(rep)
}
