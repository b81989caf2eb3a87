"""Shared driver: a robot link driven into a stopped hand under a filter (the contact sweep).

**A moving link.** For a point at parameter ``t`` of link capsule ``k``, one joint ``j`` is ramped
at constant speed so that the point moves at ``speed`` along ``±u``, ``u`` the part of that
joint's Jacobian column at the point *across* the link (normalised); the hand stands on that
path, ``gap`` m beyond contact, offset ``height`` m across both. The candidates are tried in
order — the poses of :data:`POSES` (home first), in each the joints by how fast they move the
point across the link (at least :data:`MIN_SPEED` m/s per rad/s and :data:`MIN_ACROSS` of its speed, so ``speed`` needs at most
~2.5 rad/s at 0.3 m/s) — and the first whose hand starts above the table and clear of every link is taken:
other poses and other approach directions where the home pose has none (the forearm near the
elbow moves only along itself at home; a hand placed in the arm's plane lands on another link).

**The shoulder** is fixed to the base (its Jacobian is zero: no motion of the robot moves it),
so a hand beside it can only be hit by another link. Its cases put the hand ``clearance`` m from
the shoulder's surface at height ``t`` along it, on the circle the upper arm's base end sweeps
when the base joint turns, ``gap`` m ahead of the upper arm (``side`` = turning direction); the
base joint is ramped so that the upper arm's base end moves at ``speed``.

The nominal torque is a computed-torque joint PD on that ramp, which ends 5 cm past the hand:
the link keeps pushing. Uses only the public API (``TrackEnv``, ``TVZCBFFilter``, ``RobotModel``).
"""
from __future__ import annotations

import numpy as np

from hrc_gym.envs.track import TrackEnv
from hrc_gym.robot import RobotModel, names
from hrc_gym.safety.geometry import segment_distance_batch
from hrc_gym.wrappers import TVZCBFFilter

R_H = 0.05
KP, KD = 400.0, 40.0
TABLE_TOP = 0.02  # m, the table top of the scene
MIN_SPEED = 0.12  # m/s per rad/s: slowest accepted motion of the point across its link
MIN_ACROSS = 0.7  # the point's motion must be at least this fraction across the link
MIN_CLEAR = 0.015  # m: the hand starts at least this far from every link
HOME = TrackEnv.HOME_QPOS
POSES = (HOME,  # then: upper arm tilted forward (the elbow off the base axis), wrist turned, elbow opened
         HOME + np.array([0.0, 0.45, -0.45, 0.0, 0.0, 0.0]),
         HOME + np.array([0.0, 0.0, 0.0, 0.6, 0.8, 0.0]),
         HOME + np.array([0.0, 0.6, -1.2, 0.0, 0.0, 0.0]))
SHOULDER_CLEARANCES = (0.016, 0.03)
POSITIONS = (0.1, 0.3, 0.5, 0.7, 0.9)
SHOULDER_POSITIONS = (0.55, 0.65, 0.75, 0.85, 0.95)  # its upper part: below it the hand is in the table


def positions(cap: str) -> tuple[float, ...]:
    """The 5 positions along a link at which the sweep places the hand."""
    return SHOULDER_POSITIONS if cap == "shoulder" else POSITIONS


def _point(robot, q, k, t):
    s = robot.compute(q, np.zeros(6))
    p = (1 - t) * s.cap_pos[k, 0] + t * s.cap_pos[k, 1]
    J = (1 - t) * s.cap_jac[k, 0] + t * s.cap_jac[k, 1]
    axis = s.cap_pos[k, 1] - s.cap_pos[k, 0]
    return p, J, axis / np.linalg.norm(axis), s


def clearances(robot, s, hand) -> np.ndarray:
    """Surface distance from the hand sphere to every link capsule of state ``s``."""
    K = s.cap_pos.shape[0]
    return segment_distance_batch(np.tile(hand, (K, 1)), s.cap_pos[:, 0], s.cap_pos[:, 1], robot.capsule_radii, R_H).d


def _valid(robot, s, hand) -> bool:
    return hand[2] - R_H >= TABLE_TOP and clearances(robot, s, hand).min() >= MIN_CLEAR


def _moving_case(robot, k, t, side, height, gap, speed):
    for q0 in POSES:
        p, J, axis, s = _point(robot, q0, k, t)
        across = J - np.outer(axis, axis @ J)  # each column's motion across the link
        norms = np.linalg.norm(across, axis=0)
        for j in np.argsort(-norms, kind="stable"):
            if norms[j] < MIN_SPEED:
                break
            if norms[j] < MIN_ACROSS * np.linalg.norm(J[:, j]):
                continue  # mostly along the link: the arc misses the hand
            u = across[:, j] / norms[j]
            off = np.cross(u, axis)
            hand = p + side * u * (robot.capsule_radii[k] + R_H + gap) + height * off / np.linalg.norm(off)
            if _valid(robot, s, hand):
                return q0, hand, int(j), side * speed / norms[j], (gap + 0.05) / speed
    return None


def _shoulder_case(robot, t, side, clearance, gap, speed):
    k, ua = names.CAPSULES.index("shoulder"), names.CAPSULES.index("upper_arm")
    s = robot.compute(HOME, np.zeros(6))
    a, b = s.cap_pos[k]
    centre = (1 - t) * a + t * b
    base_end = s.cap_pos[ua, 0]
    rho = robot.capsule_radii[k] + R_H + clearance
    phi0 = np.arctan2(base_end[1], base_end[0])
    at = lambda phi: centre + rho * np.array([np.cos(phi), np.sin(phi), 0.0])  # noqa: E731
    lo, hi = 0.0, np.pi / 2  # the angle ahead of the upper arm at which the hand is gap m clear of it
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if clearances(robot, s, at(phi0 + side * mid))[ua] < gap else (lo, mid)
    hand = at(phi0 + side * hi)
    r_pan = float(np.linalg.norm(base_end[:2]))
    if not _valid(robot, s, hand) or clearances(robot, s, hand)[ua] > gap + 0.05:
        return None  # under the table, or out of the upper arm's reach at this height
    return HOME, hand, 0, side * speed / r_pan, (gap + 0.05) / speed


def case(robot, k, t, side, height, gap=0.06, speed=0.3):
    """``(start pose, hand position, joint, joint speed, duration)`` of one case, or ``None``
    where no candidate has a clear start (module docstring). For the shoulder ``height`` is
    replaced by a clearance from its surface (:data:`SHOULDER_CLEARANCES`, by the sign of
    ``height``)."""
    if names.CAPSULES[k] == "shoulder":
        return _shoulder_case(robot, t, side, SHOULDER_CLEARANCES[height > 0], gap, speed)
    return _moving_case(robot, k, t, side, height, gap, speed)


def run(k, t, side, height, *, speed=0.3, steps=80, region="hand", env_kwargs=None, **filter_kwargs):
    """Run one case; returns the per-step infos (``None`` if the case is skipped)."""
    env = TrackEnv(human="still", body_region=region, reset_noise_scale=0.0, hand_start_noise=0.0, **(env_kwargs or {}))
    robot = RobotModel()
    c = case(robot, k, t, side, height, speed=speed)
    if c is None:
        env.close()
        return None
    q_start, hand, j, omega, duration = c
    env.home_qpos = q_start.copy()
    env.hand_start = hand
    f = TVZCBFFilter(env, robot=robot, body_region=region, **filter_kwargs)
    _, info = f.reset(seed=0)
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
    """Peak force ratio over all / over optimal steps, contact, non-optimal and relaxed step
    counts, and the (robot-caused) cost steps among the optimal ones."""
    opt = [i for i in infos if i["filter_status"] == "optimal"]
    return {
        "max_ratio": max(i["force_ratio"] for i in infos),
        "max_ratio_optimal": max((i["force_ratio"] for i in opt), default=0.0),
        "max_force": max(i["contact_force"] for i in infos),
        "contact_steps": sum(i["contact_force"] > 0 for i in infos),
        "non_optimal": len(infos) - len(opt),
        "relaxed": sum(i["filter_status"] == "relaxed" for i in infos),
        "cost_optimal": sum(i["cost"] for i in opt),
        "cost_robot_optimal": sum(i["cost_robot"] for i in opt),
    }
