//! Road models: the paper's filtered white noise and ISO 8608 random roads.
//!
//! ISO 8608:2016 classifies roads by the displacement PSD `G_d(n) = G_d(n0)·(n/n0)^(−w)` at
//! spatial frequency `n` (cycles/m), `n0 = 0.1` cycles/m, waviness `w = 2`; class A has
//! `G_d(n0) = 16·10⁻⁶ m³` (geometric mean), and each class up to H multiplies it by 4, with
//! class limits at half and twice the mean. At speed `V` the temporal one-sided PSD is
//! `G(f) = G_d(n0)·n0²·V/f²`: integrated white noise. As a shaping filter we use
//! `w' = −a·w + r` with a low cutoff `a = 2π·n_c·V` (default `n_c = 0.01` cycles/m, a 100 m
//! wavelength, so that the road is stationary) and white `r` of intensity
//! `W = 2π²·G_d(n0)·n0²·V`; above the cutoff its PSD `2W/((2πf)² + a²)` equals the ISO
//! spectrum (see e.g. Tyan et al., "Generation of random road profiles", J. Adv. Eng. 4
//! (2009)).
//!
//! # The two wheel tracks
//!
//! On an in-line half-car the rear wheels run in the front wheels' track, `τ = wheelbase/V`
//! later: `w_r(t) = w_f(t − τ)`. [`RoadModel::with_rear_delay`] models that through a Padé
//! approximant of the delay ([`rideheight_control::pade::pade_delay`]);
//! [`RoadModel::independent`] keeps two independent tracks (the paper's model, section 2).
//!
//! # Tyre enveloping (a band-limited road)
//!
//! A tyre does not follow the road at a point: it touches it over a contact patch of length
//! `L` and bridges unevenness shorter than that. The simplest model that says so is the
//! "fixed footprint" of Captain, Boghani & Wormley ("Analytical tire models for dynamic
//! vehicle simulation", Vehicle System Dynamics 8 (1979) 1–32): the tyre sees the road
//! averaged over the footprint, `w_e(t) = (1/T)·∫_{t−T}^{t} w(s) ds` with `T = L/V`, transfer
//! function `(1 − e^{−sT})/(sT)` (see also Pacejka, *Tire and Vehicle Dynamics*, 3rd ed. 2012,
//! ch. 10, on enveloping and the "effective road"). Here it is realized by its first-order
//! approximant with the same gain at zero frequency and the same mean delay `T/2`,
//! `w_e' = (w − w_e)·2/T` ([`RoadModel::with_enveloping`]): a low-pass at `2V/L` rad/s. The
//! effective road then has a finite velocity variance, so a tyre damper `c_t·(ẇ_e − ẋ_u)`
//! passes a finite force; on the raw ISO road (integrated white noise) `ẇ` is white and the
//! damper force has no variance. Both wheels use the same filter; on a delayed track the
//! front's effective road is delayed (filtering and delaying commute).

use crate::VehicleError;
use rideheight_control::Mat;
use serde::Serialize;

/// ISO 8608 reference spatial frequency (cycles/m).
pub const N0: f64 = 0.1;

/// An ISO 8608 road class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum IsoClass {
    /// Very good.
    A,
    /// Good.
    B,
    /// Average.
    C,
    /// Poor.
    D,
    /// Very poor.
    E,
    /// F.
    F,
    /// G.
    G,
    /// H.
    H,
}

impl IsoClass {
    /// Parses `"A"` … `"H"`.
    pub fn parse(s: &str) -> Result<Self, VehicleError> {
        Ok(match s.trim().to_ascii_uppercase().as_str() {
            "A" => Self::A,
            "B" => Self::B,
            "C" => Self::C,
            "D" => Self::D,
            "E" => Self::E,
            "F" => Self::F,
            "G" => Self::G,
            "H" => Self::H,
            _ => {
                return Err(VehicleError::BadValue {
                    key: "ISO 8608 class".into(),
                    value: format!("{s:?}"),
                    allowed: "one of A, B, C, D, E, F, G, H".into(),
                });
            }
        })
    }

    fn index(self) -> i32 {
        self as i32
    }

    /// Geometric-mean `G_d(n0)` of the class (m³).
    pub fn g_d_n0(self) -> f64 {
        16e-6 * 4f64.powi(self.index())
    }

    /// Class limits of `G_d(n0)` (m³): half and twice the mean.
    pub fn bounds(self) -> (f64, f64) {
        (0.5 * self.g_d_n0(), 2.0 * self.g_d_n0())
    }
}

/// A road as the analysis and simulation see it: `w' = −a·w + r` under each axle, `r` white
/// with intensity `W`.
#[derive(Clone, Debug, Serialize)]
pub struct RoadModel {
    /// What it is.
    pub name: String,
    /// Pole `a` (rad/s).
    pub pole: f64,
    /// Intensity `W` of the driving noise (m²/s).
    pub intensity: f64,
    /// `(τ, order)`: the rear wheels see the front's road `τ` seconds later, through a Padé
    /// approximant of that order ([`rideheight_control::pade::pade_delay`]); `None`: the two
    /// wheel tracks are independent (the paper's model).
    pub rear_delay: Option<(f64, usize)>,
    /// `(L, V)`: the tyres envelop the road over a contact patch of length `L` (m) at speed
    /// `V` (m/s), a first-order low-pass at `2V/L` rad/s (module docs); `None`: point contact.
    pub enveloping: Option<(f64, f64)>,
}

/// A road's linear dynamics: states `x_r' = A·x_r + G·r` (`r` white of intensity `W`) and the
/// road heights under the wheels `w = R·x_r` (`[w_f; w_r]` for the half-car, the four
/// tracks of [`crate::four_tracks`] for the full car).
pub struct RoadDynamics {
    /// `A` (n_r × n_r).
    pub a: Mat,
    /// `G` (n_r × q).
    pub g: Mat,
    /// `W` (q × q).
    pub w: Mat,
    /// `R` (one row per wheel track × n_r).
    pub r: Mat,
}

impl RoadModel {
    /// The paper's road: pole `road_pole`, scaled so that the road height has RMS `rms`.
    pub fn paper(road_pole: f64, rms: f64) -> Self {
        Self {
            name: format!("the paper's filtered white noise, {rms} m RMS"),
            pole: road_pole,
            intensity: 2.0 * road_pole * rms * rms,
            rear_delay: None,
            enveloping: None,
        }
    }

    /// An ISO 8608 road of class `class` at speed `v` (m/s) with cutoff `n_c` (cycles/m).
    pub fn iso(class: IsoClass, v: f64, n_c: f64) -> Self {
        let a = 2.0 * std::f64::consts::PI * n_c * v;
        let w = 2.0 * std::f64::consts::PI.powi(2) * class.g_d_n0() * N0 * N0 * v;
        Self {
            name: format!("ISO 8608 class {class:?} at {v:.1} m/s (cutoff {n_c} cycles/m)"),
            pole: a,
            intensity: w,
            rear_delay: None,
            enveloping: None,
        }
    }

    /// Stationary RMS road height `√(W/(2a))` (m).
    pub fn rms(&self) -> f64 {
        (self.intensity / (2.0 * self.pole)).sqrt()
    }

    /// The same road with the rear wheels on the front's track, `tau` seconds later, through
    /// the `[order/order]` Padé approximant of the delay.
    pub fn with_rear_delay(mut self, tau: f64, order: usize) -> Self {
        self.name = format!(
            "{}, rear wheels on the front's track {:.1} ms later (Padé order {order})",
            self.name,
            tau * 1e3
        );
        self.rear_delay = Some((tau, order));
        self
    }

    /// The same road with two independent wheel tracks (the paper's model), said in its name.
    pub fn independent(mut self) -> Self {
        self.name = format!("{}, independent tracks under the front and rear wheels", self.name);
        self.rear_delay = None;
        self
    }

    /// The same road as the tyres see it over a contact patch of length `l` (m) at speed `v`
    /// (m/s): the first-order enveloping filter of the module docs, pole `2v/l`.
    pub fn with_enveloping(mut self, l: f64, v: f64) -> Self {
        self.name = format!(
            "{}, enveloped by a {:.0} mm contact patch (low-pass at {:.0} Hz)",
            self.name,
            l * 1e3,
            2.0 * v / l / (2.0 * std::f64::consts::PI)
        );
        self.enveloping = Some((l, v));
        self
    }

    /// Which wheel tracks: `"rear follows front (τ = … ms, Padé order …)"` or
    /// `"independent"`.
    pub fn tracks(&self) -> String {
        match self.rear_delay {
            Some((tau, order)) => format!(
                "rear wheels on the front's track, {:.1} ms later (Padé order {order})",
                tau * 1e3
            ),
            None => "independent tracks under the front and rear wheels".into(),
        }
    }

    /// The road's state-space dynamics (see [`RoadDynamics`]): the raw road state(s) first,
    /// then the enveloping filter states (if any), then the Padé delay states (if any).
    pub fn dynamics(&self) -> RoadDynamics {
        // Tracks: one raw state per independent track.
        let tracks = if self.rear_delay.is_some() { 1 } else { 2 };
        let env = self.enveloping.map(|(l, v)| 2.0 * v / l);
        let nf = if env.is_some() { tracks } else { 0 };
        let order = self.rear_delay.map_or(0, |d| d.1);
        let nr = tracks + nf + order;
        let mut a = Mat::zeros(nr, nr);
        let mut g = Mat::zeros(nr, tracks);
        for t in 0..tracks {
            a[(t, t)] = -self.pole;
            g[(t, t)] = 1.0;
        }
        // Index of the height each track's wheel sees (raw or enveloped).
        let seen: Vec<usize> = match env {
            Some(b) => {
                for t in 0..tracks {
                    a[(tracks + t, t)] = b;
                    a[(tracks + t, tracks + t)] = -b;
                }
                (tracks..2 * tracks).collect()
            }
            None => (0..tracks).collect(),
        };
        let mut r = Mat::zeros(2, nr);
        match self.rear_delay {
            None => {
                r[(0, seen[0])] = 1.0;
                r[(1, seen[1])] = 1.0;
            }
            Some((tau, order)) => {
                let (ap, bp, cp, dp) = rideheight_control::pade::pade_delay(tau, order);
                let o = tracks + nf;
                a.view_mut((o, seen[0]), (order, 1)).copy_from(&bp);
                a.view_mut((o, o), (order, order)).copy_from(&ap);
                r[(0, seen[0])] = 1.0;
                r[(1, seen[0])] = dp;
                r.view_mut((1, o), (1, order)).copy_from(&cp);
            }
        }
        RoadDynamics {
            a,
            g,
            w: Mat::identity(tracks, tracks) * self.intensity,
            r,
        }
    }

    /// The 2-axle filter matrix `−a·I` and noise intensity `W·I` (independent tracks).
    pub fn matrices(&self) -> (Mat, Mat) {
        (Mat::identity(2, 2) * (-self.pole), Mat::identity(2, 2) * self.intensity)
    }

    /// One-sided temporal PSD of the road height at `f` Hz (m²/Hz).
    pub fn psd(&self, f: f64) -> f64 {
        2.0 * self.intensity / ((2.0 * std::f64::consts::PI * f).powi(2) + self.pole * self.pole)
    }
}

/// Padé order of the rear-track delay when the road is given by name ([`road_for_car`]): the
/// `[6/6]` approximant's phase error at the wheel-hop frequency of the paper's car (26 Hz,
/// `ωτ` = 4.5 at 200 mph) is below 1e-3 rad, and the analysed RMS values of the cars tested
/// change by less than 1e-3 from order 6 to order 10 (tests).
pub const DEFAULT_PADE_ORDER: usize = 6;

/// The road named `spec` for the car `p`: `paper` (the paper's filter at `paper_rms` m RMS,
/// independent tracks as in the paper) or `iso:A` … `iso:H` (ISO 8608 at the car's speed,
/// cutoff 0.01 cycles/m, the rear wheels on the front's track `wheelbase/speed` later through
/// the [`DEFAULT_PADE_ORDER`] Padé approximant, as on an in-line half-car). A suffix picks the
/// tracks: `+delay` (rear on the front's track; `+delay:N` with Padé order N) or
/// `+independent` (two independent tracks). `contact_length` (m; `None`: the car's
/// `tyre_contact_length`; `Some(0)`: point contact) adds the tyres' enveloping filter.
pub fn road_for_car(
    spec: &str,
    p: &crate::HalfCarParams,
    paper_rms: f64,
    contact_length: Option<f64>,
) -> Result<RoadModel, VehicleError> {
    let bad = |allowed: &str| VehicleError::BadValue {
        key: "road".into(),
        value: format!("{spec:?}"),
        allowed: allowed.into(),
    };
    let (base, suffix) = match spec.split_once('+') {
        Some((b, s)) => (b, Some(s)),
        None => (spec, None),
    };
    let tau = p.wheelbase() / p.speed;
    let road = match base.strip_prefix("iso:") {
        Some(c) => RoadModel::iso(IsoClass::parse(c)?, p.speed, 0.01),
        None if base == "paper" => {
            if !(paper_rms > 0.0 && paper_rms.is_finite()) {
                return Err(VehicleError::BadValue {
                    key: "road RMS".into(),
                    value: format!("{paper_rms} m"),
                    allowed: "a length greater than zero".into(),
                });
            }
            RoadModel::paper(p.road_pole, paper_rms)
        }
        None => {
            return Err(bad(
                "paper or iso:A … iso:H, optionally followed by +delay, +delay:N (Padé order N) or +independent",
            ));
        }
    };
    let delayed = match suffix {
        None => base != "paper",
        Some("independent") => false,
        Some("delay") => true,
        Some(s) if s.starts_with("delay:") => {
            let order: usize = s["delay:".len()..]
                .parse()
                .ok()
                .filter(|o| (1..=12).contains(o))
                .ok_or_else(|| bad("+delay:N with a Padé order N from 1 to 12"))?;
            let road = road.with_rear_delay(tau, order);
            return Ok(envelop(road, p, contact_length));
        }
        Some(_) => return Err(bad("a suffix +delay, +delay:N or +independent")),
    };
    let road = if delayed {
        road.with_rear_delay(tau, DEFAULT_PADE_ORDER)
    } else {
        road.independent()
    };
    Ok(envelop(road, p, contact_length))
}

fn envelop(road: RoadModel, p: &crate::HalfCarParams, contact_length: Option<f64>) -> RoadModel {
    match contact_length.or(p.tyre_contact_length) {
        Some(l) if l > 0.0 => road.with_enveloping(l, p.speed),
        _ => road,
    }
}

/// ISO 8608 displacement PSD `G_d(n)` (m³) of a class at spatial frequency `n` (cycles/m).
pub fn iso_spatial_psd(class: IsoClass, n: f64) -> f64 {
    class.g_d_n0() * (n / N0).powi(-2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_matches_the_iso_spectrum_above_the_cutoff() {
        let v = 50.0;
        let r = RoadModel::iso(IsoClass::C, v, 0.01);
        for n in [0.1, 0.5, 2.0] {
            // G(f) = G_d(n)/V at f = n·V.
            let want = iso_spatial_psd(IsoClass::C, n) / v;
            let got = r.psd(n * v);
            assert!((got / want - 1.0).abs() < 0.02, "n = {n}: {got:e} vs {want:e}");
        }
        assert_eq!(IsoClass::parse("c").unwrap(), IsoClass::C);
        assert!(IsoClass::parse("Z").is_err());
        assert_eq!(IsoClass::A.bounds(), (8e-6, 32e-6));
    }

    /// The layouts of `dynamics()`: independent tracks are the paper's filter exactly; the
    /// delayed track has one raw state; the enveloping filter sits between the raw road and
    /// the wheels (unit gain at zero frequency: `−R·A⁻¹·G` is the same with and without it).
    #[test]
    fn dynamics_layouts() {
        let base = RoadModel::iso(IsoClass::C, 89.4, 0.01);
        let d = base.dynamics();
        assert_eq!(d.a, Mat::identity(2, 2) * -base.pole);
        assert_eq!(d.r, Mat::identity(2, 2));
        let del = base.clone().with_rear_delay(0.027, 3).dynamics();
        assert_eq!((del.a.nrows(), del.g.ncols()), (4, 1));
        let env = base
            .clone()
            .with_enveloping(0.2, 89.4)
            .with_rear_delay(0.027, 3)
            .dynamics();
        assert_eq!(env.a.nrows(), 5);
        let dc = |d: &RoadDynamics| -(&d.r * d.a.clone().try_inverse().unwrap() * &d.g);
        let (a, b) = (dc(&del), dc(&env));
        assert!((&a - &b).norm() < 1e-12 * a.norm(), "{a} vs {b}");
        // The enveloped heights have no white part in their rate: R·G = 0.
        assert_eq!((&env.r * &env.g).norm(), 0.0);
        assert!(base.clone().independent().name.contains("independent"));
    }
}
