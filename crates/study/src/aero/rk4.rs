//! One step of the classical fourth-order Runge–Kutta method, with the command held over the
//! step (a zero-order hold), for every non-linear run of the aero studies:
//!
//! ```text
//! k1 = f(0, x),  k2 = f(1, x + h/2·k1),  k3 = f(2, x + h/2·k2),  k4 = f(3, x + h·k3)
//! x ← x + h/6·(k1 + 2·k2 + 2·k3 + k4)
//! ```
//!
//! (E. Hairer, S. P. Nørsett and G. Wanner, *Solving Ordinary Differential Equations I*, 2nd
//! ed., 1993, §II.1, table 1.2). The stage index tells a right-hand side where in the step it
//! is evaluated (0 at the start, 1 and 2 at the middle, 3 at the end), e.g. for the track under
//! the car.

/// The stages' storage for a state of `n` entries, allocated once per run.
pub struct Rk4 {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
}

impl Rk4 {
    /// Storage for `n` states.
    pub fn new(n: usize) -> Self {
        Self {
            k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            tmp: vec![0.0; n],
        }
    }

    /// Advances `x` by one step `h` of `x' = f(stage, x)` (module docs); `f(stage, y, dy)`
    /// writes the derivative at `y` into `dy`.
    pub fn step(&mut self, x: &mut [f64], h: f64, mut f: impl FnMut(usize, &[f64], &mut [f64])) {
        let n = x.len();
        let (k, tmp) = (&mut self.k, &mut self.tmp);
        f(0, x, &mut k[0]);
        for (sc, c) in [(0.5, 1usize), (0.5, 2), (1.0, 3)] {
            for i in 0..n {
                tmp[i] = x[i] + sc * h * k[c - 1][i];
            }
            let (_, hi) = k.split_at_mut(c);
            f(c, tmp, &mut hi[0]);
        }
        for i in 0..n {
            x[i] += h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Rk4;

    /// x' = λx over one step: RK4's amplification is the degree-4 Taylor polynomial of e^{hλ}
    /// exactly; and the stages are evaluated at the start, the middle twice and the end.
    #[test]
    fn one_step_is_the_taylor_polynomial() {
        let (lam, h) = (-3.0f64, 0.1f64);
        let mut x = [1.0];
        let mut seen = Vec::new();
        Rk4::new(1).step(&mut x, h, |s, y, dy| {
            seen.push(s);
            dy[0] = lam * y[0];
        });
        let z = h * lam;
        let want = 1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0;
        assert!((x[0] - want).abs() < 4.0 * f64::EPSILON, "{} vs {want}", x[0]);
        assert_eq!(seen, [0, 1, 2, 3]);
    }
}
