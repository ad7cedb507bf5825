"""Scenarios: loading, dotted-key overrides, inspection, TOML round trip, pickling."""

from __future__ import annotations

import pickle

import pytest

import flpec


def test_built_in_scenarios_are_listed_and_load():
    names = flpec.scenarios()
    assert {"injection", "open-combustion", "closed-loop", "misfire"} <= set(names)
    for name in names:
        s = flpec.scenario(name)
        assert s.name == name
        assert s.kind in ("injection", "open-combustion", "closed-loop")


def test_dotted_and_double_underscore_overrides_are_the_same():
    a = flpec.scenario("closed-loop", **{"piston.mass_kg": 0.6})
    b = flpec.scenario("closed-loop", piston__mass_kg=0.6)
    assert a == b
    assert a.get("piston.mass_kg") == 0.6
    assert a.overrides == ("piston.mass_kg=0.6",)
    assert a != flpec.scenario("closed-loop")


def test_every_entry_point_takes_the_dict_first():
    want = flpec.scenario("closed-loop", {"piston.mass_kg": 0.6, "simulation.t_end_s": 0.2})
    assert want.overrides == ("piston.mass_kg=0.6", "simulation.t_end_s=0.2")
    assert flpec.Scenario.load("closed-loop", {"piston.mass_kg": 0.6},
                               simulation__t_end_s=0.2) == want
    assert flpec.scenario("closed-loop").with_({"piston.mass_kg": 0.6},
                                               simulation__t_end_s=0.2) == want
    plant = flpec.Plant("closed-loop", {"piston.mass_kg": 0.6}, simulation__t_end_s=0.2)
    assert plant.scenario == want and plant.t_end_s == 0.2
    # The dict comes first, the keywords after it: the last one that sets a key wins.
    last = flpec.Scenario.load("closed-loop", {"piston.mass_kg": 0.5}, piston__mass_kg=0.6)
    assert last["piston.mass_kg"] == 0.6
    with pytest.raises(TypeError):
        flpec.Plant("closed-loop", ["piston.mass_kg=0.6"])


def test_with_adds_overrides_on_top():
    base = flpec.scenario("closed-loop", **{"piston.mass_kg": 0.6})
    s = base.with_({"simulation.t_end_s": 0.2}, sensors__seed=7)
    assert s.get("piston.mass_kg") == 0.6
    assert s.get("simulation.t_end_s") == 0.2
    assert s.get("sensors.seed") == 7
    assert base.get("simulation.t_end_s") == 1.0  # the original is unchanged
    assert flpec.scenario(base, **{"piston.mass_kg": 0.5}).get("piston.mass_kg") == 0.5


def test_values_of_every_type():
    s = flpec.scenario(
        "closed-loop",
        **{
            "simulation.method": "dopri5",
            "simulation.land_on_samples": True,
            "faults.misfire_sparks": [2, 3],
            "sensors.seed": 3,
        },
    )
    assert s.get("simulation.method") == "dopri5"
    assert s.get("simulation.land_on_samples") is True
    assert s.get("faults.misfire_sparks") == [2, 3]
    np = pytest.importorskip("numpy")
    assert flpec.scenario("closed-loop", **{"piston.mass_kg": np.float64(0.7)}).get(
        "piston.mass_kg"
    ) == 0.7
    assert flpec.scenario("closed-loop", **{"sensors.seed": np.int64(9)}).get("sensors.seed") == 9


def test_get_sections_defaults_and_missing_keys():
    s = flpec.scenario("injection")
    assert isinstance(s.get("piston"), dict)
    assert s.get("piston")["mass_kg"] == s.get("piston.mass_kg")
    assert s.get("no.such.key") is None
    assert s.get("schedule.spark_s", 0.5) == 0.5  # unset optional setting
    assert s["piston.mass_kg"] == s.get("piston.mass_kg")
    assert "piston.mass_kg" in s and "piston.no_such_key" not in s
    with pytest.raises(KeyError):
        s["piston.no_such_key"]
    assert s.to_dict()["name"] == "injection"


def test_toml_round_trip(tmp_path):
    s = flpec.scenario("closed-loop", **{"piston.mass_kg": 0.55})
    again = flpec.Scenario.from_toml(s.to_toml())
    assert again == s
    path = tmp_path / "mine.toml"
    s.save(path)
    assert flpec.scenario(path) == s
    assert flpec.scenario(str(path)).origin == str(path)


def test_scenarios_pickle_with_their_overrides():
    s = flpec.Scenario.from_toml(
        flpec.scenario("injection").to_toml(), origin="mine", **{"schedule.injection_duration_s": 0.02}
    )
    again = pickle.loads(pickle.dumps(s))
    assert again == s
    assert again.overrides == s.overrides
    assert again.origin == "mine"
    assert "schedule.injection_duration_s=0.02" in repr(again)


def test_a_folder_named_like_a_built_in_does_not_hide_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "closed-loop").mkdir()  # e.g. the CLI's output folder
    assert flpec.scenario("closed-loop").origin == "built-in scenario closed-loop"
    mine = tmp_path / "injection"
    mine.write_text(flpec.scenario("injection", **{"simulation.t_end_s": 0.01}).to_toml())
    assert flpec.scenario("injection").t_end_s == 0.01  # a file of that name does
