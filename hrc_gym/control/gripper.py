"""GripperLogic: the gripper command ``u`` of the paper (Sec. III.E, Fig. 4(b)).

``u = u_d`` from the trajectory, except that a human twist ``‖T_h‖ >= ε_T`` (paper:
0.6 N m) opens the gripper (handover). The opening is latched until the trajectory
itself asks to open (``u_d = 0``), so a released block is not grasped again at once.
"""
from __future__ import annotations

import numpy as np


class GripperLogic:
    def __init__(self, eps_T: float = 0.6):
        if not (np.isfinite(eps_T) and eps_T > 0):
            raise ValueError(f"eps_T must be a positive torque threshold (N m), got {eps_T}")
        self.eps_T = float(eps_T)
        self.released = False

    def reset(self) -> None:
        self.released = False

    def __call__(self, u_d: float, T_h: np.ndarray) -> float:
        if u_d < 0.5:
            self.released = False
            return 0.0
        if float(np.linalg.norm(T_h)) >= self.eps_T:
            self.released = True
        return 0.0 if self.released else 1.0
