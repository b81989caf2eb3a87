"""Compiled (numba) arm state of :class:`~hrc_gym.robot.RobotModel` (the filter's hot path).

Pinocchio computes the dynamics and the world-frame joint Jacobians ``J`` and their time
derivative ``J̇`` (``computeAllTerms`` and ``computeJointJacobiansTimeVariation``, about
4 µs for the UR5e). Everything else happens here in one call:

* **joint placements** ``(R_j, o_j)``, recomposed from the model's constant joint
  placements and revolute axes, ``R_j = R_λ(j) R_j^0 Rot(a_j, q_j)``,
  ``o_j = o_λ(j) + R_λ(j) t_j^0``. This is the same chain Pinocchio evaluates into
  ``data.oMi``; reading it back costs ~15 µs of Python per step (one ``SE3`` object per
  joint), 4x the dynamics. ``RobotModel`` checks the two agree when it is built and the
  tests check every point against MuJoCo.
* **points fixed on the bodies** (TCP, capsule ends): for local position ``r`` on the
  body of joint ``j`` and the joint Jacobian columns ``0..j-1`` (serial arm),

      p = o_j + R_j r,   J_p = J_lin - [p]x J_ang,   ṗ = J_p q̇,   ω = J_ang q̇,
      J̇_p q̇ = J̇_lin q̇ - p x (J̇_ang q̇) - ṗ x ω       (classical acceleration at q̈ = 0)

* ``M`` (symmetrised from Pinocchio's upper triangle), ``M^-1`` (Cholesky) and the free joint acceleration
  ``q̈_free = -M^-1 (C q̇ + G + D q̇)``.
"""
from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def _axis_rotation(ax, ay, az, angle, out):
    """Rodrigues: rotation by ``angle`` about the unit axis ``(ax, ay, az)``."""
    c, s = np.cos(angle), np.sin(angle)
    k = 1.0 - c
    out[0, 0], out[0, 1], out[0, 2] = c + ax * ax * k, ax * ay * k - az * s, ax * az * k + ay * s
    out[1, 0], out[1, 1], out[1, 2] = ay * ax * k + az * s, c + ay * ay * k, ay * az * k - ax * s
    out[2, 0], out[2, 1], out[2, 2] = az * ax * k - ay * s, az * ay * k + ax * s, c + az * az * k


@numba.njit(cache=True)
def joint_placements(q, parent, R0, t0, axis, R, o):
    """World placements ``R (n,3,3)``, ``o (n,3)`` of joints ``1..n`` (index ``j - 1``) from
    the constant joint placements ``R0``, ``t0`` and axes ``axis`` (``parent`` 0 = world)."""
    rot = np.empty((3, 3))
    for j in range(q.shape[0]):
        _axis_rotation(axis[j, 0], axis[j, 1], axis[j, 2], q[j], rot)
        pj = parent[j] - 1
        for a in range(3):
            if pj < 0:
                o[j, a] = t0[j, a]
                for b in range(3):
                    R[j, a, b] = R0[j, a, 0] * rot[0, b] + R0[j, a, 1] * rot[1, b] + R0[j, a, 2] * rot[2, b]
            else:
                o[j, a] = o[pj, a] + R[pj, a, 0] * t0[j, 0] + R[pj, a, 1] * t0[j, 1] + R[pj, a, 2] * t0[j, 2]
        if pj >= 0:
            for a in range(3):
                m0 = R[pj, a, 0] * R0[j, 0, 0] + R[pj, a, 1] * R0[j, 1, 0] + R[pj, a, 2] * R0[j, 2, 0]
                m1 = R[pj, a, 0] * R0[j, 0, 1] + R[pj, a, 1] * R0[j, 1, 1] + R[pj, a, 2] * R0[j, 2, 1]
                m2 = R[pj, a, 0] * R0[j, 0, 2] + R[pj, a, 1] * R0[j, 1, 2] + R[pj, a, 2] * R0[j, 2, 2]
                for b in range(3):
                    R[j, a, b] = m0 * rot[0, b] + m1 * rot[1, b] + m2 * rot[2, b]


@numba.njit(cache=True, inline="always")
def _point(J, dJ, o, R, j, r, qd, p, Jp, vel, omega, acc, alpha, dJp, with_dJp):
    """One point ``r`` (local) on the body of joint ``j`` (1-based): fill its outputs (and, if
    ``with_dJp``, the matrix ``J̇_p``: column ``c`` is ``J̇_lin,c - ṗ x J_ang,c - p x J̇_ang,c``)."""
    n = qd.shape[0]
    s = j - 1
    for a in range(3):
        p[a] = o[s, a] + R[s, a, 0] * r[0] + R[s, a, 1] * r[1] + R[s, a, 2] * r[2]
    p0, p1, p2 = p[0], p[1], p[2]
    v0 = v1 = v2 = w0 = w1 = w2 = 0.0
    a0 = a1 = a2 = b0 = b1 = b2 = 0.0
    for c in range(n):
        if c < j:
            jl0, jl1, jl2 = J[0, c], J[1, c], J[2, c]
            ja0, ja1, ja2 = J[3, c], J[4, c], J[5, c]
            c0 = jl0 - (p1 * ja2 - p2 * ja1)
            c1 = jl1 - (p2 * ja0 - p0 * ja2)
            c2 = jl2 - (p0 * ja1 - p1 * ja0)
            Jp[0, c], Jp[1, c], Jp[2, c] = c0, c1, c2
            qc = qd[c]
            v0 += c0 * qc
            v1 += c1 * qc
            v2 += c2 * qc
            w0 += ja0 * qc
            w1 += ja1 * qc
            w2 += ja2 * qc
            a0 += dJ[0, c] * qc
            a1 += dJ[1, c] * qc
            a2 += dJ[2, c] * qc
            b0 += dJ[3, c] * qc
            b1 += dJ[4, c] * qc
            b2 += dJ[5, c] * qc
        else:
            Jp[0, c] = Jp[1, c] = Jp[2, c] = 0.0
    vel[0], vel[1], vel[2] = v0, v1, v2
    omega[0], omega[1], omega[2] = w0, w1, w2
    alpha[0], alpha[1], alpha[2] = b0, b1, b2
    # J̇_lin q̇ - p x alpha - v x omega
    acc[0] = a0 - (p1 * b2 - p2 * b1) - (v1 * w2 - v2 * w1)
    acc[1] = a1 - (p2 * b0 - p0 * b2) - (v2 * w0 - v0 * w2)
    acc[2] = a2 - (p0 * b1 - p1 * b0) - (v0 * w1 - v1 * w0)
    if with_dJp:
        for c in range(n):
            if c < j:
                ja0, ja1, ja2 = J[3, c], J[4, c], J[5, c]
                da0, da1, da2 = dJ[3, c], dJ[4, c], dJ[5, c]
                dJp[0, c] = dJ[0, c] - (v1 * ja2 - v2 * ja1) - (p1 * da2 - p2 * da1)
                dJp[1, c] = dJ[1, c] - (v2 * ja0 - v0 * ja2) - (p2 * da0 - p0 * da2)
                dJp[2, c] = dJ[2, c] - (v0 * ja1 - v1 * ja0) - (p0 * da1 - p1 * da0)
            else:
                dJp[0, c] = dJp[1, c] = dJp[2, c] = 0.0


@numba.njit(cache=True)
def _spd_inverse(M, out):
    """``out = M^-1`` for a symmetric positive definite ``M`` (the joint-space inertia): Cholesky
    ``M = L Lᵀ``, then ``M^-1 = L^-ᵀ L^-1``. A non-PD ``M`` gives NaN (caught downstream)."""
    n = M.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        s = M[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        L[j, j] = np.sqrt(s) if s > 0.0 else np.nan
        for i in range(j + 1, n):
            s = M[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / L[j, j]
    Li = np.zeros((n, n))  # L^-1 (lower triangular)
    for i in range(n):
        Li[i, i] = 1.0 / L[i, i]
        for j in range(i):
            s = 0.0
            for k in range(j, i):
                s -= L[i, k] * Li[k, j]
            Li[i, j] = s / L[i, i]
    for i in range(n):
        for j in range(i, n):
            s = 0.0
            for k in range(j, n):
                s += Li[k, i] * Li[k, j]
            out[i, j] = out[j, i] = s


@numba.njit(cache=True)
def arm_state(q, qd, M_upper, nle, J, dJ, damping, parent, R0, t0, axis, ee_joint, ee_local, ee_local_rot,
              cap_joint, cap_local, M, Minv, bias, qdd_free, ee_pos, ee_rot, ee_vel, ee_omega, J_v, J_w,
              ee_acc, ee_alpha, cap_pos, cap_vel, cap_jac, cap_acc, cap_djac):
    """Fill every output of :class:`~hrc_gym.robot.RobotState` (module docstring).

    ``q, qd (n,)`` arm state; ``M_upper``, ``nle``, ``J``, ``dJ``: Pinocchio's ``data.M``,
    ``data.nle``, ``data.J``, ``data.dJ`` (full model; arm block used); capsule end
    ``[k, e]`` sits at ``cap_local[k, e]`` on the body of joint ``cap_joint[k, e]``; ``cap_djac``
    receives its ``J̇`` (the TV-ZCBF rows' ``ẇ``, :mod:`hrc_gym.safety.tvzcbf`).
    """
    n = q.shape[0]
    R = np.empty((n, 3, 3))
    o = np.empty((n, 3))
    joint_placements(q, parent, R0, t0, axis, R, o)
    for a in range(n):
        bias[a] = nle[a]
        for b in range(n):
            M[a, b] = M_upper[a, b] if a <= b else M_upper[b, a]
    _spd_inverse(M, Minv)
    for a in range(n):
        acc = 0.0
        for b in range(n):
            acc -= Minv[a, b] * (nle[b] + damping[b] * qd[b])
        qdd_free[a] = acc
    alpha, omega, scratch = np.empty(3), np.empty(3), np.empty((3, n))
    _point(J, dJ, o, R, ee_joint, ee_local, qd, ee_pos, J_v, ee_vel, ee_omega, ee_acc, ee_alpha, scratch, False)
    s = ee_joint - 1
    for a in range(3):
        for b in range(3):
            ee_rot[a, b] = R[s, a, 0] * ee_local_rot[0, b] + R[s, a, 1] * ee_local_rot[1, b] + R[s, a, 2] * ee_local_rot[2, b]
        for c in range(n):
            J_w[a, c] = J[3 + a, c] if c < ee_joint else 0.0
    for k in range(cap_joint.shape[0]):
        for e in range(2):
            _point(J, dJ, o, R, cap_joint[k, e], cap_local[k, e], qd, cap_pos[k, e], cap_jac[k, e], cap_vel[k, e],
                   omega, cap_acc[k, e], alpha, cap_djac[k, e], True)


@numba.njit(cache=True)
def mass_points(q, M_upper, J, parent, R0, t0, axis, cap_joint, cap_local, M, Minv, cap_pos, cap_jac):
    """``M``, ``M^-1`` and the capsule end points with their Jacobians at ``q`` only (no
    velocities): what :meth:`RobotModel.inertia_geometry` needs, in one call."""
    n = q.shape[0]
    R = np.empty((n, 3, 3))
    o = np.empty((n, 3))
    joint_placements(q, parent, R0, t0, axis, R, o)
    for a in range(n):
        for b in range(n):
            M[a, b] = M_upper[a, b] if a <= b else M_upper[b, a]
    _spd_inverse(M, Minv)
    zero, dJ = np.zeros(n), np.zeros_like(J)
    vel, omega, acc, alpha, scratch = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty((3, n))
    for k in range(cap_joint.shape[0]):
        for e in range(2):
            _point(J, dJ, o, R, cap_joint[k, e], cap_local[k, e], zero, cap_pos[k, e], cap_jac[k, e], vel, omega,
                   acc, alpha, scratch, False)
