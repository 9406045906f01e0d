#!/usr/bin/env python3
"""The paper's regulator from Python: design the March 83C at rho = 1e6 (Metz & Maddock
1986), simulate the initial-pitch response, plot it with matplotlib, and show python-control
refusing the same problem.

    python examples/python/paper_car.py [OUT.png] [--force]

OUT.png defaults to paper_car_pitch.png in the current directory; an existing file is left
alone unless --force. Needs the rideheight package (README, "Python"); python-control and
matplotlib are optional: without them the script says what it skipped.
"""

from __future__ import annotations

import sys
from pathlib import Path
from types import ModuleType

import numpy as np

import rideheight as rh


def main(argv: list[str]) -> int:
    force = "--force" in argv
    args = [a for a in argv if a != "--force"]
    out = Path(args[0]) if args else Path("paper_car_pitch.png")
    plt: ModuleType | None
    try:
        import matplotlib

        matplotlib.use("Agg")
        from matplotlib import pyplot as plt
    except ImportError:
        plt = None
    if plt is not None and out.exists() and not force:
        print(f"{out} exists and was left alone: pass another name, or --force to replace it", file=sys.stderr)
        return 2

    # The design: output weights rho on CPDP and pitch, unit input weights (the paper's Q, R).
    d = rh.design("builtin:march-83c", rho=1e6)
    print(f"F1 (N per state unit) on {d.model.state_names}:")
    print(np.array2string(d.F1, precision=4, max_line_width=120))
    rep = d.report
    assert rep is not None
    print(f"Riccati solution: {rep.kind}, certified={rep.certified}, relative residual {rep.relative_residual:.1e}")
    for mode in rep.boundary_modes:
        print(f"  left alone: {mode.eigenvalue:.4g} rad/s ({mode.frequency_hz:.2f} Hz) in {', '.join(mode.states)}: {mode.reason}")
    print("closed-loop poles:", ", ".join(f"{p:.4g}" for p in d.closed_loop_poles))

    # The same LQR in python-control.
    m = d.model
    Q = 1e6 * m.C.T @ m.C
    R = np.eye(m.m)
    try:
        import control
    except ImportError:
        print("python-control is not installed (pip install control): comparison skipped")
    else:
        try:
            import slycot  # noqa: F401

            method = "slycot"
        except ImportError:
            method = "scipy"
        try:
            K, S, E = control.lqr(m.to_control(), Q, R, method=method)
        except Exception as e:  # python-control raises its own and slycot's error types
            print(f"python-control lqr (method={method}) refuses: {type(e).__name__}: {' '.join(str(e).split())}")
        else:
            print(
                f"python-control lqr (method={method}) returns a closed loop with max Re(pole) = "
                f"{np.max(np.real(E)):.2e} and no word that it is not stabilizing"
            )

    # The response to an initial pitch of 0.1 rad, 10 s at 1 ms (the paper's figure 8).
    r = d.simulate("initial-pitch", theta0=0.1, duration=10.0, step=1e-3)
    metrics = r.metrics()
    print(f"pitch settles (2 %) in {metrics['pitch_settling']:.3f} s; peak front force {metrics['peak_front_force']:.0f} N")
    if plt is None:
        print("matplotlib is not installed (pip install matplotlib): no plot written")
        return 0
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    ax1.plot(r.t, np.degrees(r.output("pitch")))
    ax1.set_ylabel("pitch (deg)")
    ax1.set_title("March 83C, rho = 1e6: initial pitch 0.1 rad")
    for name in m.input_names:
        ax2.plot(r.t, r.input(name) / 1e3, label=name)
    ax2.set_ylabel("actuator force (kN)")
    ax2.set_xlabel("t (s)")
    ax2.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    print(f"plot: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
