"""Point-to-point motion profiles shared by the robot's trajectories and the human's behaviours.

A neutral home (imports only numpy) so that ``hrc_gym.control`` and ``hrc_gym.human`` both
depend on it and not on each other.
"""
from __future__ import annotations

import numpy as np

__all__ = ["smoothstep", "min_jerk", "quintic_to_rest"]


def smoothstep(x: float) -> tuple[float, float, float]:
    """Quintic 10-15-6 ramp on [0, 1] and its first two derivatives in x."""
    if x <= 0.0:
        return 0.0, 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0, 0.0
    s = x * x * x * (10 - 15 * x + 6 * x * x)
    ds = 30 * x * x * (1 - x) ** 2
    dds = 60 * x * (1 - x) * (1 - 2 * x)
    return s, ds, dds


def min_jerk(p0, p1, t: float, duration: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Minimum-jerk point-to-point motion ``p0 -> p1`` over ``duration`` s at time ``t``."""
    p0 = np.asarray(p0, dtype=float)
    p1 = np.asarray(p1, dtype=float)
    s, ds, dds = smoothstep(t / duration)
    dp = p1 - p0
    return p0 + s * dp, ds / duration * dp, dds / duration**2 * dp


def quintic_to_rest(x0, v0, t: float, duration: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The quintic from ``x0`` moving at ``v0`` (zero acceleration) to rest at the origin (zero
    velocity and acceleration) over ``duration`` s, at time ``t`` (held at 0 afterwards):
    ``x = x0 + v0 t + c3 t³ + c4 t⁴ + c5 t⁵`` with ``c3 = -(10 x0 + 6 v0 T)/T³``,
    ``c4 = (15 x0 + 8 v0 T)/T⁴``, ``c5 = -(6 x0 + 3 v0 T)/T⁵``. ``v0 = 0`` is :func:`min_jerk`."""
    x0, v0 = np.asarray(x0, dtype=float), np.asarray(v0, dtype=float)
    if t >= duration:
        return np.zeros_like(x0), np.zeros_like(x0), np.zeros_like(x0)
    t = max(t, 0.0)
    T = duration
    c3, c4, c5 = -(10 * x0 + 6 * v0 * T) / T**3, (15 * x0 + 8 * v0 * T) / T**4, -(6 * x0 + 3 * v0 * T) / T**5
    x = x0 + v0 * t + c3 * t**3 + c4 * t**4 + c5 * t**5
    v = v0 + 3 * c3 * t**2 + 4 * c4 * t**3 + 5 * c5 * t**4
    a = 6 * c3 * t + 12 * c4 * t**2 + 20 * c5 * t**3
    return x, v, a
