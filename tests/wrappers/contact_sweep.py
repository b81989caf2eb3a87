"""Shared driver: a robot link driven into a stopped hand under a filter (the contact sweep).

For a point at parameter ``t`` of a link capsule (home pose), the joint ``j`` (of the first
three) that moves it fastest is ramped at constant speed so the point moves at ``speed`` along
``±u`` (``u`` = that joint's Jacobian column at the point); the hand stands on that path,
``gap`` m beyond contact, offset ``height`` m across it. The nominal torque is a computed-torque
joint PD on that ramp, which ends 5 cm past the hand: the link keeps pushing. Uses only the
public API (``TrackEnv``, ``TVZCBFFilter``, ``RobotModel``).
"""
from __future__ import annotations

import numpy as np

from hrc_gym.envs.track import TrackEnv
from hrc_gym.robot import RobotModel
from hrc_gym.wrappers import TVZCBFFilter

R_H = 0.05
KP, KD = 400.0, 40.0


def _point(robot, q, k, t):
    s = robot.compute(q, np.zeros(6))
    p = (1 - t) * s.cap_pos[k, 0] + t * s.cap_pos[k, 1]
    J = (1 - t) * s.cap_jac[k, 0] + t * s.cap_jac[k, 1]
    axis = s.cap_pos[k, 1] - s.cap_pos[k, 0]
    return p, J, axis / np.linalg.norm(axis)


def case(robot, q0, k, t, side, height, gap=0.06, speed=0.3):
    """``(hand position, joint, joint speed, duration)`` of one case, or ``None`` if the point
    barely moves or the hand would start in the table or near another link."""
    p, J, axis = _point(robot, q0, k, t)
    norms = np.linalg.norm(J[:, :3], axis=0)
    j = int(np.argmax(norms))
    if norms[j] < 0.05:
        return None
    u = J[:, j] / norms[j]
    across = np.cross(u, axis)
    if np.linalg.norm(across) < 1e-6:
        return None
    across /= np.linalg.norm(across)
    r_r = robot.capsule_radii[k]
    hand = p + side * u * (r_r + R_H + gap) + height * across
    if hand[2] - R_H < 0.02:
        return None
    omega = side * speed / norms[j]
    duration = (gap + 0.05) / speed
    return hand, j, omega, duration


def run(k, t, side, height, *, speed=0.3, steps=80, region="hand", env_kwargs=None, **filter_kwargs):
    """Run one case; returns the per-step infos (``None`` if the case is skipped)."""
    env = TrackEnv(human="still", body_region=region, reset_noise_scale=0.0, hand_start_noise=0.0, **(env_kwargs or {}))
    robot = RobotModel()
    c = case(robot, env.HOME_QPOS, k, t, side, height, speed=speed)
    if c is None:
        env.close()
        return None
    hand, j, omega, duration = c
    env.hand_start = hand
    f = TVZCBFFilter(env, robot=robot, body_region=region, **filter_kwargs)
    _, info = f.reset(seed=0)
    if min(info["distances"]) < 0.01:  # starts in contact with some link
        f.close()
        return None
    q0 = info["q"].copy()
    infos = []
    for i in range(steps):
        tt = min(i * env.dt, duration)
        q_ref = q0.copy()
        q_ref[j] += omega * tt
        qd_ref = np.zeros(6)
        qd_ref[j] = omega if i * env.dt < duration else 0.0
        s = robot.compute(info["q"], info["qd"], info["q_fingers"], info["qd_fingers"])
        tau = s.bias + s.M @ (KP * (q_ref - info["q"]) + KD * (qd_ref - info["qd"]))
        _, _, term, _, info = f.step(np.clip(tau, -robot.tau_max, robot.tau_max))
        infos.append(info)
        if term:
            break
    f.close()
    return infos


def summary(infos) -> dict:
    """Peak force ratio over all / over optimal steps, contact and non-optimal step counts, and
    the (robot-caused) cost steps among the optimal ones."""
    opt = [i for i in infos if i["filter_status"] == "optimal"]
    return {
        "max_ratio": max(i["force_ratio"] for i in infos),
        "max_ratio_optimal": max((i["force_ratio"] for i in opt), default=0.0),
        "max_force": max(i["contact_force"] for i in infos),
        "contact_steps": sum(i["contact_force"] > 0 for i in infos),
        "non_optimal": len(infos) - len(opt),
        "cost_optimal": sum(i["cost"] for i in opt),
        "cost_robot_optimal": sum(i["cost_robot"] for i in opt),
    }
