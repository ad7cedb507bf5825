"""The README's walk-through runs as written (smaller studies) and draws its figures."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "walkthrough.py"


def test_walkthrough_runs_and_draws_its_figures(tmp_path):
    pytest.importorskip("matplotlib")
    pytest.importorskip("scipy")
    done = subprocess.run([sys.executable, str(EXAMPLE), "--out", str(tmp_path), "--quick"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    for name in ("pressures.png", "cycles.png", "sweep.png", "sobol.png", "fit.png"):
        assert (tmp_path / name).stat().st_size > 5000, name
    assert "fit: injector.cd_area_m2 = " in done.stdout
