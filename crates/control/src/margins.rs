//! Stability margins of a loop broken at one actuator, the others closed ("loop at a time").
//!
//! A loop `L` (negative-feedback convention: the nominal closed loop is `1 + L = 0`, assumed
//! asymptotically stable) is given in state space, continuous (`L(s)`, `s = jω`) or discrete
//! with period `h` (`L(z)`, `z = e^{jωh}`, `ω` up to the Nyquist rate `π/h`). Its frequency
//! response is evaluated on a log grid with crossings refined by bisection; from it:
//!
//! - **gain margins**: the loop gain may be scaled by `k ∈ (k_low, k_high)` before a Nyquist
//!   crossing of the real axis at `−1/k` changes the encirclement count; `k* = −1/L(jω)` at
//!   every `ω` where `Im L = 0`, `Re L < 0` (the frequency ends included). For an open-loop
//!   unstable plant `k_low > 0` matters as much as `k_high`: too little gain loses the car.
//! - **phase margin**: at each gain crossover `|L| = 1` the phase rotation `arg(−L)` that
//!   would put `L` on `−1`; the smallest in magnitude.
//! - **delay margin**: the smallest extra loop delay `T = (arg(−L) mod 2π)/ω_c` over the gain
//!   crossovers (an extra delay only adds phase lag).
//! - **disk margin** (Seiler, Packard & Gahinet, "An introduction to disk margins", IEEE
//!   Control Systems 40(5), 2020, the symmetric case σ = 0): `α = 1/‖S − ½‖∞` with
//!   `S = 1/(1 + L)`; the loop tolerates simultaneous gain changes within
//!   `[(2 − α)/(2 + α), (2 + α)/(2 − α)]` and phase changes within `±2·atan(α/2)`.

use crate::{ControlError, Mat};
use rideheight_equations::nalgebra::{Complex, DMatrix};
use serde::Serialize;

/// A single-input single-output loop `L = c·(λI − A)⁻¹·b + d`.
#[derive(Clone, Debug)]
pub struct Loop {
    /// State matrix.
    pub a: Mat,
    /// Input column (n×1).
    pub b: Mat,
    /// Output row (1×n).
    pub c: Mat,
    /// Feedthrough.
    pub d: f64,
    /// `None`: continuous; `Some(h)`: discrete with period `h`.
    pub h: Option<f64>,
}

impl Loop {
    /// `L` at angular frequency `ω` (rad/s).
    pub fn response(&self, omega: f64) -> Complex<f64> {
        let n = self.a.nrows();
        let lambda = match self.h {
            None => Complex::new(0.0, omega),
            Some(h) => Complex::new((omega * h).cos(), (omega * h).sin()),
        };
        let m = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
            let v = Complex::new(-self.a[(i, j)], 0.0);
            if i == j { v + lambda } else { v }
        });
        let rhs = DMatrix::<Complex<f64>>::from_fn(n, 1, |i, _| Complex::new(self.b[(i, 0)], 0.0));
        let x = m.lu().solve(&rhs);
        let mut s = Complex::new(self.d, 0.0);
        match x {
            Some(x) => {
                for i in 0..n {
                    s += x[(i, 0)] * self.c[(0, i)];
                }
                s
            }
            None => Complex::new(f64::INFINITY, 0.0),
        }
    }
}

/// The margins of one loop (module docs). Factors, not dB, with the dB values alongside.
#[derive(Clone, Debug, Serialize)]
pub struct Margins {
    /// Largest gain factor `k_high > 1` keeping the loop stable (`inf` if none limits it).
    pub gain_high: f64,
    /// Smallest gain factor `k_low < 1` keeping the loop stable (0 if gain can go to zero,
    /// i.e. the open loop is stable at that channel).
    pub gain_low: f64,
    /// `20·log10(gain_high)`.
    pub gain_high_db: f64,
    /// `20·log10(gain_low)` (−inf when 0).
    pub gain_low_db: f64,
    /// Phase margin (degrees; `inf` if `|L|` never crosses 1).
    pub phase_deg: f64,
    /// Frequency of the crossover that sets the phase margin (Hz; NaN if none).
    pub phase_crossover_hz: f64,
    /// Delay margin (s; `inf` if no crossover).
    pub delay: f64,
    /// Disk margin α.
    pub disk_alpha: f64,
    /// Gain interval the disk margin guarantees (factors).
    pub disk_gain: (f64, f64),
    /// Phase the disk margin guarantees (± degrees).
    pub disk_phase_deg: f64,
    /// Frequency where `|S − ½|` peaks (Hz).
    pub disk_frequency_hz: f64,
}

fn arg_neg(l: Complex<f64>) -> f64 {
    (-l).arg()
}

fn bisect(f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let mut flo = f(lo);
    for _ in 0..60 {
        let mid = (lo * hi).sqrt();
        let fm = f(mid);
        if (fm > 0.0) == (flo > 0.0) {
            lo = mid;
            flo = fm;
        } else {
            hi = mid;
        }
        if hi / lo - 1.0 < 1e-13 {
            break;
        }
    }
    (lo * hi).sqrt()
}

/// Margins of `l` on `points` log-spaced frequencies from `f_min` Hz to `f_max` Hz (for a
/// discrete loop `f_max` is capped at the Nyquist frequency, which is included).
pub fn margins(l: &Loop, f_min: f64, f_max: f64, points: usize) -> Result<Margins, ControlError> {
    if !(f_min > 0.0 && f_max > f_min && points >= 2) {
        return Err(ControlError::Invalid {
            what: "frequency grid".into(),
            value: format!("{f_min} .. {f_max} Hz, {points} points"),
            allowed: "0 < f_min < f_max, at least 2 points".into(),
        });
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let w_max = match l.h {
        Some(h) => (f_max * two_pi).min(std::f64::consts::PI / h),
        None => f_max * two_pi,
    };
    let w_min = f_min * two_pi;
    let ratio = (w_max / w_min).powf(1.0 / (points - 1) as f64);
    let ws: Vec<f64> = (0..points)
        .map(|i| {
            if i + 1 == points {
                w_max
            } else {
                w_min * ratio.powi(i as i32)
            }
        })
        .collect();
    let ls: Vec<Complex<f64>> = ws.iter().map(|&w| l.response(w)).collect();
    // Gain-margin candidates: real-axis crossings on the negative side, and the ends.
    let mut k_high = f64::INFINITY;
    let mut k_low = 0.0f64;
    let mut consider = |lv: Complex<f64>| {
        if lv.re < 0.0 {
            let k = -1.0 / lv.re;
            if k > 1.0 {
                k_high = k_high.min(k);
            } else if k < 1.0 {
                k_low = k_low.max(k);
            }
        }
    };
    // ω → 0 and (discrete) the Nyquist frequency give real values.
    consider(Complex::new(l.response(0.0).re, 0.0));
    if l.h.is_some() {
        consider(Complex::new(ls[points - 1].re, 0.0));
    }
    let im = |w: f64| l.response(w).im;
    let mag = |w: f64| l.response(w).norm() - 1.0;
    let mut phase = f64::INFINITY;
    let mut phase_hz = f64::NAN;
    let mut delay = f64::INFINITY;
    let mut disk_peak = 0.0f64;
    let mut disk_w = ws[0];
    for i in 0..points {
        let s = Complex::new(1.0, 0.0) / (Complex::new(1.0, 0.0) + ls[i]) - Complex::new(0.5, 0.0);
        if s.norm() > disk_peak {
            disk_peak = s.norm();
            disk_w = ws[i];
        }
        if i + 1 == points {
            break;
        }
        let (a, b) = (ls[i], ls[i + 1]);
        if (a.im > 0.0) != (b.im > 0.0) {
            let w = bisect(&im, ws[i], ws[i + 1]);
            consider(l.response(w));
        }
        if (a.norm() > 1.0) != (b.norm() > 1.0) {
            let w = bisect(&mag, ws[i], ws[i + 1]);
            let phi = arg_neg(l.response(w));
            if phi.abs() < phase.abs() {
                phase = phi.abs();
                phase_hz = w / two_pi;
            }
            let lag = phi.rem_euclid(two_pi);
            delay = delay.min(lag / w);
        }
    }
    let alpha = if disk_peak > 0.0 {
        1.0 / disk_peak
    } else {
        f64::INFINITY
    };
    let disk_gain = if alpha < 2.0 {
        ((2.0 - alpha) / (2.0 + alpha), (2.0 + alpha) / (2.0 - alpha))
    } else {
        (0.0, f64::INFINITY)
    };
    Ok(Margins {
        gain_high: k_high,
        gain_low: k_low,
        gain_high_db: 20.0 * k_high.log10(),
        gain_low_db: 20.0 * k_low.log10(),
        phase_deg: phase.to_degrees(),
        phase_crossover_hz: phase_hz,
        delay,
        disk_alpha: alpha,
        disk_gain,
        disk_phase_deg: (2.0 * (alpha / 2.0).atan()).to_degrees(),
        disk_frequency_hz: disk_w / two_pi,
    })
}

/// The loop of continuous state feedback `u = −K·x` on `x' = A·x + B·u`, broken at input `i`:
/// `L = k_i·(sI − A + B·(I − e_ie_iᵀ)·K)⁻¹·b_i`.
pub fn state_feedback_loop(a: &Mat, b: &Mat, k: &Mat, i: usize) -> Loop {
    let mut bk = b.clone();
    bk.column_mut(i).fill(0.0);
    Loop {
        a: a - bk * k,
        b: b.columns(i, 1).into_owned(),
        c: k.rows(i, 1).into_owned(),
        d: 0.0,
        h: None,
    }
}

/// A discrete controller `ξ⁺ = A_k·ξ + B_k·y`, `u = C_k·ξ + D_k·y`.
#[derive(Clone, Debug)]
pub struct DiscreteController {
    /// `A_k`.
    pub a: Mat,
    /// `B_k`.
    pub b: Mat,
    /// `C_k`.
    pub c: Mat,
    /// `D_k`.
    pub d: Mat,
}

impl DiscreteController {
    /// The steady-state LQG controller in the operation order of the embedded controller
    /// (measurement update, `u = −K·x̂_{k|k}`, time update with that `u`), with state
    /// `ξ = x̂_{k|k−1}`: `A_k = (Φ − ΓK)(I − LC)`, `B_k = (Φ − ΓK)L`, `C_k = −K(I − LC)`,
    /// `D_k = −KL`.
    pub fn lqg(phi: &Mat, gamma: &Mat, c: &Mat, k: &Mat, l: &Mat) -> Self {
        let n = phi.nrows();
        let ilc = Mat::identity(n, n) - l * c;
        let acl = phi - gamma * k;
        Self {
            a: &acl * &ilc,
            b: &acl * l,
            c: -(k * &ilc),
            d: -(k * l),
        }
    }
}

/// The closed loop of a discrete plant `z⁺ = Φ·z + Γ·u_p`, `y = C·z` with a controller, where
/// the plant input is the controller's output except at actuator `broken` (if any), which is
/// driven by an external `v`. Returns `(A_cl, b_v, c_u)` with state `[z; ξ]`; `c_u` reads the
/// controller's command for actuator `broken` (or actuator 0 when none is broken).
fn interconnect(phi: &Mat, gamma: &Mat, c: &Mat, k: &DiscreteController, broken: Option<usize>) -> (Mat, Mat, Mat) {
    let (nz, nk, m) = (phi.nrows(), k.a.nrows(), gamma.ncols());
    let mut sel = Mat::identity(m, m);
    if let Some(i) = broken {
        sel[(i, i)] = 0.0;
    }
    let gs = gamma * &sel;
    let mut a = Mat::zeros(nz + nk, nz + nk);
    a.view_mut((0, 0), (nz, nz)).copy_from(&(phi + &gs * &k.d * c));
    a.view_mut((0, nz), (nz, nk)).copy_from(&(&gs * &k.c));
    a.view_mut((nz, 0), (nk, nz)).copy_from(&(&k.b * c));
    a.view_mut((nz, nz), (nk, nk)).copy_from(&k.a);
    let i = broken.unwrap_or(0);
    let mut bv = Mat::zeros(nz + nk, 1);
    bv.view_mut((0, 0), (nz, 1)).copy_from(&gamma.column(i));
    let mut cu = Mat::zeros(1, nz + nk);
    cu.view_mut((0, 0), (1, nz)).copy_from(&(k.d.row(i) * c));
    cu.view_mut((0, nz), (1, nk)).copy_from(&k.c.row(i));
    (a, bv, cu)
}

/// The closed-loop state matrix of a discrete plant with a discrete controller (all loops
/// closed): its spectral radius decides stability, also for a plant that differs from the
/// one the controller was designed for.
pub fn closed_loop(phi: &Mat, gamma: &Mat, c: &Mat, k: &DiscreteController) -> Mat {
    interconnect(phi, gamma, c, k, None).0
}

/// The loop of a discrete plant and controller broken at actuator `i`:
/// `L = −(controller command i)/(plant input i)`, the other actuators closed.
pub fn discrete_loop(phi: &Mat, gamma: &Mat, c: &Mat, k: &DiscreteController, i: usize, h: f64) -> Loop {
    let (a, b, cu) = interconnect(phi, gamma, c, k, Some(i));
    Loop {
        a,
        b,
        c: -cu,
        d: 0.0,
        h: Some(h),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_one_step_delay_loop_has_its_closed_form_margins() {
        // L(z) = 0.5/z: closed loop z + 0.5 = 0, stable for gains below 2; |L| = 0.5 < 1, so no
        // phase crossover; |S − ½| peaks at z = −1: |1/(1 − 0.5) − ½| = 1.5, α = 2/3.
        let l = Loop {
            a: Mat::zeros(1, 1),
            b: Mat::from_element(1, 1, 1.0),
            c: Mat::from_element(1, 1, 0.5),
            d: 0.0,
            h: Some(0.01),
        };
        let m = margins(&l, 0.01, 1e4, 400).unwrap();
        assert!((m.gain_high - 2.0).abs() < 1e-12, "{}", m.gain_high);
        assert_eq!(m.gain_low, 0.0);
        assert!(m.phase_deg.is_infinite());
        assert!((m.disk_alpha - 2.0 / 3.0).abs() < 1e-12, "{}", m.disk_alpha);
        assert!((m.disk_frequency_hz - 50.0).abs() < 1e-9);
    }

    #[test]
    fn an_integrator_loop_has_its_closed_form_phase_and_delay_margins() {
        // L(s) = 2/s: crossover at ω = 2, phase −90°: PM = 90°, delay margin (π/2)/2.
        let l = Loop {
            a: Mat::zeros(1, 1),
            b: Mat::from_element(1, 1, 1.0),
            c: Mat::from_element(1, 1, 2.0),
            d: 0.0,
            h: None,
        };
        let m = margins(&l, 1e-3, 1e3, 500).unwrap();
        assert!((m.phase_deg - 90.0).abs() < 1e-9, "{}", m.phase_deg);
        assert!((m.delay - std::f64::consts::FRAC_PI_4).abs() < 1e-10, "{}", m.delay);
        assert!((m.phase_crossover_hz - 1.0 / std::f64::consts::PI).abs() < 1e-10);
        assert!(m.gain_high.is_infinite());
    }
}
