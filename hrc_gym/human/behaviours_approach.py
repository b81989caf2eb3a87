"""Approach: move the hand toward a robot link (chasing it or to a fixed point, from a chosen
side), stop at a distance or at contact."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from hrc_gym.errors import UnknownNameError
from hrc_gym.human.behaviour import (
    EE_LINK,
    HumanBehaviour,
    as_float,
    check_link,
    closest_point_on_segment,
    min_jerk,
)
from hrc_gym.human.context import HandCommand, HumanContext, as_vec3
from hrc_gym.human.spec import register

__all__ = ["APPROACH_MODES", "Approach"]

_Vec = tuple[float, float, float]
_CONTACT_GOAL = -0.01  # m: contact mode aims 1 cm "inside" so that contact surely happens
_ARRIVE_TOL = 1e-3  # m: stop_distance reached within this


def _ramp(x: float) -> tuple[float, float]:
    """Quintic 0->1 ramp on x in [0, 1] and its derivative d/dx (0 outside)."""
    if x <= 0.0:
        return 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0
    return x**3 * (10.0 - 15.0 * x + 6.0 * x * x), 30.0 * x * x * (1.0 - x) ** 2


def _brake(x: float) -> tuple[float, float]:
    """Speed factor sin(pi x / 2) on x in [0, 1] (1 beyond) and d/dx."""
    if x <= 0.0:
        return 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0
    return float(np.sin(0.5 * np.pi * x)), float(0.5 * np.pi * np.cos(0.5 * np.pi * x))


APPROACH_MODES = ("chase", "fixed")
GRIPPER = "gripper"  # the capsule around the TCP: where link="ee" is touched


@register
class Approach(HumanBehaviour):
    """Move toward ``link`` (a capsule name or ``"ee"``) at ``speed`` m/s, then stop and hold.

    Where it aims. A capsule: the closest point of its segment; its surface is where the
    distance is 0. ``"ee"``: the hand heads for the TCP, but the TCP lies inside the
    gripper capsule (35 mm below its surface on the UR5e), so distances are measured to the
    ``"gripper"`` capsule's surface: ``stop_distance=0`` stops the hand touching the gripper
    on its way to the TCP (a context without a ``"gripper"`` capsule: the TCP point, radius 0).

    ``mode``: ``"chase"`` (default) recomputes the goal every step from ``ctx``, so the hand
    follows a moving link; ``"fixed"`` freezes the link as it is when the approach begins
    (at ``start_time``, after any move to the start point) and goes there, wherever the link
    moves on (the hand still stops at a reported contact in contact mode).

    Where it comes from. By default the hand approaches from where it is at reset.
    ``start`` (m, world frame) or ``direction`` (a vector, normalised; the side the hand
    comes from, seen from the link) make it first move to a start point: ``start`` itself,
    or ``c + D direction`` with ``c`` the link's aim point at reset and ``D`` the hand's
    distance from ``c`` at reset (the same distance, from another side). That move is a
    straight min-jerk move from reset, peak speed ``speed`` (``1.875 |start - p_0| / speed``
    s long) that does not look for the robot: choose a start the hand can reach freely. The
    approach then begins at ``max(start_time, end of the move)``.

    Speed. From the approach's start the speed ramps up over ``ramp_time`` s (quintic, so
    acceleration starts at 0) and, within a braking zone of ``speed * ramp_time`` m before
    the goal, scales with sin(pi/2 x) of the remaining fraction x.

    ``stop_distance`` (m, hand-sphere surface to capsule surface; negative = press into the
    link) -> hold once within 1 mm of it, at the point where the distance is exactly
    ``stop_distance``. ``None`` -> contact mode: aim 1 cm past the surface (so contact
    happens at reduced speed) and hold the hand position where any contact is first
    reported (``ctx.in_contact_with`` / ``contact_force > 0``) or where the commanded
    surface distance reaches 0. ``done`` once holding; ``contact`` is True if it stopped
    because contact was reported.
    """

    name: ClassVar[str] = "approach"

    def __init__(
        self,
        *,
        link: str = EE_LINK,
        speed: float = 0.5,
        start_time: float = 0.0,
        ramp_time: float = 0.2,
        stop_distance: float | None = None,
        mode: str = "chase",
        direction: _Vec | None = None,
        start: _Vec | None = None,
    ) -> None:
        if not isinstance(link, str):
            raise ValueError(f"Approach.link must be a link name (str), got {link!r}")
        if mode not in APPROACH_MODES:
            raise UnknownNameError("Approach.mode", mode, APPROACH_MODES)
        if direction is not None and start is not None:
            raise ValueError("Approach: give direction or start, not both")
        self.link = link
        self.mode = mode
        self.speed = as_float(speed, "Approach.speed", low=0.0, strict=True)
        self.start_time = as_float(start_time, "Approach.start_time")
        self.ramp_time = as_float(ramp_time, "Approach.ramp_time", low=0.0, strict=True)
        self.stop_distance = (
            None if stop_distance is None else as_float(stop_distance, "Approach.stop_distance")
        )
        self.direction = None if direction is None else as_vec3(direction, "Approach.direction")
        if self.direction is not None:
            n = float(np.linalg.norm(self.direction))
            if n < 1e-9:
                raise ValueError(f"Approach.direction must be a nonzero vector, got {direction!r}")
            self.direction = self.direction / n
        self.start = None if start is None else as_vec3(start, "Approach.start")
        self.contact = False  # True if it stopped because contact was reported

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        super().reset(rng, ctx)
        check_link(self.link, ctx)
        self._p_ref = self._p0.copy()
        self._t_last = ctx.t
        self._start = max(self.start_time, ctx.t)
        self._move: tuple[np.ndarray, float] | None = None  # (start point, duration)
        start = self.start
        if self.direction is not None:
            c = self._aim(self._geometry(ctx), self._p0, ctx.r_h)[0]
            start = c + float(np.linalg.norm(self._p0 - c)) * self.direction
        if start is not None:
            T = 1.875 * float(np.linalg.norm(start - self._p0)) / self.speed
            self._move = (start, T)
            self._start = max(self._start, ctx.t + T)
        self._frozen: tuple | None = None
        self._hold: np.ndarray | None = None
        self.contact = False

    def _geometry(self, ctx: HumanContext) -> tuple:
        """(point to head for or None = the segment's closest point, a, b, radius) of the link."""
        if self.link == EE_LINK:
            if GRIPPER not in ctx.segments:
                return ctx.ee_pos.copy(), ctx.ee_pos.copy(), ctx.ee_pos.copy(), 0.0
            a, b = ctx.segments[GRIPPER]
            return ctx.ee_pos.copy(), np.array(a, float), np.array(b, float), float(ctx.radii[GRIPPER])
        a, b = ctx.segments[self.link]
        return None, np.array(a, float), np.array(b, float), float(ctx.radii[self.link])

    @staticmethod
    def _aim(geom: tuple, p: np.ndarray, r_h: float) -> tuple[np.ndarray, float]:
        """Point to head for from ``p`` and the surface distance hand sphere -> link (m)."""
        tcp, a, b, r = geom
        c = closest_point_on_segment(p, a, b)
        return (c if tcp is None else tcp), float(np.linalg.norm(p - c)) - r - r_h

    def _stop(self, p: np.ndarray) -> HandCommand:
        self._hold = p.copy()
        return HandCommand.hold(self._hold)

    def command(self, ctx: HumanContext) -> HandCommand:
        self._require_reset()
        dt = max(ctx.t - self._t_last, 0.0)
        self._t_last = ctx.t
        if self._hold is not None:
            return HandCommand.hold(self._hold)
        if self._move is not None and ctx.t < self._start:
            p, v, a = min_jerk(self._p0, self._move[0], self._move[1], ctx.t - self._t0)
            self._p_ref = p
            return HandCommand(p=p, v=v, a=a)
        if ctx.t < self._start:
            return HandCommand.hold(self._p_ref)
        if self._move is not None:  # the move to the start point is over
            self._p_ref, self._move = self._move[0].copy(), None
        contact_mode = self.stop_distance is None
        if contact_mode and ctx.in_contact:
            self.contact = True
            return self._stop(ctx.p)
        if self.mode == "fixed":
            if self._frozen is None:
                self._frozen = self._geometry(ctx)
            geom = self._frozen
        else:
            geom = self._geometry(ctx)
        c, d = self._aim(geom, self._p_ref, ctx.r_h)
        diff = c - self._p_ref
        dist = float(np.linalg.norm(diff))
        goal = _CONTACT_GOAL if contact_mode else self.stop_distance
        rem = d - goal
        if dist < 1e-9 or (d <= 0.0 if contact_mode else rem <= _ARRIVE_TOL):
            if not contact_mode and dist >= 1e-9:
                for _ in range(50):  # onto the stop distance (one pass along the line to a capsule)
                    self._p_ref = self._p_ref + max(rem, 0.0) * diff / dist
                    rem = self._aim(geom, self._p_ref, ctx.r_h)[1] - goal
                    if rem < 1e-12:
                        break
            return self._stop(self._p_ref)
        u = diff / dist
        brake_len = self.speed * self.ramp_time
        R, dR = _ramp((ctx.t - self._start) / self.ramp_time)
        B, dB = _brake(rem / brake_len)
        s = self.speed * R * B
        self._p_ref = self._p_ref + u * min(s * dt, max(rem, 0.0))
        ds = self.speed * (dR / self.ramp_time * B - R * dB * s / brake_len)
        return HandCommand(p=self._p_ref, v=s * u, a=ds * u)

    @property
    def done(self) -> bool:
        return getattr(self, "_hold", None) is not None
