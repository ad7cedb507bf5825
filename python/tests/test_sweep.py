"""flpec.sweep: the studies of flpec-study on local threads and on a real Dask LocalCluster
(separate worker processes), equal row for row; failed runs are rows, never a failed study."""

from __future__ import annotations

import numpy as np
import pytest

import flpec
from flpec import _sweep

SHORT = {"simulation.t_end_s": 0.2}


def without_wall(df):
    return df.drop(columns=[c for c in df.columns if "wall" in c]).reset_index(drop=True)


def test_local_grid():
    df = flpec.sweep("closed-loop", vary={"piston.mass_kg": (0.4, 0.6)}, design="grid:4", **SHORT)
    assert list(df["index"]) == [0, 1, 2, 3]
    np.testing.assert_allclose(df["piston.mass_kg"], [0.4, 0.4 + 0.2 / 3, 0.6 - 0.2 / 3, 0.6])
    assert (df["status"] == "ok").all()
    assert {"air_delivered_kg", "isothermal_efficiency", "wall_time_s", "message"} <= set(df)
    assert df["air_delivered_kg"].dtype == np.float64
    assert df.attrs["study"]["design"] == {"kind": "grid", "points": [4]}
    # One thread or two: the same rows.
    one = flpec.sweep("closed-loop", vary={"piston.mass_kg": (0.4, 0.6)}, design="grid:4",
                      threads=1, **SHORT)
    assert without_wall(one).equals(without_wall(df))


def test_a_sweep_row_is_the_run_it_names():
    df = flpec.sweep("closed-loop", vary={"piston.mass_kg": (0.4, 0.6)}, design="grid:2", **SHORT)
    r = flpec.run("closed-loop", trace=False, events=False, **SHORT, **{"piston.mass_kg": 0.6})
    assert df["air_delivered_kg"].iloc[1] == r.summary["performance"]["pumped_mass_kg"]


def test_failed_and_incomplete_runs_are_rows():
    # min_step_s must stay below max_step_s: the combination (1e-5, 5e-5) is refused (failed),
    # and 5e-5 as the smallest step stops the run part-way (incomplete).
    vary = {"simulation.max_step_s": (1e-5, 1e-3), "simulation.min_step_s": (0.0, 5e-5)}
    df = flpec.sweep("closed-loop", vary=vary, design="grid:2", **{"simulation.t_end_s": 0.1})
    assert list(df["status"]) == ["ok", "failed", "ok", "incomplete"]
    assert "simulation.min_step_s" in df["message"].iloc[1]
    assert "step size" in df["message"].iloc[3]
    assert np.isnan(df["air_delivered_kg"].iloc[1])


def test_lists_of_values_are_crossed_with_the_design():
    df = flpec.sweep("closed-loop", vary={"sensors.seed": [1, 2], "piston.mass_kg": (0.4, 0.6)},
                     design="grid:2", **SHORT)
    assert list(df.columns[:3]) == ["index", "sensors.seed", "piston.mass_kg"]
    assert list(df["index"]) == [0, 1, 2, 3]
    assert list(df["sensors.seed"]) == [1, 1, 2, 2]
    assert list(df["piston.mass_kg"]) == [0.4, 0.6, 0.4, 0.6]


def test_bad_studies_raise():
    with pytest.raises(flpec.ScenarioError):
        flpec.sweep("closed-loop", vary={"piston.mass_kg": (-1.0, 0.6)}, design="grid:2")
    with pytest.raises(flpec.ScenarioError, match="design"):
        flpec.sweep("closed-loop", vary={"piston.mass_kg": (0.4, 0.6)}, design="cube:3")
    with pytest.raises(flpec.ScenarioError):
        flpec.sweep("closed-loop", vary={"piston.mass_kgg": (0.4, 0.6)}, design="grid:2")
    with pytest.raises(flpec.ScenarioError):
        flpec.sweep("closed-loop", vary={"piston.mass_kg": (0.4, 0.6, "cubic")})
    with pytest.raises(flpec.ScenarioError):
        flpec.sweep("closed-loop", vary={"piston.mass_kg": (0.4, 0.6)}, sensor_seed="each")


def test_dask_sweep_equals_the_local_one(dask_client):
    vary = {"piston.mass_kg": (0.4, 0.6)}
    local = flpec.sweep("closed-loop", vary=vary, design="grid:4")
    dist = flpec.sweep("closed-loop", vary=vary, design="grid:4", client=dask_client)
    assert len(dist) == 4
    assert without_wall(local).equals(without_wall(dist))


def test_the_same_dask_sweep_twice_in_a_row(dask_client):
    # The second sends an identical study while the first one's copy is being released.
    vary = {"piston.mass_kg": (0.4, 0.6)}
    first = flpec.sweep("closed-loop", vary=vary, design="grid:6", client=dask_client,
                        batch_size=1, **SHORT)
    second = flpec.sweep("closed-loop", vary=vary, design="grid:6", client=dask_client,
                         batch_size=1, **SHORT)
    assert (first["status"] == "ok").all() and (second["status"] == "ok").all()
    assert without_wall(first).equals(without_wall(second))


def test_dask_monte_carlo_with_drawn_misfires_equals_the_local_one(dask_client):
    vary = {
        "faults.misfire_sparks": "misfire:0:0.3:20",
        "sensors.pump_noise_std_pa": (0.0, 4000.0),
    }
    local = flpec.sweep("closed-loop", vary=vary, design="mc:10", seed=3, **SHORT)
    dist = flpec.sweep("closed-loop", vary=vary, design="mc:10", seed=3, client=dask_client,
                       batch_size=3, **SHORT)
    assert without_wall(local).equals(without_wall(dist))
    assert local["faults.misfire_sparks"].str.len().gt(0).any()  # some runs drew misfires


def test_dask_rows_of_failed_runs_equal_the_local_ones(dask_client):
    vary = {"simulation.max_step_s": (1e-5, 1e-3), "simulation.min_step_s": (0.0, 5e-5)}
    kw = {"simulation.t_end_s": 0.1}
    local = flpec.sweep("closed-loop", vary=vary, design="grid:2", **kw)
    dist = flpec.sweep("closed-loop", vary=vary, design="grid:2", client=dask_client,
                       batch_size=1, **kw)
    assert list(dist["status"]) == ["ok", "failed", "ok", "incomplete"]
    assert without_wall(local).equals(without_wall(dist))


def test_a_scenario_from_text_reaches_the_workers(dask_client, tmp_path):
    text = flpec.scenario("closed-loop", **SHORT).to_toml()
    base = flpec.Scenario.from_toml(text, origin="mine")  # no file a worker could read
    vary = {"piston.mass_kg": (0.4, 0.6)}
    local = flpec.sweep(base, vary=vary, design="grid:2")
    dist = flpec.sweep(base, vary=vary, design="grid:2", client=dask_client)
    assert (dist["status"] == "ok").all()
    assert without_wall(local).equals(without_wall(dist))


class ExplodingStudy:
    """A study whose every Dask task fails, as when a worker process dies."""

    n_runs = 5

    def run_indices(self, indices):
        raise RuntimeError("worker lost")

    def failed_rows(self, indices, message):
        return [(i, "failed", message) for i in indices]


def test_a_failed_dask_task_fails_its_rows_not_the_study(dask_client):
    rows = _sweep._on_dask(dask_client, [ExplodingStudy()], batch_size=2)
    assert [r[0] for r in rows[0]] == [0, 1, 2, 3, 4]
    assert all(r[1] == "failed" and "worker lost" in r[2] for r in rows[0])


def test_a_folder_named_like_the_base_does_not_hide_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "closed-loop").mkdir()
    df = flpec.sweep("closed-loop", vary={"piston.mass_kg": (0.4, 0.6)}, design="grid:2", **SHORT)
    assert (df["status"] == "ok").all()
