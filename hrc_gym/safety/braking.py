"""Eq. (11) for a RobotModel: the workspace-conservative braking acceleration ``a_b``.

``a_b = min_q ‖J_v(q)‖ ‖q̈_max‖  s.t.  p_min <= p_e(q) <= p_max`` (paper eq. 11), solved
by :func:`hrc_gym.safety.iso15066.braking_acceleration` (dense sampling + SLSQP). The
suite's default stays the paper's ``a_b = 0.18`` m/s² (Table I); this computes the value
for your own workspace and joint-acceleration limits (``baselines/braking_acceleration.py``).
"""
from __future__ import annotations

import numpy as np

from hrc_gym.robot import RobotModel
from hrc_gym.safety.iso15066 import braking_acceleration

# The table workspace of the scenes (m): in front of the robot, above the table.
WORKSPACE_MIN = np.array([0.25, -0.45, 0.05])
WORKSPACE_MAX = np.array([0.70, 0.45, 0.55])


def robot_braking_acceleration(
    robot: RobotModel,
    qdd_max,
    p_min=WORKSPACE_MIN,
    p_max=WORKSPACE_MAX,
    n_samples: int = 4000,
    seed: int = 0,
) -> float:
    """``a_b`` (m/s²) of eq. (11) for ``robot`` with joint acceleration limits ``qdd_max``
    (rad/s², shape (n,)) over the box ``[p_min, p_max]`` (m)."""
    qdd_max = np.asarray(qdd_max, dtype=float)
    if qdd_max.shape != (robot.n,) or np.any(qdd_max <= 0):
        raise ValueError(f"qdd_max must be {robot.n} positive joint accelerations, got {qdd_max}")
    bounds = np.stack([robot.q_min, robot.q_max], axis=1)
    return braking_acceleration(
        lambda q: robot.ee_jacobian(q)[:3],
        lambda q: robot.ee_pose(q)[0],
        qdd_max,
        p_min,
        p_max,
        bounds,
        n_samples=n_samples,
        seed=seed,
    )
