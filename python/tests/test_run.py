"""flpec.run: the same summary as the CLI for every built-in scenario; the trace as numpy
arrays without a copy; the events."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

import flpec


def without_wall_time(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k != "wall_time_s"}


@pytest.mark.parametrize("name", flpec.scenarios())
def test_summary_is_the_clis(name, flpec_cli, tmp_path):
    out = tmp_path / name
    subprocess.run(
        [flpec_cli, "run", name, "--out", str(out), "--no-plots", "--quiet"], check=True
    )
    cli = json.loads((out / "summary.json").read_text())
    result = flpec.run(name)
    assert without_wall_time(result.summary) == without_wall_time(cli)
    # The trace is the CLI's trace.csv, to its printed precision.
    csv = np.genfromtxt(out / "trace.csv", delimiter=",", names=True)
    assert list(csv.dtype.names) == result.trace.columns
    for column in result.trace.columns:
        np.testing.assert_allclose(result.trace[column], csv[column], rtol=1e-6, atol=1e-12)


def test_closed_loop_summary_has_cycles():
    r = flpec.run("closed-loop")
    assert r.complete and r.failure is None
    assert isinstance(r.summary, dict)
    cycles = r.summary["cycles"]
    assert len(cycles) >= 10
    assert all(c["t_spark_s"] > 0 for c in cycles[1:])


def test_trace_columns_are_read_only_views_of_the_rust_memory():
    r = flpec.run("injection")
    pc = r.trace["pc_pa"]
    assert isinstance(pc, np.ndarray) and pc.dtype == np.float64
    assert not pc.flags["OWNDATA"] and not pc.flags["WRITEABLE"]
    assert type(pc.base).__name__ == "Column"
    assert r.trace.columns[0] == "t_s"
    assert r.trace.n_rows == len(pc) == 451
    np.testing.assert_allclose(np.diff(r.trace["t_s"]), 1e-4, rtol=1e-9)
    df = r.trace.to_pandas()  # indexed by t_s, the other columns in order
    assert list(df.columns) == r.trace.columns[1:] and len(df) == r.trace.n_rows
    assert r.trace.to_numpy().shape == (451, len(r.trace))


def test_events():
    r = flpec.run("open-combustion")
    names = [e.event for e in r.events]
    assert "spark" in names and "combustion_valve_lift_off" in names
    assert all(a.t_s <= b.t_s for a, b in zip(r.events, r.events[1:]))
    df = r.events_to_pandas()
    assert list(df.columns) == ["t_s", "event", "detail"] and len(df) == len(r.events)


def test_trace_and_events_can_be_left_out():
    full = flpec.run("closed-loop")
    bare = flpec.run("closed-loop", trace=False, events=False)
    assert bare.trace.n_rows == 0 and bare.events == []
    assert without_wall_time(bare.summary) == without_wall_time(full.summary)


def test_overrides_reach_the_run():
    r = flpec.run("closed-loop", **{"simulation.t_end_s": 0.3})
    assert r.summary["t_end_s"] == 0.3
    assert r.trace["t_s"][-1] == pytest.approx(0.3)
    s = flpec.scenario("closed-loop", **{"simulation.t_end_s": 0.3})
    assert without_wall_time(flpec.run(s).summary) == without_wall_time(r.summary)
