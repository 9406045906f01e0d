//! Time responses of a full-car design ([`crate::fullcar::FullCarDesign`]), sampled exactly
//! (zero-order hold through the matrix exponential) at a chosen step and streamed one sample
//! at a time, so that a run is bounded by [`crate::scenario::MAX_STEPS`] and not by memory.
//!
//! - **An initial state** by name (`pitch`, `roll`, `heave`, …), the car otherwise at rest
//!   and no road: the autonomous closed loop `x' = (A − B·F1)·x`.
//! - **A deterministic road per side**: the left and the right wheel track each follow one of
//!   the half-car's road scenarios ([`Scenario`]: sine, step, bump, measured or random
//!   profile), the rear wheels on the front's track `delay` later, exactly; a side without
//!   one is level. The road enters through the tyres, `x' = A_cl·x + E·w + E_rate·ẇ`, sampled
//!   as `ξ = x − E_rate·w` (the tyre dampers' impulse at each change of the held road; see
//!   [`crate::scenario`]). The control is the feedback `u = −F1·x` alone: the road
//!   feedforward `F2` acts on the states of the random road's model (its coherence filters
//!   and the rear's Padé delay), which a given profile does not define.
//! - **The design's random road**: the four correlated tracks of
//!   [`rideheight_vehicle::four_tracks`] as white noise through their model, the closed loop
//!   `z = [x; x_r]` of [`crate::fullcar::stationary`] with the feedforward on the road states,
//!   from the car at rest on a road drawn from its stationary distribution (seeded).

use crate::StudyError;
use crate::fullcar::FullCarDesign;
use crate::scenario::{Scenario, check_samples};
use rideheight_control::sim::psd_factor;
use rideheight_control::{ControlError, Discretized, Mat, Stepper};
use rideheight_vehicle::four_tracks::FourTracks;
use serde::Serialize;

/// What the full car is subjected to.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum FullScenario {
    /// The car released from one state displaced (by name, in the state's unit), no road.
    Initial {
        /// The state, e.g. `pitch` or `roll`.
        state: String,
        /// Its initial value.
        value: f64,
    },
    /// A road under each side's wheels (`None`: level), the rear on the front's track.
    Road {
        /// Under the left wheels.
        left: Option<Scenario>,
        /// Under the right wheels.
        right: Option<Scenario>,
    },
    /// The design's four-track random road, seeded.
    WhiteNoiseRoad {
        /// Seed of the road's noise and of its initial state.
        seed: u64,
    },
}

impl FullScenario {
    /// A short label for file names and legends.
    pub fn label(&self) -> String {
        match self {
            Self::Initial { state, value } => format!("initial-{state}-{value}"),
            Self::Road { left, right } => {
                let side = |s: &Option<Scenario>| s.as_ref().map_or("level".to_string(), |s| s.label());
                format!("left-{}-right-{}", side(left), side(right))
            }
            Self::WhiteNoiseRoad { seed } => format!("four-track-random-road-seed{seed}"),
        }
    }
}

/// One sample of a streamed full-car response.
pub struct FullSample<'a> {
    /// Index of the sample (0 ..= steps).
    pub k: usize,
    /// Time (s).
    pub t: f64,
    /// Plant states (in the order of the design's model).
    pub x: &'a [f64],
    /// Outputs (in the order of the model's outputs).
    pub y: &'a [f64],
    /// Actuator forces per corner (N).
    pub u: &'a [f64],
    /// Road heights under the four wheels, `[fl, fr, rl, rr]` (m).
    pub w: &'a [f64],
}

impl FullSample<'_> {
    /// The sample as a row of [`csv_header`]'s columns (`outputs`: the outputs it keeps).
    pub fn csv_row(&self, outputs: &[usize], row: &mut Vec<f64>) {
        row.clear();
        row.push(self.t);
        row.extend_from_slice(self.x);
        row.extend(outputs.iter().map(|&i| self.y[i]));
        row.extend_from_slice(self.u);
        row.extend_from_slice(self.w);
    }
}

/// Number of road tracks (`w_fl, w_fr, w_rl, w_rr`: the first columns of the model's `E`).
const TRACKS: usize = 4;

fn mul(m: &Mat, x: &[f64], out: &mut [f64]) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = (0..m.ncols()).map(|j| m[(i, j)] * x[j]).sum();
    }
}

/// Streams the response of `d` (designed on `road`) to `scenario` for `duration` seconds at
/// step `h` into `sink` (module docs). Returns the number of samples.
pub fn stream<E: From<StudyError>>(
    d: &FullCarDesign,
    road: &FourTracks,
    scenario: &FullScenario,
    duration: f64,
    h: f64,
    mut sink: impl FnMut(&FullSample) -> Result<(), E>,
) -> Result<usize, E> {
    let steps = check_samples(duration, h).map_err(StudyError::from)?;
    let sys = &d.sys;
    let (n, m, p) = (sys.n(), sys.m(), sys.c.nrows());
    let acl = &sys.a - &sys.b * &d.regulator.f1;
    let f1 = -&d.regulator.f1;
    let (mut y, mut u) = (vec![0.0; p], vec![0.0; m]);
    let mut emit = |k: usize, x: &[f64], u: &[f64], w: &[f64], y: &mut [f64]| -> Result<(), E> {
        mul(&sys.c, x, y);
        sink(&FullSample {
            k,
            t: k as f64 * h,
            x,
            y,
            u,
            w,
        })
    };
    match scenario {
        FullScenario::Initial { state, value } => {
            let i = sys.state_index(state).map_err(StudyError::from)?;
            let dz = Discretized::new(&acl, &Mat::zeros(n, 0), h, None).map_err(StudyError::from)?;
            let (mut x, mut next) = (vec![0.0; n], vec![0.0; n]);
            x[i] = *value;
            let w = [0.0; TRACKS];
            let mut st = Stepper::new(&dz, 0);
            for k in 0..=steps {
                mul(&f1, &x, &mut u);
                emit(k, &x, &u, &w, &mut y)?;
                if k < steps {
                    st.step(k, &x, &mut next, |_, _, _| {});
                    std::mem::swap(&mut x, &mut next);
                }
            }
        }
        FullScenario::Road { left, right } => {
            let ew = sys.e.columns(0, TRACKS).into_owned();
            let er = sys.e_rate.columns(0, TRACKS).into_owned();
            let input = &ew + &acl * &er;
            let dz = Discretized::new(&acl, &input, h, None).map_err(StudyError::from)?;
            let heights = |t: f64| -> [f64; TRACKS] {
                let side = |s: &Option<Scenario>| s.as_ref().map_or([0.0, 0.0], |s| s.road_at(t));
                let (l, r) = (side(left), side(right));
                [l[0], r[0], l[1], r[1]]
            };
            let (mut xi, mut next, mut x) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let mut rate = vec![0.0; n];
            let mut st = Stepper::new(&dz, 0);
            for k in 0..=steps {
                let w = heights(k as f64 * h);
                mul(&er, &w, &mut rate);
                for ((x, a), b) in x.iter_mut().zip(&xi).zip(&rate) {
                    *x = a + b;
                }
                mul(&f1, &x, &mut u);
                emit(k, &x, &u, &w, &mut y)?;
                if k < steps {
                    st.step(k, &xi, &mut next, |_, t, v| v.copy_from_slice(&heights(t)));
                    std::mem::swap(&mut xi, &mut next);
                }
            }
        }
        FullScenario::WhiteNoiseRoad { seed } => {
            let rd = road.dynamics();
            let nr = rd.a.nrows();
            let f2r = d.regulator.f2.columns(0, d.road_states).into_owned();
            let (az, g) = crate::fullcar::road_loop(sys, &rd, &d.regulator.f1, &f2r);
            let noise = &g * &rd.w * g.transpose();
            let noise = (&noise + noise.transpose()) * 0.5;
            let dz = Discretized::new(&az, &Mat::zeros(n + nr, 0), h, Some(&noise)).map_err(StudyError::from)?;
            // The road's start: its stationary covariance, A_r·P + P·A_rᵀ + G·W·Gᵀ = 0.
            let gwg = &rd.g * &rd.w * rd.g.transpose();
            let pr = rideheight_equations::lyapunov(&rd.a, &((&gwg + gwg.transpose()) * 0.5))
                .map_err(|e| StudyError::from(ControlError::from(e)))?
                .x;
            let factor = psd_factor(&((&pr + pr.transpose()) * 0.5));
            let xi0 = rideheight_control::sim::gaussian_vector(seed ^ 0x5EED_F00D, factor.ncols());
            let mut z = vec![0.0; n + nr];
            for i in 0..nr {
                z[n + i] = (0..factor.ncols()).map(|j| factor[(i, j)] * xi0[j]).sum();
            }
            let mut next = vec![0.0; n + nr];
            let mut ur = vec![0.0; m];
            let mut w = [0.0; TRACKS];
            let mut st = Stepper::new(&dz, *seed);
            for k in 0..=steps {
                mul(&f1, &z[..n], &mut u);
                mul(&f2r, &z[n..], &mut ur);
                for (a, b) in u.iter_mut().zip(&ur) {
                    *a -= b;
                }
                mul(&rd.r, &z[n..], &mut w);
                emit(k, &z[..n], &u, &w, &mut y)?;
                if k < steps {
                    st.step(k, &z, &mut next, |_, _, _| {});
                    std::mem::swap(&mut z, &mut next);
                }
            }
        }
    }
    Ok(steps + 1)
}

/// The CSV header of a streamed response: time, the states, the outputs that are not a
/// state by another name (pitch, roll and heave are states already), the forces and the road
/// heights, each `name_unit` (units as in the model; `/` written `per`); with the outputs it
/// keeps, for [`FullSample::csv_row`].
pub fn csv_header(d: &FullCarDesign) -> (Vec<String>, Vec<usize>) {
    let sys = &d.sys;
    let col = |name: &str, unit: &str| format!("{name}_{}", unit.replace('/', "per"));
    let mut h = vec!["t_s".to_string()];
    h.extend(sys.states.iter().map(|s| col(&s.name, &s.unit)));
    let keep: Vec<usize> = (0..sys.outputs.len())
        .filter(|&i| !sys.states.iter().any(|s| s.name == sys.outputs[i].name))
        .collect();
    h.extend(keep.iter().map(|&i| col(&sys.outputs[i].name, &sys.outputs[i].unit)));
    h.extend(sys.inputs.iter().map(|s| col(&s.name, &s.unit)));
    h.extend(sys.disturbances.iter().take(TRACKS).map(|s| col(&s.name, &s.unit)));
    (h, keep)
}

/// Seeded left and right road profiles of `road`'s front pair of tracks, with their left–right
/// coherence ([`rideheight_vehicle::four_tracks`]): the tracks' model run along the road in
/// steps of `spacing` m (exact sampling with its white noise, from its stationary
/// distribution) for `length` m, each a [`Scenario::Profile`] whose rear wheels follow `delay`
/// s later, exactly.
pub fn random_track_profiles(
    road: &FourTracks,
    length: f64,
    spacing: f64,
    delay: f64,
    seed: u64,
) -> Result<(Scenario, Scenario), StudyError> {
    if !(length > 0.0 && spacing > 0.0 && length.is_finite() && length / spacing <= 1e7) {
        return Err(StudyError::Vehicle(rideheight_vehicle::VehicleError::BadValue {
            key: "random profile".into(),
            value: format!("{length} m every {spacing} m"),
            allowed: "a finite length and spacing greater than zero, at most 1e7 points".into(),
        }));
    }
    // The front pair alone: the model without the rear's delay has the front pair first.
    let front = FourTracks::new(road.road.clone(), road.track, road.speed, None)?;
    let rd = front.dynamics();
    let (a, g, r) = (
        rd.a.view((0, 0), (4, 4)).into_owned(),
        rd.g.view((0, 0), (4, 2)).into_owned(),
        rd.r.view((0, 0), (2, 4)).into_owned(),
    );
    let w = rd.w.view((0, 0), (2, 2)).into_owned();
    let h = spacing / road.speed;
    let gwg = &g * &w * g.transpose();
    let gwg = (&gwg + gwg.transpose()) * 0.5;
    let dz = Discretized::new(&a, &Mat::zeros(4, 0), h, Some(&gwg))?;
    let p = rideheight_equations::lyapunov(&a, &gwg)
        .map_err(|e| StudyError::from(ControlError::from(e)))?
        .x;
    let f = psd_factor(&((&p + p.transpose()) * 0.5));
    let xi = rideheight_control::sim::gaussian_vector(seed ^ 0x7EAC_0001, f.ncols());
    let x0: Vec<f64> = (0..4)
        .map(|i| (0..f.ncols()).map(|j| f[(i, j)] * xi[j]).sum())
        .collect();
    let steps = (length / spacing).ceil() as usize;
    let tr = rideheight_control::simulate(&dz, &x0, steps, |_, _, _| {}, seed);
    let heights = &r * &tr.x;
    let distance: Vec<f64> = (0..=steps).map(|k| k as f64 * spacing).collect();
    let side = |i: usize, name: &str| Scenario::Profile {
        name: format!("{name} track of {} (seed {seed})", road.road.name),
        distance: distance.clone(),
        height: heights.row(i).iter().copied().collect(),
        speed: road.speed,
        delay,
    };
    Ok((side(0, "left"), side(1, "right")))
}
