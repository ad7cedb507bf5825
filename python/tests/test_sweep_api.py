"""flpec.sweep as a numpy/scipy user calls it: the CLI's defaults (the same table as
`flpec sweep`), vary by tuples, lists, arrays and scipy.stats distributions, progress, run
options kept apart from scenario overrides, Sobol indices equal to the CLI's."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pandas as pd
import pytest

import flpec

SHORT = {"simulation.t_end_s": 0.2}


def without_wall(df):
    return df.drop(columns=[c for c in df.columns if "wall" in c]).reset_index(drop=True)


def cli_sweep(flpec_cli, tmp_path, *args):
    out = tmp_path / "sweep"
    subprocess.run(
        [flpec_cli, "sweep", "closed-loop", "--set", "simulation.t_end_s=0.2", "--out", str(out),
         "--no-plots", "--quiet", *args],
        check=True,
    )
    table = pd.read_csv(out / "results.csv", keep_default_na=False, na_values=[""])
    return table, json.loads((out / "study.json").read_text())


def same_table(py, cli):
    """The Python table against results.csv: the same columns and rows, numbers to the CSV's
    printed precision."""
    py, cli = without_wall(py), without_wall(cli)
    assert list(py.columns) == list(cli.columns)
    assert len(py) == len(cli)
    for column in py.columns:
        if py[column].dtype.kind == "f":
            np.testing.assert_allclose(py[column], cli[column].astype(float), rtol=1e-9,
                                       equal_nan=True, err_msg=column)
        else:
            text = lambda c: list(c.astype(object).where(c.notna(), "").astype(str))
            assert text(py[column]) == text(cli[column]), column


def test_defaults_are_the_clis(flpec_cli, tmp_path):
    py = flpec.sweep("closed-loop", {"piston.mass_kg": (0.4, 0.6)}, overrides=SHORT)
    cli, study = cli_sweep(flpec_cli, tmp_path, "--vary", "piston.mass_kg=0.4:0.6")
    assert py.attrs["study"]["design"] == study["study"]["design"] == {"kind": "grid",
                                                                        "points": [5]}
    assert py.attrs["study"]["seed"] == study["study"]["seed"] == 1
    assert len(py) == 5
    same_table(py, cli)


def test_a_scipy_normal_is_the_clis_normal_monte_carlo(flpec_cli, tmp_path):
    stats = pytest.importorskip("scipy.stats")
    py = flpec.sweep("closed-loop", {"piston.mass_kg": stats.norm(0.5, 0.02)}, design="mc:4",
                     overrides=SHORT)
    cli, _ = cli_sweep(flpec_cli, tmp_path, "--vary", "piston.mass_kg=normal:0.5:0.02",
                       "--design", "mc:4")
    same_table(py, cli)
    assert py.attrs["study"]["variables"][0]["distribution"] == "normal"


def test_scipy_uniform_lognormal_and_loguniform_map_onto_the_librarys():
    stats = pytest.importorskip("scipy.stats")
    cases = [
        # Ends exact in binary: uniform's loc + scale is the range's upper end to the bit.
        (stats.uniform(0.375, 0.25), (0.375, 0.625)),
        (stats.loguniform(0.4, 0.6), (0.4, 0.6, "log")),
        (stats.lognorm(0.05, scale=0.5), "lognormal:0.5:0.05"),
    ]
    for dist, same in cases:
        a = flpec.sweep("closed-loop", {"piston.mass_kg": dist}, design="lhs:3", overrides=SHORT)
        b = flpec.sweep("closed-loop", {"piston.mass_kg": same}, design="lhs:3", overrides=SHORT)
        assert without_wall(a).equals(without_wall(b)), dist.dist.name


def test_any_other_scipy_distribution_is_drawn_by_its_inverse_cdf(dask_client):
    stats = pytest.importorskip("scipy.stats")
    dist = stats.gamma(a=50.0, scale=0.01)  # mean 0.5 kg, no counterpart in the library
    df = flpec.sweep("closed-loop", {"piston.mass_kg": dist}, design="lhs:6", seed=4,
                     overrides=SHORT)
    # The values are dist.ppf at the design's own coordinates: a Latin hypercube puts one
    # run in each sixth of the probability.
    cdf = np.sort(dist.cdf(df["piston.mass_kg"]))
    assert ((cdf >= np.arange(6) / 6) & (cdf <= np.arange(1, 7) / 6)).all()
    assert (df["status"] == "ok").all()
    assert df.attrs["study"]["variables"][0]["distribution"] == "scipy.stats.gamma"
    one = flpec.sweep("closed-loop", {"piston.mass_kg": dist}, design="lhs:6", seed=4,
                      threads=1, overrides=SHORT)
    on_dask = flpec.sweep("closed-loop", {"piston.mass_kg": dist}, design="lhs:6", seed=4,
                          client=dask_client, overrides=SHORT)
    assert without_wall(one).equals(without_wall(df))
    assert without_wall(on_dask).equals(without_wall(df))


def test_lists_and_arrays_of_values():
    a = flpec.sweep("closed-loop", {"sensors.seed": [1, 2], "piston.mass_kg": (0.4, 0.6)},
                    design="grid:2", overrides=SHORT)
    b = flpec.sweep("closed-loop", {"sensors.seed": np.array([1, 2]),
                                    "piston.mass_kg": (0.4, 0.6)},
                    design="grid:2", overrides=SHORT)
    # An array of values is crossed with the design, as a list is.
    assert list(a["sensors.seed"]) == [1, 1, 2, 2]
    assert a.attrs["study"]["listed"] == {"sensors.seed": [1, 2]}
    assert b.attrs["study"]["listed"] == {"sensors.seed": [1, 2]}
    assert type(b.attrs["study"]["listed"]["sensors.seed"][0]) is int
    assert without_wall(a).equals(without_wall(b))


def test_progress_callback_and_bar(capsys):
    seen = []
    df = flpec.sweep("closed-loop", {"piston.mass_kg": (0.4, 0.6)}, design="grid:3",
                     overrides=SHORT, progress=lambda done, total: seen.append((done, total)))
    assert len(df) == 3
    assert seen[-1] == (3, 3)
    assert all(total == 3 for _, total in seen)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)
    flpec.sweep("closed-loop", {"piston.mass_kg": (0.4, 0.6)}, design="grid:2",
                overrides=SHORT, progress=True)
    assert "2/2" in capsys.readouterr().err


def test_progress_across_listed_values():
    seen = []
    flpec.sweep("closed-loop", {"sensors.seed": [1, 2], "piston.mass_kg": (0.4, 0.6)},
                design="grid:2", overrides=SHORT, progress=lambda d, t: seen.append((d, t)))
    assert seen[-1] == (4, 4) and all(t == 4 for _, t in seen)


def test_dask_progress(dask_client, capsys):
    seen = []
    flpec.sweep("closed-loop", {"piston.mass_kg": (0.4, 0.6)}, design="grid:4",
                overrides=SHORT, client=dask_client, batch_size=1,
                progress=lambda d, t: seen.append((d, t)))
    assert seen[0] == (0, 4) and seen[-1] == (4, 4)
    df = flpec.sweep("closed-loop", {"piston.mass_kg": (0.4, 0.6)}, design="grid:2",
                     overrides=SHORT, client=dask_client, progress=True)
    assert (df["status"] == "ok").all()
    assert "Completed" in capsys.readouterr().out  # Dask's own text progress bar


def test_a_typo_in_a_run_option_is_a_type_error_not_a_scenario_section():
    with pytest.raises(TypeError, match="'thread'.*did you mean 'threads'"):
        flpec.sweep("closed-loop", {"piston.mass_kg": (0.4, 0.6)}, thread=2)
    with pytest.raises(TypeError, match="did you mean 'design'"):
        flpec.sweep("closed-loop", {"piston.mass_kg": (0.4, 0.6)}, desing="grid:2")
    with pytest.raises(TypeError, match="did you mean 'trace'"):
        flpec.run("closed-loop", traces=False)
    # Overrides, in either spelling, still reach the scenario.
    a = flpec.sweep("closed-loop", {"piston.mass_kg": (0.4, 0.6)}, design="grid:2",
                    overrides=SHORT)
    b = flpec.sweep("closed-loop", {"piston.mass_kg": (0.4, 0.6)}, design="grid:2",
                    simulation__t_end_s=0.2)
    assert without_wall(a).equals(without_wall(b))


def test_vary_must_be_a_mapping():
    with pytest.raises(TypeError, match="vary is a dict"):
        flpec.sweep("closed-loop", vary=None)
    with pytest.raises(TypeError, match="vary is a dict"):
        flpec.sweep("closed-loop", [("piston.mass_kg", (0.4, 0.6))])
    with pytest.raises(flpec.ScenarioError, match="no varied key"):
        flpec.sweep("closed-loop", {})
    with pytest.raises(flpec.ScenarioError, match="1-D"):
        flpec.sweep("closed-loop", {"piston.mass_kg": np.ones((2, 2))})


def test_sobol_indices_are_the_clis(flpec_cli, tmp_path):
    vary = {"piston.mass_kg": (0.4, 0.6), "simulation.t_end_s": (0.15, 0.25)}
    df = flpec.sweep("closed-loop", vary, design="sobol:64", sensitivity=True)
    assert list(df["block"][:4]) == ["A", "B", "AB1", "AB2"]
    out = tmp_path / "sobol"
    subprocess.run(
        [flpec_cli, "sweep", "closed-loop", "--vary", "piston.mass_kg=0.4:0.6", "--vary",
         "simulation.t_end_s=0.15:0.25", "--design", "sobol:64", "--sensitivity", "--out",
         str(out), "--no-plots", "--quiet"],
        check=True,
    )
    study = json.loads((out / "study.json").read_text())
    indices = flpec.sobol_indices(df)
    assert set(indices.columns) == {"S1", "S1_ci95", "ST", "ST_ci95", "base_points"}
    checked = 0
    for entry in study["sensitivity"].values():  # by metric
        for i, key in enumerate(entry["keys"]):
            row = indices.loc[(entry["metric"], key)]
            assert row["base_points"] == entry["base_points"]
            if "first" not in entry:
                assert np.isnan(row["S1"])
                continue
            assert row["S1"] == pytest.approx(entry["first"][i], rel=1e-12, abs=1e-15)
            assert row["ST"] == pytest.approx(entry["total"][i], rel=1e-12, abs=1e-15)
            assert row["ST_ci95"] == pytest.approx(entry["total_ci95"][i], rel=1e-12,
                                                   abs=1e-15)
            checked += 1
    assert checked >= 4
    with pytest.raises(ValueError, match="sensitivity=True"):
        flpec.sobol_indices(flpec.sweep("closed-loop", {"piston.mass_kg": (0.4, 0.6)},
                                        design="grid:2", overrides=SHORT))


def test_a_bad_vary_or_design_names_its_key():
    cases = [
        ({"piston.mass_kg": (-1, 0.6)}, {}, "piston.mass_kg", [-1, 0.6], "[0.0005, 500] kg"),
        ({"piston.mas_kg": (0.4, 0.6)}, {}, "piston.mas_kg", [0.4, 0.6], None),
        ({"piston.mass_kg": "normal:0.5"}, {}, "piston.mass_kg", "normal:0.5", None),
        ({"piston.mass_kg": (0.4, 0.6)}, {"design": "grd:3"}, "design", "grd:3", "lhs:N"),
        ({"piston.mass_kg": (0.4, 0.6)}, {"design": "sobol:8", "sensitivity": True}, "design",
         "sobol:8", "sobol:N with N >= 48"),
    ]
    for vary, options, key, value, allowed in cases:
        with pytest.raises(flpec.ScenarioError) as e:
            flpec.sweep("closed-loop", vary, **options)
        assert (e.value.key, e.value.value) == (key, value), str(e.value)
        assert key in str(e.value)
        if allowed is not None:
            assert allowed in e.value.allowed


def test_lists_alone_run_every_combination_once(dask_client):
    # A list of numbers alone is a grid whose levels are the values, in the order given: the
    # rows equal the range's grid where the values are its levels.
    listed = flpec.sweep("closed-loop", {"piston.mass_kg": np.array([0.4, 0.5, 0.6])},
                         overrides=SHORT)
    ranged = flpec.sweep("closed-loop", {"piston.mass_kg": (0.4, 0.6)}, design="grid:3",
                         overrides=SHORT)
    assert list(listed["piston.mass_kg"]) == [0.4, 0.5, 0.6]
    assert without_wall(listed).equals(without_wall(ranged))
    assert listed.attrs["study"]["variables"][0]["values"] == [0.4, 0.5, 0.6]
    # An integer key takes integers; several lists: the last key fastest; a list of strings
    # is crossed with the rest; on Dask the same table.
    vary = {"name": ["a", "b"], "sensors.seed": [3, 1], "piston.mass_kg": [0.4, 0.6]}
    both = flpec.sweep("closed-loop", vary, overrides=SHORT)
    assert list(both["name"]) == ["a"] * 4 + ["b"] * 4
    assert list(both["sensors.seed"]) == [3, 3, 1, 1] * 2
    assert list(both["piston.mass_kg"]) == [0.4, 0.6] * 4
    assert list(both["index"]) == list(range(8)) and (both["status"] == "ok").all()
    seeded = flpec.sweep("closed-loop", {"sensors.seed": "1:3:int", "piston.mass_kg": (0.4, 0.6)},
                         design="grid:3x2", overrides=SHORT)
    mine = flpec.sweep("closed-loop", {"sensors.seed": [1, 2, 3], "piston.mass_kg": [0.4, 0.6]},
                       overrides=SHORT)
    assert without_wall(seeded).equals(without_wall(mine))
    # A number held fixed beside the lists takes no dimension.
    fixed = flpec.sweep("closed-loop", {"supply.pressure_pa": 6.2e5, "piston.mass_kg": [0.4, 0.6]},
                        overrides=SHORT)
    assert list(fixed["supply.pressure_pa"]) == [6.2e5, 6.2e5]
    assert list(fixed["piston.mass_kg"]) == [0.4, 0.6]
    on_dask = flpec.sweep("closed-loop", vary, overrides=SHORT, client=dask_client)
    assert without_wall(on_dask).equals(without_wall(both))


def test_lists_alone_refuse_a_design_and_need_a_number():
    with pytest.raises(flpec.ScenarioError, match="every combination") as e:
        flpec.sweep("closed-loop", {"piston.mass_kg": [0.4, 0.6]}, design="lhs:4")
    assert e.value.key == "design"
    with pytest.raises(flpec.ScenarioError, match="two or more numbers") as e:
        flpec.sweep("closed-loop", {"name": ["a", "b"]})
    assert e.value.key == "name"
    with pytest.raises(flpec.ScenarioError, match="sensors.seed takes integers") as e:
        flpec.sweep("closed-loop", {"sensors.seed": [1.5, 2.0]})
    assert (e.value.key, e.value.value) == ("sensors.seed", [1.5, 2.0])
