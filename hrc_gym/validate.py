"""Argument validation shared across ``hrc_gym`` (one message format for every module)."""
from __future__ import annotations

import numpy as np

__all__ = ["as_float"]


def as_float(x: object, what: str, *, low: float | None = None, strict: bool = False) -> float:
    """``float(x)``, finite and ``>= low`` (``> low`` if ``strict``), else ValueError."""
    try:
        val = float(x)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be a float, got {x!r}") from exc
    if not np.isfinite(val):
        raise ValueError(f"{what} must be finite, got {val}")
    if low is not None and (val <= low if strict else val < low):
        raise ValueError(f"{what} must be {'>' if strict else '>='} {low}, got {val}")
    return val
