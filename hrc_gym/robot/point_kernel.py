"""Compiled (numba) kinematics of points fixed on the arm's bodies (RobotModel's hot path).

For a point with local position ``r`` on the body of joint ``j`` (world pose ``R_j``,
``o_j``) and the world-frame joint Jacobian columns ``J = [J_lin; J_ang]`` and their time
derivative ``J̇`` of the joints ``<= j`` (serial arm: columns ``0..j-1``):

    p = o_j + R_j r,   J_p = J_lin - [p]x J_ang,   ṗ = J_p q̇,   ω = J_ang q̇,
    J̇_p q̇ = J̇_lin q̇ - p x (J̇_ang q̇) - ṗ x ω       (classical acceleration at q̈ = 0)
"""
from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def point_kinematics(J, dJ, o, R, slot, local, ncols, qd, p, Jp, vel, omega, acc, alpha):
    """Fill ``p (P,3)``, ``Jp (P,3,n)``, ``vel``, ``omega``, ``acc``, ``alpha = J̇_ang q̇`` (P,3)."""
    P = local.shape[0]
    n = qd.shape[0]
    for i in range(P):
        s = slot[i]
        for a in range(3):
            p[i, a] = o[s, a] + R[s, a, 0] * local[i, 0] + R[s, a, 1] * local[i, 1] + R[s, a, 2] * local[i, 2]
        p0, p1, p2 = p[i, 0], p[i, 1], p[i, 2]
        v0 = v1 = v2 = w0 = w1 = w2 = 0.0
        a0 = a1 = a2 = b0 = b1 = b2 = 0.0
        for c in range(n):
            if c < ncols[i]:
                jl0, jl1, jl2 = J[0, c], J[1, c], J[2, c]
                ja0, ja1, ja2 = J[3, c], J[4, c], J[5, c]
                c0 = jl0 - (p1 * ja2 - p2 * ja1)
                c1 = jl1 - (p2 * ja0 - p0 * ja2)
                c2 = jl2 - (p0 * ja1 - p1 * ja0)
                Jp[i, 0, c], Jp[i, 1, c], Jp[i, 2, c] = c0, c1, c2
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
                Jp[i, 0, c] = Jp[i, 1, c] = Jp[i, 2, c] = 0.0
        vel[i, 0], vel[i, 1], vel[i, 2] = v0, v1, v2
        omega[i, 0], omega[i, 1], omega[i, 2] = w0, w1, w2
        alpha[i, 0], alpha[i, 1], alpha[i, 2] = b0, b1, b2
        # J̇_lin q̇ - p x alpha - v x omega
        acc[i, 0] = a0 - (p1 * b2 - p2 * b1) - (v1 * w2 - v2 * w1)
        acc[i, 1] = a1 - (p2 * b0 - p0 * b2) - (v2 * w0 - v0 * w2)
        acc[i, 2] = a2 - (p0 * b1 - p1 * b0) - (v0 * w1 - v1 * w0)


def empty_outputs(P: int, n: int):
    return (np.empty((P, 3)), np.empty((P, 3, n)), np.empty((P, 3)), np.empty((P, 3)), np.empty((P, 3)), np.empty((P, 3)))
