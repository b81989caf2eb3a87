"""ComputedTorqueTracker: a simple model-based nominal policy (no safety, no QP).

``τ = C q̇ + G + M q̈*``, with ``q̈*`` the damped-least-squares solution of
``J_v q̈ = p̈_d + K_d (ṗ_d - ṗ_e) + K_p (p_d - p_e) - J̇_v q̇`` plus joint damping.
It tracks position only (no orientation) and is meant for demos and tests of the
physics; the paper's controller is the unified task controller of the safety layer.
It reads everything from ``info`` (the env's measurement), never from the env.
"""
from __future__ import annotations

import numpy as np

from hrc_gym.robot import RobotModel


class ComputedTorqueTracker:
    def __init__(self, robot: RobotModel | None = None, kp: float = 100.0, kd: float = 20.0, joint_damping: float = 5.0):
        self.robot = robot if robot is not None else RobotModel()
        self.kp, self.kd, self.joint_damping = float(kp), float(kd), float(joint_damping)

    def __call__(self, info: dict) -> np.ndarray:
        s = self.robot.compute(info["q"], info["qd"], info["q_fingers"], info["qd_fingers"])
        acc = info["a_d"] + self.kd * (info["v_d"] - s.ee_vel) + self.kp * (info["p_d"] - s.ee_pos) - s.ee_dJdq_v
        J = s.J_v
        qdd = J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(3), acc) - self.joint_damping * s.qd
        return s.bias + s.M @ qdd
