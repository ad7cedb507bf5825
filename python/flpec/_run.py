"""Scenarios and single runs: :func:`scenario`, :func:`run` and what it returns."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import (
    TYPE_CHECKING,
    Any,
    Dict,
    Iterator,
    List,
    Mapping,
    NamedTuple,
    Optional,
    Protocol,
    Sequence,
    Tuple,
    Union,
)

import numpy as np

from . import _core
from ._core import Scenario
from ._errors import SimulationError

if TYPE_CHECKING:  # pandas is imported only when a DataFrame is asked for
    import pandas as pd

__all__ = [
    "Commands",
    "Controller",
    "Event",
    "Result",
    "ScenarioLike",
    "Trace",
    "run",
    "scenario",
    "scenarios",
]

ScenarioLike = Union[Scenario, str, "os.PathLike[str]"]
"""A :class:`Scenario`, a built-in scenario's name, or the path of a scenario file."""


def scenarios() -> List[str]:
    """The names of the built-in scenarios (``injection``, ``open-combustion``,
    ``closed-loop``, ``misfire``)."""
    return list(_core.built_in_scenarios())


def scenario(source: ScenarioLike, /, **overrides: Any) -> Scenario:
    """Load a scenario and apply overrides.

    Args:
        source: a built-in name (see :func:`scenarios`), a path to a scenario TOML file, or a
            :class:`Scenario` (the overrides then apply on top of its own).
        **overrides: dotted keys and values, exactly as the CLI's ``--set KEY=VALUE``:
            ``flpec.scenario("closed-loop", **{"piston.mass_kg": 0.6})``; ``__`` stands for a
            dot, so ``piston__mass_kg=0.6`` is the same. Values are ``bool``, ``int``,
            ``float``, ``str`` or lists of them.

    Raises:
        ScenarioError: the file cannot be read, a key is unknown, a value has the wrong type
            or is out of range (``.key``, ``.value``, ``.allowed`` say which).
    """
    return Scenario.load(source, **overrides)


class Event(NamedTuple):
    """One line of ``events.csv``: a valve lift-off or seat, a check valve opening, a command
    edge, a spark, something the controller detected."""

    t_s: float
    """When [s]."""
    event: str
    """What (``combustion_valve_lift_off``, ``pump_outlet_open``, ``injection_start``,
    ``spark``, ``end_of_pumping``, ...)."""
    detail: str
    """More, in words (may be empty)."""


class Trace(Mapping[str, np.ndarray]):
    """The trace of a run: one read-only float64 numpy array per column (``t_s`` first, units
    in every name), as ``trace.csv`` has them. The arrays are views of the memory the Rust
    run wrote (no copy).

    >>> r = flpec.run("injection")                                    # doctest: +SKIP
    >>> r.trace["pc_pa"].max()                                        # doctest: +SKIP
    """

    __slots__ = ("_data",)

    def __init__(self, names: Sequence[str], columns: Sequence[Any]) -> None:
        self._data: Dict[str, np.ndarray] = {
            name: np.asarray(column) for name, column in zip(names, columns)
        }

    def __getitem__(self, name: str) -> np.ndarray:
        return self._data[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    @property
    def columns(self) -> List[str]:
        """Column names, in order."""
        return list(self._data)

    @property
    def n_rows(self) -> int:
        """Number of rows (output instants)."""
        first = next(iter(self._data.values()), None)
        return 0 if first is None else len(first)

    def to_numpy(self) -> np.ndarray:
        """All columns as one ``(n_rows, n_columns)`` array (a copy)."""
        if not self._data:
            return np.empty((0, 0))
        return np.column_stack(list(self._data.values()))

    def to_pandas(self) -> "pd.DataFrame":
        """The trace as a DataFrame, one column per trace column (a copy)."""
        import pandas as pd

        return pd.DataFrame(self._data)

    def __repr__(self) -> str:
        return f"<flpec.Trace {self.n_rows} rows x {len(self)} columns: {', '.join(self)}>"


@dataclass(frozen=True)
class Result:
    """What :func:`run` returns."""

    scenario: Scenario
    """The scenario that ran."""
    trace: Trace
    """The trace (empty with ``trace=False``)."""
    events: List[Event]
    """The events, in time order (empty with ``events=False``)."""
    summary: Dict[str, Any]
    """``summary.json`` as plain Python objects: balances, solver statistics, every combustion
    (``combustion``) and, for the closed loop, every cycle (``cycles``)."""

    @property
    def complete(self) -> bool:
        """Whether the run reached its end time."""
        return bool(self.summary.get("complete", False))

    @property
    def failure(self) -> Optional[str]:
        """Why the run stopped early, or ``None``."""
        return self.summary.get("failure")

    def events_to_pandas(self) -> "pd.DataFrame":
        """The events as a DataFrame with columns ``t_s``, ``event``, ``detail``."""
        import pandas as pd

        return pd.DataFrame(self.events, columns=list(Event._fields))

    def __repr__(self) -> str:
        state = "complete" if self.complete else f"incomplete ({self.failure})"
        return (
            f"<flpec.Result {self.scenario.name!r}: {state}, {self.trace.n_rows} trace rows, "
            f"{len(self.events)} events>"
        )


@dataclass(frozen=True)
class Commands:
    """What a controller returns per sample: the commands held until the next one."""

    injector_open: bool = False
    """The air/fuel injector is open."""
    spark: bool = False
    """The spark: ``True`` for one sample per cycle (its rising edge ignites the charge)."""
    exhaust_open: bool = False
    """The exhaust solenoid is energised."""


class Controller(Protocol):
    """A controller written in Python, for :func:`run` ``(controller=...)``.

    ``on_sample`` is called at each sensor sample instant with what the real controller would
    read (noisy, filtered; NaN for a missing reading) and returns the commands to hold until
    the next sample: :class:`Commands`, or a tuple ``(injector_open, spark, exhaust_open)``.
    A plain function with the same signature works too.
    """

    def on_sample(
        self, t_s: float, pc_pa: float, pe_pa: float, pp_pa: float, ps_pa: float
    ) -> Union[Commands, Tuple[bool, bool, bool]]:
        """Sample time [s]; sensed P_c, P_e, P_p [Pa]; P_s [Pa] (NaN: no reservoir sensor)."""
        ...


def _as_scenario(source: ScenarioLike, overrides: Mapping[str, Any]) -> Scenario:
    return Scenario.load(source, **overrides)


def run(
    scenario: ScenarioLike,
    /,
    *,
    controller: Optional[Any] = None,
    trace: bool = True,
    events: bool = True,
    check: bool = True,
    **overrides: Any,
) -> Result:
    """Simulate a scenario. The GIL is released while Rust runs, so Python threads running
    simulations run in parallel.

    Args:
        scenario: a :class:`Scenario`, a built-in name or a scenario file.
        controller: run this Python :class:`Controller` in the loop instead of the one the
            scenario chooses (``[controller] type``).
        trace: record the trace (``False`` saves memory in large studies).
        events: record the events.
        check: raise :class:`SimulationError` if the run stops before its end time (the
            partial result is its ``.result``); with ``False``, return it (``.complete`` is
            ``False``).
        **overrides: dotted keys and values applied to the scenario (see :func:`scenario`).

    Returns:
        the trace, the events and the summary.

    Raises:
        ScenarioError: bad scenario or override.
        SimulationError: the run could not start, or (with ``check``) stopped part-way.
        Exception: whatever the Python controller raised (the run stops there).
    """
    sc = _as_scenario(scenario, overrides)
    names, columns, lines, summary_json = _core.run(sc, controller, trace, events)
    result = Result(
        scenario=sc,
        trace=Trace(names, columns),
        events=[Event(*line) for line in lines],
        summary=json.loads(summary_json),
    )
    if check and not result.complete:
        t = result.summary.get("t_reached_s")
        raise SimulationError(
            f"{sc.name}: the run stopped at t = {t} s of {sc.t_end_s} s: {result.failure}",
            t_s=t,
            result=result,
        )
    return result
