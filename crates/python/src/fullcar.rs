//! The full car (four corners, roll) on four coherent ISO tracks: the CLI's `rideheight
//! fullcar` as a function returning arrays and named results.

use crate::cars::{PyModel, index_of};
use crate::convert::{array2, eig_array, input_error, study_error, vehicle_error};
use crate::equations::{Names, PyRiccatiReport};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rideheight_study::fullcar::{FullCarAnalysis, FullCarDesign, analyze, design, weights_by_name};
use rideheight_vehicle::four_tracks::FourTracks;
use rideheight_vehicle::fullcar::FullCarParams;
use rideheight_vehicle::road::{DEFAULT_PADE_ORDER, IsoClass, RoadModel};
use std::sync::Arc;

/// A full-car design on its road with the stationary analysis (`rideheight.fullcar`).
#[pyclass(frozen, module = "rideheight", name = "FullCarDesign")]
pub struct PyFullCarDesign {
    car: FullCarParams,
    d: FullCarDesign,
    an: FullCarAnalysis,
}

fn names(d: &FullCarDesign) -> Names {
    Names {
        equation: "care",
        states: Some(Arc::new(d.sys.states.iter().map(|s| s.name.clone()).collect())),
    }
}

#[pymethods]
impl PyFullCarDesign {
    /// The car's name.
    #[getter]
    fn car_name(&self) -> &str {
        &self.car.name
    }
    /// The car's parameters as a dict (SI units; the CLI's JSON `car`).
    #[getter]
    fn car<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.car).map_err(PyErr::from)
    }
    /// The full car's model (named states, inputs, disturbances, outputs).
    #[getter]
    fn model(&self) -> PyModel {
        PyModel::new(self.d.sys.clone(), self.car.name.clone())
    }
    /// The output weights by name (every output, most 0) and the input weight per corner.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let q = PyDict::new(py);
        for (s, w) in self.d.sys.outputs.iter().zip(&self.d.weights.q) {
            q.set_item(&s.name, *w)?;
        }
        let d = PyDict::new(py);
        d.set_item("q", q)?;
        d.set_item("r", self.d.weights.r.first().copied().unwrap_or(0.0))?;
        Ok(d)
    }
    /// The design in words (`LQR on 18 states, Q on CPDP …, R = … per corner`).
    #[getter]
    fn description(&self) -> String {
        self.d.describe()
    }
    /// Feedback gain F1 (corner forces × states): `u = −F1·x − F2·x_d`.
    #[getter(F1)]
    fn f1<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.d.regulator.f1).into_any()
    }
    /// Feedforward gain F2 on the road states, then on `a_x`, `a_y`.
    #[getter(F2)]
    fn f2<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array2(py, &self.d.regulator.f2).into_any()
    }
    /// Number of road states (the first columns of F2).
    #[getter]
    fn road_states(&self) -> usize {
        self.d.road_states
    }
    /// Closed-loop poles, the eigenvalues of A − B·F1.
    #[getter]
    fn closed_loop_poles<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        eig_array(py, &self.d.regulator.closed_loop_poles).into_any()
    }
    /// The Riccati solver's report, modes named by the car's states.
    #[getter]
    fn report(&self) -> Option<PyRiccatiReport> {
        self.d
            .regulator
            .riccati
            .clone()
            .map(|r| PyRiccatiReport::new(r, names(&self.d)))
    }
    /// The gain of corner force `input` on state `state`, by name.
    fn gain(&self, py: Python<'_>, input: &str, state: &str) -> PyResult<f64> {
        let i = index_of(py, "input", &self.d.sys.inputs, input)?;
        let j = index_of(py, "state", &self.d.sys.states, state)?;
        Ok(self.d.regulator.f1[(i, j)])
    }
    /// The road, in words.
    #[getter]
    fn road(&self) -> &str {
        &self.an.road
    }
    /// Every stationary RMS value by name: `{"value": float | None, "unit": str,
    /// "unbounded_because": str | None}`.
    #[getter]
    fn quantities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for q in &self.an.quantities {
            let e = PyDict::new(py);
            e.set_item("name", &q.name)?;
            e.set_item("value", q.value)?;
            e.set_item("unit", &q.unit)?;
            e.set_item("unbounded_because", q.unbounded_because.as_deref())?;
            d.set_item(&q.name, e)?;
        }
        Ok(d)
    }
    /// A stationary RMS value by name (`"rms_pitch"`); None where it is unbounded.
    fn value(&self, py: Python<'_>, name: &str) -> PyResult<Option<f64>> {
        match self.an.quantities.iter().find(|q| q.name == name) {
            Some(q) => Ok(q.value),
            None => Err(input_error(
                py,
                format!(
                    "no quantity {name:?}; the quantities are {}",
                    self.an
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
    /// The closed loop's modes, one of each conjugate pair, named by what moves in them:
    /// `{"eigenvalue": complex, "frequency_hz", "damping_ratio", "kind", "parts": [(part,
    /// participation)], "multiplicity"}`.
    #[getter]
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let l = PyList::empty(py);
        for m in &self.an.modes {
            let e = PyDict::new(py);
            e.set_item(
                "eigenvalue",
                num_complex::Complex64::new(m.eigenvalue[0], m.eigenvalue[1]),
            )?;
            e.set_item("frequency_hz", m.frequency_hz)?;
            e.set_item("damping_ratio", m.damping_ratio)?;
            e.set_item("kind", &m.kind)?;
            e.set_item("parts", m.parts.clone())?;
            e.set_item("multiplicity", m.multiplicity)?;
            l.append(e)?;
        }
        Ok(l)
    }
    /// The analysis as a plain dict (the CLI's JSON `analysis`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.an).map_err(PyErr::from)
    }
    fn __repr__(&self) -> String {
        format!(
            "FullCarDesign({:?}, {}; road: {})",
            self.car.name,
            self.d.describe(),
            self.an.road
        )
    }
}

fn full_car_arg(py: Python<'_>, car: &str) -> PyResult<FullCarParams> {
    match car.strip_prefix("builtin:") {
        Some(name) => FullCarParams::builtin(name).map_err(|e| vehicle_error(py, e)),
        None => {
            let text = std::fs::read_to_string(car)
                .map_err(|e| input_error(py, format!("car {car}: cannot read the car file: {e}")))?;
            FullCarParams::from_toml(&text).map_err(|e| input_error(py, format!("car {car}: {e}")))
        }
    }
}

fn positive(py: Python<'_>, what: &str, v: f64) -> PyResult<f64> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(input_error(
            py,
            format!("{what} = {v}: it must be a finite number greater than zero"),
        ))
    }
}

/// Designs the full car (four corners, roll) on four ISO 8608 tracks of class `road` (`"A"`
/// … `"H"`, coherent left–right, the rear on the front's tracks wheelbase/speed later) and
/// analyses it exactly (the CLI's `rideheight fullcar`).
///
/// `car`: `"builtin:march-83c-active-full"` (default), `"builtin:march-83c-full"` or a
/// full-car file. Weights: `bryson` (acceptable RMS CPDP in m, pitch and roll in rad, force
/// per corner in N; default `(2e-3, 0.1°, 0.1°, 1500)`: Q = diag(1/y²) on CPDP, pitch, roll,
/// R = I/F²), or `q` (a dict of output weights by name, every other output 0) with `r` (the
/// input weight per corner, default 2: the half-car's R = 1 per axle).
#[pyfunction]
#[pyo3(signature = (car = "builtin:march-83c-active-full", *, road = "C", bryson = None, q = None, r = None))]
#[allow(clippy::type_complexity)]
pub fn fullcar(
    py: Python<'_>,
    car: &str,
    road: &str,
    bryson: Option<Vec<f64>>,
    q: Option<&Bound<'_, PyAny>>,
    r: Option<f64>,
) -> PyResult<PyFullCarDesign> {
    let p = full_car_arg(py, car)?;
    let q: Option<Vec<(String, f64)>> = match q {
        None => None,
        Some(o) if o.is_none() => None,
        Some(o) => {
            let pairs = match o.cast::<PyDict>() {
                Ok(d) => d.items().extract(),
                Err(_) => o.extract(),
            };
            Some(pairs.map_err(|_| {
                input_error(
                    py,
                    "q: give the output weights by name, e.g. {\"pitch\": 1e6, \"CPDP\": 1e6}".into(),
                )
            })?)
        }
    };
    let class = IsoClass::parse(road.trim_start_matches("iso:")).map_err(|e| vehicle_error(py, e))?;
    let (q, r) = match (q, bryson) {
        (Some(_), Some(_)) => return Err(input_error(py, "give bryson or q (with r), not both".into())),
        (Some(q), None) => {
            for (k, v) in &q {
                if !(*v >= 0.0 && v.is_finite()) {
                    return Err(input_error(
                        py,
                        format!("q[{k:?}] = {v}: the weight must be a finite number, zero or more"),
                    ));
                }
            }
            if q.iter().all(|(_, v)| *v == 0.0) {
                return Err(input_error(py, "q: at least one output weight must be positive".into()));
            }
            (q, positive(py, "r", r.unwrap_or(2.0))?)
        }
        (None, b) => {
            if r.is_some() {
                return Err(input_error(
                    py,
                    "r goes with q; bryson sets the input weight itself".into(),
                ));
            }
            let b = b.unwrap_or_else(|| vec![2e-3, 0.1f64.to_radians(), 0.1f64.to_radians(), 1500.0]);
            if b.len() != 4 {
                return Err(input_error(
                    py,
                    format!(
                        "bryson = {b:?}: give four acceptable RMS values, CPDP (m), pitch (rad), roll (rad) and force per corner (N)"
                    ),
                ));
            }
            let mut w = Vec::new();
            for (name, v) in ["CPDP", "pitch", "roll", "force"].iter().zip(&b) {
                let v = positive(py, &format!("bryson {name}"), *v)?;
                w.push((name.to_string(), 1.0 / (v * v)));
            }
            let r = w.pop().expect("four values").1;
            (w, r)
        }
    };
    let base = RoadModel::iso(class, p.speed, 0.01);
    let tau = p.wheelbase() / p.speed;
    let tracks = FourTracks::new(base, p.track[0], p.speed, Some((tau, DEFAULT_PADE_ORDER)))
        .map_err(|e| vehicle_error(py, e))?;
    let result = py.detach(|| {
        let sys = rideheight_vehicle::fullcar::model(&p)?;
        let qn: Vec<(&str, f64)> = q.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        let w = weights_by_name(&sys, &qn, r)?;
        let d = design(&p, &tracks, &w)?;
        let an = analyze(&p, &d, &tracks)?;
        Ok::<_, rideheight_study::StudyError>((d, an))
    });
    let (d, an) = result.map_err(|e| study_error(py, e, &Names::plain("care")))?;
    Ok(PyFullCarDesign { car: p, d, an })
}

/// Registers the full car's class and function.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFullCarDesign>()?;
    m.add_function(wrap_pyfunction!(fullcar, m)?)?;
    Ok(())
}
