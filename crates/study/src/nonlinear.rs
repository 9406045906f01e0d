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
use crate::scenario::{Response, Scenario};
use rideheight_control::{ControlError, Discretized, Mat, Regulator, StateSpace, simulate};
use rideheight_equations::zoh;
use rideheight_vehicle::HalfCarParams;
use rideheight_vehicle::halfcar::suspension_travel_rows;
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
    let n = sys.n();
    let steps = crate::scenario::step_count(duration, h)?;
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
    // Road history.
    let road: Mat = match scenario {
        Scenario::WhiteNoiseRoad { rms, seed } => {
            let w = Mat::from_fn(2, 2, |i, j| {
                if i == j {
                    2.0 * (-a_d[(i, i)]).max(0.0) * rms * rms
                } else {
                    0.0
                }
            });
            let d = Discretized::new(a_d, &Mat::zeros(2, 0), h, Some(&w))?;
            let z0 = [0.0, 0.0];
            simulate(&d, &z0, steps, |_, _, _| {}, *seed).x
        }
        _ => Mat::from_fn(2, steps + 1, |i, k| scenario.road_at(k as f64 * h)[i]),
    };
    let (s8f, s8r) = suspension_travel_rows(p);
    let mut srow = Mat::zeros(2, n);
    srow.view_mut((0, 0), (1, 8)).copy_from(&s8f);
    srow.view_mut((1, 0), (1, 8)).copy_from(&s8r);
    let k_bs = p.bump_stop_stiffness.unwrap_or(10.0 * p.k_f);
    let mut x = Mat::zeros(n, steps + 1);
    if let Scenario::InitialPitch { theta0 } = scenario {
        x[(6, 0)] = *theta0;
    }
    let mut u = Mat::zeros(2, steps + 1);
    let mut rep = LimitReport {
        time_saturated: [0.0; 2],
        bump_stop_time: [0.0; 2],
        bump_stop_contacts: [0; 2],
        max_stroke: [0.0; 2],
        max_force: [0.0; 2],
    };
    let mut in_contact = [false; 2];
    let mut v = vec![0.0; 8];
    for k in 0..=steps {
        let xk = x.column(k).into_owned();
        let wk = road.column(k).into_owned();
        let cmd = -(&reg.f1 * &xk) - &reg.f2 * &wk;
        let s = &srow * &xk;
        for i in 0..2 {
            let mut f = cmd[i];
            if let Some(lim) = p.force_limit[i] {
                if f.abs() > lim {
                    f = lim.copysign(f);
                    if k < steps {
                        rep.time_saturated[i] += h;
                    }
                }
            }
            u[(i, k)] = f;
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
            v[4 + i] = wk[i];
            // Road rate over the step (forward difference of the road history).
            v[6 + i] = if k < steps {
                (road[(i, k + 1)] - road[(i, k)]) / h
            } else {
                0.0
            };
        }
        if k == steps {
            break;
        }
        let vv = rideheight_control::Mat::from_column_slice(8, 1, &v);
        let next = &phi * &xk + &gam * vv;
        x.column_mut(k + 1).copy_from(&next);
    }
    let y = &sys.c * &x;
    let t = (0..=steps).map(|k| k as f64 * h).collect();
    Ok((Response { t, y, u, w: road, x }, rep))
}
