//! Eigenvalues of a real matrix, from its real Schur form.

use crate::error::EquationError;
use crate::schur::{Eig, RealSchur};
use crate::{Mat, validate};

/// Eigenvalues `(re, im)` of the square matrix `a`, computed from the real Schur form
/// ([`RealSchur::triangular_only`]: Hessenberg reduction and Francis double-shift QR, without
/// accumulating the Schur vectors). Complex pairs appear together, positive imaginary part
/// first.
pub fn eigenvalues(a: &Mat) -> Result<Vec<Eig>, EquationError> {
    validate::square("A", a)?;
    validate::finite("A", a)?;
    Ok(RealSchur::triangular_only(a)?.eigenvalues())
}

/// Spectral radius `max |λ|`.
pub fn spectral_radius(a: &Mat) -> Result<f64, EquationError> {
    Ok(eigenvalues(a)?.iter().map(|e| e.0.hypot(e.1)).fold(0.0, f64::max))
}

/// Largest real part `max Re λ` (negative for a Hurwitz matrix).
pub fn spectral_abscissa(a: &Mat) -> Result<f64, EquationError> {
    Ok(eigenvalues(a)?.iter().map(|e| e.0).fold(f64::NEG_INFINITY, f64::max))
}
