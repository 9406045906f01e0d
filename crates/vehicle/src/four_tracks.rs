//! Four wheel tracks for the full car: left and right tracks with a coherence between them,
//! the rear wheels on the front's tracks `wheelbase/V` later.
//!
//! # The coherence model
//!
//! Two parallel tracks a distance `B` apart on a road surface that is isotropic (its
//! statistics the same in every direction) are coherent at long wavelengths and independent at
//! short ones: for the ISO 8608 waviness `w = 2` the coherence is `γ(n) = x·K₁(x)`,
//! `x = 2π·n·B` (Dodds & Robson, "The description of road surface roughness", J. Sound Vib.
//! 31 (1973) 175–183; `K₁` the modified Bessel function of the second kind). That is no
//! rational function, so no finite state-space model has it. We use the rational coherence
//!
//! ```text
//! γ(n) = 1 / (1 + (n/n_c)²),   n_c = κ/(2π·B),  κ = 1.19,
//! ```
//!
//! the closest of its kind to the isotropic one (within 0.034 of `x·K₁(x)` at every
//! wavenumber: test `four_tracks`); rational coherence models of this kind fit measured
//! parallel tracks well (Kropáč & Múčka, "Model of coherence function of road unevenness in
//! parallel tracks for vehicle simulation", Vehicle System Dynamics 47 (2009)).
//!
//! It is realized by the mean `m` and half-difference `δ` of the two tracks, independent
//! processes with `w_L = m + δ`, `w_R = m − δ`: each is the road's own filtered white noise
//! `x' = −a·x + r` (so each track has exactly the road's spectrum `S`), shaped so that
//! `S_m = S·(1 + γ)/2` and `S_δ = S·(1 − γ)/2`: with `ω_c = 2π·n_c·V`,
//!
//! ```text
//! G_m(s) = (1 + s/(√2·ω_c)) / (1 + s/ω_c),   G_δ(s) = (s/ω_c) / (√2·(1 + s/ω_c)),
//! ```
//!
//! `|G_m|² = (1 + γ)/2`, `|G_δ|² = (1 − γ)/2`. Then `S_L = S_R = S` and
//! `Re S_LR / S = (|G_m|² − |G_δ|²) = γ`. The rear wheels follow the front's tracks through
//! the Padé approximant of the delay, each side on its own (the rear track width is taken as
//! the front's for the road: a narrower rear track runs inside the front's tracks, which this
//! model leaves out).

use crate::VehicleError;
use crate::road::{RoadDynamics, RoadModel};
use rideheight_control::Mat;

/// The coherence model's constant `κ` (module docs).
pub const KAPPA: f64 = 1.19;

/// Four wheel tracks over a road (module docs).
#[derive(Clone, Debug)]
pub struct FourTracks {
    /// The road under each wheel (its pole and intensity; its own delay and enveloping are
    /// not used here).
    pub road: RoadModel,
    /// Distance between the left and right tracks (m).
    pub track: f64,
    /// Forward speed (m/s).
    pub speed: f64,
    /// The rear wheels on the front's tracks `τ` s later through a Padé approximant of this
    /// order; `None`: independent rear tracks (with the same left–right coherence).
    pub rear_delay: Option<(f64, usize)>,
}

impl FourTracks {
    /// Four tracks of `road` a `track` apart at `speed`, the rear on the front's `tau` s later
    /// through the Padé approximant of `order` (`None`: independent rear tracks).
    pub fn new(
        road: RoadModel,
        track: f64,
        speed: f64,
        rear_delay: Option<(f64, usize)>,
    ) -> Result<Self, VehicleError> {
        for (key, v) in [("track", track), ("speed", speed)] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(VehicleError::BadValue {
                    key: key.into(),
                    value: format!("{v}"),
                    allowed: "a finite value greater than zero".into(),
                });
            }
        }
        if let Some((tau, order)) = rear_delay
            && !(tau > 0.0 && tau.is_finite() && (1..=12).contains(&order))
        {
            return Err(VehicleError::BadValue {
                key: "rear delay".into(),
                value: format!("{tau} s at Padé order {order}"),
                allowed: "a delay greater than zero and an order from 1 to 12".into(),
            });
        }
        Ok(Self {
            road,
            track,
            speed,
            rear_delay,
        })
    }

    /// The coherence's corner `ω_c = 2π·n_c·V` (rad/s).
    pub fn omega_c(&self) -> f64 {
        KAPPA * self.speed / self.track
    }

    /// The model's left–right coherence at `f` Hz: `1/(1 + (2πf/ω_c)²)`.
    pub fn coherence(&self, f: f64) -> f64 {
        1.0 / (1.0 + (2.0 * std::f64::consts::PI * f / self.omega_c()).powi(2))
    }

    /// What the tracks are, in words.
    pub fn describe(&self) -> String {
        let tracks = match self.rear_delay {
            Some((tau, order)) => format!(
                "rear wheels on the front's tracks {:.1} ms later (Padé order {order})",
                tau * 1e3
            ),
            None => "independent rear tracks".into(),
        };
        format!(
            "{}; left and right tracks {:.2} m apart, coherence 1/(1 + (n/n_c)²) with n_c = {:.3} cycles/m; {tracks}",
            self.road.name,
            self.track,
            KAPPA / (2.0 * std::f64::consts::PI * self.track)
        )
    }

    /// The road's state-space dynamics: heights `[w_fl, w_fr, w_rl, w_rr] = R·x_r`. States:
    /// per axle pair of tracks (the front, and the rear unless it follows the front) the mean's
    /// raw state and lead-lag state, the difference's raw state and high-pass state; then, for
    /// a delayed rear, the left and right Padé states.
    pub fn dynamics(&self) -> RoadDynamics {
        let a_road = self.road.pole;
        let wc = self.omega_c();
        let pairs = if self.rear_delay.is_some() { 1 } else { 2 };
        let order = self.rear_delay.map_or(0, |d| d.1);
        let nr = 4 * pairs + 2 * order;
        let mut a = Mat::zeros(nr, nr);
        let mut g = Mat::zeros(nr, 2 * pairs);
        // Heights (left, right) of each pair as rows over the states.
        let mut heights = Vec::new();
        let s2 = std::f64::consts::FRAC_1_SQRT_2;
        for p in 0..pairs {
            let (xm, ym, xd, yd) = (4 * p, 4 * p + 1, 4 * p + 2, 4 * p + 3);
            for (x, y) in [(xm, ym), (xd, yd)] {
                a[(x, x)] = -a_road;
                a[(y, x)] = wc;
                a[(y, y)] = -wc;
            }
            g[(xm, 2 * p)] = 1.0;
            g[(xd, 2 * p + 1)] = 1.0;
            // m = x_m/√2 + (1 − 1/√2)·y_m; δ = (x_δ − y_δ)/√2.
            let mut mean = Mat::zeros(1, nr);
            mean[(0, xm)] = s2;
            mean[(0, ym)] = 1.0 - s2;
            let mut diff = Mat::zeros(1, nr);
            diff[(0, xd)] = s2;
            diff[(0, yd)] = -s2;
            heights.push((&mean + &diff, &mean - &diff));
        }
        let mut r = Mat::zeros(4, nr);
        r.row_mut(0).copy_from(&heights[0].0.row(0));
        r.row_mut(1).copy_from(&heights[0].1.row(0));
        match self.rear_delay {
            None => {
                r.row_mut(2).copy_from(&heights[1].0.row(0));
                r.row_mut(3).copy_from(&heights[1].1.row(0));
            }
            Some((tau, order)) => {
                let (ap, bp, cp, dp) = rideheight_control::pade::pade_delay(tau, order);
                for side in 0..2 {
                    let o = 4 + side * order;
                    let input = if side == 0 { &heights[0].0 } else { &heights[0].1 };
                    // x_p' = A_p·x_p + B_p·w_front: B_p times the front height's row.
                    let feed = &bp * input;
                    let mut block = a.view_mut((o, 0), (order, nr));
                    block += &feed;
                    a.view_mut((o, o), (order, order)).copy_from(&ap);
                    let mut row = input * dp;
                    for k in 0..order {
                        row[(0, o + k)] += cp[(0, k)];
                    }
                    r.row_mut(2 + side).copy_from(&row.row(0));
                }
            }
        }
        RoadDynamics {
            a,
            g,
            w: Mat::identity(2 * pairs, 2 * pairs) * self.road.intensity,
            r,
        }
    }
}

/// The four tracks of a road written as on the command line, for a full car: `paper` (the
/// paper's filtered white noise at the car's `road_pole`, `paper_rms` m RMS) or `iso:A` …
/// `iso:H` (also `A` … `H`: ISO 8608 at the car's speed, cutoff 0.01 cycles/m), the rear
/// wheels on the front's tracks wheelbase/speed later through the Padé approximant of
/// [`crate::road::DEFAULT_PADE_ORDER`]. The half-car's `+independent` and `+delay` have no
/// meaning here (the full car's rear always follows the front's tracks) and are refused.
pub fn for_full_car(
    spec: &str,
    car: &crate::fullcar::FullCarParams,
    paper_rms: f64,
) -> Result<FourTracks, VehicleError> {
    let bad = |allowed: &str| VehicleError::BadValue {
        key: "road".into(),
        value: format!("{spec:?}"),
        allowed: allowed.into(),
    };
    if spec.contains('+') {
        return Err(bad(
            "paper or iso:A … iso:H without a suffix: the full car's rear wheels always follow the front's tracks, wheelbase/speed later",
        ));
    }
    let road = if spec == "paper" {
        if !(paper_rms > 0.0 && paper_rms.is_finite()) {
            return Err(VehicleError::BadValue {
                key: "road rms".into(),
                value: format!("{paper_rms} m"),
                allowed: "a finite RMS height greater than zero".into(),
            });
        }
        RoadModel::paper(car.road_pole, paper_rms)
    } else {
        let class = crate::road::IsoClass::parse(spec.trim_start_matches("iso:"))
            .map_err(|_| bad("paper, or an ISO 8608 class iso:A … iso:H"))?;
        RoadModel::iso(class, car.speed, 0.01)
    };
    FourTracks::new(
        road,
        car.track[0],
        car.speed,
        Some((car.wheelbase() / car.speed, crate::road::DEFAULT_PADE_ORDER)),
    )
}
