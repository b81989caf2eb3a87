"""ActionHuman: the hand behaviour an agent's action drives (the adversary's actuator).

**Action: a velocity target**, ``u ∈ [-1, 1]³`` (float32), the hand's intended velocity
``v_t = v_max u`` (its norm capped at ``v_max``). Chosen over a raw acceleration because
(1) it keeps the ISO 13855 speed bound by construction, whatever the policy outputs;
(2) a zero-mean Gaussian policy (PPO's, at the start of training) then means "keep still",
not a random walk in velocity that drifts the hand into the workspace walls; (3) it is how
reaching is described (an intended velocity, smoothed by the arm). The arm's inertia and
strength are the acceleration bound: the commanded velocity follows the target at most at
``a_max`` (``|Δv| <= a_max Δt`` per control step), the commanded position integrates it.

Per control step ``Δt`` the command is ``(p_c, v_c, a_c)`` with
``a_c = clip_{a_max}(v_t - v_c) / Δt``, then ``p_c ← p_c + v_c Δt + a_c Δt²/2``,
``v_c ← v_c + a_c Δt`` (the env's hand drive follows exactly this quadratic within the step),
with the limits of :class:`~hrc_gym.adversary.limits.HumanLimits`:

* workspace: toward each wall of the box (above the table top), the target speed is capped
  at ``sqrt(a_max s)`` (``s`` the distance to the wall after this step's travel: braking at
  ``a_max/2`` per axis, braking taking the acceleration budget first), so the hand brakes within
  ``a_max`` and stops at the wall; a sampled step that still crosses it by a fraction of a millimetre
  is put back on the wall with zero velocity along that axis;
* leash: ``p_c`` stays within ``leash`` of the actual hand (a hand blocked by a link presses
  on it rather than building up an unbounded error).

``excess`` (read by the env's reward) measures how far the action asked beyond the limits:
``max(0, ‖v_max u‖ - v_max) / v_max`` plus the part of the target the walls removed, over
``v_max``.
"""
from __future__ import annotations

import numpy as np

from hrc_gym.adversary.limits import HumanLimits
from hrc_gym.human.behaviour import HumanBehaviour
from hrc_gym.human.context import HandCommand, HumanContext
from hrc_gym.validate import as_float, as_vector

__all__ = ["ActionHuman"]


class ActionHuman(HumanBehaviour):
    """A hand driven by :meth:`set_action` (module docstring).

    Args:
        limits: the hand's bounds (default :class:`HumanLimits`, ISO 13855 speed).
        dt: the env's control period, s.
    """

    name = "action"

    def __init__(self, *, limits: HumanLimits | None = None, dt: float = 0.01):
        if limits is not None and not isinstance(limits, HumanLimits):
            raise TypeError(f"limits must be a HumanLimits, got {type(limits).__name__}")
        self.limits = limits if limits is not None else HumanLimits()
        self.dt = as_float(dt, "dt", low=0.0, strict=True)
        self._u = np.zeros(3)
        self.excess = 0.0

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        super().reset(rng, ctx)
        self._low, self._high = self.limits.box(ctx.r_h)
        self._p = np.minimum(np.maximum(ctx.p, self._low), self._high)
        self._v = np.zeros(3)
        self._u = np.zeros(3)
        self.excess = 0.0

    def set_action(self, action) -> None:
        """The next velocity target, ``u ∈ [-1, 1]³`` (values outside are clipped; NaN/inf or a
        wrong shape raise ``ValueError``)."""
        self._u = as_vector(action, 3, "action (hand velocity target in [-1, 1])", "axes")

    def target_velocity(self) -> tuple[np.ndarray, float]:
        """``v_t`` (m/s) of the current action and its excess over ``v_max`` (fraction)."""
        lim = self.limits
        v_t = np.minimum(np.maximum(self._u, -1.0), 1.0) * lim.v_max
        speed = float(np.linalg.norm(v_t))
        if speed > lim.v_max:
            v_t *= lim.v_max / speed
        return v_t, max(0.0, speed - lim.v_max) / lim.v_max

    @staticmethod
    def _room(s: np.ndarray, a_w: float) -> np.ndarray:
        """Largest speed (m/s) toward a wall ``s`` m away that a deceleration ``a_w`` stops at it."""
        return np.sqrt(2.0 * a_w * np.maximum(s, 0.0))

    def command(self, ctx: HumanContext) -> HandCommand:
        self._require_reset()
        lim, dt = self.limits, self.dt
        off = self._p - ctx.p
        n = float(np.linalg.norm(off))
        if n > lim.leash:
            self._p = ctx.p + off * (lim.leash / n)
        v_t, excess = self.target_velocity()
        # Walls: toward each wall at most the speed from which a_w = a_max/2 (three walls at a
        # corner: 0.87 a_max together) stops the hand at it, per axis, measured from where this
        # step's travel takes the hand (discrete time).
        a_w = 0.5 * lim.a_max
        room_hi = self._room(self._high - self._p - np.maximum(self._v, 0.0) * dt, a_w)
        room_lo = self._room(self._p - self._low + np.minimum(self._v, 0.0) * dt, a_w)
        v_w = np.minimum(np.maximum(v_t, -room_lo), room_hi)
        excess += float(np.linalg.norm(v_t - v_w)) / lim.v_max
        dv = v_w - self._v
        # Braking for a wall comes first: the axes moving too fast toward a wall get the budget
        # a_max dt first, the others what is left (|Δv| <= a_max dt in all).
        brake = (self._v > room_hi) | (self._v < -room_lo)
        budget = lim.a_max * dt
        dv_b = np.where(brake, dv, 0.0)
        n_b = float(np.linalg.norm(dv_b))
        if n_b > budget:
            dv_b *= budget / n_b
            n_b = budget
        dv_o = np.where(brake, 0.0, dv)
        n_o, rest = float(np.linalg.norm(dv_o)), np.sqrt(max(budget * budget - n_b * n_b, 0.0))
        if n_o > rest:
            dv_o *= rest / n_o
        dv = dv_b + dv_o
        a = dv / dt
        p, v = self._p.copy(), self._v.copy()
        p_next = p + v * dt + 0.5 * a * dt * dt
        # The braking curve is exact in continuous time; a sampled step may still cross a wall
        # by a fraction of a millimetre: the next point is put back on the wall, at rest there.
        self._p = np.minimum(np.maximum(p_next, self._low), self._high)
        self._v = np.where(self._p != p_next, 0.0, v + dv)
        self.excess = excess
        return HandCommand(p=p, v=v, a=a)
