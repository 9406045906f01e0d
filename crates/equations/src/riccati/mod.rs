//! Algebraic Riccati equations, continuous (CARE) and discrete (DARE), that are right or say
//! why not.
//!
//! CARE: `AᵀX + XA − (XB + N)R⁻¹(BᵀX + Nᵀ) + Q = 0`, gain `K = R⁻¹(BᵀX + Nᵀ)`.
//!
//! DARE: `AᵀXA − X − (AᵀXB + N)(R + BᵀXB)⁻¹(BᵀXA + Nᵀ) + Q = 0`,
//! gain `K = (R + BᵀXB)⁻¹(BᵀXA + Nᵀ)`.
//!
//! # What is returned
//!
//! - The stabilizing solution (closed loop `A − BK` Hurwitz, or Schur-stable for the DARE)
//!   whenever one exists, including where unstable modes are invisible to the cost: those
//!   are moved to their mirror images, and the report names them (`mirrored_modes`).
//! - Where modes that the cost cannot see lie on the stability boundary (the half-car's
//!   undamped tyre-hop modes), no stabilizing solution exists; the strong solution is
//!   returned ([`SolutionKind::Strong`]): zero gain on exactly those modes, every other mode
//!   stable, each mode left named in `unmoved_modes` with its frequency, damping, states and
//!   reason.
//! - Where a mode no input reaches is unstable, or on the boundary where the cost sees it,
//!   [`EquationError::NotStabilizable`] names it.
//! - A computed solution that fails its certificate (residual, forward-error estimate,
//!   stability of the closed loop formed with the returned gain; see `report`)
//!   is never returned as a success: it comes inside [`EquationError::NotCertified`], with
//!   the checks it failed.
//!
//! `R` must be positive definite for the CARE (its inverse is part of the equation; an
//! ill-conditioned `R` is fine) and positive semidefinite for the DARE (`R = 0` is allowed:
//! only `R + BᵀXB` must be invertible). `Q` (and `Q − NR⁻¹Nᵀ`) must be positive
//! semidefinite unless [`RiccatiOptions::allow_indefinite_q`] is set.
//!
//! # Method, stage by stage (one file each)
//!
//! 1. `problem`: validation; exact power-of-two scaling of time, of the solution and
//!    of the state coordinates (symplectic balancing, Benner 2001), so that neither the
//!    units nor the size of a weight decide anything.
//! 2. `split`: the controllability and observability staircases classify the modes
//!    (the rule in that module's docs) and, where unseen modes lie on the boundary, reduce
//!    the problem to the part without them. Skipped where the sparsity pattern shows every
//!    state reachable and seen and the first solution's closed loop shares no eigenvalue
//!    with the open loop.
//! 3. A first solution: `hamiltonian` (CARE: Laub's Schur method, Laub 1979),
//!    `doubling` (DARE: structure-preserving doubling, Chu, Fan & Lin 2005), or
//!    `pencil` (both: QZ with reordering on the extended pencil, which never inverts
//!    `R`; Van Dooren 1981, Arnold & Laub 1984), tried in that order, the pencil where `R` is
//!    ill-conditioned or singular, where the first path fails or is not certified.
//! 4. `newton`: Newton–Kleinman (CARE) or Hewer (DARE) refinement in residual-correction
//!    form, the residual evaluated in compensated arithmetic on the caller's data, stopped on
//!    the size of the step.
//! 5. `report`: residual, condition and forward-error estimates, the certificate, the
//!    statement in words.

mod doubling;
mod hamiltonian;
mod newton;
mod pencil;
mod problem;
mod report;
pub(crate) mod residual;
mod split;

pub use report::{
    CertificateFailure, MAX_FORWARD_ERROR, RiccatiReport, RiccatiSolution, SolutionKind, SolverPath, Uncertified,
    residual_bound,
};
pub use residual::ACCURATE_RESIDUAL_MAX_N;

use crate::Mat;
use crate::accurate::refined_solve;
use crate::error::EquationError;
use crate::mode::Mode;
use crate::schur::RealSchur;
use nalgebra::Cholesky;
use problem::{Data, Problem};
use split::{boundary_tol, on_boundary, same_eig, unstable};

/// Continuous or discrete time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Time {
    Continuous,
    Discrete,
}

/// Options for [`care`] and [`dare`]. `Default` gives the documented defaults.
#[derive(Clone, Debug)]
pub struct RiccatiOptions {
    /// Accept an indefinite `Q` (H∞-type problems such as CAREX 2.5). Default `false`: an
    /// indefinite `Q` is an error. With it, no modes are classified (the rule needs `Q ⪰ 0`).
    pub allow_indefinite_q: bool,
    /// Rank tolerance for the staircases, relative to `‖A‖_F` of the scaled problem (whose
    /// weight and input matrices are scaled to that norm before any rank decision); `None`:
    /// `n·ε`.
    pub rank_tolerance: Option<f64>,
    /// Maximum Newton refinement steps (default 12; 0 disables refinement).
    pub max_refinement_steps: usize,
}

impl Default for RiccatiOptions {
    fn default() -> Self {
        Self {
            allow_indefinite_q: false,
            rank_tolerance: None,
            max_refinement_steps: 12,
        }
    }
}

/// Solves the CARE `AᵀX + XA − (XB + N)R⁻¹(BᵀX + Nᵀ) + Q = 0` (see the module docs).
///
/// `n_cross` is the optional cross weight `N` (n×m) of the cost `∫ xᵀQx + 2xᵀNu + uᵀRu`.
///
/// # Errors
///
/// Shapes, non-finite entries, `Q`/`R` not symmetric, `R` not positive definite, `Q` (or
/// `Q − NR⁻¹Nᵀ`) not positive semidefinite unless allowed; [`EquationError::NotStabilizable`];
/// [`EquationError::NoStabilizingSolution`] for an indefinite `Q` whose Hamiltonian has
/// eigenvalues on the axis; [`EquationError::NotCertified`] with the solution inside where it
/// fails its certificate; [`EquationError::ComputationFailed`] where no method produced one.
///
/// # Example
///
/// ```
/// use rideheight_equations::{care, Mat, RiccatiOptions};
/// // x' = u, cost ∫ x² + u²: X = 1, K = 1.
/// let one = Mat::from_element(1, 1, 1.0);
/// let s = care(&Mat::zeros(1, 1), &one, &one, &one, None, &RiccatiOptions::default()).unwrap();
/// assert!((s.x[(0, 0)] - 1.0).abs() < 1e-15);
/// assert!(s.report.closed_loop_asymptotically_stable);
/// ```
pub fn care(
    a: &Mat,
    b: &Mat,
    q: &Mat,
    r: &Mat,
    n_cross: Option<&Mat>,
    opts: &RiccatiOptions,
) -> Result<RiccatiSolution, EquationError> {
    solve(Time::Continuous, a, b, q, r, n_cross, opts)
}

/// Solves the DARE `AᵀXA − X − (AᵀXB + N)(R + BᵀXB)⁻¹(BᵀXA + Nᵀ) + Q = 0` (see the module
/// docs); errors as for [`care`], with `R` positive semidefinite.
///
/// # Example
///
/// ```
/// use rideheight_equations::{dare, Mat, RiccatiOptions};
/// // x⁺ = x + u, cost Σ x² + u²: X = (1 + √5)/2.
/// let one = Mat::from_element(1, 1, 1.0);
/// let s = dare(&one, &one, &one, &one, None, &RiccatiOptions::default()).unwrap();
/// assert!((s.x[(0, 0)] - (1.0 + 5f64.sqrt()) / 2.0).abs() < 1e-14);
/// ```
pub fn dare(
    a: &Mat,
    b: &Mat,
    q: &Mat,
    r: &Mat,
    n_cross: Option<&Mat>,
    opts: &RiccatiOptions,
) -> Result<RiccatiSolution, EquationError> {
    solve(Time::Discrete, a, b, q, r, n_cross, opts)
}

/// The modes the analysis classified (empty before it runs).
#[derive(Default)]
struct Modes {
    unmoved: Vec<Mode>,
    mirrored: Vec<Mode>,
}

/// The part of the problem being solved: all of it, or its projection on an orthonormal
/// basis (normalized coordinates), in its own balanced coordinates `y = D·ỹ`.
struct Part<'a> {
    data: Data,
    d: Vec<f64>,
    basis: Option<&'a Mat>,
}

impl<'a> Part<'a> {
    fn new(p: &Problem, basis: Option<&'a Mat>) -> Part<'a> {
        let projected = match basis {
            None => p.norm.clone(),
            Some(z) => {
                let n = &p.norm;
                let proj = |m: &Mat| {
                    let s = z.transpose() * m * z;
                    (&s + s.transpose()) * 0.5
                };
                let mut data = Data {
                    a: z.transpose() * &n.a * z,
                    b: z.transpose() * &n.b,
                    q: proj(&n.q),
                    r: n.r.clone(),
                    n_cross: n.n_cross.as_ref().map(|nc| z.transpose() * nc),
                    inv: None,
                };
                data.inv = n.inv.as_ref().map(|inv| problem::RInverse {
                    chol: inv.chol.clone(),
                    refine: inv.refine,
                    g: proj(&inv.g),
                    a_hat: z.transpose() * &inv.a_hat * z,
                    q_hat: proj(&inv.q_hat),
                });
                data.clear_rounding();
                data
            }
        };
        let d = problem::symplectic_balance(&projected);
        Part {
            data: projected.in_coordinates(&d),
            d,
            basis,
        }
    }

    fn order(&self) -> usize {
        self.data.a.nrows()
    }

    /// An iterate of the part as a full solution in normalized coordinates.
    fn to_full(&self, xs: &Mat) -> Mat {
        let d = &self.d;
        let xp = Mat::from_fn(xs.nrows(), xs.ncols(), |i, j| xs[(i, j)] / (d[i] * d[j]));
        match self.basis {
            None => xp,
            Some(z) => {
                let f = z * xp * z.transpose();
                (&f + f.transpose()) * 0.5
            }
        }
    }

    /// The Frobenius norm of a part's matrix in the caller's (normalized) coordinates: the
    /// basis is orthonormal, so only the balancing `D` matters.
    fn caller_norm(&self, m: &Mat) -> f64 {
        let d = &self.d;
        let mut s = 0.0f64;
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                let v = m[(i, j)] / (d[i] * d[j]);
                s += v * v;
            }
        }
        s.sqrt()
    }

    /// A full residual (normalized coordinates) in the part's coordinates.
    fn to_part(&self, m: Mat) -> Mat {
        let m = match self.basis {
            None => m,
            Some(z) => {
                let s = z.transpose() * m * z;
                (&s + s.transpose()) * 0.5
            }
        };
        let d = &self.d;
        Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] * d[i] * d[j])
    }
}

fn solve(
    time: Time,
    a: &Mat,
    b: &Mat,
    q: &Mat,
    r: &Mat,
    n_cross: Option<&Mat>,
    opts: &RiccatiOptions,
) -> Result<RiccatiSolution, EquationError> {
    let p = problem::prepare(time, a, b, q, r, n_cross, opts.allow_indefinite_q, opts.rank_tolerance)?;
    let analysable = p.q_psd && p.norm.has_cross_free_form();
    // The common case first, without the staircases: where the sparsity pattern shows every
    // state reachable and seen, and the first solution's closed loop shares no eigenvalue
    // with the open loop (an uncontrollable mode, or one the cost does not see and does not
    // move, stays an eigenvalue of A − BK) and holds no mirror image of an unstable one,
    // no mode was left or mirrored and the staircases could only confirm it.
    let mut first = None;
    if !analysable || !structural_gap(&p.norm) {
        let r = attempt(&p, &Part::new(&p, None), &Modes::default(), opts);
        if !analysable {
            return r;
        }
        let clean = match &r {
            Ok(s) => !touches_open_loop(&p, &s.closed_loop_eigenvalues)?,
            Err(_) => false,
        };
        if clean {
            return r;
        }
        first = Some(r);
    }
    let split = split::analyse(&p, opts.rank_tolerance)?;
    let modes = Modes {
        unmoved: split.unmoved,
        mirrored: split.mirrored,
    };
    let split_basis_some = split.basis.is_some();
    match (&split.basis, first) {
        // The first attempt already solved the whole problem: attach what the analysis found.
        (None, Some(r)) => r.map(|s| with_modes(time, s, &modes)).map_err(|e| match e {
            EquationError::NotCertified(mut u) => {
                u.solution = with_modes(time, u.solution, &modes);
                EquationError::NotCertified(u)
            }
            other => other,
        }),
        (None, None) => attempt(&p, &Part::new(&p, None), &modes, opts),
        (Some(z), _) => attempt(&p, &Part::new(&p, Some(z)), &modes, opts),
    }
    .map_err(|e| match e {
        // The analysis has shown that the solution sought exists: a method that found no
        // stable subspace of the right size failed numerically.
        EquationError::NoStabilizingSolution { reason, .. } => EquationError::ComputationFailed {
            reason: format!(
                "a {} solution exists (the system is stabilizable and no mode the cost does not see lies on the stability boundary, apart from those left), but {reason}",
                if split_basis_some { "strong" } else { "stabilizing" }
            ),
        },
        other => other,
    })
}

/// States exactly unreachable or unseen by the sparsity pattern alone (the half-car's tyres).
fn structural_gap(d: &Data) -> bool {
    crate::structure::structurally_reachable(d.a_hat(), &d.b).contains(&false)
        || crate::structure::structurally_reachable(&d.a_hat().transpose(), d.q_hat()).contains(&false)
}

/// Whether a closed loop keeps an open-loop eigenvalue or holds the mirror image of an
/// unstable one (then the analysis must say which modes those are).
fn touches_open_loop(p: &Problem, closed: &[(f64, f64)]) -> Result<bool, EquationError> {
    let open = crate::eig::eigenvalues(&crate::balance::balance(p.norm.a_hat()).0)?;
    let tol = boundary_tol(p.time, p.norm.a_hat());
    let scaled: Vec<(f64, f64)> = closed.iter().map(|e| (e.0 / p.tau, e.1 / p.tau)).collect();
    let mirror = |e: (f64, f64)| match p.time {
        Time::Continuous => (-e.0, e.1),
        Time::Discrete => {
            let m2 = e.0 * e.0 + e.1 * e.1;
            (e.0 / m2, e.1 / m2)
        }
    };
    Ok(open.iter().any(|&o| {
        scaled.iter().any(|&c| same_eig(o, c))
            || (unstable(p.time, o, tol) && scaled.iter().any(|&c| same_eig(mirror(o), c)))
    }))
}

/// Attaches the analysis' modes to a solution found before it ran.
fn with_modes(time: Time, mut s: RiccatiSolution, modes: &Modes) -> RiccatiSolution {
    s.report.unmoved_modes = modes.unmoved.clone();
    s.report.mirrored_modes = modes.mirrored.clone();
    let unresolved = (!s.report.margin_resolved).then(|| {
        (
            match time {
                Time::Continuous => -s.report.stability_margin,
                Time::Discrete => 1.0 - s.report.stability_margin,
            },
            s.report.margin_uncertainty.unwrap_or(f64::INFINITY),
        )
    });
    s.report.statement = report::statement(time, s.report.kind, &modes.unmoved, &modes.mirrored, &[], unresolved);
    s
}

/// The paths to try for a part, in order.
fn paths(p: &Problem, part: &Part) -> Vec<SolverPath> {
    let r_usable = part.data.inv.is_some() && !p.r_ill_conditioned;
    let mut v = Vec::new();
    match p.time {
        Time::Continuous if r_usable => v.push(SolverPath::Hamiltonian),
        Time::Discrete if r_usable => v.push(SolverPath::Doubling),
        _ => {}
    }
    v.push(SolverPath::ExtendedPencil);
    if p.q_psd && part.data.inv.is_some() {
        v.push(SolverPath::NewtonFromStabilizingStart);
    }
    v
}

/// Solves one part by each path in turn until one is certified; otherwise the best
/// uncertified result, or the first error.
fn attempt(p: &Problem, part: &Part, modes: &Modes, opts: &RiccatiOptions) -> Result<RiccatiSolution, EquationError> {
    let mut best: Option<Box<Uncertified>> = None;
    let mut first_err: Option<EquationError> = None;
    if part.order() == 0 {
        return finish(p, part, SolverPath::Hamiltonian, empty_refined(), None, modes);
    }
    for path in paths(p, part) {
        let outcome = (|| -> Result<RiccatiSolution, EquationError> {
            let (x0, similar) = match path {
                SolverPath::Hamiltonian => {
                    let (x, s) = hamiltonian::solve(&part.data)?;
                    (x, Some(s))
                }
                SolverPath::Doubling => (doubling::solve(&part.data)?, None),
                SolverPath::ExtendedPencil => (pencil::solve(p.time, &part.data)?, None),
                SolverPath::NewtonFromStabilizingStart => (newton::stabilizing_start(p.time, &part.data)?, None),
            };
            // From a start that is only stabilizing, Newton needs more than the few steps
            // that polish a first solution (it converges monotonically, quadratically at
            // the end: Kleinman 1968, Hewer 1971).
            let steps = if path == SolverPath::NewtonFromStabilizingStart && opts.max_refinement_steps > 0 {
                opts.max_refinement_steps.max(60)
            } else {
                opts.max_refinement_steps
            };
            let res_fn = |xs: &Mat, lo: &Mat, compensated: bool| residual_for(p, part, xs, lo, compensated);
            let frozen = similar.as_ref();
            let caller_norm = |m: &Mat| part.caller_norm(m);
            let refined = newton::refine(p.time, &part.data, x0, steps, &res_fn, frozen, &caller_norm);
            finish(p, part, path, refined, similar.as_ref(), modes)
        })();
        match outcome {
            Ok(s) => return Ok(s),
            Err(EquationError::NotCertified(u)) => {
                let better = best.as_ref().is_none_or(|b| quality(&u) < quality(b));
                if better {
                    best = Some(u);
                }
            }
            Err(e) => {
                if first_err.is_none() {
                    first_err = Some(e);
                }
            }
        }
    }
    match (best, first_err) {
        (Some(u), _) => Err(EquationError::NotCertified(u)),
        (None, Some(e)) => Err(e),
        (None, None) => Err(EquationError::ComputationFailed {
            reason: "no method applies to this problem".into(),
        }),
    }
}

/// Ranks uncertified results: fewer failed checks, then the smaller forward-error estimate.
fn quality(u: &Uncertified) -> (usize, f64) {
    (
        u.failures.len(),
        u.solution.report.forward_error_estimate.unwrap_or(f64::INFINITY),
    )
}

fn empty_refined() -> newton::Refined {
    newton::Refined {
        x: Mat::zeros(0, 0),
        steps: 0,
        hist: vec![0.0],
        schur: None,
        residual: Mat::zeros(0, 0),
        relative_residual: 0.0,
        next: None,
        moved: 0.0,
        inverse_norm: None,
    }
}

/// The residual of a part's iterate, evaluated on the caller's (normalized) data and pulled
/// back into the part's coordinates (see `problem` for the coordinate changes).
///
/// On a reduced part the residual is the part's own: the basis `Z` is a general orthogonal
/// matrix, and rounding `Z·X·Zᵀ` would put errors of `ε·max|X|` into directions where the
/// part's solution is orders of magnitude smaller (a mirrored mode beside a large one), which
/// pulled back would swamp the part's true residual. The caller's relative residual is then
/// measured once, on the returned `X`.
fn residual_for(p: &Problem, part: &Part, xs: &Mat, xs_lo: &Mat, compensated: bool) -> (Mat, f64) {
    if part.basis.is_some() {
        return residual::residual(p.time, &part.data, xs, Some(xs_lo), compensated);
    }
    let lo = part.to_full(xs_lo);
    let (rn, rel) = residual::residual(p.time, &p.norm, &part.to_full(xs), Some(&lo), compensated);
    (part.to_part(rn), rel)
}

/// The gain `K` for the data `d` at `x`.
fn gain(time: Time, d: &Data, x: &Mat) -> Option<Mat> {
    let bt_x = d.b.transpose() * x;
    match time {
        Time::Continuous => {
            let mut rhs = bt_x;
            if let Some(nc) = &d.n_cross {
                rhs += nc.transpose();
            }
            d.r_solve(&rhs)
        }
        Time::Discrete => {
            let s = &d.r + &bt_x * &d.b;
            let s = (&s + s.transpose()) * 0.5;
            let mut rhs = &bt_x * &d.a;
            if let Some(nc) = &d.n_cross {
                rhs += nc.transpose();
            }
            match Cholesky::new(s.clone()) {
                Some(c) => Some(refined_solve(&s, &c, &rhs)),
                None => s.lu().solve(&rhs),
            }
        }
    }
}

fn margin_of(time: Time, e: &[(f64, f64)]) -> f64 {
    match time {
        Time::Continuous => e.iter().map(|v| v.0).fold(f64::NEG_INFINITY, f64::max),
        Time::Discrete => e.iter().map(|v| v.0.hypot(v.1)).fold(0.0, f64::max),
    }
}

/// Builds the solution in the caller's units and checks its certificate.
fn finish(
    p: &Problem,
    part: &Part,
    path: SolverPath,
    refined: newton::Refined,
    similar: Option<&hamiltonian::Similar>,
    modes: &Modes,
) -> Result<RiccatiSolution, EquationError> {
    let time = p.time;
    let n = p.norm.a.nrows();
    let x_sub = &refined.x;
    let x_norm = part.to_full(x_sub);
    let k_norm = gain(time, &p.norm, &x_norm).unwrap_or_else(|| Mat::from_element(p.norm.b.ncols(), n, f64::NAN));
    let finite = x_norm.iter().chain(k_norm.iter()).all(|v| v.is_finite());

    // The solved part's closed loop, in its balanced coordinates: its eigenvalues, margin,
    // conditioning and certificate. The whole closed loop is block triangular in the
    // coordinates of the split (the left modes get no gain), so its eigenvalues are the
    // solved part's and the left boundary modes' (computing them from A − BK instead would
    // mix a fast loop's rounding into the slow modes at large weights).
    let solved_order = part.order();
    let boundary: Vec<Mode> = modes
        .unmoved
        .iter()
        .filter(|m| on_boundary(time, (m.re / p.tau, m.im / p.tau), boundary_tol(time, p.norm.a_hat())))
        .cloned()
        .collect();
    let (sub_eigs, solved_margin, cond, ferr, uncertainty, rounding) = if solved_order == 0 {
        (Vec::new(), f64::NEG_INFINITY, Some(0.0), Some(0.0), Some(0.0), 0.0)
    } else if !finite {
        (Vec::new(), f64::NAN, None, None, None, f64::NAN)
    } else {
        let ac_sub = newton::closed_loop(time, &part.data, x_sub);
        let ac_bal = crate::balance::balance(&ac_sub).0;
        // The Schur solution's closed loop is T11 up to the refinement's change of X: where
        // that change is at rounding level, its eigenvalues are those of the returned loop.
        // (T11's eigenvalues stand for the returned loop's where the relative change of X is
        // below 1e-8 and the margin they give is a thousand times larger than the change it
        // can make, ‖ΔA_c‖ ≤ moved·‖A_c‖; otherwise the returned loop's are computed.)
        let near_schur = similar.filter(|_| refined.moved <= 1e3 * f64::EPSILON);
        let t11_eigs = similar.filter(|_| refined.moved <= 1e-8).map(|sim| {
            RealSchur {
                t: sim.t11.clone(),
                z: Mat::zeros(0, sim.t11.nrows()),
            }
            .eigenvalues()
        });
        let dist_of = |m: f64| match time {
            Time::Continuous => -m,
            Time::Discrete => 1.0 - m,
        };
        let sub_eigs = match t11_eigs {
            Some(e) if dist_of(margin_of(time, &e)) > 1e3 * refined.moved * ac_bal.norm() => e,
            _ => RealSchur::triangular_only(&ac_bal)?.eigenvalues(),
        };
        let margin = margin_of(time, &sub_eigs);
        // Rounding of the computed eigenvalues, and √ε·|λ| for the eigenvalue closest to the
        // boundary: a double eigenvalue there (an exact closed loop on the boundary, CAREX
        // 2.5 at ε ≤ 1e-12) splits by that much under rounding.
        let dist = |e: &(f64, f64)| match time {
            Time::Continuous => -e.0,
            Time::Discrete => 1.0 - e.0.hypot(e.1),
        };
        let crit = sub_eigs
            .iter()
            .min_by(|x, y| dist(x).total_cmp(&dist(y)))
            .map_or(0.0, |e| e.0.hypot(e.1));
        let rounding = boundary_tol(time, &ac_bal).max(f64::EPSILON.sqrt() * crit);
        // The cheapest solver in the closed loop that is still close to the returned one.
        let solver = match (near_schur, refined.schur.as_ref()) {
            (Some(sim), _) => report::closed_loop_solver(time, &ac_sub, None, Some(sim)),
            (None, Some(sch)) => report::closed_loop_solver(time, &ac_sub, Some(sch), None),
            (None, None) => report::closed_loop_solver(time, &ac_sub, None, similar),
        };
        let xn = x_sub.norm().max(f64::MIN_POSITIVE);
        let terms = match time {
            Time::Continuous => {
                let g = part.data.inv.as_ref().map_or(0.0, |i| (x_sub * &i.g * x_sub).norm());
                2.0 * (x_sub * &part.data.a).norm() + g + part.data.q.norm()
            }
            Time::Discrete => (part.data.a.transpose() * x_sub * &part.data.a).norm() + xn + part.data.q.norm(),
        };
        // The frozen form's estimate where the loop is that one (the refinement computed it).
        let om = match (near_schur, refined.inverse_norm) {
            (Some(_), Some(om)) => Some(om),
            _ => solver
                .as_ref()
                .and_then(|f| report::inverse_operator_norm_with(solved_order, f.as_ref())),
        };
        let err = match refined.next {
            Some(e) => Some(e),
            None => solver.as_ref().and_then(|f| f(&(-&refined.residual))),
        };
        // The error relative to X in the caller's coordinates.
        let ferr = err
            .as_ref()
            .map(|e| part.caller_norm(e) / part.caller_norm(x_sub).max(f64::MIN_POSITIVE) + f64::EPSILON);
        // How far the margin moves between X and X + E: bounded by ‖ΔA_c‖ for a normal closed
        // loop; computed where that bound is not far below the margin itself.
        let unc = err.as_ref().and_then(|e| {
            let shifted = newton::closed_loop(time, &part.data, &(x_sub + e));
            let bound = (&shifted - &ac_sub).norm();
            let dist = match time {
                Time::Continuous => -margin,
                Time::Discrete => 1.0 - margin,
            };
            if 1e3 * bound < dist {
                return Some(bound.max(rounding));
            }
            let moved = crate::balance::balance(&shifted).0;
            let m2 = margin_of(time, &RealSchur::triangular_only(&moved).ok()?.eigenvalues());
            Some((m2 - margin).abs().max(rounding))
        });
        (sub_eigs, margin, om.map(|om| om * terms / xn), ferr, unc, rounding)
    };
    let closed: Vec<(f64, f64)> = sub_eigs
        .iter()
        .map(|e| (e.0 * p.tau, e.1 * p.tau))
        .chain(boundary.iter().map(|m| (m.re, m.im)))
        .collect();
    let stable = finite && boundary.is_empty() && sub_eigs.iter().all(|&e| !unstable(time, e, 0.0));
    // Caller's units for margins (continuous time: eigenvalues × τ).
    let unit = if time == Time::Continuous { p.tau } else { 1.0 };
    let distance = |m: f64| match time {
        Time::Continuous => -m,
        Time::Discrete => 1.0 - m,
    };
    // The caller's relative residual (already measured on the caller's data without a
    // reduction).
    // With an ill-conditioned R a working-precision residual carries an error of cond(R)·ε
    // (its quadratic term needs R⁻¹): above the order where residuals are compensated anyway,
    // the certificate's residual is then evaluated compensated, with refined solves.
    let large_ill = p.r_ill_conditioned && n > residual::ACCURATE_RESIDUAL_MAX_N;
    let relative_residual = if !finite {
        f64::NAN
    } else if large_ill {
        residual::compensated(time, &p.norm, &x_norm)
    } else if part.basis.is_some() {
        residual::residual(time, &p.norm, &x_norm, None, true).1
    } else {
        refined.relative_residual
    };
    // The iterate Newton ended on is double-double (`X + X_lo`); X is its rounding. Where R
    // is very ill-conditioned, rounding alone can put the float64 X's residual above the
    // bound (no float64 matrix does better): the certificate then judges the iterate, and
    // the report gives both.
    let iterate_residual = refined.relative_residual.min(relative_residual);
    let checks = report::Checks {
        finite,
        relative_residual: iterate_residual,
        n,
        forward_error: ferr,
        solved_margin: solved_margin * unit,
    };
    let failures = checks.failures(time);
    let margin_resolved = solved_order == 0 || uncertainty.is_some_and(|u| distance(solved_margin) > u.max(rounding));

    let kind = if part.basis.is_some() {
        SolutionKind::Strong
    } else {
        SolutionKind::Stabilizing
    };
    let x = &x_norm * p.alpha;
    let k = &k_norm * p.tau;
    let mut failures = failures;
    if failures.is_empty() && !x.iter().chain(k.iter()).all(|v| v.is_finite()) {
        failures.push(report::CertificateFailure::NonFinite);
    }
    let steps = refined.steps;
    let base = match path {
        SolverPath::Hamiltonian => format!(
            "Schur method on the balanced Hamiltonian (Laub 1979) + {steps} Newton–Kleinman step(s) with line search"
        ),
        SolverPath::Doubling => format!("structure-preserving doubling (Chu, Fan & Lin 2005) + {steps} Hewer step(s)"),
        SolverPath::ExtendedPencil => format!(
            "QZ on the extended pencil (Van Dooren 1981) + {steps} {} step(s)",
            if time == Time::Continuous {
                "Newton–Kleinman"
            } else {
                "Hewer"
            }
        ),
        SolverPath::NewtonFromStabilizingStart => format!(
            "{steps} {} step(s) from the stabilizing solution for Q = c·I",
            if time == Time::Continuous {
                "Newton–Kleinman"
            } else {
                "Hewer"
            }
        ),
    };
    let method = match kind {
        SolutionKind::Stabilizing => base,
        SolutionKind::Strong => {
            format!("restriction to the part without the boundary modes (order {solved_order} of {n}), {base}")
        }
    };
    let boundary: Vec<Mode> = modes
        .unmoved
        .iter()
        .filter(|m| on_boundary(time, (m.re / p.tau, m.im / p.tau), boundary_tol(time, p.norm.a_hat())))
        .cloned()
        .collect();
    let unresolved = (!margin_resolved).then(|| {
        (
            distance(solved_margin) * unit,
            uncertainty.map_or(f64::INFINITY, |u| u.max(rounding) * unit),
        )
    });
    let statement = report::statement(time, kind, &modes.unmoved, &modes.mirrored, &boundary, unresolved);
    let full_margin = margin_of(
        time,
        &closed.iter().map(|e| (e.0 / unit, e.1 / unit)).collect::<Vec<_>>(),
    ) * unit;
    let solution = RiccatiSolution {
        x,
        k,
        closed_loop_eigenvalues: closed,
        report: RiccatiReport {
            kind,
            path,
            method,
            relative_residual,
            iterate_residual,
            condition_estimate: cond,
            forward_error_estimate: ferr,
            closed_loop_asymptotically_stable: stable,
            stability_margin: full_margin,
            margin_uncertainty: uncertainty.map(|u| u.max(rounding) * unit),
            stabilizing_certified: failures.is_empty(),
            margin_resolved,
            unmoved_modes: modes.unmoved.clone(),
            boundary_modes: boundary,
            mirrored_modes: modes.mirrored.clone(),
            solved_order,
            refinement_steps: steps,
            residual_history: refined.hist,
            statement,
        },
    };
    if failures.is_empty() {
        Ok(solution)
    } else {
        Err(EquationError::NotCertified(Box::new(Uncertified {
            solution,
            failures,
        })))
    }
}
