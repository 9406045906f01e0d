"""Shared data and helpers of the Python tests."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]
CAREX = REPO / "crates" / "equations" / "tests" / "data" / "carex"


def load_case(name: str) -> dict[str, Any]:
    """A case of the repository's CAREX collection (matrices as float64 arrays)."""
    d: dict[str, Any] = json.loads((CAREX / f"{name}.json").read_text())
    for k in ("A", "B", "Q", "R", "C", "X_ref"):
        if k in d and d[k] is not None:
            d[k] = np.array(d[k], dtype=float)
    return d


@pytest.fixture(scope="session")
def halfcar() -> dict[str, Any]:
    """The paper's half-car at ρ = 1e6 with its 60-digit reference X_ref."""
    return load_case("paper_halfcar_rho1e+06")


# .ci/run sets RIDEHEIGHT_PY_STRICT=1: there, every comparison must run (the CLI binary of
# `cargo test --workspace`, slycot for python-control's SLICOT path), none may skip.
STRICT = os.environ.get("RIDEHEIGHT_PY_STRICT") == "1"


def cli() -> str | None:
    """The `rideheight` binary (RIDEHEIGHT_CLI, or the one `cargo test`/`cargo build` left in
    target/), if there is one."""
    env = os.environ.get("RIDEHEIGHT_CLI")
    if env:
        if not Path(env).exists():
            raise FileNotFoundError(f"RIDEHEIGHT_CLI={env} does not exist")
        return env
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "rideheight"
        if p.exists():
            return str(p)
    found = shutil.which("rideheight")
    if found is None and STRICT:
        raise FileNotFoundError("RIDEHEIGHT_PY_STRICT=1 but no rideheight binary: cargo build -p rideheight")
    return found


def have_slycot() -> bool:
    """Whether python-control can use SLICOT (method="slycot")."""
    try:
        import slycot  # noqa: F401
    except ImportError:
        if STRICT:
            raise
        return False
    return True


def rel(a: Any, b: Any) -> float:
    """‖a − b‖_F / ‖b‖_F."""
    x, y = np.asarray(a), np.asarray(b)
    return float(np.linalg.norm(x - y) / max(float(np.linalg.norm(y)), 1e-300))


def random_system(rng: np.random.Generator, n: int, m: int) -> tuple[np.ndarray, ...]:
    """A random (A, B, Q, R) with Q ≻ 0, R ≻ 0: stabilizing solutions exist almost surely."""
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, m))
    C = rng.standard_normal((n, n))
    Q = C.T @ C / n + np.eye(n)
    D = rng.standard_normal((m, m))
    R = D.T @ D / m + np.eye(m)
    return A, B, Q, R
