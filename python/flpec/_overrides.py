"""Scenario overrides as the Python functions take them, kept apart from run options.

Overrides are documented first as a dict of dotted keys (``{"piston.mass_kg": 0.6}``, passed
as ``overrides=``) and second as keywords with ``__`` for the dot (``piston__mass_kg=0.6``).
A keyword that is neither dotted, nor ``__``-spelled, nor a top-level key of the scenario is
not taken for a scenario key: it is a misspelt option, and raises ``TypeError`` naming the
options the function takes (``thread=4`` says "did you mean 'threads'?" instead of "unknown
section thread").
"""

from __future__ import annotations

import difflib
from typing import Any, Dict, Iterable, Mapping, Optional

import numpy as np

from ._core import Scenario
from ._errors import ScenarioError

__all__ = ["collect", "plain"]


def plain(value: Any) -> Any:
    """A numpy scalar or 0-d array as the Python scalar it holds, a numpy array as a list;
    anything else unchanged."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.item() if value.ndim == 0 else value.tolist()
    return value


def _is_sequence(value: Any) -> bool:
    return isinstance(value, (list, tuple, np.ndarray)) and not (
        isinstance(value, np.ndarray) and value.ndim == 0
    )


def _check_scalar(base: Optional[Scenario], key: str, value: Any) -> None:
    """Refuse a list or array for a key whose value in ``base`` is a number or a string, with
    a message that says a scalar is wanted (the scenario's own error would say "invalid type:
    sequence")."""
    if base is None or not _is_sequence(value):
        return
    current = base.get(key)
    if current is None or isinstance(current, (list, dict)):
        return  # a list-valued key, a section, or an unset optional key: the scenario judges
    shape = np.shape(value)
    kind = type(current).__name__
    raise ScenarioError(
        f"override {key}={value!r}: {key} takes a scalar ({kind}), not a "
        f"{type(value).__name__} of shape {shape}; pass one value "
        f"(float(a[0]) or a.item() for a one-element array)",
        key=key,
        value=plain(value),
        allowed=f"a scalar ({kind})",
        origin=f"override {key}={plain(value)!r}",
    )


def collect(
    function: str,
    base: Optional[Scenario],
    overrides: Optional[Mapping[str, Any]],
    keywords: Mapping[str, Any],
    options: Iterable[str],
) -> Dict[str, Any]:
    """The overrides of a call to ``function``: the dict ``overrides`` first, then the
    keywords (``__`` for ``.``), every value made plain (numpy to Python). ``base`` (the
    scenario they apply to, if known) tells the top-level keys a bare keyword may name and
    which keys take scalars.

    Raises:
        TypeError: ``overrides`` is not a mapping, a key is not a string, or a keyword is
            neither a scenario key nor one of ``options``.
        ScenarioError: a list or array for a key that takes a scalar.
    """
    merged: Dict[str, Any] = {}
    if overrides is not None:
        if not isinstance(overrides, Mapping):
            raise TypeError(
                f"{function}(): overrides is a dict of dotted keys and values, such as "
                f'{{"piston.mass_kg": 0.6}}, not {type(overrides).__name__}'
            )
        for key, value in overrides.items():
            if not isinstance(key, str):
                raise TypeError(f"{function}(): override keys are strings, not {key!r}")
            merged[key.replace("__", ".")] = value
    top_level = set()
    if base is not None:
        top_level = {k for k, v in base.to_dict().items() if not isinstance(v, dict)}
    options = sorted(set(options))
    for name, value in keywords.items():
        if "." in name or "__" in name or name in top_level:
            merged[name.replace("__", ".")] = value
            continue
        near = difflib.get_close_matches(name, options, n=1)
        hint = f"; did you mean {near[0]!r}?" if near else ""
        raise TypeError(
            f"{function}() got an unexpected keyword argument {name!r}{hint} It takes the "
            f"options {', '.join(options)}; scenario overrides are dotted keys: "
            f'overrides={{"piston.mass_kg": 0.6}} or piston__mass_kg=0.6'
        )
    for key, value in merged.items():
        _check_scalar(base, key, value)
    return {key: plain(value) for key, value in merged.items()}
