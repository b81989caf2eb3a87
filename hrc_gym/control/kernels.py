"""Compiled (numba) rows of the unified task controller: the controller's hot path.

One call evaluates what :class:`~hrc_gym.control.task_set.TaskSet` (eq. 26) and
:class:`~hrc_gym.control.orientation_set.OrientationSet` (eqs. 29, 32) define, with the
formulas of their docstrings, and :func:`eq33` also the least-squares objective of
comparative method I (eq. 33), ``P = 2 A_tᵀA_t``, ``q = 2 A_tᵀa_t``, and the equality
right-hand side ``b = -a_c``, so that the controller's QP is assembled without any numpy
temporaries. The set classes call the same functions, so there is one implementation;
``tests/control/test_task_orientation_sets.py`` checks it against finite differences of
the simulated motion.
"""
from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def quaternion(R):
    """Unit quaternion ``(η, ε0, ε1, ε2)`` of a rotation matrix with ``η >= 0`` (Shepperd's
    branches, as :func:`~hrc_gym.control.orientation_set.quat_from_matrix`)."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        eta = 0.25 * s
        e0, e1, e2 = (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s
    else:
        i = 0
        if R[1, 1] > R[i, i]:
            i = 1
        if R[2, 2] > R[i, i]:
            i = 2
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        eps = np.empty(3)
        eps[i] = 0.25 * s
        eps[j] = (R[j, i] + R[i, j]) / s
        eps[k] = (R[k, i] + R[i, k]) / s
        eta = (R[k, j] - R[j, k]) / s
        e0, e1, e2 = eps[0], eps[1], eps[2]
    if eta < 0:
        eta, e0, e1, e2 = -eta, -e0, -e1, -e2
    return eta, e0, e1, e2


@numba.njit(cache=True, inline="always")
def _mat3_vec(K, x0, x1, x2, out):
    for r in range(3):
        out[r] = K[r, 0] * x0 + K[r, 1] * x1 + K[r, 2] * x2


@numba.njit(cache=True)
def task_rows(J_v, Minv, qdd0, ee_pos, ee_vel, ee_dJdq_v, p_d, v_d, a_d, F_h, K_m_inv, K_d, K_p, A, a, e, e_dot):
    """Eq. (26): ``A = J_v M⁻¹``, ``a = J_v q̈_0 + J̇_v q̇ - p̈_d + K_m⁻¹ (K_d ė + K_p e - F_h)``."""
    n = Minv.shape[0]
    for r in range(3):
        e[r] = ee_pos[r] - p_d[r]
        e_dot[r] = ee_vel[r] - v_d[r]
    f = np.empty(3)
    for r in range(3):
        s = -F_h[r]
        for c in range(3):
            s += K_d[r, c] * e_dot[c] + K_p[r, c] * e[c]
        f[r] = s
    for r in range(3):
        s = ee_dJdq_v[r] - a_d[r] + K_m_inv[r, 0] * f[0] + K_m_inv[r, 1] * f[1] + K_m_inv[r, 2] * f[2]
        for c in range(n):
            s += J_v[r, c] * qdd0[c]
            acc = 0.0
            for k in range(n):
                acc += J_v[r, k] * Minv[k, c]
            A[r, c] = acc
        a[r] = s


@numba.njit(cache=True)
def orientation_rows(J_w, Minv, qdd0, ee_rot, ee_omega, ee_dJdq_w, R_d, w_d, dw_d, K_od, K_op, A, a, e_o, e_o_dot):
    """Eq. (29) with the exact ``a_c`` (orientation_set docstring): ``A = E J_ω M⁻¹``,
    ``a = E (J_ω q̈_0 + J̇_ω q̇ - [ω]× R ω_d - R ω̇_d) + Ė ω + K_od ė_o + K_op e_o``."""
    n = Minv.shape[0]
    R = np.empty((3, 3))
    for r in range(3):
        for c in range(3):
            R[r, c] = ee_rot[r, 0] * R_d[c, 0] + ee_rot[r, 1] * R_d[c, 1] + ee_rot[r, 2] * R_d[c, 2]
    eta, x0, x1, x2 = quaternion(R)
    Rw, Rdw = np.empty(3), np.empty(3)
    _mat3_vec(R, w_d[0], w_d[1], w_d[2], Rw)
    _mat3_vec(R, dw_d[0], dw_d[1], dw_d[2], Rdw)
    w0, w1, w2 = ee_omega[0] - Rw[0], ee_omega[1] - Rw[1], ee_omega[2] - Rw[2]
    E = np.empty((3, 3))  # ½ (η I - [e_o]×)
    E[0, 0], E[0, 1], E[0, 2] = 0.5 * eta, 0.5 * x2, -0.5 * x1
    E[1, 0], E[1, 1], E[1, 2] = -0.5 * x2, 0.5 * eta, 0.5 * x0
    E[2, 0], E[2, 1], E[2, 2] = 0.5 * x1, -0.5 * x0, 0.5 * eta
    _mat3_vec(E, w0, w1, w2, e_o_dot)
    e_o[0], e_o[1], e_o[2] = x0, x1, x2
    eta_dot = -0.5 * (x0 * w0 + x1 * w1 + x2 * w2)
    y0, y1, y2 = e_o_dot[0], e_o_dot[1], e_o_dot[2]
    # Ė ω = ½ (η̇ ω - ė_o × ω)
    Ed0 = 0.5 * (eta_dot * w0 - (y1 * w2 - y2 * w1))
    Ed1 = 0.5 * (eta_dot * w1 - (y2 * w0 - y0 * w2))
    Ed2 = 0.5 * (eta_dot * w2 - (y0 * w1 - y1 * w0))
    # drift_ω = J_ω q̈_0 + J̇_ω q̇ - ω × (R ω_d) - R ω̇_d
    dr = np.empty(3)
    dr[0] = ee_dJdq_w[0] - (w1 * Rw[2] - w2 * Rw[1]) - Rdw[0]
    dr[1] = ee_dJdq_w[1] - (w2 * Rw[0] - w0 * Rw[2]) - Rdw[1]
    dr[2] = ee_dJdq_w[2] - (w0 * Rw[1] - w1 * Rw[0]) - Rdw[2]
    for r in range(3):
        s = 0.0
        for c in range(n):
            s += J_w[r, c] * qdd0[c]
        dr[r] += s
    EJ = np.empty((3, n))
    for r in range(3):
        for c in range(n):
            EJ[r, c] = E[r, 0] * J_w[0, c] + E[r, 1] * J_w[1, c] + E[r, 2] * J_w[2, c]
    Ed = (Ed0, Ed1, Ed2)
    for r in range(3):
        s = E[r, 0] * dr[0] + E[r, 1] * dr[1] + E[r, 2] * dr[2] + Ed[r]
        for c in range(3):
            s += K_od[r, c] * e_o_dot[c] + K_op[r, c] * e_o[c]
        a[r] = s
        for c in range(n):
            acc = 0.0
            for k in range(n):
                acc += EJ[r, k] * Minv[k, c]
            A[r, c] = acc


@numba.njit(cache=True)
def eq33(J_v, J_w, Minv, qdd0, ee_pos, ee_vel, ee_rot, ee_omega, ee_dJdq_v, ee_dJdq_w, p_d, v_d, a_d, F_h, R_d,
         w_d, dw_d, K_m_inv, K_d, K_p, K_od, K_op, A_t, a_t, e, e_dot, A_c, a_c, e_o, e_o_dot, P, q, b):
    """The task rows, the orientation rows and eq. (33)'s ``(P, q)`` and ``b = -a_c``."""
    task_rows(J_v, Minv, qdd0, ee_pos, ee_vel, ee_dJdq_v, p_d, v_d, a_d, F_h, K_m_inv, K_d, K_p, A_t, a_t, e, e_dot)
    orientation_rows(J_w, Minv, qdd0, ee_rot, ee_omega, ee_dJdq_w, R_d, w_d, dw_d, K_od, K_op, A_c, a_c, e_o, e_o_dot)
    n = Minv.shape[0]
    for i in range(n):
        s = 0.0
        for r in range(3):
            s += A_t[r, i] * a_t[r]
        q[i] = 2.0 * s
        for j in range(i, n):
            s = 0.0
            for r in range(3):
                s += A_t[r, i] * A_t[r, j]
            P[i, j] = P[j, i] = 2.0 * s
    for r in range(3):
        b[r] = -a_c[r]
