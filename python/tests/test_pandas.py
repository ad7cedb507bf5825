"""The pandas side of a run: cycles, combustions and the supply block as pandas objects, the
trace by time with the commands as booleans, attribute access, no copy, xarray."""

from __future__ import annotations

import builtins
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import flpec

SHORT = {"simulation.t_end_s": 0.3}
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def closed_loop():
    return flpec.run("closed-loop")


def test_cycles_are_a_frame_of_the_summarys_cycles(closed_loop):
    r = closed_loop
    cycles = r.cycles
    assert isinstance(cycles, pd.DataFrame)
    assert isinstance(r.summary, dict)  # the summary stays the dict
    assert len(cycles) == len(r.summary["cycles"]) >= 10
    assert cycles.index.name == "index"
    assert list(cycles.index) == [c["index"] for c in r.summary["cycles"]]
    # Columns are summary.json's keys, units in their names.
    assert list(cycles.columns) == [k for k in r.summary["cycles"][0] if k != "index"]
    for key in ("t_spark_s", "period_s", "injection_duration_s", "pumped_mass_kg",
                "fuel_energy_j", "piston_work_j"):
        assert key in cycles
    np.testing.assert_array_equal(cycles["t_spark_s"], [c["t_spark_s"] for c in r.summary["cycles"]])
    assert cycles["t_spark_s"].dtype == np.float64
    # A null (the last cycle's period, still running) is NaN, and the column stays numeric.
    assert np.isnan(cycles["period_s"].iloc[-1])
    assert cycles["period_s"].dtype == np.float64
    # The energy windows tile the run, so their air adds up to the run's delivery; the cycle
    # still running at the end has no pumped_mass_kg yet (NaN, as the period).
    assert cycles["air_delivered_kg"].sum() == pytest.approx(r.summary["pumped_mass_kg"],
                                                             rel=1e-12)
    assert np.isnan(cycles["pumped_mass_kg"].iloc[-1])
    done = cycles.iloc[1:-1]
    np.testing.assert_allclose(done["pumped_mass_kg"], done["air_delivered_kg"], rtol=1e-12)


def test_combustions_one_row_per_spark(closed_loop):
    r = closed_loop
    c = r.combustions
    assert len(c) == len(r.summary["combustion"]) > 0
    assert c.index.name == "spark" and list(c.index) == list(range(len(c)))
    assert {"t_spark_s", "charge_kg", "ec_j", "peak_pc_pa", "max_valve_lift_m"} <= set(c)
    assert c["peak_pc_pa"].max() == max(x["peak_pc_pa"] for x in r.summary["combustion"])


def test_no_cycles_without_a_controller_cycle():
    r = flpec.run("injection")
    assert r.cycles.empty and r.combustions.empty
    assert r.supply is None


def test_supply_with_a_reservoir():
    r = flpec.run(REPO / "scenarios" / "air-supply.toml", {"simulation.t_end_s": 0.5})
    assert isinstance(r.supply, pd.Series)
    # The block's keys in order; a null of summary.json (a statistic with no sample yet) is NaN.
    block = r.summary["supply"]
    assert list(r.supply.index) == list(block)
    assert block["reservoir_mean_pa"] is None and np.isnan(r.supply["reservoir_mean_pa"])
    for key, value in block.items():
        if value is None:
            assert pd.isna(r.supply[key]), key
        else:
            assert r.supply[key] == value, key
    assert r.supply.dtype == np.float64
    assert r.supply.name == r.summary["scenario"]
    assert r.supply["pumped_kg"] > 0
    assert "p_reservoir_sensor_pa" in r.trace


def test_trace_to_pandas_by_time_with_boolean_commands(closed_loop):
    r = closed_loop
    df = r.trace.to_pandas()
    assert df.index.name == "t_s"
    np.testing.assert_array_equal(df.index.to_numpy(), r.trace["t_s"])
    assert "t_s" not in df.columns
    assert list(df.columns) == r.trace.columns[1:]
    for name in ("injector_open", "exhaust_open", "spark"):
        assert df[name].dtype == bool
        np.testing.assert_array_equal(df[name].to_numpy(), r.trace[name] != 0)
    assert df["spark"].sum() > 0 and df["injector_open"].any()
    assert df["pp_pa"].dtype == np.float64
    # Time-based selection works as a pandas user expects.
    window = df.loc[0.1:0.2]
    assert window.index.min() >= 0.1 and window.index.max() <= 0.2 + 1e-12


def test_attribute_access_and_no_copy(closed_loop):
    t = closed_loop.trace
    assert t.pp_pa is t["pp_pa"]
    a = np.asarray(t["pp_pa"])
    assert np.shares_memory(a, t["pp_pa"])
    assert a.__array_interface__["data"][0] == t["pp_pa"].__array_interface__["data"][0]
    assert type(a.base).__name__ == "Column"
    assert not a.flags["WRITEABLE"]
    with pytest.raises(ValueError):
        a[0] = 1.0
    mine = t["pp_pa"].copy()
    mine[0] = 1.0  # a copy is one's own
    assert "pp_pa" in dir(t)
    with pytest.raises(AttributeError, match="no column 'pp_paa'.*pp_pa"):
        t.pp_paa


def test_to_xarray(closed_loop):
    xr = pytest.importorskip("xarray")
    ds = closed_loop.trace.to_xarray()
    assert isinstance(ds, xr.Dataset)
    assert list(ds.dims) == ["t_s"] and ds.sizes["t_s"] == closed_loop.trace.n_rows
    assert ds["pp_pa"].attrs["units"] == "Pa" and ds["t_s"].attrs["units"] == "s"
    assert ds["spark"].dtype == bool
    np.testing.assert_array_equal(ds["pc_pa"].to_numpy(), closed_loop.trace.pc_pa)


def test_to_xarray_without_xarray_says_how_to_get_it(closed_loop, monkeypatch):
    real_import = builtins.__import__

    def no_xarray(name, *args, **kwargs):
        if name == "xarray" or name.startswith("xarray."):
            raise ImportError("No module named 'xarray'")
        return real_import(name, *args, **kwargs)

    monkeypatch.delitem(sys.modules, "xarray", raising=False)
    monkeypatch.setattr(builtins, "__import__", no_xarray)
    with pytest.raises(ImportError, match="pip install xarray"):
        closed_loop.trace.to_xarray()


def test_run_progress_callback_and_bar(capsys):
    seen = []
    flpec.run("closed-loop", SHORT, progress=lambda t, end: seen.append((t, end)))
    assert seen and all(end == pytest.approx(0.3) for _, end in seen)
    assert [t for t, _ in seen] == sorted(t for t, _ in seen)
    assert seen[-1][0] == pytest.approx(0.3)  # the end is reported
    assert len(seen) >= 3  # every 0.1 s of simulated time at 10 kHz

    flpec.run("closed-loop", SHORT, progress=True)
    err = capsys.readouterr().err
    assert "closed-loop" in err and "300" in err  # tqdm (or the plain line) in ms simulated


def test_run_progress_that_raises_stops_the_run():
    def stop(t, end):
        if t > 0.1:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        flpec.run("closed-loop", SHORT, progress=stop)
    with pytest.raises(TypeError, match="progress"):
        flpec.run("closed-loop", SHORT, progress="yes")


def test_run_progress_without_tqdm_is_a_line_on_stderr(capsys, monkeypatch):
    real_import = builtins.__import__

    def no_tqdm(name, *args, **kwargs):
        if name == "tqdm" or name.startswith("tqdm."):
            raise ImportError("No module named 'tqdm'")
        return real_import(name, *args, **kwargs)

    for name in [m for m in sys.modules if m == "tqdm" or m.startswith("tqdm.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    flpec.run("closed-loop", SHORT, progress=True)
    err = capsys.readouterr().err
    # One line rewritten in place (carriage returns), ending at the time reached.
    assert err.endswith("closed-loop (simulated): 300/300 ms (100 %)\n"), err[-200:]
    assert err.count("\r") >= 3 and err.count("\n") == 1


def test_a_result_pickles_and_copies(closed_loop):
    import copy
    import pickle

    r = closed_loop
    again = pickle.loads(pickle.dumps(r))
    assert again.trace.columns == r.trace.columns
    for name in r.trace:
        np.testing.assert_array_equal(again.trace[name], r.trace[name])
        assert not again.trace[name].flags["WRITEABLE"]
    assert again.summary == r.summary and again.events == r.events
    assert again.scenario == r.scenario
    pd.testing.assert_frame_equal(again.cycles, r.cycles)
    shallow, deep = copy.copy(r.trace), copy.deepcopy(r.trace)
    assert shallow.pp_pa is r.trace.pp_pa
    np.testing.assert_array_equal(deep.pp_pa, r.trace.pp_pa)
    with pytest.raises(AttributeError):
        r.trace._not_a_column
