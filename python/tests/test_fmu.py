"""`flpec fmu` under fmpy (from PyPI): the FMUs of both FMI versions, closed loop and plant
only, pass fmpy's validation; the closed-loop FMU gives `flpec run`'s trace (every column
within 1e-9 relative, at the same instants); a start value is a `--set`; the plant-only FMU
driven by a run's commands reproduces that run; bad input is an error naming the key; no FMU
carries a path of the machine that built it; with a reservoir, the input `load_mdot_kg_per_s`
draws as a scenario's constant `[[loads]]` does; get-state, step, set-state, step again gives
the first step's outputs bit for bit. Run by .ci/fmu.sh (skipped without fmpy)."""

from __future__ import annotations

import os
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import read_model_description, simulate_fmu, extract  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
T_END_S = 1.0
DT_S = 1e-4  # the scenario's output interval and sample period
COMMANDS = ["injector_open", "exhaust_open", "spark"]


def build_fmu(cli: str, out: Path, *args: str) -> Path:
    subprocess.run([cli, "fmu", "closed-loop", *args, "--out", str(out)], check=True)
    return out


@pytest.fixture(scope="module")
def fmus(flpec_cli, tmp_path_factory) -> dict:
    d = tmp_path_factory.mktemp("fmus")
    return {
        (fmi, plant): build_fmu(
            flpec_cli, d / f"fmi{fmi}-{plant}.fmu", "--fmi", str(fmi),
            *(["--plant-only"] if plant == "plant" else []),
        )
        for fmi in (2, 3)
        for plant in ("loop", "plant")
    }


def run_trace(cli: str, out: Path, *sets: str) -> np.ndarray:
    flags = [f for s in sets for f in ("--set", s)]
    subprocess.run(
        [cli, "run", "closed-loop", "--out", str(out), "--no-plots", "--quiet", *flags],
        check=True,
    )
    return np.genfromtxt(out / "trace.csv", delimiter=",", names=True)


@pytest.fixture(scope="module")
def reference(flpec_cli, tmp_path_factory) -> np.ndarray:
    return run_trace(flpec_cli, tmp_path_factory.mktemp("run") / "closed-loop")


def assert_same_trace(result, trace: np.ndarray) -> None:
    """Same instants (to the importer's accumulated-time rounding), every column within 1e-9
    relative (exact where the run's value is 0: the commands, and a zero is a zero)."""
    assert len(result) == len(trace), (len(result), len(trace))
    np.testing.assert_allclose(result["time"], trace["t_s"], rtol=0, atol=1e-12)
    for column in trace.dtype.names[1:]:
        np.testing.assert_allclose(
            np.asarray(result[column], dtype=float), trace[column], rtol=1e-9, atol=0,
            err_msg=column,
        )


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("plant", ["loop", "plant"])
def test_fmpy_finds_no_problem(fmus, fmi, plant):
    assert validate_fmu(str(fmus[fmi, plant])) == []
    md = read_model_description(str(fmus[fmi, plant]))
    names = {v.name: v for v in md.modelVariables}
    assert names["piston.mass_kg"].causality == "parameter"
    assert names["piston.mass_kg"].unit == "kg"
    assert names["pp_pa"].causality == "output" and names["pp_pa"].unit == "Pa"
    assert names["pumped_mass_kg"].causality == "output"
    for c in COMMANDS:
        assert names[c].type == "Boolean"
        assert names[c].causality == ("input" if plant == "plant" else "output")


@pytest.mark.parametrize("fmi", [2, 3])
def test_closed_loop_fmu_is_flpec_run(fmus, reference, fmi):
    result = simulate_fmu(
        str(fmus[fmi, "loop"]), stop_time=T_END_S, output_interval=DT_S,
        output=list(reference.dtype.names[1:]),
    )
    assert_same_trace(result, reference)


def test_a_start_value_is_a_set_flag(fmus, flpec_cli, tmp_path):
    t_end = 0.3
    heavy = run_trace(
        flpec_cli, tmp_path / "heavy", "piston.mass_kg=0.6", f"simulation.t_end_s={t_end}"
    )
    light = run_trace(flpec_cli, tmp_path / "light", f"simulation.t_end_s={t_end}")
    result = simulate_fmu(
        str(fmus[2, "loop"]), stop_time=t_end, output_interval=DT_S,
        start_values={"piston.mass_kg": 0.6}, output=list(heavy.dtype.names[1:]),
    )
    assert_same_trace(result, heavy)
    assert not np.allclose(heavy["xv_m"], light["xv_m"])  # the mass does change the run


def test_plant_only_driven_by_the_runs_commands_is_the_run(fmus, reference, tmp_path):
    path = str(fmus[2, "plant"])
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [c for c in reference.dtype.names[1:] if c not in COMMANDS]
    real_vrs = [vr[c] for c in outputs]
    command_vrs = [vr[c] for c in COMMANDS]
    fmu = FMU2Slave(
        guid=md.guid, unzipDirectory=extract(path, str(tmp_path / "x")),
        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant",
    )
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0, stopTime=T_END_S)
    fmu.enterInitializationMode()
    commands = lambda k: [bool(reference[c][k]) for c in COMMANDS]  # noqa: E731
    fmu.setBoolean(command_vrs, commands(0))
    fmu.exitInitializationMode()
    got = np.empty((len(reference), len(outputs)))
    t = 0.0
    for k in range(len(reference)):
        if k > 0:
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=DT_S)
            t = k * DT_S
            fmu.setBoolean(command_vrs, commands(k))  # held from this sample instant on
        got[k] = fmu.getReal(real_vrs)
    fmu.terminate()
    fmu.freeInstance()
    assert int(reference["spark"].sum()) >= 5  # the run holds sparks: the test means something
    for j, column in enumerate(outputs):
        np.testing.assert_allclose(got[:, j], reference[column], rtol=1e-9, atol=0, err_msg=column)


def test_a_parameter_out_of_range_is_an_fmi_error_naming_it(fmus, capfd):
    with pytest.raises(Exception) as e:
        simulate_fmu(str(fmus[2, "loop"]), stop_time=0.01, start_values={"piston.mass_kg": 1e9})
    assert "fmi2ExitInitializationMode" in str(e.value) or "Error" in type(e.value).__name__
    logged = capfd.readouterr()
    assert "piston.mass_kg = 1e9" in logged.out + logged.err


def test_a_bad_scenario_exits_2_with_one_line(flpec_cli, tmp_path):
    out = tmp_path / "bad.fmu"
    p = subprocess.run(
        [flpec_cli, "fmu", "closed-loop", "--set", "piston.mass_kg=1e9", "--out", str(out)],
        capture_output=True, text=True,
    )
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "piston.mass_kg" in lines[0], p.stderr
    assert not out.exists()


def test_no_fmu_carries_a_path_of_the_build_machine(fmus):
    paths = {str(REPO), os.path.expanduser("~"), os.environ.get("CARGO_HOME", "")} - {"", "/"}
    for fmu in fmus.values():
        with zipfile.ZipFile(fmu) as z:
            for member in z.namelist():
                data = z.read(member)
                for p in paths:
                    assert p.encode() not in data, f"{fmu.name}:{member} holds {p}"


# --- the load as an input (a scenario with a reservoir) ----------------------------------------

DEMAND_KG_PER_S = 4e-4
FILL = ["reservoir.initial_pressure_pa=600000"]  # `fill` started at its set point
T_FILL_S = 0.2
LOAD_DEMAND = "load_mdot_kg_per_s"


@pytest.fixture(scope="module")
def fill_fmus(flpec_cli, tmp_path_factory) -> dict:
    d = tmp_path_factory.mktemp("fill-fmus")
    sets = [f for s in FILL for f in ("--set", s)]
    out = {}
    for fmi in (2, 3):
        for plant in ("loop", "plant"):
            out[fmi, plant] = d / f"fill-fmi{fmi}-{plant}.fmu"
            subprocess.run(
                [flpec_cli, "fmu", "fill", *sets, "--fmi", str(fmi), "--out", str(out[fmi, plant]),
                 *(["--plant-only"] if plant == "plant" else [])],
                check=True,
            )
    return out


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("plant", ["loop", "plant"])
def test_with_a_reservoir_the_load_is_an_input(fill_fmus, fmus, fmi, plant):
    assert validate_fmu(str(fill_fmus[fmi, plant])) == []
    v = {v.name: v for v in read_model_description(str(fill_fmus[fmi, plant])).modelVariables}
    d = v[LOAD_DEMAND]
    assert (d.type, d.causality, d.variability) == ("Real" if fmi == 2 else "Float64", "input",
                                                    "continuous")
    assert float(d.start) == 0.0 and d.unit == "kg/s"
    no_reservoir = read_model_description(str(fmus[fmi, plant])).modelVariables
    assert LOAD_DEMAND not in {v.name for v in no_reservoir}


@pytest.fixture(scope="module")
def constant_load_run(flpec_cli, tmp_path_factory) -> np.ndarray:
    """`flpec run` of `fill` with an equal constant demand as a `[[loads]]` of kind "profile"
    (a demanded flow; its regulator at the atmosphere, as the input's)."""
    d = tmp_path_factory.mktemp("constant-load")
    (d / "constant.csv").write_text(f"t_s,mdot_kg_per_s\n0,{DEMAND_KG_PER_S}\n")
    text = (REPO / "scenarios" / "fill.toml").read_text()
    text += '\n[[loads]]\nkind = "profile"\nprofile_csv = "constant.csv"\nregulator_pa = 101325\n'
    (d / "fill-loaded.toml").write_text(text)
    flags = [f for s in FILL + [f"simulation.t_end_s={T_FILL_S}"] for f in ("--set", s)]
    subprocess.run(
        [flpec_cli, "run", str(d / "fill-loaded.toml"), "--out", str(d / "out"), "--no-plots",
         "--quiet", *flags],
        check=True,
    )
    return np.genfromtxt(d / "out" / "trace.csv", delimiter=",", names=True)


@pytest.mark.parametrize("fmi", [2, 3])
def test_an_input_drawing_a_constant_flow_is_a_constant_load(fill_fmus, constant_load_run, fmi):
    ref = constant_load_run
    # One row: fmpy holds it. (Between two rows fmpy interpolates a continuous input, and
    # (1 - w) v + w v lands an ulp off v at some instants: each is a new value of the
    # piecewise-constant input, so the FMU restarts its integrator there, which a run with a
    # constant load does not.)
    table = np.array([(0.0, DEMAND_KG_PER_S)], dtype=[("time", float), (LOAD_DEMAND, float)])
    result = simulate_fmu(
        str(fill_fmus[fmi, "loop"]), stop_time=T_FILL_S, output_interval=1e-3, input=table,
        output=["p_reservoir_pa", "mdot_load_kg_per_s"],
    )
    assert len(result) == len(ref)
    np.testing.assert_allclose(result["time"], ref["t_s"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(result["p_reservoir_pa"], ref["p_reservoir_pa"], rtol=1e-9, atol=0)
    # It means something: the flow is drawn, and without it the reservoir would stand higher
    # at 40 ms (before the controller's first injection answers the fall).
    np.testing.assert_allclose(result["mdot_load_kg_per_s"][1:], DEMAND_KG_PER_S, rtol=1e-12)
    unloaded = simulate_fmu(str(fill_fmus[fmi, "loop"]), stop_time=T_FILL_S, output_interval=1e-3,
                            output=["p_reservoir_pa"])
    assert unloaded["p_reservoir_pa"][40] > result["p_reservoir_pa"][40] + 1e3


def test_a_negative_demand_is_an_fmi_error_naming_the_input(fill_fmus, tmp_path, capfd):
    path = str(fill_fmus[2, "plant"])
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path, str(tmp_path / "x")),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="neg")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0, stopTime=0.01)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    with pytest.raises(Exception):
        fmu.setReal([vr[LOAD_DEMAND]], [-1e-4])
    logged = capfd.readouterr()
    assert f"{LOAD_DEMAND} (value reference {vr[LOAD_DEMAND]}) = -0.0001" in logged.out + logged.err
    fmu.setReal([vr[LOAD_DEMAND]], [1e-4])  # the instance goes on
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    fmu.terminate()
    fmu.freeInstance()


# --- FMU state: get, step, set, step again ------------------------------------------------------


def open_slave(path: Path, tmp: Path, fmi: int):
    from fmpy.fmi3 import FMU3Slave

    md = read_model_description(str(path))
    cls = FMU2Slave if fmi == 2 else FMU3Slave
    fmu = cls(guid=md.guid, unzipDirectory=extract(str(path), str(tmp)), instanceName="state",
              modelIdentifier=md.coSimulation.modelIdentifier)
    fmu.instantiate()
    if fmi == 2:
        fmu.setupExperiment(startTime=0.0, stopTime=T_END_S)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        get, get_state, set_state, free = (fmu.getReal, fmu.getFMUstate, fmu.setFMUstate,
                                           fmu.freeFMUstate)
    else:
        fmu.enterInitializationMode(startTime=0.0, stopTime=T_END_S)
        fmu.exitInitializationMode()
        get, get_state, set_state, free = (fmu.getFloat64, fmu.getFMUState, fmu.setFMUState,
                                           fmu.freeFMUState)
    assert md.coSimulation.canGetAndSetFMUstate
    reals = [v.valueReference for v in md.modelVariables
             if v.causality == "output" and v.type in ("Real", "Float64")]
    return fmu, md, reals, get, get_state, set_state, free


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("plant", ["loop", "plant"])
def test_set_state_then_step_is_the_first_step_bit_for_bit(fmus, fmi, plant, tmp_path):
    fmu, md, reals, get, get_state, set_state, free = open_slave(fmus[fmi, plant], tmp_path, fmi)
    vr = {v.name: v.valueReference for v in md.modelVariables}

    def step(t: float, n: int) -> np.ndarray:
        """`n` steps of 1e-4 s from `t` (plant only: an injection and a spark in between)."""
        out = []
        for k in range(n):
            if plant == "plant":
                fmu.setBoolean([vr["injector_open"], vr["spark"]], [k < 20, k == 40])
            fmu.doStep(currentCommunicationPoint=t + k * DT_S, communicationStepSize=DT_S)
            out.append(get(reals))
        return np.array(out)

    step(0.0, 200)  # 20 ms in: the loop is firing
    state = get_state()
    first = step(0.02, 100)
    set_state(state)
    again = step(0.02, 100)
    assert np.array_equal(first.view(np.uint64), again.view(np.uint64))
    # It means something: the window moves the plant (and the spark fires in it).
    assert not np.array_equal(first[0], first[-1])
    get_state_into = get_state()  # a second state, and freeing both, are fine
    free(get_state_into)
    free(state)
    fmu.terminate()
    fmu.freeInstance()
