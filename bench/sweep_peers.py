#!/usr/bin/env python3
"""Times `rideheight sweep`'s work per rho -- the design plus the 10 s / 1 ms initial-pitch
simulation -- against the same work in python-control, in the same run, and prints ratios:
the library's time per rho (examples/sweep_timing.rs, one thread and all threads), and the
whole process `rideheight sweep --points 100 --json > /dev/null` (start-up, 100 designs and
simulations, the JSON written) against python-control's compute time for the same 100 rho.

Usage (from the repository root, after creating bench/.venv as in bench/care_peers.py):
    bench/.venv/bin/python bench/sweep_peers.py

The peers cannot design on the paper's 8-state half-car: SLICOT (control.lqr) refuses it at
every rho and scipy's solve_continuous_are at most rho (the tyre modes sit on the imaginary
axis; see shared/paper/NOTES.md). So the peer designs on the 4-state chassis part (x3, x4,
x7, x8), which gives the same F1, and then simulates the full 8-state closed loop with
control.initial_response over T = 0..10 s at 1 ms. That is less work than rideheight does
(rideheight also runs the staircase analysis, the condition estimate and the Sylvester
feedforward), so the ratio is conservative.
"""
import json, os, subprocess, sys, time
import numpy as np
import control

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The half-car from the paper's parameters (NOTES.md), SI.
LBF, INCH, LBM = 4.4482216152605, 0.0254, 0.45359237
kf = kr = 3500 * LBF / INCH
ka = 300 * LBF / INCH
mf = mr = 49.9 * LBM
m2 = 1400.7 * LBM
I = 2.7e6 * LBM * INCH**2
pf, lf, lr = 65 * INCH, 58 * INCH, 38 * INCH
d = pf - lf
A = np.zeros((8, 8)); B = np.zeros((8, 2))
A[0, 1] = 1; A[1, 0] = -kf / mf; A[2, 3] = 1; A[3, 2] = ka / m2; A[3, 6] = -ka * d / m2
A[4, 5] = 1; A[5, 4] = -kr / mr; A[6, 7] = 1; A[7, 2] = -ka * d / I; A[7, 6] = ka * d * d / I
B[1, 0] = 1 / mf; B[3, :] = -1 / m2; B[5, 1] = 1 / mr; B[7, 0] = -lf / I; B[7, 1] = lr / I
C = np.zeros((2, 8)); C[0, 2] = 1; C[0, 6] = -d; C[1, 6] = 1
ch = [2, 3, 6, 7]
T = np.arange(0, 10.0 + 5e-4, 1e-3)
x0 = np.zeros(8); x0[6] = 0.1


def peer(rho):
    Ac, Bc, Cc = A[np.ix_(ch, ch)], B[ch, :], C[:, ch]
    K4, _, _ = control.lqr(Ac, Bc, rho * Cc.T @ Cc, np.eye(2))
    K = np.zeros((2, 8)); K[:, ch] = K4
    sys_cl = control.ss(A - B @ K, np.zeros((8, 1)), np.vstack([C, -K]), np.zeros((4, 1)))
    r = control.initial_response(sys_cl, T, x0)
    y = np.asarray(r.outputs)
    return np.abs(y[2]).max(), np.abs(y[3]).max()


def whole_process(points, reps):
    """Wall time of `rideheight sweep --points N --json` to /dev/null: (best, median) of reps."""
    subprocess.run(["cargo", "build", "-q", "--release", "-p", "rideheight"], check=True, cwd=ROOT)
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    exe = os.path.join(target, "release", "rideheight")
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        subprocess.run([exe, "sweep", "--points", str(points), "--json", "--quiet"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        ts.append(time.perf_counter() - t)
    ts.sort()
    return ts[0], ts[len(ts) // 2]


def main():
    n = 100
    rhos = np.logspace(0, 9, n)
    peer(1e6)  # warm up
    t = time.perf_counter()
    for rho in rhos:
        peer(rho)
    tp_all = time.perf_counter() - t
    tp = tp_all / n
    ex = ["cargo", "run", "-q", "--release", "-p", "rideheight-study", "--example", "sweep_timing", "--", "200"]
    rust = json.loads(subprocess.run(ex, check=True, cwd=ROOT, capture_output=True, text=True).stdout)
    t1, tn = rust["per_rho_1_thread_s"], rust["per_rho_all_threads_s"]
    print(f"python-control {control.__version__}: lqr (4-state chassis) + initial_response (8 states, 10 s at 1 ms)")
    print(f"  per rho: {tp * 1e3:8.2f} ms  (mean of {n} rho)")
    print(f"rideheight sweep (design + 10 s at 1 ms + metrics), {rust['points']} rho:")
    print(f"  per rho, 1 thread : {t1 * 1e3:8.3f} ms   ratio {tp / t1:7.1f}x")
    print(f"  per rho, {rust['threads']} threads: {tn * 1e3:8.3f} ms   ratio {tp / tn:7.1f}x")
    best, med = whole_process(n, 11)
    print(f"whole process `rideheight sweep --points {n} --json` (wall, 11 runs) against python-control's")
    print(f"compute for the same {n} rho ({tp_all * 1e3:.1f} ms):")
    print(f"  best   {best * 1e3:8.2f} ms   ratio {tp_all / best:7.1f}x")
    print(f"  median {med * 1e3:8.2f} ms   ratio {tp_all / med:7.1f}x")


if __name__ == "__main__":
    sys.exit(main())
