"""Type stubs of the Rust extension module ``flpec._core`` (python/src)."""

import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union, final

__all__ = [
    "Scenario",
    "Column",
    "Plant",
    "Study",
    "built_in_scenarios",
    "run",
    "run_to_dir",
    "sobol_indices",
    "__version__",
]
__version__: str

_Source = Union["Scenario", str, "os.PathLike[str]"]

@final
class Scenario:
    """A validated scenario: a built-in or a file, with dotted-key overrides applied exactly as
    the CLI's ``--set KEY=VALUE``. Immutable; :meth:`with_` returns a new one. Pickles (to Dask
    workers) as its base text and overrides."""

    @staticmethod
    def load(
        source: _Source, overrides: Optional[Dict[str, Any]] = None, /, **kwargs: Any
    ) -> Scenario:
        """A built-in scenario by name, or a scenario file, with ``overrides`` (a dict of dotted
        keys) and then the keywords (``__`` for ``.``) applied."""
    @staticmethod
    def from_toml(text: str, /, origin: str = "<string>", **overrides: Any) -> Scenario:
        """Scenario TOML text (``origin`` names it in errors), with ``overrides`` applied."""
    @staticmethod
    def _from_parts(
        origin: str, text: str, sets: List[Union[str, Tuple[str, Any]]], source: Optional[str] = None
    ) -> Scenario: ...
    def with_(self, overrides: Optional[Dict[str, Any]] = None, /, **kwargs: Any) -> Scenario:
        """This scenario with more overrides (a dict of dotted keys, or keywords with ``__``
        for ``.``)."""
    def get(self, key: str, default: Any = None) -> Any:
        """The value at dotted ``key`` (a section gives a dict), or ``default``."""
    def __getitem__(self, key: str, /) -> Any:
        """The value at dotted ``key``; ``KeyError`` if absent."""
    def __contains__(self, key: str, /) -> bool: ...
    def to_dict(self) -> Dict[str, Any]:
        """Every value, sections as dicts."""
    def to_toml(self) -> str:
        """The fully resolved scenario as TOML (a valid scenario file)."""
    def save(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Write :meth:`to_toml` to ``path``."""
    @property
    def name(self) -> str: ...
    @property
    def kind(self) -> str:
        """``"injection"``, ``"open-combustion"`` or ``"closed-loop"``."""
    @property
    def description(self) -> str: ...
    @property
    def origin(self) -> str:
        """``"built-in scenario NAME"``, the file's path, or the ``origin`` given."""
    @property
    def overrides(self) -> Tuple[str, ...]:
        """The overrides applied, in order, as ``KEY=VALUE``."""
    @property
    def t_end_s(self) -> float:
        """End time [s]."""
    def __eq__(self, other: object, /) -> bool: ...

@final
class Column:
    """One trace column owned by Rust; ``numpy.asarray(column)`` views it without a copy."""

    @property
    def __array_interface__(self) -> Dict[str, Any]: ...
    def __len__(self) -> int: ...

@final
class Plant:
    """The plant stepper: the engine, its integrator and its state, advanced from Python, with
    the scenario's sensors (noise, dropout) and faults (misfires)."""

    def __new__(
        cls, scenario: _Source, overrides: Optional[Dict[str, Any]] = None, /, **kwargs: Any
    ) -> Plant: ...
    def advance_to(self, t_s: float) -> None:
        """Integrate to ``t_s`` [s] (GIL released). ``SimulationError`` if it cannot."""
    def apply(
        self,
        *,
        injector_open: Optional[bool] = None,
        exhaust_open: Optional[bool] = None,
        spark: Optional[bool] = None,
    ) -> Optional[Dict[str, Any]]:
        """Hold new commands from now on (``None`` keeps one). A rising spark returns the
        ignition: ``{"t_s", "fired", "charge_kg", "charge_energy_j", "chamber_mass_kg"}``."""
    def outputs(self) -> Dict[str, float]:
        """The true outputs now: the trace's plant columns by name."""
    def pressures(self) -> Tuple[float, float, float]:
        """True ``(P_c, P_e, P_p)`` [Pa] now."""
    def sense(self) -> Tuple[float, float, float, float, float]:
        """What the sensors read now: ``(t_s, pc_pa, pe_pa, pp_pa, ps_pa)``."""
    def drain_events(self) -> List[Tuple[float, str, str]]:
        """``(t_s, event, detail)`` since the last call, named as in ``events.csv``."""
    def balance(self) -> Dict[str, Dict[str, float]]:
        """Mass and first-law balances from the start to now."""
    def stats(self) -> Dict[str, Any]:
        """The integrator's work counters."""
    @property
    def t_s(self) -> float: ...
    @property
    def t_end_s(self) -> float: ...
    @property
    def sample_period_s(self) -> float: ...
    @property
    def output_names(self) -> List[str]: ...
    @property
    def actuators(self) -> Dict[str, bool]: ...
    @property
    def scenario(self) -> Scenario: ...

@final
class Study:
    """A design study of flpec-study over a base scenario, with its plan; pickles (to Dask
    workers) as its arguments."""

    def __new__(
        cls,
        base: Scenario,
        varies: Sequence[str],
        design: str,
        seed: int = 1,
        sensor_seed: Optional[str] = None,
        sensitivity: bool = False,
        replaced: Sequence[Tuple[int, Sequence[float]]] = ...,
    ) -> Study: ...
    @property
    def columns(self) -> List[str]: ...
    @property
    def n_runs(self) -> int: ...
    @property
    def replaced(self) -> bool:
        """Whether some key's values were replaced (the study runs by ``run_indices``)."""
    def unit_points(self) -> List[List[float]]:
        """The design coordinates in [0, 1] of every run, one per design dimension."""
    def describe(self) -> str:
        """The resolved study as JSON."""
    def run(
        self, threads: int = 0, progress: Optional[Callable[[int, int, int], Any]] = None
    ) -> List[Tuple[Any, ...]]:
        """Every run on local threads (GIL released), rows in run order;
        ``progress(done, failed, total)`` as runs finish."""
    def run_indices(self, indices: List[int]) -> List[Tuple[Any, ...]]:
        """The runs ``indices`` in this thread (a Dask task's batch)."""
    def failed_rows(self, indices: List[int], message: str) -> List[Tuple[Any, ...]]:
        """``failed`` rows for runs that could not run at all."""

def built_in_scenarios() -> List[str]: ...
def run(
    scenario: Scenario,
    controller: Optional[Any] = None,
    trace: bool = True,
    events: bool = True,
    progress: Optional[Callable[[float, float], Any]] = None,
) -> Tuple[List[str], List[Column], List[Tuple[float, str, str]], str]:
    """Columns, trace columns, events and the summary JSON of one run (GIL released);
    ``progress(t_s, t_end_s)`` every 1000 samples and at the end."""
def run_to_dir(
    scenario: Scenario,
    dir: Union[str, "os.PathLike[str]"],
    plots: bool = True,
    progress: Optional[Callable[[float, float], Any]] = None,
) -> Tuple[str, int]:
    """Run into a folder exactly as ``flpec run``: the summary JSON and the number of plots."""
def sobol_indices(
    fa: Sequence[float], fb: Sequence[float], fab: Sequence[Sequence[float]], seed: int
) -> Optional[Tuple[List[float], List[float], List[float], List[float]]]:
    """``(first, total, first_ci95, total_ci95)`` by the estimator of ``flpec sweep
    --sensitivity``, or ``None`` without variance or with fewer than two base points."""
