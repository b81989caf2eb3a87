"""GripperLogic: the gripper command ``u`` of the paper (Sec. III.E, Fig. 4(b)).

``u = u_d`` from the trajectory, except that a human twist ``|T_h|>= ε_T`` (paper:
0.6 N m) opens the gripper (handover). The opening is latched until the trajectory
itself asks to open (``u_d = 0``), so a released block is not grasped again at once.

Which torque: the paper compares ``‖T_h‖``; by default here only the twist about the
tool axis, ``|T_h · z_tool|``, counts (``axis_only=True``), because the moment of a
hand's push on the gripper about the TCP (e.g. 7 N m for 100 N at 7 cm when the hand
first grasps the EE) would otherwise open the gripper by accident. ``axis_only=False``
is the paper's rule.
"""
from __future__ import annotations

import numpy as np


class GripperLogic:
    def __init__(self, eps_T: float = 0.6, axis_only: bool = True):
        if not (np.isfinite(eps_T) and eps_T > 0):
            raise ValueError(f"eps_T must be a positive torque threshold (N m), got {eps_T}")
        self.eps_T = float(eps_T)
        self.axis_only = bool(axis_only)
        self.released = False

    def reset(self) -> None:
        self.released = False

    def __call__(self, u_d: float, T_h: np.ndarray, tool_axis: np.ndarray) -> float:
        if u_d < 0.5:
            self.released = False
            return 0.0
        twist = abs(float(T_h @ tool_axis)) if self.axis_only else float(np.linalg.norm(T_h))
        if twist >= self.eps_T:
            self.released = True
        return 0.0 if self.released else 1.0
