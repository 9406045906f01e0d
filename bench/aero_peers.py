#!/usr/bin/env python3
"""Times a 10 s non-linear simulation of the built-in ground-effect car (`rideheight aero`)
against the same model in scipy's solve_ivp, in the same run, checks that the two agree, and
prints the ratio (issue 13's target: rideheight at least 100x faster).

Usage (from the repository root):
    python3 -m venv bench/.venv && bench/.venv/bin/pip install numpy scipy
    bench/.venv/bin/python bench/aero_peers.py

The model is written here again from the equations of crates/vehicle/src/aero/dynamics.rs
and floor.rs (module docs), not translated from the Rust: the half-car's unsprung masses on
their tyres, springs and dampers in parallel with first-order-lag actuators (commanded force
0: the passive car), bump stops, the floor's contact with the track, and the analytic floor's
downforce D = D_peak * 2x/(1+x^2), x = h_cp/h_c, split by the rake-dependent balance, plus the
wings, all scaled by (V/V_ref)^2, through the first-order aero lag tau = lag_factor * L / V.
The case: 70 m/s (attached flow, no contact, so that an adaptive integrator meets no switch),
from the trim with 1 mm of heave added, 10 s. rideheight: classical RK4 at a fixed 1 ms step
(crates/study/examples/aero_timing.rs, median of REPS runs). scipy: solve_ivp(RK45) with
rtol = 1e-6, atol = 1e-9 (m, m/s, rad, N), dense output at every millisecond; its time is the
median of PEER_REPS calls. Agreement: the largest difference of the c.p. ride height over the
run, relative to its initial perturbation (1 mm).
"""
import json, os, statistics, subprocess, sys, tempfile, time
import numpy as np
from scipy.integrate import solve_ivp

REPS = int(os.environ.get("REPS", "50"))
PEER_REPS = int(os.environ.get("PEER_REPS", "3"))

def cargo_example(*args):
    cmd = ["cargo", "run", "--quiet", "--release", "-p", "rideheight-study", "--example", "aero_timing", "--", *args]
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout

def model(d):
    c, f, V = d["car"], d["floor"], d["speed"]
    sigma = (c["air_density"] * V**2) / (f["reference"]["density"] * f["reference"]["speed"]**2)
    tau = f["lag_factor"] * f["floor_length"] / V
    wb = c["l_f"] + c["l_r"]
    bw = c["actuator_bandwidth"]
    lim = [s if s is not None else np.inf for s in c["stroke_limit"]]
    h0f, h0r = c["static_ride_height"]
    def downforce(hf, hr):
        hcp = (f["p_r"] * hf + f["p_f"] * hr) / (f["p_f"] + f["p_r"])
        x = hcp / f["critical_height"]
        s = 2 * x / (1 + x * x) if x >= 0 else 2 * x
        D = f["peak_downforce"] * s
        share = (f["p_r"] + f["cp_shift"] * (hr - hf - f["reference_rake"])) / (f["p_f"] + f["p_r"])
        return sigma * (share * D + f["wing_front"]), sigma * ((1 - share) * D + f["wing_rear"])
    def bump(s, L):
        if s > L: return -c["bump_stop_stiffness"] * (s - L)
        if s < -L: return -c["bump_stop_stiffness"] * (s + L)
        return 0.0
    def rhs(t, y):
        zf, vf, z, vz, zr, vr, th, om, Df, Dr, Ff, Fr = y
        # ride heights and strokes (front: nose up raises the front axle)
        yf, yr = z + c["l_f"] * th, z - c["l_r"] * th
        vyf, vyr = vz + c["l_f"] * om, vz - c["l_r"] * om
        sf, sr = zf - yf, zr - yr
        Pf = Ff - c["k_sf"] * sf - c["c_sf"] * (vf - vyf) + bump(sf, lim[0])
        Pr = Fr - c["k_sr"] * sr - c["c_sr"] * (vr - vyr) + bump(sr, lim[1])
        hf, hr = h0f + yf, h0r + yr
        Gf = c["floor_contact_stiffness"] * -hf + c["floor_contact_damping"] * max(-vyf, 0) if hf < 0 else 0.0
        Gr = c["floor_contact_stiffness"] * -hr + c["floor_contact_damping"] * max(-vyr, 0) if hr < 0 else 0.0
        qf, qr = downforce(hf, hr)
        return [vf, (-c["k_f"] * zf - c["c_tf"] * vf + Pf) / c["m_f"],
                vz, (-(Pf + Pr) - (Df + Dr) + Gf + Gr) / c["m_2"],
                vr, (-c["k_r"] * zr - c["c_tr"] * vr + Pr) / c["m_r"],
                om, (-c["l_f"] * Pf + c["l_r"] * Pr - c["l_f"] * Df + c["l_r"] * Dr + c["l_f"] * Gf - c["l_r"] * Gr) / c["I"],
                (qf - Df) / tau, (qr - Dr) / tau, -bw * Ff, -bw * Fr]
    return rhs

def main():
    with tempfile.TemporaryDirectory() as tmp:
        dump = os.path.join(tmp, "aero.json")
        cargo_example("--dump", dump)
        d = json.load(open(dump))
    rhs = model(d)
    n, h = d["steps"], d["step"]
    t_eval = h * np.arange(1, n + 1)
    c, f = d["car"], d["floor"]
    def run():
        return solve_ivp(rhs, (0, n * h), d["x0"], method="RK45", rtol=1e-6, atol=1e-9, t_eval=t_eval)
    times = []
    for _ in range(PEER_REPS):
        t0 = time.perf_counter(); sol = run(); times.append(time.perf_counter() - t0)
    y = sol.y
    hf = c["static_ride_height"][0] + y[2] + c["l_f"] * y[6]
    hr = c["static_ride_height"][1] + y[2] - c["l_r"] * y[6]
    hcp = (f["p_r"] * hf + f["p_f"] * hr) / (f["p_f"] + f["p_r"])
    diff = np.max(np.abs(hcp - np.array(d["h_cp"]))) / 1e-3
    rust = json.loads(cargo_example(str(REPS)))
    peer = statistics.median(times)
    print(json.dumps({
        "case": f"built-in ground-effect car, {d['speed']} m/s, 10 s, passive, 1 mm heave kick",
        "rideheight_rk4_1ms_median_s": rust["median_s"],
        "scipy_solve_ivp_rk45_median_s": peer,
        "scipy_rhs_evaluations": int(sol.nfev),
        "ratio": peer / rust["median_s"],
        "max_difference_h_cp_relative_to_kick": diff,
    }, indent=2))
    if diff > 1e-3:
        sys.exit(f"the two models disagree: {diff:.2e} of the kick")

if __name__ == "__main__":
    main()
