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
}

/// A road's linear dynamics: states `x_r' = A·x_r + G·r` (`r` white of intensity `W`) and the
/// road heights under the axles `[w_f; w_r] = R·x_r`.
pub struct RoadDynamics {
    /// `A` (n_r × n_r).
    pub a: Mat,
    /// `G` (n_r × q).
    pub g: Mat,
    /// `W` (q × q).
    pub w: Mat,
    /// `R` (2 × n_r).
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
        }
    }

    /// Stationary RMS road height `√(W/(2a))` (m).
    pub fn rms(&self) -> f64 {
        (self.intensity / (2.0 * self.pole)).sqrt()
    }

    /// The same road with the rear wheels on the front's track, `tau` seconds later.
    pub fn with_rear_delay(mut self, tau: f64, order: usize) -> Self {
        self.name = format!("{}, rear delayed {:.1} ms (Padé order {order})", self.name, tau * 1e3);
        self.rear_delay = Some((tau, order));
        self
    }

    /// The road's state-space dynamics (see [`RoadDynamics`]).
    pub fn dynamics(&self) -> RoadDynamics {
        match self.rear_delay {
            None => {
                let (a, w) = self.matrices();
                RoadDynamics {
                    a,
                    g: Mat::identity(2, 2),
                    w,
                    r: Mat::identity(2, 2),
                }
            }
            Some((tau, order)) => {
                let (ap, bp, cp, dp) = rideheight_control::pade::pade_delay(tau, order);
                let nr = 1 + order;
                let mut a = Mat::zeros(nr, nr);
                a[(0, 0)] = -self.pole;
                a.view_mut((1, 0), (order, 1)).copy_from(&bp);
                a.view_mut((1, 1), (order, order)).copy_from(&ap);
                let mut g = Mat::zeros(nr, 1);
                g[(0, 0)] = 1.0;
                let mut r = Mat::zeros(2, nr);
                r[(0, 0)] = 1.0;
                r[(1, 0)] = dp;
                r.view_mut((1, 1), (1, order)).copy_from(&cp);
                RoadDynamics {
                    a,
                    g,
                    w: Mat::from_element(1, 1, self.intensity),
                    r,
                }
            }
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
}
