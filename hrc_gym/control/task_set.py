"""TaskSet: the unified task control set ``T_t`` (eqs. 25-26).

The EE is to behave as the mass-spring-damper ``K_m ë + K_d ė + K_p e = F_h`` (25) with
``e = p_e - p_d``. With ``ë = J_v q̈ + J̇_v q̇ - p̈_d`` and ``q̈ = M^-1 τ + q̈_0``:

    A_t = J_v M^-1
    a_t = J_v q̈_0 + J̇_v q̇ - p̈_d + K_m^-1 (K_d ė + K_p e - F_h)               (26)

so ``A_t τ + a_t = ë - ë*`` is the EE acceleration error; ``T_t = {τ | A_t τ + a_t = 0}``.
In contactless mode ``F_h = 0`` and ``e → 0``; in physical mode ``p_d`` is moved by eq. (28).
"""
from __future__ import annotations

import numpy as np

from hrc_gym.safety.barrier import Rows
from hrc_gym.safety.context import SafetyContext


def _gain(K, name: str) -> np.ndarray:
    K = np.asarray(K, dtype=float)
    K = K * np.eye(3) if K.ndim == 0 else K
    if K.shape != (3, 3) or not np.all(np.isfinite(K)):
        raise ValueError(f"{name} must be a scalar or a (3, 3) matrix, got shape {K.shape}")
    return K


class TaskSet:
    """Args: ``K_m``, ``K_d``, ``K_p`` (scalars or 3x3; paper Table I: 30, 20, 100)."""

    def __init__(self, K_m=30.0, K_d=20.0, K_p=100.0):
        self.K_m, self.K_d, self.K_p = _gain(K_m, "K_m"), _gain(K_d, "K_d"), _gain(K_p, "K_p")
        self.K_m_inv = np.linalg.inv(self.K_m)

    def rows(self, ctx: SafetyContext, p_d, v_d, a_d) -> Rows:
        rs = ctx.robot
        e = rs.ee_pos - np.asarray(p_d, dtype=float)
        e_dot = rs.ee_vel - np.asarray(v_d, dtype=float)
        A = rs.J_v @ ctx.Minv
        a = rs.J_v @ ctx.qdd0 + rs.ee_dJdq_v - np.asarray(a_d, dtype=float)
        a = a + self.K_m_inv @ (self.K_d @ e_dot + self.K_p @ e - ctx.F_h)
        return Rows(A=A, a=a, labels=("task_x", "task_y", "task_z"), equality=True, info={"e": e, "e_dot": e_dot})
