"""HumanObserver: what a person sees of the cell, as the adversary's observation vector.

The observation is a function of the :class:`~hrc_gym.human.HumanContext` sequence alone, so
the env (:class:`~hrc_gym.adversary.env.HumanAdversaryEnv`, which builds it from the context
after each step) and :class:`~hrc_gym.adversary.policy_human.PolicyHuman` (from the context it
gets before each step in any other id) build the same vector from the same state.

A person sees where the links are and how they move, not joint angles: every capsule's two
end points ``a_i``, ``b_i`` and their velocities, estimated (as a person does) from the last
two views, ``(a_i(t) - a_i(t - Δt)) / Δt`` (zero on the first view of an episode); the
surface distance ``d_i`` from the hand to each capsule (eq. 5); the EE (TCP) and its
velocity; the hand's own position and velocity (proprioception); the episode clock and the
robot's task clock (the phase of its schedule); the contact force on the hand.

Layout (world frame, z up; ``K = 7`` capsules in ``hrc_gym.robot.names.CAPSULES`` order,
shoulder to gripper):

| index | name | unit |
|---|---|---|
| 0 - 6K-1 | ``a_i``, ``b_i`` per capsule (6 per capsule) | m |
| 6K - 12K-1 | ``ȧ_i``, ``ḃ_i`` per capsule | m/s |
| 12K - 13K-1 | ``d_i`` per capsule | m |
| 13K - 13K+2 | EE position | m |
| 13K+3 - 13K+5 | EE velocity | m/s |
| 13K+6 - 13K+8 | hand centre ``p_h`` | m |
| 13K+9 - 13K+11 | hand velocity ``ṗ_h`` | m/s |
| 13K+12 | episode time ``t`` | s |
| 13K+13 | task clock ``task_time`` | s |
| 13K+14 | contact force on the hand | kN |

``K = 7``: 106 entries, ``float32``.
"""
from __future__ import annotations

import numpy as np
from gymnasium import spaces

from hrc_gym.human.context import HumanContext
from hrc_gym.robot.names import CAPSULES

__all__ = ["HumanObserver", "OBS_DIM", "observation_space"]

K = len(CAPSULES)
OBS_DIM = 13 * K + 15
# Bound of every entry (the space is a Box for SB3; no physical entry comes near it).
OBS_BOUND = 1.0e3


def observation_space() -> spaces.Box:
    """``Box(-1000, 1000, (106,), float32)``; the layout is the module docstring's."""
    return spaces.Box(-OBS_BOUND, OBS_BOUND, shape=(OBS_DIM,), dtype=np.float32)


def surface_distances(ctx: HumanContext) -> np.ndarray:
    """``d_i`` (m): hand sphere to every capsule of ``CAPSULES``, surface to surface (eq. 5)."""
    p = ctx.p
    out = np.empty(K)
    for i, name in enumerate(CAPSULES):
        a, b = ctx.segments[name]
        e = b - a
        ee = float(e @ e)
        s = 0.0 if ee < 1e-18 else min(max(float((p - a) @ e) / ee, 0.0), 1.0)
        out[i] = float(np.linalg.norm(p - (a + s * e))) - ctx.radii[name] - ctx.r_h
    return out


class HumanObserver:
    """Turns each context into the observation (module docstring). ``reset(ctx)`` at the
    start of an episode, then ``observe(ctx)`` once per control step; ``dt`` (s) is the
    control period the velocities are estimated over."""

    def __init__(self, dt: float = 0.01):
        self.dt = float(dt)
        self._prev: np.ndarray | None = None

    def _points(self, ctx: HumanContext) -> np.ndarray:
        return np.concatenate([np.concatenate(ctx.segments[n]) for n in CAPSULES])

    def reset(self, ctx: HumanContext) -> np.ndarray:
        self._prev = None
        return self.observe(ctx)

    def observe(self, ctx: HumanContext) -> np.ndarray:
        pts = self._points(ctx)
        vel = np.zeros_like(pts) if self._prev is None else (pts - self._prev) / self.dt
        self._prev = pts
        obs = np.concatenate([pts, vel, surface_distances(ctx), ctx.ee_pos, ctx.ee_vel, ctx.p, ctx.v,
                              [ctx.t, 0.0 if not np.isfinite(ctx.task_time) else ctx.task_time,
                               ctx.contact_force / 1000.0]])
        return np.clip(obs, -OBS_BOUND, OBS_BOUND).astype(np.float32)
