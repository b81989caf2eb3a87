"""Contact-free hand motions: Still, Reach, PassBy, RandomReach, Trajectory (SI units).

Times called ``start_time`` are episode times (s); a motion starts at
``max(start_time, reset time)``, so inside a :class:`Sequence` ``start_time=0``
means "as soon as this behaviour is active".
"""

from __future__ import annotations

from collections.abc import Callable
from typing import ClassVar

import numpy as np

from hrc_gym.human.behaviour import HumanBehaviour, as_float, min_jerk
from hrc_gym.human.context import HandCommand, HumanContext, as_vec3
from hrc_gym.human.spec import register

__all__ = ["Still", "Reach", "PassBy", "RandomReach", "Trajectory"]

_Vec = tuple[float, float, float]


def _opt_vec(x: object, what: str) -> np.ndarray | None:
    return None if x is None else as_vec3(x, what)


def _opt_duration(x: object, what: str) -> float | None:
    return None if x is None else as_float(x, what, low=0.0)


@register
class Still(HumanBehaviour):
    """Hold ``position`` (m; default: the hand position at reset).

    ``done`` after ``duration`` s from reset (never if ``duration is None``).
    """

    name: ClassVar[str] = "still"

    def __init__(self, *, position: _Vec | None = None, duration: float | None = None) -> None:
        self.position = _opt_vec(position, "Still.position")
        self.duration = _opt_duration(duration, "Still.duration")
        self._t = 0.0

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        super().reset(rng, ctx)
        self._target = self._p0 if self.position is None else self.position.copy()
        self._t = ctx.t

    def command(self, ctx: HumanContext) -> HandCommand:
        self._require_reset()
        self._t = ctx.t
        return HandCommand.hold(self._target)

    @property
    def done(self) -> bool:
        return (
            self.duration is not None
            and hasattr(self, "_t0")
            and self._t - self._t0 >= self.duration
        )


@register
class Reach(HumanBehaviour):
    """Minimum-jerk reach (quintic 10-15-6) from the reset position to ``target`` (m).

    The move lasts ``duration`` s and starts at ``start_time`` (s); exact analytic
    p, v, a. ``target=None`` reaches to the EE (TCP) position at reset.
    """

    name: ClassVar[str] = "reach"

    def __init__(
        self,
        *,
        target: _Vec | None = None,
        duration: float = 1.0,
        start_time: float = 0.0,
    ) -> None:
        self.target = _opt_vec(target, "Reach.target")
        self.duration = as_float(duration, "Reach.duration", low=0.0, strict=True)
        self.start_time = as_float(start_time, "Reach.start_time")
        self._t = -np.inf

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        super().reset(rng, ctx)
        self._goal = ctx.ee_pos.copy() if self.target is None else self.target.copy()
        self._start = max(self.start_time, ctx.t)
        self._t = ctx.t

    def command(self, ctx: HumanContext) -> HandCommand:
        self._require_reset()
        self._t = ctx.t
        p, v, a = min_jerk(self._p0, self._goal, self.duration, ctx.t - self._start)
        return HandCommand(p=p, v=v, a=a)

    @property
    def done(self) -> bool:
        return hasattr(self, "_start") and self._t >= self._start + self.duration


@register
class PassBy(HumanBehaviour):
    """Straight pass from ``start`` to ``end`` (m) with min-jerk timing.

    Duration = 1.875 |end - start| / ``speed``, so the *peak* speed equals ``speed``
    (m/s) and the ends are smooth (zero velocity and acceleration). The pass starts
    at ``start_time`` (s). ``start=None`` uses the hand position at reset; otherwise,
    if the hand is elsewhere, it first moves to ``start`` with a min-jerk reach at the
    same peak speed (the pass then starts when that ends, if later). ``end=None``
    mirrors ``start`` through the EE position in the horizontal plane (a pass that
    crosses the TCP's vertical line at the start height).
    """

    name: ClassVar[str] = "pass_by"

    def __init__(
        self,
        *,
        start: _Vec | None = None,
        end: _Vec | None = None,
        speed: float = 0.5,
        start_time: float = 0.0,
    ) -> None:
        self.start = _opt_vec(start, "PassBy.start")
        self.end = _opt_vec(end, "PassBy.end")
        self.speed = as_float(speed, "PassBy.speed", low=0.0, strict=True)
        self.start_time = as_float(start_time, "PassBy.start_time")
        self._t = -np.inf

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        super().reset(rng, ctx)
        a = self._p0 if self.start is None else self.start.copy()
        if self.end is None:
            b = a + 2.0 * (ctx.ee_pos - a) * np.array([1.0, 1.0, 0.0])
        else:
            b = self.end.copy()
        dist = float(np.linalg.norm(b - a))
        if dist < 1e-6:
            raise ValueError(f"PassBy: start {a} and end {b} coincide; pass an explicit end")
        self._a, self._b = a, b
        self._t_transfer = 1.875 * float(np.linalg.norm(a - self._p0)) / self.speed
        self._t1 = max(self.start_time, ctx.t + self._t_transfer)
        self._duration = 1.875 * dist / self.speed
        self._t = ctx.t

    def command(self, ctx: HumanContext) -> HandCommand:
        self._require_reset()
        self._t = ctx.t
        if ctx.t < self._t1:
            p, v, a = min_jerk(self._p0, self._a, self._t_transfer, ctx.t - self._t0)
        else:
            p, v, a = min_jerk(self._a, self._b, self._duration, ctx.t - self._t1)
        return HandCommand(p=p, v=v, a=a)

    @property
    def done(self) -> bool:
        return hasattr(self, "_t1") and self._t >= self._t1 + self._duration


@register
class RandomReach(HumanBehaviour):
    """Seeded sequence of min-jerk reaches to points drawn uniformly in a box.

    Box ``low``..``high`` (m); default: the EE position at reset +- (0.3, 0.3, 0.2) m.
    Each reach lasts a duration drawn from ``duration_range`` (s), lengthened if
    needed so the peak speed stays <= ``max_speed`` (m/s), followed by a pause drawn
    from ``pause_range`` (s). Draws come only from a child generator seeded from the
    rng given to ``reset`` (one draw), so equal seeds give equal trajectories.
    ``done`` after ``n_reaches`` reaches (never if None).
    """

    name: ClassVar[str] = "random_reach"

    def __init__(
        self,
        *,
        low: _Vec | None = None,
        high: _Vec | None = None,
        duration_range: tuple[float, float] = (0.6, 1.5),
        pause_range: tuple[float, float] = (0.0, 0.5),
        max_speed: float = 1.5,
        n_reaches: int | None = None,
        start_time: float = 0.0,
    ) -> None:
        self.low = _opt_vec(low, "RandomReach.low")
        self.high = _opt_vec(high, "RandomReach.high")
        if (self.low is None) != (self.high is None):
            raise ValueError("RandomReach: give both low and high, or neither")
        if self.low is not None and np.any(self.low > self.high):
            raise ValueError(f"RandomReach: low {self.low} must be <= high {self.high}")
        self.duration_range = self._range(duration_range, "duration_range", strict=True)
        self.pause_range = self._range(pause_range, "pause_range", strict=False)
        self.max_speed = as_float(max_speed, "RandomReach.max_speed", low=0.0, strict=True)
        if n_reaches is not None and (int(n_reaches) != n_reaches or n_reaches < 1):
            raise ValueError(f"RandomReach.n_reaches must be a positive int, got {n_reaches!r}")
        self.n_reaches = None if n_reaches is None else int(n_reaches)
        self.start_time = as_float(start_time, "RandomReach.start_time")

    @staticmethod
    def _range(r: object, what: str, *, strict: bool) -> tuple[float, float]:
        try:
            lo, hi = r  # type: ignore[misc]
        except (TypeError, ValueError) as exc:
            raise ValueError(f"RandomReach.{what} must be a (min, max) pair, got {r!r}") from exc
        lo = as_float(lo, f"RandomReach.{what}[0]", low=0.0, strict=strict)
        hi = as_float(hi, f"RandomReach.{what}[1]", low=lo)
        return lo, hi

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        super().reset(rng, ctx)
        self._rng = np.random.default_rng(int(rng.integers(0, 2**63 - 1)))
        if self.low is None:
            half = np.array([0.3, 0.3, 0.2])
            self._low, self._high = ctx.ee_pos - half, ctx.ee_pos + half
        else:
            self._low, self._high = self.low.copy(), self.high.copy()
        self._count = 0
        self._seg_end = max(self.start_time, ctx.t)  # end of the last pause
        self._from = self._to = self._p0.copy()
        self._seg_start, self._seg_T = self._seg_end, 0.0
        self._finished = False

    def _next(self) -> None:
        self._from = self._to
        self._to = self._rng.uniform(self._low, self._high)
        T = float(self._rng.uniform(*self.duration_range))
        T = max(T, 1.875 * float(np.linalg.norm(self._to - self._from)) / self.max_speed)
        pause = float(self._rng.uniform(*self.pause_range))
        self._seg_start, self._seg_T = self._seg_end, T
        self._seg_end = self._seg_start + T + pause
        self._count += 1

    def command(self, ctx: HumanContext) -> HandCommand:
        self._require_reset()
        while not self._finished and ctx.t >= self._seg_end:
            if self.n_reaches is not None and self._count >= self.n_reaches:
                self._finished = True
            else:
                self._next()
        p, v, a = min_jerk(self._from, self._to, self._seg_T, ctx.t - self._seg_start)
        return HandCommand(p=p, v=v, a=a)

    @property
    def done(self) -> bool:
        return getattr(self, "_finished", False)


@register
class Trajectory(HumanBehaviour):
    """Wrap a user callable ``fn(t) -> (p, v, a)`` (m, m/s, m/s^2).

    ``t`` is the episode time (s), or the time since reset if ``relative_time``.
    ``done`` after ``duration`` s from reset (never if None).
    """

    name: ClassVar[str] = "callable"

    def __init__(
        self,
        *,
        fn: Callable[[float], tuple[object, object, object]] | None = None,
        duration: float | None = None,
        relative_time: bool = False,
    ) -> None:
        if fn is None or not callable(fn):
            raise ValueError(f"Trajectory needs a callable fn(t) -> (p, v, a), got {fn!r}")
        self.fn = fn
        self.duration = _opt_duration(duration, "Trajectory.duration")
        self.relative_time = bool(relative_time)
        self._t = -np.inf

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        super().reset(rng, ctx)
        self._t = ctx.t

    def command(self, ctx: HumanContext) -> HandCommand:
        self._require_reset()
        self._t = ctx.t
        t = ctx.t - self._t0 if self.relative_time else ctx.t
        out = self.fn(t)
        if not isinstance(out, (tuple, list)) or len(out) != 3:
            raise ValueError(f"Trajectory fn(t={t}) must return a (p, v, a) triple, got {out!r}")
        p, v, a = (as_vec3(x, f"Trajectory fn(t={t}) {n}") for x, n in zip(out, "pva"))
        return HandCommand(p=p, v=v, a=a)

    @property
    def done(self) -> bool:
        return self.duration is not None and self._t - getattr(self, "_t0", np.inf) >= self.duration
