//! The native module `rideheight._core` of the Python package `rideheight` (PyO3, stable
//! ABI). The typed Python layer is `python/rideheight/`; the stubs are
//! `python/rideheight/_core.pyi`.
//!
//! Nothing here panics into Python: every error of the Rust layers becomes one of the
//! exceptions of `rideheight._errors` with the message the CLI prints.

#![allow(missing_docs)]

mod cars;
mod convert;
mod equations;
mod fullcar;
mod study;

use pyo3::prelude::*;

/// rideheight's native module: matrix equations, cars and studies (use the `rideheight`
/// package, not this module).
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(equations::care, m)?)?;
    m.add_function(wrap_pyfunction!(equations::dare, m)?)?;
    m.add_function(wrap_pyfunction!(equations::_lqr, m)?)?;
    m.add_function(wrap_pyfunction!(equations::lyap, m)?)?;
    m.add_function(wrap_pyfunction!(equations::dlyap, m)?)?;
    m.add_function(wrap_pyfunction!(equations::sylvester, m)?)?;
    m.add_function(wrap_pyfunction!(equations::_care_loop, m)?)?;
    m.add_class::<equations::PyMode>()?;
    m.add_class::<equations::PyRiccatiReport>()?;
    m.add_class::<equations::PyRiccatiSolution>()?;
    m.add_class::<equations::PyCertificateFailure>()?;
    m.add_class::<equations::PyLinearReport>()?;
    cars::register(m)?;
    study::register(m)?;
    fullcar::register(m)?;
    Ok(())
}
