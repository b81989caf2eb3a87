"""Behaviours that hold the robot: Guide (eq. (4)), Handover (both approach it with
:class:`~hrc_gym.human.behaviours_approach.Approach` first)."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from hrc_gym.human.behaviour import EE_LINK, HumanBehaviour, as_float, min_jerk
from hrc_gym.human.behaviours_approach import Approach
from hrc_gym.human.context import HandCommand, HumanContext, as_vec3
from hrc_gym.human.spec import register

__all__ = ["Guide", "Handover"]

_Vec = tuple[float, float, float]


def _gain(k: object, what: str) -> np.ndarray:
    """Scalar, (3,) diagonal or (3, 3) gain -> finite (3, 3) matrix."""
    try:
        g = np.array(k, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be a scalar or a (3, 3) matrix, got {k!r}") from exc
    if g.shape == ():
        g = g * np.eye(3)
    elif g.shape == (3,):
        g = np.diag(g)
    if g.shape != (3, 3) or not np.all(np.isfinite(g)):
        raise ValueError(f"{what} must be a finite scalar, (3,) or (3, 3) gain, got {k!r}")
    return g


class _ReachForEE(Approach):
    """The grasp's approach: contact mode toward the TCP point itself (radius 0). A grasp is a
    deliberate reach: braking is relative to the TCP, 35 mm inside the gripper capsule, so the
    hand meets the gripper at nearly ``approach_speed`` (an :class:`Approach` to ``"ee"``
    brakes before the gripper's surface instead)."""

    def _geometry(self, ctx: HumanContext) -> tuple:
        e = ctx.ee_pos.copy()
        return e, e, e, 0.0


class _Grasp(HumanBehaviour):
    """Reach for the EE to contact (:class:`_ReachForEE`), hold it, release, retract (shared
    by Guide, Handover).

    While holding, the commanded hand position is ``ctx.ee_pos + offset`` with the
    world-frame hand-EE offset at grasp time, velocity ``ctx.ee_vel``, ``holding=True``.
    On release the hand retracts ``retract_distance`` m away from the EE (min-jerk,
    ``retract_duration`` s). ``phase`` is "approach", "hold", "retract" or "done".
    """

    def __init__(
        self,
        *,
        approach_speed: float,
        start_time: float,
        ramp_time: float,
        retract_distance: float,
        retract_duration: float,
    ) -> None:
        cls = type(self).__name__
        self._approach = _ReachForEE(
            link=EE_LINK, speed=approach_speed, start_time=start_time, ramp_time=ramp_time
        )
        self.approach_speed = self._approach.speed
        self.start_time = self._approach.start_time
        self.ramp_time = self._approach.ramp_time
        self.retract_distance = as_float(retract_distance, f"{cls}.retract_distance", low=0.0)
        self.retract_duration = as_float(
            retract_duration, f"{cls}.retract_duration", low=0.0, strict=True
        )
        self.phase = "approach"

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        super().reset(rng, ctx)
        self._approach.reset(rng, ctx)
        self.phase = "approach"
        self._t_last = ctx.t

    def _on_grasp(self, ctx: HumanContext) -> None:
        """Called once when the hand grasps the EE."""

    def _wrench(self, ctx: HumanContext, dt: float) -> tuple[np.ndarray, np.ndarray, bool]:
        """(force_ee N, torque_ee N m, release?) while holding."""
        raise NotImplementedError

    def command(self, ctx: HumanContext) -> HandCommand:
        self._require_reset()
        dt = max(ctx.t - self._t_last, 0.0)
        self._t_last = ctx.t
        if self.phase == "approach":
            cmd = self._approach.command(ctx)
            if not self._approach.done:
                return cmd
            self.phase = "hold"
            self._offset = ctx.p - ctx.ee_pos
            self._t_grasp = ctx.t
            self._on_grasp(ctx)
            dt = 0.0
        if self.phase == "hold":
            force, torque, release = self._wrench(ctx, dt)
            if not release:
                return HandCommand(
                    p=ctx.ee_pos + self._offset,
                    v=ctx.ee_vel,
                    a=np.zeros(3),
                    force_ee=force,
                    torque_ee=torque,
                    holding=True,
                )
            away = ctx.p - ctx.ee_pos
            n = float(np.linalg.norm(away))
            away = away / n if n > 1e-9 else np.array([0.0, 0.0, 1.0])
            self._r0, self._r1 = ctx.p.copy(), ctx.p + self.retract_distance * away
            self._t_release = ctx.t
            self.phase = "retract"
        tau = ctx.t - self._t_release
        if tau >= self.retract_duration or self.retract_distance == 0.0:
            self.phase = "done"
        p, v, a = min_jerk(self._r0, self._r1, self.retract_duration, tau)
        return HandCommand(p=p, v=v, a=a)

    @property
    def done(self) -> bool:
        return self.phase == "done"


@register
class Guide(_Grasp):
    """Hand-guiding, eq. (4): grasp the EE and pull it toward ``goal`` p_g (m).

    While holding, ``force_ee = -K_hp (p_e - p_g) - K_hd p_e_dot`` (gains scalar,
    (3,) diagonal or (3, 3); N/m and N s/m), saturated to ``|force_ee| <= max_force`` N.
    Releases once ``|p_e - p_g| < tol`` m and ``|p_e_dot| < 0.01`` m/s have held for
    ``settle_time`` s (or after ``max_hold_time`` s of holding, if given), then retracts.
    ``goal=None`` -> EE position at grasp + ``displacement`` (m).
    """

    name: ClassVar[str] = "guide"

    def __init__(
        self,
        *,
        goal: _Vec | None = None,
        displacement: _Vec = (0.0, 0.0, 0.1),
        K_hp: float | np.ndarray = 60.0,
        K_hd: float | np.ndarray = 30.0,
        max_force: float = 40.0,
        tol: float = 0.01,
        settle_time: float = 0.5,
        max_hold_time: float | None = None,
        approach_speed: float = 0.3,
        start_time: float = 0.0,
        ramp_time: float = 0.2,
        retract_distance: float = 0.15,
        retract_duration: float = 0.5,
    ) -> None:
        super().__init__(
            approach_speed=approach_speed,
            start_time=start_time,
            ramp_time=ramp_time,
            retract_distance=retract_distance,
            retract_duration=retract_duration,
        )
        self.goal = None if goal is None else as_vec3(goal, "Guide.goal")
        self.displacement = as_vec3(displacement, "Guide.displacement")
        self.K_hp = _gain(K_hp, "Guide.K_hp")
        self.K_hd = _gain(K_hd, "Guide.K_hd")
        self.max_force = as_float(max_force, "Guide.max_force", low=0.0)
        self.tol = as_float(tol, "Guide.tol", low=0.0, strict=True)
        self.settle_time = as_float(settle_time, "Guide.settle_time", low=0.0)
        self.max_hold_time = (
            None
            if max_hold_time is None
            else as_float(max_hold_time, "Guide.max_hold_time", low=0.0)
        )
        self.p_g: np.ndarray | None = None  # goal used in eq. (4), set at grasp

    def _on_grasp(self, ctx: HumanContext) -> None:
        self.p_g = ctx.ee_pos + self.displacement if self.goal is None else self.goal.copy()
        self._settled = 0.0

    def _wrench(self, ctx: HumanContext, dt: float) -> tuple[np.ndarray, np.ndarray, bool]:
        err = ctx.ee_pos - self.p_g
        force = -self.K_hp @ err - self.K_hd @ ctx.ee_vel
        n = float(np.linalg.norm(force))
        if n > self.max_force:
            force = force * (self.max_force / n)
        if np.linalg.norm(err) < self.tol and np.linalg.norm(ctx.ee_vel) < 0.01:
            self._settled += dt
        else:
            self._settled = 0.0
        timeout = self.max_hold_time is not None and ctx.t - self._t_grasp >= self.max_hold_time
        return force, np.zeros(3), self._settled >= self.settle_time or timeout


@register
class Handover(_Grasp):
    """Grasp the EE, twist it with ``torque_ee = torque * tool_axis`` for ``twist_duration`` s.

    Tool axis = ``ctx.ee_rot[:, 2]``; ``torque`` in N m (default 1.0, above the paper's
    0.6 N m release threshold). Then release and retract as in :class:`Guide`.
    """

    name: ClassVar[str] = "handover"

    def __init__(
        self,
        *,
        torque: float = 1.0,
        twist_duration: float = 0.5,
        approach_speed: float = 0.3,
        start_time: float = 0.0,
        ramp_time: float = 0.2,
        retract_distance: float = 0.15,
        retract_duration: float = 0.5,
    ) -> None:
        super().__init__(
            approach_speed=approach_speed,
            start_time=start_time,
            ramp_time=ramp_time,
            retract_distance=retract_distance,
            retract_duration=retract_duration,
        )
        self.torque = as_float(torque, "Handover.torque")
        self.twist_duration = as_float(twist_duration, "Handover.twist_duration", low=0.0)

    def _wrench(self, ctx: HumanContext, dt: float) -> tuple[np.ndarray, np.ndarray, bool]:
        axis = ctx.ee_rot[:, 2]
        n = float(np.linalg.norm(axis))
        axis = axis / n if n > 1e-12 else axis
        release = ctx.t - self._t_grasp >= self.twist_duration
        return np.zeros(3), self.torque * axis, release
