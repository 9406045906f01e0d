//! The paper's claims (Metz & Maddock 1986, section 4; as listed in NOTES.md, "The results
//! the paper reports"), each checked against computed numbers with its evidence shown.
//!
//! Every check is a pure function of [`ClaimInputs`], which is built from the simulations;
//! tests alter those inputs to show that each check can fail. Where a claim is qualitative
//! ("barely", "slightly"), the criterion is fixed here, in the check, and printed with the
//! evidence.

use crate::scenario::Metrics;
use serde::Serialize;

/// The paper's initial pitch (rad).
pub const THETA0: f64 = 0.1;

/// The road responses of one design, summarized.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RoadSummary {
    /// The scenario label.
    pub scenario: String,
    /// max |CPDP| (m).
    pub max_cpdp: f64,
    /// max |pitch| (rad).
    pub max_pitch: f64,
    /// max |F| over both actuators (N).
    pub max_force: f64,
    /// max |x1| and |x5| (unsprung motion, m): the road does move the wheels.
    pub max_unsprung: f64,
}

/// One claim, checked.
#[derive(Clone, Debug, Serialize)]
pub struct Claim {
    /// Stable identifier.
    pub id: String,
    /// The claim as the paper makes it.
    pub statement: String,
    /// The computed evidence and the criterion.
    pub evidence: String,
    /// Whether the computation supports the claim.
    pub passed: bool,
}

/// Per-design numbers the checks use.
#[derive(Clone, Debug)]
pub struct DesignNumbers {
    /// ρ.
    pub rho: f64,
    /// Initial-pitch metrics.
    pub metrics: Metrics,
    /// Road summaries.
    pub road: Vec<RoadSummary>,
    /// ‖F1‖_F.
    pub f1_norm: f64,
    /// max |F2|.
    pub f2_max: f64,
}

/// One sweep point as the checks read it.
#[derive(Clone, Debug)]
pub struct SweepNumbers {
    /// ρ.
    pub rho: f64,
    /// The entries of F1, row-major.
    pub f1: Vec<f64>,
    /// max |F2|.
    pub f2_max: f64,
    /// The closed-loop poles `[re, im]`.
    pub poles: Vec<[f64; 2]>,
    /// Whether each pole is a chassis mode of the car's model
    /// ([`rideheight_control::StateSpace::is_chassis_mode`]).
    pub chassis: Vec<bool>,
}

/// What the checks read.
#[derive(Clone, Debug)]
pub struct ClaimInputs {
    /// The four designs, in increasing ρ.
    pub designs: Vec<DesignNumbers>,
    /// The sweep.
    pub sweep: Vec<SweepNumbers>,
}

fn claim(id: &str, statement: &str, evidence: String, passed: bool) -> Claim {
    Claim {
        id: id.into(),
        statement: statement.into(),
        evidence,
        passed,
    }
}

fn rho_s(r: f64) -> String {
    format!("1e{}", r.log10().round() as i32)
}

/// Checks every claim on given inputs.
pub fn check_inputs(inp: &ClaimInputs) -> Vec<Claim> {
    let d = &inp.designs;
    let mut out = Vec::new();

    // 1. Road inputs barely move the car and need negligible force.
    {
        let max_cpdp = d
            .iter()
            .flat_map(|x| x.road.iter())
            .map(|r| r.max_cpdp)
            .fold(0.0, f64::max);
        let max_pitch = d
            .iter()
            .flat_map(|x| x.road.iter())
            .map(|r| r.max_pitch)
            .fold(0.0, f64::max);
        let max_f = d
            .iter()
            .flat_map(|x| x.road.iter())
            .map(|r| r.max_force)
            .fold(0.0, f64::max);
        let wheels = d
            .iter()
            .flat_map(|x| x.road.iter())
            .map(|r| r.max_unsprung)
            .fold(0.0, f64::max);
        let pitch_force = d
            .iter()
            .map(|x| x.metrics.peak_front_force.max(x.metrics.peak_rear_force))
            .fold(f64::INFINITY, f64::min);
        let n = d.first().map_or(0, |x| x.road.len());
        let ok = max_cpdp <= 1e-6 * 0.0254 && max_pitch <= 1e-6 && max_f <= 1e-6 * pitch_force;
        out.push(claim(
            "road-barely-moves-car",
            "Road inputs of ±1 in at various frequencies at 200 mph barely move the car for every ρ, and need negligible suspension force.",
            format!(
                "over {} ρ × {n} road inputs (sines of ±1 in at 0.5–20 Hz, a 1 in step, a 1 in bump, a 1 cm RMS random road): max |CPDP| = {max_cpdp:.3e} m, max |pitch| = {max_pitch:.3e} rad, max |F| = {max_f:.3e} N, while the unsprung masses move up to {wheels:.3e} m. Criterion: |CPDP| ≤ 1 ppm of the 1 in road, |pitch| ≤ 1 µrad, |F| ≤ 1 ppm of the smallest initial-pitch force peak ({pitch_force:.0} N). With ideal force actuators the tyres do not couple into the chassis, so the exact (ZOH) simulation gives rounding-level values, not integration noise.",
                d.len()
            ),
            ok,
        ));
    }
    // 2. F2 negligible.
    {
        let f2 = d
            .iter()
            .map(|x| x.f2_max)
            .chain(inp.sweep.iter().map(|s| s.f2_max))
            .fold(0.0, f64::max);
        let f1 = d.iter().map(|x| x.f1_norm).fold(f64::INFINITY, f64::min);
        out.push(claim(
            "f2-negligible",
            "F2 gains are negligible for all ρ.",
            format!("max |F2| over the four ρ and the {}-point sweep = {f2:.3e} (criterion ≤ 1e-9 × min ‖F1‖ = {:.3e}); F2 = R⁻¹BᵀP12 and P12 = 0 because P11·E = 0 (the road enters only tyre states, which the cost does not see).", inp.sweep.len(), 1e-9 * f1),
            f2 <= 1e-9 * f1,
        ));
    }
    // 3–5. F1 gains over ρ.
    {
        let norms: Vec<f64> = inp
            .sweep
            .iter()
            .map(|s| s.f1.iter().map(|v| v * v).sum::<f64>().sqrt())
            .collect();
        let (lo, hi) = norms
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
        out.push(claim(
            "f1-change-little",
            "The F1 gains change little over ρ = 1e0…1e9.",
            format!("‖F1‖_F ranges from {lo:.4e} to {hi:.4e} over the {}-point sweep, a ratio of {:.3} (criterion: ratio ≤ 2) while ρ spans nine decades.", norms.len(), hi / lo),
            norms.len() > 1 && hi / lo <= 2.0,
        ));
        let best = d.iter().fold(
            (0.0, 0.0),
            |acc: (f64, f64), x| {
                if x.f1_norm > acc.1 { (x.rho, x.f1_norm) } else { acc }
            },
        );
        out.push(claim(
            "f1-largest-at-1e9",
            "The F1 gains are largest at ρ = 1e9.",
            format!(
                "‖F1‖_F at ρ = {}: {}; the largest is at ρ = {}.",
                d.iter().map(|x| rho_s(x.rho)).collect::<Vec<_>>().join(", "),
                d.iter()
                    .map(|x| format!("{:.4e}", x.f1_norm))
                    .collect::<Vec<_>>()
                    .join(", "),
                rho_s(best.0)
            ),
            (best.0 - 1e9).abs() < 1.0,
        ));
        let nent = inp.sweep.first().map_or(0, |s| s.f1.len());
        let mut nonmono = Vec::new();
        for e in 0..nent {
            let v: Vec<f64> = inp.sweep.iter().map(|s| s.f1[e]).collect();
            let scale = v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            if scale == 0.0 {
                continue;
            }
            let tol = 1e-9 * scale;
            let up = v.windows(2).any(|w| w[1] > w[0] + tol);
            let down = v.windows(2).any(|w| w[1] < w[0] - tol);
            if up && down {
                nonmono.push(e);
            }
        }
        let names = |e: usize| format!("F1[{}][x{}]", if e / 8 == 0 { "F_f" } else { "F_r" }, e % 8 + 1);
        out.push(claim(
            "f1-not-monotonic",
            "The F1 gains are not monotonic in ρ.",
            if nonmono.is_empty() {
                "every nonzero F1 entry is monotonic in ρ over the sweep".to_string()
            } else {
                format!(
                    "{} of the nonzero F1 entries rise and fall over the sweep: {}",
                    nonmono.len(),
                    nonmono.iter().map(|&e| names(e)).collect::<Vec<_>>().join(", ")
                )
            },
            !nonmono.is_empty(),
        ));
    }
    // 6–8. Initial-pitch response.
    {
        let ise: Vec<f64> = d.iter().map(|x| x.metrics.pitch_ise).collect();
        let dec = ise.windows(2).all(|w| w[1] < w[0]);
        out.push(claim(
            "pitch-improves-with-rho",
            "With an initial pitch of 0.1 rad, the pitch response improves with ρ.",
            format!(
                "∫pitch² dt over 10 s at ρ = {}: {} rad²·s (criterion: strictly decreasing).",
                d.iter().map(|x| rho_s(x.rho)).collect::<Vec<_>>().join(", "),
                ise.iter().map(|v| format!("{v:.3e}")).collect::<Vec<_>>().join(", ")
            ),
            dec,
        ));
        let settle: Vec<String> = d
            .iter()
            .map(|x| {
                if x.metrics.pitch_settling.is_finite() {
                    format!("{:.2} s", x.metrics.pitch_settling)
                } else {
                    "not within 10 s".into()
                }
            })
            .collect();
        let acceptable = |x: &DesignNumbers| x.metrics.pitch_settling.is_finite();
        let ok = d.iter().all(|x| acceptable(x) == (x.rho >= 1e6 * (1.0 - 1e-12)));
        out.push(claim(
            "pitch-unacceptable-below-1e6",
            "The pitch response is unacceptable below ρ = 1e6.",
            format!("time for |pitch| to stay within 2 % of θ0 = {THETA0} rad, at ρ = {}: {} (criterion: acceptable means it settles within the 10 s run; unacceptable exactly for ρ < 1e6).", d.iter().map(|x| rho_s(x.rho)).collect::<Vec<_>>().join(", "), settle.join(", ")),
            ok,
        ));
        let c: Vec<f64> = d.iter().map(|x| x.metrics.cpdp_ise).collect();
        let (first, last) = (c.first().copied().unwrap_or(0.0), c.last().copied().unwrap_or(0.0));
        let pitch_gain = ise.first().copied().unwrap_or(0.0) / ise.last().copied().unwrap_or(1.0);
        let ok = c.windows(2).all(|w| w[1] <= w[0]) && last >= 0.5 * first && pitch_gain > 10.0;
        out.push(claim(
            "cpdp-improves-slightly",
            "CPDP improves only slightly with ρ.",
            format!("∫CPDP² dt: {} m²·s, a {:.1} % improvement from ρ = 1e0 to 1e9, against a {:.0}× improvement in ∫pitch² dt (criterion: non-increasing, less than 2× overall, while pitch improves more than 10×).", c.iter().map(|v| format!("{v:.3e}")).collect::<Vec<_>>().join(", "), 100.0 * (1.0 - last / first), pitch_gain),
            ok,
        ));
    }
    // 9–13. Suspension forces.
    {
        let pk = |x: &DesignNumbers| (x.metrics.peak_front_force, x.metrics.peak_rear_force);
        let by = |r: f64| d.iter().find(|x| (x.rho / r - 1.0).abs() < 1e-9);
        if let (Some(a), Some(b), Some(c), Some(e)) = (by(1e0), by(1e3), by(1e6), by(1e9)) {
            let (fa, ra) = pk(a);
            let (fb, rb) = pk(b);
            let rel = ((fa - fb).abs() / fa.max(fb)).max((ra - rb).abs() / ra.max(rb));
            out.push(claim(
                "forces-1e0-1e3-nearly-identical",
                "Suspension forces are nearly identical for ρ = 1e0 and 1e3.",
                format!("peak |F_f|, |F_r| = {fa:.1}, {ra:.1} N at ρ = 1e0 and {fb:.1}, {rb:.1} N at 1e3: they differ by at most {:.1} % (criterion ≤ 5 %).", 100.0 * rel),
                rel <= 0.05,
            ));
            let mb = fb.max(rb);
            let (fc, rc) = pk(c);
            let mc = fc.max(rc);
            out.push(claim(
                "forces-1e6-slightly-larger",
                "Suspension forces are slightly larger at ρ = 1e6.",
                format!("largest peak force {mc:.1} N at ρ = 1e6 against {mb:.1} N at 1e3: {:+.1} % (criterion: larger by 0–50 %); front {fc:.1} N, rear {rc:.1} N.", 100.0 * (mc / mb - 1.0)),
                mc > mb && mc <= 1.5 * mb,
            ));
            let (fe, re) = pk(e);
            let me = fe.max(re);
            out.push(claim(
                "forces-1e9-dramatic",
                "Suspension forces increase dramatically at ρ = 1e9.",
                format!("largest peak force {me:.1} N at ρ = 1e9 against {mc:.1} N at 1e6: {:.2}× (criterion ≥ 2×); front {fe:.1} N, rear {re:.1} N.", me / mc),
                me >= 2.0 * mc,
            ));
        }
        let early: Vec<(f64, f64)> = d.iter().map(|x| x.metrics.early_front_force).collect();
        let rising = early.windows(2).all(|w| w[1].0 > w[0].0);
        let ok = rising && early.first().is_some_and(|v| v.0 < 0.0) && early.last().is_some_and(|v| v.0 > 0.0);
        out.push(claim(
            "front-force-early-peak-sign",
            "The early front-force peak goes from negative towards positive as ρ grows.",
            format!(
                "first extremum of F_f (within 0.2 s) at ρ = {}: {} (criterion: rising with ρ, negative at 1e0, positive at 1e9). With ideal actuators the peak is the step of −F1·x(0) at t = 0; the paper's plots show it near 0.05 s.",
                d.iter().map(|x| rho_s(x.rho)).collect::<Vec<_>>().join(", "),
                early.iter().map(|(v, t)| format!("{v:.1} N at {t:.3} s")).collect::<Vec<_>>().join(", ")
            ),
            ok,
        ));
        let worst = d.iter().map(|x| x.metrics.force_settling).fold(0.0, f64::max);
        out.push(claim(
            "forces-settle-within-1s",
            "All suspension forces settle to about zero within about 1 s.",
            format!(
                "time after which both forces stay within 2 % of their peaks, at ρ = {}: {} (criterion: ≤ 1.5 s for every ρ).",
                d.iter().map(|x| rho_s(x.rho)).collect::<Vec<_>>().join(", "),
                d.iter().map(|x| format!("{:.2} s", x.metrics.force_settling)).collect::<Vec<_>>().join(", ")
            ),
            worst <= 1.5,
        ));
    }
    // 14. Pole map.
    {
        let mut worst_chassis = f64::NEG_INFINITY;
        let mut tyre_ok = true;
        for s in &inp.sweep {
            let chassis = s.poles.iter().zip(&s.chassis).filter(|(_, c)| **c).map(|(p, _)| p);
            let tyres = s
                .poles
                .iter()
                .filter(|p| (p[1].abs() - 164.56).abs() < 0.05 && p[0].abs() < 1e-6)
                .count();
            tyre_ok &= tyres == 4;
            for p in chassis {
                worst_chassis = worst_chassis.max(p[0]);
            }
        }
        out.push(claim(
            "pole-map",
            "Fig. 12: the closed-loop pole locations as a function of ρ.",
            format!("over the {}-point sweep the chassis poles stay in the left half plane (largest real part {worst_chassis:.3e} 1/s) and the four tyre poles stay at ±164.6i rad/s (26.2 Hz), unmoved: the cost does not see them (criterion: both for every ρ).", inp.sweep.len()),
            worst_chassis < 0.0 && tyre_ok && !inp.sweep.is_empty(),
        ));
    }
    out
}
