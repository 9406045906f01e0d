"""The exceptions rideheight raises, in the order of the CLI's exit codes.

::

    RideheightError                      anything rideheight refuses or cannot do
    ├── InputError (also ValueError)     bad input: shapes, values, car files (exit code 2)
    ├── NoSolutionError                  no solution of the kind asked exists (exit code 1)
    │   ├── NotStabilizableError         a mode no input reaches is not stable (.modes)
    │   └── SingularError                a singular Lyapunov or Sylvester equation
    └── ComputationFailedError           a solution exists but was not computed (exit code 3)
        └── NotCertifiedError            computed, but its certificate failed
                                         (.solution, .failures, .report)

Each message is the one the CLI prints for the same problem.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ._core import CertificateFailure, Mode, RiccatiReport, RiccatiSolution

__all__ = [
    "RideheightError",
    "InputError",
    "NoSolutionError",
    "NotStabilizableError",
    "SingularError",
    "ComputationFailedError",
    "NotCertifiedError",
]


class RideheightError(Exception):
    """Base class of every error rideheight raises."""

    #: The exit code of the CLI (``rideheight``) for the same failure.
    exit_code: int = 1


class InputError(RideheightError, ValueError):
    """Bad input: a shape, a value, an option or a car file that cannot be used. The message
    names the argument, the value and what is allowed."""

    exit_code = 2


class NoSolutionError(RideheightError):
    """The equation has no solution of the kind asked (or an iteration found none).

    ``eigenvalues`` (where given) are the eigenvalues responsible, e.g. on the imaginary axis.
    """

    exit_code = 1
    eigenvalues: Any = None


class NotStabilizableError(NoSolutionError):
    """A mode that no input reaches is unstable, or on the stability boundary where the cost
    sees it: no regulator can stabilize the system. ``modes`` names them (with states)."""

    modes: list[Mode]

    def __init__(self, *args: object) -> None:
        super().__init__(*args)
        self.modes = []


class SingularError(NoSolutionError):
    """A Lyapunov or Sylvester equation is singular or nearly so (eigenvalues that sum to
    zero, or multiply to one); the message names them."""


class ComputationFailedError(RideheightError):
    """A solution of the kind asked exists, but no method computed it to the accuracy it
    needs."""

    exit_code = 3


class NotCertifiedError(ComputationFailedError):
    """A Riccati solution was computed but failed its certificate (residual, forward-error
    estimate, or closed-loop stability). It is never returned as a success; it is here for
    inspection:

    - ``solution``: the :class:`RiccatiSolution` as computed (``solution.certified`` is False),
    - ``failures``: the failed checks (:class:`CertificateFailure`),
    - ``report``: ``solution.report``.
    """

    solution: RiccatiSolution | None
    failures: tuple[CertificateFailure, ...]
    report: RiccatiReport | None

    def __init__(self, *args: object) -> None:
        super().__init__(*args)
        self.solution = None
        self.failures = ()
        self.report = None
