"""Joint limit rows (safety/limits.py): predicted ḣ = A τ + a - λ h against dh/dt measured in MuJoCo."""
import mujoco
import numpy as np
import pytest

from hrc_gym.robot import RobotModel
from hrc_gym.safety.barrier import ZeroingBarrier
from hrc_gym.safety.limits import JointPositionLimit, JointVelocityLimit
from tests.safety.sim_fd import central_difference, context, rigid_arm

Q0 = np.array([-0.3007, -1.7129, 1.8115, -1.6694, -1.5708, -1.8715])


@pytest.fixture(scope="module")
def robot():
    return RobotModel()


def _sets(robot):
    return (JointVelocityLimit(0.95 * robot.qd_max, lam=50.0),
            JointPositionLimit(robot.q_min, robot.q_max, margin=0.05, gamma=5.0, lam=10.0))


def _measured(st, robot, m, d):
    q, qd = d.qpos[:6].copy(), d.qvel[:6].copy()
    if isinstance(st, JointVelocityLimit):
        return np.ravel(np.column_stack([st.qd_max - qd, st.qd_max + qd]))
    return np.ravel(np.column_stack([-qd + st.gamma * (st.q_max - q), qd + st.gamma * (q - st.q_min)]))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_predicted_h_dot_matches_simulation(robot, seed):
    rng = np.random.default_rng(seed)
    m, d = rigid_arm()
    q_init, qd_init = Q0 + rng.uniform(-0.5, 0.5, 6), rng.uniform(-2.0, 2.0, 6)
    tau = rng.uniform(-0.3, 0.3, 6) * robot.tau_max + robot.gravity(q_init)
    for st in _sets(robot):
        mujoco.mj_resetData(m, d)
        d.qpos[:6], d.qvel[:6] = q_init, qd_init
        h_mid, h_dot_fd = central_difference(m, d, tau, lambda m, d, t: _measured(st, robot, m, d))
        mujoco.mj_resetData(m, d)
        d.qpos[:6], d.qvel[:6] = q_init, qd_init

        def predicted(m, d, t):
            rows = st.rows(context(robot, d, np.full(3, 5.0), np.zeros(3), np.zeros(3), 0.05))
            return np.r_[ZeroingBarrier.h_dot(rows, tau, st.lam), rows.info["h"]]

        pred, _ = central_difference(m, d, tau, predicted)
        k = h_mid.shape[0]
        np.testing.assert_allclose(pred[k:], h_mid, atol=1e-9)
        np.testing.assert_allclose(pred[:k], h_dot_fd, rtol=1e-6, atol=1e-5)


def test_accel_bounds_are_the_rows(robot):
    rng = np.random.default_rng(3)
    m, d = rigid_arm()
    d.qpos[:6], d.qvel[:6] = Q0, rng.uniform(-3, 3, 6)
    ctx = context(robot, d, np.full(3, 5.0), np.zeros(3), np.zeros(3), 0.05)
    for st in _sets(robot):
        lo, hi = st.accel_bounds(ctx)
        rows = st.rows(ctx)
        for qdd, ok in ((lo, True), (hi, True), (hi + 1e-3, False), (lo - 1e-3, False)):
            tau = robot.compute(d.qpos[:6], d.qvel[:6]).M @ (qdd - ctx.qdd0)
            assert bool(np.all(rows.residual(tau) >= -1e-6)) == ok


def test_bad_limits_raise():
    with pytest.raises(ValueError, match="qd_max"):
        JointVelocityLimit([1.0, -1.0])
    with pytest.raises(ValueError, match="gamma"):
        JointPositionLimit([-1.0], [1.0], gamma=0.0)
    with pytest.raises(ValueError, match="margin"):
        JointPositionLimit([-1.0], [1.0], margin=1.0)
