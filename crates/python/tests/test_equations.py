"""The matrix equations against numpy, scipy and python-control where they succeed, and on
the paper's half-car, where they do not, against the 60-digit reference."""

from __future__ import annotations

import json
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import control
import numpy as np
import pytest
import scipy.linalg as sla

import rideheight as rh

from conftest import cli, have_slycot, rel, random_system

SIZES = [(1, 1), (2, 1), (4, 2), (6, 3)]


def srt(e: Any) -> Any:
    """Eigenvalues in a canonical order."""
    return np.sort_complex(np.asarray(e, dtype=np.complex128))


def care_residual(A: Any, B: Any, Q: Any, R: Any, X: Any) -> float:
    res = A.T @ X + X @ A - X @ B @ np.linalg.solve(R, B.T @ X) + Q
    terms = 2 * np.linalg.norm(A.T @ X) + np.linalg.norm(X @ B @ np.linalg.solve(R, B.T @ X))
    return float(np.linalg.norm(res) / (terms + np.linalg.norm(Q)))


@pytest.mark.parametrize("n,m", SIZES)
def test_care_against_scipy_and_python_control(n: int, m: int) -> None:
    rng = np.random.default_rng(100 + n)
    A, B, Q, R = random_system(rng, n, m)
    X, L, G = rh.care(A, B, Q, R)
    Xs = sla.solve_continuous_are(A, B, Q, R)
    assert rel(X, Xs) < 1e-9
    Xc, Lc, Gc = control.care(A, B, Q, R)
    assert rel(X, Xc) < 1e-9
    assert rel(G, Gc) < 1e-9
    assert rel(srt(L), srt(np.linalg.eigvals(A - B @ Gc))) < 1e-9
    assert rel(G, np.linalg.solve(R, B.T @ X)) < 1e-12
    assert care_residual(A, B, Q, R, X) < 1e-13
    assert np.all(L.real < 0)


@pytest.mark.parametrize("n,m", SIZES)
def test_care_with_cross_term(n: int, m: int) -> None:
    rng = np.random.default_rng(200 + n)
    A, B, Q, R = random_system(rng, n, m)
    N = 0.1 * rng.standard_normal((n, m))
    X, L, G = rh.care(A, B, Q, R, N)
    Xs = sla.solve_continuous_are(A, B, Q, R, s=N)
    assert rel(X, Xs) < 1e-9
    assert rel(G, np.linalg.solve(R, B.T @ X + N.T)) < 1e-12


@pytest.mark.parametrize("n,m", SIZES)
def test_dare_against_scipy_and_python_control(n: int, m: int) -> None:
    rng = np.random.default_rng(300 + n)
    A, B, Q, R = random_system(rng, n, m)
    A = A / (1.0 + np.max(np.abs(np.linalg.eigvals(A))))  # any A works; keep it moderate
    X, L, G = rh.dare(A, B, Q, R)
    Xs = sla.solve_discrete_are(A, B, Q, R)
    assert rel(X, Xs) < 1e-9
    Xc, Lc, Gc = control.dare(A, B, Q, R)
    assert rel(X, Xc) < 1e-9
    assert rel(G, Gc) < 1e-9
    assert rel(G, np.linalg.solve(R + B.T @ X @ B, B.T @ X @ A)) < 1e-12
    assert np.all(np.abs(L) < 1)


def test_dare_with_singular_r() -> None:
    # DAREX 1.1's kind: R = 0 is fine where R + BᵀXB is invertible.
    A = np.array([[4.0, 3.0], [-4.5, -3.5]])
    B = np.array([[1.0], [-1.0]])
    Q = np.array([[9.0, 6.0], [6.0, 4.0]])
    X, L, G = rh.dare(A, B, Q, np.zeros((1, 1)))
    res = A.T @ X @ A - X - A.T @ X @ B @ np.linalg.solve(B.T @ X @ B, B.T @ X @ A) + Q
    assert np.linalg.norm(res) < 1e-12 * np.linalg.norm(X)
    assert np.all(np.abs(L) < 1)


@pytest.mark.parametrize("n,m", SIZES)
def test_lqr_and_dlqr_follow_python_control(n: int, m: int) -> None:
    rng = np.random.default_rng(400 + n)
    A, B, Q, R = random_system(rng, n, m)
    N = 0.05 * rng.standard_normal((n, m))
    for ours, theirs in ((rh.lqr, control.lqr), (rh.dlqr, control.dlqr)):
        a = A if ours is rh.lqr else A / (1 + np.max(np.abs(np.linalg.eigvals(A))))
        K, S, E = ours(a, B, Q, R, N)
        Kc, Sc, Ec = theirs(a, B, Q, R, N)
        assert rel(K, Kc) < 1e-9
        assert rel(S, Sc) < 1e-9
        assert rel(srt(E), srt(np.linalg.eigvals(a - B @ Kc))) < 1e-9
        # The system form, and keyword N.
        sys = control.ss(a, B, np.eye(n), np.zeros((n, m)), dt=0 if ours is rh.lqr else True)
        K2, S2, E2 = ours(sys, Q, R, N=N)
        assert np.array_equal(K2, K) and np.array_equal(S2, S)


def test_lqr_defaults_r_to_identity_and_accepts_scalars() -> None:
    K, S, E = rh.lqr([[0.0]], [[1.0]], 1.0)
    assert K[0, 0] == pytest.approx(1.0, rel=1e-15)
    assert S[0, 0] == pytest.approx(1.0, rel=1e-15)
    assert E[0] == pytest.approx(-1.0, rel=1e-15)


@pytest.mark.parametrize("n", [1, 2, 5])
def test_lyap_dlyap_against_scipy_and_python_control(n: int) -> None:
    rng = np.random.default_rng(500 + n)
    A = rng.standard_normal((n, n)) - 3 * n * np.eye(n)
    C = rng.standard_normal((n, n))
    Q = C @ C.T
    X, rep = rh.lyap(A, Q, full_output=True)
    assert rel(X, sla.solve_continuous_lyapunov(A, -Q)) < 1e-12
    assert rel(X, control.lyap(A, Q)) < 1e-12
    assert np.array_equal(X, X.T)
    assert rep.equation == "lyap" and rep.relative_residual < 1e-14 and rep.eigenvalue_gap > 0
    Ad = A / (1.0 + np.max(np.abs(np.linalg.eigvals(A))))
    Xd = rh.dlyap(Ad, Q)
    assert rel(Xd, sla.solve_discrete_lyapunov(Ad, Q)) < 1e-12
    assert rel(Xd, control.dlyap(Ad, Q)) < 1e-12
    # lyap with C is python-control's Sylvester form A X + X Q + C = 0.
    Bs = rng.standard_normal((n + 1, n + 1)) - 3 * n * np.eye(n + 1)
    Cs = rng.standard_normal((n, n + 1))
    assert rel(rh.lyap(A, Bs, Cs), control.lyap(A, Bs, Cs)) < 1e-12


@pytest.mark.parametrize("m,n", [(1, 1), (2, 3), (5, 4)])
def test_sylvester_against_scipy(m: int, n: int) -> None:
    rng = np.random.default_rng(600 + m)
    A = rng.standard_normal((m, m)) + 3 * np.eye(m)
    B = rng.standard_normal((n, n)) + 3 * np.eye(n)
    C = rng.standard_normal((m, n))
    X, rep = rh.sylvester(A, B, C, full_output=True)
    assert rel(X, sla.solve_sylvester(A, B, C)) < 1e-12
    assert rel(A @ X + X @ B, C) < 1e-13
    assert rep.equation == "sylvester"
    assert rep.to_dict() == {
        "equation": "sylvester",
        "relative_residual": rep.relative_residual,
        "eigenvalue_gap": rep.eigenvalue_gap,
    }


# ------------------------------------------------------------------ the paper's half-car


def test_halfcar_strong_solution_against_the_60_digit_reference(halfcar: dict[str, Any]) -> None:
    A, B, Q, R, Xref = (halfcar[k] for k in ("A", "B", "Q", "R", "X_ref"))
    sol = rh.care(A, B, Q, R)
    X, L, G = sol
    assert rel(X, Xref) < 1e-12
    Kref = np.linalg.solve(R, B.T @ Xref)
    assert rel(G, Kref) < 1e-10
    # Exactly zero gain on the tyre states x1, x2, x5, x6.
    assert np.all(G[:, [0, 1, 4, 5]] == 0.0)
    rep = sol.report
    assert rep.kind == "strong" and rep.certified and sol.certified
    assert not rep.closed_loop_asymptotically_stable
    names = {m.states for m in rep.boundary_modes}
    assert names == {("x1", "x2", "x5", "x6")}
    for m in rep.boundary_modes:
        assert m.reason == "unseen-by-cost"
        assert m.re == 0.0 and abs(abs(m.im) - 164.56) < 0.01
        assert m.frequency_hz == pytest.approx(26.19, abs=0.01)
    # With names from a model.
    named = rh.care(A, B, Q, R, state_names=[f"s{i}" for i in range(8)])
    assert named.report.boundary_modes[0].states == ("s0", "s1", "s4", "s5")


def test_halfcar_where_the_peers_fail(halfcar: dict[str, Any]) -> None:
    """python-control with SLICOT refuses the problem; python-control and scipy without it
    either refuse it too (scipy 1.17's ordqz: "too far from generalized Schur form") or, in
    earlier releases, return a closed loop on the imaginary axis with no word about it. Neither
    gives the stabilizing solution. rideheight returns the 60-digit reference's solution with
    the modes named."""
    A, B, Q, R, Xref = (halfcar[k] for k in ("A", "B", "Q", "R", "X_ref"))
    if have_slycot():
        with pytest.raises(Exception, match="(?i)cannot be appropriately ordered"):
            control.care(A, B, Q, R, method="slycot")
        with pytest.raises(Exception, match="(?i)cannot be appropriately ordered"):
            control.lqr(A, B, Q, R, method="slycot")

    def scipy_paths() -> list[Any]:
        Kc, Sc, Ec = control.lqr(A, B, Q, R, method="scipy")
        Xs = sla.solve_continuous_are(A, B, Q, R)
        return [Ec, np.linalg.eigvals(A - B @ np.linalg.solve(R, B.T @ Xs))]

    try:
        loops = scipy_paths()
    except ValueError as e:
        # Refused: the reordering of the Hamiltonian pencil cannot be done.
        assert "ill-conditioned" in str(e) or "Schur" in str(e), str(e)
    else:
        for L in loops:
            # Not stabilizing (the tyre modes at ±164.6i stay where they are), and nothing says so.
            assert np.max(np.real(L)) > -1e-6
            assert np.min(np.abs(np.abs(np.imag(L)) - 164.56)) < 0.01
    K, S, E = rh.lqr(A, B, Q, R)
    assert rel(S, Xref) < 1e-12
    assert max(np.real(E)) == 0.0  # the tyre modes exactly on the axis, with exactly zero gain


def test_report_fields_match_the_cli(halfcar: dict[str, Any]) -> None:
    A, B, Q, R = (halfcar[k] for k in ("A", "B", "Q", "R"))
    rep = rh.care(A, B, Q, R).report
    d = rep.to_dict()
    for key in (
        "kind",
        "path",
        "method",
        "relative_residual",
        "iterate_residual",
        "condition_estimate",
        "forward_error_estimate",
        "closed_loop_asymptotically_stable",
        "stability_margin",
        "margin_uncertainty",
        "stabilizing_certified",
        "margin_resolved",
        "unmoved_modes",
        "boundary_modes",
        "mirrored_modes",
        "solved_order",
        "refinement_steps",
        "residual_history",
        "statement",
    ):
        assert key in d, key
    assert d["kind"] == rep.kind == "strong"
    assert rep.path in ("hamiltonian", "extended-pencil", "doubling", "newton-from-stabilizing-start")
    assert 0 < rep.relative_residual <= max(1e-12, 1e3 * 8 * np.finfo(float).eps)
    assert rep.forward_error_estimate is not None and rep.forward_error_estimate < 1e-2
    assert rep.condition_estimate is not None and rep.condition_estimate > 1
    assert rep.solved_order == 4
    assert rep.margin_resolved
    assert len(rep.residual_history) == rep.refinement_steps + 1
    assert "strong solution" in rep.statement and str(rep) == rep.statement
    assert "kind='strong'" in repr(rep)
    exe = cli()
    if exe is None:
        pytest.skip("no rideheight binary built (cargo build -p rideheight)")
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "case.json"
        f.write_text(json.dumps({k: np.asarray(v).tolist() for k, v in zip("ABQR", (A, B, Q, R))}))
        out = subprocess.run([exe, "solve", "care", "-i", str(f)], capture_output=True, text=True, check=True)
    ref = json.loads(out.stdout)["report"]
    for key, value in ref.items():
        ours = d[key]
        if key.endswith("_modes"):
            assert [(m["re"], m["im"], m["state_indices"], m["reason"]) for m in ours] == [
                (m["re"], m["im"], [s[0] for s in m["states"]], m["reason"]) for m in value
            ]
        else:
            assert ours == value, key


# ------------------------------------------------------------------ exceptions


def cli_message(args: list[str], data: dict[str, Any]) -> tuple[int, str] | None:
    exe = cli()
    if exe is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "case.json"
        f.write_text(json.dumps(data))
        out = subprocess.run([exe, "solve", *args, "-i", str(f)], capture_output=True, text=True)
    return out.returncode, out.stderr.strip().removeprefix("error: ")


def check_same_as_cli(exc: rh.RideheightError, args: list[str], data: dict[str, Any]) -> None:
    got = cli_message(args, data)
    if got is None:
        return
    code, message = got
    assert code == exc.exit_code
    assert message == str(exc), (message, str(exc))


def test_input_errors() -> None:
    cases: list[tuple[dict[str, Any], str]] = [
        ({"A": np.eye(2), "B": np.ones((3, 1)), "Q": np.eye(2), "R": [[1.0]]}, "B must be"),
        ({"A": [[np.nan]], "B": [[1.0]], "Q": [[1.0]], "R": [[1.0]]}, "finite"),
        ({"A": np.eye(2), "B": np.ones((2, 1)), "Q": [[1.0, 1.0], [0.0, 1.0]], "R": [[1.0]]}, "symmetric"),
        ({"A": np.eye(2), "B": np.ones((2, 1)), "Q": np.eye(2), "R": [[-1.0]]}, "positive definite"),
        ({"A": np.eye(2), "B": np.ones((2, 1)), "Q": -np.eye(2), "R": [[1.0]]}, "positive semidefinite"),
    ]
    for data, text in cases:
        with pytest.raises(rh.InputError, match=text) as e:
            rh.care(data["A"], data["B"], data["Q"], data["R"])
        assert isinstance(e.value, ValueError) and e.value.exit_code == 2
        if text != "finite":  # JSON, the CLI's input, cannot hold a NaN
            check_same_as_cli(e.value, ["care"], {k: np.asarray(v).tolist() for k, v in data.items()})
    with pytest.raises(rh.InputError, match="2-D"):
        rh.care(np.ones(3), np.ones((3, 1)), np.eye(3))
    with pytest.raises(rh.InputError, match="complex"):
        rh.care(np.eye(2, dtype=complex), np.ones((2, 1)), np.eye(2))
    with pytest.raises(rh.InputError, match="string"):
        rh.lyap("A", np.eye(2))
    with pytest.raises(rh.InputError, match="None"):
        rh.sylvester(None, np.eye(2), np.eye(2))  # type: ignore[call-overload]
    with pytest.raises(rh.InputError, match="cannot be read"):
        rh.dlyap([[1.0, 2.0], [3.0]], np.eye(2))
    with pytest.raises(rh.InputError, match="state_names"):
        rh.care(np.eye(2), np.ones((2, 1)), np.eye(2), state_names=["a"])
    with pytest.raises(rh.InputError):
        rh.lqr(np.eye(2))


def test_not_stabilizable_names_the_mode() -> None:
    data = {"A": [[1.0, 0.0], [0.0, 2.0]], "B": [[1.0], [0.0]], "Q": [[1.0, 0.0], [0.0, 1.0]], "R": [[1.0]]}
    with pytest.raises(rh.NotStabilizableError) as e:
        rh.care(*(np.array(data[k]) for k in "ABQR"))
    assert isinstance(e.value, rh.NoSolutionError) and e.value.exit_code == 1
    assert [m.states for m in e.value.modes] == [("x2",)]
    assert e.value.modes[0].reason == "unreachable" and e.value.modes[0].re == pytest.approx(2.0)
    check_same_as_cli(e.value, ["care"], data)
    with pytest.raises(rh.NotStabilizableError):
        rh.dlqr([[1.0, 0.0], [0.0, 2.0]], [[1.0], [0.0]], np.eye(2))


def test_no_solution_and_singular() -> None:
    with pytest.raises(rh.NoSolutionError) as e:
        rh.care([[0.0]], [[1.0]], [[-1.0]], [[1.0]], allow_indefinite_q=True)
    assert not isinstance(e.value, rh.NotStabilizableError)
    assert np.allclose(np.sort_complex(e.value.eigenvalues), [-1j, 1j])
    data = {"A": [[0.0, 1.0], [-1.0, 0.0]], "Q": [[1.0, 0.0], [0.0, 1.0]]}
    with pytest.raises(rh.SingularError, match="singular") as s:
        rh.lyap(np.array(data["A"]), np.array(data["Q"]))
    assert isinstance(s.value, rh.NoSolutionError) and s.value.exit_code == 1
    check_same_as_cli(s.value, ["lyap"], data)
    with pytest.raises(rh.SingularError):
        rh.dlyap([[1.0]], [[1.0]])
    with pytest.raises(rh.SingularError):
        rh.sylvester([[1.0]], [[-1.0]], [[1.0]])


def test_not_certified_carries_the_solution_and_the_failed_checks() -> None:
    # CAREX 2.2's data with ε = 2⁻⁵⁰ (cond(R)·ε ≈ 1): the CLI's exit-3 case.
    data = {
        "A": [[-0.1, 0.0], [0.0, -0.02]],
        "B": [[0.1, 0.0], [0.001, 0.01]],
        "R": [[1.0000000000000009, 1.0], [1.0, 1.0]],
        "Q": [[100.0, 1000.0], [1000.0, 10000.0]],
    }
    with pytest.raises(rh.NotCertifiedError) as e:
        rh.care(*(np.array(data[k]) for k in "ABQR"))
    err = e.value
    assert isinstance(err, rh.ComputationFailedError) and err.exit_code == 3
    assert "not certified" in str(err) and "residual" in str(err)
    assert err.solution is not None and not err.solution.certified
    assert err.report is not None and err.report.statement == err.solution.report.statement
    assert not err.report.certified and err.report.to_dict() == err.solution.report.to_dict()
    assert [f.check for f in err.failures][0] == "residual"
    f = err.failures[0]
    assert f.value is not None and f.bound is not None and f.value > f.bound
    assert f.message in str(err)
    X, L, G = err.solution
    assert X.shape == (2, 2) and G.shape == (2, 2)
    check_same_as_cli(err, ["care"], data)


def test_computation_failed() -> None:
    data = {"A": [[1e308]], "B": [[1.0]], "Q": [[1.0]], "R": [[1.0]]}
    with pytest.raises(rh.ComputationFailedError) as e:
        rh.care(*(np.array(data[k]) for k in "ABQR"))
    assert not isinstance(e.value, rh.NotCertifiedError)
    check_same_as_cli(e.value, ["care"], data)


def test_no_panic_crosses_into_python() -> None:
    # Empty and mismatched inputs are errors, never a crash.
    for args in (
        (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((0, 0))),
        (np.eye(2), np.ones((2, 1)), np.eye(3)),
        (np.eye(2), np.ones((2, 1)), np.eye(2), np.eye(2)),
    ):
        with pytest.raises(rh.RideheightError):
            rh.care(*args)


# ------------------------------------------------------------------ array layouts


def test_layouts_and_dtypes_give_the_same_answer() -> None:
    rng = np.random.default_rng(7)
    A, B, Q, R = random_system(rng, 4, 2)
    ref = rh.care(A, B, Q, R)
    big = np.zeros((8, 8))
    big[::2, ::2] = A
    strided = big[::2, ::2]
    assert not strided.flags.c_contiguous and not strided.flags.f_contiguous
    for a, b, q, r in (
        (np.asfortranarray(A), np.asfortranarray(B), np.asfortranarray(Q), np.asfortranarray(R)),
        (strided, B, Q, R),
        (A.T.copy().T, B, Q, R),
        (A.tolist(), B.tolist(), Q.tolist(), R.tolist()),
    ):
        s = rh.care(a, b, q, r)
        assert np.array_equal(s.X, ref.X) and np.array_equal(s.K, ref.K)
    # Integer and other float dtypes are converted (values exactly representable here).
    Ai = np.array([[0, 1], [-2, -3]], dtype=np.int32)
    Bi = np.array([[0], [1]], dtype=np.int64)
    Qi = np.eye(2, dtype=np.uint8)
    Ri = np.array([[1]], dtype=np.int16)
    s_int = rh.care(Ai, Bi, Qi, Ri)
    s_f64 = rh.care(Ai.astype(float), Bi.astype(float), Qi.astype(float), Ri.astype(float))
    assert np.array_equal(s_int.X, s_f64.X)
    s_f32 = rh.care(Ai.astype(np.float32), Bi.astype(np.float32), Qi.astype(np.float16), Ri.astype(np.float32))
    assert np.array_equal(s_f32.X, s_f64.X)
    assert np.array_equal(rh.lyap(Ai - 5 * np.eye(2, dtype=np.int32), Qi), rh.lyap(Ai.astype(float) - 5 * np.eye(2), np.eye(2)))
    # The inputs are not modified, and the outputs are fresh C-ordered float64 arrays.
    A0 = A.copy()
    X = rh.care(A, B, Q, R).X
    assert np.array_equal(A, A0)
    assert X.dtype == np.float64 and X.flags.c_contiguous and X.flags.writeable and X.flags.owndata


def test_unpacking_and_indexing() -> None:
    s = rh.care([[1.0]], [[1.0]], [[1.0]], [[1.0]])
    assert len(s) == 3
    X, L, G = s
    assert s[0] is not None and np.array_equal(s[-1], G) and np.array_equal(s[1], L)
    with pytest.raises(IndexError):
        s[3]
    assert L.dtype == np.complex128
    K, S, E = rh.lqr([[1.0]], [[1.0]], [[1.0]], [[1.0]])
    assert np.array_equal(K, G) and np.array_equal(S, X) and np.array_equal(E, L)
    assert "unpacks as (K, S, E)" in repr(rh.lqr([[1.0]], [[1.0]], [[1.0]]))
    assert X[0, 0] == pytest.approx(1 + np.sqrt(2), rel=1e-15)


# ------------------------------------------------------------------ the GIL


def test_the_gil_is_released_during_a_long_solve() -> None:
    """While one thread solves a CARE of order 60 (tens of ms), another keeps running Python:
    its longest pause is far shorter than the solve. Were the GIL held, it would pause for the
    whole solve."""
    import threading
    import time

    rng = np.random.default_rng(2)
    n = 60
    A, B = rng.standard_normal((n, n)), rng.standard_normal((n, 3))
    Q, R = np.eye(n), np.eye(3)
    solve_times = []
    for _ in range(2):
        t0 = time.perf_counter()
        rh.care(A, B, Q, R)
        solve_times.append(time.perf_counter() - t0)
    solve = min(solve_times)
    done = threading.Event()

    def work() -> None:
        rh.care(A, B, Q, R)
        done.set()

    stamps: list[float] = []
    worker = threading.Thread(target=work)
    worker.start()
    while not done.is_set():
        stamps.append(time.perf_counter())
    worker.join()
    assert len(stamps) > 100
    assert max(np.diff(stamps)) < 0.5 * solve, (max(np.diff(stamps)), solve)
