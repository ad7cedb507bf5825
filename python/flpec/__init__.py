"""flpec: simulate and control a free liquid-piston engine compressor, from Python.

The simulation is the Rust core of flpec (the same library the ``flpec`` command line uses);
this package binds it:

- :func:`scenario` loads a built-in scenario or a file and applies dotted-key overrides;
- :func:`run` simulates one, returning the trace (numpy arrays), the events and the summary;
- :class:`Plant` is the plant stepper (advance to a time, read the outputs, apply commands),
  and :func:`run` accepts a Python controller object to put in the loop;
- :func:`sweep` runs a design study (grid, Latin hypercube, Sobol, Monte Carlo) on local
  threads or, given a ``dask.distributed.Client``, as Dask tasks, into one DataFrame.

>>> import flpec
>>> r = flpec.run("closed-loop", **{"piston.mass_kg": 0.6})          # doctest: +SKIP
>>> len(r.summary["cycles"]), r.trace["pp_pa"].max()                 # doctest: +SKIP
"""

from ._core import Plant, Scenario, __version__
from ._main_module import forget_pseudo_file as _forget_pseudo_file
from ._errors import FlpecError, ScenarioError, SimulationError
from ._run import (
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
from ._sweep import sweep

__all__ = [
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
    "sweep",
]

_forget_pseudo_file()  # so that Dask worker processes start from `python - <<EOF` too
