//! numpy arrays in and out, and rideheight's errors as the Python exceptions of
//! `rideheight._errors`.

use numpy::ndarray::ArrayView2;
use numpy::{Complex64, PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyFloat, PyInt, PyString, PyTuple};
use rideheight_equations::{EquationError, Mat};

/// A cached attribute of a Python module (`numpy.asarray`, the exception classes).
fn cached<'py>(
    py: Python<'py>,
    cell: &'static PyOnceLock<Py<PyAny>>,
    module: &str,
    name: &str,
) -> PyResult<Bound<'py, PyAny>> {
    cell.get_or_try_init(py, || Ok::<_, PyErr>(py.import(module)?.getattr(name)?.unbind()))
        .map(|o| o.bind(py).clone())
}

fn asarray(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    static CELL: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    cached(py, &CELL, "numpy", "asarray")
}

fn float64(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    static CELL: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    cached(py, &CELL, "numpy", "float64")
}

fn view_to_mat(v: ArrayView2<'_, f64>) -> Mat {
    let (r, c) = v.dim();
    if let Some(s) = v.as_slice() {
        // C order: rows are contiguous.
        return Mat::from_row_slice(r, c, s);
    }
    if let Some(s) = v.t().as_slice() {
        // Fortran order is nalgebra's own layout: one copy of the buffer.
        return Mat::from_column_slice(r, c, s);
    }
    Mat::from_fn(r, c, |i, j| v[[i, j]])
}

/// A matrix argument: a 2-D array of real numbers of any float or integer dtype and any
/// memory order (read in place where it is float64, converted by `numpy.asarray` otherwise),
/// or a scalar (a 1×1 matrix). `name` is the argument's name in error messages.
pub fn matrix(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Mat> {
    if let Ok(a) = obj.cast::<PyArray2<f64>>() {
        let ro = a
            .try_readonly()
            .map_err(|e| input_error(obj.py(), format!("{name}: {e}")))?;
        return Ok(view_to_mat(ro.as_array()));
    }
    matrix_slow(obj, name)
}

fn matrix_slow(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Mat> {
    let py = obj.py();
    if obj.is_none() {
        return Err(input_error(py, format!("{name} is None; it must be a matrix")));
    }
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() {
        return Ok(Mat::from_element(1, 1, obj.extract::<f64>()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Err(input_error(
            py,
            format!("{name} is a string; it must be a matrix (a 2-D array of numbers)"),
        ));
    }
    // Refuse complex data before numpy would silently drop the imaginary part.
    if let Ok(dtype) = obj.getattr("dtype") {
        let kind: String = dtype.getattr("kind")?.extract()?;
        if kind == "c" {
            return Err(input_error(
                py,
                format!("{name} has a complex dtype; the equations are real: pass real matrices"),
            ));
        }
        if !matches!(kind.as_str(), "f" | "i" | "u" | "b") {
            return Err(input_error(
                py,
                format!("{name} has dtype {}; it must hold real numbers", dtype.str()?),
            ));
        }
    }
    let arr = asarray(py)?.call1((obj, float64(py)?)).map_err(|e| {
        input_error(
            py,
            format!("{name} cannot be read as a matrix of numbers: {}", e.value(py)),
        )
    })?;
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    match ndim {
        0 => Ok(Mat::from_element(1, 1, arr.call_method0("item")?.extract::<f64>()?)),
        2 => {
            let a = arr.cast_into::<PyArray2<f64>>().map_err(PyErr::from)?;
            let ro = a.readonly();
            Ok(view_to_mat(ro.as_array()))
        }
        _ => {
            let shape: Bound<'_, PyTuple> = arr.getattr("shape")?.cast_into()?;
            Err(input_error(
                py,
                format!(
                    "{name} must be a 2-D array (a matrix) or a scalar, but it has shape {}",
                    shape.str()?
                ),
            ))
        }
    }
}

/// An optional matrix argument (`None` stays `None`).
pub fn opt_matrix(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<Mat>> {
    match obj {
        None => Ok(None),
        Some(o) if o.is_none() => Ok(None),
        Some(o) => matrix(o, name).map(Some),
    }
}

/// A new C-ordered float64 array holding `m`.
pub fn array2<'py>(py: Python<'py>, m: &Mat) -> Bound<'py, PyArray2<f64>> {
    let (r, c) = m.shape();
    let a = PyArray2::<f64>::zeros(py, [r, c], false);
    {
        // SAFETY: the array was just created here and no other reference to it exists.
        let s = unsafe { a.as_slice_mut() }.expect("a new array is contiguous");
        for i in 0..r {
            for j in 0..c {
                s[i * c + j] = m[(i, j)];
            }
        }
    }
    a
}

/// A complex128 array of eigenvalues `(re, im)`.
pub fn eig_array<'py>(py: Python<'py>, e: &[(f64, f64)]) -> Bound<'py, PyArray1<Complex64>> {
    PyArray1::from_iter(py, e.iter().map(|&(re, im)| Complex64::new(re, im)))
}

/// A float64 vector.
pub fn array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// The exception class `rideheight._errors.<name>`.
pub fn error_class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("rideheight._errors")?.getattr(name)
}

/// A new exception of class `name` with `message` and extra attributes.
pub fn raise(py: Python<'_>, name: &str, message: String, attrs: &[(&str, Bound<'_, PyAny>)]) -> PyErr {
    let make = || -> PyResult<PyErr> {
        let cls = error_class(py, name)?;
        let exc = cls.call1((message.clone(),))?;
        for (k, v) in attrs {
            exc.setattr(*k, v)?;
        }
        Ok(PyErr::from_value(exc))
    };
    match make() {
        Ok(e) => e,
        Err(e) => PyRuntimeError::new_err(format!("{message} (and raising it failed: {e})")),
    }
}

/// Bad input (`InputError`, the CLI's exit code 2).
pub fn input_error(py: Python<'_>, message: String) -> PyErr {
    raise(py, "InputError", message, &[])
}

/// The exception for an equation error, as the CLI maps it to exit codes: bad input
/// (`InputError`, 2), no solution of the kind asked (`NotStabilizableError`, `SingularError`,
/// `NoSolutionError`, 1), not certified (`NotCertifiedError` with the solution,
/// `ComputationFailedError`, 3). `names` names the states in the modes of a
/// `NotStabilizableError` and of an uncertified solution's report.
pub fn equation_error(py: Python<'_>, e: EquationError, names: &crate::equations::Names) -> PyErr {
    let message = e.to_string();
    match e {
        EquationError::Dimension { .. }
        | EquationError::NotFinite { .. }
        | EquationError::NotSymmetric { .. }
        | EquationError::NotPositiveDefinite { .. }
        | EquationError::NotPositiveSemidefinite { .. }
        | EquationError::BadOption { .. } => input_error(py, message),
        EquationError::NotStabilizable { modes } => {
            let list = crate::equations::modes_list(py, &modes, names);
            match list {
                Ok(l) => raise(py, "NotStabilizableError", message, &[("modes", l)]),
                Err(err) => err,
            }
        }
        EquationError::Singular { .. } => raise(py, "SingularError", message, &[]),
        EquationError::NotCertified(u) => crate::equations::not_certified(py, *u, message, names),
        EquationError::ComputationFailed { .. } => raise(py, "ComputationFailedError", message, &[]),
        EquationError::NoStabilizingSolution { eigenvalues, .. } => {
            let e = eig_array(py, &eigenvalues).into_any();
            raise(py, "NoSolutionError", message, &[("eigenvalues", e)])
        }
        EquationError::NoConvergence { .. } | EquationError::ReorderFailed { .. } => {
            raise(py, "NoSolutionError", message, &[])
        }
    }
}

/// The exception for an error of the control layer.
pub fn control_error(py: Python<'_>, e: rideheight_control::ControlError, names: &crate::equations::Names) -> PyErr {
    match e {
        rideheight_control::ControlError::Equation(eq) => equation_error(py, eq, names),
        other => input_error(py, other.to_string()),
    }
}

/// The exception for an error of the study layer.
pub fn study_error(py: Python<'_>, e: rideheight_study::StudyError, names: &crate::equations::Names) -> PyErr {
    match e {
        rideheight_study::StudyError::Control(c) => control_error(py, c, names),
        rideheight_study::StudyError::Sensors { .. } | rideheight_study::StudyError::Vehicle(_) => {
            input_error(py, e.to_string())
        }
        rideheight_study::StudyError::Io { .. } => raise(py, "RideheightError", e.to_string(), &[]),
        other => raise(py, "RideheightError", other.to_string(), &[]),
    }
}

/// The exception for a car file or car value that cannot be used.
pub fn vehicle_error(py: Python<'_>, e: rideheight_vehicle::VehicleError) -> PyErr {
    input_error(py, e.to_string())
}
