"""`python -m flpec run` mirrors `flpec run`: the same files, the same report and exit
statuses."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


def py_flpec(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "flpec", *args], capture_output=True,
                          text=True, cwd=cwd)


def test_run_writes_what_the_cli_writes(flpec_cli, tmp_path):
    sets = ["--set", "simulation.t_end_s=0.3", "--set", "piston.mass_kg=0.55"]
    cli = subprocess.run([flpec_cli, "run", "closed-loop", "--out", str(tmp_path / "cli"),
                          "--no-plots", *sets], capture_output=True, text=True)
    py = py_flpec("run", "closed-loop", "--out", str(tmp_path / "py"), "--no-plots", *sets)
    assert py.returncode == cli.returncode == 0, py.stderr
    for name in ("trace.csv", "events.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    a = json.loads((tmp_path / "py" / "summary.json").read_text())
    b = json.loads((tmp_path / "cli" / "summary.json").read_text())
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b
    # The same report line, apart from the wall time and the folder.
    strip = lambda s, d: s.split(" steps in ")[0] + s.split(" s; outputs in ")[1].replace(d, "")
    assert strip(py.stdout, str(tmp_path / "py")) == strip(cli.stdout, str(tmp_path / "cli"))


def test_run_default_folder_and_plots(tmp_path):
    py = py_flpec("run", "injection", "--quiet", cwd=tmp_path)
    assert py.returncode == 0, py.stderr
    assert py.stdout == ""
    out = tmp_path / "out" / "injection"
    assert {"trace.csv", "events.csv", "summary.json"} <= {p.name for p in out.iterdir()}
    assert any((out / "plots").iterdir())


@pytest.mark.parametrize(
    "args, status, words",
    [
        (["run", "no-such-scenario"], 2, "cannot read scenario file"),
        (["run", "closed-loop", "--set", "piston.mass_kg=-1"], 2, "piston.mass_kg"),
        (["run", "closed-loop", "--bogus"], 2, "--bogus"),
        (["run", "closed-loop", "--no-plots", "--set", "simulation.min_step_s=1e-4"], 1,
         "stopped early"),
    ],
)
def test_exit_statuses_are_the_clis(flpec_cli, tmp_path, args, status, words):
    out = ["--out", str(tmp_path / "o")] if "--bogus" not in args else []
    py = py_flpec(*args, *out, cwd=tmp_path)
    cli = subprocess.run([flpec_cli, *args, *out], capture_output=True, text=True, cwd=tmp_path)
    assert py.returncode == cli.returncode == status, (py.stderr, cli.stderr)
    assert words in py.stderr
    assert py.stderr.startswith("flpec: error: ")
    assert len(py.stderr.strip().splitlines()) == 1


def test_an_unusable_out_is_bad_input(tmp_path):
    (tmp_path / "file").write_text("x")
    py = py_flpec("run", "injection", "--out", str(tmp_path / "file"))
    assert py.returncode == 2 and "not a folder" in py.stderr


def test_list(flpec_cli):
    py = py_flpec("list")
    cli = subprocess.run([flpec_cli, "list"], capture_output=True, text=True)
    assert py.returncode == 0 and py.stdout == cli.stdout
