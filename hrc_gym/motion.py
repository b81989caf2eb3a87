"""Point-to-point motion profiles shared by the robot's trajectories and the human's behaviours.

A neutral home (imports only numpy) so that ``hrc_gym.control`` and ``hrc_gym.human`` both
depend on it and not on each other.
"""
from __future__ import annotations

import numpy as np

__all__ = ["smoothstep", "min_jerk"]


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
