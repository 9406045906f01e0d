//! The weights of (27) as an engineer writes them, read and checked: `ρ` (`Q = ρ·I`, `R = I`),
//! explicit diagonals, output weights by name (`"CPDP=1e6,pitch=1e6"`) and Bryson's rule on
//! acceptable RMS values with units (`"2 mm,0.1 deg,1 kN"`). Every error names the field (as
//! the command line spells it, without its dashes: `q 1,2,3: …`), the value and what is
//! allowed.

use rideheight_control::Weights;
use rideheight_vehicle::units::{Dimension, parse_quantity};

/// A weight that cannot be used: the field, the value and what is allowed, in one line that
/// starts with the field's name.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{0}")]
pub struct WeightsError(pub String);

fn list(v: &[f64]) -> String {
    v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",")
}

/// Numbers separated by commas, for the weights `field` (e.g. `q`).
pub fn numbers(field: &str, text: &str, eg: &str) -> Result<Vec<f64>, WeightsError> {
    text.split(',')
        .map(|p| {
            p.trim()
                .parse::<f64>()
                .map_err(|_| WeightsError(format!("{field} {text}: {:?} is not a number; {eg}", p.trim())))
        })
        .collect()
}

/// Checks the weights of `--rho`, `--q`, `--r`.
pub fn checked(rho: f64, q: Option<&[f64]>, r: Option<&[f64]>) -> Result<Weights, WeightsError> {
    // ρ = 0 (or --q 0,0) is a real design: no cost on the outputs, so the regulator only
    // stabilizes, at the least control effort (the unstable aero mode mirrored).
    if q.is_none() && !(rho >= 0.0 && rho.is_finite()) {
        return Err(WeightsError(format!(
            "rho {rho} must be a finite weight ratio ≥ 0 (Q = ρ·I, R = I)"
        )));
    }
    if let Some(q) = q {
        if q.len() != 2 {
            return Err(WeightsError(format!(
                "q {}: give two output weights, CPDP and pitch, e.g. --q 1e6,1e6",
                list(q)
            )));
        }
        if let Some(v) = q.iter().find(|v| !(**v >= 0.0 && v.is_finite())) {
            return Err(WeightsError(format!(
                "q {}: output weight {v} must be a finite number ≥ 0",
                list(q)
            )));
        }
    }
    if let Some(r) = r {
        if r.len() != 2 {
            return Err(WeightsError(format!(
                "r {}: give two input weights, front and rear, e.g. --r 1,1",
                list(r)
            )));
        }
        if let Some(v) = r.iter().find(|v| !(**v > 0.0 && v.is_finite())) {
            return Err(WeightsError(format!(
                "r {}: input weight {v} must be a finite number > 0",
                list(r)
            )));
        }
    }
    Ok(Weights {
        q: q.map_or_else(|| vec![rho; 2], <[f64]>::to_vec),
        r: r.map_or_else(|| vec![1.0; 2], <[f64]>::to_vec),
    })
}

/// `--bryson "2 mm,0.1 deg,1 kN[,1 kN]"` as weights ([`Weights::bryson`]).
pub fn bryson_half(text: &str) -> Result<Weights, WeightsError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if !(parts.len() == 3 || parts.len() == 4) {
        return Err(WeightsError(format!(
            "bryson {text:?}: give acceptable RMS \"CPDP,pitch,force\" or \"CPDP,pitch,front force,rear force\", e.g. \"2 mm,0.1 deg,1 kN\""
        )));
    }
    let q = |i: usize, dim: Dimension, what: &str, eg: &str| {
        parse_quantity(parts[i], dim)
            .map_err(|e| WeightsError(format!("bryson: {:?} is not {what} ({e}); write e.g. {eg}", parts[i])))
    };
    let y = [
        q(0, Dimension::Length, "a length", "\"2 mm\"")?,
        q(1, Dimension::Angle, "an angle", "\"0.1 deg\" or \"2 mrad\"")?,
    ];
    let f0 = q(2, Dimension::Force, "a force", "\"1 kN\"")?;
    let f1 = if parts.len() == 4 {
        q(3, Dimension::Force, "a force", "\"1 kN\"")?
    } else {
        f0
    };
    Weights::bryson(&y, &[f0, f1]).map_err(|e| WeightsError(format!("bryson {text:?}: {e}")))
}

/// Output weights by name from "NAME=WEIGHT,…" (`--q`): each finite and ≥ 0, none twice, at
/// least one positive.
pub fn named(text: &str) -> Result<Vec<(String, f64)>, WeightsError> {
    let mut q = Vec::new();
    for part in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (k, v) = part
            .split_once('=')
            .ok_or_else(|| WeightsError(format!("q {part:?}: write NAME=WEIGHT, e.g. pitch=1e6")))?;
        let v: f64 = v
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| *v >= 0.0 && v.is_finite())
            .ok_or_else(|| WeightsError(format!("q {part:?}: the weight must be a finite number, zero or more")))?;
        if q.iter().any(|(n, _): &(String, f64)| n == k.trim()) {
            return Err(WeightsError(format!("q {text:?}: {:?} is weighted twice", k.trim())));
        }
        q.push((k.trim().to_string(), v));
    }
    if q.iter().all(|(_, v)| *v == 0.0) {
        return Err(WeightsError(format!(
            "q {text:?}: at least one output weight must be positive"
        )));
    }
    Ok(q)
}

/// Bryson's rule from "CPDP,pitch,roll,force": the output weights `1/y²` by name and the
/// input weight `1/F²`.
pub fn bryson_full(text: &str) -> Result<(Vec<(String, f64)>, f64), WeightsError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let dims = [
        ("CPDP", Dimension::Length),
        ("pitch", Dimension::Angle),
        ("roll", Dimension::Angle),
        ("force", Dimension::Force),
    ];
    if parts.len() != dims.len() {
        return Err(WeightsError(format!(
            "bryson {text:?}: give four acceptable RMS values, CPDP, pitch, roll and force per corner, e.g. \"2 mm,0.1 deg,0.1 deg,1.5 kN\""
        )));
    }
    let mut v = Vec::new();
    for (part, (name, dim)) in parts.iter().zip(dims) {
        let x = parse_quantity(part, dim).map_err(|e| WeightsError(format!("bryson {name} {part:?}: {e}")))?;
        if !(x > 0.0 && x.is_finite()) {
            return Err(WeightsError(format!(
                "bryson {name} {part:?}: an acceptable RMS value must be greater than zero"
            )));
        }
        v.push((name.to_string(), 1.0 / (x * x)));
    }
    let r = v.pop().expect("four values").1;
    Ok((v, r))
}

/// The full car's weights (one per output of `sys`, one per corner force) from the same
/// fields: `bryson` "CPDP,pitch,roll,force per corner"; or `q` by name with `r` (one weight
/// per corner force, or one for all; default 2, the half-car's `R = 1` per axle); or `ρ` on
/// CPDP, pitch and roll with that `r`.
pub fn full_car(
    sys: &rideheight_control::StateSpace,
    rho: f64,
    q: Option<&str>,
    r: Option<&[f64]>,
    bryson: Option<&str>,
) -> Result<Weights, WeightsError> {
    let corners = sys.m();
    let r = match r {
        None => vec![2.0; corners],
        Some(v) if v.len() == 1 || v.len() == corners => {
            if let Some(x) = v.iter().find(|x| !(**x > 0.0 && x.is_finite())) {
                return Err(WeightsError(format!(
                    "r {x}: an input weight must be a finite number greater than zero"
                )));
            }
            if v.len() == 1 { vec![v[0]; corners] } else { v.to_vec() }
        }
        Some(v) => {
            return Err(WeightsError(format!(
                "r gives {} weights; a full car takes one for every corner force or {corners}, in the order fl, fr, rl, rr",
                v.len()
            )));
        }
    };
    let outputs = || {
        sys.outputs
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (named_q, r) = if let Some(text) = bryson {
        let (q, r) = bryson_full(text)?;
        (q, vec![r; corners])
    } else if let Some(text) = q {
        if !text.contains('=') {
            return Err(WeightsError(format!(
                "q {text}: a full car's output weights are given by name, e.g. --q CPDP=1e6,pitch=1e6,roll=1e6 (outputs: {})",
                outputs()
            )));
        }
        (named(text)?, r)
    } else {
        if !(rho >= 0.0 && rho.is_finite()) {
            return Err(WeightsError(format!(
                "rho {rho} must be a finite weight ratio ≥ 0 (full car: Q = ρ on CPDP, pitch and roll)"
            )));
        }
        (
            ["CPDP", "pitch", "roll"].iter().map(|n| (n.to_string(), rho)).collect(),
            r,
        )
    };
    let mut w = vec![0.0; sys.outputs.len()];
    for (name, v) in &named_q {
        let i = sys.outputs.iter().position(|s| s.name == *name).ok_or_else(|| {
            WeightsError(format!(
                "q {name:?}: not an output of the car; its outputs: {}",
                outputs()
            ))
        })?;
        w[i] = *v;
    }
    Ok(Weights { q: w, r })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_form_reads_and_each_error_names_its_field() {
        let w = checked(1e6, None, None).unwrap();
        assert_eq!((w.q, w.r), (vec![1e6, 1e6], vec![1.0, 1.0]));
        assert!(
            checked(1e6, Some(&[1.0, 2.0, 3.0]), None)
                .unwrap_err()
                .0
                .starts_with("q 1,2,3")
        );
        assert!(checked(f64::NAN, None, None).unwrap_err().0.starts_with("rho NaN"));
        let b = bryson_half("2 mm,0.1 deg,1 kN").unwrap();
        assert!((b.q[0] - 1.0 / 0.002f64.powi(2)).abs() <= 1e-9 * b.q[0]);
        assert!((b.r[1] - 1e-6).abs() <= 1e-18);
        assert_eq!(
            named("CPDP=1e6, pitch=2").unwrap(),
            vec![("CPDP".into(), 1e6), ("pitch".into(), 2.0)]
        );
        assert!(named("pitch=1,pitch=2").unwrap_err().0.contains("twice"));
        assert!(named("pitch=0").unwrap_err().0.contains("positive"));
        let (q, r) = bryson_full("2 mm,0.1 deg,0.1 deg,1.5 kN").unwrap();
        assert_eq!(q.len(), 3);
        assert!((r - 1.0 / 1500f64.powi(2)).abs() <= 1e-18);
        assert!(bryson_full("2 mm").unwrap_err().0.starts_with("bryson"));
        let sys = rideheight_vehicle::fullcar::model(
            &rideheight_vehicle::fullcar::FullCarParams::builtin("march-83c-full").unwrap(),
        )
        .unwrap();
        let w = full_car(&sys, 1e6, None, None, None).unwrap();
        let at = |n: &str| w.q[sys.output_index(n).unwrap()];
        assert_eq!((at("CPDP"), at("pitch"), at("roll"), at("heave")), (1e6, 1e6, 1e6, 0.0));
        assert_eq!(w.r, vec![2.0; 4]);
        assert!(
            full_car(&sys, 1.0, Some("yaw=1"), None, None)
                .unwrap_err()
                .0
                .contains("warp")
        );
        assert!(
            full_car(&sys, 1.0, None, Some(&[1.0, 2.0]), None)
                .unwrap_err()
                .0
                .starts_with("r gives 2")
        );
    }
}
