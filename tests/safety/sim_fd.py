"""Shared helpers: a rigid-gripper UR5e in MuJoCo (finger joints removed, so its arm dynamics
are exactly Pinocchio's at finger q = 0) and measurement of point velocities from MuJoCo."""
from __future__ import annotations

import mujoco
import numpy as np

from hrc_gym.assets import asset_path
from hrc_gym.robot import RobotModel, names
from hrc_gym.safety.context import HumanSpheres, SafetyContext


def rigid_arm(dt: float = 1e-5):
    spec = mujoco.MjSpec.from_file(str(asset_path("ur5e.xml")))
    for a in names.FINGER_ACTUATORS:
        spec.delete(spec.actuator(a))
    for j in names.FINGER_JOINTS:
        spec.delete(spec.joint(j))
    m = spec.compile()
    m.opt.timestep = dt
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4  # q and q̇ in step (no half-step lag)
    return m, mujoco.MjData(m)


def capsule_frame(m, d, capsule: str, rng):
    """``(a, b, r_r, axis, perp)`` of ``capsule`` at MuJoCo's current state: its end points, radius,
    unit axis and a random unit vector perpendicular to it (drawn from ``rng``)."""
    sa, sb = names.capsule_sites(capsule)
    a, b = d.site(sa).xpos.copy(), d.site(sb).xpos.copy()
    r_r = m.geom(names.capsule_geom(capsule)).size[0]
    axis = (b - a) / np.linalg.norm(b - a)
    perp = np.cross(axis, rng.normal(size=3))
    return a, b, r_r, axis, perp / np.linalg.norm(perp)


def site_state(m, d, site: str) -> tuple[np.ndarray, np.ndarray]:
    sid = m.site(site).id
    v6 = np.zeros(6)
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, sid, v6, 0)
    return d.site_xpos[sid].copy(), v6[3:].copy()


def context(robot: RobotModel, d, hand_p, hand_v, hand_a, r_h, F_h=None, T_h=None) -> SafetyContext:
    s = robot.compute(d.qpos[:6].copy(), d.qvel[:6].copy())
    hands = HumanSpheres.one(hand_p, hand_v, hand_a, r_h)
    return SafetyContext.build(s, np.zeros(3) if F_h is None else F_h, np.zeros(3) if T_h is None else T_h, hands)


def central_difference(m, d, tau, quantity, n_half: int = 2):
    """Step the sim with constant ``tau``; return quantity(t0) and (q(t0+h)-q(t0-h))/2h,
    where ``quantity(m, d, t)`` is evaluated after mj_forward at each sample."""
    dt = m.opt.timestep
    samples = []
    for i in range(2 * n_half + 1):
        d.ctrl[:6] = tau
        mujoco.mj_forward(m, d)
        samples.append(quantity(m, d, i * dt))
        mujoco.mj_step(m, d)
    mid = samples[n_half]
    fd = (samples[2 * n_half] - samples[0]) / (2 * n_half * dt)
    return mid, fd
