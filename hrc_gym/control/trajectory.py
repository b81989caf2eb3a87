"""Desired task trajectories ``p_d(t)``, ``R_d(t)``, ``u_d(t)`` (paper Sec. III.E, element 3).

A trajectory is any callable ``t -> TaskReference``; two are provided: a smooth
Lissajous curve (contactless tracking, Track-v0) and min-jerk waypoints with
gripper commands (pick-and-place).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from hrc_gym.motion import min_jerk, smoothstep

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
        al, dal, ddal = smoothstep(t / self.ramp_time)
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
