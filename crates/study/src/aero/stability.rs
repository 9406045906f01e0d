//! Stability against speed: the eigenvalues of the car linearised at its trim at each speed
//! ([`rideheight_vehicle::aero::linearise`], with the aero lag as states), for the passive car
//! and for the active car with fixed gains (an LQR designed at one speed), and the speeds at
//! which the car loses stability:
//!
//! - **divergence**: a real eigenvalue crosses zero (static stability lost, `det A = 0`);
//! - **Hopf (flutter)**: a complex pair crosses the imaginary axis, with its frequency and mode
//!   shape (heave and pitch participation from the eigenvector's named states `x3`, `x7`).
//!
//! # Method
//!
//! Eigenvalues from the real Schur form ([`rideheight_equations::eigenvalues`]). A crossing is
//! located between two grid speeds where the largest real part of the real eigenvalues (or of
//! the complex ones) changes sign, then bisected on that largest real part to 1e-9 relative
//! in speed, with the trim continued to each trial speed. The crossing eigenvector comes from
//! inverse iteration in complex arithmetic, `(A − λ̃I)·v_{k+1} = v_k`, `λ̃` the eigenvalue
//! perturbed by 1e-10·|λ| (G. H. Golub and C. F. Van Loan, *Matrix Computations*, 4th ed.,
//! 2013, §7.6.1). An eigenvalue that is not finite, or an eigenvector whose residual
//! `‖(A − λI)v‖/(‖A‖·‖v‖)` exceeds 1e-8, is an error ([`AeroStudyError::Unresolved`]).
//!
//! # The active car
//!
//! Full-state LQR (`u = −F1·x` on the deviation from the trim of the current speed) designed at
//! one speed on the quasi-steady model (the downforce follows the ride height at once: a
//! controller does not measure the lagged downforce), with Bryson's weights on the c.p. ride
//! height, the pitch and the actuator forces ([`rideheight_control::Weights::bryson`]). The same
//! gains, matched to the states by name (zero on `D_f`, `D_r`), act at every speed.

use super::AeroStudyError;
use super::platform::{Platform, continue_on};
use super::trim::TrimSweep;
type Complex64 = rideheight_equations::nalgebra::Complex<f64>;
use rideheight_control::{Mat, StateSpace, Weights, design_lqr_feedforward};
use rideheight_equations::nalgebra::DMatrix;
use rideheight_vehicle::aero::GroundEffectCar;
use rideheight_vehicle::aero::linearise::linearise;
use rideheight_vehicle::aero::trim::Trim;
use rideheight_vehicle::halfcar::road_filter;
use serde::Serialize;

/// The eigenvalues at one speed.
#[derive(Clone, Debug, Serialize)]
pub struct SpeedEigenvalues {
    /// Speed (m/s).
    pub speed: f64,
    /// Eigenvalues `[re (1/s), im (rad/s)]`.
    pub eigenvalues: Vec<[f64; 2]>,
    /// Largest real part (1/s).
    pub spectral_abscissa: f64,
}

/// The shape of a mode from its eigenvector.
#[derive(Clone, Debug, Serialize)]
pub struct ModeShape {
    /// Share of heave in the chassis motion, `|z|²/(|z|² + |θ·l/2|²)` (z = `x3`, θ = `x7`,
    /// `l` the wheelbase: pitch measured as the motion it gives at the axles).
    pub heave: f64,
    /// Share of pitch, `1 − heave` (on the full car `|θ·l/2|²` over the sum with roll).
    pub pitch: f64,
    /// Share of roll on the full car, `|φ·t/2|²/(|z|² + |θ·l/2|² + |φ·t/2|²)` (`t` the mean
    /// track: roll measured as the motion it gives at the corners); absent on the half-car.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roll: Option<f64>,
    /// Phase of pitch relative to heave (rad).
    pub pitch_phase: f64,
    /// The mode's name: "heave", "pitch" or "roll" (share ≥ 0.75), else "coupled heave-pitch"
    /// (or "coupled" on the full car when roll takes more than a quarter).
    pub name: String,
    /// Every state's eigenvector magnitude (normalized to the largest 1), by name.
    pub states: Vec<(String, f64)>,
}

/// A loss of stability.
#[derive(Clone, Debug, Serialize)]
pub struct Crossing {
    /// Speed (m/s).
    pub speed: f64,
    /// Frequency of the crossing eigenvalue (Hz; 0 for divergence).
    pub frequency: f64,
    /// The crossing eigenvalue `[re, im]` at that speed.
    pub eigenvalue: [f64; 2],
    /// Its mode shape.
    pub mode: ModeShape,
}

/// Stability of one configuration (passive or active) over speed.
#[derive(Clone, Debug, Serialize)]
pub struct StabilityCurve {
    /// "passive" or the active design's label.
    pub label: String,
    /// Per speed.
    pub speeds: Vec<SpeedEigenvalues>,
    /// First divergence crossing (stable below, unstable above), if in range.
    pub divergence: Option<Crossing>,
    /// First Hopf crossing, if in range.
    pub hopf: Option<Crossing>,
    /// Whether the car is already unstable at the lowest speed.
    pub unstable_at_lowest_speed: bool,
}

impl StabilityCurve {
    /// The divergence speed (m/s), if any.
    pub fn divergence_speed(&self) -> Option<f64> {
        self.divergence.as_ref().map(|c| c.speed)
    }
    /// The Hopf speed (m/s), if any.
    pub fn hopf_speed(&self) -> Option<f64> {
        self.hopf.as_ref().map(|c| c.speed)
    }
    /// The Hopf frequency (Hz), if any.
    pub fn hopf_frequency(&self) -> Option<f64> {
        self.hopf.as_ref().map(|c| c.frequency)
    }
}

/// A fixed-gain design: `u = −F·x`, gains by state name.
#[derive(Clone, Debug, Serialize)]
pub struct FixedGains {
    /// Speed it was designed at (m/s).
    pub design_speed: f64,
    /// State names of the columns.
    pub states: Vec<String>,
    /// Gains, one row per input (N per state unit).
    pub gains: Vec<Vec<f64>>,
    /// Acceptable c.p. ride height, pitch and force of Bryson's rule (m, rad, N).
    pub bryson: [f64; 3],
}

impl FixedGains {
    /// The gain matrix over the states of `sys` (zero on states the design did not have).
    pub fn over(&self, sys: &StateSpace) -> Mat {
        let mut f = Mat::zeros(self.gains.len(), sys.n());
        for (j, s) in sys.states.iter().enumerate() {
            if let Some(k) = self.states.iter().position(|n| *n == s.name) {
                for i in 0..self.gains.len() {
                    f[(i, j)] = self.gains[i][k];
                }
            }
        }
        f
    }
}

/// Default Bryson limits: 2 mm at the c.p., 0.1° of pitch, 3 kN per actuator.
pub const DEFAULT_BRYSON: [f64; 3] = [2e-3, 0.1 * std::f64::consts::PI / 180.0, 3e3];

/// The LQR of the module docs, designed at the trim `t` on the quasi-steady model.
pub fn design_fixed(car: &GroundEffectCar, t: &Trim, bryson: [f64; 3]) -> Result<FixedGains, AeroStudyError> {
    design_at(car, t, bryson, DesignModel::QuasiSteady)
}

/// Which linear model a design sees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DesignModel {
    /// The downforce follows the ride heights at once (no lag states; the gains are zero on
    /// `D_f`, `D_r`): what a controller measuring ride heights, rates and forces can apply.
    QuasiSteady,
    /// The model with the aero lag as states: the gains feed back the lagged downforce too,
    /// which an estimator would have to supply.
    Lagged,
}

/// The LQR of the module docs at trim `t` on the model `model`.
pub fn design_at(
    car: &GroundEffectCar,
    t: &Trim,
    bryson: [f64; 3],
    model: DesignModel,
) -> Result<FixedGains, AeroStudyError> {
    let lin = linearise(car, t, model == DesignModel::Lagged);
    let w = Weights::bryson(&[bryson[0], bryson[1]], &[bryson[2], bryson[2]])?;
    let reg = design_lqr_feedforward(&lin.sys, &road_filter(&car.car), &w)?;
    Ok(FixedGains {
        design_speed: t.speed,
        states: lin.sys.states.iter().map(|s| s.name.clone()).collect(),
        gains: (0..reg.f1.nrows())
            .map(|i| reg.f1.row(i).iter().copied().collect())
            .collect(),
        bryson,
    })
}

/// The system matrix at trim `t`: passive (`gains = None`) or with `u = −F·x`.
pub fn system_matrix(car: &GroundEffectCar, t: &Trim, gains: Option<&FixedGains>) -> (Mat, StateSpace) {
    let lin = linearise(car, t, true);
    closed(lin.sys, gains)
}

/// `A` or `A − B·F` of a linear model.
fn closed(sys: StateSpace, gains: Option<&FixedGains>) -> (Mat, StateSpace) {
    let a = match gains {
        Some(g) => &sys.a - &sys.b * g.over(&sys),
        None => sys.a.clone(),
    };
    (a, sys)
}

/// [`system_matrix`] on either car ([`Platform`]), with the aero lag as states.
pub fn system_matrix_of<P: Platform>(
    car: &P,
    t: &P::Trim,
    gains: Option<&FixedGains>,
) -> Result<(Mat, StateSpace), AeroStudyError> {
    Ok(closed(car.linear(t, true)?, gains))
}

fn eig(a: &Mat, speed: f64) -> Result<Vec<[f64; 2]>, AeroStudyError> {
    let e = rideheight_equations::eigenvalues(a)?;
    if e.iter().any(|x| !x.0.is_finite() || !x.1.is_finite()) {
        return Err(AeroStudyError::Unresolved(format!(
            "an eigenvalue of the linearised car at {speed:.3} m/s is not finite"
        )));
    }
    Ok(e.into_iter().map(|x| [x.0, x.1]).collect())
}

fn is_real(e: &[f64; 2]) -> bool {
    e[1].abs() <= 1e-9 * e[0].hypot(e[1]).max(1.0)
}

/// Largest real part of the real eigenvalues (`real = true`) or of the complex ones.
fn abscissa(e: &[[f64; 2]], real: bool) -> f64 {
    e.iter()
        .filter(|x| is_real(x) == real)
        .map(|x| x[0])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The eigenvector of `a` for `lam` by inverse iteration, and its mode shape (the half-car's
/// heave `x3` and pitch `x7`).
pub fn mode_shape(a: &Mat, sys: &StateSpace, lam: [f64; 2], wheelbase: f64) -> Result<ModeShape, AeroStudyError> {
    mode_shape_of(a, sys, lam, ("x3", "x7", wheelbase), None)
}

/// [`mode_shape`] with the heave and pitch states named and the wheelbase given
/// (`(heave, pitch, l)`), and on the full car the roll state and the track (`(roll, t)`).
pub fn mode_shape_of(
    a: &Mat,
    sys: &StateSpace,
    lam: [f64; 2],
    (heave_state, pitch_state, wheelbase): (&str, &str, f64),
    roll_state: Option<(&str, f64)>,
) -> Result<ModeShape, AeroStudyError> {
    let n = a.nrows();
    let l = Complex64::new(lam[0], lam[1]);
    let shift = l + Complex64::new(1e-10, 1e-10) * l.norm().max(1.0);
    let ac = DMatrix::<Complex64>::from_fn(n, n, |i, j| Complex64::new(a[(i, j)], 0.0));
    let m = &ac - DMatrix::<Complex64>::identity(n, n) * shift;
    let lu = m.lu();
    let mut v = rideheight_equations::nalgebra::DVector::<Complex64>::from_fn(n, |i, _| {
        Complex64::new(1.0 + 0.1 * i as f64, 0.3 - 0.05 * i as f64)
    });
    for _ in 0..4 {
        v = lu.solve(&v).ok_or_else(|| {
            AeroStudyError::Unresolved("the inverse iteration for a mode shape met a singular matrix".into())
        })?;
        let nv = v.norm();
        v /= Complex64::new(nv, 0.0);
    }
    let res = (&ac * &v - &v * l).norm() / (a.norm().max(1e-300) * v.norm());
    if !(res <= 1e-8) {
        return Err(AeroStudyError::Unresolved(format!(
            "the eigenvector of λ = {:.6} {:+.6}i is not resolved (relative residual {res:.1e})",
            lam[0], lam[1]
        )));
    }
    let z = v[sys.state_index(heave_state)?];
    let th = v[sys.state_index(pitch_state)?] * (wheelbase / 2.0);
    let (hz, hp) = (z.norm_sqr(), th.norm_sqr());
    let roll = match roll_state {
        Some((name, track)) => Some((v[sys.state_index(name)?] * (track / 2.0)).norm_sqr()),
        None => None,
    };
    let heave = hz / (hz + hp + roll.unwrap_or(0.0)).max(1e-300);
    let (pitch, roll) = match roll {
        Some(hr) => {
            let sum = (hz + hp + hr).max(1e-300);
            (hp / sum, Some(hr / sum))
        }
        None => (1.0 - heave, None),
    };
    let vmax = v.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let name = match roll {
        Some(r) if r >= 0.75 => "roll",
        Some(r) if r > 0.25 => "coupled",
        Some(_) if pitch >= 0.75 => "pitch",
        _ if heave >= 0.75 => "heave",
        _ if heave <= 0.25 => "pitch",
        _ => "coupled heave-pitch",
    };
    Ok(ModeShape {
        heave,
        pitch,
        roll,
        pitch_phase: (th / z).arg(),
        name: name.into(),
        states: sys
            .states
            .iter()
            .zip(v.iter())
            .map(|(s, c)| (s.name.clone(), c.norm() / vmax))
            .collect(),
    })
}

/// Stability of the passive car (`gains = None`) or of fixed gains over the trims of `sweep`
/// (module docs).
pub fn stability_curve(
    car: &GroundEffectCar,
    sweep: &TrimSweep,
    gains: Option<&FixedGains>,
    label: &str,
) -> Result<StabilityCurve, AeroStudyError> {
    stability_curve_with(car, sweep, &|_| gains.cloned(), label)
}

/// [`stability_curve`] with gains that depend on speed (`gains(V)`; `None`: passive), as a
/// schedule's ([`super::schedule`]).
pub fn stability_curve_with(
    car: &GroundEffectCar,
    sweep: &TrimSweep,
    gains: &dyn Fn(f64) -> Option<FixedGains>,
    label: &str,
) -> Result<StabilityCurve, AeroStudyError> {
    let trims: Vec<&Trim> = sweep.points.iter().map(|p| &p.trim).collect();
    stability_over(car, &trims, gains, label)
}

/// The stability curve (module docs) over `trims` (in speed order) on either car
/// ([`Platform`]).
pub fn stability_over<P: Platform>(
    car: &P,
    trims: &[&P::Trim],
    gains: &dyn Fn(f64) -> Option<FixedGains>,
    label: &str,
) -> Result<StabilityCurve, AeroStudyError> {
    let matrix = |t: &P::Trim| system_matrix_of(car, t, gains(P::speed(t)).as_ref());
    stability_by(car, trims, &matrix, label)
}

/// The closed loop's system matrix at a trim, and the car's linear model there (whose states
/// lead the matrix's; a dynamic controller's states follow them).
pub type LoopMatrix<'a, T> = dyn Fn(&T) -> Result<(Mat, StateSpace), AeroStudyError> + 'a;

/// [`stability_curve`] for any loop on the half-car: `matrix(trim)` gives the closed loop's
/// system matrix at each trim (a dynamic controller's states after the car's), e.g. an LQG's
/// ([`super::lqg`]).
pub fn stability_curve_by(
    car: &GroundEffectCar,
    sweep: &TrimSweep,
    matrix: &LoopMatrix<Trim>,
    label: &str,
) -> Result<StabilityCurve, AeroStudyError> {
    let trims: Vec<&Trim> = sweep.points.iter().map(|p| &p.trim).collect();
    stability_by(car, &trims, matrix, label)
}

/// The stability curve (module docs) of the loop `matrix` over `trims` (in speed order) on
/// either car.
pub fn stability_by<P: Platform>(
    car: &P,
    trims: &[&P::Trim],
    matrix: &LoopMatrix<P::Trim>,
    label: &str,
) -> Result<StabilityCurve, AeroStudyError> {
    let mut speeds = Vec::with_capacity(trims.len());
    let mut divergence = None;
    let mut hopf = None;
    let mut prev: Option<(&P::Trim, Vec<[f64; 2]>)> = None;
    for &t in trims {
        let v = P::speed(t);
        let (a, _) = matrix(t)?;
        let e = eig(&a, v)?;
        let alpha = e.iter().map(|x| x[0]).fold(f64::NEG_INFINITY, f64::max);
        if let Some((pt, pe)) = &prev {
            for real in [true, false] {
                let slot = if real { &mut divergence } else { &mut hopf };
                if slot.is_none() && abscissa(pe, real) < 0.0 && abscissa(&e, real) >= 0.0 {
                    *slot = Some(locate(car, pt, v, matrix, real)?);
                }
            }
        }
        speeds.push(SpeedEigenvalues {
            speed: v,
            eigenvalues: e.clone(),
            spectral_abscissa: alpha,
        });
        prev = Some((t, e));
    }
    let unstable_at_lowest_speed = speeds.first().is_some_and(|s| s.spectral_abscissa >= 0.0);
    Ok(StabilityCurve {
        label: label.into(),
        speeds,
        divergence,
        hopf,
        unstable_at_lowest_speed,
    })
}

/// Bisects the crossing of real (`real`) or complex eigenvalues between trim `a` and `hi`.
fn locate<P: Platform>(
    car: &P,
    a: &P::Trim,
    hi: f64,
    matrix: &LoopMatrix<P::Trim>,
    real: bool,
) -> Result<Crossing, AeroStudyError> {
    let (mut lo, mut hi) = (a.clone(), hi);
    let mut at_hi: Option<P::Trim> = None;
    while hi - P::speed(&lo) > 1e-9 * hi {
        let mid = 0.5 * (P::speed(&lo) + hi);
        let t = continue_on(car, &lo, mid)?;
        let (m, _) = matrix(&t)?;
        if abscissa(&eig(&m, mid)?, real) < 0.0 {
            lo = t;
        } else {
            hi = mid;
            at_hi = Some(t);
        }
    }
    let t = match at_hi {
        Some(t) => t,
        None => continue_on(car, &lo, hi)?,
    };
    let v = P::speed(&t);
    let (m, sys) = matrix(&t)?;
    let e = eig(&m, v)?;
    let lam = e
        .iter()
        .filter(|x| is_real(x) == real && (real || x[1] > 0.0))
        .max_by(|x, y| x[0].total_cmp(&y[0]))
        .copied()
        .ok_or_else(|| AeroStudyError::Unresolved("no crossing eigenvalue at the bisected speed".into()))?;
    let mode = car.mode(&m, &sys, lam)?;
    Ok(Crossing {
        speed: 0.5 * (P::speed(&lo) + hi),
        frequency: if real {
            0.0
        } else {
            lam[1] / (2.0 * std::f64::consts::PI)
        },
        eigenvalue: lam,
        mode,
    })
}
