//! `rideheight solve {care,dare,sylvester,lyap,dlyap} --input FILE.json`.

use crate::Failure;
use clap::{Args, ValueEnum};
use rideheight_equations::{self as eq, EquationError, Mat, RiccatiOptions};
use serde_json::{Map, Value, json};
use std::path::PathBuf;

/// Which equation.
#[derive(Clone, Copy, ValueEnum)]
pub enum Equation {
    /// AᵀX + XA − (XB + N)R⁻¹(BᵀX + Nᵀ) + Q = 0; fields A, B, Q, R, optional N.
    Care,
    /// AᵀXA − X − (AᵀXB + N)(R + BᵀXB)⁻¹(BᵀXA + Nᵀ) + Q = 0; fields A, B, Q, R, optional N.
    Dare,
    /// AX + XB = C; fields A, B, C.
    Sylvester,
    /// AX + XAᵀ + Q = 0; fields A, Q.
    Lyap,
    /// AXAᵀ − X + Q = 0; fields A, Q.
    Dlyap,
}

/// Arguments of `rideheight solve`.
#[derive(Args)]
#[command(
    after_help = "Reads --input and prints one JSON object to standard output; writes no file. Exit codes: 0 success; 1 no solution of the kind asked; 2 bad input (a one-line error naming the field and the value); 3 not certified."
)]
pub struct SolveArgs {
    /// The equation to solve.
    #[arg(value_enum)]
    equation: Equation,
    /// JSON object with the matrices as row-major nested arrays (other fields are ignored).
    #[arg(long, short)]
    input: PathBuf,
    /// Accept an indefinite Q (H∞-type problems); care and dare only.
    #[arg(long)]
    allow_indefinite_q: bool,
    /// Rank tolerance for the controllability/observability staircases, relative to ‖A‖ of
    /// the scaled problem (default n·ε).
    #[arg(long)]
    rank_tol: Option<f64>,
    /// Maximum Newton refinement steps (default 12; 0 turns refinement off).
    #[arg(long, default_value_t = 12)]
    max_refinement_steps: usize,
}

fn matrix(obj: &Map<String, Value>, name: &'static str, required: bool) -> Result<Option<Mat>, Failure> {
    let Some(v) = obj.get(name) else {
        return if required {
            Err(Failure::input(format!(
                "field {name} is missing; it must be a matrix as an array of rows"
            )))
        } else {
            Ok(None)
        };
    };
    if v.is_null() && !required {
        return Ok(None);
    }
    let rows = v.as_array().ok_or_else(|| {
        Failure::input(format!(
            "field {name} must be an array of rows (arrays of numbers), found {}",
            kind(v)
        ))
    })?;
    let mut data: Vec<Vec<f64>> = Vec::with_capacity(rows.len());
    for (i, row) in rows.iter().enumerate() {
        let r = row
            .as_array()
            .ok_or_else(|| Failure::input(format!("{name}[{i}] must be an array of numbers, found {}", kind(row))))?;
        let mut out = Vec::with_capacity(r.len());
        for (j, x) in r.iter().enumerate() {
            let f = x
                .as_f64()
                .ok_or_else(|| Failure::input(format!("{name}[{i}][{j}] must be a number, found {}", kind(x))))?;
            out.push(f);
        }
        if let Some(first) = data.first()
            && first.len() != out.len()
        {
            return Err(Failure::input(format!(
                "{name}[{i}] has {} entries but {name}[0] has {}; every row must have the same length",
                out.len(),
                first.len()
            )));
        }
        data.push(out);
    }
    let nr = data.len();
    let nc = data.first().map_or(0, |r| r.len());
    if nr == 0 || nc == 0 {
        return Err(Failure::input(format!(
            "field {name} is empty; it must have at least one row and one column"
        )));
    }
    Ok(Some(Mat::from_fn(nr, nc, |i, j| data[i][j])))
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn rows(m: &Mat) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| json!(m[(i, j)])).collect()))
            .collect(),
    )
}

/// Maps an equation error to bad input (2), no solution of the kind asked (1), or a result
/// the computation cannot vouch for (3).
pub fn eq_err(e: EquationError) -> Failure {
    match e {
        EquationError::Dimension { .. }
        | EquationError::NotFinite { .. }
        | EquationError::NotSymmetric { .. }
        | EquationError::NotPositiveDefinite { .. }
        | EquationError::NotPositiveSemidefinite { .. }
        | EquationError::BadOption { .. } => Failure::input(e.to_string()),
        EquationError::NotCertified(_) | EquationError::ComputationFailed { .. } => Failure::uncertified(e.to_string()),
        _ => Failure::compute(e.to_string()),
    }
}

fn riccati_json(equation: &str, s: &eq::RiccatiSolution, failures: &[eq::CertificateFailure]) -> Value {
    json!({
        "equation": equation,
        "certified": failures.is_empty(),
        "certificate_failures": failures,
        "X": rows(&s.x),
        "K": rows(&s.k),
        "closed_loop_eigenvalues": s.closed_loop_eigenvalues.iter().map(|e| json!([e.0, e.1])).collect::<Vec<_>>(),
        "report": serde_json::to_value(&s.report).expect("serializable"),
    })
}

/// Runs `rideheight solve`.
pub fn run(args: SolveArgs) -> Result<(), Failure> {
    let text = std::fs::read_to_string(&args.input)
        .map_err(|e| Failure::input(format!("--input {}: cannot read it: {e}", args.input.display())))?;
    let v: Value = serde_json::from_str(&text)
        .map_err(|e| Failure::input(format!("--input {} is not valid JSON: {e}", args.input.display())))?;
    let obj = v.as_object().ok_or_else(|| {
        Failure::input(format!(
            "--input {} must hold a JSON object with the matrices as fields",
            args.input.display()
        ))
    })?;
    let a = matrix(obj, "A", true)?.expect("required");
    let out = match args.equation {
        Equation::Care | Equation::Dare => {
            let b = matrix(obj, "B", true)?.expect("required");
            let q = matrix(obj, "Q", true)?.expect("required");
            let r = matrix(obj, "R", true)?.expect("required");
            let n = matrix(obj, "N", false)?;
            let opts = RiccatiOptions {
                allow_indefinite_q: args.allow_indefinite_q,
                rank_tolerance: args.rank_tol,
                max_refinement_steps: args.max_refinement_steps,
            };
            let name = if matches!(args.equation, Equation::Care) {
                "care"
            } else {
                "dare"
            };
            let result = match args.equation {
                Equation::Care => eq::care(&a, &b, &q, &r, n.as_ref(), &opts),
                _ => eq::dare(&a, &b, &q, &r, n.as_ref(), &opts),
            };
            match result {
                Ok(s) => {
                    if !s.report.margin_resolved {
                        eprintln!(
                            "warning: the closed loop's stability margin is within the estimated uncertainty of its eigenvalues: the problem is at the limit of what float64 can decide (see report.statement)"
                        );
                    }
                    riccati_json(name, &s, &[])
                }
                // Not certified: the solution is printed for inspection, and the exit code
                // (3) and stderr say it must not be used.
                Err(EquationError::NotCertified(u)) => {
                    println!(
                        "{}",
                        serde_json::to_string_pretty(&riccati_json(name, &u.solution, &u.failures))
                            .expect("serializable")
                    );
                    return Err(eq_err(EquationError::NotCertified(u)));
                }
                Err(e) => return Err(eq_err(e)),
            }
        }
        Equation::Sylvester => {
            let b = matrix(obj, "B", true)?.expect("required");
            let c = matrix(obj, "C", true)?.expect("required");
            let s = eq::sylvester(&a, &b, &c).map_err(eq_err)?;
            json!({"equation": "sylvester", "X": rows(&s.x), "report": {"relative_residual": s.relative_residual, "eigenvalue_gap": s.eigenvalue_gap}})
        }
        Equation::Lyap | Equation::Dlyap => {
            let q = matrix(obj, "Q", true)?.expect("required");
            let s = if matches!(args.equation, Equation::Lyap) {
                eq::lyapunov(&a, &q)
            } else {
                eq::dlyap(&a, &q)
            }
            .map_err(eq_err)?;
            json!({"equation": if matches!(args.equation, Equation::Lyap) { "lyap" } else { "dlyap" }, "X": rows(&s.x), "report": {"relative_residual": s.relative_residual, "eigenvalue_gap": s.eigenvalue_gap}})
        }
    };
    println!("{}", serde_json::to_string_pretty(&out).expect("serializable"));
    Ok(())
}
