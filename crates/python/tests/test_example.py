"""The README's example script runs, python-control refuses the paper's problem in it, and it
leaves an existing plot alone."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from conftest import REPO, have_slycot

SCRIPT = REPO / "examples" / "python" / "paper_car.py"


def test_example_script(tmp_path: Path) -> None:
    out = tmp_path / "pitch.png"
    run = subprocess.run([sys.executable, str(SCRIPT), str(out)], capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "Riccati solution: strong, certified=True" in run.stdout
    assert run.stdout.count("left alone: ") == 4 and "unseen-by-cost" in run.stdout
    if have_slycot():
        assert "python-control lqr (method=slycot) refuses" in run.stdout
    else:
        assert "no word that it is not stabilizing" in run.stdout
    png = out.read_bytes()
    assert png.startswith(b"\x89PNG") and f"plot: {out}" in run.stdout
    again = subprocess.run([sys.executable, str(SCRIPT), str(out)], capture_output=True, text=True, cwd=tmp_path)
    assert again.returncode == 2 and "left alone" in again.stderr
    assert out.read_bytes() == png
