//! Cars and their state-space models with named signals.

use crate::convert::{array2, input_error, raise, vehicle_error};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rideheight_control::{Signal, StateSpace};
use rideheight_vehicle::{HalfCarParams, MatrixSource, model_from};
use std::sync::Arc;

/// A named signal of a model: a state, input, disturbance or output.
#[pyclass(frozen, eq, module = "rideheight", name = "Signal")]
#[derive(Clone, PartialEq)]
pub struct PySignal {
    /// Short name, e.g. `"x7"`, `"F_f"`, `"pitch"`.
    #[pyo3(get)]
    name: String,
    /// SI unit, e.g. `"rad"`.
    #[pyo3(get)]
    unit: String,
    /// What it is, e.g. `"chassis pitch angle (nose up positive)"`.
    #[pyo3(get)]
    description: String,
}

impl PySignal {
    /// From the Rust layer's signal.
    pub fn of(s: &Signal) -> Self {
        Self {
            name: s.name.clone(),
            unit: s.unit.clone(),
            description: s.description.clone(),
        }
    }
}

#[pymethods]
impl PySignal {
    #[new]
    fn new(name: String, unit: String, description: String) -> Self {
        Self {
            name,
            unit,
            description,
        }
    }
    fn __repr__(&self) -> String {
        format!("Signal({:?}, {:?}, {:?})", self.name, self.unit, self.description)
    }
    fn __str__(&self) -> String {
        format!("{} [{}]: {}", self.name, self.unit, self.description)
    }
}

/// Signals as a tuple of `Signal`.
pub fn signals<'py>(py: Python<'py>, s: &[Signal]) -> PyResult<Bound<'py, PyTuple>> {
    PyTuple::new(py, s.iter().map(PySignal::of))
}

/// The index of the signal called `name`, or an `InputError` listing the names.
pub fn index_of(py: Python<'_>, what: &str, list: &[Signal], name: &str) -> PyResult<usize> {
    list.iter().position(|s| s.name == name).ok_or_else(|| {
        input_error(
            py,
            format!(
                "no {what} is called {name:?}; the {what}s are {}",
                list.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ")
            ),
        )
    })
}

/// Reads `"derived"` or `"printed"`.
pub fn matrix_source(py: Python<'_>, s: &str) -> PyResult<MatrixSource> {
    match s {
        "derived" => Ok(MatrixSource::Derived),
        "printed" => Ok(MatrixSource::Printed),
        other => Err(input_error(
            py,
            format!(
                "matrices = {other:?} is not allowed: \"derived\" (from the parameters, eqs. (9)–(16)) or \"printed\" (the paper's rounded matrices)"
            ),
        )),
    }
}

/// A car: the half-car's parameters in SI units, from a built-in car or a car file (the
/// CLI's `--car builtin:NAME` or `--car FILE`).
#[pyclass(frozen, module = "rideheight", name = "Car")]
#[derive(Clone)]
pub struct PyCar {
    pub p: HalfCarParams,
}

#[pymethods]
impl PyCar {
    /// Speed (m/s).
    #[getter]
    fn speed(&self) -> f64 {
        self.p.speed
    }
    /// Front tyre stiffness k_f (N/m).
    #[getter]
    fn k_f(&self) -> f64 {
        self.p.k_f
    }
    /// Rear tyre stiffness k_r (N/m).
    #[getter]
    fn k_r(&self) -> f64 {
        self.p.k_r
    }
    /// Aerodynamic stiffness k_a (N/m; the downforce acts as a negative spring).
    #[getter]
    fn k_a(&self) -> f64 {
        self.p.k_a
    }
    /// Front unsprung mass m_f (kg).
    #[getter]
    fn m_f(&self) -> f64 {
        self.p.m_f
    }
    /// Rear unsprung mass m_r (kg).
    #[getter]
    fn m_r(&self) -> f64 {
        self.p.m_r
    }
    /// Sprung mass m_2 (kg).
    #[getter]
    fn m_2(&self) -> f64 {
        self.p.m_2
    }
    /// Pitch inertia I (kg·m²).
    #[getter]
    fn inertia(&self) -> f64 {
        self.p.inertia
    }
    /// Distance from the front axle to the centre of pressure p_f (m).
    #[getter]
    fn p_f(&self) -> f64 {
        self.p.p_f
    }
    /// Distance from the centre of pressure to the rear axle p_r (m).
    #[getter]
    fn p_r(&self) -> f64 {
        self.p.p_r
    }
    /// Distance from the c.g. to the front axle l_f (m).
    #[getter]
    fn l_f(&self) -> f64 {
        self.p.l_f
    }
    /// Distance from the c.g. to the rear axle l_r (m).
    #[getter]
    fn l_r(&self) -> f64 {
        self.p.l_r
    }
    /// Pole of the paper's road filter (rad/s).
    #[getter]
    fn road_pole(&self) -> f64 {
        self.p.road_pole
    }
    /// d = p_f − l_f: how far the centre of pressure lies behind the c.g. (m).
    #[getter]
    fn d(&self) -> f64 {
        self.p.d()
    }
    /// Wheelbase l_f + l_r (m).
    #[getter]
    fn wheelbase(&self) -> f64 {
        self.p.wheelbase()
    }
    /// Front passive spring in parallel with the actuator (N/m; 0: none).
    #[getter]
    fn k_sf(&self) -> f64 {
        self.p.k_sf
    }
    /// Rear passive spring (N/m).
    #[getter]
    fn k_sr(&self) -> f64 {
        self.p.k_sr
    }
    /// Front passive damper (N·s/m).
    #[getter]
    fn c_sf(&self) -> f64 {
        self.p.c_sf
    }
    /// Rear passive damper (N·s/m).
    #[getter]
    fn c_sr(&self) -> f64 {
        self.p.c_sr
    }
    /// Front tyre damping (N·s/m).
    #[getter]
    fn c_tf(&self) -> f64 {
        self.p.c_tf
    }
    /// Rear tyre damping (N·s/m).
    #[getter]
    fn c_tr(&self) -> f64 {
        self.p.c_tr
    }
    /// A built-in car: `"march-83c"` (the paper's 1983 March 83C at 200 mph) or
    /// `"march-83c-active"` (the same car with springs, dampers, tyre damping and 15 Hz
    /// actuators).
    #[staticmethod]
    #[pyo3(signature = (name = "march-83c"))]
    fn builtin(py: Python<'_>, name: &str) -> PyResult<Self> {
        HalfCarParams::builtin(name)
            .map(|p| Self { p })
            .map_err(|e| vehicle_error(py, e))
    }
    /// The paper's car, the 1983 March 83C at 200 mph.
    #[staticmethod]
    fn march_83c() -> Self {
        Self {
            p: HalfCarParams::march_83c(),
        }
    }
    /// The names of the built-in cars.
    #[staticmethod]
    fn builtin_names(py: Python<'_>) -> PyResult<Bound<'_, PyTuple>> {
        PyTuple::new(py, HalfCarParams::BUILTIN)
    }
    /// A car from the text of a car file (TOML; values in SI or as strings with units, e.g.
    /// `k_f = "3500 lbf/in"`). Raises `InputError` naming the key, the value and what is
    /// allowed.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        HalfCarParams::from_toml(text)
            .map(|p| Self { p })
            .map_err(|e| vehicle_error(py, e))
    }
    /// A car from a car file, or `"builtin:NAME"` for a built-in car (the CLI's `--car`).
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let s = path.to_string_lossy();
        if let Some(name) = s.strip_prefix("builtin:") {
            return Self::builtin(py, name);
        }
        let text = std::fs::read_to_string(&path)
            .map_err(|e| input_error(py, format!("--car {}: cannot read it: {e}", path.display())))?;
        HalfCarParams::from_toml(&text)
            .map(|p| Self { p })
            .map_err(|e| input_error(py, format!("--car {}: {e}", path.display())))
    }
    /// The car's name.
    #[getter]
    fn name(&self) -> &str {
        &self.p.name
    }
    /// Static floor height at the centre of pressure (m), if given.
    #[getter]
    fn ride_height(&self) -> Option<f64> {
        self.p.ride_height
    }
    /// Actuator bandwidth (rad/s) of a first-order actuator lag, if any.
    #[getter]
    fn actuator_bandwidth(&self) -> Option<f64> {
        self.p.actuator_bandwidth
    }
    /// Force limits (N), front and rear, for the non-linear simulation.
    #[getter]
    fn force_limit(&self) -> (Option<f64>, Option<f64>) {
        (self.p.force_limit[0], self.p.force_limit[1])
    }
    /// Stroke limits (m), front and rear.
    #[getter]
    fn stroke_limit(&self) -> (Option<f64>, Option<f64>) {
        (self.p.stroke_limit[0], self.p.stroke_limit[1])
    }
    /// Tyre contact-patch length (m) for a band-limited road, if given.
    #[getter]
    fn tyre_contact_length(&self) -> Option<f64> {
        self.p.tyre_contact_length
    }
    /// The same car at another speed (m/s): k_a scales with (V/V_ref)².
    fn at_speed(&self, py: Python<'_>, speed: f64) -> PyResult<Self> {
        self.p
            .at_speed(speed)
            .map(|p| Self { p })
            .map_err(|e| vehicle_error(py, e))
    }
    /// The car as an editable, commented car file (what `rideheight car init` writes).
    fn to_toml(&self) -> String {
        self.p.to_toml_commented()
    }
    /// A table of the parameters with units (what `rideheight car show` prints).
    fn show(&self) -> String {
        self.p.show()
    }
    /// The parameters as a dict (SI units), as serialized by the Rust layer.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = PyDict::new(py);
        for (k, v) in [
            ("speed", self.p.speed),
            ("k_f", self.p.k_f),
            ("k_r", self.p.k_r),
            ("k_a", self.p.k_a),
            ("m_f", self.p.m_f),
            ("m_r", self.p.m_r),
            ("m_2", self.p.m_2),
            ("inertia", self.p.inertia),
            ("p_f", self.p.p_f),
            ("p_r", self.p.p_r),
            ("l_f", self.p.l_f),
            ("l_r", self.p.l_r),
            ("road_pole", self.p.road_pole),
            ("k_sf", self.p.k_sf),
            ("k_sr", self.p.k_sr),
            ("c_sf", self.p.c_sf),
            ("c_sr", self.p.c_sr),
            ("c_tf", self.p.c_tf),
            ("c_tr", self.p.c_tr),
        ] {
            d.set_item(k, v)?;
        }
        d.set_item("name", &self.p.name)?;
        d.set_item("ride_height", self.p.ride_height)?;
        d.set_item("actuator_bandwidth", self.p.actuator_bandwidth)?;
        d.set_item("force_limit", self.force_limit())?;
        d.set_item("stroke_limit", self.stroke_limit())?;
        d.set_item("bump_stop_stiffness", self.p.bump_stop_stiffness)?;
        d.set_item("tyre_contact_length", self.p.tyre_contact_length)?;
        Ok(d.into_any())
    }
    /// The car's state-space model with named states, inputs, disturbances and outputs:
    /// `matrices="derived"` (eqs. (9)–(17) from the parameters, with the car's optional
    /// springs, dampers and actuator lag) or `"printed"` (the paper's rounded matrices).
    #[pyo3(signature = (matrices = "derived"))]
    fn model(&self, py: Python<'_>, matrices: &str) -> PyResult<PyModel> {
        let src = matrix_source(py, matrices)?;
        Ok(PyModel::new(
            model_from(&self.p, src),
            format!("{} ({matrices})", self.p.name),
        ))
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyCar>().is_ok_and(|o| o.get().p == self.p)
    }
    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.p.to_toml_commented().hash(&mut h);
        h.finish()
    }
    fn __repr__(&self) -> String {
        let builtin = HalfCarParams::BUILTIN
            .iter()
            .find(|n| HalfCarParams::builtin(n).is_ok_and(|b| b == self.p));
        match builtin {
            Some(n) => format!("Car.builtin({n:?})"),
            None => format!("Car({:?})", self.p.name),
        }
    }
}

/// A continuous-time state-space model with named signals:
/// `x' = A·x + B·u + E·w + E_rate·ẇ`, `y = C·x` (`u` the inputs, `w` the disturbances).
///
/// Convert it with `to_control()` to a `control.StateSpace` (python-control, if installed)
/// with the same signal names. Signals are addressed by name (`state_index("x7")`), never
/// by position alone: the four-corner car will have other states.
#[pyclass(frozen, module = "rideheight", name = "Model")]
pub struct PyModel {
    pub s: Arc<StateSpace>,
    name: String,
}

impl PyModel {
    /// A model with a name.
    pub fn new(s: StateSpace, name: String) -> Self {
        Self { s: Arc::new(s), name }
    }
}

#[pymethods]
impl PyModel {
    /// What the model is.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    /// State matrix A (n×n).
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.s.a).into_any()
    }
    /// Input matrix B (n×m).
    #[getter(B)]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.s.b).into_any()
    }
    /// Disturbance matrix E (n×q).
    #[getter(E)]
    fn e<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.s.e).into_any()
    }
    /// Disturbance-rate matrix E_rate (n×q): how ẇ enters (tyre dampers); zero for most cars.
    #[getter(E_rate)]
    fn e_rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.s.e_rate).into_any()
    }
    /// Output matrix C (p×n).
    #[getter(C)]
    fn c<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.s.c).into_any()
    }
    /// Feedthrough D (p×m): zero.
    #[getter(D)]
    fn d<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &rideheight_control::Mat::zeros(self.s.c.nrows(), self.s.m())).into_any()
    }
    /// The states, in order.
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        signals(py, &self.s.states)
    }
    /// The control inputs (actuator forces or commands), in order.
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        signals(py, &self.s.inputs)
    }
    /// The disturbances (road heights), in order.
    #[getter]
    fn disturbances<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        signals(py, &self.s.disturbances)
    }
    /// The outputs (CPDP, pitch), in order.
    #[getter]
    fn outputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        signals(py, &self.s.outputs)
    }
    /// The state names.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.s.states.iter().map(|s| s.name.clone()).collect()
    }
    /// The input names.
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.s.inputs.iter().map(|s| s.name.clone()).collect()
    }
    /// The disturbance names.
    #[getter]
    fn disturbance_names(&self) -> Vec<String> {
        self.s.disturbances.iter().map(|s| s.name.clone()).collect()
    }
    /// The output names.
    #[getter]
    fn output_names(&self) -> Vec<String> {
        self.s.outputs.iter().map(|s| s.name.clone()).collect()
    }
    /// Number of states.
    #[getter]
    fn n(&self) -> usize {
        self.s.n()
    }
    /// Number of inputs.
    #[getter]
    fn m(&self) -> usize {
        self.s.m()
    }
    /// Number of outputs.
    #[getter]
    fn p(&self) -> usize {
        self.s.c.nrows()
    }
    /// The index of the state called `name` (`InputError` listing the names otherwise).
    fn state_index(&self, py: Python<'_>, name: &str) -> PyResult<usize> {
        index_of(py, "state", &self.s.states, name)
    }
    /// The index of the input called `name`.
    fn input_index(&self, py: Python<'_>, name: &str) -> PyResult<usize> {
        index_of(py, "input", &self.s.inputs, name)
    }
    /// The index of the disturbance called `name`.
    fn disturbance_index(&self, py: Python<'_>, name: &str) -> PyResult<usize> {
        index_of(py, "disturbance", &self.s.disturbances, name)
    }
    /// The index of the output called `name`.
    fn output_index(&self, py: Python<'_>, name: &str) -> PyResult<usize> {
        index_of(py, "output", &self.s.outputs, name)
    }
    /// The model as a `control.StateSpace` (python-control, imported only here) with the
    /// same state, input and output names. With `disturbances=True` the road heights are
    /// inputs too, after the actuators (`[B E]`); that needs `E_rate = 0` (a car without tyre
    /// damping), since python-control's state space has no input-rate term.
    #[pyo3(signature = (disturbances = false))]
    fn to_control<'py>(&self, py: Python<'py>, disturbances: bool) -> PyResult<Bound<'py, PyAny>> {
        let control = py.import("control").map_err(|e| {
            raise(
                py,
                "RideheightError",
                format!(
                    "Model.to_control needs python-control (pip install control): {}",
                    e.value(py)
                ),
                &[],
            )
        })?;
        let s = &self.s;
        let (b, inputs) = if disturbances {
            if s.e_rate.iter().any(|v| *v != 0.0) {
                return Err(input_error(
                    py,
                    "to_control(disturbances=True): this model's road rate enters through E_rate (tyre damping), which python-control's state space cannot express; use disturbances=False".into(),
                ));
            }
            let mut b = rideheight_control::Mat::zeros(s.n(), s.m() + s.e.ncols());
            b.view_mut((0, 0), (s.n(), s.m())).copy_from(&s.b);
            b.view_mut((0, s.m()), (s.n(), s.e.ncols())).copy_from(&s.e);
            let mut names = self.input_names();
            names.extend(self.disturbance_names());
            (b, names)
        } else {
            (s.b.clone(), self.input_names())
        };
        let d = rideheight_control::Mat::zeros(s.c.nrows(), b.ncols());
        let kw = PyDict::new(py);
        kw.set_item("states", self.state_names())?;
        kw.set_item("inputs", inputs)?;
        kw.set_item("outputs", self.output_names())?;
        kw.set_item("name", &self.name)?;
        control.getattr("ss")?.call(
            (array2(py, &s.a), array2(py, &b), array2(py, &s.c), array2(py, &d)),
            Some(&kw),
        )
    }
    fn __repr__(&self) -> String {
        format!(
            "Model({:?}, states=[{}], inputs=[{}], disturbances=[{}], outputs=[{}])",
            self.name,
            self.state_names().join(", "),
            self.input_names().join(", "),
            self.disturbance_names().join(", "),
            self.output_names().join(", ")
        )
    }
}

/// A car argument: a `Car`, a path or `"builtin:NAME"`, or None (the paper's car).
pub fn car_arg(py: Python<'_>, car: Option<&Bound<'_, PyAny>>) -> PyResult<HalfCarParams> {
    match car {
        None => Ok(HalfCarParams::march_83c()),
        Some(c) if c.is_none() => Ok(HalfCarParams::march_83c()),
        Some(c) => {
            if let Ok(pc) = c.cast::<PyCar>() {
                return Ok(pc.get().p.clone());
            }
            if let Ok(path) = c.extract::<std::path::PathBuf>() {
                return PyCar::load(py, path).map(|c| c.p);
            }
            Err(input_error(
                py,
                format!(
                    "car must be a rideheight.Car, a car file's path or \"builtin:NAME\", not {}",
                    c.get_type().name()?
                ),
            ))
        }
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySignal>()?;
    m.add_class::<PyCar>()?;
    m.add_class::<PyModel>()?;
    Ok(())
}
