"""Design studies: :func:`sweep` over the flpec-study crate, on local threads or on Dask."""

from __future__ import annotations

import itertools
import json
import math
import numbers
from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import _core
from ._core import Scenario
from ._errors import ScenarioError

if TYPE_CHECKING:
    import pandas as pd

    from ._run import ScenarioLike

__all__ = ["sweep", "VarySpec"]

VarySpec = Union[Tuple[float, float], Tuple[float, float, str], Sequence[Any], str, float]
"""How one key varies: ``(lo, hi)`` (uniform, or the grid's ends), ``(lo, hi, "log")``,
a spelling of the CLI's ``--vary`` (``"normal:0.9:0.02"``, ``"lognormal:MEDIAN:SIGMA"``,
``"misfire:0:0.2"`` for ``faults.misfire_sparks``), a single number (held fixed), or a
list of explicit values (each value crossed with the design)."""


def _number(v: Any) -> str:
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise TypeError(f"not a number: {v!r}")
    return repr(float(v)) if not isinstance(v, numbers.Integral) else str(int(v))


def _flag(key: str, spec: Any) -> Optional[str]:
    """The ``--vary`` flag of a range, a spelling or a fixed number; ``None`` for a list."""
    if isinstance(spec, str):
        return f"{key}={spec}"
    if isinstance(spec, numbers.Real) and not isinstance(spec, bool):
        return f"{key}={_number(spec)}"
    if isinstance(spec, tuple) and len(spec) in (2, 3):
        try:
            lo, hi = _number(spec[0]), _number(spec[1])
        except TypeError as e:
            raise ScenarioError(
                f"vary {key}: a range is (lo, hi) of numbers: {e}",
                key=key, value=spec, allowed="(lo, hi) or (lo, hi, 'log')", origin="sweep",
            ) from None
        if len(spec) == 3:
            if spec[2] != "log":
                raise ScenarioError(
                    f"vary {key}: the third item of a range is 'log', not {spec[2]!r}",
                    key=key, value=spec, allowed="(lo, hi) or (lo, hi, 'log')", origin="sweep",
                )
            return f"{key}={lo}:{hi}:log"
        return f"{key}={lo}:{hi}"
    if isinstance(spec, (list, tuple)):
        if not spec:
            raise ScenarioError(
                f"vary {key}: an empty list of values", key=key, value=spec,
                allowed="at least one value", origin="sweep",
            )
        return None
    raise ScenarioError(
        f"vary {key}: cannot vary by {spec!r}",
        key=key, value=spec, allowed="(lo, hi), (lo, hi, 'log'), a --vary spelling, a number "
        "or a list of values", origin="sweep",
    )


def _studies(
    base: Scenario, vary: Mapping[str, VarySpec], design: str, seed: int,
    sensor_seed: Optional[str],
) -> Tuple[List[str], List[Tuple[Tuple[Any, ...], Any]]]:
    """The listed keys, and one study per combination of their values (in order, the last
    key fastest) with that combination."""
    flags, listed = [], {}
    for key, spec in vary.items():
        flag = _flag(key, spec)
        if flag is None:
            listed[key] = list(spec)
        else:
            flags.append(flag)
    studies = []
    for combo in itertools.product(*listed.values()):
        scenario = base.with_(dict(zip(listed, combo))) if combo else base
        studies.append((combo, _core.Study(scenario, flags, design, seed, sensor_seed)))
    return list(listed), studies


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


def _on_dask(client: Any, studies: List[Any], batch_size: Optional[int]) -> List[List[tuple]]:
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
    rows: List[List[tuple]] = [[] for _ in studies]
    for k, indices, future in tasks:
        try:
            batch = future.result()
        except Exception as e:  # the task failed (a lost worker, ...): its rows say so
            batch = studies[k].failed_rows(indices, f"Dask task failed: {type(e).__name__}: {e}")
        rows[k].extend(batch)
    return rows


def sweep(
    base: "ScenarioLike",
    /,
    vary: Mapping[str, VarySpec],
    *,
    design: str = "grid:10",
    seed: int = 0,
    sensor_seed: Optional[str] = None,
    client: Any = None,
    threads: int = 0,
    batch_size: Optional[int] = None,
    **overrides: Any,
) -> "pd.DataFrame":
    """Run a design study: one simulation per design point, one row per run.

    Args:
        base: the base scenario (a :class:`Scenario`, a built-in name or a file).
        vary: dotted key -> how it varies (see :data:`VarySpec`): ``{"piston.mass_kg": (0.4,
            0.6), "supply.pressure_pa": (550e3, 800e3, "log")}``. A list of explicit values
            is crossed with the design: the design runs once per value (for several lists,
            per combination, the last key fastest), and the index runs on across them.
        design: ``grid:N`` (``N`` levels per key, ends included; ``grid:NxM`` per key),
            ``lhs:N`` (Latin hypercube), ``sobol:N`` (scrambled Sobol), ``mc:N`` (Monte Carlo,
            with distributions an uncertainty study).
        seed: the study seed; each run's seed follows from it and the run's index alone, so
            the rows do not depend on the threads, the workers or the batches.
        sensor_seed: ``"common"`` (every run keeps the scenario's sensor noise) or
            ``"per-run"``; default per-run for ``mc``, common otherwise.
        client: a ``dask.distributed.Client``: run as Dask tasks (batches of runs), gathered
            in run order; without one, on local threads.
        threads: local threads (0: one per core); ignored with a client.
        batch_size: runs per Dask task (default: about four tasks per worker thread).
        **overrides: dotted keys applied to the base scenario first.

    Returns:
        a DataFrame, one row per run in run order: ``index``, one column per varied key
        (``faults.misfire_sparks.probability`` and the drawn ``faults.misfire_sparks`` for
        misfires), ``status`` (``ok``, ``incomplete``, ``failed``), ``warnings``, the metrics
        (``air_delivered_kg``, ``isothermal_efficiency``, ``spark_rate_hz``, ...; NaN where
        undefined), ``wall_time_s`` and ``message``. A run that fails is a row with its status
        and message; it never stops the study. ``DataFrame.attrs["study"]`` describes the
        study. The same study on Dask gives the same table apart from ``wall_time_s``.

    Raises:
        ScenarioError: a bad base scenario, key, range or design.
    """
    import pandas as pd

    scenario = Scenario.load(base, **overrides)
    listed, studies = _studies(scenario, vary, design, seed, sensor_seed)
    if client is None:
        parts = [study.run(threads) for _, study in studies]
    else:
        parts = _on_dask(client, [study for _, study in studies], batch_size)
    columns = studies[0][1].columns
    frames = []
    offset = 0
    for (combo, study), rows in zip(studies, parts):
        rows = sorted(rows, key=lambda r: r[0])
        frame = pd.DataFrame.from_records(rows, columns=columns)
        frame["index"] += offset
        for position, (key, value) in enumerate(zip(listed, combo)):
            frame.insert(1 + position, key, [value] * len(frame))
        frames.append(frame)
        offset += study.n_runs
    table = pd.concat(frames, ignore_index=True) if len(frames) > 1 else frames[0]
    describe: Dict[str, Any] = json.loads(studies[0][1].describe())
    if listed:
        describe["listed"] = {key: list(vary[key]) for key in listed}
    table.attrs["study"] = describe
    return table
