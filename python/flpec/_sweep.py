"""Design studies: :func:`sweep` (bound to the flpec-study crate once it lands)."""

from __future__ import annotations

from typing import Any


def sweep(base: Any, /, vary: Any, *, design: str = "grid:10", seed: int = 0,
          client: Any = None, **overrides: Any) -> Any:
    raise NotImplementedError("flpec.sweep needs the flpec-study crate")
