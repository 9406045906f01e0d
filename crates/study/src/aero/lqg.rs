//! LQG at trim: the regulator on the lagged model, which feeds back the lagged downforce
//! `D_f`, `D_r`, with a steady-state Kalman filter that estimates them (and every other
//! state, and the road) from race sensors; fixed at one speed or scheduled on speed.
//!
//! # The design at one trim
//!
//! The car linearised at its trim with the aero lag as states
//! ([`rideheight_vehicle::aero::linearise`], `x' = A·x + B·u + E·w + E_rate·ẇ`), the road
//! under the axles coloured, as the estimator's disturbance model: `x_r' = A_r·x_r + G_r·r`,
//! `w = R·x_r` (the [`Disturbances`] of `rideheight lqg`: the paper's first-order filter at
//! 1 cm RMS, independent tracks, the same realisation at every speed so that designs at two
//! speeds describe the same states), and a white force disturbance at each axle (entering
//! where the actuator forces act on the masses). On `z = [x; x_r]`:
//!
//! ```text
//! z' = A_z·z + B_z·u + G_z·ν,   A_z = [[A, E·R + E_rate·R·A_r], [0, A_r]],  B_z = [B; 0]
//! y  = C_z·z + D·u + v,          C_z = [C_y, 0]   (sensor rows, rideheight_vehicle::sensors)
//! ```
//!
//! - Regulator: `u = −K·ẑ`, `K = [F1, F2]` from (27)–(28) on the lagged model and the road
//!   model ([`rideheight_control::design_lqr_feedforward_model`], Bryson's weights).
//! - Filter: the continuous steady-state Kalman filter of `(A_z, C_z)` with process noise
//!   `G_z·W·G_zᵀ` and measurement noise `V = diag(σ_i²·h_s)`, `σ_i` the car's sensor noise per
//!   sample and `h_s` = [`SENSOR_SAMPLE`] (a sensor read at 1 kHz as white noise of that
//!   intensity) ([`rideheight_control::kalman::kalman_continuous`]).
//! - Controller: `ẑ' = A_c·ẑ + L·y`, `u = −K·ẑ`, `A_c = A_z − B_z·K − L·C_z + L·D·K`.
//!
//! # The loop at another speed
//!
//! The controller (fixed, or scheduled: `A_c`, `L`, `K` interpolated linearly in speed element
//! by element between design speeds and held beyond them — the observer form keeps the
//! controller's states the estimated car and road states at every speed, so that the
//! interpolation is between controllers of the same states; Rugh & Shamma 2000, §3) on the car
//! linearised at that speed's trim (`A_v`, `B_v`, sensor rows `C_v`, `D_v`):
//!
//! ```text
//! [x; ẑ]' = [[A_v, −B_v·K], [L·C_v, A_c − L·D_v·K]]·[x; ẑ]
//! ```
//!
//! At the design speed its eigenvalues are those of `A − B·F1` and of the filter `A_z − L·C_z`
//! with the road's own (separation principle; tested).

use super::AeroStudyError;
use super::schedule::{at_design_speeds, bracket};
use super::stability::{LoopMatrix, StabilityCurve, stability_curve_by};
use super::trim::TrimSweep;
use crate::digital::Disturbances;
use rideheight_control::kalman::{detectability, kalman_continuous};
use rideheight_control::{Mat, StateSpace, Weights, design_lqr_feedforward_model};
use rideheight_vehicle::aero::GroundEffectCar;
use rideheight_vehicle::aero::linearise::{ACTUATOR_STATES, linearise};
use rideheight_vehicle::aero::trim::Trim;
use rideheight_vehicle::sensors::{Sensor, parse_set, rows};
use serde::Serialize;

/// The sample period whose per-sample sensor noise is taken as white noise (s).
pub const SENSOR_SAMPLE: f64 = 1e-3;

/// The default sensor set: ride-height lasers, pitch gyro, accelerometers and strokes.
pub const DEFAULT_SENSORS: &str = "lasers,gyro,accels,strokes";

/// An LQG designed at one trim (module docs).
#[derive(Clone, Debug, Serialize)]
pub struct AeroLqg {
    /// Speed it was designed at (m/s).
    pub design_speed: f64,
    /// The sensors.
    pub sensors: Vec<Sensor>,
    /// The car's states the design model has, in order (the controller's states are these
    /// estimated, then the road model's).
    pub states: Vec<String>,
    /// `A_c` (n_z × n_z).
    #[serde(skip)]
    pub a_c: Mat,
    /// `L` (n_z × p).
    #[serde(skip)]
    pub l: Mat,
    /// `K = [F1, F2]` (m × n_z).
    #[serde(skip)]
    pub k: Mat,
    /// Largest real part of the regulator's poles `A − B·F1` (1/s; `None` for a controller
    /// interpolated between designs).
    pub regulator_abscissa: Option<f64>,
    /// Largest real part of the filter's poles `A_z − L·C_z` (1/s; `None` when interpolated).
    pub filter_abscissa: Option<f64>,
}

/// The design model on `z = [x; x_r]` (module docs): `A_z`, `B_z`, `G_z·W·G_zᵀ`, and `n`.
fn design_model(sys: &StateSpace, dist: &Disturbances) -> (Mat, Mat, Mat) {
    let rd = dist.road.dynamics();
    let (n, nr, m) = (sys.n(), rd.a.nrows(), sys.m());
    let nz = n + nr;
    let mut a = Mat::zeros(nz, nz);
    a.view_mut((0, 0), (n, n)).copy_from(&sys.a);
    a.view_mut((0, n), (n, nr))
        .copy_from(&(&sys.e * &rd.r + &sys.e_rate * &rd.r * &rd.a));
    a.view_mut((n, n), (nr, nr)).copy_from(&rd.a);
    let mut b = Mat::zeros(nz, m);
    b.view_mut((0, 0), (n, m)).copy_from(&sys.b);
    // Where a force at the axle acts on the masses: B itself, or, behind an actuator lag, the
    // lag states' columns of A (their own rows left out).
    let lagged: Vec<Option<usize>> = ACTUATOR_STATES.iter().map(|s| sys.state_index(s).ok()).collect();
    let mut b_force = Mat::zeros(nz, m);
    for i in 0..m {
        match lagged.get(i).copied().flatten() {
            Some(k) => {
                for r in 0..n {
                    if !lagged.contains(&Some(r)) {
                        b_force[(r, i)] = sys.a[(r, k)];
                    }
                }
            }
            None => b_force.view_mut((0, i), (n, 1)).copy_from(&sys.b.column(i)),
        }
    }
    let mut g_road = Mat::zeros(nz, rd.g.ncols());
    g_road
        .view_mut((0, 0), (n, rd.g.ncols()))
        .copy_from(&(&sys.e_rate * &rd.r * &rd.g));
    g_road.view_mut((n, 0), (nr, rd.g.ncols())).copy_from(&rd.g);
    let gwg = &b_force * b_force.transpose() * dist.force_intensity + &g_road * &rd.w * g_road.transpose();
    (a, b, (&gwg + gwg.transpose()) * 0.5)
}

fn abscissa(a: &Mat) -> Result<f64, AeroStudyError> {
    Ok(rideheight_equations::eigenvalues(a)?
        .iter()
        .map(|e| e.0)
        .fold(f64::NEG_INFINITY, f64::max))
}

/// The LQG of the module docs at trim `t`, with Bryson's limits `bryson` (c.p. ride height,
/// pitch, force) and the sensors `sensors`.
pub fn design(
    car: &GroundEffectCar,
    t: &Trim,
    bryson: [f64; 3],
    sensors: &[Sensor],
) -> Result<AeroLqg, AeroStudyError> {
    let p = &car.car;
    let sys = linearise(car, t, true).sys;
    let dist = Disturbances::default_for(p);
    let (a_z, b_z, gwg) = design_model(&sys, &dist);
    let rd = dist.road.dynamics();
    let w = Weights::bryson(&[bryson[0], bryson[1]], &[bryson[2], bryson[2]])?;
    let reg = design_lqr_feedforward_model(&sys, &rd.a, &rd.r, &w)?;
    let (n, nz) = (sys.n(), a_z.nrows());
    let mut k = Mat::zeros(sys.m(), nz);
    k.view_mut((0, 0), (sys.m(), n)).copy_from(&reg.f1);
    k.view_mut((0, n), (sys.m(), nz - n)).copy_from(&reg.f2);
    let sr = rows(p, &sys, sensors);
    let mut c_z = Mat::zeros(sensors.len(), nz);
    c_z.view_mut((0, 0), (sensors.len(), n)).copy_from(&sr.c);
    let v = Mat::from_diagonal(&rideheight_equations::nalgebra::DVector::from_iterator(
        sensors.len(),
        sr.sigma.iter().map(|s| s * s * SENSOR_SAMPLE),
    ));
    let det = detectability(&a_z, &c_z, -1e-9 * a_z.norm())?;
    if !det.detectable {
        return Err(AeroStudyError::Invalid {
            what: "sensors".into(),
            value: sensors.iter().map(|s| s.name()).collect::<Vec<_>>().join(","),
            allowed: format!(
                "a set that sees every mode that is not asymptotically stable (these are not seen: {})",
                rideheight_equations::mode::list(&det.unobservable)
            ),
        });
    }
    let kf = kalman_continuous(&a_z, &c_z, &gwg, &v)?;
    let a_c = &a_z - &b_z * &k - &kf.l * &c_z + &kf.l * &sr.d * &k;
    Ok(AeroLqg {
        design_speed: t.speed,
        sensors: sensors.to_vec(),
        states: sys.states.iter().map(|s| s.name.clone()).collect(),
        regulator_abscissa: Some(abscissa(&(&sys.a - &sys.b * &reg.f1))?),
        filter_abscissa: Some(abscissa(&(&a_z - &kf.l * &c_z))?),
        a_c,
        l: kf.l,
        k,
    })
}

/// The sensor set of a text (`lasers,gyro,…`), as the vehicle layer parses it.
pub fn sensors(text: &str) -> Result<Vec<Sensor>, AeroStudyError> {
    parse_set(text).map_err(|e| AeroStudyError::Invalid {
        what: "sensors".into(),
        value: text.into(),
        allowed: e.to_string(),
    })
}

impl AeroLqg {
    /// The closed loop of the module docs on the car at trim `t` (the car's states first).
    pub fn loop_matrix(&self, car: &GroundEffectCar, t: &Trim) -> Result<(Mat, StateSpace), AeroStudyError> {
        let sys = linearise(car, t, true).sys;
        let names: Vec<&str> = sys.states.iter().map(|s| s.name.as_str()).collect();
        if names != self.states.iter().map(String::as_str).collect::<Vec<_>>() {
            return Err(AeroStudyError::Unresolved(format!(
                "the car at {:.3} m/s has states {names:?}, the LQG designed at {:.3} m/s has {:?}",
                t.speed, self.design_speed, self.states
            )));
        }
        let sr = rows(&car.car, &sys, &self.sensors);
        let (n, nz) = (sys.n(), self.a_c.nrows());
        let mut a = Mat::zeros(n + nz, n + nz);
        a.view_mut((0, 0), (n, n)).copy_from(&sys.a);
        a.view_mut((0, n), (n, nz)).copy_from(&(-&sys.b * &self.k));
        a.view_mut((n, 0), (nz, n)).copy_from(&(&self.l * &sr.c));
        a.view_mut((n, n), (nz, nz))
            .copy_from(&(&self.a_c - &self.l * &sr.d * &self.k));
        Ok((a, sys))
    }
}

/// LQGs designed at a grid of speeds, interpolated in speed (module docs).
#[derive(Clone, Debug, Serialize)]
pub struct LqgSchedule {
    /// The designs, in increasing speed.
    pub points: Vec<AeroLqg>,
}

impl LqgSchedule {
    /// The design at each of `speeds` (increasing), trims by continuation from rest.
    pub fn design(
        car: &GroundEffectCar,
        speeds: &[f64],
        bryson: [f64; 3],
        sensors: &[Sensor],
    ) -> Result<Self, AeroStudyError> {
        Ok(Self {
            points: at_design_speeds(car, speeds, |t| design(car, t, bryson, sensors))?,
        })
    }

    /// The controller at speed `v`: `A_c`, `L`, `K` interpolated linearly between the
    /// neighbouring design speeds, held beyond the ends ([`bracket`]).
    pub fn at(&self, v: f64) -> AeroLqg {
        let p = &self.points;
        let (k, s) = bracket(&p.iter().map(|g| g.design_speed).collect::<Vec<_>>(), v);
        let (a, b) = (&p[k], &p[k + 1]);
        let mix = |x: &Mat, y: &Mat| x * (1.0 - s) + y * s;
        AeroLqg {
            design_speed: v,
            sensors: a.sensors.clone(),
            states: a.states.clone(),
            a_c: mix(&a.a_c, &b.a_c),
            l: mix(&a.l, &b.l),
            k: mix(&a.k, &b.k),
            regulator_abscissa: None,
            filter_abscissa: None,
        }
    }
}

/// The stability curve over the trims of `sweep` of the LQG `controller(V)` at each speed: a
/// fixed design (`|_| fixed.clone()`) or a schedule's ([`LqgSchedule::at`]).
pub fn stability_curve(
    car: &GroundEffectCar,
    sweep: &TrimSweep,
    controller: &dyn Fn(f64) -> AeroLqg,
    label: &str,
) -> Result<StabilityCurve, AeroStudyError> {
    let matrix: &LoopMatrix<Trim> = &|t: &Trim| controller(t.speed).loop_matrix(car, t);
    stability_curve_by(car, sweep, matrix, label)
}
