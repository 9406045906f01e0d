//! Closed-loop scenarios for one design, simulated exactly (zero-order hold through the matrix
//! exponential) at a chosen step, with output at every step.
//!
//! The plant is `x' = A·x + B·u + E·w`, the control `u = −F1·x − F2·x_d`. For a deterministic
//! road the filter state is the road itself (`x_d = w`) and `w` is held over each step; for the
//! random road the augmented system `[x; x_d]` is driven by white noise through `A_d`.

use rideheight_control::{
    ControlError, Discretized, Mat, Regulator, StateSpace, Stepper, apply_columns, simulate, stream_outputs,
};
use serde::Serialize;

/// What the car is subjected to.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Scenario {
    /// Initial pitch `θ0` with the c.g. at rest: `x7(0) = θ0`, so `y1(0) = −d·θ0` (the car
    /// pulling out of another car's draught; the paper's case has θ0 = 0.1 rad).
    InitialPitch {
        /// θ0 (rad).
        theta0: f64,
    },
    /// Road sine of amplitude `amplitude` (m) and frequency `frequency` (Hz) under both
    /// axles, the rear seeing the front's road `delay` seconds later (wheelbase/speed).
    RoadSine {
        /// Amplitude (m).
        amplitude: f64,
        /// Frequency (Hz).
        frequency: f64,
        /// Rear delay (s).
        delay: f64,
    },
    /// A road step of `height` (m) at t = 0 under the front axle, `delay` later at the rear.
    RoadStep {
        /// Height (m).
        height: f64,
        /// Rear delay (s).
        delay: f64,
    },
    /// A (1 − cos) bump of `height` (m) and `length` (s of travel), front then rear.
    RoadBump {
        /// Height (m).
        height: f64,
        /// Duration of the bump under one axle (s).
        duration: f64,
        /// Rear delay (s).
        delay: f64,
    },
    /// A road profile (heights at distances along the track), driven at `speed`; the rear
    /// axle follows the same track `delay` seconds later, exactly (linear interpolation).
    /// Outside the profile the road is at 0.
    Profile {
        /// Where it comes from (file name, or the ISO class and seed).
        name: String,
        /// Distances (m), increasing.
        #[serde(skip)]
        distance: Vec<f64>,
        /// Heights (m).
        #[serde(skip)]
        height: Vec<f64>,
        /// Forward speed (m/s).
        speed: f64,
        /// Rear delay (s).
        delay: f64,
    },
    /// The paper's random road: white noise through `A_d`, scaled so that each road
    /// filter state has standard deviation `rms` (m), seeded.
    WhiteNoiseRoad {
        /// Stationary RMS road height (m).
        rms: f64,
        /// Seed.
        seed: u64,
    },
}

impl Scenario {
    /// A short label for file names and legends.
    pub fn label(&self) -> String {
        match self {
            Self::InitialPitch { theta0 } => format!("initial-pitch-{theta0}rad"),
            Self::RoadSine { frequency, .. } => format!("road-sine-{frequency}Hz"),
            Self::RoadStep { .. } => "road-step".into(),
            Self::RoadBump { .. } => "road-bump".into(),
            Self::WhiteNoiseRoad { seed, .. } => format!("white-noise-road-seed{seed}"),
            Self::Profile { name, .. } => format!("profile-{name}"),
        }
    }

    /// Road height under the front and rear axle at time `t` (deterministic scenarios; zero
    /// for the others).
    pub fn road_at(&self, t: f64) -> [f64; 2] {
        self.road(t)
    }

    fn road(&self, t: f64) -> [f64; 2] {
        if let Self::Profile {
            distance,
            height,
            speed,
            delay,
            ..
        } = self
        {
            let at = |x: f64| -> f64 {
                if distance.is_empty() || x < distance[0] || x > distance[distance.len() - 1] {
                    return 0.0;
                }
                let k = distance.partition_point(|&d| d <= x).clamp(1, distance.len() - 1);
                let (x0, x1) = (distance[k - 1], distance[k]);
                let f = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
                height[k - 1] + f * (height[k] - height[k - 1])
            };
            return [at(speed * t), at(speed * (t - delay))];
        }
        let prof = |tt: f64| -> f64 {
            match *self {
                Self::RoadSine {
                    amplitude, frequency, ..
                } => amplitude * (2.0 * std::f64::consts::PI * frequency * tt).sin(),
                Self::RoadStep { height, .. } if tt >= 0.0 => height,
                Self::RoadBump { height, duration, .. } if (0.0..=duration).contains(&tt) => {
                    0.5 * height * (1.0 - (2.0 * std::f64::consts::PI * tt / duration).cos())
                }
                _ => 0.0,
            }
        };
        let delay = match *self {
            Self::RoadSine { delay, .. } | Self::RoadStep { delay, .. } | Self::RoadBump { delay, .. } => delay,
            _ => 0.0,
        };
        let rear = if t >= delay { prof(t - delay) } else { 0.0 };
        [prof(t), rear]
    }

    /// A seeded realization of `road` as a profile of `length` metres sampled every
    /// `spacing` metres (the road's filter simulated exactly at the step `spacing/speed`),
    /// driven at `speed` with the rear `delay` seconds behind the front on the same track.
    pub fn random_profile(
        road: &rideheight_vehicle::road::RoadModel,
        speed: f64,
        length: f64,
        spacing: f64,
        delay: f64,
        seed: u64,
    ) -> Result<Self, ControlError> {
        if !(speed > 0.0 && length > 0.0 && spacing > 0.0 && spacing < length && length.is_finite()) {
            return Err(ControlError::Invalid {
                what: "road profile".into(),
                value: format!("{length} m every {spacing} m at {speed} m/s"),
                allowed: "positive, finite, spacing < length".into(),
            });
        }
        let n = (length / spacing).round() as usize;
        let a = Mat::from_element(1, 1, -road.pole);
        let w = Mat::from_element(1, 1, road.intensity);
        let d = Discretized::new(&a, &Mat::zeros(1, 0), spacing / speed, Some(&w))?;
        // Start in the stationary distribution so the profile has no transient.
        let mut rng = rand_chacha_like::Rng::new(seed ^ 0xA5A5);
        let x0 = [road.rms() * rng.normal()];
        let tr = simulate(&d, &x0, n, |_, _, _| {}, seed);
        Ok(Self::Profile {
            name: format!(
                "{}-seed{seed}",
                road.name.split(" at ").next().unwrap_or("road").replace(' ', "-")
            ),
            distance: (0..=n).map(|k| k as f64 * spacing).collect(),
            height: tr.x.row(0).iter().copied().collect(),
            speed,
            delay,
        })
    }

    /// A measured profile from CSV text with columns distance (m) and height (m), an optional
    /// header line, distances strictly increasing.
    pub fn profile_from_csv(name: &str, text: &str, speed: f64, delay: f64) -> Result<Self, ProfileError> {
        let mut v = Self::profiles_from_csv(name, text, speed, delay, 1..=1)?;
        Ok(v.remove(0))
    }

    /// Measured profiles of several wheel tracks from one CSV text: a distance (m) and one
    /// height (m) per track on each line (as many tracks as `tracks` allows, the same on every
    /// line), an optional header line, distances strictly increasing; one [`Scenario::Profile`]
    /// per height column, in order (for the full car: left, right).
    pub fn profiles_from_csv(
        name: &str,
        text: &str,
        speed: f64,
        delay: f64,
        tracks: std::ops::RangeInclusive<usize>,
    ) -> Result<Vec<Self>, ProfileError> {
        let per_line = if tracks.start() == tracks.end() {
            format!("{} numbers per line", tracks.start() + 1)
        } else {
            format!(
                "{} to {} numbers per line (the same on every line)",
                tracks.start() + 1,
                tracks.end() + 1
            )
        };
        let allowed = if *tracks.end() == 1 {
            format!("{per_line}, distance (m) and height (m), distances strictly increasing")
        } else {
            format!("{per_line}, distance (m) and a height (m) per track, distances strictly increasing")
        };
        let bad = |line: usize, what: String| ProfileError {
            place: format!("{name} line {line}"),
            value: what,
            allowed: allowed.clone(),
        };
        let mut distance = Vec::new();
        let mut heights: Vec<Vec<f64>> = Vec::new();
        for (i, l) in text.lines().enumerate() {
            let l = l.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            let parts: Vec<&str> = l.split([',', ';', '\t', ' ']).filter(|p| !p.is_empty()).collect();
            let nums: Option<Vec<f64>> = parts.iter().map(|p| p.parse::<f64>().ok()).collect();
            match nums {
                None if distance.is_empty() && i == 0 => continue, // header
                None => return Err(bad(i + 1, format!("{l:?}"))),
                Some(v)
                    if !tracks.contains(&(v.len().max(1) - 1))
                        || (!heights.is_empty() && v.len() - 1 != heights.len())
                        || !v.iter().all(|x| x.is_finite()) =>
                {
                    return Err(bad(i + 1, format!("{l:?}")));
                }
                Some(v) => {
                    if distance.last().is_some_and(|&d| v[0] <= d) {
                        return Err(bad(
                            i + 1,
                            format!("distance {} after {}", v[0], distance.last().unwrap()),
                        ));
                    }
                    if heights.is_empty() {
                        heights = vec![Vec::new(); v.len() - 1];
                    }
                    distance.push(v[0]);
                    for (h, x) in heights.iter_mut().zip(&v[1..]) {
                        h.push(*x);
                    }
                }
            }
        }
        if distance.len() < 2 {
            return Err(ProfileError {
                place: name.into(),
                value: format!("{} points", distance.len()),
                allowed: "at least two points".into(),
            });
        }
        let k = heights.len();
        Ok(heights
            .into_iter()
            .enumerate()
            .map(|(j, height)| Self::Profile {
                name: if k == 1 {
                    name.into()
                } else {
                    format!("{name} track {}", j + 1)
                },
                distance: distance.clone(),
                height,
                speed,
                delay,
            })
            .collect())
    }
}

/// A measured road profile (CSV) that cannot be read: where (the file and line), what it
/// holds there, and what is allowed.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{place} = {value} is not allowed: {allowed}")]
pub struct ProfileError {
    /// The file, and the line where there is one.
    pub place: String,
    /// What it holds there.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

/// Sampled closed-loop response.
#[derive(Clone, Debug)]
pub struct Response {
    /// Times (s).
    pub t: Vec<f64>,
    /// Outputs (p × N+1): CPDP (m), pitch (rad).
    pub y: Mat,
    /// Actuator forces (m × N+1), N.
    pub u: Mat,
    /// Road under the axles (q × N+1), m.
    pub w: Mat,
    /// Plant states (n × N+1).
    pub x: Mat,
}

/// Number of steps of `h` in `duration`, after checking both (shared by every simulation).
pub fn step_count(duration: f64, h: f64) -> Result<usize, ControlError> {
    if !(duration > 0.0 && duration.is_finite()) {
        return Err(ControlError::Invalid {
            what: "duration".into(),
            value: format!("{duration} s"),
            allowed: "a finite number of seconds > 0".into(),
        });
    }
    if !(h > 0.0 && h.is_finite() && h <= duration) {
        return Err(ControlError::Invalid {
            what: "time step".into(),
            value: format!("{h} s"),
            allowed: format!("a number of seconds > 0 and ≤ the duration ({duration} s)"),
        });
    }
    Ok((duration / h).round() as usize)
}

/// Simulates `scenario` for `duration` seconds at step `h` (output every step).
pub fn run(
    sys: &StateSpace,
    a_d: &Mat,
    reg: &Regulator,
    scenario: &Scenario,
    duration: f64,
    h: f64,
) -> Result<Response, ControlError> {
    let steps = step_count(duration, h)?;
    let n = sys.n();
    let q = sys.e.ncols();
    let acl = &sys.a - &sys.b * &reg.f1;
    match scenario {
        Scenario::WhiteNoiseRoad { rms, seed } => {
            let (d, z0) = white_noise_loop(sys, reg, &acl, a_d, *rms, *seed, h)?;
            let tr = simulate(&d, &z0, steps, |_, _, _| {}, *seed);
            let x = tr.x.rows(0, n).into_owned();
            let w = tr.x.rows(n, q).into_owned();
            let y = apply_columns(&sys.c, &x);
            let u = apply_columns(&(-&reg.f1), &x) - apply_columns(&reg.f2, &w);
            Ok(Response { t: tr.t, y, u, w, x })
        }
        Scenario::InitialPitch { theta0 } => {
            // No road: the autonomous closed loop.
            let d = Discretized::new(&acl, &Mat::zeros(n, 0), h, None)?;
            let mut x0 = vec![0.0; n];
            x0[sys.state_index(rideheight_vehicle::halfcar::PITCH_STATE)?] = *theta0;
            let tr = simulate(&d, &x0, steps, |_, _, _| {}, 0);
            let w = Mat::zeros(q, steps + 1);
            let y = apply_columns(&sys.c, &tr.x);
            let u = apply_columns(&(-&reg.f1), &tr.x);
            Ok(Response {
                t: tr.t,
                y,
                u,
                w,
                x: tr.x,
            })
        }
        _ => {
            let d = Discretized::new(&acl, &road_input_matrix(sys, reg, &acl), h, None)?;
            let tr = simulate(
                &d,
                &vec![0.0; n],
                steps,
                |_, t, v| v.copy_from_slice(&scenario.road(t)[..q]),
                0,
            );
            let mut w = Mat::zeros(q, steps + 1);
            for (k, &t) in tr.t.iter().enumerate() {
                let r = scenario.road(t);
                for i in 0..q {
                    w[(i, k)] = r[i];
                }
            }
            let mut tr = tr;
            if sys.e_rate.iter().any(|v| *v != 0.0) {
                tr.x += &sys.e_rate * &w;
            }
            let y = apply_columns(&sys.c, &tr.x);
            let u = apply_columns(&(-&reg.f1), &tr.x) - apply_columns(&reg.f2, &w);
            Ok(Response {
                t: tr.t,
                y,
                u,
                w,
                x: tr.x,
            })
        }
    }
}

/// The input matrix of a deterministic road held over each step. The tyre dampers feel the
/// road's velocity, `x' = A_cl·x + E_cl·w + E_rate·ẇ` with `E_cl = E − B·F2`; with
/// `ξ = x − E_rate·w` this is `ξ' = A_cl·ξ + (E_cl + A_cl·E_rate)·w`, which a zero-order hold
/// of `w` samples exactly, and the plant state is `x = ξ + E_rate·w` (a road step under a
/// damped tyre moves the wheel's velocity at once by `c_t·Δw/m_u`, the impulse of its
/// damper). Without tyre damping `E_rate = 0` and `ξ = x`.
fn road_input_matrix(sys: &StateSpace, reg: &Regulator, acl: &Mat) -> Mat {
    let ecl = &sys.e - &sys.b * &reg.f2;
    if sys.e_rate.iter().all(|v| *v == 0.0) {
        return ecl;
    }
    ecl + acl * &sys.e_rate
}

/// The most steps one simulation may take (duration/step ≤ this, so at most one more
/// sample): 10 s at 1 µs, about 3 GB of CSV when streamed to a file. Checked by
/// [`check_samples`].
pub const MAX_STEPS: usize = 10_000_000;

/// The closed loop on the white-noise road sampled at `h`, and its start: `z = [x; x_d]`,
/// `z' = [[A − BF1, E − BF2 + E_rate·A_d], [0, A_d]]·z + [E_rate; I]·r`, the road filter's
/// noise scaled so that each track `x_d' = −a·x_d + r` has the stationary RMS `rms` (variance
/// `W/(2a)`), and the start: the car at rest, the road drawn from its stationary distribution.
fn white_noise_loop(
    sys: &StateSpace,
    reg: &Regulator,
    acl: &Mat,
    a_d: &Mat,
    rms: f64,
    seed: u64,
    h: f64,
) -> Result<(Discretized, Vec<f64>), ControlError> {
    let (n, q) = (sys.n(), sys.e.ncols());
    let mut az = Mat::zeros(n + q, n + q);
    az.view_mut((0, 0), (n, n)).copy_from(acl);
    az.view_mut((0, n), (n, q))
        .copy_from(&(&sys.e - &sys.b * &reg.f2 + &sys.e_rate * a_d));
    az.view_mut((n, n), (q, q)).copy_from(a_d);
    let mut gz = Mat::zeros(n + q, q);
    gz.view_mut((0, 0), (n, q)).copy_from(&sys.e_rate);
    gz.view_mut((n, 0), (q, q)).copy_from(&Mat::identity(q, q));
    let wr = Mat::from_fn(q, q, |i, j| {
        if i == j {
            2.0 * (-a_d[(i, i)]).max(0.0) * rms * rms
        } else {
            0.0
        }
    });
    let wn = &gz * wr * gz.transpose();
    let d = Discretized::new(&az, &Mat::zeros(n + q, 0), h, Some(&wn))?;
    let mut z0 = vec![0.0; n + q];
    let mut rng = <rand_chacha_like::Rng>::new(seed);
    for i in 0..q {
        z0[n + i] = rms * rng.normal();
    }
    Ok((d, z0))
}

/// Number of steps of `h` in `duration` (as [`step_count`]), refusing more than
/// [`MAX_STEPS`] before any work.
pub fn check_samples(duration: f64, h: f64) -> Result<usize, ControlError> {
    let steps = step_count(duration, h)?;
    if steps > MAX_STEPS {
        return Err(ControlError::Invalid {
            what: "duration / time step".into(),
            value: format!("{duration} s at {h} s, {steps} steps"),
            allowed: format!(
                "at most {MAX_STEPS} steps; lengthen the step to at least {:.3e} s or shorten the duration to at most {:.6} s",
                duration / MAX_STEPS as f64,
                h * MAX_STEPS as f64
            ),
        });
    }
    Ok(steps)
}

/// One sample of a streamed response (see [`stream`]).
pub struct Sample<'a> {
    /// Index of the sample (0 ..= steps).
    pub k: usize,
    /// Time (s).
    pub t: f64,
    /// Plant states.
    pub x: &'a [f64],
    /// Outputs: CPDP (m), pitch (rad).
    pub y: &'a [f64],
    /// Actuator forces (N).
    pub u: &'a [f64],
    /// Road under the axles (m).
    pub w: &'a [f64],
}

impl Sample<'_> {
    /// The sample as a row of [`csv_header`]'s columns: `t`, the states, CPDP and pitch, the
    /// two forces, the road under the two axles.
    pub fn csv_row(&self, row: &mut Vec<f64>) {
        row.clear();
        row.push(self.t);
        row.extend_from_slice(self.x);
        row.extend_from_slice(&self.y[..2]);
        row.extend_from_slice(&self.u[..2]);
        row.extend_from_slice(&self.w[..2]);
    }
}

/// The columns of a streamed half-car response (`rideheight simulate`): `t_s`, each state as
/// `name_unit` (`/` written `per`), then `cpdp_m, pitch_rad, F_f_N, F_r_N, w_f_m, w_r_m`.
pub fn csv_header(sys: &StateSpace) -> Vec<String> {
    let mut header: Vec<String> = vec!["t_s".into()];
    header.extend(
        sys.states
            .iter()
            .map(|s| format!("{}_{}", s.name, s.unit.replace('/', "per"))),
    );
    header.extend(
        ["cpdp_m", "pitch_rad", "F_f_N", "F_r_N", "w_f_m", "w_r_m"]
            .iter()
            .map(|s| s.to_string()),
    );
    header
}

/// Rows of a matrix, contiguous (for the per-sample products, summed in the order
/// [`apply_columns`] uses).
fn row_major(m: &Mat) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| m[(i, j)])
        .collect()
}

fn dot_rows(rows: &[f64], n: usize, x: &[f64], out: &mut [f64]) {
    if n == 0 {
        out.fill(0.0);
        return;
    }
    for (o, row) in out.iter_mut().zip(rows.chunks_exact(n)) {
        *o = row.iter().zip(x).map(|(a, b)| a * b).sum();
    }
}

/// [`run`], streamed: the same samples (bit for bit), handed to `sink` one at a time instead of
/// stored, so that the length of a run is bounded by [`MAX_STEPS`] and not by memory.
/// Returns the number of samples.
pub fn stream<E: From<ControlError>>(
    sys: &StateSpace,
    a_d: &Mat,
    reg: &Regulator,
    scenario: &Scenario,
    duration: f64,
    h: f64,
    mut sink: impl FnMut(&Sample) -> Result<(), E>,
) -> Result<usize, E> {
    let steps = check_samples(duration, h)?;
    let n = sys.n();
    let q = sys.e.ncols();
    let p = sys.c.nrows();
    let m = sys.m();
    let acl = &sys.a - &sys.b * &reg.f1;
    let c = row_major(&sys.c);
    let f1 = row_major(&(-&reg.f1));
    let f2 = row_major(&reg.f2);
    let (mut y, mut u, mut u2) = (vec![0.0; p], vec![0.0; m], vec![0.0; m]);
    let mut w = vec![0.0; q];
    let mut emit = |k: usize, x: &[f64], w: &[f64], with_road: bool| -> Result<(), E> {
        dot_rows(&c, n, x, &mut y);
        dot_rows(&f1, n, x, &mut u);
        if with_road {
            dot_rows(&f2, q, w, &mut u2);
            for (a, b) in u.iter_mut().zip(&u2) {
                *a -= b;
            }
        }
        sink(&Sample {
            k,
            t: k as f64 * h,
            x,
            y: &y,
            u: &u,
            w,
        })
    };
    match scenario {
        Scenario::WhiteNoiseRoad { rms, seed } => {
            let (d, mut z) = white_noise_loop(sys, reg, &acl, a_d, *rms, *seed, h)?;
            let mut next = vec![0.0; n + q];
            let mut st = Stepper::new(&d, *seed);
            for k in 0..=steps {
                emit(k, &z[..n], &z[n..], true)?;
                if k < steps {
                    st.step(k, &z, &mut next, |_, _, _| {});
                    std::mem::swap(&mut z, &mut next);
                }
            }
        }
        Scenario::InitialPitch { theta0 } => {
            let d = Discretized::new(&acl, &Mat::zeros(n, 0), h, None)?;
            let mut x = vec![0.0; n];
            x[sys
                .state_index(rideheight_vehicle::halfcar::PITCH_STATE)
                .map_err(ControlError::from)?] = *theta0;
            let mut next = vec![0.0; n];
            let mut st = Stepper::new(&d, 0);
            for k in 0..=steps {
                emit(k, &x, &w, false)?;
                if k < steps {
                    st.step(k, &x, &mut next, |_, _, _| {});
                    std::mem::swap(&mut x, &mut next);
                }
            }
        }
        _ => {
            let d = Discretized::new(&acl, &road_input_matrix(sys, reg, &acl), h, None)?;
            let rate = (sys.e_rate.iter().any(|v| *v != 0.0)).then(|| row_major(&sys.e_rate));
            let mut x = vec![0.0; n];
            let mut plant = vec![0.0; n];
            let mut next = vec![0.0; n];
            let mut st = Stepper::new(&d, 0);
            for k in 0..=steps {
                let t = k as f64 * h;
                w.copy_from_slice(&scenario.road(t)[..q]);
                match &rate {
                    // The plant state x = ξ + E_rate·w (see `road_input_matrix`).
                    Some(er) => {
                        dot_rows(er, q, &w, &mut plant);
                        for (p, xi) in plant.iter_mut().zip(&x) {
                            *p += xi;
                        }
                        emit(k, &plant, &w, true)?;
                    }
                    None => emit(k, &x, &w, true)?,
                }
                if k < steps {
                    st.step(k, &x, &mut next, |_, t, v| v.copy_from_slice(&scenario.road(t)[..q]));
                    std::mem::swap(&mut x, &mut next);
                }
            }
        }
    }
    Ok(steps + 1)
}

/// A tiny seeded generator (SplitMix64, S. Vigna) for the initial road state (independent of
/// the simulation's stream) and the aero runs' road realisations.
pub(crate) mod rand_chacha_like {
    pub struct Rng(u64);
    impl Rng {
        pub fn new(seed: u64) -> Self {
            Self(seed ^ 0x9E37_79B9_7F4A_7C15)
        }
        /// Uniform on (0, 1).
        pub fn next(&mut self) -> f64 {
            // SplitMix64
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
        pub fn normal(&mut self) -> f64 {
            let (u1, u2) = (self.next(), self.next());
            (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        }
    }
}

/// Metrics of an initial-condition response.
#[derive(Clone, Debug, Serialize)]
pub struct Metrics {
    /// max |F_f| (N).
    pub peak_front_force: f64,
    /// max |F_r| (N).
    pub peak_rear_force: f64,
    /// Signed F_f at its first extremum (within the first 0.2 s), and when (s).
    pub early_front_force: (f64, f64),
    /// Time after which |pitch| stays within 2 % of |θ0| (s).
    pub pitch_settling: f64,
    /// Time after which |CPDP| stays within 2 % of its peak (s).
    pub cpdp_settling: f64,
    /// Time after which both forces stay within 2 % of their peaks (s).
    pub force_settling: f64,
    /// ∫ pitch² dt (rad²·s).
    pub pitch_ise: f64,
    /// ∫ CPDP² dt (m²·s).
    pub cpdp_ise: f64,
    /// max |CPDP| (m).
    pub peak_cpdp: f64,
}

fn settling(t: &[f64], v: impl Iterator<Item = f64>, band: f64) -> f64 {
    let mut last = 0usize;
    for (k, x) in v.enumerate() {
        if x.abs() > band {
            last = k + 1;
        }
    }
    if last >= t.len() {
        f64::INFINITY
    } else {
        t[last.min(t.len() - 1)]
    }
}

impl Metrics {
    /// Computes the metrics of an initial-pitch response.
    pub fn of(r: &Response, theta0: f64) -> Self {
        let ff = |k: usize| r.u[(0, k)];
        let npts = r.t.len();
        let h = if npts > 1 { r.t[1] - r.t[0] } else { 0.0 };
        let peak_f = (0..npts).map(|k| ff(k).abs()).fold(0.0, f64::max);
        let peak_r = (0..npts).map(|k| r.u[(1, k)].abs()).fold(0.0, f64::max);
        // First extremum of F_f after t = 0, within 0.2 s.
        let kmax = npts.min((0.2 / h.max(1e-12)) as usize + 1);
        let mut early = (ff(0), 0.0);
        for k in 1..kmax.saturating_sub(1) {
            let (a, b, c) = (ff(k - 1), ff(k), ff(k + 1));
            if (b - a) * (c - b) <= 0.0 && (b - a).abs() + (c - b).abs() > 0.0 {
                early = (b, r.t[k]);
                break;
            }
        }
        let peak_cpdp = r.y.row(0).amax();
        let pitch_s = settling(&r.t, r.y.row(1).iter().copied(), 0.02 * theta0.abs());
        let cpdp_s = settling(&r.t, r.y.row(0).iter().copied(), 0.02 * peak_cpdp);
        let f_s = settling(&r.t, r.u.row(0).iter().copied(), 0.02 * peak_f).max(settling(
            &r.t,
            r.u.row(1).iter().copied(),
            0.02 * peak_r,
        ));
        let ise = |row: usize| r.y.row(row).iter().map(|v| v * v).sum::<f64>() * h;
        Self {
            peak_front_force: peak_f,
            peak_rear_force: peak_r,
            early_front_force: early,
            pitch_settling: pitch_s,
            cpdp_settling: cpdp_s,
            force_settling: f_s,
            pitch_ise: ise(1),
            cpdp_ise: ise(0),
            peak_cpdp,
        }
    }
}

/// [`Metrics`] computed in one pass over the samples of an initial-pitch response, as they are
/// simulated, storing nothing: the same numbers as [`Metrics::of`] on the stored response.
///
/// The settling times are measured against bands that depend on peaks known only at the end
/// (2 % of the peak CPDP and forces). They need no history: the sample that sets the final
/// peak lies above the final band itself, so everything before it is irrelevant. Each band is
/// therefore taken against the running peak, and the last sample above it is forgotten when
/// the peak grows; from the final peak on, the running band is the final one.
#[derive(Clone, Debug)]
pub struct MetricsStream {
    samples: usize,
    step: f64,
    h: f64,
    kmax: usize,
    k: usize,
    pitch_band: f64,
    peak_f: f64,
    peak_r: f64,
    peak_cpdp: f64,
    band_f: f64,
    band_r: f64,
    band_cpdp: f64,
    last_f: usize,
    last_r: usize,
    last_cpdp: usize,
    last_pitch: usize,
    ff: [f64; 2],
    early: (f64, f64),
    early_open: bool,
    ise_pitch: f64,
    ise_cpdp: f64,
}

impl MetricsStream {
    /// An accumulator for `samples` samples (steps + 1) taken every `step` seconds from
    /// t = 0, of the response to the initial pitch `theta0`.
    pub fn new(theta0: f64, step: f64, samples: usize) -> Self {
        // As `Metrics::of` reads the step off the time column: t[1] − t[0].
        let h = if samples > 1 { step - 0.0 } else { 0.0 };
        Self {
            samples,
            step,
            h,
            kmax: samples.min((0.2 / h.max(1e-12)) as usize + 1),
            k: 0,
            pitch_band: 0.02 * theta0.abs(),
            peak_f: 0.0,
            peak_r: 0.0,
            peak_cpdp: 0.0,
            band_f: 0.0,
            band_r: 0.0,
            band_cpdp: 0.0,
            last_f: 0,
            last_r: 0,
            last_cpdp: 0,
            last_pitch: 0,
            ff: [0.0; 2],
            early: (0.0, 0.0),
            early_open: true,
            ise_pitch: -0.0,
            ise_cpdp: -0.0,
        }
    }

    /// The next sample: outputs `y` = (CPDP, pitch) and forces `u` = (F_f, F_r).
    #[inline(always)]
    pub fn push(&mut self, y: [f64; 2], u: [f64; 2]) {
        let k = self.k;
        let [cpdp, pitch] = y;
        let [ff, fr] = u;
        // First extremum of F_f after t = 0 within 0.2 s: sample k − 1 between k − 2 and k.
        if k == 0 {
            self.early = (ff, 0.0);
        } else if k >= 2 && self.early_open {
            let j = k - 1;
            if j < self.kmax.saturating_sub(1) {
                let [a, b] = self.ff;
                let c = ff;
                if (b - a) * (c - b) <= 0.0 && (b - a).abs() + (c - b).abs() > 0.0 {
                    self.early = (b, j as f64 * self.step);
                    self.early_open = false;
                }
            } else {
                self.early_open = false;
            }
        }
        self.ff = [self.ff[1], ff];
        // A peak, its band and the last sample above the band. (`a > peak` is `f64::max`'s
        // fold: `a = |v|` is never −0, and a NaN sample changes neither.)
        #[inline(always)]
        fn track(v: f64, peak: &mut f64, band: &mut f64, last: &mut usize, k: usize) {
            let a = v.abs();
            if a > *peak {
                *peak = a;
                *band = 0.02 * a;
                *last = 0;
            }
            if a > *band {
                *last = k + 1;
            }
        }
        track(ff, &mut self.peak_f, &mut self.band_f, &mut self.last_f, k);
        track(fr, &mut self.peak_r, &mut self.band_r, &mut self.last_r, k);
        track(cpdp, &mut self.peak_cpdp, &mut self.band_cpdp, &mut self.last_cpdp, k);
        if pitch.abs() > self.pitch_band {
            self.last_pitch = k + 1;
        }
        self.ise_pitch += pitch * pitch;
        self.ise_cpdp += cpdp * cpdp;
        self.k = k + 1;
    }

    /// The metrics of the samples pushed (all `samples` of them).
    pub fn finish(&self) -> Metrics {
        debug_assert_eq!(self.k, self.samples, "MetricsStream: not every sample was pushed");
        let settle = |last: usize| {
            if last >= self.samples {
                f64::INFINITY
            } else {
                last as f64 * self.step
            }
        };
        Metrics {
            peak_front_force: self.peak_f,
            peak_rear_force: self.peak_r,
            early_front_force: self.early,
            pitch_settling: settle(self.last_pitch),
            cpdp_settling: settle(self.last_cpdp),
            force_settling: settle(self.last_f).max(settle(self.last_r)),
            pitch_ise: self.ise_pitch * self.h,
            cpdp_ise: self.ise_cpdp * self.h,
            peak_cpdp: self.peak_cpdp,
        }
    }
}

/// The metrics of the initial-pitch response of `reg` (as [`run`] then [`Metrics::of`], the
/// same numbers), computed while simulating: no trajectory is stored, nothing is allocated
/// per step.
pub fn initial_pitch_metrics(
    sys: &StateSpace,
    reg: &Regulator,
    theta0: f64,
    duration: f64,
    h: f64,
) -> Result<Metrics, ControlError> {
    let steps = step_count(duration, h)?;
    let n = sys.n();
    let (p, m) = (sys.c.nrows(), sys.m());
    if n < 7 || p < 2 || m < 2 {
        return Err(ControlError::Invalid {
            what: "initial-pitch metrics".into(),
            value: format!("{n} states, {p} outputs, {m} inputs"),
            allowed: "the half-car: pitch as state 7, outputs CPDP and pitch, two forces".into(),
        });
    }
    let acl = &sys.a - &sys.b * &reg.f1;
    let d = Discretized::new(&acl, &Mat::zeros(n, 0), h, None)?;
    let mut x0 = vec![0.0; n];
    x0[6] = theta0;
    // Outputs then forces, one stacked matrix: [C; −F1].
    let mut out = Mat::zeros(p + m, n);
    out.view_mut((0, 0), (p, n)).copy_from(&sys.c);
    out.view_mut((p, 0), (m, n)).copy_from(&(-&reg.f1));
    let mut acc = MetricsStream::new(theta0, h, steps + 1);
    stream_outputs(
        &d,
        &x0,
        steps,
        &out,
        #[inline(always)]
        |_, v| acc.push([v[0], v[1]], [v[p], v[p + 1]]),
    );
    Ok(acc.finish())
}

/// The largest actuator force `max_k ‖u_k‖_∞` of the initial-pitch response of `reg` (as
/// `run(…).u.amax()`, the same number), computed while simulating, storing nothing.
pub fn initial_pitch_peak_force(
    sys: &StateSpace,
    reg: &Regulator,
    theta0: f64,
    duration: f64,
    h: f64,
) -> Result<f64, ControlError> {
    let steps = step_count(duration, h)?;
    let n = sys.n();
    let acl = &sys.a - &sys.b * &reg.f1;
    let d = Discretized::new(&acl, &Mat::zeros(n, 0), h, None)?;
    let mut x0 = vec![0.0; n];
    x0[6] = theta0;
    let mut peak = 0.0f64;
    stream_outputs(
        &d,
        &x0,
        steps,
        &(-&reg.f1),
        #[inline(always)]
        |_, u| {
            for &v in u {
                // `amax`'s fold: |v| is never −0, a NaN changes nothing.
                if v.abs() > peak {
                    peak = v.abs();
                }
            }
        },
    );
    Ok(peak)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rideheight_control::{Weights, design_lqr_feedforward};
    use rideheight_vehicle::{HalfCarParams, model, road_filter};

    #[test]
    fn streaming_gives_the_stored_response_bit_for_bit() {
        let p = HalfCarParams::march_83c();
        let sys = model(&p);
        let ad = road_filter(&p);
        let reg = design_lqr_feedforward(&sys, &ad, &Weights::rho(1e6, 2, 2)).unwrap();
        let delay = p.wheelbase() / p.speed;
        for sc in [
            Scenario::InitialPitch { theta0: 0.1 },
            Scenario::RoadSine {
                amplitude: 0.0254,
                frequency: 5.0,
                delay,
            },
            Scenario::RoadBump {
                height: 0.0254,
                duration: 0.05,
                delay,
            },
            Scenario::WhiteNoiseRoad { rms: 0.01, seed: 3 },
        ] {
            let r = run(&sys, &ad, &reg, &sc, 0.5, 1e-3).unwrap();
            let mut k_seen = 0;
            let n = stream(&sys, &ad, &reg, &sc, 0.5, 1e-3, |s| -> Result<(), ControlError> {
                assert_eq!(s.t, r.t[s.k]);
                assert_eq!(s.x, r.x.column(s.k).as_slice(), "{} x at {}", sc.label(), s.k);
                assert_eq!(s.y, r.y.column(s.k).as_slice(), "{} y at {}", sc.label(), s.k);
                assert_eq!(s.u, r.u.column(s.k).as_slice(), "{} u at {}", sc.label(), s.k);
                assert_eq!(s.w, r.w.column(s.k).as_slice(), "{} w at {}", sc.label(), s.k);
                k_seen += 1;
                Ok(())
            })
            .unwrap();
            assert_eq!(n, r.t.len());
            assert_eq!(k_seen, n);
        }
    }

    fn assert_metrics_equal(s: &Metrics, r: &Metrics, what: &str) {
        // Bit for bit, the integrals too: the same products summed in the same order.
        assert_eq!(s.peak_front_force, r.peak_front_force, "{what}: peak F_f");
        assert_eq!(s.peak_rear_force, r.peak_rear_force, "{what}: peak F_r");
        assert_eq!(s.peak_cpdp, r.peak_cpdp, "{what}: peak CPDP");
        assert_eq!(s.early_front_force, r.early_front_force, "{what}: early F_f");
        assert_eq!(s.pitch_settling, r.pitch_settling, "{what}: pitch settling");
        assert_eq!(s.cpdp_settling, r.cpdp_settling, "{what}: CPDP settling");
        assert_eq!(s.force_settling, r.force_settling, "{what}: force settling");
        assert_eq!(s.pitch_ise, r.pitch_ise, "{what}: pitch ISE");
        assert_eq!(s.cpdp_ise, r.cpdp_ise, "{what}: CPDP ISE");
    }

    #[test]
    fn streamed_metrics_equal_metrics_of_the_stored_response() {
        let p = HalfCarParams::march_83c();
        let sys = model(&p);
        let ad = road_filter(&p);
        for rho in [1.0, 31.6, 1e3, 1e5, 1e6, 3.2e7, 1e9] {
            let reg = design_lqr_feedforward(&sys, &ad, &Weights::rho(rho, 2, 2)).unwrap();
            for (theta0, duration, h) in [
                (0.1, 10.0, 1e-3),
                (-0.05, 2.0, 5e-4),
                (0.1, 0.3, 1e-2),
                (0.1, 1e-3, 1e-3),
            ] {
                let r = run(&sys, &ad, &reg, &Scenario::InitialPitch { theta0 }, duration, h).unwrap();
                let stored = Metrics::of(&r, theta0);
                // The fast path: only the chassis states are stepped (the wheels feed nothing
                // back and are read by nothing), with the same numbers.
                let acl = &sys.a - &sys.b * &reg.f1;
                let d = Discretized::new(&acl, &Mat::zeros(8, 0), h, None).unwrap();
                let mut out = Mat::zeros(4, 8);
                out.view_mut((0, 0), (2, 8)).copy_from(&sys.c);
                out.view_mut((2, 0), (2, 8)).copy_from(&(-&reg.f1));
                assert_eq!(rideheight_control::output_states(&d.phi, &out), [2, 3, 6, 7]);
                let streamed = initial_pitch_metrics(&sys, &reg, theta0, duration, h).unwrap();
                let what = format!("rho = {rho}, theta0 = {theta0}, {duration} s at {h} s");
                assert_metrics_equal(&streamed, &stored, &what);
                // The settling times are real ones, not the trivial 0, at the paper's run; one early
                // extremum lies inside the 0.2 s window (ρ = 3.2e7).
                if duration == 10.0 {
                    assert!(stored.cpdp_settling > 0.0 && stored.cpdp_settling < 10.0, "{what}");
                    assert!(stored.force_settling > 0.0 && stored.force_settling < 10.0, "{what}");
                    // At small ρ the pitch has not settled in 10 s (∞); from 1e5 on it has.
                    assert_eq!(stored.pitch_settling.is_finite(), rho >= 1e5, "{what}");
                }
            }
        }
    }

    #[test]
    fn streamed_peak_force_equals_the_stored_response() {
        let p = HalfCarParams::march_83c();
        let sys = model(&p);
        let ad = road_filter(&p);
        for rho in [1.0, 1e3, 1e6, 1e9] {
            let mut reg = design_lqr_feedforward(&sys, &ad, &Weights::rho(rho, 2, 2)).unwrap();
            reg.f2 = Mat::zeros(2, 2);
            let r = run(&sys, &ad, &reg, &Scenario::InitialPitch { theta0: 0.1 }, 10.0, 1e-3).unwrap();
            let streamed = initial_pitch_peak_force(&sys, &reg, 0.1, 10.0, 1e-3).unwrap();
            assert_eq!(streamed, r.u.amax(), "rho = {rho}");
        }
    }

    #[test]
    fn metrics_stream_handles_late_peaks_and_unsettled_ends() {
        // Synthetic samples whose peaks come late (the band rises after the samples that were
        // above the early band) or never settle, against `Metrics::of` on the same samples.
        let h = 1e-2;
        let signals: [fn(f64) -> [f64; 4]; 4] = [
            |t| {
                [
                    (t * 3.0).sin() * t,
                    0.1 * (-t).exp(),
                    50.0 * (t * 7.0).cos() * (1.0 + t),
                    -(t * t),
                ]
            },
            |t| {
                [
                    (-t).exp(),
                    0.1 * (-2.0 * t).exp() * (t * 9.0).cos(),
                    100.0 * (-t).exp() * (t * 20.0).sin(),
                    3.0,
                ]
            },
            |t| [0.0, 0.0, 0.0, 0.0 * t],
            |t| {
                [
                    if t > 0.5 { 1.0 } else { 1e-3 },
                    (t * 40.0).sin(),
                    if t < 0.05 { t } else { 0.05 - t },
                    (t * 2.0).cos(),
                ]
            },
        ];
        for (i, f) in signals.iter().enumerate() {
            for samples in [1usize, 2, 3, 25, 400] {
                let t: Vec<f64> = (0..samples).map(|k| k as f64 * h).collect();
                let v: Vec<[f64; 4]> = t.iter().map(|&t| f(t)).collect();
                let y = Mat::from_fn(2, samples, |i, k| v[k][i]);
                let u = Mat::from_fn(2, samples, |i, k| v[k][2 + i]);
                let r = Response {
                    t: t.clone(),
                    y,
                    u,
                    w: Mat::zeros(2, samples),
                    x: Mat::zeros(8, samples),
                };
                let mut acc = MetricsStream::new(0.1, h, samples);
                for s in &v {
                    acc.push([s[0], s[1]], [s[2], s[3]]);
                }
                assert_metrics_equal(
                    &acc.finish(),
                    &Metrics::of(&r, 0.1),
                    &format!("signal {i}, {samples} samples"),
                );
            }
        }
    }

    #[test]
    fn too_many_samples_are_refused_before_any_work() {
        let e = check_samples(10.0, 1e-9).unwrap_err();
        assert!(e.to_string().contains("at most 10000000 steps"), "{e}");
        assert_eq!(check_samples(10.0, 1e-6).unwrap(), 10_000_000);
        assert_eq!(check_samples(10.0, 1e-3).unwrap(), 10_000);
    }
}
