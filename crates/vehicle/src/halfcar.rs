//! The half-car of Metz & Maddock (1986), equations (9)–(16), its outputs (17ff) and the
//! road shaping filter with the augmented system (21)–(22).
//!
//! States (perturbations from the equilibrium at speed; up positive, pitch nose-up positive):
//! `x1, x2` front unsprung displacement and velocity; `x3, x4` chassis c.g. displacement and
//! velocity; `x5, x6` rear unsprung displacement and velocity; `x7, x8` pitch angle and rate.
//! Inputs `u = [F_f, F_r]` (actuator forces; +F pushes the unsprung mass up and the chassis
//! down); disturbances `w = [w_f, w_r]` (road height under each axle).
//!
//! ```text
//! x1' = x2                       x2' = (k_f/m_f)(w_f − x1) + F_f/m_f
//! x3' = x4                       x4' = (k_a/m_2)(x3 − d·x7) − (F_f + F_r)/m_2
//! x5' = x6                       x6' = (k_r/m_r)(w_r − x5) + F_r/m_r
//! x7' = x8                       x8' = −(k_a/I)·d·(x3 − d·x7) + (F_r·l_r − F_f·l_f)/I
//! y1 = x3 − d·x7  (c.p. displacement, "CPDP")     y2 = x7  (pitch)
//! ```
//!
//! with `d = p_f − l_f`. The tyres connect to the chassis only through the ideal force
//! actuators, so the road moves the unsprung masses and nothing else: `w` never reaches `y`.

use crate::car::HalfCarParams;
use rideheight_control::{Mat, Signal, StateSpace};

/// Which matrices to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MatrixSource {
    /// Derived from the parameters by (9)–(16) (the default).
    Derived,
    /// The paper's rounded matrices as printed, without the `(k_a/I)·d²` term.
    Printed,
}

/// The name of the pitch-angle state (`x7`), looked up with [`StateSpace::state_index`].
pub const PITCH_STATE: &str = "x7";
/// The name of the front unsprung displacement state (`x1`).
pub const FRONT_UNSPRUNG_STATE: &str = "x1";
/// The name of the rear unsprung displacement state (`x5`).
pub const REAR_UNSPRUNG_STATE: &str = "x5";
/// The name of the centre-of-pressure displacement output (`y1`), looked up with
/// [`StateSpace::output_index`].
pub const CPDP_OUTPUT: &str = "CPDP";
/// The name of the chassis heave-rate state (`x4`).
pub const HEAVE_RATE_STATE: &str = "x4";
/// The name of the chassis pitch-rate state (`x8`).
pub const PITCH_RATE_STATE: &str = "x8";
/// The names of the front and rear unsprung velocity states (`x2`, `x6`).
pub const UNSPRUNG_RATE_STATES: [&str; 2] = ["x2", "x6"];

/// The name of the state holding actuator `i`'s applied force behind its first-order lag
/// ([`with_actuator_lag`]: `x9`, `x10` on the 8-state car).
pub fn actuator_state(i: usize) -> String {
    format!("x{}", 9 + i)
}
/// The name of the pitch output (`y2`).
pub const PITCH_OUTPUT: &str = "pitch";

/// The named states of the half-car.
pub fn states() -> Vec<Signal> {
    vec![
        Signal::new(FRONT_UNSPRUNG_STATE, "m", "front unsprung mass displacement"),
        Signal::new("x2", "m/s", "front unsprung mass velocity"),
        Signal::new("x3", "m", "chassis c.g. vertical displacement").on_chassis(),
        Signal::new("x4", "m/s", "chassis c.g. vertical velocity").on_chassis(),
        Signal::new(REAR_UNSPRUNG_STATE, "m", "rear unsprung mass displacement"),
        Signal::new("x6", "m/s", "rear unsprung mass velocity"),
        Signal::new(PITCH_STATE, "rad", "chassis pitch angle (nose up positive)").on_chassis(),
        Signal::new("x8", "rad/s", "chassis pitch rate").on_chassis(),
    ]
}

fn signals() -> (Vec<Signal>, Vec<Signal>, Vec<Signal>) {
    (
        vec![
            Signal::new("F_f", "N", "front actuator force"),
            Signal::new("F_r", "N", "rear actuator force"),
        ],
        vec![
            Signal::new("w_f", "m", "road height under the front axle"),
            Signal::new("w_r", "m", "road height under the rear axle"),
        ],
        vec![
            Signal::new(CPDP_OUTPUT, "m", "centre-of-pressure displacement y1 = x3 − d·x7"),
            Signal::new(PITCH_OUTPUT, "rad", "pitch angle y2 = x7"),
        ],
    )
}

/// The half-car model (9)–(17) from parameters.
pub fn model(p: &HalfCarParams) -> StateSpace {
    let d = p.d();
    let mut a = Mat::zeros(8, 8);
    a[(0, 1)] = 1.0;
    a[(1, 0)] = -p.k_f / p.m_f;
    a[(2, 3)] = 1.0;
    a[(3, 2)] = p.k_a / p.m_2;
    a[(3, 6)] = -p.k_a * d / p.m_2;
    a[(4, 5)] = 1.0;
    a[(5, 4)] = -p.k_r / p.m_r;
    a[(6, 7)] = 1.0;
    a[(7, 2)] = -p.k_a * d / p.inertia;
    a[(7, 6)] = p.k_a * d * d / p.inertia;
    let mut b = Mat::zeros(8, 2);
    b[(1, 0)] = 1.0 / p.m_f;
    b[(3, 0)] = -1.0 / p.m_2;
    b[(3, 1)] = -1.0 / p.m_2;
    b[(5, 1)] = 1.0 / p.m_r;
    b[(7, 0)] = -p.l_f / p.inertia;
    b[(7, 1)] = p.l_r / p.inertia;
    let mut e = Mat::zeros(8, 2);
    e[(1, 0)] = p.k_f / p.m_f;
    e[(5, 1)] = p.k_r / p.m_r;
    // Optional tyre damping: c_t·(ẇ − ẋ_u) on each unsprung mass.
    let mut e_rate = Mat::zeros(8, 2);
    a[(1, 1)] -= p.c_tf / p.m_f;
    a[(5, 5)] -= p.c_tr / p.m_r;
    e_rate[(1, 0)] = p.c_tf / p.m_f;
    e_rate[(5, 1)] = p.c_tr / p.m_r;
    let mut c = Mat::zeros(2, 8);
    c[(0, 2)] = 1.0;
    c[(0, 6)] = -d;
    c[(1, 6)] = 1.0;
    // Optional passive spring and damper in parallel with each actuator: in the actuator's
    // sign convention they add F_p = −k_s·s − c_s·ṡ, with suspension travel s (unsprung minus
    // chassis at the axle), so A gains B·[row_f; row_r].
    if p.has_passive_suspension() {
        let (sf, sr) = suspension_travel_rows(p);
        let (vf, vr) = suspension_velocity_rows(p);
        let row_f = -(&sf * p.k_sf) - &vf * p.c_sf;
        let row_r = -(&sr * p.k_sr) - &vr * p.c_sr;
        let bf = b.column(0).into_owned();
        let br = b.column(1).into_owned();
        a += &bf * &row_f + &br * &row_r;
    }
    let (inputs, disturbances, outputs) = signals();
    let s = built(StateSpace::new(
        a,
        b,
        e,
        e_rate,
        c,
        states(),
        inputs,
        disturbances,
        outputs,
    ));
    match p.actuator_bandwidth {
        Some(bw) => with_actuator_lag(&s, bw),
        None => s,
    }
}

/// Adds first-order actuator dynamics `Ḟ = ω·(F_cmd − F)`: the actual forces become states
/// x9, x10 and the inputs are the commanded forces. `A' = [[A, B], [0, −ω·I]]`,
/// `B' = [0; ω·I]`, `E' = [E; 0]`, `C' = [C, 0]`.
pub fn with_actuator_lag(s: &StateSpace, omega: f64) -> StateSpace {
    let (n, m) = (s.n(), s.m());
    let mut a = Mat::zeros(n + m, n + m);
    a.view_mut((0, 0), (n, n)).copy_from(&s.a);
    a.view_mut((0, n), (n, m)).copy_from(&s.b);
    a.view_mut((n, n), (m, m)).copy_from(&(Mat::identity(m, m) * -omega));
    let mut b = Mat::zeros(n + m, m);
    b.view_mut((n, 0), (m, m)).copy_from(&(Mat::identity(m, m) * omega));
    let mut e = Mat::zeros(n + m, s.e.ncols());
    e.view_mut((0, 0), (n, s.e.ncols())).copy_from(&s.e);
    let mut e_rate = Mat::zeros(n + m, s.e.ncols());
    e_rate.view_mut((0, 0), (n, s.e.ncols())).copy_from(&s.e_rate);
    let mut c = Mat::zeros(s.c.nrows(), n + m);
    c.view_mut((0, 0), (s.c.nrows(), n)).copy_from(&s.c);
    let mut states = s.states.clone();
    for (i, u) in s.inputs.iter().enumerate() {
        states.push(Signal::new(
            &format!("x{}", n + i + 1),
            &u.unit,
            &format!("actual {} (first-order lag)", u.description),
        ));
    }
    let inputs = s
        .inputs
        .iter()
        .map(|u| {
            Signal::new(
                &format!("{}_cmd", u.name),
                &u.unit,
                &format!("commanded {}", u.description),
            )
        })
        .collect();
    built(StateSpace::new(
        a,
        b,
        e,
        e_rate,
        c,
        states,
        inputs,
        s.disturbances.clone(),
        s.outputs.clone(),
    ))
}

/// Suspension travel (actuator stroke) at the front and rear axle as rows over the 8 states:
/// unsprung displacement minus chassis displacement at the axle, `s_f = x1 − (x3 + l_f·x7)`,
/// `s_r = x5 − (x3 − l_r·x7)` (pitch nose-up raises the front).
pub fn suspension_travel_rows(p: &HalfCarParams) -> (Mat, Mat) {
    let mut f = Mat::zeros(1, 8);
    f[(0, 0)] = 1.0;
    f[(0, 2)] = -1.0;
    f[(0, 6)] = -p.l_f;
    let mut r = Mat::zeros(1, 8);
    r[(0, 4)] = 1.0;
    r[(0, 2)] = -1.0;
    r[(0, 6)] = p.l_r;
    (f, r)
}

/// Suspension travel rates `ṡ_f`, `ṡ_r` as rows over the 8 states.
pub fn suspension_velocity_rows(p: &HalfCarParams) -> (Mat, Mat) {
    let mut f = Mat::zeros(1, 8);
    f[(0, 1)] = 1.0;
    f[(0, 3)] = -1.0;
    f[(0, 7)] = -p.l_f;
    let mut r = Mat::zeros(1, 8);
    r[(0, 5)] = 1.0;
    r[(0, 3)] = -1.0;
    r[(0, 7)] = p.l_r;
    (f, r)
}

/// The matrices as printed in the paper (section 2, after eq. (16), and eq. (17ff)).
///
/// The scan prints `A` column by column; read back as rows it is the rounded version of
/// (9)–(16) with `0` where the equations give `+(k_a/I)·d² ≈ 2.10` (row x8', column x7):
/// `−27000` (−k_f/m_f), `83` (k_a/m_2), `−15` (−k_a·d/m_2), `−12` (−k_a·d/I). `B` is printed
/// with `0.0435` (1/m_f with the paper's rounded 23 kg), `−0.0016` (−1/m_2), `−0.0019`
/// (−l_f/I) and `0.00121` (l_r/I; the parameters give 0.001222). `E` has `27000`; `C` uses
/// the rounded `d = 0.18 m`.
pub fn printed_model() -> StateSpace {
    let mut a = Mat::zeros(8, 8);
    a[(0, 1)] = 1.0;
    a[(1, 0)] = -27000.0;
    a[(2, 3)] = 1.0;
    a[(3, 2)] = 83.0;
    a[(3, 6)] = -15.0;
    a[(4, 5)] = 1.0;
    a[(5, 4)] = -27000.0;
    a[(6, 7)] = 1.0;
    a[(7, 2)] = -12.0;
    let mut b = Mat::zeros(8, 2);
    b[(1, 0)] = 0.0435;
    b[(3, 0)] = -0.0016;
    b[(3, 1)] = -0.0016;
    b[(5, 1)] = 0.0435;
    b[(7, 0)] = -0.0019;
    b[(7, 1)] = 0.00121;
    let mut e = Mat::zeros(8, 2);
    e[(1, 0)] = 27000.0;
    e[(5, 1)] = 27000.0;
    let mut c = Mat::zeros(2, 8);
    c[(0, 2)] = 1.0;
    c[(0, 6)] = -0.18;
    c[(1, 6)] = 1.0;
    let (inputs, disturbances, outputs) = signals();
    built(StateSpace::new(
        a,
        b,
        e,
        Mat::zeros(8, 2),
        c,
        states(),
        inputs,
        disturbances,
        outputs,
    ))
}

/// The model from the chosen source.
pub fn model_from(p: &HalfCarParams, src: MatrixSource) -> StateSpace {
    match src {
        MatrixSource::Derived => model(p),
        MatrixSource::Printed => printed_model(),
    }
}

/// The road shaping filter `A_d = −road_pole·I` (2×2): `w = x_d`, `x_d' = A_d·x_d + r`.
pub fn road_filter(p: &HalfCarParams) -> Mat {
    Mat::identity(2, 2) * (-p.road_pole)
}

/// The augmented 10-state system (21)–(22): `[x; x_d]` with `[[A, E], [0, A_d]]`, `[B; 0]`,
/// output `[C 0]`; the disturbance is the white noise `r` driving the filter.
pub fn augmented(sys: &StateSpace, a_d: &Mat) -> StateSpace {
    let n = sys.n();
    let q = a_d.nrows();
    let mut a = Mat::zeros(n + q, n + q);
    a.view_mut((0, 0), (n, n)).copy_from(&sys.a);
    // ẇ = A_d·x_d + r: a rate input adds E_rate·A_d to the coupling and E_rate to the noise.
    a.view_mut((0, n), (n, q)).copy_from(&(&sys.e + &sys.e_rate * a_d));
    a.view_mut((n, n), (q, q)).copy_from(a_d);
    let mut b = Mat::zeros(n + q, sys.m());
    b.view_mut((0, 0), (n, sys.m())).copy_from(&sys.b);
    let mut e = Mat::zeros(n + q, q);
    e.view_mut((0, 0), (n, q)).copy_from(&sys.e_rate);
    e.view_mut((n, 0), (q, q)).copy_from(&Mat::identity(q, q));
    let mut c = Mat::zeros(sys.c.nrows(), n + q);
    c.view_mut((0, 0), (sys.c.nrows(), n)).copy_from(&sys.c);
    let mut states = sys.states.clone();
    for (i, d) in sys.disturbances.iter().enumerate() {
        states.push(Signal::new(
            &format!("x{}", n + i + 1),
            &d.unit,
            &format!("road filter state = {}", d.description),
        ));
    }
    let disturbances = (0..q)
        .map(|i| Signal::new(&format!("r{}", i + 1), "m/s", "white noise driving the road filter"))
        .collect();
    built(StateSpace::new(
        a,
        b,
        e,
        Mat::zeros(n + q, q),
        c,
        states,
        sys.inputs.clone(),
        disturbances,
        sys.outputs.clone(),
    ))
}

/// A model this module builds: [`StateSpace::new`] validates it; its sizes follow from the
/// equations (and, for [`with_actuator_lag`] and [`augmented`], from a model that was
/// validated itself), so a failure is a defect of this module, not of the user's car.
fn built(s: Result<StateSpace, rideheight_control::ModelError>) -> StateSpace {
    s.unwrap_or_else(|e| panic!("the half-car module built an inconsistent model: {e}"))
}
