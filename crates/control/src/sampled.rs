//! A digital controller against the continuous plant: sampling, computation delay, sensor
//! noise, actuator limits and process noise, seeded.
//!
//! Each period `[kh, (k+1)h)`: the sensors read `y_k = C·x(kh) + D·u_{k−1} + v_k` (`D` for
//! sensors that see the force being applied, such as accelerometers; `v_k` independent
//! Gaussian with the given standard deviations); the controller computes `u_k` (clipped to the
//! actuator limits); the plant runs `τ` seconds with `u_{k−1}` held and `h − τ` with `u_k`.
//! Both segments are sampled exactly (zero-order hold, Van Loan 1978) and the white process
//! noise of intensity `W` enters as the exact Gaussian increment of each segment
//! ([`crate::sim::Discretized`]), so the only approximation is none: the samples are those of
//! the continuous plant up to rounding.

use crate::digital::SampledLqg;
use crate::sim::{Discretized, fill_gaussian};
use crate::{ControlError, Mat};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The continuous plant and its sensors.
#[derive(Clone, Debug)]
pub struct SensedPlant {
    /// `A` (n×n).
    pub a: Mat,
    /// `B` (n×m).
    pub b: Mat,
    /// White process-noise intensity on the states, `G·W·Gᵀ` (n×n), if any.
    pub noise: Option<Mat>,
    /// Sensor rows on the state (p×n).
    pub c: Mat,
    /// Sensor rows on the applied input (p×m).
    pub d: Mat,
    /// Sensor noise standard deviations per sample (p).
    pub sigma: Vec<f64>,
}

/// Who computes `u_k`.
#[derive(Clone, Copy, Debug)]
pub enum Policy<'a> {
    /// `u_k = sat(−K·[x_k; u_{k−1}])` from the true state (no sensors).
    StateFeedback(&'a Mat),
    /// The sampled LQG controller, in the embedded controller's operation order
    /// ([`crate::digital::reference_step`]).
    Lqg(&'a SampledLqg),
}

/// Options of [`run_sampled`].
#[derive(Clone, Debug)]
pub struct SampledOptions {
    /// Sample period (s).
    pub h: f64,
    /// Computation delay (s), `0 ≤ τ ≤ h`.
    pub tau: f64,
    /// Number of periods.
    pub periods: usize,
    /// Lower input limits (m).
    pub u_min: Vec<f64>,
    /// Upper input limits (m).
    pub u_max: Vec<f64>,
    /// Seed of the process and sensor noise.
    pub seed: u64,
}

/// What a run recorded, at the sample instants `t_k = k·h`, `k = 0 … periods−1`.
#[derive(Clone, Debug)]
pub struct SampledRun {
    /// Plant states `x(kh)` (n × periods).
    pub x: Mat,
    /// Commands `u_k` as sent (m × periods).
    pub u: Mat,
    /// Measurements `y_k` (p × periods).
    pub y: Mat,
    /// Innovations `y_k − C·x̂_{k|k−1}` of the LQG controller (p × periods; empty otherwise).
    pub innovations: Mat,
    /// Fraction of (period, actuator) pairs with the command at a limit.
    pub saturated_fraction: f64,
}

struct Segment {
    d: Discretized,
}

fn segment(p: &SensedPlant, t: f64) -> Result<Option<Segment>, ControlError> {
    if !(t > 0.0) {
        return Ok(None);
    }
    let d = Discretized::new(&p.a, &p.b, t, p.noise.as_ref())?;
    Ok(Some(Segment { d }))
}

fn advance(s: &Segment, x: &mut Mat, u: &Mat, rng: &mut ChaCha8Rng, buf: &mut Vec<f64>) {
    let mut nx = &s.d.phi * &*x + &s.d.gamma * u;
    if let Some(f) = &s.d.noise_factor
        && f.ncols() > 0
    {
        buf.resize(f.ncols(), 0.0);
        fill_gaussian(rng, buf);
        let xi = Mat::from_column_slice(f.ncols(), 1, buf);
        nx += f * xi;
    }
    *x = nx;
}

/// Runs the sampled-data loop from `x(0) = x0`, `u_{−1} = 0` (module docs).
pub fn run_sampled(
    p: &SensedPlant,
    policy: Policy<'_>,
    o: &SampledOptions,
    x0: &[f64],
) -> Result<SampledRun, ControlError> {
    let (n, m, np) = (p.a.nrows(), p.b.ncols(), p.c.nrows());
    if !(o.h > 0.0 && o.h.is_finite() && o.tau >= 0.0 && o.tau <= o.h) {
        return Err(ControlError::Invalid {
            what: "sample period and delay".into(),
            value: format!("h = {} s, τ = {} s", o.h, o.tau),
            allowed: "h > 0 and 0 ≤ τ ≤ h".into(),
        });
    }
    if o.u_min.len() != m || o.u_max.len() != m || x0.len() != n || p.sigma.len() != np {
        return Err(ControlError::Invalid {
            what: "simulation sizes".into(),
            value: format!(
                "{} limits, x0 of {}, {} noise levels",
                o.u_min.len(),
                x0.len(),
                p.sigma.len()
            ),
            allowed: format!("{m} limits, x0 of {n}, {np} noise levels"),
        });
    }
    match policy {
        Policy::StateFeedback(k) if k.shape() != (m, n + m) => {
            return Err(ControlError::Invalid {
                what: "state-feedback gain".into(),
                value: format!("{}×{}", k.nrows(), k.ncols()),
                allowed: format!("{m}×{} (on [x; u_prev])", n + m),
            });
        }
        Policy::Lqg(d) if d.gamma.ncols() != m || d.c.nrows() != np => {
            return Err(ControlError::Invalid {
                what: "LQG controller".into(),
                value: format!("{} inputs, {} sensors", d.gamma.ncols(), d.c.nrows()),
                allowed: format!("{m} inputs, {np} sensors"),
            });
        }
        _ => {}
    }
    let first = segment(p, o.tau)?;
    let second = segment(p, o.h - o.tau)?;
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    let mut buf = Vec::new();
    let mut x = Mat::from_column_slice(n, 1, x0);
    let mut u_prev = Mat::zeros(m, 1);
    let mut xhat = match policy {
        Policy::Lqg(d) => vec![0.0; d.phi.nrows()],
        Policy::StateFeedback(_) => Vec::new(),
    };
    let mut xs = Mat::zeros(n, o.periods);
    let mut us = Mat::zeros(m, o.periods);
    let mut ys = Mat::zeros(np, o.periods);
    let mut es = match policy {
        Policy::Lqg(_) => Mat::zeros(np, o.periods),
        Policy::StateFeedback(_) => Mat::zeros(0, 0),
    };
    let mut vn = vec![0.0; np];
    let mut saturated = 0usize;
    for k in 0..o.periods {
        xs.column_mut(k).copy_from(&x);
        fill_gaussian(&mut rng, &mut vn);
        let y = &p.c * &x + &p.d * &u_prev + Mat::from_fn(np, 1, |i, _| p.sigma[i] * vn[i]);
        ys.column_mut(k).copy_from(&y);
        let u: Vec<f64> = match policy {
            Policy::StateFeedback(kz) => {
                let mut z = Mat::zeros(n + m, 1);
                z.view_mut((0, 0), (n, 1)).copy_from(&x);
                z.view_mut((n, 0), (m, 1)).copy_from(&u_prev);
                let raw = -(kz * z);
                (0..m).map(|i| raw[(i, 0)].clamp(o.u_min[i], o.u_max[i])).collect()
            }
            Policy::Lqg(d) => {
                for i in 0..np {
                    let mut s = y[(i, 0)];
                    for j in 0..xhat.len() {
                        s -= d.c[(i, j)] * xhat[j];
                    }
                    es[(i, k)] = s;
                }
                crate::digital::reference_step(d, &o.u_min, &o.u_max, &mut xhat, y.as_slice())
            }
        };
        for i in 0..m {
            if u[i] <= o.u_min[i] || u[i] >= o.u_max[i] {
                saturated += 1;
            }
            us[(i, k)] = u[i];
        }
        let u_now = Mat::from_column_slice(m, 1, &u);
        if let Some(s) = &first {
            advance(s, &mut x, &u_prev, &mut rng, &mut buf);
        }
        if let Some(s) = &second {
            advance(s, &mut x, &u_now, &mut rng, &mut buf);
        }
        u_prev = u_now;
    }
    Ok(SampledRun {
        x: xs,
        u: us,
        y: ys,
        innovations: es,
        saturated_fraction: saturated as f64 / (o.periods * m).max(1) as f64,
    })
}
