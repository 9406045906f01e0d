"""rideheight: active ride-height control of race cars (Metz & Maddock 1986), in Rust.

Matrix equations with certificates (numpy arrays in and out)::

    X, L, G = rideheight.care(A, B, Q, R)       # python-control's order
    K, S, E = rideheight.lqr(A, B, Q, R)        # or lqr(sys, Q, R)
    sol = rideheight.care(A, B, Q, R); sol.report.unmoved_modes

``care``/``dare`` return the stabilizing solution, or the strong solution where modes the
cost cannot see sit on the stability boundary (the half-car's undamped tyres), and never an
uncertified answer: that raises :class:`NotCertifiedError` with the solution inside.

Cars and studies::

    car = rideheight.Car.builtin("march-83c")
    model = car.model()                          # named states, inputs, outputs
    d = rideheight.design(car, rho=1e6)
    r = rideheight.simulate(d, "initial-pitch")  # r.t, r.y, r.output("pitch")
    a = rideheight.analyze(car, road="iso:C")
    study = rideheight.paper_study()
    full = rideheight.fullcar("builtin:march-83c-active-full", road="C")  # four corners, roll
"""

from __future__ import annotations

from typing import Any

from . import _core
from ._core import (
    Analysis,
    Car,
    CertificateFailure,
    Design,
    DigitalDesign,
    FullCarDesign,
    LinearReport,
    LqgDesign,
    Mode,
    Model,
    PaperStudy,
    Response,
    RiccatiReport,
    RiccatiSolution,
    Signal,
    analyze,
    care,
    dare,
    delay_study,
    design,
    digital,
    dlyap,
    fullcar,
    lqg,
    lyap,
    paper_study,
    simulate,
    sylvester,
)
from ._errors import (
    ComputationFailedError,
    InputError,
    NoSolutionError,
    NotCertifiedError,
    NotStabilizableError,
    RideheightError,
    SingularError,
)

__version__: str = _core.__version__

__all__ = [
    # equations
    "care",
    "dare",
    "lqr",
    "dlqr",
    "lyap",
    "dlyap",
    "sylvester",
    "RiccatiSolution",
    "RiccatiReport",
    "CertificateFailure",
    "LinearReport",
    "Mode",
    # cars
    "Car",
    "Model",
    "Signal",
    # studies
    "design",
    "simulate",
    "analyze",
    "digital",
    "delay_study",
    "lqg",
    "paper_study",
    "fullcar",
    "Design",
    "Response",
    "Analysis",
    "DigitalDesign",
    "LqgDesign",
    "PaperStudy",
    "FullCarDesign",
    # errors
    "RideheightError",
    "InputError",
    "NoSolutionError",
    "NotStabilizableError",
    "SingularError",
    "ComputationFailedError",
    "NotCertifiedError",
]


def _system(args: tuple[Any, ...], name: str) -> tuple[Any, Any, Any, Any, Any, Any]:
    """Sorts out python-control's two forms, ``(A, B, Q, R[, N])`` and ``(sys, Q, R[, N])``.

    A system is anything with ``A`` and ``B`` attributes (``control.StateSpace``,
    :class:`Model`); a :class:`Model` also names the states of the report's modes.
    """
    if args and hasattr(args[0], "A") and hasattr(args[0], "B"):
        sys = args[0]
        rest = args[1:]
        names = None
        if isinstance(sys, Model):
            names = sys.state_names
        else:
            labels = getattr(sys, "state_labels", None)
            if labels is not None:
                names = list(labels)
        a, b = sys.A, sys.B
    else:
        if len(args) < 2:
            raise InputError(f"{name} needs (A, B, Q[, R[, N]]) or (sys, Q[, R[, N]])")
        a, b, rest, names = args[0], args[1], args[2:], None
    if not 1 <= len(rest) <= 3:
        raise InputError(
            f"{name} needs (A, B, Q[, R[, N]]) or (sys, Q[, R[, N]]); got {len(args)} arguments"
        )
    q = rest[0]
    r = rest[1] if len(rest) > 1 else None
    n = rest[2] if len(rest) > 2 else None
    return a, b, q, r, n, names


def lqr(*args: Any, N: Any = None, state_names: Any = None) -> RiccatiSolution:
    """Linear quadratic regulator, python-control's ``K, S, E = lqr(A, B, Q, R[, N])``.

    Also ``lqr(sys, Q, R)`` for a ``control.StateSpace`` or a :class:`Model` (whose state
    names then name the modes of the report). Minimizes ``∫ xᵀQx + uᵀRu + 2xᵀNu dt``;
    ``u = −K·x``; ``S`` solves the CARE, ``E`` are the closed-loop eigenvalues. R defaults
    to the identity.

    Where modes the cost does not see sit on the imaginary axis (the half-car's undamped
    tyres), python-control on SLICOT raises and on scipy returns a closed loop that is not
    stable without saying so; rideheight returns the strong solution (zero gain on those
    modes, every other mode stable) and names the modes in ``result.report``.
    """
    a, b, q, r, n, names = _system(args, "lqr")
    if N is not None:
        n = N
    return _core._lqr(False, a, b, q, r, n, state_names if state_names is not None else names)


def dlqr(*args: Any, N: Any = None, state_names: Any = None) -> RiccatiSolution:
    """Discrete-time LQR, python-control's ``K, S, E = dlqr(A, B, Q, R[, N])``.

    Minimizes ``Σ xᵀQx + uᵀRu + 2xᵀNu``; ``u[k] = −K·x[k]``; also ``dlqr(sys, Q, R)``.
    R may be singular (only R + BᵀSB must be invertible).
    """
    a, b, q, r, n, names = _system(args, "dlqr")
    if N is not None:
        n = N
    return _core._lqr(True, a, b, q, r, n, state_names if state_names is not None else names)
