//! A road under the non-linear car: a sampled realisation of a random profile, and the track
//! the floor sees, the local track averaged over the floor's length.
//!
//! # The profile
//!
//! Harmonic superposition (M. Shinozuka and C.-M. Jan, "Digital simulation of random
//! processes and its applications", *J. Sound Vib.* 25(1), 111–128, 1972; the method of ISO
//! 8608:2016, Annex F): `K` cosines at spatial frequencies `n_k` log-spaced over
//! [`N_RANGE`] (ISO 8608's 0.011–2.83 cycles/m), each with the amplitude that carries the
//! class's displacement PSD over its band `Δn_k` and an independent uniform phase from a seeded
//! generator,
//!
//! ```text
//! w(x) = Σ_k A_k·cos(2π·n_k·x + φ_k),   A_k = √(2·G_d(n_k)·Δn_k),   G_d(n) = G_d(n_0)·(n/n_0)⁻²
//! ```
//!
//! The front wheel is at distance `s` travelled, the rear on the same track a wheelbase behind
//! (`w_r(s) = w(s − l)`, the `+delay` road of `aero road` without a Padé approximant), or on an
//! independent realisation (`+independent`). The rate the tyre sees is `ẇ = V·dw/dx`.
//!
//! # The floor's track: a moving average over its length
//!
//! The floor spans a length `L`; the track it is measured to at an axle is the local track
//! averaged over a window of length `L` centred there:
//!
//! ```text
//! w̄(x) = (1/L)·∫_{x−L/2}^{x+L/2} w(ξ) dξ,   for one cosine: A_k·sinc(π·n_k·L)·cos(2π·n_k·x + φ_k)
//! ```
//!
//! (`sinc(u) = sin(u)/u`): a low-pass in wavenumber with zeros at `n = j/L`, exact for the
//! realisation. It is the tyre's "fixed footprint" enveloping filter of Captain, Boghani &
//! Wormley ("Analytical tire models for dynamic vehicle simulation", *Vehicle System
//! Dynamics* 8, 1–32, 1979; the averaging `(1 − e^{−sT})/(sT)` that
//! [`rideheight_vehicle::road::RoadModel::with_enveloping`] approximates to first order for
//! the contact patch), applied to the floor over its length and centred on the axle.

use super::AeroStudyError;
use super::held::Tracks;
use rideheight_vehicle::road::{IsoClass, iso_spatial_psd};
use serde::Serialize;

/// The band of spatial frequencies of a realisation (cycles/m): ISO 8608's.
pub const N_RANGE: (f64, f64) = (0.011, 2.83);

/// Components of a realisation.
pub const COMPONENTS: usize = 400;

/// One cosine of a profile: amplitude (m), spatial frequency (cycles/m), phase (rad).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Wave {
    /// Amplitude (m).
    pub amplitude: f64,
    /// Spatial frequency (cycles/m).
    pub n: f64,
    /// Phase (rad).
    pub phase: f64,
}

/// A profile: a sum of cosines (module docs).
#[derive(Clone, Debug, Serialize)]
pub struct Profile {
    /// The cosines.
    pub waves: Vec<Wave>,
}

impl Profile {
    /// One cosine `a·cos(2π·x/λ)`.
    pub fn sine(amplitude: f64, wavelength: f64) -> Self {
        Self {
            waves: vec![Wave {
                amplitude,
                n: 1.0 / wavelength,
                phase: 0.0,
            }],
        }
    }

    /// A realisation of ISO 8608 class `class` from `seed` (module docs).
    pub fn iso(class: IsoClass, seed: u64) -> Self {
        let mut rng = crate::scenario::rand_chacha_like::Rng::new(seed);
        let (lo, hi) = N_RANGE;
        let r = (hi / lo).ln();
        let waves = (0..COMPONENTS)
            .map(|k| {
                let a = lo * (r * k as f64 / COMPONENTS as f64).exp();
                let b = lo * (r * (k + 1) as f64 / COMPONENTS as f64).exp();
                let n = (a * b).sqrt();
                Wave {
                    amplitude: (2.0 * iso_spatial_psd(class, n) * (b - a)).sqrt(),
                    n,
                    phase: 2.0 * std::f64::consts::PI * rng.next(),
                }
            })
            .collect();
        Self { waves }
    }

    /// `w(x)` and `dw/dx`.
    pub fn at(&self, x: f64) -> (f64, f64) {
        let tau = 2.0 * std::f64::consts::PI;
        self.waves.iter().fold((0.0, 0.0), |(w, d), c| {
            let ph = tau * c.n * x + c.phase;
            (w + c.amplitude * ph.cos(), d - c.amplitude * tau * c.n * ph.sin())
        })
    }

    /// The profile averaged over a moving window of length `l` (module docs): every cosine
    /// scaled by `sinc(π·n·l)` (negative values flip its sign).
    pub fn averaged(&self, l: f64) -> Self {
        Self {
            waves: self
                .waves
                .iter()
                .map(|c| {
                    let u = std::f64::consts::PI * c.n * l;
                    let s = if u.abs() < 1e-8 { 1.0 } else { u.sin() / u };
                    Wave {
                        amplitude: c.amplitude * s,
                        ..*c
                    }
                })
                .collect(),
        }
    }

    /// The RMS height `√(Σ A_k²/2)` (m).
    pub fn rms(&self) -> f64 {
        (self.waves.iter().map(|c| c.amplitude * c.amplitude).sum::<f64>() / 2.0).sqrt()
    }
}

/// Sample spacing of a tabulated profile (m).
pub const TABLE_SPACING: f64 = 0.05;
/// The longest tabulated road (m).
pub const MAX_TABLE_LENGTH: f64 = 50_000.0;

/// A profile sampled every [`TABLE_SPACING`] with its exact slope and read by cubic Hermite
/// interpolation: an error of about `(2π·n·Δx)⁴/384` of a component's amplitude (2·10⁻³ at
/// ISO 8608's highest 2.83 cycles/m, less than 10⁻⁷ below 0.3 cycles/m). The samples come from
/// a rotation recurrence per cosine (`e^{i2πnΔx}` applied at each sample, restarted from the
/// exact value every 1000 samples).
#[derive(Clone, Debug)]
struct Table {
    x0: f64,
    w: Vec<f64>,
    d: Vec<f64>,
}

impl Table {
    fn new(p: &Profile, x0: f64, length: f64) -> Self {
        let n = (length / TABLE_SPACING).ceil() as usize + 2;
        let (mut w, mut d) = (vec![0.0; n], vec![0.0; n]);
        let tau = 2.0 * std::f64::consts::PI;
        for c in &p.waves {
            let k = tau * c.n;
            let (rs, rc) = (k * TABLE_SPACING).sin_cos();
            let (mut sn, mut cs) = (0.0, 0.0);
            for i in 0..n {
                if i % 1000 == 0 {
                    (sn, cs) = (k * (x0 + i as f64 * TABLE_SPACING) + c.phase).sin_cos();
                }
                w[i] += c.amplitude * cs;
                d[i] -= c.amplitude * k * sn;
                (cs, sn) = (cs * rc - sn * rs, sn * rc + cs * rs);
            }
        }
        Self { x0, w, d }
    }

    fn at(&self, x: f64) -> Option<(f64, f64)> {
        let u = (x - self.x0) / TABLE_SPACING;
        let i = u.floor();
        if !(i >= 0.0 && (i as usize) + 1 < self.w.len()) {
            return None;
        }
        let (i, t) = (i as usize, u - i);
        let h = TABLE_SPACING;
        let (y0, y1, m0, m1) = (self.w[i], self.w[i + 1], self.d[i] * h, self.d[i + 1] * h);
        let (t2, t3) = (t * t, t * t * t);
        let y =
            (2.0 * t3 - 3.0 * t2 + 1.0) * y0 + (t3 - 2.0 * t2 + t) * m0 + (-2.0 * t3 + 3.0 * t2) * y1 + (t3 - t2) * m1;
        let dy = ((6.0 * t2 - 6.0 * t) * y0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * y1
            + (3.0 * t2 - 2.0 * t) * m1)
            / h;
        Some((y, dy))
    }
}

/// A profile read from its table where it has one, else summed.
fn read(p: &Profile, t: Option<&Table>, x: f64) -> (f64, f64) {
    t.and_then(|t| t.at(x)).unwrap_or_else(|| p.at(x))
}

/// What the floor's ride height is measured to in a run on a road.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FloorTrack {
    /// The mean track plane (the paper's model; the road reaches the floor only through the
    /// chassis).
    MeanPlane,
    /// The local track under each axle.
    Local,
    /// The local track averaged over this length (m) centred at each axle.
    Averaged(f64),
}

impl FloorTrack {
    /// What the floor is measured to, in words.
    pub fn describe(&self) -> String {
        match self {
            FloorTrack::MeanPlane => "the mean track plane".into(),
            FloorTrack::Local => "the local track under each axle".into(),
            FloorTrack::Averaged(l) => format!("the local track averaged over {:.2} m", l),
        }
    }
}

/// A road under the car: the tracks of the front and rear wheels and what the floor sees.
#[derive(Clone, Debug, Serialize)]
pub struct Road {
    /// What it is.
    pub name: String,
    /// The front track.
    pub front: Profile,
    /// The rear track (None: the front's, a wheelbase later).
    pub rear: Option<Profile>,
    /// The wheelbase (m).
    pub wheelbase: f64,
    /// What the floor sees.
    pub floor: FloorTrack,
    /// The averaged tracks (when `floor` averages).
    #[serde(skip)]
    averaged: Option<(Profile, Option<Profile>)>,
    /// Tables of the front, rear, averaged front, averaged rear tracks ([`Road::tabulated`]).
    #[serde(skip)]
    tables: Vec<Option<Table>>,
}

impl Road {
    /// A road from its tracks.
    pub fn new(name: String, front: Profile, rear: Option<Profile>, wheelbase: f64, floor: FloorTrack) -> Self {
        let averaged = match floor {
            FloorTrack::Averaged(l) => Some((front.averaged(l), rear.as_ref().map(|r| r.averaged(l)))),
            _ => None,
        };
        Self {
            name,
            front,
            rear,
            wheelbase,
            floor,
            averaged,
            tables: Vec::new(),
        }
    }

    /// The road with its tracks tabulated over the first `length` metres (from a wheelbase and
    /// a floor length behind the start), read by cubic Hermite interpolation (ten to a hundred
    /// times faster than summing the cosines; beyond the table they are summed).
    pub fn tabulated(mut self, length: f64) -> Result<Self, AeroStudyError> {
        if !(length > 0.0 && length <= MAX_TABLE_LENGTH) {
            return Err(AeroStudyError::Invalid {
                what: "road length".into(),
                value: format!("{length:.0} m"),
                allowed: format!("at most {MAX_TABLE_LENGTH:.0} m of road per run"),
            });
        }
        let back = self.wheelbase + 10.0;
        let tab = |p: &Profile| Some(Table::new(p, -back, length + back));
        let (af, ar) = match &self.averaged {
            Some((f, r)) => (tab(f), r.as_ref().and_then(&tab)),
            None => (None, None),
        };
        self.tables = vec![tab(&self.front), self.rear.as_ref().and_then(&tab), af, ar];
        Ok(self)
    }

    fn table(&self, k: usize) -> Option<&Table> {
        self.tables.get(k).and_then(|t| t.as_ref())
    }

    /// `iso:A` … `iso:H`, optionally `+delay` (the default: the rear on the front's track) or
    /// `+independent`, realised from `seed`.
    pub fn parse(spec: &str, seed: u64, wheelbase: f64, floor: FloorTrack) -> Result<Self, AeroStudyError> {
        let bad = || AeroStudyError::Invalid {
            what: "road".into(),
            value: format!("{spec:?}"),
            allowed: "iso:A … iso:H, optionally followed by +delay or +independent".into(),
        };
        let (base, suffix) = match spec.split_once('+') {
            Some((b, s)) => (b, Some(s)),
            None => (spec, None),
        };
        let class = base
            .strip_prefix("iso:")
            .and_then(|c| IsoClass::parse(c).ok())
            .ok_or_else(bad)?;
        let rear = match suffix {
            None | Some("delay") => None,
            Some("independent") => Some(Profile::iso(class, seed ^ 0x005E_ED0F_2EA2)),
            Some(_) => return Err(bad()),
        };
        if let FloorTrack::Averaged(l) = floor
            && !(l > 0.0 && l.is_finite())
        {
            return Err(AeroStudyError::Invalid {
                what: "floor averaging length".into(),
                value: format!("{l} m"),
                allowed: "a finite length greater than 0".into(),
            });
        }
        Ok(Self::new(
            format!(
                "ISO 8608 class {class:?}, seed {seed}{}",
                if rear.is_some() { ", independent tracks" } else { "" }
            ),
            Profile::iso(class, seed),
            rear,
            wheelbase,
            floor,
        ))
    }

    fn pair(&self, front: &Profile, rear: Option<&Profile>, k: usize, s: f64, v: f64) -> [[f64; 2]; 2] {
        let (wf, df) = read(front, self.table(k), s);
        let (wr, dr) = match rear {
            Some(r) => read(r, self.table(k + 1), s),
            None => read(front, self.table(k), s - self.wheelbase),
        };
        [[wf, wr], [v * df, v * dr]]
    }

    /// The tracks at distance `s` travelled at speed `v`: under the tyres and under the floor.
    pub fn tracks(&self, s: f64, v: f64) -> Tracks {
        let tyre = self.pair(&self.front, self.rear.as_ref(), 0, s, v);
        let floor = match (&self.floor, &self.averaged) {
            (FloorTrack::MeanPlane, _) => [[0.0; 2]; 2],
            (FloorTrack::Averaged(_), Some((f, r))) => self.pair(f, r.as_ref(), 2, s, v),
            _ => tyre,
        };
        [tyre, floor]
    }
}
