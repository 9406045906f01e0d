//! The linear model of the ground-effect car at a trim: the paper's half-car (9)–(17) with
//! its aero spring replaced by the map's stiffness matrix, the aero lag as two states, and
//! the bump stops and floor contact engaged at the trim as springs.
//!
//! # Equations
//!
//! With `q = (z, θ)` (states `x3`, `x7`) and the ride heights `h = J·q`,
//! `J = [[1, l_f], [1, −l_r]]`, a downforce change `ΔD = K·Δh` at the axles,
//! `K_ij = ∂D_i/∂h_j` from the map ([`super::map::AeroSample::stiffness`]), is the
//! generalized force `ΔQ = −Jᵀ·K·J·Δq` on heave and pitch:
//!
//! ```text
//! m_2·ẍ_4 += −[Jᵀ·K·J]_1·q,   I·ẍ_8 += −[Jᵀ·K·J]_2·q              (no lag)
//! τ·Ḋ = K·J·q − D,  m_2·ẍ_4 += −(D_f + D_r),  I·ẍ_8 += −l_f·D_f + l_r·D_r   (lag)
//! ```
//!
//! `K` is not symmetric in general (the c.p. moves with rake), so neither is `Jᵀ·K·J`: the
//! aero forces are circulatory. The paper's `k_a` is the special case `K = −k_a·g·gᵀ`
//! ([`super::linear`]), for which `−Jᵀ·K·J = k_a·(1, −d)ᵀ(1, −d)`: the terms of (12) and
//! (16). Bump stops engaged at the trim add `−k_b·s_i` in the actuator's convention (as the
//! passive springs of [`crate::halfcar::model`]); a floor in contact adds its contact
//! stiffness to `K` (its damping, which acts only while compressing, is left out). The
//! actuator lag, when the car has one, is added last ([`crate::halfcar::with_actuator_lag`]):
//! the states are `x1 … x8`, `D_f, D_r` (lag), then the actuator forces `F_f_actual`,
//! `F_r_actual` (named alike with and without the lag states), as in
//! [`super::dynamics`].

use super::car::GroundEffectCar;
use super::trim::Trim;
use crate::halfcar::{self, suspension_travel_rows, with_actuator_lag};
use rideheight_control::{Mat, Signal, StateSpace};

/// The linear model at a trim.
#[derive(Clone, Debug)]
pub struct AeroLinear {
    /// The model, with named states (`x1 … x8`, `D_f`, `D_r` when lagged, actuator forces).
    pub sys: StateSpace,
    /// The aero stiffness matrix `K_ij = ∂D_i/∂h_j` at the trim (N/m).
    pub stiffness: [[f64; 2]; 2],
    /// The aero lag (s), if modelled.
    pub tau: Option<f64>,
}

/// The names of the lagged-downforce states.
pub const LAG_STATES: [&str; 2] = ["D_f", "D_r"];

/// The names of the actual actuator forces (states behind the actuator lag).
pub const ACTUATOR_STATES: [&str; 2] = ["F_f_actual", "F_r_actual"];

/// What the floor's ride height is measured from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RideHeightReference {
    /// The mean track plane, as the paper's aero spring: the road never reaches the chassis
    /// through the aerodynamics.
    #[default]
    MeanPlane,
    /// The track under each axle: the aero ride heights are `h_i = (J·q)_i − w_i`, with `w_f`,
    /// `w_r` the road heights under the axles (the model's disturbances), so a road undulation
    /// under the floor changes the downforce (`E` gains `Jᵀ·K/m` rows, or `−K/τ` on the lag
    /// states). Between the axles the track is taken as linear (the c.p. sees
    /// `(p_r·w_f + p_f·w_r)/l`).
    LocalTrack,
}

/// The linear model at `trim` (module docs); `lag: false` gives the quasi-steady model (the
/// downforce follows the ride heights at once). Ride heights from the mean plane (the paper's
/// model); [`linearise_with`] for the local track.
pub fn linearise(car: &GroundEffectCar, trim: &Trim, lag: bool) -> AeroLinear {
    linearise_with(car, trim, lag, RideHeightReference::MeanPlane)
}

/// [`linearise`] with the ride height measured from `reference`.
pub fn linearise_with(car: &GroundEffectCar, trim: &Trim, lag: bool, reference: RideHeightReference) -> AeroLinear {
    let mut p = car.car.clone();
    p.k_a = 0.0;
    let bw = p.actuator_bandwidth.take();
    let base = halfcar::model(&p);
    let v = trim.speed.max(1e-9);
    let sample = car.map.sample(trim.ride_height, v, car.air_density, trim.flow);
    let k = sample.stiffness;
    let tau = if lag { car.lag_time(v) } else { None };
    let (lf, lr) = (p.l_f, p.l_r);
    let jac = [[1.0, lf], [1.0, -lr]];
    let mut a = base.a.clone();
    // Bump stops engaged at the trim.
    let kb = p.bump_stop_stiffness.unwrap_or(10.0 * p.k_f);
    let (sf, sr) = suspension_travel_rows(&p);
    for (i, row) in [sf, sr].iter().enumerate() {
        let s = (row * Mat::from_column_slice(8, 1, &trim.x[..8]))[(0, 0)];
        if let Some(lim) = p.stroke_limit[i]
            && s.abs() > lim
        {
            let b = base.b.column(i).into_owned();
            a += b * (row * -kb);
        }
    }
    // Floor contact at the trim: a spring on the ride height, beside the aero stiffness.
    let contact = [0, 1].map(|i| {
        if trim.ride_height[i] < 0.0 {
            car.floor_contact_stiffness
        } else {
            0.0
        }
    });
    // −Jᵀ·K_eff·J on (z, θ) for the part that acts at once.
    let k_now = |i: usize, j: usize| if tau.is_some() { 0.0 } else { k[i][j] } + if i == j { contact[i] } else { 0.0 };
    let (z, th) = (2usize, 6usize);
    let mass = [p.m_2, p.inertia];
    let rows = [3usize, 7];
    for r in 0..2 {
        for c in 0..2 {
            let mut s = 0.0;
            for i in 0..2 {
                for j in 0..2 {
                    s += jac[i][r] * k_now(i, j) * jac[j][c];
                }
            }
            a[(rows[r], [z, th][c])] -= s / mass[r];
        }
    }
    let mut e = base.e.clone();
    let local = reference == RideHeightReference::LocalTrack;
    if local && tau.is_none() {
        // ΔQ = −Jᵀ·K·(J·q − w): +Jᵀ·K on the road heights.
        for r in 0..2 {
            for j in 0..2 {
                let s: f64 = (0..2).map(|i| jac[i][r] * k[i][j]).sum();
                e[(rows[r], j)] += s / mass[r];
            }
        }
    }
    let mut sys = StateSpace { a, e, ..base };
    if let Some(tau) = tau {
        sys = with_lag_states(&sys, k, tau, jac, [z, th], rows, mass, |e, n0| {
            if local {
                // τ·Ḋ = K·(J·q − w) − D.
                for i in 0..2 {
                    for j in 0..2 {
                        e[(n0 + i, j)] -= k[i][j] / tau;
                    }
                }
            }
        });
    }
    if let Some(bw) = bw {
        let n0 = sys.n();
        sys = with_actuator_lag(&sys, bw);
        // Names that do not depend on how many states come before them (with and without the
        // lag states), so that gains match by name across models.
        for (k, nm) in ACTUATOR_STATES.iter().enumerate() {
            sys.states[n0 + k].name = (*nm).into();
        }
    }
    AeroLinear { sys, stiffness: k, tau }
}

/// Appends the lagged downforce `D_f`, `D_r` to `sys` as two states (module docs):
/// `τ·Ḋ_i = Σ_j K_ij·(J·q)_j − D_i` with `q` the positions in columns `pos` and `J`
/// (`jac[axle][dof]`) the axle ride heights, and the generalized force `−Jᵀ·D` on the
/// acceleration rows `rows` of masses `mass`; `e_rows(E, n0)` may add the road's terms to
/// the lag rows `n0`, `n0 + 1` of the padded `E`. Shared by the half-car and the full car
/// ([`super::fullcar_linearise`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn with_lag_states(
    sys: &StateSpace,
    k: [[f64; 2]; 2],
    tau: f64,
    jac: [[f64; 2]; 2],
    pos: [usize; 2],
    rows: [usize; 2],
    mass: [f64; 2],
    e_rows: impl FnOnce(&mut Mat, usize),
) -> StateSpace {
    let n0 = sys.n();
    let n = n0 + 2;
    let mut a = Mat::zeros(n, n);
    a.view_mut((0, 0), (n0, n0)).copy_from(&sys.a);
    for i in 0..2 {
        // τ·Ḋ_i = Σ_j K_ij·(J·q)_j − D_i
        for c in 0..2 {
            let kj: f64 = (0..2).map(|j| k[i][j] * jac[j][c]).sum();
            a[(n0 + i, pos[c])] += kj / tau;
        }
        a[(n0 + i, n0 + i)] = -1.0 / tau;
        // Generalized force −Jᵀ·D.
        a[(rows[0], n0 + i)] -= jac[i][0] / mass[0];
        a[(rows[1], n0 + i)] -= jac[i][1] / mass[1];
    }
    let pad = |m: &Mat, rows: usize| {
        let mut o = Mat::zeros(rows, m.ncols());
        o.view_mut((0, 0), (m.nrows(), m.ncols())).copy_from(m);
        o
    };
    let mut e = pad(&sys.e, n);
    e_rows(&mut e, n0);
    let mut c = Mat::zeros(sys.c.nrows(), n);
    c.view_mut((0, 0), (sys.c.nrows(), n0)).copy_from(&sys.c);
    let mut states = sys.states.clone();
    for (nm, axle) in LAG_STATES.iter().zip(["front", "rear"]) {
        states.push(Signal::new(
            nm,
            "N",
            &format!("{axle} downforce change (first-order aero lag)"),
        ));
    }
    let out = StateSpace {
        a,
        b: pad(&sys.b, n),
        e,
        e_rate: pad(&sys.e_rate, n),
        c,
        states,
        inputs: sys.inputs.clone(),
        disturbances: sys.disturbances.clone(),
        outputs: sys.outputs.clone(),
    };
    out.assert_consistent();
    out
}

/// The static stiffness at a trim: `K_s = −M·∂(ẍ1, z̈, ẍ5, θ̈)/∂(x1, z, x5, θ)` of the
/// quasi-steady model (4×4, N/m and N·m/rad), with `M = diag(m_f, m_2, m_r, I)`. The passive
/// car loses static stability (divergence) where `det K_s` crosses zero.
pub fn static_stiffness(car: &GroundEffectCar, trim: &Trim) -> Mat {
    let l = linearise(car, trim, false);
    let p = &car.car;
    let m = [p.m_f, p.m_2, p.m_r, p.inertia];
    let (acc, pos) = ([1usize, 3, 5, 7], [0usize, 2, 4, 6]);
    Mat::from_fn(4, 4, |i, j| -m[i] * l.sys.a[(acc[i], pos[j])])
}
