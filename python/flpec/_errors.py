"""The exceptions flpec raises. Bad input raises; nothing crashes the interpreter."""

from __future__ import annotations

from typing import Any, Optional

__all__ = ["FlpecError", "ScenarioError", "SimulationError"]


class FlpecError(Exception):
    """Base class of every flpec error."""


class ScenarioError(FlpecError, ValueError):
    """A scenario could not be loaded or is invalid: a file that cannot be read, malformed
    TOML, an unknown key, a value of the wrong type or out of its allowed range.

    Attributes:
        key: the dotted key at fault (``"piston.mass_kg"``), or ``None`` (file-level errors).
        value: the value given (a float where it is a number, else the text), or ``None``.
        allowed: what is allowed, in words (``"> 0 and finite"``, ``"[1e-13, 0.1]"``, the
            keys a section takes), or ``None``.
        origin: where the value came from: ``"built-in scenario NAME"``, a file path, or
            ``"override KEY=VALUE"`` for a keyword override.
    """

    def __init__(
        self,
        message: str,
        *,
        key: Optional[str] = None,
        value: Any = None,
        allowed: Optional[str] = None,
        origin: Optional[str] = None,
    ) -> None:
        super().__init__(message)
        self.key = key
        self.value = value
        self.allowed = allowed
        self.origin = origin

    def __reduce__(self):  # keyword-only attributes survive pickling (Dask workers)
        return (
            _rebuild,
            (type(self), str(self), dict(key=self.key, value=self.value,
                                         allowed=self.allowed, origin=self.origin)),
        )


class SimulationError(FlpecError, RuntimeError):
    """A run could not start (the integrator refused its settings) or stopped before its end
    time (a non-physical state, a step size below ``simulation.min_step_s``), or flpec hit an
    internal error.

    Attributes:
        t_s: the simulated time reached [s], where known.
        result: for a run that stopped part-way, the partial :class:`flpec.Result` (its summary
            says ``complete: False`` and why), else ``None``.
    """

    def __init__(self, message: str, *, t_s: Optional[float] = None, result: Any = None) -> None:
        super().__init__(message)
        self.t_s = t_s
        self.result = result

    def __reduce__(self):
        return (_rebuild, (type(self), str(self), dict(t_s=self.t_s, result=None)))


def _rebuild(cls, message, attributes):
    return cls(message, **attributes)
