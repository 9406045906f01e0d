#!/usr/bin/env python3
"""What the Python binding adds to the Rust CARE, in the same process as python-control.

Usage (from the repository root; the package built into the benchmark's own venv):
    python3 -m venv bench/.venv && bench/.venv/bin/pip install maturin numpy scipy control slycot
    (cd crates/python && VIRTUAL_ENV=$PWD/../../bench/.venv ../../bench/.venv/bin/maturin develop --release)
    CLOCK=cpu bench/.venv/bin/python bench/python_overhead.py

The cases are the seeded random CAREs of `crates/equations/benches/common/systems.rs` at n = 4
and 10 and the paper's half-car at rho = 1e6, written by `cargo run --release -p
rideheight-equations --example riccati_timing -- --write DIR` (the same matrices as
bench/riccati_peers.py and the README's Speed table).

For each case and each of ROUNDS rounds (default 5), interleaved:
  - rust:     rideheight._core._care_loop(A, B, Q, R, reps): the Rust `care` alone called
              `reps` times in a loop inside the extension (the matrices read once, no Python
              objects made), timed from Python around the whole loop, per call;
  - binding:  rideheight.care(A, B, Q, R) from Python, float64 C-ordered arrays in, the
              RiccatiSolution (X, K, eigenvalues as numpy arrays, the report object) out;
  - unpacked: X, L, G = rideheight.care(...), the python-control idiom;
  - python-control: control.care(A, B, Q, R) (slycot's SB02MD when slycot is installed, its
              default) and control.care(..., method="scipy");
and the same for a 1x1 CARE, where the solve itself is cheapest. Each entry is the smallest of
the per-round medians (the least disturbed round; the machine is shared). The binding's own
cost is binding - rust, both timed by the same clock: CLOCK=cpu uses the thread's CPU time
(time.thread_time; the Rust loop runs on the calling thread) and pins OpenBLAS to one thread,
so that the other processes of a shared machine are not counted; otherwise the wall clock.
"""

from __future__ import annotations

import glob
import json
import os
import subprocess
import sys
import tempfile
import time
from typing import Any, Callable

CPU = os.environ.get("CLOCK") == "cpu"
if CPU:
    os.environ["OPENBLAS_NUM_THREADS"] = "1"
import numpy as np  # noqa: E402

import control  # noqa: E402
import rideheight  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROUNDS = int(os.environ.get("ROUNDS", "5"))
CASES = ["care_random_n004", "care_random_n010", "care_halfcar_rho1e6"]


def median_time(fn: Callable[[], Any], reps: int) -> float:
    clock = time.thread_time if CPU else time.perf_counter
    ts = []
    for _ in range(reps):
        t0 = clock()
        fn()
        ts.append(clock() - t0)
    ts.sort()
    return ts[len(ts) // 2]


def batched(fn: Callable[[], Any], reps: int, batch: int = 20) -> float:
    """Median over `reps` batches of `batch` calls, per call (clock resolution)."""

    def many() -> None:
        for _ in range(batch):
            fn()

    return median_time(many, reps) / batch


def load_cases() -> dict[str, tuple[np.ndarray, ...]]:
    with tempfile.TemporaryDirectory() as d:
        subprocess.run(
            ["cargo", "run", "-q", "--release", "-p", "rideheight-equations", "--example", "riccati_timing", "--", "--write", d],
            cwd=ROOT,
            check=True,
            stdout=subprocess.DEVNULL,
        )
        out = {}
        for f in sorted(glob.glob(os.path.join(d, "*.json"))):
            name = os.path.basename(f)[:-5]
            if name in CASES:
                v = json.load(open(f))
                out[name] = tuple(np.array(v[k], dtype=float) for k in "ABQR")
    one = (np.array([[1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[1.0]]))
    out["scalar_n001"] = one
    return out


def main() -> None:
    cases = load_cases()
    try:
        import slycot  # noqa: F401

        default = "slycot (SB02MD)"
    except ImportError:
        default = "scipy (no slycot installed)"
    print(
        f"# rideheight {rideheight.__version__}, python-control {control.__version__} (default method: {default}), "
        f"numpy {np.__version__}, Python {sys.version.split()[0]}; clock: {'thread CPU time' if CPU else 'wall'}; "
        f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}; {ROUNDS} rounds"
    )
    best: dict[tuple[str, str], float] = {}
    ratios: dict[str, list[float]] = {}
    for _ in range(ROUNDS):
        for name, (A, B, Q, R) in cases.items():
            n = A.shape[0]
            reps = 200 if n <= 4 else 60
            row = {
                "rust": median_time(lambda: rideheight._core._care_loop(A, B, Q, R, 20), reps) / 20,
                "binding": batched(lambda: rideheight.care(A, B, Q, R), reps),
                "unpacked": batched(lambda: tuple(rideheight.care(A, B, Q, R)), reps),
            }
            try:
                row["control"] = batched(lambda: control.care(A, B, Q, R), reps)
            except Exception:
                row["control"] = float("nan")
            try:
                row["control-scipy"] = batched(lambda: control.care(A, B, Q, R, method="scipy"), max(reps // 4, 10), 5)
            except Exception:
                row["control-scipy"] = float("nan")
            for k, v in row.items():
                key = (name, k)
                # A peer that fails stays NaN ("fails" below), whatever the other rounds did.
                prev = best.get(key)
                best[key] = v if prev is None else (float("nan") if v != v or prev != prev else min(prev, v))
            if row["control"] == row["control"]:
                ratios.setdefault(name, []).append(row["control"] / row["binding"])
    us = lambda v: "fails" if v != v else f"{v * 1e6:8.2f} us"  # noqa: E731
    print(f"{'case':24} {'rust':>11} {'binding':>11} {'X,L,G=':>11} {'overhead':>11} {'control':>11} {'ctl scipy':>11} {'control/binding':>18}")
    for name in cases:
        b = {k: best[(name, k)] for k in ("rust", "binding", "unpacked", "control", "control-scipy")}
        r = ratios.get(name, [])
        ratio = "-" if not r else f"{b['control'] / b['binding']:.2f} [{min(r):.2f}, {max(r):.2f}]"
        print(
            f"{name:24} {us(b['rust']):>11} {us(b['binding']):>11} {us(b['unpacked']):>11} "
            f"{us(b['binding'] - b['rust']):>11} {us(b['control']):>11} {us(b['control-scipy']):>11} {ratio:>18}"
        )
    print("overhead = binding - rust: array conversion in and out, the report and solution objects, the call.")
    print("control/binding: best of the rounds' medians, [range over rounds]; 'fails': python-control raised.")
    print("targets: binding adds at most ~10 us; rideheight.care >= 5x faster than control.care at n = 4, >= 2x at n = 10.")


if __name__ == "__main__":
    main()
