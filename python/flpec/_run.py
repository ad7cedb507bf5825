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

from . import _core, _overrides
from ._core import Scenario
from ._errors import SimulationError
from ._progress import ProgressLike, reporter

if TYPE_CHECKING:  # pandas and xarray are imported only when a frame is asked for
    import pandas as pd
    import xarray as xr

__all__ = [
    "Commands",
    "Controller",
    "Event",
    "Result",
    "ScenarioLike",
    "Trace",
    "BOOLEAN_COLUMNS",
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


def scenario(
    source: ScenarioLike, /, overrides: Optional[Mapping[str, Any]] = None, **keywords: Any
) -> Scenario:
    """Load a scenario and apply overrides.

    Args:
        source: a built-in name (see :func:`scenarios`), a path to a scenario TOML file, or a
            :class:`Scenario` (the overrides then apply on top of its own).
        overrides: dotted keys and values, exactly as the CLI's ``--set KEY=VALUE``, applied
            in order: ``flpec.scenario("closed-loop", {"piston.mass_kg": 0.6})``. Values are
            ``bool``, ``int``, ``float``, ``str`` or lists of them (numpy scalars and arrays
            are taken as the Python values they hold).
        **keywords: more overrides, with ``__`` for the dot: ``piston__mass_kg=0.6``.

    Raises:
        ScenarioError: the file cannot be read, a key is unknown, a value has the wrong type
            or is out of range (``.key``, ``.value``, ``.allowed`` say which; ``.origin`` names
            the override that gave the value).
        TypeError: a keyword that is not a scenario key.
    """
    base = Scenario.load(source)
    sets = _overrides.collect("flpec.scenario", base, overrides, keywords, ())
    return base.with_(sets) if sets else base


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


BOOLEAN_COLUMNS = ("injector_open", "exhaust_open", "spark")
"""Trace columns that hold a command (0 or 1 in ``trace.csv``): booleans in
:meth:`Trace.to_pandas` and :meth:`Trace.to_xarray`."""


def _unit(name: str) -> str:
    """The unit a column's name ends with (``pc_pa`` -> ``Pa``), or ``""``."""
    units = {
        "_s": "s", "_pa": "Pa", "_m3": "m^3", "_m": "m", "_m_s": "m/s", "_kg": "kg",
        "_j": "J", "_k": "K", "_w": "W", "_hz": "Hz", "_kg_s": "kg/s", "_m3_s": "m^3/s",
    }
    for suffix in sorted(units, key=len, reverse=True):
        if name.endswith(suffix):
            return units[suffix]
    return ""


class Trace(Mapping[str, np.ndarray]):
    """The trace of a run: one float64 numpy array per column (``t_s`` first, units in every
    name), as ``trace.csv`` has them; ``trace["pp_pa"]`` or ``trace.pp_pa``.

    Each array is a view of the memory the Rust run wrote: ``np.asarray(trace["pp_pa"])`` is
    the same buffer, with no copy (its ``.base`` is the Rust column that owns it). The arrays
    are read-only because every access returns that same buffer: writing into one would
    change the recorded trace under every other holder of the result (and of the DataFrames
    made from it later). ``trace["pp_pa"].copy()`` is a writable array of your own.

    >>> r = flpec.run("injection")                                    # doctest: +SKIP
    >>> r.trace.pc_pa.max()                                           # doctest: +SKIP
    """

    __slots__ = ("_data",)

    def __init__(self, names: Sequence[str], columns: Sequence[Any]) -> None:
        self._data: Dict[str, np.ndarray] = {}
        for name, column in zip(names, columns):
            values = np.asarray(column)
            if values.flags["WRITEABLE"]:  # an unpickled copy: read-only as the original
                values.flags["WRITEABLE"] = False
            self._data[name] = values

    def __reduce__(self) -> Tuple[Any, ...]:
        # Pickled (to a Dask worker, to a file) as plain numpy arrays: the Rust columns stay
        # in this process; the copy is read-only too.
        return (Trace, (list(self._data), [np.array(v) for v in self._data.values()]))

    def __copy__(self) -> "Trace":
        return self  # immutable, as a tuple: a copy is the same trace

    def __getitem__(self, name: str) -> np.ndarray:
        return self._data[name]

    def __getattr__(self, name: str) -> np.ndarray:
        if name.startswith("_"):  # not a column: copy and pickle look these up before _data
            raise AttributeError(name)
        try:
            return self._data[name]
        except KeyError:
            raise AttributeError(
                f"the trace has no column {name!r}; its columns: {', '.join(self._data)}"
            ) from None

    def __dir__(self) -> List[str]:
        return sorted(set(super().__dir__()) | set(self._data))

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
        """All columns as one ``(n_rows, n_columns)`` float64 array (a copy)."""
        if not self._data:
            return np.empty((0, 0))
        return np.column_stack(list(self._data.values()))

    def _typed(self) -> Dict[str, np.ndarray]:
        return {
            name: (values != 0.0) if name in BOOLEAN_COLUMNS else values
            for name, values in self._data.items()
            if name != "t_s"
        }

    def to_pandas(self) -> "pd.DataFrame":
        """The trace as a DataFrame indexed by time (``t_s`` [s]), one column per other trace
        column; ``injector_open``, ``exhaust_open`` and ``spark`` as booleans (a copy)."""
        import pandas as pd

        index = pd.Index(np.array(self._data.get("t_s", [])), name="t_s")
        return pd.DataFrame(self._typed(), index=index)

    def to_xarray(self) -> "xr.Dataset":
        """The trace as an ``xarray.Dataset`` on the dimension ``t_s`` [s], one variable per
        column with its unit in ``attrs["units"]``; the commands as booleans (a copy).

        Raises:
            ImportError: xarray is not installed (``pip install xarray``).
        """
        try:
            import xarray as xr
        except ImportError as e:
            raise ImportError(
                "Trace.to_xarray() needs xarray, which is not installed: pip install xarray "
                "(or use Trace.to_pandas())"
            ) from e
        t = np.array(self._data.get("t_s", []))
        variables = {
            name: ("t_s", values, {"units": "1" if name in BOOLEAN_COLUMNS else _unit(name)})
            for name, values in self._typed().items()
        }
        return xr.Dataset(variables, coords={"t_s": ("t_s", t, {"units": "s"})})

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

    @property
    def cycles(self) -> "pd.DataFrame":
        """The controller's cycles (``summary["cycles"]``) as a DataFrame, one row per cycle
        (spark to spark) indexed by the cycle's ``index``, its columns the keys of
        ``summary.json`` with their units in their names (``t_spark_s``, ``period_s``,
        ``injection_duration_s``, ``max_pp_pa``, ``pumped_mass_kg``, the energy breakdown
        ``fuel_energy_j``, ``piston_work_j``, ...); a missing value (``null``) is NaN or None.
        Empty for scenarios without a controller cycle (injection, open combustion). A new
        frame on every access."""
        import pandas as pd

        rows = self.summary.get("cycles") or []
        frame = pd.DataFrame.from_records(rows)
        if "index" in frame:
            frame = frame.set_index("index")
        return frame

    @property
    def combustions(self) -> "pd.DataFrame":
        """Every spark's combustion (``summary["combustion"]``) as a DataFrame, one row per
        spark indexed from 0 (``spark``): ``t_spark_s``, ``charge_kg``, ``ec_j``,
        ``heat_released_j``, ``peak_pc_pa``, ``t_peak_pc_s``, ``valve_liftoff_s``,
        ``valve_seat_s``, ``max_valve_lift_m``. A new frame on every access."""
        import pandas as pd

        frame = pd.DataFrame.from_records(self.summary.get("combustion") or [])
        frame.index.name = "spark"
        return frame

    @property
    def supply(self) -> "Optional[pd.Series]":
        """With a finite reservoir, the ``supply`` block of ``summary.json`` (how the
        reservoir was held and what the air cost: ``reservoir_mean_pa``,
        ``fraction_in_band``, ``net_air_made_kg``, ``fuel_energy_per_kg_delivered_j``, ...) as
        a Series named by the scenario; ``None`` without a reservoir. It is one record per
        run, not per cycle: ``pd.DataFrame([r1.supply, r2.supply])`` tabulates several runs."""
        import pandas as pd

        block = self.summary.get("supply")
        if block is None:
            return None
        return pd.Series(block, name=self.summary.get("scenario"), dtype=object).infer_objects()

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


_RUN_OPTIONS = ("controller", "trace", "events", "check", "progress", "overrides")


def run(
    scenario: ScenarioLike,
    /,
    overrides: Optional[Mapping[str, Any]] = None,
    *,
    controller: Optional[Any] = None,
    trace: bool = True,
    events: bool = True,
    check: bool = True,
    progress: ProgressLike = False,
    **keywords: Any,
) -> Result:
    """Simulate a scenario. The GIL is released while Rust runs, so Python threads running
    simulations run in parallel.

    Args:
        scenario: a :class:`Scenario`, a built-in name or a scenario file.
        overrides: dotted keys and values applied to the scenario first, as the CLI's
            ``--set``: ``flpec.run("closed-loop", {"piston.mass_kg": 0.6})``.
        controller: run this Python :class:`Controller` in the loop instead of the one the
            scenario chooses (``[controller] type``).
        trace: record the trace (``False`` saves memory in large studies).
        events: record the events.
        check: raise :class:`SimulationError` if the run stops before its end time (the
            partial result is its ``.result``); with ``False``, return it (``.complete`` is
            ``False``).
        progress: ``True`` for a progress bar of the simulated time (tqdm when installed,
            else a line on stderr), or a callable ``progress(t_s, t_end_s)`` called every
            0.1 s of simulated time at the default 10 kHz sampling and at the end (if it
            raises, the run stops and the exception propagates).
        **keywords: more overrides, with ``__`` for the dot (``piston__mass_kg=0.6``).

    Returns:
        the trace, the events and the summary (and :attr:`Result.cycles`,
        :attr:`Result.combustions`, :attr:`Result.supply` as pandas objects).

    Raises:
        ScenarioError: bad scenario or override (the message names the override).
        TypeError: a keyword that is neither an option above nor a scenario key.
        SimulationError: the run could not start, or (with ``check``) stopped part-way.
        Exception: whatever the Python controller raised (the run stops there).
    """
    base = Scenario.load(scenario)
    sets = _overrides.collect("flpec.run", base, overrides, keywords, _RUN_OPTIONS)
    sc = base.with_(sets) if sets else base
    bar = reporter(progress, "ms", f"{sc.name} (simulated)", scale=1e3)
    try:
        names, columns, lines, summary_json = _core.run(
            sc, controller, trace, events, bar if bar.active else None
        )
    finally:
        bar.close()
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
