"""The full car (four corners, roll) from Python: its design is the LQR of its named model
(checked against scipy), its results are the CLI's, and bad input is refused by name."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest
import scipy.linalg as sla

import rideheight as rh

from conftest import cli, rel

BRYSON = (2e-3, np.radians(0.1), np.radians(0.1), 1500.0)


@pytest.fixture(scope="module")
def full() -> rh.FullCarDesign:
    return rh.fullcar("builtin:march-83c-active-full", road="C", bryson=BRYSON)


def test_fullcar_design_is_the_lqr_of_its_model(full: rh.FullCarDesign) -> None:
    m = full.model
    assert {"CPDP", "pitch", "roll", "heave"} <= set(m.output_names)
    assert m.input_names == [n for n in m.input_names if n.startswith("F_")] and m.m == 4
    w = full.weights
    assert w["q"]["CPDP"] == pytest.approx(1 / 2e-3**2) and w["q"]["heave"] == 0.0
    assert w["r"] == pytest.approx(1 / 1500.0**2)
    q = np.array([w["q"][name] for name in m.output_names])
    assert not m.D.any()
    Q = m.C.T @ np.diag(q) @ m.C
    R = w["r"] * np.eye(m.m)
    # Tyre damping on the active car: a stabilizing solution exists, and scipy finds it.
    X = sla.solve_continuous_are(m.A, m.B, Q, R)
    K = np.linalg.solve(R, m.B.T @ X)
    assert rel(full.F1, K) < 1e-8
    assert np.max(np.real(full.closed_loop_poles)) < 0
    assert full.report is not None and full.report.kind == "stabilizing" and full.report.certified
    assert full.gain(m.input_names[0], m.state_names[0]) == full.F1[0, 0]
    kinds = {mode["kind"].split()[0] for mode in full.modes}
    assert {"heave", "pitch", "roll"} <= kinds
    assert full.F2.shape == (4, full.road_states + 2)
    # Same model through python-control, names kept.
    sys = m.to_control()
    assert list(sys.state_labels) == m.state_names and list(sys.output_labels) == m.output_names


def test_fullcar_results_are_the_cli_s(full: rh.FullCarDesign) -> None:
    pitch = full.value("rms_pitch")
    assert pitch is not None and 0 < pitch < np.radians(1.0)
    assert full["rms_pitch"] == pitch and full.quantities["rms_pitch"]["unit"] == "rad"
    exe = cli()
    if exe is None:
        pytest.skip("no rideheight binary built (cargo build -p rideheight)")
    out = subprocess.run(
        [exe, "fullcar", "--car", "builtin:march-83c-active-full", "--road", "C", "--bryson", "2 mm,0.1 deg,0.1 deg,1.5 kN", "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    ref = json.loads(out.stdout)
    ours = full.to_dict()
    assert ours["road"] == ref["analysis"]["road"]
    for a, b in zip(ours["quantities"], ref["analysis"]["quantities"], strict=True):
        assert a["name"] == b["name"] and a["unit"] == b["unit"]
        if b["value"] is None:
            assert a["value"] is None and a["unbounded_because"] == b["unbounded_because"]
        else:
            assert a["value"] == pytest.approx(b["value"], rel=1e-12), a["name"]
    gains = np.array([[g["gain"] for g in row["gains"]] for row in ref["F1"]])
    assert rel(full.F1, gains) < 1e-12


def test_fullcar_weights_by_name_and_bad_input() -> None:
    d = rh.fullcar("builtin:march-83c-full", road="A", q={"pitch": 1e6, "CPDP": 1e6}, r=2.0)
    assert d.weights["q"]["pitch"] == 1e6 and d.weights["q"]["roll"] == 0.0 and d.weights["r"] == 2.0
    assert d.report is not None and d.report.kind == "strong"  # the paper's undamped tyres
    with pytest.raises(rh.InputError, match="an output of the car: CPDP"):
        rh.fullcar(q={"yaw": 1.0})
    with pytest.raises(rh.InputError, match="builtin:march-83c-full or builtin:march-83c-active-full"):
        rh.fullcar("builtin:march-83c")
    with pytest.raises(rh.InputError, match="four acceptable RMS values"):
        rh.fullcar(bryson=[2e-3, 1e-3, 1e-3])
    with pytest.raises(rh.InputError, match="not both"):
        rh.fullcar(q={"pitch": 1.0}, bryson=BRYSON)
    with pytest.raises(rh.InputError, match="at least one output weight"):
        rh.fullcar(q={"pitch": 0.0})
    with pytest.raises(rh.InputError, match="r = -1"):
        rh.fullcar(q={"pitch": 1.0}, r=-1.0)
    with pytest.raises(rh.InputError):
        rh.fullcar(road="Z")
    with pytest.raises(rh.InputError, match="cannot read"):
        rh.fullcar("/nonexistent/car.toml")
