"""A controller written in Python: in the Rust run loop, and driving the plant stepper."""

from __future__ import annotations

import math

import numpy as np
import pytest

import flpec


class OpenLoopSchedule:
    """The injection scenario's open-loop schedule, in Python: injector open on samples
    [round(start / dt), round((start + duration) / dt)), one spark pulse at round(spark / dt);
    counted in samples, as flpec-control's Schedule."""

    def __init__(self, scenario: flpec.Scenario):
        dt = 1.0 / scenario.get("sensors.sample_rate_hz")
        start = scenario.get("schedule.injection_start_s")
        duration = scenario.get("schedule.injection_duration_s")
        spark = scenario.get("schedule.spark_s", None)
        index = lambda t: math.floor(t / dt + 0.5)  # half away from zero, as Rust's round
        self.open_from, self.open_until = index(start), index(start + duration)
        self.spark_at = None if spark is None else index(spark)
        self.k = 0

    def on_sample(self, t_s, pc_pa, pe_pa, pp_pa, ps_pa):
        k, self.k = self.k, self.k + 1
        return flpec.Commands(
            injector_open=self.open_from <= k < self.open_until, spark=k == self.spark_at
        )


def drive(plant: flpec.Plant, controller, output_interval_s: float) -> np.ndarray:
    """The run loop written in Python over the stepper: samples at k dt and trace rows at
    j dt_out (a sample before a row at the same instant), commands held between samples."""
    dt, t_end = plant.sample_period_s, plant.t_end_s
    rows, k, j, held = [], 0, 0, flpec.Commands()
    while True:
        ts, to = k * dt, j * output_interval_s
        if abs(to - t_end) < 1e-9 * output_interval_s:
            to = t_end
        if ts < t_end and (ts <= to or to > t_end):
            k += 1
            plant.advance_to(ts)
            held = controller.on_sample(*plant.sense())
            plant.apply(
                injector_open=held.injector_open, spark=held.spark, exhaust_open=held.exhaust_open
            )
        elif to <= t_end:
            j += 1
            plant.advance_to(to)
            rows.append([to, *plant.outputs().values(), held.injector_open, held.spark])
        else:
            return np.array(rows, dtype=float)


@pytest.mark.parametrize("name", ["injection", "open-combustion"])
def test_python_schedule_in_the_loop_reproduces_the_trace(name):
    reference = flpec.run(name)
    mine = flpec.run(name, controller=OpenLoopSchedule(reference.scenario))
    assert mine.trace.columns == reference.trace.columns
    for column in reference.trace.columns:
        np.testing.assert_array_equal(mine.trace[column], reference.trace[column], err_msg=column)
    assert mine.summary["combustion"] == reference.summary["combustion"]


def test_python_schedule_driving_the_stepper_reproduces_the_injection_trace():
    reference = flpec.run("injection")
    s = reference.scenario
    plant = flpec.Plant(s)
    rows = drive(plant, OpenLoopSchedule(s), s.get("simulation.output_interval_s"))
    np.testing.assert_array_equal(rows, reference.trace.to_numpy())
    assert plant.t_s == s.t_end_s


def test_a_function_and_tuples_work_as_a_controller():
    calls = []

    def pulse(t_s, pc_pa, pe_pa, pp_pa, ps_pa):
        calls.append(t_s)
        return (t_s < 0.01, False, False)

    r = flpec.run("injection", controller=pulse)
    assert len(calls) == 450 and calls[1] == pytest.approx(1e-4)
    assert [e.event for e in r.events if e.event.startswith("injection")] == [
        "injection_start",
        "injection_stop",
    ]


def test_the_controller_sees_sensed_values():
    seen = []

    def watch(t_s, pc_pa, pe_pa, pp_pa, ps_pa):
        seen.append((pc_pa, pp_pa, ps_pa))
        return (False, False, False)

    flpec.run("closed-loop", controller=watch, **{"simulation.t_end_s": 0.01})
    pc, pp, ps = np.array(seen).T
    assert np.all(np.isnan(ps))  # no reservoir sensor
    assert np.std(pp) > 100.0  # the pump sensor is noisy
    assert np.all(np.abs(pc - 101325.0) < 1.0)  # the chamber sensor is not


def test_what_the_controller_raises_reaches_the_caller():
    def failing(t_s, *pressures):
        if t_s >= 0.005:
            raise ZeroDivisionError("controller bug")
        return (True, False, False)

    with pytest.raises(ZeroDivisionError, match="controller bug"):
        flpec.run("closed-loop", controller=failing)
    with pytest.raises(TypeError, match="injector_open"):
        flpec.run("injection", controller=lambda *a: "open")
    with pytest.raises(TypeError):
        flpec.run("injection", controller=42)


def test_the_stepper_applies_the_scenarios_misfire_fault():
    plant = flpec.Plant("open-combustion", **{"faults.misfire_sparks": [0]})
    plant.apply(injector_open=True)
    plant.advance_to(0.04)
    plant.apply(injector_open=False, spark=True)
    assert plant.apply(spark=False) is None
    events = [e[1] for e in plant.drain_events()]
    assert "misfire" in events and "spark" not in events
    fired = flpec.Plant("open-combustion")
    fired.apply(injector_open=True)
    fired.advance_to(0.04)
    ignition = fired.apply(injector_open=False, spark=True)
    assert ignition["fired"] and ignition["charge_energy_j"] > 0
    fired.advance_to(0.0405)
    assert fired.pressures()[0] > 3e5  # burning
    fired.advance_to(0.05)
    assert fired.outputs()["heat_released_j"] > 0.5 * ignition["charge_energy_j"]
    assert fired.balance()["mass"]["relative"] < 1e-6
