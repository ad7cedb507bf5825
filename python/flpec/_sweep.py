"""Design studies: :func:`sweep` over the flpec-study crate, on local threads or on Dask, and
:func:`sobol_indices` of a Saltelli study."""

from __future__ import annotations

import concurrent.futures
import itertools
import json
import math
import numbers
import os
import re
from typing import (
    TYPE_CHECKING,
    Any,
    Callable,
    Dict,
    List,
    Mapping,
    Optional,
    Sequence,
    Tuple,
    Union,
)

import numpy as np

from . import _core, _overrides
from ._core import Scenario
from ._errors import ScenarioError
from ._progress import ProgressLike, reporter

if TYPE_CHECKING:
    import pandas as pd

    from ._run import ScenarioLike

__all__ = ["sweep", "sobol_indices", "VarySpec", "DEFAULT_DESIGN", "DEFAULT_SEED"]

DEFAULT_DESIGN = "grid:5"
"""The design when none is given: the CLI's (``flpec sweep`` without ``--design``)."""
DEFAULT_SEED = 1
"""The study seed when none is given: the CLI's (``flpec sweep`` without ``--seed``)."""

VarySpec = Union[Tuple[float, float], Tuple[float, float, str], Sequence[Any], str, float, Any]
"""How one key varies: ``(lo, hi)`` (uniform, or the grid's ends), ``(lo, hi, "log")``; a
list or 1-D numpy array of explicit values (crossed with the design; with lists only, every
combination once); a
``scipy.stats`` frozen distribution (``norm(0.5, 0.02)``, ``lognorm``, ``uniform``,
``loguniform`` map onto the library's own; any other is drawn by its inverse CDF ``ppf`` at
the design's coordinates); a spelling of the CLI's ``--vary`` (``"normal:0.9:0.02"``,
``"lognormal:MEDIAN:SIGMA"``, ``"misfire:0:0.2"`` for ``faults.misfire_sparks``); or a single
number (held fixed)."""

_OPTIONS = (
    "overrides", "design", "seed", "sensor_seed", "sensitivity", "client", "threads",
    "batch_size", "progress",
)
_RANGE = "(lo, hi), (lo, hi, 'log')"
_ALLOWED = (
    f"{_RANGE}, a list or 1-D array of values, a scipy.stats frozen distribution, a --vary "
    "spelling or a number"
)


def _number(v: Any) -> str:
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise TypeError(f"not a number: {v!r}")
    return repr(float(v)) if not isinstance(v, numbers.Integral) else str(int(v))


def _is_frozen_distribution(spec: Any) -> bool:
    return hasattr(spec, "dist") and hasattr(spec, "ppf") and hasattr(spec, "rvs")


class _Ppf:
    """A key drawn from a scipy distribution the library lacks: by ``ppf`` at the design's
    coordinate for its dimension."""

    def __init__(self, key: str, spec: Any) -> None:
        self.key, self.spec = key, spec

    def placeholder(self) -> str:
        """A range for the library to plan and probe with (the 0.1 % and 99.9 % quantiles);
        its values are replaced run by run."""
        lo, hi = (float(self.spec.ppf(q)) for q in (0.001, 0.999))
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ScenarioError(
                f"vary {self.key}: the distribution {self.spec.dist.name} has no finite, "
                f"non-empty 0.1-99.9 % range ({lo}, {hi})",
                key=self.key, value=repr(self.spec), allowed=_ALLOWED, origin="sweep",
            )
        return f"{self.key}={lo!r}:{hi!r}"

    def values_at(self, u: np.ndarray) -> List[float]:
        # Keep the inverse CDF finite at the unit interval's ends, as the library does.
        return [float(v) for v in self.spec.ppf(np.clip(u, 1e-12, 1 - 1e-12))]

    def describe(self) -> Dict[str, Any]:
        return {
            "key": self.key,
            "distribution": f"scipy.stats.{self.spec.dist.name}",
            "args": [float(a) for a in self.spec.args],
            "kwds": {k: float(v) for k, v in self.spec.kwds.items()},
            "draw": "value",
        }


class _Values:
    """A key's explicit values as one dimension of a grid (when every key is given by a list):
    the grid's ``i``-th level is the ``i``-th value, in the order given."""

    def __init__(self, key: str, values: List[Any], integer: bool) -> None:
        self.key, self.values, self.integer = key, values, integer

    def flag(self) -> str:
        """A range over the values for the library to plan a grid with (and to check the key
        with); its levels are replaced by the values."""
        lo, hi = _number(min(self.values)), _number(max(self.values))
        return f"{self.key}={lo}:{hi}" + (":int" if self.integer else "")

    def values_at(self, u: np.ndarray) -> List[float]:
        n = len(self.values)
        return [float(self.values[int(round(x * (n - 1)))]) for x in u]

    def describe(self) -> Dict[str, Any]:
        return {"key": self.key, "distribution": "values", "values": self.values,
                "draw": "value", "integer": self.integer}


def _gridded(base: Scenario, key: str, values: List[Any]) -> Optional[_Values]:
    """The list ``values`` of ``key`` as a grid dimension, if it can be one: at least two
    numbers, not all equal (bools and strings are crossed instead)."""
    numeric = all(
        isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_)) for v in values
    )
    if len(values) < 2 or not numeric or min(values) == max(values):
        return None
    integer = isinstance(base.get(key), int) and not isinstance(base.get(key), bool)
    if integer and not all(float(v).is_integer() for v in values):
        raise ScenarioError(
            f"vary {key}: {key} takes integers, not {values!r}", key=key, value=values,
            allowed="integers", origin="sweep",
        )
    return _Values(key, [int(v) if integer else float(v) for v in values], integer)


def _scipy_flag(key: str, spec: Any) -> Union[str, _Ppf]:
    """A frozen distribution as the library's own (``normal``, ``lognormal``, uniform,
    log-uniform), so that the study equals the CLI's; else drawn by its ``ppf``."""
    name = spec.dist.name
    try:
        shapes, loc, scale = spec.dist._parse_args(*spec.args, **spec.kwds)
    except Exception:  # a distribution that does not parse like scipy's own: draw by ppf
        return _Ppf(key, spec)
    if key == "faults.misfire_sparks":
        raise ScenarioError(
            f"vary {key}: a drawn misfire list takes misfire:P or misfire:LO:HI[:SPARKS], not "
            f"a scipy distribution", key=key, value=repr(spec),
            allowed="'misfire:P', 'misfire:LO:HI[:SPARKS]'", origin="sweep",
        )
    if name == "norm":
        return f"{key}=normal:{float(loc)!r}:{float(scale)!r}"
    if name == "lognorm" and loc == 0:
        return f"{key}=lognormal:{float(scale)!r}:{float(shapes[0])!r}"
    if name == "uniform":
        return f"{key}={float(loc)!r}:{float(loc + scale)!r}"
    if name in ("loguniform", "reciprocal") and loc == 0:
        a, b = shapes
        return f"{key}={float(a * scale)!r}:{float(b * scale)!r}:log"
    return _Ppf(key, spec)


def _flag(key: str, spec: Any) -> Union[None, str, _Ppf]:
    """The ``--vary`` flag of a range, a spelling, a number or a distribution; ``None`` for a
    list of values."""
    if isinstance(spec, np.ndarray) and spec.ndim == 0:
        spec = spec.item()
    if isinstance(spec, str):
        return f"{key}={spec}"
    if isinstance(spec, (numbers.Real, np.generic)) and not isinstance(spec, (bool, np.bool_)):
        return f"{key}={_number(spec)}"
    if _is_frozen_distribution(spec):
        return _scipy_flag(key, spec)
    if isinstance(spec, tuple) and len(spec) in (2, 3):
        try:
            lo, hi = _number(spec[0]), _number(spec[1])
        except TypeError as e:
            raise ScenarioError(
                f"vary {key}: a range is (lo, hi) of numbers: {e}",
                key=key, value=spec, allowed=_RANGE, origin="sweep",
            ) from None
        if len(spec) == 3:
            if spec[2] != "log":
                raise ScenarioError(
                    f"vary {key}: the third item of a range is 'log', not {spec[2]!r}",
                    key=key, value=spec, allowed=_RANGE, origin="sweep",
                )
            return f"{key}={lo}:{hi}:log"
        return f"{key}={lo}:{hi}"
    if isinstance(spec, (list, tuple, np.ndarray)):
        if isinstance(spec, np.ndarray) and spec.ndim != 1:
            raise ScenarioError(
                f"vary {key}: an array of values is 1-D, not of shape {spec.shape}",
                key=key, value=spec.tolist(), allowed=_ALLOWED, origin="sweep",
            )
        if len(spec) == 0:
            raise ScenarioError(
                f"vary {key}: an empty list of values", key=key, value=list(spec),
                allowed="at least one value", origin="sweep",
            )
        return None
    raise ScenarioError(
        f"vary {key}: cannot vary by {spec!r}", key=key, value=repr(spec), allowed=_ALLOWED,
        origin="sweep",
    )


class _Plan:
    """One study per combination of the listed values (in order, the last key fastest)."""

    def __init__(self, listed: List[str], studies: List[Tuple[Tuple[Any, ...], Any]],
                 drawn: List[Tuple[int, Union[_Ppf, _Values]]]) -> None:
        self.listed, self.studies, self.drawn = listed, studies, drawn

    @property
    def n_runs(self) -> int:
        return sum(study.n_runs for _, study in self.studies)


def _plan(
    base: Scenario, vary: Mapping[str, Any], design: Optional[str], seed: int,
    sensor_seed: Optional[str], sensitivity: bool,
) -> _Plan:
    flags: List[str] = []
    listed: Dict[str, List[Any]] = {}
    # (design dimension, what gives the key its value run by run)
    drawn: List[Tuple[int, Union[_Ppf, _Values]]] = []
    dims = 0
    for key, spec in vary.items():
        if not isinstance(key, str):
            raise TypeError(f"flpec.sweep(): vary keys are dotted strings, not {key!r}")
        flag = _flag(key, spec)
        if flag is None:
            listed[key] = [_overrides.plain(v) for v in spec]
            continue
        if isinstance(flag, _Ppf):
            drawn.append((dims, flag))
            flag = flag.placeholder()
        flags.append(flag)
        if not _is_fixed(flag):
            dims += 1
    if listed and sensitivity:
        raise ScenarioError(
            "sensitivity: Sobol indices take ranges or distributions only, not lists of "
            f"values ({', '.join(listed)})", key="sensitivity", value=True,
            allowed="no list-valued vary with sensitivity=True", origin="sweep",
        )
    if dims == 0 and listed:
        # Lists only (and numbers held fixed): every combination once, a grid whose levels are the values (the last
        # key fastest, as for lists crossed with a design).
        if design is not None:
            raise ScenarioError(
                f"design {design}: with lists of values only, the study is every combination "
                "of them; a design applies to ranges and distributions",
                key="design", value=design, allowed="design=None with lists only",
                origin="sweep",
            )
        for key in list(listed):
            values = _gridded(base, key, listed[key])
            if values is not None:
                drawn.append((dims, values))
                flags.append(values.flag())
                dims += 1
                del listed[key]
        if not drawn:
            raise ScenarioError(
                f"vary: {', '.join(listed)}: lists of one value, of booleans or of strings "
                "are crossed with the other keys; give at least one list of two or more "
                "numbers, or a range", key=next(iter(listed)), value=next(iter(listed.values())),
                allowed="a list of two or more numbers, or a range", origin="sweep",
            )
        design = "grid:" + "x".join(str(len(v.values)) for _, v in drawn
                                    if isinstance(v, _Values))
    if design is None:
        design = DEFAULT_DESIGN
    studies = []
    for combo in itertools.product(*listed.values()):
        scenario = base.with_(dict(zip(listed, combo))) if combo else base
        try:
            study = _core.Study(scenario, flags, design, seed, sensor_seed, sensitivity)
        except ScenarioError as e:
            _name_the_key(e, vary, design)
            raise
        if drawn:
            study = _with_drawn_values(scenario, flags, design, seed, sensor_seed, sensitivity,
                                       study, drawn)
        studies.append((combo, study))
    return _Plan(list(listed), studies, drawn)


def _name_the_key(e: ScenarioError, vary: Mapping[str, Any], design: str) -> None:
    """Fill in ``.key`` and ``.value`` of a study error whose message names them in words
    only (``vary KEY: ...``, ``design SPEC: ...``): the library checks the flags as text."""
    if e.key is not None:
        return
    message = str(e)
    for key in vary:
        if message.startswith((f"vary {key}:", f"vary {key}=")):
            value = _overrides.plain(vary[key])
            e.key, e.value = key, list(value) if isinstance(value, tuple) else value
            if e.allowed is None and ": allowed " in message:
                e.allowed = message.rsplit(": allowed ", 1)[1]
            return
    if message.startswith("design "):
        e.key, e.value = "design", design
        least = re.search(r"at least .*= (\d+) samples", message)
        if e.allowed is None:
            e.allowed = (f"sobol:N with N >= {least.group(1)}" if least
                         else "grid:N, grid:NxM.., lhs:N, sobol:N, mc:N")


def _is_fixed(flag: str) -> bool:
    """Whether a ``--vary`` flag holds its key at one value (takes no design dimension)."""
    spec = flag.split("=", 1)[1].split(":")
    return len(spec) == 1 or (spec[0].strip() == "misfire" and len(spec) == 2)


def _variable_index(flags: List[str], key: str) -> int:
    return [f.split("=", 1)[0].strip() for f in flags].index(key)


def _with_drawn_values(scenario, flags, design, seed, sensor_seed, sensitivity, study, drawn):
    u = np.asarray(study.unit_points(), dtype=float)
    replaced = [(_variable_index(flags, spec.key), spec.values_at(u[:, dim]))
                for dim, spec in drawn]
    return _core.Study(scenario, flags, design, seed, sensor_seed, sensitivity, replaced)


def _run_batch(study: Any, indices: List[int]) -> List[tuple]:
    """One Dask task: runs ``indices`` of ``study`` in the worker process (which imports flpec
    to unpickle the study)."""
    return study.run_indices(indices)


def _default_batch_size(client: Any, n_runs: int) -> int:
    try:
        workers = client.scheduler_info().get("workers", {})
        slots = sum(int(w.get("nthreads", 1)) for w in workers.values()) or 1
    except Exception:
        slots = 1
    # About four batches per worker thread: balance, for little overhead per task.
    return max(1, math.ceil(n_runs / (4 * slots)))


def _on_dask(client: Any, studies: List[Any], batch_size: Optional[int],
             progress: ProgressLike = False) -> List[List[tuple]]:
    total = sum(s.n_runs for s in studies)
    size = batch_size or _default_batch_size(client, total)
    if size < 1:
        raise ValueError(f"batch_size must be >= 1, not {size}")
    tasks, shared = [], []
    for k, study in enumerate(studies):
        # One copy of the study per worker, not one per task. `hash=False`: a fresh key, so
        # that the same study sent again right after (whose copy is being released) is not
        # mistaken for the old one ("lost dependencies").
        shared.append(client.scatter(study, broadcast=True, hash=False))
        for start in range(0, study.n_runs, size):
            indices = list(range(start, min(start + size, study.n_runs)))
            # One retry: a worker lost mid-task (killed, out of memory) gets a second chance.
            future = client.submit(_run_batch, shared[-1], indices, pure=False, retries=1)
            tasks.append((k, indices, future))
    if progress is True:
        # Dask's own progress bar (a widget in a notebook, text in a terminal): it returns
        # when every task has finished.
        from distributed import progress as dask_progress

        dask_progress([future for _, _, future in tasks])
    elif callable(progress):
        from distributed import as_completed

        runs = {future.key: len(indices) for _, indices, future in tasks}
        done = 0
        progress(0, total)
        for future in as_completed([future for _, _, future in tasks]):
            done += runs.get(future.key, 0)
            progress(done, total)
    elif progress not in (False, None):
        raise TypeError(
            f"progress is True, False or a callable progress(done, total), not {progress!r}"
        )
    rows: List[List[tuple]] = [[] for _ in studies]
    for k, indices, future in tasks:
        try:
            batch = future.result()
        except Exception as e:  # the task failed (a lost worker, ...): its rows say so
            batch = studies[k].failed_rows(indices, f"Dask task failed: {type(e).__name__}: {e}")
        rows[k].extend(batch)
    return rows


def _on_threads(study: Any, threads: int, report: Callable[[int], None]) -> List[tuple]:
    """A study whose values were drawn in Python, by batches of run indices on a pool of
    threads (each batch releases the GIL while it runs)."""
    workers = threads or os.cpu_count() or 1
    n = study.n_runs
    # At least four batches per thread for balance, and at most 8 runs each so that Ctrl-C
    # waits for no more than 8 runs per thread (a batch runs to its end once started).
    size = max(1, min(8, math.ceil(n / (4 * workers))))
    batches = [list(range(s, min(s + size, n))) for s in range(0, n, size)]
    rows: List[tuple] = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(study.run_indices, b): len(b) for b in batches}
        done = 0
        try:
            for future in concurrent.futures.as_completed(futures):
                rows.extend(future.result())
                done += futures[future]
                report(done)
        except BaseException:
            # Ctrl-C, or a progress callback that raised: the batches not started are
            # dropped (those under way finish), and the exception propagates.
            for future in futures:
                future.cancel()
            raise
    return rows


def sweep(
    base: "ScenarioLike",
    /,
    vary: Mapping[str, VarySpec],
    *,
    overrides: Optional[Mapping[str, Any]] = None,
    design: Optional[str] = None,
    seed: int = DEFAULT_SEED,
    sensor_seed: Optional[str] = None,
    sensitivity: bool = False,
    client: Any = None,
    threads: int = 0,
    batch_size: Optional[int] = None,
    progress: ProgressLike = False,
    **keywords: Any,
) -> "pd.DataFrame":
    """Run a design study: one simulation per design point, one row per run.

    The study is the one ``flpec sweep`` runs for the same keys, design and seed (the same
    defaults: ``grid:5``, ``seed=1``), so the table equals its ``results.csv``.

    Args:
        base: the base scenario (a :class:`Scenario`, a built-in name or a file).
        vary: dotted key -> how it varies (see :data:`VarySpec`): ``{"piston.mass_kg": (0.4,
            0.6), "supply.pressure_pa": (550e3, 800e3, "log")}``; a ``scipy.stats`` frozen
            distribution (``{"piston.mass_kg": scipy.stats.norm(0.5, 0.02)}``) with
            ``design="mc:N"`` is a Monte Carlo study. A list or 1-D array of explicit values
            is crossed with the design: the design runs once per value (for several lists,
            per combination, the last key fastest), and the index runs on across them. With
            lists only (``{"piston.mass_kg": np.linspace(0.4, 0.6, 5)}``) the study is every
            combination once, the last key fastest: a grid whose levels are the values, in
            the order given (a list of strings or booleans is crossed with it).
        overrides: dotted keys applied to the base scenario first
            (``{"simulation.t_end_s": 0.5}``); ``**keywords`` with ``__`` for the dot add more.
        design: ``grid:N`` (``N`` levels per key, ends included; ``grid:NxM`` per key),
            ``lhs:N`` (Latin hypercube), ``sobol:N`` (scrambled Sobol), ``mc:N`` (Monte Carlo,
            with distributions an uncertainty study); default (``None``) ``grid:5``, the CLI's,
            and with lists only their combinations (a design then raises).
        seed: the study seed; each run's seed follows from it and the run's index alone, so
            the rows do not depend on the threads, the workers or the batches.
        sensor_seed: ``"common"`` (every run keeps the scenario's sensor noise) or
            ``"per-run"``; default per-run for ``mc``, common otherwise.
        sensitivity: with ``design="sobol:N"``, the Saltelli scheme (a ``block`` column:
            ``A``, ``B``, ``AB1``..); :func:`sobol_indices` of the table gives the indices.
        client: a ``dask.distributed.Client``: run as Dask tasks (batches of runs), gathered
            in run order; without one, on local threads.
        threads: local threads (0: one per core); ignored with a client.
        batch_size: runs per Dask task (default: about four tasks per worker thread).
        progress: ``True`` for a progress bar (tqdm when installed, else a line on stderr; on
            Dask, Dask's own progress bar), or a callable ``progress(done, total)`` called as
            runs finish (if it raises, a local study stops and the exception propagates).
        **keywords: more scenario overrides, ``piston__mass_kg=0.6``. A keyword that is not
            a scenario key and not an option above raises ``TypeError``.

    Returns:
        a DataFrame, one row per run in run order: ``index``, one column per varied key
        (``faults.misfire_sparks.probability`` and the drawn ``faults.misfire_sparks`` for
        misfires), ``status`` (``ok``, ``incomplete``, ``failed``), ``warnings``, the metrics
        (``air_delivered_kg``, ``isothermal_efficiency``, ``spark_rate_hz``, ...; NaN where
        undefined), ``wall_time_s`` and ``message``. A run that fails is a row with its status
        and message; it never stops the study. ``DataFrame.attrs["study"]`` describes the
        study. The same study on Dask gives the same table apart from ``wall_time_s``.

    Raises:
        TypeError: ``vary`` is not a mapping, or an unknown keyword.
        ScenarioError: a bad base scenario, override, key, range or design.
    """
    import pandas as pd

    if not isinstance(vary, Mapping):
        raise TypeError(
            "flpec.sweep(): vary is a dict of dotted key -> how it varies, such as "
            f'{{"piston.mass_kg": (0.4, 0.6)}}, not {type(vary).__name__}'
        )
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise TypeError(f"flpec.sweep(): seed is an integer >= 0, not {seed!r}")
    scenario = Scenario.load(base)
    sets = _overrides.collect("flpec.sweep", scenario, overrides, keywords, _OPTIONS)
    if sets:
        scenario = scenario.with_(sets)
    plan = _plan(scenario, vary, design, int(seed), sensor_seed, sensitivity)
    studies = [study for _, study in plan.studies]
    if client is not None:
        parts = _on_dask(client, studies, batch_size, progress)
    else:
        bar = reporter(progress, "runs", f"sweep {scenario.name}")
        total, offset = plan.n_runs, 0
        parts = []
        try:
            for study in studies:
                def report(done: int, failed: int = 0, _total: int = 0, _o: int = offset) -> None:
                    bar(_o + done, total)

                if study.replaced:
                    parts.append(_on_threads(study, threads, report))
                else:
                    parts.append(study.run(threads, report if bar.active else None))
                offset += study.n_runs
        finally:
            bar.close()
    columns = studies[0].columns
    frames = []
    offset = 0
    for (combo, study), rows in zip(plan.studies, parts):
        rows = sorted(rows, key=lambda r: r[0])
        frame = pd.DataFrame.from_records(rows, columns=columns)
        frame["index"] += offset
        for position, (key, value) in enumerate(zip(plan.listed, combo)):
            frame.insert(1 + position, key, [value] * len(frame))
        frames.append(frame)
        offset += study.n_runs
    table = pd.concat(frames, ignore_index=True) if len(frames) > 1 else frames[0]
    describe: Dict[str, Any] = json.loads(studies[0].describe())
    if plan.listed:
        describe["listed"] = {key: [_overrides.plain(v) for v in vary[key]]
                              for key in plan.listed}
    for _, ppf in plan.drawn:
        for i, variable in enumerate(describe.get("variables", [])):
            if variable.get("key") == ppf.key:
                describe["variables"][i] = ppf.describe()
    table.attrs["study"] = describe
    return table


def sobol_indices(table: "pd.DataFrame", metrics: Optional[Sequence[str]] = None,
                  ) -> "pd.DataFrame":
    """Sobol first- and total-order indices of a ``sensitivity=True`` sweep, by the estimator
    ``flpec sweep --sensitivity`` writes into ``study.json`` (first order after Saltelli et
    al. 2010, total order after Jansen 1999, 95 % half-widths by a bootstrap over the base
    points seeded by the study seed).

    Args:
        table: what :func:`sweep` returned with ``sensitivity=True`` (rows in run order).
        metrics: the metric columns (default: every metric of the table).

    Returns:
        a DataFrame indexed by ``(metric, key)`` with columns ``S1``, ``S1_ci95``, ``ST``,
        ``ST_ci95`` (NaN where the metric has no variance or fewer than two complete base
        points) and ``base_points`` (the base points where all ``d + 2`` runs gave it).

    Raises:
        ValueError: the table is not a Saltelli study's.
    """
    import pandas as pd

    study = table.attrs.get("study", {})
    if "block" not in table or not study.get("sensitivity"):
        raise ValueError(
            "sobol_indices needs the table of flpec.sweep(..., design='sobol:N', "
            "sensitivity=True)"
        )
    keys = [
        (f"{v['key']}.probability" if v.get("draw") == "misfires" else v["key"])
        for v in study["variables"] if v.get("distribution") != "fixed"
    ]
    d = len(keys)
    ordered = table.sort_values("index")
    if metrics is None:
        first = list(table.columns).index("warnings") + 1
        metrics = list(table.columns[first:list(table.columns).index("wall_time_s")])
    n_base = len(ordered) // (d + 2)
    records = []
    for metric in metrics:
        values = ordered[metric].to_numpy(dtype=float)[: n_base * (d + 2)].reshape(n_base, d + 2)
        complete = values[~np.isnan(values).any(axis=1)]
        result = _core.sobol_indices(
            complete[:, 0].tolist(), complete[:, 1].tolist(),
            [complete[:, 2 + i].tolist() for i in range(d)], int(study["seed"]),
        )
        for i, key in enumerate(keys):
            s1, st, s1_ci, st_ci = (
                (r[i] for r in result) if result is not None else (math.nan,) * 4
            )
            records.append({"metric": metric, "key": key, "S1": s1, "S1_ci95": s1_ci,
                            "ST": st, "ST_ci95": st_ci, "base_points": len(complete)})
    return pd.DataFrame.from_records(records).set_index(["metric", "key"])
