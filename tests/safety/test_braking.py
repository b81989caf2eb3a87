import numpy as np
import pytest

from hrc_gym.robot import RobotModel
from hrc_gym.safety.braking import WORKSPACE_MAX, WORKSPACE_MIN, robot_braking_acceleration


def test_ur5e_braking_acceleration_is_a_workspace_minimum():
    robot = RobotModel()
    qdd_max = np.full(6, 1.0)
    a_b = robot_braking_acceleration(robot, qdd_max, n_samples=800, seed=0)
    assert 0 < a_b
    # no feasible configuration we can find has a smaller ‖J_v‖‖q̈_max‖
    rng = np.random.default_rng(1)
    worst = np.inf
    for _ in range(400):
        q = rng.uniform(robot.q_min, robot.q_max)
        p, _ = robot.ee_pose(q)
        if np.all(p >= WORKSPACE_MIN) and np.all(p <= WORKSPACE_MAX):
            worst = min(worst, np.linalg.norm(robot.ee_jacobian(q)[:3], 2) * np.linalg.norm(qdd_max))
    assert a_b <= worst + 1e-9
    # deterministic for a seed
    assert robot_braking_acceleration(robot, qdd_max, n_samples=800, seed=0) == a_b


def test_bad_qdd_max():
    with pytest.raises(ValueError, match="qdd_max"):
        robot_braking_acceleration(RobotModel(), np.zeros(6))
