"""flpec: simulate and control a free liquid-piston engine compressor, from Python.

The simulation is the Rust core of flpec (the same library the ``flpec`` command line uses);
this package binds it:

- :func:`scenario` loads a built-in scenario or a file and applies dotted-key overrides;
- :func:`run` simulates one, returning the trace (numpy arrays; ``.to_pandas()``), the events,
  the summary (a dict) and its cycles and combustions as pandas DataFrames;
- :class:`Plant` is the plant stepper (advance to a time, read the outputs, apply commands),
  and :func:`run` accepts a Python controller object to put in the loop;
- :func:`sweep` runs a design study (grid, Latin hypercube, Sobol, Monte Carlo over ranges
  or ``scipy.stats`` distributions) on local threads or, given a ``dask.distributed.Client``,
  as Dask tasks, into one DataFrame; :func:`sobol_indices` gives a Saltelli study's indices.

>>> import flpec
>>> r = flpec.run("closed-loop", {"piston.mass_kg": 0.6})            # doctest: +SKIP
>>> r.cycles["pumped_mass_kg"].sum(), r.trace.pp_pa.max()            # doctest: +SKIP
"""

from ._core import Plant, Scenario, __version__
from ._main_module import forget_pseudo_file as _forget_pseudo_file
from ._errors import FlpecError, ScenarioError, SimulationError
from ._run import (
    BOOLEAN_COLUMNS,
    Commands,
    Controller,
    Event,
    Result,
    ScenarioLike,
    Trace,
    run,
    scenario,
    scenarios,
)
from ._sweep import sobol_indices, sweep

__all__ = [
    "BOOLEAN_COLUMNS",
    "Commands",
    "Controller",
    "Event",
    "FlpecError",
    "Plant",
    "Result",
    "Scenario",
    "ScenarioError",
    "ScenarioLike",
    "SimulationError",
    "Trace",
    "__version__",
    "run",
    "scenario",
    "scenarios",
    "sobol_indices",
    "sweep",
]

_forget_pseudo_file()  # so that Dask worker processes start from `python - <<EOF` too
