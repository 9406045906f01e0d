//! Designs, simulations, analyses, the digital and LQG designs, the export and the paper
//! study: the CLI's commands as functions that return numpy arrays and typed results.

use crate::cars::{PyCar, PyModel, car_arg, index_of, matrix_source, signals};
use crate::convert::{array1, array2, eig_array, input_error, study_error, vehicle_error};
use crate::equations::{Names, PyRiccatiReport};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rideheight_control::{Mat, Regulator, Signal, StateSpace, Weights, design_lqr_feedforward};
use rideheight_study::scenario::{Response, Scenario};
use rideheight_vehicle::{HalfCarParams, MatrixSource, model_from, road_filter};
use std::sync::Arc;

fn to_py<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, v).map_err(PyErr::from)
}

/// The weights from `rho`, `q`/`r` or `bryson`, checked with the CLI's rules and messages.
fn weights(
    py: Python<'_>,
    rho: Option<f64>,
    q: Option<Vec<f64>>,
    r: Option<Vec<f64>>,
    bryson: Option<Vec<f64>>,
) -> PyResult<Weights> {
    if let Some(b) = bryson {
        if rho.is_some() || q.is_some() || r.is_some() {
            return Err(input_error(py, "bryson cannot be combined with rho, q or r".into()));
        }
        if !(b.len() == 3 || b.len() == 4) {
            return Err(input_error(
                py,
                format!(
                    "bryson = {b:?}: give acceptable RMS (CPDP m, pitch rad, force N) or (CPDP, pitch, front force, rear force)"
                ),
            ));
        }
        let f1 = if b.len() == 4 { b[3] } else { b[2] };
        return Weights::bryson(&b[..2], &[b[2], f1]).map_err(|e| input_error(py, format!("bryson: {e}")));
    }
    if rho.is_some() && q.is_some() {
        return Err(input_error(py, "give rho or q, not both".into()));
    }
    // The study layer's checks and messages: the CLI's, without the flags' dashes.
    rideheight_study::weights::checked(rho.unwrap_or(1e6), q.as_deref(), r.as_deref())
        .map_err(|e| input_error(py, e.to_string()))
}

fn weights_dict<'py>(py: Python<'py>, w: &Weights) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("q", w.q.clone())?;
    d.set_item("r", w.r.clone())?;
    Ok(d)
}

fn names_of(sys: &StateSpace, equation: &'static str) -> Names {
    Names {
        equation,
        states: Some(Arc::new(sys.states.iter().map(|s| s.name.clone()).collect())),
    }
}

/// An LQR design with road feedforward (Metz & Maddock eqs. (27)–(28)) for one car:
/// `u = −F1·x − F2·x_d`.
#[pyclass(frozen, module = "rideheight", name = "Design")]
pub struct PyDesign {
    car: HalfCarParams,
    source: MatrixSource,
    sys: Arc<StateSpace>,
    a_d: Mat,
    reg: Regulator,
    w: Weights,
}

#[pymethods]
impl PyDesign {
    /// The car designed for.
    #[getter]
    fn car(&self) -> PyCar {
        PyCar { p: self.car.clone() }
    }
    /// The model designed on (named states, inputs, disturbances, outputs).
    #[getter]
    fn model(&self) -> PyModel {
        PyModel::new((*self.sys).clone(), self.car.name.clone())
    }
    /// `"derived"` or `"printed"`: the matrices designed on.
    #[getter]
    fn matrices(&self) -> &'static str {
        match self.source {
            MatrixSource::Derived => "derived",
            MatrixSource::Printed => "printed",
        }
    }
    /// The weights: `{"q": [q_cpdp, q_pitch], "r": [r_front, r_rear]}`.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        weights_dict(py, &self.w)
    }
    /// Feedback gain F1 (inputs × states).
    #[getter(F1)]
    fn f1<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.reg.f1).into_any()
    }
    /// Feedforward gain F2 on the road filter's states (inputs × road states).
    #[getter(F2)]
    fn f2<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.reg.f2).into_any()
    }
    /// Riccati solution P11 of (27).
    #[getter(P11)]
    fn p11<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.reg.p11).into_any()
    }
    /// Sylvester solution P12 of (28).
    #[getter(P12)]
    fn p12<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.reg.p12).into_any()
    }
    /// The road filter A_d the feedforward was designed for.
    #[getter(A_d)]
    fn a_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.a_d).into_any()
    }
    /// Closed-loop poles, the eigenvalues of A − B·F1 (complex).
    #[getter]
    fn closed_loop_poles<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        eig_array(py, &self.reg.closed_loop_poles).into_any()
    }
    /// The Riccati solver's report, modes named by the car's states.
    #[getter]
    fn report(&self) -> Option<PyRiccatiReport> {
        self.reg
            .riccati
            .clone()
            .map(|r| PyRiccatiReport::new(r, names_of(&self.sys, "care")))
    }
    /// Modes the regulator leaves where they are (the undamped tyres of the paper's car).
    #[getter]
    fn unmoved_modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::equations::modes_list(py, self.reg.unmoved_modes(), &names_of(&self.sys, "care"))
    }
    /// Relative residual of the Sylvester equation (28).
    #[getter]
    fn sylvester_residual(&self) -> f64 {
        self.reg.sylvester_residual
    }
    /// The gain of input `input` on state `state`, by name (`gain("F_f", "x7")`).
    fn gain(&self, py: Python<'_>, input: &str, state: &str) -> PyResult<f64> {
        let i = index_of(py, "input", &self.sys.inputs, input)?;
        let j = index_of(py, "state", &self.sys.states, state)?;
        Ok(self.reg.f1[(i, j)])
    }
    /// Simulates the closed loop: see `rideheight.simulate`.
    #[pyo3(signature = (scenario = "initial-pitch", **kwargs))]
    fn simulate(slf: &Bound<'_, Self>, scenario: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Py<PyAny>> {
        let py = slf.py();
        let f = py.import("rideheight")?.getattr("simulate")?;
        Ok(f.call((slf, scenario), kwargs)?.unbind())
    }
    fn __repr__(&self) -> String {
        format!(
            "Design({:?}, Q = diag({:?}), R = diag({:?}), {})",
            self.car.name,
            self.w.q,
            self.w.r,
            self.reg
                .riccati
                .as_ref()
                .map_or("passive".into(), |r| format!("{:?} solution", r.kind).to_lowercase())
        )
    }
}

/// Designs the LQR with road feedforward for a car (the CLI's `rideheight design`).
///
/// `car`: a `Car`, a car file's path, `"builtin:NAME"`, or None for the paper's car.
/// Weights: `rho` (Q = ρ·I, R = I; default 1e6), or `q`/`r` (the diagonals), or `bryson`
/// (acceptable RMS CPDP in m, pitch in rad and force in N, optionally a rear force:
/// Q = diag(1/y²), R = diag(1/F²)). `matrices`: `"derived"` or `"printed"`; `speed` (m/s)
/// runs the car at another speed.
#[pyfunction]
#[pyo3(signature = (car = None, *, rho = None, q = None, r = None, bryson = None, matrices = "derived", speed = None))]
#[allow(clippy::too_many_arguments)]
pub fn design(
    py: Python<'_>,
    car: Option<&Bound<'_, PyAny>>,
    rho: Option<f64>,
    q: Option<Vec<f64>>,
    r: Option<Vec<f64>>,
    bryson: Option<Vec<f64>>,
    matrices: &str,
    speed: Option<f64>,
) -> PyResult<PyDesign> {
    let mut p = car_arg(py, car)?;
    if let Some(v) = speed {
        p = p.at_speed(v).map_err(|e| vehicle_error(py, e))?;
    }
    let w = weights(py, rho, q, r, bryson)?;
    let source = matrix_source(py, matrices)?;
    let sys = model_from(&p, source);
    let a_d = road_filter(&p);
    let names = names_of(&sys, "care");
    let reg = py
        .detach(|| design_lqr_feedforward(&sys, &a_d, &w))
        .map_err(|e| crate::convert::control_error(py, e, &names))?;
    Ok(PyDesign {
        car: p,
        source,
        sys: Arc::new(sys),
        a_d,
        reg,
        w,
    })
}

/// A sampled closed-loop response: time along the last axis, as in python-control.
#[pyclass(frozen, module = "rideheight", name = "Response")]
pub struct PyResponse {
    r: Arc<Response>,
    sys: Arc<StateSpace>,
    label: String,
    limits: Option<rideheight_study::nonlinear::LimitReport>,
}

#[pymethods]
impl PyResponse {
    /// What was simulated (the scenario's label).
    #[getter]
    fn scenario(&self) -> &str {
        &self.label
    }
    /// Times (s), shape (N+1,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, &self.r.t).into_any()
    }
    /// States, shape (n, N+1), in the order of `state_names`.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.r.x).into_any()
    }
    /// Outputs (CPDP in m, pitch in rad), shape (p, N+1).
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.r.y).into_any()
    }
    /// Actuator forces (N), shape (m, N+1).
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.r.u).into_any()
    }
    /// Road heights under the axles (m), shape (q, N+1).
    #[getter]
    fn w<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.r.w).into_any()
    }
    /// State names (rows of `x`).
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.sys.states.iter().map(|s| s.name.clone()).collect()
    }
    /// Output names (rows of `y`).
    #[getter]
    fn output_names(&self) -> Vec<String> {
        self.sys.outputs.iter().map(|s| s.name.clone()).collect()
    }
    /// Input names (rows of `u`).
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.sys.inputs.iter().map(|s| s.name.clone()).collect()
    }
    /// Disturbance names (rows of `w`).
    #[getter]
    fn disturbance_names(&self) -> Vec<String> {
        self.sys.disturbances.iter().map(|s| s.name.clone()).collect()
    }
    /// The states, outputs, inputs and disturbances as `Signal`s.
    #[getter]
    fn signals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("states", signals(py, &self.sys.states)?)?;
        d.set_item("outputs", signals(py, &self.sys.outputs)?)?;
        d.set_item("inputs", signals(py, &self.sys.inputs)?)?;
        d.set_item("disturbances", signals(py, &self.sys.disturbances)?)?;
        Ok(d)
    }
    /// One state's trajectory by name, shape (N+1,).
    fn state<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let i = index_of(py, "state", &self.sys.states, name)?;
        Ok(row(py, &self.r.x, i))
    }
    /// One output by name (`"CPDP"`, `"pitch"`).
    fn output<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let i = index_of(py, "output", &self.sys.outputs, name)?;
        Ok(row(py, &self.r.y, i))
    }
    /// One input by name (`"F_f"`, `"F_r"`).
    fn input<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let i = index_of(py, "input", &self.sys.inputs, name)?;
        Ok(row(py, &self.r.u, i))
    }
    /// One road height by name (`"w_f"`, `"w_r"`).
    fn disturbance<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let i = index_of(py, "disturbance", &self.sys.disturbances, name)?;
        Ok(row(py, &self.r.w, i))
    }
    /// The initial-pitch metrics of this response (settling times, peaks, ISE) as a dict;
    /// `theta0` is the initial pitch the pitch band is relative to.
    #[pyo3(signature = (theta0 = 0.1))]
    fn metrics<'py>(&self, py: Python<'py>, theta0: f64) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &rideheight_study::scenario::Metrics::of(&self.r, theta0))
    }
    /// What the force and stroke limits did (non-linear simulation only; None otherwise).
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.limits.as_ref().map(|l| to_py(py, l)).transpose()
    }
    fn __repr__(&self) -> String {
        format!(
            "Response({:?}, {} samples, t = {}..{} s)",
            self.label,
            self.r.t.len(),
            self.r.t.first().copied().unwrap_or(0.0),
            self.r.t.last().copied().unwrap_or(0.0)
        )
    }
}

fn row<'py>(py: Python<'py>, m: &Mat, i: usize) -> Bound<'py, PyAny> {
    let v: Vec<f64> = m.row(i).iter().copied().collect();
    array1(py, &v).into_any()
}

fn vector(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let a = np
        .getattr("asarray")?
        .call1((obj, np.getattr("float64")?))
        .map_err(|e| input_error(py, format!("{name} cannot be read as numbers: {}", e.value(py))))?;
    let a = a.call_method0("ravel")?;
    let a = a
        .cast_into::<PyArray1<f64>>()
        .map_err(|_| input_error(py, format!("{name} must be a 1-D array of numbers")))?;
    Ok(a.readonly().as_array().to_vec())
}

/// Simulates a design's closed loop exactly (zero-order hold), at every step (the CLI's
/// `rideheight simulate`).
///
/// `scenario`: `"initial-pitch"` (`theta0` rad), `"road-sine"` (`amplitude` m, `frequency`
/// Hz), `"road-step"` (`amplitude`), `"road-bump"` (`amplitude`, `bump` s), `"white-noise"`
/// (the paper's random road of RMS `amplitude`, `seed`), `"random-profile"` (a seeded `road`
/// such as `"iso:C"` or `"paper"` at `road_rms`), or `"profile"` (`profile=(distance_m,
/// height_m)`); the rear axle follows the front's road wheelbase/speed later.
/// `nonlinear=True` clips the forces to the car's force limits and engages bump stops.
/// Limits as in the CLI: at most 10⁷ steps; a sine below the Nyquist frequency of `step`; a
/// bump of at least two steps; a profile covering the front axle's whole path.
#[pyfunction]
#[pyo3(signature = (design, scenario = "initial-pitch", *, theta0 = 0.1, amplitude = 0.0254, frequency = 5.0, bump = 0.05, seed = 1, road = "iso:C", road_rms = 0.01, profile = None, duration = 10.0, step = 1e-3, nonlinear = false))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    design: &Bound<'_, PyDesign>,
    scenario: &str,
    theta0: f64,
    amplitude: f64,
    frequency: f64,
    bump: f64,
    seed: u64,
    road: &str,
    road_rms: f64,
    profile: Option<(Bound<'_, PyAny>, Bound<'_, PyAny>)>,
    duration: f64,
    step: f64,
    nonlinear: bool,
) -> PyResult<PyResponse> {
    let d = design.get();
    let p = &d.car;
    let names = names_of(&d.sys, "care");
    let err = |e: rideheight_control::ControlError| crate::convert::control_error(py, e, &names);
    rideheight_study::scenario::check_samples(duration, step).map_err(err)?;
    let delay = p.wheelbase() / p.speed;
    let sc = match scenario {
        "initial-pitch" => Scenario::InitialPitch { theta0 },
        "road-sine" => {
            let nyquist = 0.5 / step;
            if !(frequency > 0.0 && frequency.is_finite()) {
                return Err(input_error(
                    py,
                    format!("frequency = {frequency} Hz must be greater than zero"),
                ));
            }
            if frequency >= nyquist {
                return Err(input_error(
                    py,
                    format!(
                        "frequency = {frequency} Hz is at or above the Nyquist frequency {nyquist} Hz of step = {step} s: the held road would alias; use a step shorter than {:.3e} s or a lower frequency",
                        0.5 / frequency
                    ),
                ));
            }
            Scenario::RoadSine {
                amplitude,
                frequency,
                delay,
            }
        }
        "road-step" => Scenario::RoadStep {
            height: amplitude,
            delay,
        },
        "road-bump" => {
            if !(bump >= 2.0 * step) {
                return Err(input_error(
                    py,
                    format!(
                        "bump = {bump} s is shorter than two steps of step = {step} s: the bump would not be resolved"
                    ),
                ));
            }
            Scenario::RoadBump {
                height: amplitude,
                duration: bump,
                delay,
            }
        }
        "white-noise" => Scenario::WhiteNoiseRoad {
            rms: amplitude.abs(),
            seed,
        },
        "random-profile" => {
            let rd =
                rideheight_vehicle::road::road_for_car(road, p, road_rms, None).map_err(|e| vehicle_error(py, e))?;
            let len = p.speed * duration + p.wheelbase() + 1.0;
            if len / 0.05 > 2e6 {
                return Err(input_error(
                    py,
                    format!(
                        "duration = {duration} s of random-profile at {:.1} m/s needs {:.0} km of road; at most 100 km",
                        p.speed,
                        len / 1e3
                    ),
                ));
            }
            Scenario::random_profile(&rd, p.speed, len, 0.05, delay, seed).map_err(err)?
        }
        "profile" => {
            let Some((dist, height)) = profile else {
                return Err(input_error(
                    py,
                    "scenario \"profile\" needs profile=(distance, height)".into(),
                ));
            };
            let (dv, hv) = (vector(&dist, "profile distance")?, vector(&height, "profile height")?);
            if dv.len() != hv.len() {
                return Err(input_error(
                    py,
                    format!("profile has {} distances but {} heights", dv.len(), hv.len()),
                ));
            }
            let mut text = String::new();
            for (a, b) in dv.iter().zip(&hv) {
                text.push_str(&format!("{a:e},{b:e}\n"));
            }
            let sc = Scenario::profile_from_csv("profile", &text, p.speed, delay)
                .map_err(|e| input_error(py, e.to_string()))?;
            let need = p.speed * duration;
            let (first, last) = (dv[0], dv[dv.len() - 1]);
            if first > 0.0 || last < need {
                return Err(input_error(
                    py,
                    format!(
                        "profile covers {first} m to {last} m, but duration = {duration} s at {:.2} m/s takes the front axle from 0 m to {need:.1} m; give a profile that covers it or a duration of at most {:.4} s (the road is never padded)",
                        p.speed,
                        (last / p.speed).max(0.0)
                    ),
                ));
            }
            sc
        }
        other => {
            return Err(input_error(
                py,
                format!(
                    "scenario = {other:?} is not allowed: initial-pitch, road-sine, road-step, road-bump, white-noise, random-profile or profile"
                ),
            ));
        }
    };
    let label = sc.label();
    let (resp, limits) = if nonlinear {
        let (r, l) = py
            .detach(|| rideheight_study::nonlinear::run_nonlinear(p, &d.sys, &d.a_d, &d.reg, &sc, duration, step))
            .map_err(|e| study_error(py, e, &names))?;
        (r, Some(l))
    } else {
        let r = py
            .detach(|| rideheight_study::scenario::run(&d.sys, &d.a_d, &d.reg, &sc, duration, step))
            .map_err(err)?;
        (r, None)
    };
    Ok(PyResponse {
        r: Arc::new(resp),
        sys: d.sys.clone(),
        label,
        limits,
    })
}

/// The stationary statistics of one design on a random road (the CLI's `rideheight
/// analyze`).
#[pyclass(frozen, module = "rideheight", name = "Analysis")]
pub struct PyAnalysis {
    a: rideheight_study::analysis::Analysis,
    mc: Option<Vec<(String, f64, f64)>>,
    f1: Mat,
    f2: Mat,
}

#[pymethods]
impl PyAnalysis {
    /// What was analysed (the design in words).
    #[getter]
    fn design(&self) -> &str {
        &self.a.design
    }
    /// The road in words.
    #[getter]
    fn road(&self) -> &str {
        &self.a.road
    }
    /// Road RMS height (m).
    #[getter]
    fn road_rms(&self) -> f64 {
        self.a.road_rms
    }
    /// Which wheel tracks the road has.
    #[getter]
    fn tracks(&self) -> &str {
        &self.a.tracks
    }
    /// Every quantity: `{name: {"unit", "value" (None if unbounded), "unbounded_because"}}`.
    #[getter]
    fn quantities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for q in &self.a.quantities {
            d.set_item(&q.name, to_py(py, q)?)?;
        }
        Ok(d)
    }
    /// Warnings about the design (e.g. forces negligible against the passive ones).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.a.warnings.clone()
    }
    /// The Monte Carlo cross-check `[(name, mean, standard error)]`, if one was asked for.
    #[getter]
    fn monte_carlo(&self) -> Option<Vec<(String, f64, f64)>> {
        self.mc.clone()
    }
    /// The feedback gain of the design analysed.
    #[getter(F1)]
    fn f1<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.f1).into_any()
    }
    /// The feedforward gain on the road model's states.
    #[getter(F2)]
    fn f2<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.f2).into_any()
    }
    /// A quantity's value by name (None where it is unbounded; `InputError` for an unknown
    /// name).
    fn value(&self, py: Python<'_>, name: &str) -> PyResult<Option<f64>> {
        match self.a.quantities.iter().find(|q| q.name == name) {
            Some(q) => Ok(q.value),
            None => Err(input_error(
                py,
                format!(
                    "no quantity is called {name:?}; the quantities are {}",
                    self.a
                        .quantities
                        .iter()
                        .map(|q| q.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
        }
    }
    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Option<f64>> {
        self.value(py, name)
    }
    /// Everything as a plain dict (the CLI's `analyze --json`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = to_py(py, &self.a)?;
        d.set_item("monte_carlo", self.mc.clone())?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!(
            "Analysis({:?} on {:?}, {} quantities)",
            self.a.design,
            self.a.road,
            self.a.quantities.len()
        )
    }
}

fn road_for(
    py: Python<'_>,
    p: &HalfCarParams,
    road: &str,
    road_rms: f64,
    contact_length: Option<f64>,
) -> PyResult<rideheight_vehicle::road::RoadModel> {
    if let Some(l) = contact_length
        && !(l >= 0.0 && l.is_finite())
    {
        return Err(input_error(py, format!("contact_length = {l} m must be zero or more")));
    }
    rideheight_vehicle::road::road_for_car(road, p, road_rms, contact_length).map_err(|e| vehicle_error(py, e))
}

/// Stationary RMS values of a design on a random road, exactly (one Lyapunov equation), with
/// an optional seeded Monte Carlo cross-check (the CLI's `rideheight analyze`).
///
/// The design is made for the road analysed (its own disturbance model in (28)); `passive`
/// analyses the car without actuator force. `road`: `"paper"` (at `road_rms` m) or
/// `"iso:A"`…`"iso:H"`, optionally `+independent` or `+delay[:N]`; `contact_length` (m)
/// band-limits the road (None: the car's `tyre_contact_length`). `monte_carlo` runs of
/// `mc_duration` s (after a 10 s burn-in each) at 1 ms, seeds `seed + k`.
#[pyfunction]
#[pyo3(signature = (car = None, *, road = "paper", road_rms = 0.01, contact_length = None, rho = None, q = None, r = None, bryson = None, passive = false, matrices = "derived", monte_carlo = 0, mc_duration = 60.0, seed = 1))]
#[allow(clippy::too_many_arguments)]
pub fn analyze(
    py: Python<'_>,
    car: Option<&Bound<'_, PyAny>>,
    road: &str,
    road_rms: f64,
    contact_length: Option<f64>,
    rho: Option<f64>,
    q: Option<Vec<f64>>,
    r: Option<Vec<f64>>,
    bryson: Option<Vec<f64>>,
    passive: bool,
    matrices: &str,
    monte_carlo: usize,
    mc_duration: f64,
    seed: u64,
) -> PyResult<PyAnalysis> {
    use rideheight_study::analysis::{analyze as run, design_for_road, monte_carlo_weighted, passive as passive_reg};
    let p = car_arg(py, car)?;
    let w = weights(py, rho, q, r, bryson)?;
    let sys = model_from(&p, matrix_source(py, matrices)?);
    let names = names_of(&sys, "care");
    let rd = road_for(py, &p, road, road_rms, contact_length)?;
    if monte_carlo > 10_000 {
        return Err(input_error(
            py,
            format!("monte_carlo = {monte_carlo} is too many; at most 10000 (a Monte Carlo check, not a batch job)"),
        ));
    }
    if monte_carlo > 0 {
        if !(mc_duration >= 1e-3 && mc_duration.is_finite()) {
            return Err(input_error(
                py,
                format!("mc_duration = {mc_duration} s is shorter than the 1 ms step"),
            ));
        }
        let steps = monte_carlo as f64 * ((mc_duration + 10.0) / 1e-3).round();
        if steps > 1e9 {
            return Err(input_error(
                py,
                format!(
                    "monte_carlo = {monte_carlo} with mc_duration = {mc_duration} s is {steps:.3e} steps of 1 ms (with the 10 s burn-in of each run); at most 1e9"
                ),
            ));
        }
    }
    let result = py.detach(|| -> Result<_, rideheight_study::StudyError> {
        let (reg, label) = if passive {
            (passive_reg(&sys), "passive car".to_string())
        } else {
            (
                design_for_road(&sys, &rd, &w)?,
                format!("LQR, Q = diag({:?}), R = diag({:?})", w.q, w.r),
            )
        };
        let an = run(&p, &sys, &reg, &label, (!passive).then_some(&w), &rd)?;
        let mc = if monte_carlo > 0 {
            Some(monte_carlo_weighted(
                &p,
                &sys,
                &reg,
                &rd,
                (!passive).then_some(&w),
                monte_carlo,
                mc_duration,
                1e-3,
                seed,
            )?)
        } else {
            None
        };
        Ok((an, mc, reg.f1, reg.f2))
    });
    let (a, mc, f1, f2) = result.map_err(|e| study_error(py, e, &names))?;
    Ok(PyAnalysis { a, mc, f1, f2 })
}

/// The delay-aware digital design at one sample period and delay, against the naive one
/// (the CLI's `rideheight digital`, one point).
#[pyclass(frozen, module = "rideheight", name = "DigitalDesign")]
pub struct PyDigitalDesign {
    k: Mat,
    x: Mat,
    states: Vec<Signal>,
    report: rideheight_equations::RiccatiReport,
    h: f64,
    tau: f64,
    point: rideheight_study::digital::DelayPoint,
}

#[pymethods]
impl PyDigitalDesign {
    /// Sample period h (s).
    #[getter]
    fn h(&self) -> f64 {
        self.h
    }
    /// Computation delay τ (s).
    #[getter]
    fn tau(&self) -> f64 {
        self.tau
    }
    /// The gain on z = [x; u_{k−1}]: u_k = −K·z_k.
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.k).into_any()
    }
    /// The DARE solution.
    #[getter(X)]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.x).into_any()
    }
    /// The states of z, in order (the design model's and the two held forces).
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        signals(py, &self.states)
    }
    /// The DARE's report.
    #[getter]
    fn report(&self) -> PyRiccatiReport {
        PyRiccatiReport::new(
            self.report.clone(),
            Names {
                equation: "dare",
                states: Some(Arc::new(self.states.iter().map(|s| s.name.clone()).collect())),
            },
        )
    }
    /// Spectral radius of the delay-aware closed loop.
    #[getter]
    fn aware_radius(&self) -> f64 {
        self.point.aware_radius
    }
    /// Its cost over the continuous optimum (None where unstable).
    #[getter]
    fn aware_cost_ratio(&self) -> Option<f64> {
        self.point.aware_cost_ratio
    }
    /// Spectral radius with the continuous gains applied at the samples (naive).
    #[getter]
    fn naive_radius(&self) -> f64 {
        self.point.naive_radius
    }
    /// The naive design's cost ratio (None where unstable).
    #[getter]
    fn naive_cost_ratio(&self) -> Option<f64> {
        self.point.naive_cost_ratio
    }
    fn __repr__(&self) -> String {
        format!(
            "DigitalDesign(h={} s, tau={} s, aware radius {:.6}, naive radius {:.6})",
            self.h, self.tau, self.point.aware_radius, self.point.naive_radius
        )
    }
}

fn check_timing(py: Python<'_>, h: f64, tau: f64) -> PyResult<()> {
    if !(h > 0.0 && h.is_finite()) {
        return Err(input_error(
            py,
            format!("sample_period = {h} s must be a time greater than zero"),
        ));
    }
    if !(tau >= 0.0 && tau <= h) {
        return Err(input_error(
            py,
            format!(
                "delay = {tau} s is not within [0, sample_period = {h} s]: the computation must finish within one period (0 ≤ τ ≤ h)"
            ),
        ));
    }
    Ok(())
}

/// The delay-aware digital design (plant sampled with the held force as a state, cost by
/// Van Loan, gain from the DARE) at `sample_period` h and `delay` τ, with the naive design's
/// stability and cost for comparison (the CLI's `rideheight digital`, one point).
#[pyfunction]
#[pyo3(signature = (car = None, *, sample_period = 2e-3, delay = 1e-3, rho = None, q = None, r = None, bryson = None, theta0 = 0.1))]
#[allow(clippy::too_many_arguments)]
pub fn digital(
    py: Python<'_>,
    car: Option<&Bound<'_, PyAny>>,
    sample_period: f64,
    delay: f64,
    rho: Option<f64>,
    q: Option<Vec<f64>>,
    r: Option<Vec<f64>>,
    bryson: Option<Vec<f64>>,
    theta0: f64,
) -> PyResult<PyDigitalDesign> {
    let p = car_arg(py, car)?;
    let w = weights(py, rho, q, r, bryson)?;
    check_timing(py, sample_period, delay)?;
    let (h, tau) = (sample_period, delay);
    let res = py.detach(|| -> Result<_, rideheight_study::StudyError> {
        let st = rideheight_study::digital::delay_study(&p, &w, &[h], &[tau / h], theta0)?;
        let (reg, states) = rideheight_study::digital::delay_design(&p, &w, h, tau)?;
        Ok((st, reg, states))
    });
    let (st, reg, states) = res.map_err(|e| study_error(py, e, &Names::plain("dare")))?;
    Ok(PyDigitalDesign {
        k: reg.riccati.k.clone(),
        x: reg.riccati.x.clone(),
        report: reg.riccati.report.clone(),
        states,
        h,
        tau,
        point: st.points[0].clone(),
    })
}

/// The digital-control study over sample periods and delay fractions (the CLI's
/// `rideheight digital` grid): returns a dict of numpy arrays `h`, `tau_fraction`,
/// `naive_radius`, `naive_cost_ratio`, `aware_radius`, `aware_cost_ratio` (NaN where
/// unstable), one entry per grid point, plus `naive_limits` ({fraction: largest stable h or
/// None}) and `continuous_cost`.
#[pyfunction]
#[pyo3(signature = (car = None, *, h_min = 0.5e-3, h_max = 0.1, points = 25, fractions = vec![0.0, 0.25, 0.5, 0.75, 1.0], rho = None, q = None, r = None, bryson = None, theta0 = 0.1))]
#[allow(clippy::too_many_arguments)]
pub fn delay_study<'py>(
    py: Python<'py>,
    car: Option<&Bound<'py, PyAny>>,
    h_min: f64,
    h_max: f64,
    points: usize,
    fractions: Vec<f64>,
    rho: Option<f64>,
    q: Option<Vec<f64>>,
    r: Option<Vec<f64>>,
    bryson: Option<Vec<f64>>,
    theta0: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let p = car_arg(py, car)?;
    let w = weights(py, rho, q, r, bryson)?;
    if !(2..=1000).contains(&points) {
        return Err(input_error(py, format!("points = {points}: give 2 to 1000")));
    }
    if !(h_min > 0.0 && h_max > h_min && h_max <= 1.0) {
        return Err(input_error(
            py,
            format!("h_min = {h_min} s and h_max = {h_max} s: need 0 < h_min < h_max ≤ 1 s"),
        ));
    }
    if fractions.is_empty() || fractions.len() > 21 || fractions.iter().any(|f| !(*f >= 0.0 && *f <= 1.0)) {
        return Err(input_error(
            py,
            format!("fractions = {fractions:?}: give 1 to 21 values, each τ/h in [0, 1]"),
        ));
    }
    let hs: Vec<f64> = (0..points)
        .map(|i| h_min * (h_max / h_min).powf(i as f64 / (points - 1) as f64))
        .collect();
    let st = py
        .detach(|| rideheight_study::digital::delay_study(&p, &w, &hs, &fractions, theta0))
        .map_err(|e| study_error(py, e, &Names::plain("dare")))?;
    let d = PyDict::new(py);
    let col =
        |f: &dyn Fn(&rideheight_study::digital::DelayPoint) -> f64| -> Vec<f64> { st.points.iter().map(f).collect() };
    d.set_item("h", array1(py, &col(&|p| p.h)))?;
    d.set_item("tau_fraction", array1(py, &col(&|p| p.tau_fraction)))?;
    d.set_item("naive_radius", array1(py, &col(&|p| p.naive_radius)))?;
    d.set_item(
        "naive_cost_ratio",
        array1(py, &col(&|p| p.naive_cost_ratio.unwrap_or(f64::NAN))),
    )?;
    d.set_item("aware_radius", array1(py, &col(&|p| p.aware_radius)))?;
    d.set_item(
        "aware_cost_ratio",
        array1(py, &col(&|p| p.aware_cost_ratio.unwrap_or(f64::NAN))),
    )?;
    let lim = PyDict::new(py);
    for l in &st.naive_limits {
        lim.set_item(l.tau_fraction, l.h_max)?;
    }
    d.set_item("naive_limits", lim)?;
    d.set_item("continuous_cost", st.continuous_cost)?;
    Ok(d)
}

/// A sampled LQG design with a sensor set (the CLI's `rideheight lqg`/`export`): the
/// controller runs `e = y − C·x̂`, `x̂ ← x̂ + L·e`, `u = clamp(−K·x̂)`, `x̂ ← Φ·x̂ + Γ·u`.
#[pyclass(frozen, module = "rideheight", name = "LqgDesign")]
pub struct PyLqgDesign {
    p: HalfCarParams,
    o: rideheight_study::digital::LqgOptions,
    d: rideheight_study::digital::LqgDesign,
}

#[pymethods]
impl PyLqgDesign {
    /// Sample period (s).
    #[getter]
    fn h(&self) -> f64 {
        self.d.h
    }
    /// Computation delay (s).
    #[getter]
    fn tau(&self) -> f64 {
        self.d.tau
    }
    /// Φ (estimator states × estimator states).
    #[getter(Phi)]
    fn phi<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.d.design.phi).into_any()
    }
    /// Γ (estimator states × actuators).
    #[getter(Gamma)]
    fn gamma<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.d.design.gamma).into_any()
    }
    /// C (sensors × estimator states).
    #[getter(C)]
    fn c<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.d.design.c).into_any()
    }
    /// The regulator gain K (actuators × estimator states).
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.d.design.k).into_any()
    }
    /// The measurement-update gain L (estimator states × sensors).
    #[getter(L)]
    fn l<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.d.design.l).into_any()
    }
    /// The estimator's states, in order.
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        signals(py, &rideheight_study::digital::z_states(&self.d.plant))
    }
    /// The sensors, in order (the rows of C).
    #[getter]
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let s: Vec<Signal> = self
            .d
            .sensors
            .sensors
            .iter()
            .map(|s| Signal::new(s.name(), s.unit(), s.description()))
            .collect();
        signals(py, &s)
    }
    /// The regulator's DARE report.
    #[getter]
    fn report(&self) -> PyRiccatiReport {
        let states = rideheight_study::digital::z_states(&self.d.plant);
        PyRiccatiReport::new(
            self.d.regulator.riccati.report.clone(),
            Names {
                equation: "dare",
                states: Some(Arc::new(states.iter().map(|s| s.name.clone()).collect())),
            },
        )
    }
    /// Margins, aero-stiffness robustness over ±`ka_percent` %, the RMS loss against
    /// full-state feedback, and a seeded simulation of `duration` s against the full plant
    /// with sensor noise, delay and force limits (the CLI's `rideheight lqg`). Returns a dict
    /// (`closed_loop_radius`, `acting_radius`, `unmoved`, `margins`, `ka`, `loss`,
    /// `loss_note`, `warnings`, `saturated_fraction`) and the simulation as arrays
    /// (`simulation`: `x`, `u`, `y`, `innovations`).
    #[pyo3(signature = (ka_percent = 30.0, duration = 30.0, theta0 = 0.1, seed = 1))]
    fn analyze<'py>(
        &self,
        py: Python<'py>,
        ka_percent: f64,
        duration: f64,
        theta0: f64,
        seed: u64,
    ) -> PyResult<Bound<'py, PyAny>> {
        if !(ka_percent > 0.0 && ka_percent < 100.0) {
            return Err(input_error(
                py,
                format!("ka_percent = {ka_percent} must be in (0, 100)"),
            ));
        }
        if !(duration >= self.d.h && duration / self.d.h <= 5e6) {
            return Err(input_error(
                py,
                format!(
                    "duration = {duration} s must be at least one sample period and at most 5000000 samples of {} s",
                    self.d.h
                ),
            ));
        }
        let (an, run) = py
            .detach(|| {
                rideheight_study::digital::lqg_analysis(&self.p, &self.d, &self.o, ka_percent, duration, theta0, seed)
            })
            .map_err(|e| study_error(py, e, &Names::plain("dare")))?;
        let d = to_py(py, &an)?;
        let sim = PyDict::new(py);
        sim.set_item("x", array2(py, &run.x))?;
        sim.set_item("u", array2(py, &run.u))?;
        sim.set_item("y", array2(py, &run.y))?;
        sim.set_item("innovations", array2(py, &run.innovations))?;
        sim.set_item("saturated_fraction", run.saturated_fraction)?;
        d.set_item("simulation", sim)?;
        Ok(d)
    }
    /// The design for the embedded controller (the CLI's `rideheight export`): a dict of file
    /// name → text (`gains.rs`, `gains.json`, `gains.h`, `rideheight_controller.c`,
    /// `rideheight_controller.h`). `force_limit` (N) per actuator, default the car's limits,
    /// else 10 kN.
    #[pyo3(signature = (force_limit = None))]
    fn export<'py>(&self, py: Python<'py>, force_limit: Option<f64>) -> PyResult<Bound<'py, PyDict>> {
        let lim = match force_limit {
            Some(v) if v > 0.0 && v.is_finite() => [v, v],
            Some(v) => {
                return Err(input_error(
                    py,
                    format!("force_limit = {v} N must be greater than zero"),
                ));
            }
            None => [
                self.p.force_limit[0].unwrap_or(1e4),
                self.p.force_limit[1].unwrap_or(1e4),
            ],
        };
        let inputs = rideheight_vehicle::model(&self.p).inputs;
        let sensors = self.o.sensors.iter().map(|s| s.name()).collect::<Vec<_>>().join(", ");
        let e = rideheight_study::export::Export::from_lqg(
            &self.d,
            &inputs,
            vec![-lim[0], -lim[1]],
            vec![lim[0], lim[1]],
            format!(
                "{}; sampled LQG, Q = diag({:?}), R = diag({:?}), h = {} s, delay {} s, sensors {sensors}",
                self.p.name, self.o.weights.q, self.o.weights.r, self.o.h, self.o.tau
            ),
        );
        let d = PyDict::new(py);
        for (name, text) in e.files() {
            d.set_item(name, text)?;
        }
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!(
            "LqgDesign(h={} s, tau={} s, sensors=[{}], {} estimator states)",
            self.d.h,
            self.d.tau,
            self.o.sensors.iter().map(|s| s.name()).collect::<Vec<_>>().join(", "),
            self.d.design.phi.nrows()
        )
    }
}

/// The sampled LQG with a sensor set (the CLI's `rideheight lqg`): `sensors` by name
/// (`laser_front`, `laser_rear`, `gyro`, `accel_front`, `accel_rear`, `stroke_front`,
/// `stroke_rear`, `force_front`, `force_rear`) or groups (`lasers`, `accels`, `strokes`,
/// `forces`, `all`), comma-separated. A set that cannot see an unstable mode is refused
/// (`InputError` naming the mode and its states).
#[pyfunction]
#[pyo3(signature = (car = None, *, sensors = "lasers,gyro", sample_period = 1e-3, delay = 0.5e-3, force_disturbance = 100.0, road = "paper", road_rms = 0.01, contact_length = None, rho = None, q = None, r = None, bryson = None))]
#[allow(clippy::too_many_arguments)]
pub fn lqg(
    py: Python<'_>,
    car: Option<&Bound<'_, PyAny>>,
    sensors: &str,
    sample_period: f64,
    delay: f64,
    force_disturbance: f64,
    road: &str,
    road_rms: f64,
    contact_length: Option<f64>,
    rho: Option<f64>,
    q: Option<Vec<f64>>,
    r: Option<Vec<f64>>,
    bryson: Option<Vec<f64>>,
) -> PyResult<PyLqgDesign> {
    let p = car_arg(py, car)?;
    let w = weights(py, rho, q, r, bryson)?;
    check_timing(py, sample_period, delay)?;
    if !(force_disturbance >= 0.0 && force_disturbance.is_finite()) {
        return Err(input_error(
            py,
            format!("force_disturbance = {force_disturbance} N²·s must be zero or more"),
        ));
    }
    let set = rideheight_vehicle::sensors::parse_set(sensors).map_err(|e| input_error(py, format!("sensors: {e}")))?;
    let rd = road_for(py, &p, road, road_rms, contact_length)?;
    let o = rideheight_study::digital::LqgOptions {
        weights: w,
        h: sample_period,
        tau: delay,
        sensors: set,
        dist: rideheight_study::digital::Disturbances {
            force_intensity: force_disturbance,
            road: rd,
        },
    };
    let d = py
        .detach(|| rideheight_study::digital::lqg_design(&p, &o))
        .map_err(|e| match e {
            rideheight_study::StudyError::Sensors { .. } => input_error(py, format!("sensors {sensors}: {e}")),
            other => study_error(py, other, &Names::plain("dare")),
        })?;
    Ok(PyLqgDesign { p, o, d })
}

/// The paper study (the CLI's `rideheight paper`): the four designs at ρ = 1, 1e3, 1e6, 1e9
/// with their responses, the dense sweep and the claims checked.
#[pyclass(frozen, module = "rideheight", name = "PaperStudy")]
pub struct PyPaperStudy {
    s: rideheight_study::paper::PaperStudy,
    sys: Arc<StateSpace>,
    elapsed: f64,
}

#[pymethods]
impl PyPaperStudy {
    /// The car.
    #[getter]
    fn car(&self) -> PyCar {
        PyCar { p: self.s.car.clone() }
    }
    /// The claims: a list of dicts `id`, `statement`, `evidence`, `passed`.
    #[getter]
    fn claims<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.s.claims)
    }
    /// The four designs: a list of dicts with `rho`, `F1`, `F2`, `closed_loop_poles`,
    /// `metrics` (of the initial-pitch response), `road` (road-response summaries) and
    /// `initial` (the initial-pitch `Response`).
    #[getter]
    fn designs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let l = PyList::empty(py);
        for d in &self.s.designs {
            let e = PyDict::new(py);
            e.set_item("rho", d.rho)?;
            e.set_item("F1", array2(py, &d.reg.f1))?;
            e.set_item("F2", array2(py, &d.reg.f2))?;
            e.set_item("closed_loop_poles", eig_array(py, &d.reg.closed_loop_poles))?;
            e.set_item("metrics", to_py(py, &d.metrics)?)?;
            e.set_item("road", to_py(py, &d.road)?)?;
            e.set_item(
                "initial",
                PyResponse {
                    r: Arc::new(d.initial.clone()),
                    sys: self.sys.clone(),
                    label: "initial-pitch-0.1rad".into(),
                    limits: None,
                },
            )?;
            l.append(e)?;
        }
        Ok(l)
    }
    /// The dense sweep as arrays: `rho` (N,), `F1` (N, m, n), `F2` (N, m, q), `poles` (N, n)
    /// complex.
    #[getter]
    fn sweep<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let np = py.import("numpy")?;
        let d = PyDict::new(py);
        let rho: Vec<f64> = self.s.sweep.iter().map(|p| p.rho).collect();
        d.set_item("rho", array1(py, &rho))?;
        let f1: Vec<Vec<Vec<f64>>> = self.s.sweep.iter().map(|p| p.f1.clone()).collect();
        let f2: Vec<Vec<Vec<f64>>> = self.s.sweep.iter().map(|p| p.f2.clone()).collect();
        let poles: Vec<Vec<num_complex::Complex64>> = self
            .s
            .sweep
            .iter()
            .map(|p| {
                p.poles
                    .iter()
                    .map(|e| num_complex::Complex64::new(e[0], e[1]))
                    .collect()
            })
            .collect();
        d.set_item("F1", np.getattr("asarray")?.call1((f1,))?)?;
        d.set_item("F2", np.getattr("asarray")?.call1((f2,))?)?;
        d.set_item("poles", np.getattr("asarray")?.call1((poles,))?)?;
        Ok(d)
    }
    /// Writes the report (report.html, the figures, CSV/JSON) into the directory `out` (it
    /// must not exist yet, or hold only rideheight's own files) and returns its path.
    fn write_report(&self, py: Python<'_>, out: std::path::PathBuf) -> PyResult<std::path::PathBuf> {
        py.detach(|| rideheight_study::report::write_study(&self.s, &out, self.elapsed))
            .map_err(|e| study_error(py, e, &Names::plain("care")))
    }
    fn __repr__(&self) -> String {
        let passed = self.s.claims.iter().filter(|c| c.passed).count();
        format!(
            "PaperStudy({:?}, {} of {} claims supported, {} sweep points)",
            self.s.car.name,
            passed,
            self.s.claims.len(),
            self.s.sweep.len()
        )
    }
}

/// Runs the paper study (the CLI's `rideheight paper`, without writing files: call
/// `write_report(out)` for them). `step` from 0.1 ms to 5 ms, `sweep_points` 2 to 100000.
#[pyfunction]
#[pyo3(signature = (car = None, *, matrices = "derived", step = 1e-3, duration = 10.0, sweep_points = 200))]
pub fn paper_study(
    py: Python<'_>,
    car: Option<&Bound<'_, PyAny>>,
    matrices: &str,
    step: f64,
    duration: f64,
    sweep_points: usize,
) -> PyResult<PyPaperStudy> {
    let p = car_arg(py, car)?;
    if !(1e-4..=5e-3).contains(&step) {
        return Err(input_error(
            py,
            format!(
                "step = {step} s; the paper study needs a step from 0.1 ms to 5 ms (its claims compare settling times printed to 0.01 s, the first force extremum within 0.2 s and road sines up to 20 Hz)"
            ),
        ));
    }
    if !(2..=100_000).contains(&sweep_points) {
        return Err(input_error(
            py,
            format!("sweep_points = {sweep_points}: give 2 to 100000"),
        ));
    }
    if !(duration > 0.0 && duration.is_finite() && duration / step <= 1e7) {
        return Err(input_error(
            py,
            format!("duration = {duration} s must be positive and at most 10^7 steps"),
        ));
    }
    let opts = rideheight_study::paper::StudyOptions {
        source: matrix_source(py, matrices)?,
        step,
        duration,
        sweep_points,
    };
    let t0 = std::time::Instant::now();
    let s = py
        .detach(|| rideheight_study::paper::run_study(&p, &opts, &|_, _| {}))
        .map_err(|e| study_error(py, e, &Names::plain("care")))?;
    let sys = Arc::new(s.sys.clone());
    Ok(PyPaperStudy {
        s,
        sys,
        elapsed: t0.elapsed().as_secs_f64(),
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDesign>()?;
    m.add_class::<PyResponse>()?;
    m.add_class::<PyAnalysis>()?;
    m.add_class::<PyDigitalDesign>()?;
    m.add_class::<PyLqgDesign>()?;
    m.add_class::<PyPaperStudy>()?;
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(digital, m)?)?;
    m.add_function(wrap_pyfunction!(delay_study, m)?)?;
    m.add_function(wrap_pyfunction!(lqg, m)?)?;
    m.add_function(wrap_pyfunction!(paper_study, m)?)?;
    Ok(())
}
