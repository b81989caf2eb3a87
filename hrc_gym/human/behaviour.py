"""Abstract human-hand behaviour and small shared helpers (SI units)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from hrc_gym.motion import min_jerk as _min_jerk
from hrc_gym.validate import as_float

from hrc_gym.errors import UnknownNameError
from hrc_gym.human.context import HandCommand, HumanContext

__all__ = [
    "HumanBehaviour",
    "EE_LINK",
    "min_jerk",
    "closest_point_on_segment",
    "link_point",
    "check_link",
    "as_float",
]

EE_LINK = "ee"  # pseudo link name: the TCP point (radius 0)


class HumanBehaviour(ABC):
    """A scripted hand: ``reset`` once per episode, then ``command`` every control step.

    Subclasses must call ``super().reset(rng, ctx)``; it stores ``self._t0`` (s) and
    ``self._p0`` (m), the time and hand position at reset.
    """

    name: ClassVar[str] = ""

    _t0: float
    _p0: np.ndarray

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        """Start a new episode; validate names against ``ctx`` here."""
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        self._t0 = ctx.t
        self._p0 = ctx.p.copy()

    @abstractmethod
    def command(self, ctx: HumanContext) -> HandCommand:
        """Intended hand motion (and EE wrench when holding) at ``ctx.t``."""

    @property
    def done(self) -> bool:
        """True once the behaviour has finished its script."""
        return False

    def _require_reset(self) -> None:
        if not hasattr(self, "_t0"):
            raise RuntimeError(f"{type(self).__name__}.command() called before reset()")


def min_jerk(
    p0: np.ndarray, p1: np.ndarray, duration: float, tau: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Minimum-jerk point-to-point move (quintic 10-15-6), at ``tau`` s after its start.

    Returns exact (p, v, a); holds ``p0`` before the start and ``p1`` after ``duration``.
    Peak speed is ``1.875 |p1 - p0| / duration``. (The profile itself is
    :func:`hrc_gym.motion.min_jerk`, shared with the robot's trajectories.)
    """
    if duration <= 0.0:
        return np.array(p1, dtype=float), np.zeros(3), np.zeros(3)
    return _min_jerk(p0, p1, tau, duration)


def closest_point_on_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Point of segment ``a``-``b`` closest to ``p`` (``a`` if the segment is degenerate)."""
    e = b - a
    ee = float(e @ e)
    if ee < 1e-18:
        return a.copy()
    t = min(max(float((p - a) @ e) / ee, 0.0), 1.0)
    return a + t * e


def check_link(link: str, ctx: HumanContext) -> None:
    """Raise UnknownNameError unless ``link`` is a capsule of ``ctx`` or ``"ee"``."""
    if link != EE_LINK and link not in ctx.segments:
        raise UnknownNameError("link", link, [*ctx.segments, EE_LINK])


def link_point(link: str, ctx: HumanContext, p: np.ndarray) -> tuple[np.ndarray, float]:
    """Closest point of ``link`` to ``p`` and the link radius (0 for ``"ee"``), m."""
    if link == EE_LINK:
        return ctx.ee_pos.copy(), 0.0
    check_link(link, ctx)
    a, b = ctx.segments[link]
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return closest_point_on_segment(p, a, b), float(ctx.radii[link])
