#!/usr/bin/env python3
"""Times rideheight's CARE against scipy and python-control (SLICOT) on the same matrices,
in the same run, and prints the ratios.

Usage (from the repository root):
    python3 -m venv bench/.venv && bench/.venv/bin/pip install numpy scipy control slycot
    bench/.venv/bin/python bench/care_peers.py

The systems (seeded random, n = 4, 10, 30, 100, 200, and the paper's half-car at rho = 1e6)
are written by `cargo run --release -p rideheight-equations --example care_timing -- --write DIR`;
rideheight is timed by the same example (median of repeated calls inside one process), the
peers by the median of repeated calls in this process. Times are per solve.
"""
import glob, json, os, subprocess, sys, tempfile, time
import numpy as np
import scipy, scipy.linalg as sl
import control

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def median_time(fn, reps):
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        try:
            fn()
        except Exception as e:  # the peer refused the problem
            return None, type(e).__name__
        ts.append(time.perf_counter() - t)
    ts.sort()
    return ts[len(ts) // 2], None


def main():
    d = tempfile.mkdtemp(prefix="rideheight-bench-")
    ex = ["cargo", "run", "-q", "--release", "-p", "rideheight-equations", "--example", "care_timing", "--"]
    subprocess.run(ex + ["--write", d], check=True, cwd=ROOT)
    files = sorted(glob.glob(os.path.join(d, "*.json")))
    rust = json.loads(subprocess.run(ex + files, check=True, cwd=ROOT, capture_output=True, text=True).stdout)
    print(f"scipy {scipy.__version__}, python-control {control.__version__}; times per solve (median)")
    print(f"{'case':16} {'n':>4} {'rideheight':>12} {'scipy':>12} {'pc.care':>12} {'scipy/rh':>9} {'pc/rh':>8}")
    for f in files:
        v = json.load(open(f))
        A, B, Q, R = (np.array(v[k], dtype=float) for k in "ABQR")
        n = A.shape[0]
        reps = 7 if n >= 100 else (50 if n >= 30 else 300)
        ts, es = median_time(lambda: sl.solve_continuous_are(A, B, Q, R), reps)
        tp, ep = median_time(lambda: control.care(A, B, Q, R), reps)
        tr = rust[f]
        fmt = lambda t, e: f"{t * 1e6:10.1f}us" if t is not None else f"{'fails (' + e[:6] + ')':>12}"
        rs = f"{ts / tr:9.2f}" if ts else f"{'-':>9}"
        rp = f"{tp / tr:8.2f}" if tp else f"{'-':>8}"
        print(f"{os.path.basename(f)[:-5]:16} {n:4d} {tr * 1e6:10.1f}us {fmt(ts, es)} {fmt(tp, ep)} {rs} {rp}")


if __name__ == "__main__":
    sys.exit(main())
