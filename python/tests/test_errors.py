"""Bad input raises the documented exceptions; nothing crashes the interpreter."""

from __future__ import annotations

import pickle

import pytest

import flpec


def test_hierarchy():
    assert issubclass(flpec.ScenarioError, ValueError)
    assert issubclass(flpec.SimulationError, RuntimeError)
    assert issubclass(flpec.ScenarioError, flpec.FlpecError)
    assert issubclass(flpec.SimulationError, flpec.FlpecError)


def test_out_of_range_names_key_value_and_allowed():
    with pytest.raises(flpec.ScenarioError) as e:
        flpec.scenario("closed-loop", **{"piston.mass_kg": -1.0})
    assert e.value.key == "piston.mass_kg"
    assert e.value.value == -1.0
    assert e.value.allowed == "[0.0005, 500] kg"
    assert e.value.origin == "override piston.mass_kg=-1.0"
    assert "piston.mass_kg" in str(e.value)


def test_unknown_key_says_what_the_section_takes():
    with pytest.raises(flpec.ScenarioError) as e:
        flpec.scenario("closed-loop", **{"piston.mass_kgg": 0.6})
    assert e.value.key == "piston.mass_kgg"
    assert "mass_kg" in e.value.allowed


def test_wrong_type():
    with pytest.raises(flpec.ScenarioError) as e:
        flpec.run("closed-loop", **{"piston.mass_kg": "heavy"})
    assert (e.value.key, e.value.value, e.value.allowed) == ("piston.mass_kg", "heavy", "f64")
    with pytest.raises(TypeError):
        flpec.scenario("closed-loop", **{"piston.mass_kg": object()})


def test_range_check_of_the_simulation_settings():
    with pytest.raises(flpec.ScenarioError) as e:
        flpec.run("injection", **{"simulation.rtol": 5.0})
    assert e.value.key == "simulation.rtol" and e.value.value == 5.0
    assert e.value.allowed == "[1e-13, 0.1]"


def test_unreadable_file_and_malformed_toml(tmp_path):
    with pytest.raises(flpec.ScenarioError) as e:
        flpec.scenario(tmp_path / "missing.toml")
    assert "closed-loop" in e.value.allowed  # the built-in names are offered
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n")
    with pytest.raises(flpec.ScenarioError, match="malformed TOML"):
        flpec.scenario(bad)
    with pytest.raises(flpec.ScenarioError):
        flpec.Scenario.from_toml("kind = 'warp-drive'\nname = 'x'\n")


def test_a_run_that_stops_part_way_raises_with_the_partial_result():
    with pytest.raises(flpec.SimulationError) as e:
        flpec.run("closed-loop", **{"simulation.min_step_s": 1e-4})
    assert e.value.t_s is not None and 0 < e.value.t_s < 1.0
    partial = e.value.result
    assert partial is not None and not partial.complete
    assert "step size" in partial.failure
    assert partial.trace["t_s"][-1] <= e.value.t_s
    quiet = flpec.run("closed-loop", check=False, **{"simulation.min_step_s": 1e-4})
    assert not quiet.complete


def test_the_plant_refuses_to_go_back_in_time():
    p = flpec.Plant("injection")
    p.advance_to(0.01)
    with pytest.raises(flpec.SimulationError) as e:
        p.advance_to(0.005)
    assert e.value.t_s == pytest.approx(0.01)
    with pytest.raises(flpec.SimulationError):
        p.advance_to(1.0)  # past the end time
    with pytest.raises(flpec.SimulationError):
        p.advance_to(float("nan"))
    p.advance_to(0.02)  # still usable


def test_exceptions_pickle_with_their_attributes():
    with pytest.raises(flpec.ScenarioError) as e:
        flpec.scenario("closed-loop", **{"piston.mass_kg": -1.0})
    again = pickle.loads(pickle.dumps(e.value))
    assert (again.key, again.value, again.allowed) == (e.value.key, e.value.value, e.value.allowed)
    assert str(again) == str(e.value)


def test_an_array_for_a_scalar_says_it_wants_a_scalar():
    np = pytest.importorskip("numpy")
    for call in (
        lambda: flpec.run("closed-loop", {"piston.mass_kg": np.array([0.6])}),
        lambda: flpec.scenario("closed-loop", piston__mass_kg=np.array([0.6])),
        lambda: flpec.sweep("closed-loop", {"sensors.seed": (1, 2)},
                            overrides={"piston.mass_kg": np.array([0.6])}),
    ):
        with pytest.raises(flpec.ScenarioError, match="takes a scalar") as e:
            call()
        assert e.value.key == "piston.mass_kg"
        assert e.value.value == [0.6]
        assert e.value.origin.startswith("override piston.mass_kg=")
        assert "shape (1,)" in str(e.value)
    # Through the Rust entry points too: an array is a list to the scenario, never a number.
    with pytest.raises(flpec.ScenarioError, match="piston.mass_kg"):
        flpec.Scenario.load("closed-loop", piston__mass_kg=np.array([0.6]))
    # numpy scalars and 0-d arrays are scalars.
    s = flpec.scenario("closed-loop", {"piston.mass_kg": np.float64(0.6),
                                       "sensors.seed": np.int64(3),
                                       "simulation.t_end_s": np.array(0.5)})
    assert (s["piston.mass_kg"], s["sensors.seed"], s["simulation.t_end_s"]) == (0.6, 3, 0.5)
    assert type(s["sensors.seed"]) is int


def test_an_error_from_an_override_names_the_override():
    cases = [
        ({"piston.mass_kg": -1.0}, "piston.mass_kg"),
        ({"simulation.rtol": 5.0}, "simulation.rtol"),
        ({"simulation.max_step_s": 1e-5, "simulation.min_step_s": 5e-5},
         "simulation.min_step_s"),
    ]
    for overrides, key in cases:
        with pytest.raises(flpec.ScenarioError) as e:
            flpec.run("closed-loop", overrides)
        message = str(e.value)
        assert "built-in scenario" not in message, message
        assert message.startswith(f"override {key}="), message
        assert e.value.origin.startswith(f"override {key}="), e.value.origin
        assert e.value.key == key


def test_overrides_is_a_dict():
    with pytest.raises(TypeError, match="overrides is a dict"):
        flpec.run("closed-loop", ["piston.mass_kg=0.6"])
    with pytest.raises(TypeError, match="unexpected keyword argument 'mass'"):
        flpec.run("closed-loop", mass=0.6)
    # A top-level scenario key needs no dot.
    assert flpec.scenario("closed-loop", description="mine").description == "mine"
