"""Argument validation shared across ``hrc_gym`` (one message format for every module)."""
from __future__ import annotations

import numpy as np

__all__ = ["as_float", "as_vector"]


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


def as_vector(x: object, n: int, what: str, item: str = "entries") -> np.ndarray:
    """``x`` as a finite float64 array of shape ``(n,)`` (``x`` itself if it already is one:
    copy before keeping it), else ValueError naming ``what``. Bool, complex and non-numeric
    input is refused (not cast)."""
    if type(x) is np.ndarray and x.dtype == np.float64 and x.shape == (n,):
        v = x  # the hot path (a policy's or controller's torque)
    else:
        try:
            raw = np.asarray(x)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{what} must be an array of {n} floats, got {x!r}") from exc
        if raw.dtype.kind not in "iuf":
            kind = {"b": "bool", "c": "complex"}.get(raw.dtype.kind, str(raw.dtype))
            raise ValueError(f"{what} must be an array of {n} real floats, got dtype {kind}: {x!r}")
        if raw.shape != (n,):
            raise ValueError(f"{what} must have shape ({n},), got shape {raw.shape}")
        v = raw.astype(np.float64)
    if not np.isfinite(v).all():
        bad = np.flatnonzero(~np.isfinite(v))
        raise ValueError(f"{what} must be finite; {item} {bad.tolist()} are {v[bad].tolist()}")
    return v
