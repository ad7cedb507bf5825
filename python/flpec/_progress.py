"""Progress reports for :func:`flpec.run` and :func:`flpec.sweep`.

``progress=True`` draws a tqdm bar when tqdm is installed, else one line on standard error
rewritten in place; a callable is called as ``progress(done, total)`` (simulated seconds of a
run, or finished runs of a study); ``False`` or ``None`` reports nothing.
"""

from __future__ import annotations

import sys
from typing import Any, Callable, Optional, Union

__all__ = ["ProgressLike", "reporter"]

ProgressLike = Union[bool, None, Callable[[float, float], Any]]
"""``True`` (a tqdm bar, or a line on stderr without tqdm), ``False``/``None``, or a callable
``progress(done, total)``."""


class _Line:
    """A one-line report on stderr, for when tqdm is not installed."""

    def __init__(self, total: float, unit: str, desc: str) -> None:
        self.total, self.unit, self.desc = total, unit, desc

    def update_to(self, done: float) -> None:
        share = 100.0 * done / self.total if self.total else 100.0
        sys.stderr.write(f"\r{self.desc}: {done:g}/{self.total:g} {self.unit} ({share:.0f} %)")
        sys.stderr.flush()

    def close(self) -> None:
        sys.stderr.write("\n")
        sys.stderr.flush()


class _Bar:
    def __init__(self, total: float, unit: str, desc: str) -> None:
        from tqdm.auto import tqdm

        self.bar = tqdm(total=total, unit=unit, desc=desc)

    def update_to(self, done: float) -> None:
        self.bar.n = done
        self.bar.refresh()

    def close(self) -> None:
        self.bar.close()


class Reporter:
    """Called as ``reporter(done, total)``; ``close()`` when finished."""

    def __init__(self, progress: ProgressLike, unit: str, desc: str, scale: float = 1.0):
        self._callback: Optional[Callable[[float, float], Any]] = None
        self._display: Any = None
        self._unit, self._desc, self._scale = unit, desc, scale
        if progress is True:
            self._display = None  # created on the first report, when the total is known
        elif callable(progress):
            self._callback = progress
        elif progress not in (False, None):
            raise TypeError(
                f"progress is True, False or a callable progress(done, total), not {progress!r}"
            )
        self._on = progress is True

    def __call__(self, done: float, total: float) -> None:
        if self._callback is not None:
            self._callback(done, total)
            return
        if not self._on:
            return
        if self._display is None:
            try:
                self._display = _Bar(self._shown(total), self._unit, self._desc)
            except ImportError:
                self._display = _Line(self._shown(total), self._unit, self._desc)
        self._display.update_to(self._shown(done))

    def _shown(self, value: float) -> float:
        """``value`` in the unit shown: whole counts (runs, simulated ms)."""
        return int(round(value * self._scale))

    @property
    def active(self) -> bool:
        return self._callback is not None or self._on

    def close(self) -> None:
        if self._display is not None:
            self._display.close()
            self._display = None


def reporter(progress: ProgressLike, unit: str, desc: str, scale: float = 1.0) -> Reporter:
    """A :class:`Reporter` for ``progress`` (see the module docs); ``scale`` converts what
    the caller counts into the unit shown (1e3 for seconds shown as ms)."""
    return Reporter(progress, unit, desc, scale)
