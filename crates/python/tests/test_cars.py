"""Cars, models with named signals, python-control round trips, and the studies."""

from __future__ import annotations

import json
from pathlib import Path

import control
import numpy as np
import pytest

import rideheight as rh

from conftest import rel


def test_builtin_cars_and_names() -> None:
    assert rh.Car.builtin_names() == ("march-83c", "march-83c-active")
    car = rh.Car.builtin()
    assert car == rh.Car.march_83c() == rh.Car.load("builtin:march-83c")
    assert repr(car) == 'Car.builtin("march-83c")'
    assert car.speed == pytest.approx(89.408)  # 200 mph
    assert car.d == pytest.approx(car.p_f - car.l_f)
    assert car.wheelbase == pytest.approx(car.l_f + car.l_r)
    active = rh.Car.builtin("march-83c-active")
    assert active != car and active.actuator_bandwidth == pytest.approx(2 * np.pi * 15)
    assert active.force_limit == (5000.0, 5000.0)
    assert "k_f" in car.show() and car.to_dict()["k_f"] == car.k_f
    with pytest.raises(rh.InputError, match="march-83c"):
        rh.Car.builtin("lotus-79")


def test_car_files(tmp_path: Path) -> None:
    car = rh.Car.builtin("march-83c-active")
    back = rh.Car.from_toml(car.to_toml())  # written in the paper's units, to 11 digits
    for key, value in car.to_dict().items():
        if isinstance(value, float):
            assert back.to_dict()[key] == pytest.approx(value, rel=1e-9), key
    f = tmp_path / "car.toml"
    f.write_text(car.to_toml().replace('k_f = "3500 lbf/in"', 'k_f = "58 in"'))
    with pytest.raises(rh.InputError, match="k_f") as e:
        rh.Car.load(f)
    assert "58 in" in str(e.value)
    with pytest.raises(rh.InputError, match="cannot read"):
        rh.Car.load(tmp_path / "missing.toml")
    f.write_text(car.to_toml())
    assert rh.design(str(f)).car == rh.Car.load(f)


def test_model_has_named_signals() -> None:
    model = rh.Car.builtin().model()
    assert model.state_names == [f"x{i}" for i in range(1, 9)]
    assert model.input_names == ["F_f", "F_r"]
    assert model.disturbance_names == ["w_f", "w_r"]
    assert model.output_names == ["CPDP", "pitch"]
    pitch = model.states[model.state_index("x7")]
    assert (pitch.name, pitch.unit) == ("x7", "rad") and "pitch" in pitch.description
    assert (model.n, model.m, model.p) == (8, 2, 2)
    assert model.A.shape == (8, 8) and model.D.shape == (2, 2) and not model.D.any()
    with pytest.raises(rh.InputError, match="x1, x2"):
        model.state_index("theta")
    lagged = rh.Car.builtin("march-83c-active").model()
    assert lagged.input_names == ["F_f_cmd", "F_r_cmd"] and lagged.n == 10
    assert lagged.E_rate.any()
    printed = rh.Car.builtin().model("printed")
    assert printed.A[1, 0] == -27000.0
    with pytest.raises(rh.InputError, match="derived"):
        rh.Car.builtin().model("rounded")  # type: ignore[arg-type]


def test_to_control_keeps_the_names() -> None:
    model = rh.Car.builtin().model()
    sys = model.to_control()
    assert isinstance(sys, control.StateSpace)
    assert list(sys.state_labels) == model.state_names
    assert list(sys.input_labels) == model.input_names
    assert list(sys.output_labels) == model.output_names
    assert np.array_equal(sys.A, model.A) and np.array_equal(sys.B, model.B)
    with_road = model.to_control(disturbances=True)
    assert list(with_road.input_labels) == ["F_f", "F_r", "w_f", "w_r"]
    assert np.array_equal(with_road.B[:, 2:], model.E)
    with pytest.raises(rh.InputError, match="E_rate"):
        rh.Car.builtin("march-83c-active").model().to_control(disturbances=True)


def test_design_is_the_lqr_of_the_model() -> None:
    d = rh.design(rho=1e6)
    m = d.model
    K, S, E = rh.lqr(m, 1e6 * m.C.T @ m.C, np.eye(2))
    assert np.array_equal(K, d.F1) and np.array_equal(S, d.P11)
    assert d.report is not None and d.report.kind == "strong"
    assert [mode.states for mode in d.unmoved_modes] == [("x1", "x2", "x5", "x6")] * 4
    assert K[:, [0, 1, 4, 5]].tolist() == [[0.0] * 4] * 2
    assert d.gain("F_f", "x7") == d.F1[0, 6]
    assert not d.F2.any()  # the road reaches only the tyres, which are left alone
    assert d.weights == {"q": [1e6, 1e6], "r": [1.0, 1.0]}
    b = rh.design(bryson=[2e-3, np.radians(0.1), 3e3])
    assert b.weights["q"][0] == pytest.approx(1 / 2e-3**2)
    with pytest.raises(rh.InputError, match="rho"):
        rh.design(rho=-1.0)
    with pytest.raises(rh.InputError, match="two output weights"):
        rh.design(q=[1.0])
    with pytest.raises(rh.InputError, match="input weight"):
        rh.design(r=[1.0, 0.0])
    with pytest.raises(rh.InputError, match="car must be"):
        rh.design(42)  # type: ignore[arg-type]


def test_round_trip_through_python_control_simulation() -> None:
    """car → control.StateSpace → python-control's simulation of the closed loop against
    rideheight's own simulation of the initial-pitch response."""
    d = rh.design(rho=1e6)
    plant = d.model.to_control()
    closed = control.ss(
        plant.A - plant.B @ d.F1,
        np.zeros((8, 1)),
        plant.C,
        np.zeros((2, 1)),
        states=plant.state_labels,
        outputs=plant.output_labels,
    )
    ours = rh.simulate(d, "initial-pitch", theta0=0.1, duration=2.0, step=1e-3)
    x0 = np.zeros(8)
    x0[d.model.state_index("x7")] = 0.1
    theirs = control.initial_response(closed, T=ours.t, X0=x0)
    for name in ("CPDP", "pitch"):
        y_them = np.asarray(theirs.outputs)[plant.output_labels.index(name)]
        assert rel(ours.output(name), y_them) < 1e-9, name
    assert rel(ours.x, np.asarray(theirs.states)) < 1e-9
    # And the forces u = −F1·x.
    assert rel(ours.u, -d.F1 @ np.asarray(theirs.states)) < 1e-9


def test_simulate_scenarios_and_limits() -> None:
    d = rh.design()
    r = d.simulate("road-sine", amplitude=0.01, frequency=2.0, duration=0.5)
    assert r.scenario == "road-sine-2Hz" and r.y.shape == (2, 501) and r.w.shape == (2, 501)
    assert r.disturbance("w_f")[0] == 0.0 and np.max(np.abs(r.w)) == pytest.approx(0.01, rel=1e-3)
    # The road never reaches the chassis on the paper's car.
    assert np.max(np.abs(r.y)) == 0.0 and np.max(np.abs(r.state("x1"))) > 0
    m = rh.simulate(d).metrics()
    assert m["pitch_settling"] > 0 and m["peak_front_force"] > 0
    nl = rh.simulate(rh.design("builtin:march-83c-active", rho=1e12), "road-bump", amplitude=0.03, nonlinear=True, duration=1.0)
    assert nl.limits is not None and set(nl.limits) >= {"time_saturated", "max_force"}
    prof = rh.simulate(d, "profile", profile=(np.linspace(0, 100, 101), np.zeros(101)), duration=1.0)
    assert prof.t.shape == (1001,)
    rnd = rh.simulate(d, "random-profile", road="iso:C", duration=0.2, seed=3)
    assert np.array_equal(rnd.w, rh.simulate(d, "random-profile", road="iso:C", duration=0.2, seed=3).w)
    with pytest.raises(rh.InputError, match="Nyquist"):
        rh.simulate(d, "road-sine", frequency=600.0)
    with pytest.raises(rh.InputError, match="at most 10000000 steps"):
        rh.simulate(d, duration=100.0, step=1e-6)
    with pytest.raises(rh.InputError, match="never padded"):
        rh.simulate(d, "profile", profile=([0.0, 10.0], [0.0, 0.0]), duration=1.0)
    with pytest.raises(rh.InputError, match="scenario"):
        rh.simulate(d, "banked-turn")  # type: ignore[arg-type]


def test_analyze() -> None:
    a = rh.analyze(road="iso:C")
    assert a["rms_cpdp"] == 0.0 and a["rms_pitch"] == 0.0  # the road never reaches the chassis
    q = a.quantities["rms_suspension_travel_front"]
    # The undamped tyres on white-noise road velocity: unbounded, and the reason given.
    assert q["value"] is None and q["unbounded_because"]
    active = rh.analyze("builtin:march-83c-active", road="iso:A", bryson=[2e-3, np.radians(0.1), 3e3])
    cpdp = active.value("rms_cpdp")
    assert cpdp is not None and cpdp > 0
    assert active.F1.shape == (2, 10)
    assert active.to_dict()["road"] == active.road
    mc = rh.analyze("builtin:march-83c-active", road="iso:A", bryson=[2e-3, np.radians(0.1), 3e3], monte_carlo=2, mc_duration=2.0)
    assert mc.monte_carlo is not None and mc.monte_carlo[0][0] == "rms_cpdp"
    with pytest.raises(rh.InputError, match="no quantity"):
        a.value("rms_speed")
    with pytest.raises(rh.InputError, match="road"):
        rh.analyze(road="cobbles")
    passive = rh.analyze("builtin:march-83c-active", road="iso:A", passive=True)
    assert passive.value("rms_actuator_force_front") == 0.0


def test_digital_lqg_and_export() -> None:
    dd = rh.digital(sample_period=2e-3, delay=1e-3)
    assert dd.aware_cost_ratio is not None and 1.0 < dd.aware_cost_ratio < 1.05
    assert dd.K.shape == (2, len(dd.states)) and dd.report.equation == "dare"
    assert [s.name for s in dd.states][-2:] == ["u_prev_f", "u_prev_r"]
    st = rh.delay_study(points=3, fractions=[0.0, 1.0], h_max=0.05)
    assert st["h"].shape == (6,) and set(st["naive_limits"]) == {0.0, 1.0}
    g = rh.lqg(sensors="lasers,gyro")
    assert [s.name for s in g.sensors] == ["laser_front", "laser_rear", "gyro"]
    assert g.Phi.shape[0] == g.K.shape[1] == g.L.shape[0] == len(g.states)
    an = g.analyze(duration=0.5)
    assert an["closed_loop_radius"] < 1.0 + 1e-9 and an["simulation"]["x"].shape[1] > 0
    files = g.export(force_limit=2000.0)
    assert set(files) == {"gains.rs", "gains.json", "gains.h", "rideheight_controller.c", "rideheight_controller.h"}
    gains = json.loads(files["gains.json"])
    assert np.array_equal(np.array(gains["k"], dtype=float), g.K)
    assert gains["sensors"][2]["name"] == "gyro" and gains["sample_period"] == 1e-3
    with pytest.raises(rh.InputError, match="cannot see"):
        rh.lqg(sensors="gyro")
    with pytest.raises(rh.InputError, match="sensors"):
        rh.lqg(sensors="sonar")
    with pytest.raises(rh.InputError, match="delay"):
        rh.digital(sample_period=1e-3, delay=2e-3)


def test_paper_study(tmp_path: Path) -> None:
    s = rh.paper_study(sweep_points=20)
    assert len(s.designs) == 4 and [d["rho"] for d in s.designs] == [1e0, 1e3, 1e6, 1e9]
    passed = sum(c["passed"] for c in s.claims)
    assert (passed, len(s.claims)) == (13, 14)
    assert s.sweep["rho"].shape == (20,) and s.sweep["F1"].shape == (20, 2, 8)
    d6 = s.designs[2]
    assert np.array_equal(d6["F1"], rh.design(rho=1e6).F1)
    assert isinstance(d6["initial"], rh.Response) and d6["initial"].t[-1] == pytest.approx(10.0)
    out = s.write_report(tmp_path / "paper")
    assert Path(out) == tmp_path / "paper" / "report.html" and Path(out).exists()
