//! The matrix equations: `care`, `dare`, `lyap`, `dlyap`, `sylvester`, with their reports as
//! small typed objects.

use crate::convert::{array2, eig_array, equation_error, matrix, opt_matrix, raise};
use numpy::{Complex64, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rideheight_equations::{
    self as eq, CertificateFailure as Failure, Mat, Mode as RMode, ModeReason, RiccatiOptions, SolutionKind, SolverPath,
};
use std::sync::Arc;

/// What an equation's results are named by: the equation and the names of its states (for
/// the modes of a report); `x1`, `x2`, … where none were given.
#[derive(Clone, Default)]
pub struct Names {
    /// `care`, `dare`, `lyap`, …
    pub equation: &'static str,
    /// State names, one per row of `A`.
    pub states: Option<Arc<Vec<String>>>,
}

impl Names {
    /// An equation with unnamed states.
    pub fn plain(equation: &'static str) -> Self {
        Self { equation, states: None }
    }

    /// The name of state `i`.
    pub fn state(&self, i: usize) -> String {
        self.states
            .as_ref()
            .and_then(|s| s.get(i).cloned())
            .unwrap_or_else(|| format!("x{}", i + 1))
    }

    fn discrete(&self) -> bool {
        matches!(self.equation, "dare" | "dlqr")
    }
}

fn reason_str(r: ModeReason) -> &'static str {
    match r {
        ModeReason::UnseenByCost => "unseen-by-cost",
        ModeReason::Unreachable => "unreachable",
    }
}

/// One mode (eigenvalue) of a system, with what it means physically: frequency, damping,
/// the states it lives in (by name) and why a design left it where it is.
#[pyclass(frozen, module = "rideheight", name = "Mode")]
pub struct PyMode {
    re: f64,
    im: f64,
    frequency_hz: f64,
    damping_ratio: f64,
    states: Vec<String>,
    indices: Vec<usize>,
    weights: Vec<f64>,
    reason: Option<&'static str>,
}

impl PyMode {
    /// A mode of the Rust layer with its states named.
    pub fn new(m: &RMode, names: &Names) -> Self {
        Self {
            re: m.re,
            im: m.im,
            frequency_hz: m.frequency_hz,
            damping_ratio: m.damping_ratio,
            states: m.states.iter().map(|(i, _)| names.state(*i)).collect(),
            indices: m.states.iter().map(|(i, _)| *i).collect(),
            weights: m.states.iter().map(|(_, w)| *w).collect(),
            reason: m.reason.map(reason_str),
        }
    }
}

#[pymethods]
impl PyMode {
    /// The eigenvalue λ (1/s, or the discrete eigenvalue z for a DARE).
    #[getter]
    fn eigenvalue(&self) -> Complex64 {
        Complex64::new(self.re, self.im)
    }
    /// Real part of λ.
    #[getter]
    fn re(&self) -> f64 {
        self.re
    }
    /// Imaginary part of λ.
    #[getter]
    fn im(&self) -> f64 {
        self.im
    }
    /// Undamped natural frequency |λ|/(2π) in Hz.
    #[getter]
    fn frequency_hz(&self) -> f64 {
        self.frequency_hz
    }
    /// Damping ratio −Re λ/|λ| (1 for a real stable pole, negative when growing).
    #[getter]
    fn damping_ratio(&self) -> f64 {
        self.damping_ratio
    }
    /// Names of the states the mode lives in, largest share first.
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.states)
    }
    /// Indices (0-based) of those states.
    #[getter]
    fn state_indices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.indices)
    }
    /// Each state's share of the mode, in (0, 1], the largest 1.
    #[getter]
    fn state_weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.weights)
    }
    /// Why the mode was left unmoved: `"unseen-by-cost"`, `"unreachable"`, or None.
    #[getter]
    fn reason(&self) -> Option<&'static str> {
        self.reason
    }
    /// The mode as a plain dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("re", self.re)?;
        d.set_item("im", self.im)?;
        d.set_item("frequency_hz", self.frequency_hz)?;
        d.set_item("damping_ratio", self.damping_ratio)?;
        d.set_item("states", &self.states)?;
        d.set_item("state_indices", &self.indices)?;
        d.set_item("state_weights", &self.weights)?;
        d.set_item("reason", self.reason)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        let lam = if self.im == 0.0 {
            g(self.re, 6)
        } else {
            format!(
                "{}{}{}j",
                g(self.re, 6),
                if self.im < 0.0 { "-" } else { "+" },
                g(self.im.abs(), 6)
            )
        };
        format!(
            "Mode({lam}, {} Hz, damping {}, states=({}){})",
            g(self.frequency_hz, 4),
            g(self.damping_ratio, 3),
            self.states
                .iter()
                .map(|s| format!("'{s}'"))
                .collect::<Vec<_>>()
                .join(", "),
            self.reason.map(|r| format!(", reason='{r}'")).unwrap_or_default()
        )
    }
}

/// A list of modes as Python objects.
pub fn modes_list<'py>(py: Python<'py>, modes: &[RMode], names: &Names) -> PyResult<Bound<'py, PyAny>> {
    let items: Vec<PyMode> = modes.iter().map(|m| PyMode::new(m, names)).collect();
    Ok(PyList::new(py, items)?.into_any())
}

fn kind_str(k: SolutionKind) -> &'static str {
    match k {
        SolutionKind::Stabilizing => "stabilizing",
        SolutionKind::Strong => "strong",
    }
}

fn path_str(p: SolverPath) -> &'static str {
    match p {
        SolverPath::Hamiltonian => "hamiltonian",
        SolverPath::Doubling => "doubling",
        SolverPath::ExtendedPencil => "extended-pencil",
        SolverPath::NewtonFromStabilizingStart => "newton-from-stabilizing-start",
    }
}

/// What the Riccati solver did and how good the answer is: the fields of the CLI's
/// `report` (`rideheight solve care|dare`), with the modes' states named.
#[pyclass(frozen, module = "rideheight", name = "RiccatiReport")]
pub struct PyRiccatiReport {
    r: eq::RiccatiReport,
    names: Names,
}

impl PyRiccatiReport {
    /// The report of a solution, its modes named by `names`.
    pub fn new(r: eq::RiccatiReport, names: Names) -> Self {
        Self { r, names }
    }
}

#[pymethods]
impl PyRiccatiReport {
    /// `"care"` or `"dare"`.
    #[getter]
    fn equation(&self) -> &'static str {
        if self.names.discrete() { "dare" } else { "care" }
    }
    /// `"stabilizing"`, or `"strong"`: modes the cost does not see lie on the stability
    /// boundary, so no stabilizing solution exists; they get zero gain, every other mode is
    /// stable.
    #[getter]
    fn kind(&self) -> &'static str {
        kind_str(self.r.kind)
    }
    /// `"hamiltonian"`, `"doubling"`, `"extended-pencil"` or `"newton-from-stabilizing-start"`.
    #[getter]
    fn path(&self) -> &'static str {
        path_str(self.r.path)
    }
    /// What was done, in words.
    #[getter]
    fn method(&self) -> &str {
        &self.r.method
    }
    /// ‖Res‖_F / Σ‖terms‖_F on the caller's data.
    #[getter]
    fn relative_residual(&self) -> f64 {
        self.r.relative_residual
    }
    /// The same for the double-double iterate the refinement ended on (the certificate's).
    #[getter]
    fn iterate_residual(&self) -> f64 {
        self.r.iterate_residual
    }
    /// First-order relative condition estimate (None where it could not be formed).
    #[getter]
    fn condition_estimate(&self) -> Option<f64> {
        self.r.condition_estimate
    }
    /// First-order relative forward-error estimate ‖Ω⁻¹(Res)‖/‖X‖ + ε.
    #[getter]
    fn forward_error_estimate(&self) -> Option<f64> {
        self.r.forward_error_estimate
    }
    /// Whether every closed-loop eigenvalue is strictly stable (False for `strong`).
    #[getter]
    fn closed_loop_asymptotically_stable(&self) -> bool {
        self.r.closed_loop_asymptotically_stable
    }
    /// max Re λ (CARE) or max |λ| (DARE) of the whole closed loop.
    #[getter]
    fn stability_margin(&self) -> f64 {
        self.r.stability_margin
    }
    /// Estimated uncertainty of the solved part's margin.
    #[getter]
    fn margin_uncertainty(&self) -> Option<f64> {
        self.r.margin_uncertainty
    }
    /// The certificate passed (finite, residual and forward-error bounds, stable closed loop
    /// of the part solved). True for every returned solution; False only on the solution
    /// inside a `NotCertifiedError`.
    #[getter]
    fn stabilizing_certified(&self) -> bool {
        self.r.stabilizing_certified
    }
    /// Alias of `stabilizing_certified`.
    #[getter]
    fn certified(&self) -> bool {
        self.r.stabilizing_certified
    }
    /// Whether the margin is larger than how far the closed-loop eigenvalues may be off.
    #[getter]
    fn margin_resolved(&self) -> bool {
        self.r.margin_resolved
    }
    /// Modes left where they are, with their states named and the reason.
    #[getter]
    fn unmoved_modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        modes_list(py, &self.r.unmoved_modes, &self.names)
    }
    /// Those of them on the stability boundary.
    #[getter]
    fn boundary_modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        modes_list(py, &self.r.boundary_modes, &self.names)
    }
    /// Unstable modes the cost does not see, moved to their mirror images.
    #[getter]
    fn mirrored_modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        modes_list(py, &self.r.mirrored_modes, &self.names)
    }
    /// Order of the part actually solved (n, or less where boundary modes were left).
    #[getter]
    fn solved_order(&self) -> usize {
        self.r.solved_order
    }
    /// Newton refinement steps taken.
    #[getter]
    fn refinement_steps(&self) -> usize {
        self.r.refinement_steps
    }
    /// Relative residual before refinement and after each step.
    #[getter]
    fn residual_history(&self) -> Vec<f64> {
        self.r.residual_history.clone()
    }
    /// The outcome in words.
    #[getter]
    fn statement(&self) -> &str {
        &self.r.statement
    }
    /// The report as a plain dict (the CLI's JSON `report`, modes with state names).
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        let py = slf.py();
        let d = PyDict::new(py);
        for key in [
            "equation",
            "kind",
            "path",
            "method",
            "relative_residual",
            "iterate_residual",
            "condition_estimate",
            "forward_error_estimate",
            "closed_loop_asymptotically_stable",
            "stability_margin",
            "margin_uncertainty",
            "stabilizing_certified",
            "margin_resolved",
            "solved_order",
            "refinement_steps",
            "residual_history",
            "statement",
        ] {
            d.set_item(key, slf.getattr(key)?)?;
        }
        let me = slf.get();
        for (key, modes) in [
            ("unmoved_modes", &me.r.unmoved_modes),
            ("boundary_modes", &me.r.boundary_modes),
            ("mirrored_modes", &me.r.mirrored_modes),
        ] {
            let l = PyList::empty(py);
            for m in modes {
                l.append(PyMode::new(m, &me.names).to_dict(py)?)?;
            }
            d.set_item(key, l)?;
        }
        Ok(d)
    }
    fn __repr__(&self) -> String {
        let r = &self.r;
        let fmt = |v: Option<f64>| v.map_or("None".to_string(), |x| g(x, 3));
        format!(
            "RiccatiReport({}, kind='{}', path='{}', certified={}, relative_residual={}, condition_estimate={}, forward_error_estimate={}, unmoved_modes={}, boundary_modes={}, mirrored_modes={})",
            self.equation(),
            kind_str(r.kind),
            path_str(r.path),
            if r.stabilizing_certified { "True" } else { "False" },
            g(r.relative_residual, 3),
            fmt(r.condition_estimate),
            fmt(r.forward_error_estimate),
            r.unmoved_modes.len(),
            r.boundary_modes.len(),
            r.mirrored_modes.len()
        )
    }
    fn __str__(&self) -> String {
        self.r.statement.clone()
    }
}

/// One failed check of a Riccati solution's certificate.
#[pyclass(frozen, module = "rideheight", name = "CertificateFailure")]
pub struct PyCertificateFailure {
    f: Failure,
}

#[pymethods]
impl PyCertificateFailure {
    /// `"non-finite"`, `"residual"`, `"forward-error"` or `"unstable"`.
    #[getter]
    fn check(&self) -> &'static str {
        match self.f {
            Failure::NonFinite => "non-finite",
            Failure::Residual { .. } => "residual",
            Failure::ForwardError { .. } => "forward-error",
            Failure::Unstable { .. } => "unstable",
        }
    }
    /// The value checked (the residual, the error estimate or the margin; None for
    /// `non-finite`).
    #[getter]
    fn value(&self) -> Option<f64> {
        match self.f {
            Failure::NonFinite => None,
            Failure::Residual { value, .. } | Failure::ForwardError { value, .. } => Some(value),
            Failure::Unstable { margin } => Some(margin),
        }
    }
    /// The bound it had to meet (0 for `unstable`: the margin must be below it; None for
    /// `non-finite`).
    #[getter]
    fn bound(&self) -> Option<f64> {
        match self.f {
            Failure::NonFinite => None,
            Failure::Residual { bound, .. } | Failure::ForwardError { bound, .. } => Some(bound),
            Failure::Unstable { .. } => Some(0.0),
        }
    }
    /// The check in words (as in the CLI's message).
    #[getter]
    fn message(&self) -> String {
        self.f.to_string()
    }
    fn __repr__(&self) -> String {
        format!("CertificateFailure('{}': {})", self.check(), self.f)
    }
    fn __str__(&self) -> String {
        self.f.to_string()
    }
}

/// A Riccati solution with its gain, closed loop and report.
///
/// Unpacks like python-control's results: `X, L, G = care(...)` (solution, closed-loop
/// eigenvalues, gain) for `care`/`dare`, `K, S, E = lqr(...)` (gain, solution, eigenvalues)
/// for `lqr`/`dlqr`.
#[pyclass(frozen, module = "rideheight", name = "RiccatiSolution")]
pub struct PyRiccatiSolution {
    x: Py<PyArray2<f64>>,
    k: Py<PyArray2<f64>>,
    eigs: Py<PyArray1<Complex64>>,
    report: Py<PyRiccatiReport>,
    failures: Py<PyTuple>,
    /// 0: (X, L, G); 1: (K, S, E).
    lqr_order: bool,
}

impl PyRiccatiSolution {
    /// Converts a Rust solution (with the failed checks of an uncertified one).
    pub fn new(
        py: Python<'_>,
        s: eq::RiccatiSolution,
        failures: Vec<Failure>,
        names: Names,
        lqr_order: bool,
    ) -> PyResult<Self> {
        let fl: Vec<PyCertificateFailure> = failures.into_iter().map(|f| PyCertificateFailure { f }).collect();
        Ok(Self {
            x: array2(py, &s.x).unbind(),
            k: array2(py, &s.k).unbind(),
            eigs: eig_array(py, &s.closed_loop_eigenvalues).unbind(),
            report: Py::new(py, PyRiccatiReport::new(s.report, names))?,
            failures: PyTuple::new(py, fl)?.unbind(),
            lqr_order,
        })
    }

    fn items<'py>(&self, py: Python<'py>) -> [Bound<'py, PyAny>; 3] {
        let x = self.x.bind(py).clone().into_any();
        let k = self.k.bind(py).clone().into_any();
        let e = self.eigs.bind(py).clone().into_any();
        if self.lqr_order { [k, x, e] } else { [x, e, k] }
    }
}

#[pymethods]
impl PyRiccatiSolution {
    /// The solution X (symmetric, n×n).
    #[getter(X)]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.x.bind(py).clone()
    }
    /// The gain K (m×n; the control is u = −K·x).
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.k.bind(py).clone()
    }
    /// Eigenvalues of A − B·K (complex, n).
    #[getter]
    fn closed_loop_eigenvalues<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        self.eigs.bind(py).clone()
    }
    /// The solver's report.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> Bound<'py, PyRiccatiReport> {
        self.report.bind(py).clone()
    }
    /// Whether the certificate passed (always True for a returned solution).
    #[getter]
    fn certified(&self, py: Python<'_>) -> bool {
        self.report.bind(py).get().r.stabilizing_certified
    }
    /// The certificate's failed checks (empty for a returned solution).
    #[getter]
    fn failures<'py>(&self, py: Python<'py>) -> Bound<'py, PyTuple> {
        self.failures.bind(py).clone()
    }
    fn __len__(&self) -> usize {
        3
    }
    fn __getitem__<'py>(&self, py: Python<'py>, i: isize) -> PyResult<Bound<'py, PyAny>> {
        let idx = if i < 0 { i + 3 } else { i };
        if !(0..3).contains(&idx) {
            return Err(pyo3::exceptions::PyIndexError::new_err(
                "RiccatiSolution index out of range (it has 3 items)",
            ));
        }
        Ok(self.items(py)[idx as usize].clone())
    }
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        PyTuple::new(py, self.items(py))?
            .into_any()
            .try_iter()
            .map(|i| i.into_any())
    }
    fn __repr__(&self, py: Python<'_>) -> String {
        let r = &self.report.bind(py).get().r;
        format!(
            "RiccatiSolution({}, n={}, kind='{}', certified={}, relative_residual={}; unpacks as {})",
            self.report.bind(py).get().equation(),
            self.x.bind(py).len().unwrap_or(0),
            kind_str(r.kind),
            if r.stabilizing_certified { "True" } else { "False" },
            g(r.relative_residual, 3),
            if self.lqr_order { "(K, S, E)" } else { "(X, L, G)" }
        )
    }
}

/// The `NotCertifiedError` for an uncertified solution: the solution, its failed checks and
/// its report as attributes.
pub fn not_certified(py: Python<'_>, u: eq::Uncertified, message: String, names: &Names) -> PyErr {
    let lqr = matches!(names.equation, "lqr" | "dlqr");
    let make = || -> PyResult<PyErr> {
        let sol = Bound::new(
            py,
            PyRiccatiSolution::new(py, u.solution, u.failures, names.clone(), lqr)?,
        )?;
        let failures = sol.get().failures.bind(py).clone().into_any();
        let report = sol.get().report.bind(py).clone().into_any();
        Ok(raise(
            py,
            "NotCertifiedError",
            message.clone(),
            &[("solution", sol.into_any()), ("failures", failures), ("report", report)],
        ))
    };
    make().unwrap_or_else(|e| e)
}

fn state_names(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Arc<Vec<String>>>> {
    match obj {
        None => Ok(None),
        Some(o) if o.is_none() => Ok(None),
        Some(o) => Ok(Some(Arc::new(o.extract::<Vec<String>>()?))),
    }
}

/// Work above which the GIL is released (n³ of the CARE at n ≈ 6: about 20 µs).
const DETACH_WORK: usize = 200;

#[allow(clippy::too_many_arguments)]
fn riccati(
    py: Python<'_>,
    discrete: bool,
    a: &Bound<'_, PyAny>,
    b: &Bound<'_, PyAny>,
    q: &Bound<'_, PyAny>,
    r: Option<&Bound<'_, PyAny>>,
    n: Option<&Bound<'_, PyAny>>,
    allow_indefinite_q: bool,
    rank_tolerance: Option<f64>,
    max_refinement_steps: usize,
    names: Option<&Bound<'_, PyAny>>,
    lqr: bool,
) -> PyResult<PyRiccatiSolution> {
    let am = matrix(a, "A")?;
    let bm = matrix(b, "B")?;
    let qm = matrix(q, "Q")?;
    let rm = match opt_matrix(r, "R")? {
        Some(m) => m,
        None => Mat::identity(bm.ncols(), bm.ncols()),
    };
    let nm = opt_matrix(n, "N")?;
    let equation = match (discrete, lqr) {
        (false, false) => "care",
        (true, false) => "dare",
        (false, true) => "lqr",
        (true, true) => "dlqr",
    };
    let names = Names {
        equation,
        states: state_names(names)?,
    };
    if let Some(s) = &names.states
        && s.len() != am.nrows()
    {
        return Err(crate::convert::input_error(
            py,
            format!("state_names has {} names but A has {} rows", s.len(), am.nrows()),
        ));
    }
    let opts = RiccatiOptions {
        allow_indefinite_q,
        rank_tolerance,
        max_refinement_steps,
    };
    let n_states = am.nrows();
    let solve = move || {
        if discrete {
            eq::dare(&am, &bm, &qm, &rm, nm.as_ref(), &opts)
        } else {
            eq::care(&am, &bm, &qm, &rm, nm.as_ref(), &opts)
        }
    };
    let result = if n_states * n_states * n_states > DETACH_WORK {
        py.detach(solve)
    } else {
        solve()
    };
    match result {
        Ok(s) => PyRiccatiSolution::new(py, s, Vec::new(), names, lqr),
        Err(e) => Err(equation_error(py, e, &names)),
    }
}

/// Solves the continuous algebraic Riccati equation
/// `AᵀX + XA − (XB + N)R⁻¹(BᵀX + Nᵀ) + Q = 0` (the CLI's `rideheight solve care`).
///
/// Returns the stabilizing solution, or where modes the cost does not see lie on the
/// imaginary axis (the half-car's undamped tyres) the strong solution that leaves exactly
/// those modes alone; never an uncertified answer. `X, L, G = care(A, B, Q, R)` unpacks as
/// in python-control (solution, closed-loop eigenvalues, gain `G = R⁻¹(BᵀX + Nᵀ)`); the
/// result's `report` says what was done and how good it is.
///
/// Raises `InputError` (shapes, non-finite entries, Q/R not symmetric, R not positive
/// definite, Q not positive semidefinite), `NotStabilizableError`, `NoSolutionError`,
/// `NotCertifiedError` (with `.solution` and `.failures`) and `ComputationFailedError`.
#[pyfunction]
#[pyo3(signature = (A, B, Q, R=None, N=None, *, allow_indefinite_q=false, rank_tolerance=None, max_refinement_steps=12, state_names=None))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn care(
    py: Python<'_>,
    A: &Bound<'_, PyAny>,
    B: &Bound<'_, PyAny>,
    Q: &Bound<'_, PyAny>,
    R: Option<&Bound<'_, PyAny>>,
    N: Option<&Bound<'_, PyAny>>,
    allow_indefinite_q: bool,
    rank_tolerance: Option<f64>,
    max_refinement_steps: usize,
    state_names: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyRiccatiSolution> {
    riccati(
        py,
        false,
        A,
        B,
        Q,
        R,
        N,
        allow_indefinite_q,
        rank_tolerance,
        max_refinement_steps,
        state_names,
        false,
    )
}

/// Solves the discrete algebraic Riccati equation
/// `AᵀXA − X − (AᵀXB + N)(R + BᵀXB)⁻¹(BᵀXA + Nᵀ) + Q = 0` (`rideheight solve dare`).
///
/// As `care`: `X, L, G = dare(A, B, Q, R)` with `G = (R + BᵀXB)⁻¹(BᵀXA + Nᵀ)`; R may be
/// singular (only R + BᵀXB must be invertible).
#[pyfunction]
#[pyo3(signature = (A, B, Q, R=None, N=None, *, allow_indefinite_q=false, rank_tolerance=None, max_refinement_steps=12, state_names=None))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn dare(
    py: Python<'_>,
    A: &Bound<'_, PyAny>,
    B: &Bound<'_, PyAny>,
    Q: &Bound<'_, PyAny>,
    R: Option<&Bound<'_, PyAny>>,
    N: Option<&Bound<'_, PyAny>>,
    allow_indefinite_q: bool,
    rank_tolerance: Option<f64>,
    max_refinement_steps: usize,
    state_names: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyRiccatiSolution> {
    riccati(
        py,
        true,
        A,
        B,
        Q,
        R,
        N,
        allow_indefinite_q,
        rank_tolerance,
        max_refinement_steps,
        state_names,
        false,
    )
}

/// The LQR behind `rideheight.lqr`/`dlqr` (the Python layer sorts out python-control's
/// argument forms): as `care`/`dare`, unpacking as `(K, S, E)`.
#[pyfunction]
#[pyo3(signature = (discrete, A, B, Q, R=None, N=None, state_names=None))]
#[allow(non_snake_case)]
pub fn _lqr(
    py: Python<'_>,
    discrete: bool,
    A: &Bound<'_, PyAny>,
    B: &Bound<'_, PyAny>,
    Q: &Bound<'_, PyAny>,
    R: Option<&Bound<'_, PyAny>>,
    N: Option<&Bound<'_, PyAny>>,
    state_names: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyRiccatiSolution> {
    riccati(py, discrete, A, B, Q, R, N, false, None, 12, state_names, true)
}

/// How well a linear matrix equation's solution satisfies it.
#[pyclass(frozen, module = "rideheight", name = "LinearReport")]
pub struct PyLinearReport {
    equation: &'static str,
    relative_residual: f64,
    eigenvalue_gap: f64,
}

#[pymethods]
impl PyLinearReport {
    /// `"lyap"`, `"dlyap"` or `"sylvester"`.
    #[getter]
    fn equation(&self) -> &'static str {
        self.equation
    }
    /// ‖residual‖_F / (norms of the terms): a backward error.
    #[getter]
    fn relative_residual(&self) -> f64 {
        self.relative_residual
    }
    /// Smallest eigenvalue gap: min |λ_i + μ_j| (continuous) or min |λ_i·μ_j − 1|
    /// (discrete); how far the equation is from singular.
    #[getter]
    fn eigenvalue_gap(&self) -> f64 {
        self.eigenvalue_gap
    }
    /// The report as a plain dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("equation", self.equation)?;
        d.set_item("relative_residual", self.relative_residual)?;
        d.set_item("eigenvalue_gap", self.eigenvalue_gap)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!(
            "LinearReport({}, relative_residual={}, eigenvalue_gap={})",
            self.equation,
            g(self.relative_residual, 3),
            g(self.eigenvalue_gap, 3)
        )
    }
}

fn linear<'py>(
    py: Python<'py>,
    equation: &'static str,
    result: Result<eq::LinearSolution, eq::EquationError>,
    full_output: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let s = result.map_err(|e| equation_error(py, e, &Names::plain(equation)))?;
    let x = array2(py, &s.x).into_any();
    if !full_output {
        return Ok(x);
    }
    let rep = Bound::new(
        py,
        PyLinearReport {
            equation,
            relative_residual: s.relative_residual,
            eigenvalue_gap: s.eigenvalue_gap,
        },
    )?;
    Ok(PyTuple::new(py, [x, rep.into_any()])?.into_any())
}

fn run_detached<T: Send>(py: Python<'_>, n: usize, f: impl FnOnce() -> T + Send) -> T {
    if n * n * n > DETACH_WORK { py.detach(f) } else { f() }
}

/// Solves the continuous Lyapunov equation `AX + XAᵀ + Q = 0` (python-control's `lyap`;
/// `rideheight solve lyap`), or with `C` the Sylvester equation `AX + XQ + C = 0`.
///
/// Returns X, or `(X, LinearReport)` with `full_output=True`. Raises `InputError` (shapes,
/// non-finite entries, Q not symmetric) and `SingularError` where two eigenvalues of A
/// (of A and −Q with C) nearly sum to zero.
#[pyfunction]
#[pyo3(signature = (A, Q, C=None, *, full_output=false))]
#[allow(non_snake_case)]
pub fn lyap<'py>(
    py: Python<'py>,
    A: &Bound<'py, PyAny>,
    Q: &Bound<'py, PyAny>,
    C: Option<&Bound<'py, PyAny>>,
    full_output: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let a = matrix(A, "A")?;
    let n = a.nrows();
    match opt_matrix(C, "C")? {
        None => {
            let q = matrix(Q, "Q")?;
            let r = run_detached(py, n, move || eq::lyapunov(&a, &q));
            linear(py, "lyap", r, full_output)
        }
        Some(c) => {
            let b = matrix(Q, "Q")?;
            let r = run_detached(py, n, move || eq::sylvester(&a, &b, &(-c)));
            linear(py, "sylvester", r, full_output)
        }
    }
}

/// Solves the discrete Lyapunov (Stein) equation `AXAᵀ − X + Q = 0` (python-control's
/// `dlyap`; `rideheight solve dlyap`).
///
/// Returns X, or `(X, LinearReport)` with `full_output=True`. Raises `InputError` and
/// `SingularError` where two eigenvalues of A nearly multiply to one.
#[pyfunction]
#[pyo3(signature = (A, Q, *, full_output=false))]
#[allow(non_snake_case)]
pub fn dlyap<'py>(
    py: Python<'py>,
    A: &Bound<'py, PyAny>,
    Q: &Bound<'py, PyAny>,
    full_output: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let a = matrix(A, "A")?;
    let q = matrix(Q, "Q")?;
    let n = a.nrows();
    let r = run_detached(py, n, move || eq::dlyap(&a, &q));
    linear(py, "dlyap", r, full_output)
}

/// Solves the Sylvester equation `AX + XB = C` (scipy's `solve_sylvester`; `rideheight
/// solve sylvester`) by Bartels–Stewart.
///
/// Returns X, or `(X, LinearReport)` with `full_output=True`. Raises `InputError` and
/// `SingularError` where A and −B nearly share an eigenvalue.
#[pyfunction]
#[pyo3(signature = (A, B, C, *, full_output=false))]
#[allow(non_snake_case)]
pub fn sylvester<'py>(
    py: Python<'py>,
    A: &Bound<'py, PyAny>,
    B: &Bound<'py, PyAny>,
    C: &Bound<'py, PyAny>,
    full_output: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let a = matrix(A, "A")?;
    let b = matrix(B, "B")?;
    let c = matrix(C, "C")?;
    let n = a.nrows().max(b.nrows());
    let r = run_detached(py, n, move || eq::sylvester(&a, &b, &c));
    linear(py, "sylvester", r, full_output)
}

/// Calls the Rust CARE `reps` times on these matrices, with nothing converted inside the loop
/// (the matrices are read once, the results dropped): what `bench/python_overhead.py` times
/// with the same clock as the Python calls, to find the binding's own cost. Raises as `care`
/// where the equation cannot be solved.
#[pyfunction]
#[pyo3(signature = (A, B, Q, R, reps=1000))]
#[allow(non_snake_case)]
pub fn _care_loop(
    py: Python<'_>,
    A: &Bound<'_, PyAny>,
    B: &Bound<'_, PyAny>,
    Q: &Bound<'_, PyAny>,
    R: &Bound<'_, PyAny>,
    reps: usize,
) -> PyResult<()> {
    let (a, b, q, r) = (matrix(A, "A")?, matrix(B, "B")?, matrix(Q, "Q")?, matrix(R, "R")?);
    let opts = RiccatiOptions::default();
    eq::care(&a, &b, &q, &r, None, &opts).map_err(|e| equation_error(py, e, &Names::plain("care")))?;
    py.detach(|| {
        for _ in 0..reps {
            std::hint::black_box(eq::care(std::hint::black_box(&a), &b, &q, &r, None, &opts)).ok();
        }
    });
    Ok(())
}

/// `v` with `digits` significant digits, as Python's `%g` writes it.
pub fn g(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return if v.is_nan() {
            "nan".into()
        } else if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    if v == 0.0 {
        return "0".into();
    }
    let exp = v.abs().log10().floor() as i32;
    let p = digits.max(1);
    if exp < -4 || exp >= p as i32 {
        let s = format!("{:.*e}", p - 1, v);
        let (mant, e) = s.split_once('e').unwrap_or((&s, "0"));
        let mant = if mant.contains('.') {
            mant.trim_end_matches('0').trim_end_matches('.')
        } else {
            mant
        };
        let e: i32 = e.parse().unwrap_or(0);
        format!("{mant}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
    } else {
        let decimals = (p as i32 - 1 - exp).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}
