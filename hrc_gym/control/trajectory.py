"""Desired task trajectories ``p_d(t)``, ``R_d(t)``, ``u_d(t)`` (paper Sec. III.E, element 3).

A trajectory is any callable ``t -> TaskReference``; two are provided: a smooth
Lissajous curve (contactless tracking, Track-v0) and min-jerk waypoints with
gripper commands (pick-and-place).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

TOOL_DOWN = np.diag([1.0, -1.0, -1.0])  # tool z axis pointing down, x along world x


@dataclass(frozen=True)
class TaskReference:
    """Desired EE state at one time: position (m), velocity (m/s), acceleration (m/s²),
    orientation ``R_d``, angular velocity ``ω_d`` (rad/s) and acceleration ``ω̇_d``,
    and the gripper command ``u_d`` (1 closed, 0 open)."""

    p: np.ndarray
    v: np.ndarray
    a: np.ndarray
    R: np.ndarray = field(default_factory=lambda: TOOL_DOWN.copy())
    w: np.ndarray = field(default_factory=lambda: np.zeros(3))
    dw: np.ndarray = field(default_factory=lambda: np.zeros(3))
    u: float = 0.0


TrajectoryFn = Callable[[float], TaskReference]


def _smoothstep(x: float) -> tuple[float, float, float]:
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
    s, ds, dds = _smoothstep(t / duration)
    dp = p1 - p0
    return p0 + s * dp, ds / duration * dp, dds / duration**2 * dp


@dataclass(frozen=True)
class LissajousTrajectory:
    """``p_d(t) = c + α(t) A ∘ sin(2π f t + φ)`` with a min-jerk amplitude ramp ``α`` over
    ``ramp_time`` s, so the reference starts at rest at ``center``. Constant ``R_d``, ``u_d``."""

    center: np.ndarray
    amplitude: np.ndarray
    frequency: np.ndarray
    phase: np.ndarray
    ramp_time: float = 1.0
    R: np.ndarray = field(default_factory=lambda: TOOL_DOWN.copy())
    u: float = 0.0

    def __call__(self, t: float) -> TaskReference:
        w = 2 * np.pi * np.asarray(self.frequency, dtype=float)
        A = np.asarray(self.amplitude, dtype=float)
        arg = w * t + np.asarray(self.phase, dtype=float)
        s, c = np.sin(arg), np.cos(arg)
        al, dal, ddal = _smoothstep(t / self.ramp_time)
        dal, ddal = dal / self.ramp_time, ddal / self.ramp_time**2
        x, dx, ddx = A * s, A * w * c, -A * w * w * s
        p = np.asarray(self.center, dtype=float) + al * x
        v = dal * x + al * dx
        a = ddal * x + 2 * dal * dx + al * ddx
        return TaskReference(p=p, v=v, a=a, R=np.array(self.R, dtype=float), u=float(self.u))


@dataclass(frozen=True)
class Waypoint:
    """Reach ``p`` (m) by ``time`` (s) with a min-jerk move from the previous waypoint, then
    hold; ``u`` is the gripper command from this waypoint on."""

    time: float
    p: np.ndarray
    u: float = 0.0


class WaypointTrajectory:
    """Piecewise min-jerk trajectory through timed waypoints (constant orientation ``R``)."""

    def __init__(self, waypoints: Sequence[Waypoint], R: np.ndarray | None = None):
        if len(waypoints) < 1:
            raise ValueError("WaypointTrajectory needs at least one waypoint")
        times = [w.time for w in waypoints]
        if any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError(f"waypoint times must increase strictly, got {times}")
        self.waypoints = tuple(Waypoint(float(w.time), np.asarray(w.p, dtype=float), float(w.u)) for w in waypoints)
        self.R = TOOL_DOWN.copy() if R is None else np.asarray(R, dtype=float)

    def __call__(self, t: float) -> TaskReference:
        wps = self.waypoints
        if t <= wps[0].time:
            return TaskReference(p=wps[0].p.copy(), v=np.zeros(3), a=np.zeros(3), R=self.R.copy(), u=wps[0].u)
        for prev, nxt in zip(wps, wps[1:]):
            if t < nxt.time:
                p, v, a = min_jerk(prev.p, nxt.p, t - prev.time, nxt.time - prev.time)
                return TaskReference(p=p, v=v, a=a, R=self.R.copy(), u=prev.u)
        last = wps[-1]
        return TaskReference(p=last.p.copy(), v=np.zeros(3), a=np.zeros(3), R=self.R.copy(), u=last.u)
