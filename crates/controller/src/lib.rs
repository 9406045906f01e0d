//! # rideheight-controller
//!
//! The controller that runs on the car: `#![no_std]`, no heap, no panics, sizes fixed at
//! compile time. Each [`Controller::step`] takes the sensor measurements of one sample and
//! returns the actuator force commands:
//!
//! ```text
//! x̂ ← x̂ + L·(y − C·x̂)            (measurement update, steady-state Kalman gain L)
//! u ← sat(−K·x̂)                    (control law, clipped to [u_min, u_max] per actuator)
//! x̂ ← Φ·x̂ + Γ·u                   (time update with the command actually sent)
//! ```
//!
//! The constants come from a design (`rideheight export`, or [`Gains`] built by hand) in
//! `f64`; a controller in `f32` converts them once at construction. The arithmetic is plain
//! loops in a fixed order, so the `f64` controller reproduces a design-side simulation that
//! uses the same order bit for bit.
//!
//! ```
//! use rideheight_controller::{Controller, Gains};
//! // A scalar plant x⁺ = 0.9x + 0.1u, measured directly.
//! let g = Gains::<1, 1, 1> {
//!     phi: [[0.9]], gamma: [[0.1]], c: [[1.0]], l: [[0.5]], k: [[2.0]],
//!     u_min: [-1.0], u_max: [1.0],
//! };
//! let mut ctl = Controller::<f64, 1, 1, 1>::new(&g);
//! let u = ctl.step(&[0.2]);
//! assert_eq!(u, [-0.2]); // x̂ = 0.5·0.2 = 0.1, u = −2·0.1
//! ```

#![no_std]
#![deny(missing_docs)]

pub mod schedule;

/// The arithmetic a controller needs, for `f32` and `f64`.
pub trait Real:
    Copy
    + PartialOrd
    + core::ops::Add<Output = Self>
    + core::ops::Sub<Output = Self>
    + core::ops::Mul<Output = Self>
    + core::ops::Neg<Output = Self>
{
    /// Zero.
    const ZERO: Self;
    /// From an `f64` constant.
    fn from_f64(v: f64) -> Self;
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    fn from_f64(v: f64) -> Self {
        v
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    fn from_f64(v: f64) -> Self {
        v as f32
    }
}

/// The constants of a sampled LQG controller with `N` estimator states, `M` actuators and
/// `P` measurements (row-major arrays, `f64`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains<const N: usize, const M: usize, const P: usize> {
    /// Sampled state matrix Φ (N×N).
    pub phi: [[f64; N]; N],
    /// Sampled input matrix Γ (N×M).
    pub gamma: [[f64; M]; N],
    /// Measurement matrix C (P×N).
    pub c: [[f64; N]; P],
    /// Steady-state Kalman gain L (N×P), measurement-update form.
    pub l: [[f64; P]; N],
    /// State-feedback gain K (M×N): u = −K·x̂.
    pub k: [[f64; N]; M],
    /// Lower force limits (M).
    pub u_min: [f64; M],
    /// Upper force limits (M).
    pub u_max: [f64; M],
}

/// A running controller in arithmetic `T`.
#[derive(Clone, Copy, Debug)]
pub struct Controller<T: Real, const N: usize, const M: usize, const P: usize> {
    phi: [[T; N]; N],
    gamma: [[T; M]; N],
    c: [[T; N]; P],
    l: [[T; P]; N],
    k: [[T; N]; M],
    u_min: [T; M],
    u_max: [T; M],
    x: [T; N],
}

fn conv<T: Real, const R: usize, const C: usize>(m: &[[f64; C]; R]) -> [[T; C]; R] {
    let mut o = [[T::ZERO; C]; R];
    for (orow, mrow) in o.iter_mut().zip(m.iter()) {
        for (ov, mv) in orow.iter_mut().zip(mrow.iter()) {
            *ov = T::from_f64(*mv);
        }
    }
    o
}

impl<T: Real, const N: usize, const M: usize, const P: usize> Controller<T, N, M, P> {
    /// A controller with the estimate at zero.
    pub fn new(g: &Gains<N, M, P>) -> Self {
        let conv1 = |v: &[f64; M]| {
            let mut o = [T::ZERO; M];
            for (ov, vv) in o.iter_mut().zip(v.iter()) {
                *ov = T::from_f64(*vv);
            }
            o
        };
        Self {
            phi: conv(&g.phi),
            gamma: conv(&g.gamma),
            c: conv(&g.c),
            l: conv(&g.l),
            k: conv(&g.k),
            u_min: conv1(&g.u_min),
            u_max: conv1(&g.u_max),
            x: [T::ZERO; N],
        }
    }

    /// The current state estimate (before the next measurement).
    pub fn estimate(&self) -> &[T; N] {
        &self.x
    }

    /// Resets the estimate.
    pub fn reset(&mut self, x: [T; N]) {
        self.x = x;
    }

    /// One sample: measurement update, control law with saturation, time update. Never
    /// allocates and never panics (all indexing is over fixed-size arrays).
    pub fn step(&mut self, y: &[T; P]) -> [T; M] {
        // innovation e = y − C x̂
        let mut e = [T::ZERO; P];
        for i in 0..P {
            let mut s = y[i];
            for j in 0..N {
                s = s - self.c[i][j] * self.x[j];
            }
            e[i] = s;
        }
        // x̂ ← x̂ + L e
        for i in 0..N {
            let mut s = self.x[i];
            for j in 0..P {
                s = s + self.l[i][j] * e[j];
            }
            self.x[i] = s;
        }
        // u = sat(−K x̂)
        let mut u = [T::ZERO; M];
        for i in 0..M {
            let mut s = T::ZERO;
            for j in 0..N {
                s = s - self.k[i][j] * self.x[j];
            }
            u[i] = if s < self.u_min[i] {
                self.u_min[i]
            } else if s > self.u_max[i] {
                self.u_max[i]
            } else {
                s
            };
        }
        // x̂ ← Φ x̂ + Γ u
        let mut nx = [T::ZERO; N];
        for i in 0..N {
            let mut s = T::ZERO;
            for j in 0..N {
                s = s + self.phi[i][j] * self.x[j];
            }
            for j in 0..M {
                s = s + self.gamma[i][j] * u[j];
            }
            nx[i] = s;
        }
        self.x = nx;
        u
    }
}
