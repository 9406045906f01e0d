//! The linear model of the full ground-effect car at a trim: the full car of
//! [`crate::fullcar::model`] (its `k_a` set to zero) with the map's stiffness matrix on heave
//! and pitch, the aero lag as two states, and the bump stops and floor contact engaged at the
//! trim as springs at the corners.
//!
//! # Equations
//!
//! With `q = (z, θ, φ)` and the axle ride heights `h_a = (J·q)_a`, `J = [[1, l_f, 0],
//! [1, −l_r, 0]]` (the mean of each axle's corners: no roll), a downforce change `ΔD = K·Δh`,
//! `K_ab = ∂D_a/∂h_b` from the map ([`super::map::AeroSample::stiffness`]), split equally
//! between the axle's corners, is the generalized force `ΔQ = −Jᵀ·K·J·Δq`: heave and pitch
//! only, the roll row and column of `Jᵀ·K·J` being zero. With the lag,
//! `τ·Ḋ = K·J·q − D` and `ΔQ = −Jᵀ·D`. A corner whose bump stop is engaged at the trim adds
//! `−k_b·s_i` in the actuator's convention (through the corner's input column of `B`, as the
//! half-car's); a corner whose floor touches the track adds half its axle's contact stiffness
//! as a spring at the corner's body point `(1, x_i, y_i)·q`: the only way the aerodynamic
//! platform reaches roll. The actuator lag, when the car has one, is added last
//! ([`crate::halfcar::with_actuator_lag`]). States: the 14 of [`crate::fullcar::states`],
//! `D_f`, `D_r` (lag), then `F_fl_actual … F_rr_actual`, as in
//! [`super::fullcar_dynamics`].

use super::fullcar::FullGroundEffectCar;
use super::fullcar_dynamics::{HEAVE, PITCH, ROLL};
use super::fullcar_trim::FullTrim;
use super::linearise::with_lag_states;
use crate::VehicleError;
use crate::fullcar::{CORNERS, STATES, model, stroke_rows};
use crate::halfcar::with_actuator_lag;
use rideheight_control::{Mat, StateSpace};

/// The linear model of the full car at a trim.
#[derive(Clone, Debug)]
pub struct FullAeroLinear {
    /// The model, with named states (module docs).
    pub sys: StateSpace,
    /// The aero stiffness matrix `K_ab = ∂D_a/∂h_b` at the trim (N/m), per axle.
    pub stiffness: [[f64; 2]; 2],
    /// The aero lag (s), if modelled.
    pub tau: Option<f64>,
}

/// The linear model at `trim` (module docs); `lag: false` gives the quasi-steady model.
pub fn linearise(car: &FullGroundEffectCar, trim: &FullTrim, lag: bool) -> Result<FullAeroLinear, VehicleError> {
    let mut p = car.car.clone();
    p.k_a = 0.0;
    p.k_a_axle = None;
    let bw = p.actuator_bandwidth.take();
    let base = model(&p)?;
    let v = trim.speed.max(1e-9);
    let k = car
        .map
        .sample(trim.ride_height, v, car.air_density, trim.flow)
        .stiffness;
    let tau = if lag { car.lag_time(v) } else { None };
    let xy = p.corners();
    let mut a = base.a.clone();
    // Bump stops engaged at the trim, per corner.
    let (s, _) = stroke_rows(&p);
    let x0 = Mat::from_column_slice(STATES, 1, &trim.x[..STATES]);
    for i in 0..4 {
        let row = s.row(i).into_owned();
        let si = (&row * &x0)[(0, 0)];
        if let Some(lim) = car.stroke_limit[i / 2]
            && si.abs() > lim
        {
            a += base.b.column(i).into_owned() * (row * -car.bump_stop_stiffness);
        }
    }
    let dofs = [HEAVE, PITCH, ROLL];
    let inertia = [p.m_s, p.i_pitch, p.i_roll];
    // −Jᵀ·K·J on (z, θ) for the part of the downforce that acts at once.
    let jac = [[1.0, p.l_f, 0.0], [1.0, -p.l_r, 0.0]];
    if tau.is_none() {
        for r in 0..3 {
            for c in 0..3 {
                let mut sum = 0.0;
                for i in 0..2 {
                    for j in 0..2 {
                        sum += jac[i][r] * k[i][j] * jac[j][c];
                    }
                }
                a[(dofs[r] + 1, dofs[c])] -= sum / inertia[r];
            }
        }
    }
    // Floor contact at the trim: half the axle's contact stiffness at each corner on the track.
    for (i, &(cx, cy)) in xy.iter().enumerate() {
        if trim.ride_height_corner[i] < 0.0 {
            let arm = [1.0, cx, cy];
            let kc = 0.5 * car.floor_contact_stiffness;
            for r in 0..3 {
                for c in 0..3 {
                    a[(dofs[r] + 1, dofs[c])] -= arm[r] * kc * arm[c] / inertia[r];
                }
            }
        }
    }
    let mut sys = StateSpace { a, ..base };
    if let Some(tau) = tau {
        let jq = [[1.0, p.l_f], [1.0, -p.l_r]];
        sys = with_lag_states(
            &sys,
            k,
            tau,
            jq,
            [HEAVE, PITCH],
            [HEAVE + 1, PITCH + 1],
            [p.m_s, p.i_pitch],
            |_, _| {},
        );
    }
    if let Some(bw) = bw {
        let n0 = sys.n();
        sys = with_actuator_lag(&sys, bw);
        for (i, c) in CORNERS.iter().enumerate() {
            sys.states[n0 + i].name = format!("F_{c}_actual");
        }
    }
    Ok(FullAeroLinear { sys, stiffness: k, tau })
}

/// The static stiffness at a trim: `K_s = −M·∂(accelerations)/∂(positions)` of the
/// quasi-steady model over the seven positions of [`super::fullcar_trim::POS`] (N/m, N·m/rad),
/// `M = diag(m_u,fl … m_u,rr, m_s, I_θ, I_φ)`. The passive car loses static stability where
/// `det K_s` crosses zero.
pub fn static_stiffness(car: &FullGroundEffectCar, trim: &FullTrim) -> Result<Mat, VehicleError> {
    let l = linearise(car, trim, false)?;
    let p = &car.car;
    let m = [p.m_u[0], p.m_u[1], p.m_u[2], p.m_u[3], p.m_s, p.i_pitch, p.i_roll];
    let pos = super::fullcar_trim::POS;
    Ok(Mat::from_fn(7, 7, |i, j| -m[i] * l.sys.a[(pos[i] + 1, pos[j])]))
}
