//! Exact sampled simulation of linear time-invariant systems.
//!
//! `x' = A·x + B·v(t)` with `v` held constant over each step (zero-order hold) is sampled
//! exactly: `x_{k+1} = Φ·x_k + Γ·v_k`, `Φ = e^{Ah}`, `Γ = ∫₀ʰ e^{Aτ}dτ·B`, both from one block
//! exponential (Van Loan 1978, via [`rideheight_equations::zoh`]). There is no integration
//! error: for inputs that are constant over each step the samples are exact up to rounding.
//! An optional white-noise input of intensity `W` is sampled as a Gaussian increment with
//! covariance `W_d = ∫₀ʰ e^{Aτ} W e^{Aᵀτ} dτ` ([`rideheight_equations::van_loan_noise`]).

use crate::{ControlError, Mat};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rideheight_equations::{van_loan_noise, zoh};

/// A sampled system `x_{k+1} = Φ·x_k + Γ·v_k (+ L·ξ_k)`.
#[derive(Clone, Debug)]
pub struct Discretized {
    /// `e^{Ah}`.
    pub phi: Mat,
    /// `∫₀ʰ e^{Aτ}dτ·B`.
    pub gamma: Mat,
    /// Cholesky factor of the noise increment covariance (if noise is simulated).
    pub noise_factor: Option<Mat>,
    /// The step `h` (s).
    pub h: f64,
}

impl Discretized {
    /// Samples `(A, B)` with step `h`; `noise` is an optional white-noise intensity `W`
    /// (n×n, ⪰ 0) entering the states directly.
    pub fn new(a: &Mat, b: &Mat, h: f64, noise: Option<&Mat>) -> Result<Self, ControlError> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(ControlError::Invalid {
                what: "time step".into(),
                value: format!("{h} s"),
                allowed: "a finite number of seconds > 0".into(),
            });
        }
        let (phi, gamma) = zoh(a, b, h)?;
        let noise_factor = match noise {
            None => None,
            Some(w) => {
                let (_, wd) = van_loan_noise(a, w, h)?;
                Some(psd_factor(&wd))
            }
        };
        Ok(Self {
            phi,
            gamma,
            noise_factor,
            h,
        })
    }
}

/// A factor `L` with `L·Lᵀ = M` for symmetric `M ⪰ 0` (eigen-decomposition, negative
/// rounding-level eigenvalues set to zero).
///
/// Directions whose eigenvalue is below `n·ε·λ_max` are dropped: they contribute less than the
/// rounding of the largest, so `L·Lᵀ = M` still holds to working precision, with fewer columns.
/// (A step's noise covariance `W_d ≈ h·GWGᵀ + O(h³)` has few significant directions when the
/// noise enters few states, so this halves the random numbers a Monte Carlo step needs.)
pub fn psd_factor(m: &Mat) -> Mat {
    let e = rideheight_equations::nalgebra::SymmetricEigen::new(m.clone());
    let lmax = e.eigenvalues.iter().fold(0.0f64, |a, &b| a.max(b));
    let cut = (m.nrows() as f64) * f64::EPSILON * lmax;
    let keep: Vec<usize> = (0..e.eigenvalues.len()).filter(|&i| e.eigenvalues[i] > cut).collect();
    Mat::from_fn(m.nrows(), keep.len(), |r, c| {
        e.eigenvectors[(r, keep[c])] * e.eigenvalues[keep[c]].sqrt()
    })
}

/// Sampled states `x_0 … x_N` (columns) at times `k·h`.
#[derive(Clone, Debug)]
pub struct Trajectory {
    /// Times (s).
    pub t: Vec<f64>,
    /// States, one column per time.
    pub x: Mat,
}

/// Simulates `steps` steps from `x0`; `input(k, t, v)` writes `v_k` (held over step k) into
/// `v`; with noise, `seed` seeds the Gaussian increments (ChaCha8, Box–Muller), so a run is
/// reproducible. The step is a dense matrix–vector product on contiguous storage with no
/// allocation inside the loop.
pub fn simulate(
    d: &Discretized,
    x0: &[f64],
    steps: usize,
    mut input: impl FnMut(usize, f64, &mut [f64]),
    seed: u64,
) -> Trajectory {
    let n = d.phi.nrows();
    let m = d.gamma.ncols();
    assert_eq!(x0.len(), n, "initial state has the wrong length");
    let mut x = Mat::zeros(n, steps + 1);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let phi = d.phi.as_slice();
    let gam = d.gamma.as_slice();
    let noise = d.noise_factor.as_ref().map(|l| l.as_slice());
    let nr = d.noise_factor.as_ref().map_or(0, |l| l.ncols());
    let mut v = vec![0.0; m];
    let mut xi = vec![0.0; nr];
    let data = x.as_mut_slice();
    data[..n].copy_from_slice(x0);
    // Orders the half-car uses run through a fixed-size kernel the compiler unrolls.
    let fixed = match n {
        8 if noise.is_none() => {
            step_fixed::<8>(phi, gam, m, data, steps, d.h, &mut v, &mut input);
            true
        }
        10 if noise.is_none() => {
            step_fixed::<10>(phi, gam, m, data, steps, d.h, &mut v, &mut input);
            true
        }
        10 if m == 0 => {
            noisy_fixed::<10>(phi, noise.expect("noise"), nr, data, steps, &mut rng);
            true
        }
        12 if m == 0 && noise.is_some() => {
            noisy_fixed::<12>(phi, noise.expect("noise"), nr, data, steps, &mut rng);
            true
        }
        _ => false,
    };
    for k in 0..if fixed { 0 } else { steps } {
        let (done, rest) = data.split_at_mut((k + 1) * n);
        let cur = &done[k * n..];
        let next = &mut rest[..n];
        next.fill(0.0);
        for (j, &xj) in cur.iter().enumerate() {
            for (nv, pv) in next.iter_mut().zip(&phi[j * n..(j + 1) * n]) {
                *nv += pv * xj;
            }
        }
        if m > 0 {
            input(k, k as f64 * d.h, &mut v);
            for (j, &vj) in v.iter().enumerate() {
                for (nv, gv) in next.iter_mut().zip(&gam[j * n..(j + 1) * n]) {
                    *nv += gv * vj;
                }
            }
        }
        if let Some(l) = noise {
            fill_gaussian(&mut rng, &mut xi);
            for (j, &e) in xi.iter().enumerate() {
                for (nv, lv) in next.iter_mut().zip(&l[j * n..(j + 1) * n]) {
                    *nv += lv * e;
                }
            }
        }
    }
    Trajectory {
        t: (0..=steps).map(|k| k as f64 * d.h).collect(),
        x,
    }
}

/// Steps a sampled system one sample at a time, with the same arithmetic and the same
/// random stream as [`simulate`] (so a streamed run reproduces a stored one exactly), for
/// results too long to hold.
pub struct Stepper<'a> {
    d: &'a Discretized,
    rng: ChaCha8Rng,
    v: Vec<f64>,
    xi: Vec<f64>,
}

impl<'a> Stepper<'a> {
    /// A stepper for `d`; `seed` seeds the noise as in [`simulate`].
    pub fn new(d: &'a Discretized, seed: u64) -> Self {
        Self {
            d,
            rng: ChaCha8Rng::seed_from_u64(seed),
            v: vec![0.0; d.gamma.ncols()],
            xi: vec![0.0; d.noise_factor.as_ref().map_or(0, |l| l.ncols())],
        }
    }

    /// `next = Φ·cur + Γ·v_k (+ L·ξ_k)`, with `input(k, t, v)` writing `v_k`, held over
    /// step `k` (from `t = k·h`).
    pub fn step(&mut self, k: usize, cur: &[f64], next: &mut [f64], input: impl FnOnce(usize, f64, &mut [f64])) {
        let n = self.d.phi.nrows();
        let phi = self.d.phi.as_slice();
        next.fill(0.0);
        for (j, &xj) in cur.iter().enumerate() {
            for (nv, pv) in next.iter_mut().zip(&phi[j * n..(j + 1) * n]) {
                *nv += pv * xj;
            }
        }
        if !self.v.is_empty() {
            let gam = self.d.gamma.as_slice();
            input(k, k as f64 * self.d.h, &mut self.v);
            for (j, &vj) in self.v.iter().enumerate() {
                for (nv, gv) in next.iter_mut().zip(&gam[j * n..(j + 1) * n]) {
                    *nv += gv * vj;
                }
            }
        }
        if let Some(l) = &self.d.noise_factor {
            let l = l.as_slice();
            fill_gaussian(&mut self.rng, &mut self.xi);
            for (j, &e) in self.xi.iter().enumerate() {
                for (nv, lv) in next.iter_mut().zip(&l[j * n..(j + 1) * n]) {
                    *nv += lv * e;
                }
            }
        }
    }
}

/// Fills `out` with independent standard normals (the ziggurat method of Marsaglia & Tsang,
/// "The ziggurat method for generating random variables", J. Stat. Softw. 5 (2000), as
/// implemented by `rand_distr::StandardNormal`).
pub fn fill_gaussian(rng: &mut ChaCha8Rng, out: &mut [f64]) {
    use rand::RngExt;
    for v in out.iter_mut() {
        *v = rng.sample(rand_distr::StandardNormal);
    }
}

/// `len` independent standard normals from their own stream seeded by `seed` (ChaCha8,
/// [`fill_gaussian`]): for an initial state drawn apart from a simulation's noise.
pub fn gaussian_vector(seed: u64, len: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut v = vec![0.0; len];
    fill_gaussian(&mut rng, &mut v);
    v
}

/// The noisy autonomous step `x ← Φ·x + L·ξ` with the order `N` known at compile time.
fn noisy_fixed<const N: usize>(
    phi: &[f64],
    l: &[f64],
    nr: usize,
    data: &mut [f64],
    steps: usize,
    rng: &mut ChaCha8Rng,
) {
    let p = columns::<N>(phi);
    let mut xi = vec![0.0; nr];
    let mut cur = [0.0f64; N];
    cur.copy_from_slice(&data[..N]);
    for k in 0..steps {
        let mut next = [0.0f64; N];
        for j in 0..N {
            let xj = cur[j];
            for i in 0..N {
                next[i] += p[j][i] * xj;
            }
        }
        fill_gaussian(rng, &mut xi);
        for (j, &e) in xi.iter().enumerate() {
            let col = &l[j * N..(j + 1) * N];
            for i in 0..N {
                next[i] += col[i] * e;
            }
        }
        data[(k + 1) * N..(k + 2) * N].copy_from_slice(&next);
        cur = next;
    }
}

/// The columns of a column-major N×N matrix as fixed-size arrays (`p[j][i] = M[i][j]`).
fn columns<const N: usize>(m: &[f64]) -> [[f64; N]; N] {
    std::array::from_fn(|j| std::array::from_fn(|i| m[j * N + i]))
}

/// The deterministic step with the order `N` known at compile time.
#[allow(clippy::too_many_arguments)]
fn step_fixed<const N: usize>(
    phi: &[f64],
    gam: &[f64],
    m: usize,
    data: &mut [f64],
    steps: usize,
    h: f64,
    v: &mut [f64],
    input: &mut impl FnMut(usize, f64, &mut [f64]),
) {
    let p = columns::<N>(phi);
    let mut cur = [0.0f64; N];
    cur.copy_from_slice(&data[..N]);
    for k in 0..steps {
        let mut next = [0.0f64; N];
        for j in 0..N {
            let xj = cur[j];
            for i in 0..N {
                next[i] += p[j][i] * xj;
            }
        }
        if m > 0 {
            input(k, k as f64 * h, v);
            for (j, &vj) in v.iter().enumerate() {
                let g = &gam[j * N..(j + 1) * N];
                for i in 0..N {
                    next[i] += g[i] * vj;
                }
            }
        }
        data[(k + 1) * N..(k + 2) * N].copy_from_slice(&next);
        cur = next;
    }
}

/// `M·X` for a short, wide `X` (one column per time step), column by column without
/// temporaries: the outputs and forces of a trajectory.
pub fn apply_columns(m: &Mat, x: &Mat) -> Mat {
    let (p, n) = (m.nrows(), m.ncols());
    assert_eq!(n, x.nrows(), "apply_columns: shapes");
    let mut out = Mat::zeros(p, x.ncols());
    if p == 0 || n == 0 {
        return out;
    }
    // Rows of M contiguous, so each output is one dot product over a column of X.
    let rows: Vec<f64> = (0..p)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| m[(i, j)])
        .collect();
    for (oc, xc) in out.as_mut_slice().chunks_exact_mut(p).zip(x.as_slice().chunks_exact(n)) {
        for (o, row) in oc.iter_mut().zip(rows.chunks_exact(n)) {
            *o = row.iter().zip(xc).map(|(a, b)| a * b).sum();
        }
    }
    out
}

/// Streams the autonomous sampled system `x_{k+1} = Φ·x_k` (no input, no noise) from `x0`
/// for `steps` steps and hands `sink(k, M·x_k)` the outputs at every sample `k = 0 ..= steps`,
/// storing nothing and allocating nothing per step.
///
/// The numbers are those of [`simulate`] followed by [`apply_columns`]`(m, …)`: the same step
/// (`Φ·x` summed over the columns of `Φ` in order) and each output the same dot product summed
/// in the same order. Only the states the outputs depend on are stepped ([`output_states`]:
/// on the half-car, the four chassis states, since neither the forces nor the outputs read the
/// wheels and the wheels do not act back on the chassis through the closed loop): the terms
/// left out are exact zeros, so the sums are the same bit for bit (but for the sign of a sum
/// that is exactly zero, and a left-out state overflowing, which would turn the stored run's
/// `0·∞` into NaN). Orders the half-car uses run through fixed-size kernels.
pub fn stream_outputs(d: &Discretized, x0: &[f64], steps: usize, m: &Mat, mut sink: impl FnMut(usize, &[f64])) {
    let n = d.phi.nrows();
    assert_eq!(x0.len(), n, "initial state has the wrong length");
    assert_eq!(m.ncols(), n, "stream_outputs: shapes");
    assert!(
        d.gamma.ncols() == 0 && d.noise_factor.is_none(),
        "stream_outputs: the system must be autonomous"
    );
    let keep = output_states(&d.phi, m);
    let ns = keep.len();
    let p = m.nrows();
    // The kept part, in the original order: Φ (column-major), M's columns and x0.
    let phi: Vec<f64> = keep
        .iter()
        .flat_map(|&j| keep.iter().map(move |&i| (i, j)))
        .map(|(i, j)| d.phi[(i, j)])
        .collect();
    let ms = Mat::from_fn(p, ns, |i, j| m[(i, keep[j])]);
    let xs: Vec<f64> = keep.iter().map(|&i| x0[i]).collect();
    match (ns, p) {
        (4, 4) => return stream_fixed::<4, 4>(&phi, &ms, &xs, steps, &mut sink),
        (6, 4) => return stream_fixed::<6, 4>(&phi, &ms, &xs, steps, &mut sink),
        (8, 4) => return stream_fixed::<8, 4>(&phi, &ms, &xs, steps, &mut sink),
        (10, 4) => return stream_fixed::<10, 4>(&phi, &ms, &xs, steps, &mut sink),
        (4, 2) => return stream_fixed::<4, 2>(&phi, &ms, &xs, steps, &mut sink),
        (8, 2) => return stream_fixed::<8, 2>(&phi, &ms, &xs, steps, &mut sink),
        _ => {}
    }
    let n = ns;
    // Rows of M contiguous, each output one dot product, as in `apply_columns`.
    let rows: Vec<f64> = (0..p)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| ms[(i, j)])
        .collect();
    let mut cur = xs;
    let mut next = vec![0.0; n];
    let mut out = vec![0.0; p];
    for k in 0..=steps {
        if n == 0 {
            out.fill(0.0);
        } else {
            for (o, row) in out.iter_mut().zip(rows.chunks_exact(n)) {
                *o = row.iter().zip(&cur).map(|(a, b)| a * b).sum();
            }
        }
        sink(k, &out);
        if k == steps {
            break;
        }
        next.fill(0.0);
        for (j, &xj) in cur.iter().enumerate() {
            for (nv, pv) in next.iter_mut().zip(&phi[j * n..(j + 1) * n]) {
                *nv += pv * xj;
            }
        }
        std::mem::swap(&mut cur, &mut next);
    }
}

/// The states `M·x_k` depends on, ascending: those `M` reads, and every state that `Φ` feeds
/// into one of them (an entry that is not exactly zero), transitively. The others never reach
/// the outputs.
pub fn output_states(phi: &Mat, m: &Mat) -> Vec<usize> {
    let n = phi.nrows();
    let mut need: Vec<bool> = (0..n).map(|j| (0..m.nrows()).any(|i| m[(i, j)] != 0.0)).collect();
    loop {
        let mut grown = false;
        for i in 0..n {
            if need[i] {
                for j in 0..n {
                    if !need[j] && phi[(i, j)] != 0.0 {
                        need[j] = true;
                        grown = true;
                    }
                }
            }
        }
        if !grown {
            break;
        }
    }
    (0..n).filter(|&j| need[j]).collect()
}

/// [`stream_outputs`] with the order `N` and the number of outputs `P` known at compile time.
/// Each output is accumulated over the columns of `M` in order from −0 (the start of `f64`'s
/// `Sum`, so `−0 + a = a` exactly): the same sums as the row dot products, computed for all
/// outputs at once.
fn stream_fixed<const N: usize, const P: usize>(
    phi: &[f64],
    m: &Mat,
    x0: &[f64],
    steps: usize,
    sink: &mut impl FnMut(usize, &[f64]),
) {
    let p = columns::<N>(phi);
    let mc: [[f64; P]; N] = std::array::from_fn(|j| std::array::from_fn(|i| m[(i, j)]));
    let mut cur = [0.0f64; N];
    cur.copy_from_slice(x0);
    for k in 0..=steps {
        let mut out = [-0.0f64; P];
        for j in 0..N {
            let xj = cur[j];
            for i in 0..P {
                out[i] += mc[j][i] * xj;
            }
        }
        sink(k, &out);
        if k == steps {
            break;
        }
        let mut next = [0.0f64; N];
        for j in 0..N {
            let xj = cur[j];
            for i in 0..N {
                next[i] += p[j][i] * xj;
            }
        }
        cur = next;
    }
}

/// Streams `burn_in + steps` noisy steps of an autonomous sampled system from `x0` and returns
/// the mean square of each row of `c` over the last `steps` samples, storing no trajectory:
/// what a Monte Carlo RMS estimate needs, at the cost of the step alone.
pub fn mean_squares(d: &Discretized, x0: &[f64], burn_in: usize, steps: usize, c: &Mat, seed: u64) -> Vec<f64> {
    let mut sums = vec![0.0; c.nrows()];
    sample_outputs(d, x0, burn_in, steps, c, seed, |y| {
        for (s, v) in sums.iter_mut().zip(y) {
            *s += v * v;
        }
    });
    sums.iter().map(|s| s / steps.max(1) as f64).collect()
}

/// Streams `burn_in + steps` noisy steps `x_{k+1} = Φ·x_k + L·ξ_k` (ξ_k standard normal,
/// seeded) of an autonomous sampled system from `x0` and hands `y_k = C·x_k` to `f` at each of
/// the last `steps` samples, storing no trajectory: any statistic of the outputs (mean
/// squares, mean products, level crossings) in one pass at the cost of the step alone.
/// Orders 10, 12 and 16 (the half-car with its road filters) run on fixed-size arrays.
pub fn sample_outputs(
    d: &Discretized,
    x0: &[f64],
    burn_in: usize,
    steps: usize,
    c: &Mat,
    seed: u64,
    mut f: impl FnMut(&[f64]),
) {
    let n = d.phi.nrows();
    assert_eq!(x0.len(), n);
    assert_eq!(c.ncols(), n);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let phi = d.phi.as_slice();
    let (l, nr) = match &d.noise_factor {
        Some(l) => (l.as_slice(), l.ncols()),
        None => (&[][..], 0),
    };
    let rows: Vec<f64> = (0..c.nrows())
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| c[(i, j)])
        .collect();
    match n {
        10 => return sample_fixed::<10>(phi, l, nr, x0, burn_in, steps, &rows, &mut rng, f),
        12 => return sample_fixed::<12>(phi, l, nr, x0, burn_in, steps, &rows, &mut rng, f),
        16 => return sample_fixed::<16>(phi, l, nr, x0, burn_in, steps, &rows, &mut rng, f),
        _ => {}
    }
    let mut y = vec![0.0; c.nrows()];
    let mut xi = vec![0.0; nr];
    let mut cur = x0.to_vec();
    let mut next = vec![0.0; n];
    for k in 0..burn_in + steps {
        next.fill(0.0);
        for (j, &xj) in cur.iter().enumerate() {
            for (nv, pv) in next.iter_mut().zip(&phi[j * n..(j + 1) * n]) {
                *nv += pv * xj;
            }
        }
        fill_gaussian(&mut rng, &mut xi);
        for (j, &e) in xi.iter().enumerate() {
            for (nv, lv) in next.iter_mut().zip(&l[j * n..(j + 1) * n]) {
                *nv += lv * e;
            }
        }
        if k >= burn_in {
            for (yi, row) in y.iter_mut().zip(rows.chunks_exact(n)) {
                *yi = row.iter().zip(&next).map(|(a, b)| a * b).sum();
            }
            f(&y);
        }
        std::mem::swap(&mut cur, &mut next);
    }
}

/// [`sample_outputs`] with the order known at compile time.
#[allow(clippy::too_many_arguments)]
fn sample_fixed<const N: usize>(
    phi: &[f64],
    l: &[f64],
    nr: usize,
    x0: &[f64],
    burn_in: usize,
    steps: usize,
    rows: &[f64],
    rng: &mut ChaCha8Rng,
    mut f: impl FnMut(&[f64]),
) {
    let p = columns::<N>(phi);
    let lc: Vec<[f64; N]> = (0..nr).map(|j| std::array::from_fn(|i| l[j * N + i])).collect();
    let rc: Vec<[f64; N]> = rows.chunks_exact(N).map(|r| std::array::from_fn(|i| r[i])).collect();
    let mut y = vec![0.0; rc.len()];
    let mut xi = vec![0.0; nr];
    let mut cur = [0.0f64; N];
    cur.copy_from_slice(x0);
    for k in 0..burn_in + steps {
        let mut next = [0.0f64; N];
        for j in 0..N {
            let xj = cur[j];
            for i in 0..N {
                next[i] += p[j][i] * xj;
            }
        }
        fill_gaussian(rng, &mut xi);
        for (col, &e) in lc.iter().zip(&xi) {
            for i in 0..N {
                next[i] += col[i] * e;
            }
        }
        if k >= burn_in {
            for (yi, r) in y.iter_mut().zip(&rc) {
                let mut v = 0.0;
                for i in 0..N {
                    v += r[i] * next[i];
                }
                *yi = v;
            }
            f(&y);
        }
        cur = next;
    }
}

/// A standard normal sample (ziggurat, see [`fill_gaussian`]).
pub fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    use rand::RngExt;
    rng.sample(rand_distr::StandardNormal)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_decay() {
        let a = Mat::from_element(1, 1, -2.0);
        let b = Mat::zeros(1, 0);
        let d = Discretized::new(&a, &b, 0.01, None).unwrap();
        let tr = simulate(&d, &[1.0], 100, |_, _, _| {}, 0);
        assert!((tr.x[(0, 100)] - (-2.0f64).exp()).abs() < 1e-14);
    }

    #[test]
    fn the_stepper_reproduces_simulate_exactly() {
        // Orders with and without the fixed-size kernels, with inputs and with noise.
        for n in [3usize, 8, 10, 12] {
            let a = Mat::from_fn(n, n, |i, j| {
                if i == j {
                    -1.0 - i as f64
                } else {
                    0.1 * ((i + 2 * j) % 3) as f64
                }
            });
            let w = Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 });
            for (b, noise) in [(Mat::from_element(n, 2, 0.5), None), (Mat::zeros(n, 0), Some(&w))] {
                let d = Discretized::new(&a, &b, 0.01, noise).unwrap();
                let x0: Vec<f64> = (0..n).map(|i| i as f64 * 0.1).collect();
                let input = |k: usize, t: f64, v: &mut [f64]| {
                    for (i, x) in v.iter_mut().enumerate() {
                        *x = (t * (i + 1) as f64).sin() + k as f64 * 1e-3;
                    }
                };
                let tr = simulate(&d, &x0, 50, input, 7);
                let mut s = Stepper::new(&d, 7);
                let (mut cur, mut next) = (x0.clone(), vec![0.0; n]);
                for k in 0..50 {
                    s.step(k, &cur, &mut next, input);
                    std::mem::swap(&mut cur, &mut next);
                    assert_eq!(cur.as_slice(), tr.x.column(k + 1).as_slice(), "n = {n}, step {k}");
                }
            }
        }
    }

    #[test]
    fn streamed_outputs_equal_the_stored_trajectory_bit_for_bit() {
        // Dense, and with states the outputs do not see (every third one feeds nothing back
        // and is read by nothing), so that the kept part is stepped alone.
        for (n, p, hidden) in [
            (3usize, 2usize, false),
            (8, 4, false),
            (8, 2, false),
            (10, 4, false),
            (8, 3, false),
            (12, 4, true),
            (6, 4, true),
            (9, 2, true),
        ] {
            let seen_by_none = |j: usize| hidden && j % 3 == 1;
            let a = Mat::from_fn(n, n, |i, j| {
                if i == j {
                    -1.0 - i as f64
                } else if seen_by_none(j) {
                    0.0
                } else {
                    0.3 * ((i + 2 * j) % 5) as f64 - 0.5
                }
            });
            let m = Mat::from_fn(p, n, |i, j| {
                if (i + j) % 3 == 0 || seen_by_none(j) {
                    0.0
                } else {
                    (i as f64 + 1.0) * 0.7 - j as f64 * 0.3
                }
            });
            let d = Discretized::new(&a, &Mat::zeros(n, 0), 0.01, None).unwrap();
            let kept = output_states(&d.phi, &m).len();
            assert_eq!(
                kept,
                if hidden {
                    n - n.div_ceil(3) + usize::from(n % 3 == 1)
                } else {
                    n
                },
                "n = {n}"
            );
            let x0: Vec<f64> = (0..n).map(|i| (i as f64 - 2.5) * 0.1).collect();
            let tr = simulate(&d, &x0, 300, |_, _, _| {}, 0);
            let y = apply_columns(&m, &tr.x);
            let mut seen = 0;
            stream_outputs(&d, &x0, 300, &m, |k, out| {
                assert_eq!(out, y.column(k).as_slice(), "n = {n}, p = {p}, sample {k}");
                seen += 1;
            });
            assert_eq!(seen, 301);
        }
    }

    #[test]
    fn bad_step_refused() {
        let a = Mat::from_element(1, 1, -2.0);
        assert!(Discretized::new(&a, &Mat::zeros(1, 0), 0.0, None).is_err());
    }
}
