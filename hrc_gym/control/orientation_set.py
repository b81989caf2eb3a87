"""OrientationSet: the constraint control set ``T_c`` for the EE attitude (eqs. 29, 32).

``σ = e_o``, the vector part of the unit quaternion ``{η, e_o}`` of ``R_e R_dᵀ`` (taken with
``η >= 0``). With ``ω = ω_e - R ω_d`` the angular velocity of ``R = R_e R_dᵀ`` (world frame),

    ė_o = E ω,                E = (η I - [e_o]×) / 2
    ë_o = E (J_ω q̈ + J̇_ω q̇ - [ω]× R ω_d - R ω̇_d) + Ė ω,   Ė = (η̇ I - [ė_o]×) / 2,  η̇ = -e_oᵀω/2

and ``ë_o + K_od ė_o + K_op e_o = 0`` gives the rows (eq. 29):

    A_c = E J_ω M^-1
    a_c = E (J_ω q̈_0 + J̇_ω q̇ - [ω]× R ω_d - R ω̇_d) + Ė ω + K_od ė_o + K_op e_o

The paper's printed ``a_c`` (eq. 32) is this expression with ``R ≈ I`` (``ω ≈ ω_e - ω_d``);
here it is exact, which the finite-difference test checks.
"""
from __future__ import annotations

import numpy as np

from hrc_gym._trusted import trusted
from hrc_gym.control.kernels import orientation_rows, quaternion
from hrc_gym.control.task_set import _gain, _vec3
from hrc_gym.safety.barrier import Rows
from hrc_gym.safety.context import SafetyContext


LABELS = ("orient_x", "orient_y", "orient_z")


def quat_from_matrix(R: np.ndarray) -> tuple[float, np.ndarray]:
    """Unit quaternion ``(η, ε)`` of a rotation matrix, with ``η >= 0`` (Shepperd's branches;
    the compiled :func:`hrc_gym.control.kernels.quaternion` the controller's kernel uses)."""
    eta, e0, e1, e2 = quaternion(np.ascontiguousarray(R, dtype=np.float64))
    return float(eta), np.array([e0, e1, e2])


def orientation_error(R_e, R_d) -> np.ndarray:
    """``e_o = f_o(R_e R_dᵀ)`` of eq. (32)."""
    return quat_from_matrix(np.asarray(R_e) @ np.asarray(R_d).T)[1]


class OrientationSet:
    """Args: ``K_od``, ``K_op`` (paper Table I: 20, 100)."""

    def __init__(self, K_od=20.0, K_op=100.0):
        self.K_od, self.K_op = _gain(K_od, "K_od"), _gain(K_op, "K_op")

    def rows(self, ctx: SafetyContext, R_d, w_d, dw_d) -> Rows:
        rs, e = ctx.robot, np.empty
        R_d = np.asarray(R_d, dtype=np.float64)
        if R_d.shape != (3, 3):
            raise ValueError(f"R_d must be a (3, 3) rotation matrix, got shape {R_d.shape}")
        A, a, e_o, e_o_dot = e((3, rs.J_w.shape[1])), e(3), e(3), e(3)
        orientation_rows(rs.J_w, ctx.Minv, ctx.qdd0, rs.ee_rot, rs.ee_omega, rs.ee_dJdq_w, R_d, _vec3(w_d), _vec3(dw_d),
                         self.K_od, self.K_op, A, a, e_o, e_o_dot)  # compiled (control/kernels.py)
        return trusted(Rows, A=A, a=a, labels=LABELS, equality=True, info={"e_o": e_o, "e_o_dot": e_o_dot})
