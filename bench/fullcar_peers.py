#!/usr/bin/env python3
"""Times the full car's design plus its stationary analysis in rideheight against the same
computation in python-control and scipy, in the same run, checks that they agree, and prints the
ratios (issue 12's speed target: at least 20x).

Usage (from the repository root):
    python3 -m venv bench/.venv && bench/.venv/bin/pip install numpy scipy control
    CLOCK=cpu bench/.venv/bin/python bench/fullcar_peers.py

The case is the default `rideheight fullcar`: the built-in march-83c-active-full (it has tyre
damping, which the peers need: with undamped tyres the wheel-hop modes sit on the imaginary axis
and neither SLICOT nor scipy's CARE designs), ISO class C at the car's speed on four wheel tracks,
the rear on the front's tracks through Pade order 6, Bryson's rule on 2 mm CPDP, 0.1 deg pitch,
0.1 deg roll and 1.5 kN per corner. `cargo run --release -p rideheight-study --example
fullcar_timing -- --dump FILE` writes its matrices (18 car states: 14 mechanical and 4
actuator-lag; 16 road states; 2 acceleration states), and the same example times rideheight
(`study::fullcar::design` then `analyze`, in process, median of REPS calls after a warm-up).

rideheight's design is the CARE for F1 on the 18-state car and the Sylvester equation (28) for F2
on the road and accelerations' disturbance model; its analysis forms the closed loop with the
road's states (34 states), solves one Lyapunov equation, takes the RMS value of 23 named
quantities (outputs, commanded forces, strokes, tyre spring loads) and names the closed-loop modes
by their participation factors (right and left eigenvectors).

The peers do the same work their usual way: the LQR of the augmented 36-state system
[[A, E_eff], [0, A_d]], B = [B; 0], Q = blkdiag(C^T Q_y C, 0) (E_eff = E W + E_rate W A_d), whose
gain is [F1, F2] at once; then the closed loop with the road, its stationary covariance by a
Lyapunov equation and the same 23 RMS values; and, for the comparison with `analyze`, the
closed-loop eigenvalues with right and left eigenvectors (scipy.linalg.eig) and the participation
factors summed per part of the car. Peers: python-control's control.lqr and control.lyap with
method="slycot" (SLICOT SB02MD and SB03MD; only where slycot is installed, as the venv of
bench/riccati_peers.py has it: `pip install slycot`) and with method="scipy", and scipy directly
(solve_continuous_are and the gain, solve_continuous_lyapunov). Times include forming the
matrices on both sides. SLICOT's SB02MD, the fastest peer, returns a wrong solution of this
36-state CARE without a warning (relative residual ~1.6e-3, F1 off by ~18 %; on the 18-state car
alone F1 is off by ~1e-3): the script says so and times it anyway.

The machine is shared, and other work only ever adds time: ROUNDS rounds (default 5), each timing
rideheight (the example, REPS calls) and then the peers (PEER_REPS calls each); for each the
smallest per-round median is reported, their ratio, and the [min, max] of the per-round ratios.
CLOCK=cpu times both sides by their thread's CPU time and pins OpenBLAS to one thread (rideheight
uses one); otherwise the wall clock, with OPENBLAS_NUM_THREADS as the environment sets it.

Agreement: the peers' F1, F2 against rideheight's (relative Frobenius difference) and the largest
relative difference of the 23 RMS values; and the same once more with three steps of iterative
refinement of the peers' Lyapunov solutions (untimed), which shows where a difference comes from
(the covariance of the 34-state loop spans ~24 decades, and the strokes are small differences of
its entries: a plain float64 Lyapunov solve leaves ~1e-6 in them, rideheight's refined one does
not).
"""
import json, os, subprocess, sys, tempfile, time

CPU = os.environ.get("CLOCK") == "cpu"
if CPU:
    os.environ["OPENBLAS_NUM_THREADS"] = "1"  # before numpy loads OpenBLAS
import numpy as np  # noqa: E402
import scipy, scipy.linalg as sl  # noqa: E402
import control  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EX = ["cargo", "run", "-q", "--release", "-p", "rideheight-study", "--example", "fullcar_timing", "--"]
ROUNDS = int(os.environ.get("ROUNDS", "5"))
REPS = int(os.environ.get("REPS", "200"))
PEER_REPS = int(os.environ.get("PEER_REPS", "40"))


def load(path):
    v = json.load(open(path))
    c = {k: np.array(v[k], dtype=float) for k in ["A", "B", "E", "E_rate", "C", "A_r", "G_r", "W", "R", "strokes", "F1", "F2"]}
    for k in ["q", "r", "k_t"]:
        c[k] = np.array(v[k], dtype=float)
    c["accel_pole"] = v["accel_pole"]
    c["states"] = v["states"]
    c["rms_names"] = [n for n, _ in v["rms"]]
    c["rms"] = np.array([np.nan if x is None else x for _, x in v["rms"]])
    c["car"], c["road"] = v["car"], v["road"]
    return c


def part_of(name):
    """As study::fullcar::part_of."""
    if name.startswith("zu_") or name.startswith("vu_"):
        return "wheel hop " + name[3:]
    for dof in ["heave", "pitch", "roll"]:
        if name in (dof, dof + "_rate"):
            return dof
    return "actuator" if name.startswith("x") else "road"


def computation(c, lqr, lyap, modes):
    """The design, the stationary RMS values and (modes) the named closed-loop modes."""
    A, B, E, Er, C, Ar, Gr, W, Rr = (c[k] for k in ["A", "B", "E", "E_rate", "C", "A_r", "G_r", "W", "R"])
    n, m = B.shape
    nr = Ar.shape[0]
    # The disturbance model: road states, then a_x and a_y (first-order, pole accel_pole).
    Ad = np.zeros((nr + 2, nr + 2))
    Ad[:nr, :nr] = Ar
    Ad[nr, nr] = Ad[nr + 1, nr + 1] = -c["accel_pole"]
    Wout = np.zeros((6, nr + 2))
    Wout[:4, :nr] = Rr
    Wout[4, nr] = Wout[5, nr + 1] = 1.0
    nd = nr + 2
    Eeff = E @ Wout + Er @ Wout @ Ad
    Aa = np.block([[A, Eeff], [np.zeros((nd, n)), Ad]])
    Ba = np.vstack([B, np.zeros((nd, m))])
    Qa = np.zeros((n + nd, n + nd))
    Qa[:n, :n] = C.T @ (c["q"][:, None] * C)
    K, X = lqr(Aa, Ba, Qa, np.diag(c["r"]))
    F1, F2 = K[:, :n], K[:, n:]
    F2r = F2[:, :nr]
    # The closed loop with the road's states.
    Ew, Erw = E[:, :4], Er[:, :4]
    Acl = A - B @ F1
    Az = np.block([[Acl, Ew @ Rr + Erw @ Rr @ Ar - B @ F2r], [np.zeros((nr, n)), Ar]])
    G = np.vstack([Erw @ Rr @ Gr, Gr])
    Qn = G @ W @ G.T
    P = lyap(Az, 0.5 * (Qn + Qn.T))
    nz = n + nr
    rows = [np.hstack([C, np.zeros((C.shape[0], nr))]), -np.hstack([F1, F2r])]
    S = np.zeros((4, nz))
    S[:, : c["strokes"].shape[1]] = c["strokes"]
    T = np.zeros((4, nz))
    for i in range(4):
        T[i, 2 * i] = -c["k_t"][i]
        T[i, n:] = Rr[i] * c["k_t"][i]
    M = np.vstack(rows + [S, T])
    rms = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", M, P, M), 0.0))
    out = {"F1": F1, "F2": F2, "rms": rms, "care": (Aa, Ba, Qa, np.diag(c["r"]), X)}
    if modes:
        lam, wl, vr = sl.eig(Acl, left=True, right=True)
        parts = [part_of(s) for s in c["states"]]
        names = sorted(set(parts))
        idx = np.array([names.index(p) for p in parts])
        named = []
        for k in np.nonzero(lam.imag >= 0)[0]:
            pf = np.abs(wl[:, k].conj() * vr[:, k])
            per = np.bincount(idx, weights=pf, minlength=len(names))
            per /= max(per.max(), np.finfo(float).tiny)
            named.append((lam[k], [names[j] for j in np.argsort(-per) if per[j] >= 0.2]))
        out["modes"] = named
    return out


def pc(method):
    """python-control's lqr and lyap with `method` ("slycot": SLICOT SB02MD/SB03MD; "scipy")."""
    return (lambda A, B, Q, R: control.lqr(A, B, Q, R, method=method)[:2],
            lambda A, Q: control.lyap(A, Q, method=method))


def sp_lqr(A, B, Q, R):
    X = sl.solve_continuous_are(A, B, Q, R)
    return np.linalg.solve(R, B.T @ X), X


def sp_lyap(A, Q):
    return sl.solve_continuous_lyapunov(A, -Q)


PEERS = [("pc (scipy)", *pc("scipy")), ("scipy", sp_lqr, sp_lyap)]
try:
    import slycot  # noqa: F401

    PEERS.insert(0, ("pc (SLICOT)", *pc("slycot")))
except ImportError:
    pass


def refined(lyap):
    """`lyap` followed by three steps of iterative refinement on the float64 residual (untimed:
    only to show where a difference of the RMS values comes from)."""

    def solve(A, Q):
        X = lyap(A, Q)
        for _ in range(3):
            res = A @ X + X @ A.T + Q
            X = X + lyap(A, 0.5 * (res + res.T))
        return X

    return solve


def median_time(fn, k):
    clock = time.thread_time if CPU else time.perf_counter
    ts = []
    for _ in range(k):
        t = clock()
        fn()
        ts.append(clock() - t)
    ts.sort()
    return ts[len(ts) // 2]


def care_residual(A, B, Q, R, X):
    """||Res(X)||_F / sum of the terms' norms, as bench/riccati_peers.py."""
    t = [A.T @ X, X @ A, X @ B @ np.linalg.solve(R, B.T @ X), Q]
    return np.linalg.norm(t[0] + t[1] - t[2] + t[3]) / sum(np.linalg.norm(x) for x in t)


def rel(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


def fmt_t(t):
    return f"{t * 1e6:8.1f} us" if t < 1e-3 else f"{t * 1e3:8.3f} ms"


def main():
    subprocess.run(["cargo", "build", "-q", "--release", "-p", "rideheight-study", "--example", "fullcar_timing"],
                   check=True, cwd=ROOT)
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "fullcar.json")
        subprocess.run(EX + ["--dump", path], check=True, cwd=ROOT)
        c = load(path)
    n, nr = c["A"].shape[0], c["A_r"].shape[0]
    print(f"{c['car']}: {n} car states, {nr} road states, 2 acceleration states; {c['road']}")
    print(f"python-control {control.__version__}, scipy {scipy.__version__}, numpy {np.__version__}; "
          f"clock {'thread CPU (OpenBLAS 1 thread)' if CPU else 'wall'}; {ROUNDS} rounds, "
          f"rideheight {REPS} calls, peers {PEER_REPS} calls per round")

    print("\nagreement with rideheight (relative Frobenius difference of F1, F2; largest relative RMS difference):")
    worst, worst_refined = {}, {}
    for name, lqr, lyap in PEERS:
        for ly in [lyap, refined(lyap)]:
            r = computation(c, lqr, ly, modes=True)
            d = np.abs(r["rms"] - c["rms"]) / np.abs(c["rms"])
            i = int(np.argmax(d))
            (worst if ly is lyap else worst_refined)[name] = d[i]
            label = name if ly is lyap else name + " + refined Lyapunov"
            print(f"  {label:33s} F1 {rel(r['F1'], c['F1']):.1e}  F2 {rel(r['F2'], c['F2']):.1e}  "
                  f"RMS {d[i]:.1e} (largest at {c['rms_names'][i]}); {len(r['modes'])} modes")
        print(f"  {'':33s} relative residual of its 36-state CARE: {care_residual(*r['care']):.1e}")
    good = [p[0] for p in PEERS if worst_refined[p[0]] < 1e-6]
    bad = [p[0] for p in PEERS if p[0] not in good]
    print(f"  {', '.join(good)}: RMS values agree with rideheight's to {max(worst[p] for p in good):.1e} "
          f"relative, to {max(worst_refined[p] for p in good):.1e} with\n    three steps of iterative "
          "refinement of the Lyapunov solution (untimed): the difference is the peers' plain float64 "
          "Lyapunov solve")
    for p in bad:
        print(f"  {p}: WRONG, its CARE solution is inaccurate (residual above) and its RMS values are off by "
              f"up to {worst[p]:.1e}; timed anyway")

    env = dict(os.environ)
    cases = [("design + stationary RMS + named modes", "design_analyze_s", True),
             ("design + stationary RMS", "design_stationary_s", False)]
    rh = {k: [] for _, k, _ in cases}
    rh["design_s"], rh["modes_s"] = [], []
    peer = {(p[0], k): [] for p in PEERS for _, k, _ in cases}
    for _ in range(ROUNDS):
        out = json.loads(subprocess.run(EX + [str(REPS), "1"], check=True, cwd=ROOT, env=env,
                                        capture_output=True, text=True).stdout)
        for k in rh:
            rh[k].append(out[k][0])
        for name, lqr, lyap in PEERS:
            for _, k, modes in cases:
                peer[(name, k)].append(median_time(lambda: computation(c, lqr, lyap, modes), PEER_REPS))

    print("\ntimes per computation (smallest per-round median) and ratio peer / rideheight "
          "[min, max of the per-round ratios]:")
    for title, k, _ in cases:
        t_rh = min(rh[k])
        print(f"  {title}:")
        print(f"    {'rideheight':15s} {fmt_t(t_rh)}")
        for name, _, _ in PEERS:
            ts = peer[(name, k)]
            ratios = [p / r for p, r in zip(ts, rh[k])]
            print(f"    {name:15s} {fmt_t(min(ts))}   ratio {min(ts) / t_rh:6.1f}x  "
                  f"[{min(ratios):.1f}, {max(ratios):.1f}]")
    print(f"  rideheight's parts: design (CARE + Sylvester) {fmt_t(min(rh['design_s']))}, "
          f"named modes {fmt_t(min(rh['modes_s']))}")


if __name__ == "__main__":
    sys.exit(main())
