"""Task set (eqs. 25-26) and orientation set (eqs. 29, 32) rows against MuJoCo finite differences."""
import mujoco
import numpy as np
import pytest

from hrc_gym.control.orientation_set import OrientationSet, orientation_error, quat_from_matrix
from hrc_gym.control.task_set import TaskSet
from hrc_gym.robot import RobotModel, names
from hrc_gym.safety.context import SafetyContext
from tests.safety.sim_fd import rigid_arm, site_state

Q0 = np.array([-0.3007, -1.7129, 1.8115, -1.6694, -1.5708, -1.8715])


def _rot(w, t):
    th = np.linalg.norm(w) * t
    if th == 0:
        return np.eye(3)
    k = w / np.linalg.norm(w)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def _apply_wrench(m, d, F, T):
    g = m.body(names.GRIPPER_BODY).id
    p_e = d.site(names.EE_SITE).xpos
    d.xfrc_applied[g, :3] = F
    d.xfrc_applied[g, 3:] = T + np.cross(p_e - d.xipos[g], F)


def _simulate(m, d, tau, F, T, n, fn):
    out = []
    for i in range(n):
        d.ctrl[:6] = tau
        mujoco.mj_forward(m, d)
        _apply_wrench(m, d, F, T)
        out.append(fn(i * m.opt.timestep))
        mujoco.mj_step(m, d)
    return out


def _random_start(seed, dt, f_max, tau_dev):
    """Rigid arm near the home pose with random q, q̇, human wrench and torque."""
    robot = RobotModel()
    m, d = rigid_arm(dt=dt)
    rng = np.random.default_rng(seed)
    d.qpos[:6] = Q0 + rng.uniform(-0.3, 0.3, 6)
    d.qvel[:6] = rng.uniform(-0.8, 0.8, 6)
    F, T = rng.uniform(-f_max, f_max, 3), rng.uniform(-1, 1, 3)
    tau = robot.gravity(d.qpos[:6].copy()) + rng.uniform(-tau_dev, tau_dev, 6)
    return robot, m, d, rng, F, T, tau


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_task_rows_give_the_ee_acceleration_error(seed):
    robot, m, d, rng, F, T, tau = _random_start(seed, 1e-5, 20, 5)
    c0, c1, c2 = rng.normal(size=3) * 0.1, rng.normal(size=3) * 0.2, rng.normal(size=3)
    p_d = lambda t: (c0 + c1 * t + 0.5 * c2 * t * t, c1 + c2 * t, c2)  # noqa: E731
    task = TaskSet()

    def sample(t):
        p, v = site_state(m, d, names.EE_SITE)
        s = robot.compute(d.qpos[:6].copy(), d.qvel[:6].copy())
        ctx = SafetyContext.build(s, F, T)
        rows = task.rows(ctx, *p_d(t))
        return p, v, rows.residual(tau), rows.info["e"], rows.info["e_dot"]

    samples = _simulate(m, d, tau, F, T, 5, sample)
    h = m.opt.timestep
    acc_fd = (samples[4][1] - samples[0][1]) / (4 * h)
    _, v_mid, resid, e, e_dot = samples[2]
    e_ddot = acc_fd - p_d(2 * h)[2]
    target = np.linalg.solve(task.K_m, F - task.K_d @ e_dot - task.K_p @ e)
    np.testing.assert_allclose(resid, e_ddot - target, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_orientation_rows_predict_the_error_dynamics(seed):
    robot, m, d, rng, F, T, tau = _random_start(seed, 1e-4, 10, 3)
    mujoco.mj_forward(m, d)
    R0 = _rot(rng.normal(size=3), 0.4) @ d.site(names.EE_SITE).xmat.reshape(3, 3)  # ~0.4 rad off
    w_d = rng.normal(size=3) * 0.5
    R_d = lambda t: _rot(w_d, t) @ R0  # noqa: E731  (spatial angular velocity w_d)
    orient = OrientationSet()

    def sample(t):
        R_e = d.site(names.EE_SITE).xmat.reshape(3, 3).copy()
        s = robot.compute(d.qpos[:6].copy(), d.qvel[:6].copy())
        ctx = SafetyContext.build(s, F, T)
        rows = orient.rows(ctx, R_d(t), w_d, np.zeros(3))
        return orientation_error(R_e, R_d(t)), rows.residual(tau), rows.info["e_o"], rows.info["e_o_dot"]

    S = _simulate(m, d, tau, F, T, 5, sample)
    h = m.opt.timestep
    e_dot_fd = (S[3][0] - S[1][0]) / (2 * h)
    e_ddot_fd = (S[4][0] - 2 * S[2][0] + S[0][0]) / (4 * h * h)
    _, resid, e_o, e_o_dot = S[2]
    np.testing.assert_allclose(e_o, S[2][0], atol=1e-12)
    np.testing.assert_allclose(e_o_dot, e_dot_fd, rtol=1e-5, atol=1e-6)
    predicted_eddot = resid - orient.K_od @ e_o_dot - orient.K_op @ e_o
    np.testing.assert_allclose(predicted_eddot, e_ddot_fd, rtol=1e-4, atol=1e-4)


def test_quaternion_is_unit_with_nonnegative_scalar():
    rng = np.random.default_rng(0)
    for _ in range(50):
        R = _rot(rng.normal(size=3), rng.uniform(0, np.pi))
        eta, eps = quat_from_matrix(R)
        assert eta >= 0 and abs(eta**2 + eps @ eps - 1) < 1e-12
