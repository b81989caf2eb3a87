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

from hrc_gym._trusted import trusted
from hrc_gym.control.kernels import task_rows
from hrc_gym.safety.barrier import Rows
from hrc_gym.safety.context import SafetyContext

LABELS = ("task_x", "task_y", "task_z")


def _vec3(x) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    if x.shape != (3,):
        raise ValueError(f"expected a 3-vector, got shape {x.shape}")
    return x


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
        rs, e = ctx.robot, np.empty
        A, a, err, err_dot = e((3, rs.J_v.shape[1])), e(3), e(3), e(3)
        task_rows(rs.J_v, ctx.Minv, ctx.qdd0, rs.ee_pos, rs.ee_vel, rs.ee_dJdq_v, _vec3(p_d), _vec3(v_d), _vec3(a_d),
                  _vec3(ctx.F_h), self.K_m_inv, self.K_d, self.K_p, A, a, err, err_dot)  # compiled (control/kernels.py)
        return trusted(Rows, A=A, a=a, labels=LABELS, equality=True, info={"e": err, "e_dot": err_dot})
