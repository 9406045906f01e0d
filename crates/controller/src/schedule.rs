//! Gains scheduled on speed: a table of state-feedback gains at increasing design speeds,
//! interpolated linearly by the measured speed and held constant beyond the first and the last
//! (`no_std`, no heap, sizes fixed at compile time):
//!
//! ```text
//! K(V) = (1 − s)·K_k + s·K_{k+1},   s = (V − V_k)/(V_{k+1} − V_k) ∈ [0, 1],   V_k ≤ V ≤ V_{k+1}
//! u = −K(V)·x
//! ```
//!
//! The table comes from `rideheight aero stability --schedule N --export DIR` (`schedule.rs`),
//! whose design side interpolates with the same arithmetic in the same order
//! (`rideheight_study::aero::schedule::Schedule::at`), so the two agree bit for bit in `f64`.
//!
//! ```
//! use rideheight_controller::schedule::SpeedSchedule;
//! let s = SpeedSchedule::<2, 1, 1> { speeds: [10.0, 30.0], gains: [[[1.0]], [[3.0]]] };
//! assert_eq!(s.gains_at(20.0), [[2.0]]);
//! assert_eq!(s.gains_at(50.0), [[3.0]]);
//! assert_eq!(s.command::<f64>(20.0, &[0.5]), [-1.0]);
//! ```

use crate::Real;

/// A gain table over `S` design speeds for `M` inputs and `N` states (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedSchedule<const S: usize, const M: usize, const N: usize> {
    /// Design speeds (m/s), strictly increasing.
    pub speeds: [f64; S],
    /// Gains at each design speed, `gains[k][i][j]`: input `i`, state `j`.
    pub gains: [[[f64; N]; M]; S],
}

impl<const S: usize, const M: usize, const N: usize> SpeedSchedule<S, M, N> {
    /// The interpolated gains at speed `v` (a NaN speed gives the first design point's).
    pub fn gains_at(&self, v: f64) -> [[f64; N]; M] {
        if S == 0 {
            return [[0.0; N]; M];
        }
        if S == 1 || !(v > self.speeds[0]) {
            return self.gains[0];
        }
        if v >= self.speeds[S - 1] {
            return self.gains[S - 1];
        }
        let mut k = 0;
        while k + 2 < S && self.speeds[k + 1] <= v {
            k += 1;
        }
        let (a, b) = (self.speeds[k], self.speeds[k + 1]);
        let s = (v - a) / (b - a);
        let mut out = [[0.0; N]; M];
        for i in 0..M {
            for j in 0..N {
                out[i][j] = (1.0 - s) * self.gains[k][i][j] + s * self.gains[k + 1][i][j];
            }
        }
        out
    }

    /// The command `u = −K(v)·x`.
    pub fn command<R: Real>(&self, v: f64, x: &[R; N]) -> [R; M] {
        let k = self.gains_at(v);
        let mut u = [R::ZERO; M];
        for i in 0..M {
            let mut acc = R::ZERO;
            for j in 0..N {
                acc = acc + R::from_f64(k[i][j]) * x[j];
            }
            u[i] = -acc;
        }
        u
    }
}
