"""Compiled (numba) kernel of the sphere-capsule kinematics: the filter's hot path.

:func:`pair_kinematics` evaluates, for ``N`` (sphere, capsule) pairs at once, everything
eqs. (5)-(6) and the TV-ZCBF rows need (NOTES.md, "Distance between the hand and a link"):

    e = b - a,  w = p - a,  t = clamp(w.e / e.e, 0, 1),  r = w - t e,  ρ = |r|,  n = r/ρ
    d = ρ - r_r - r_h                                                            (5)
    g = ṗ - ȧ - t ė,  v = n.g                                                    (6)
    ṫ = (ẇ.e + w.ė)/(e.e) - 2 (w.e)(e.ė)/(e.e)²   (0 where t is clamped)
    d̈ = (|g|² - (n.g)² - ṫ (e.g))/ρ - ṫ (n.ė) + n.(p̈ - ä - t ë)

Degenerate cases (deterministic): ``|e| < 1e-9`` m is a point (``t = 0``, clamped);
``ρ < 1e-12`` m picks ``n = normalize(e × u)`` with ``u`` the axis of the smallest
``|e_k|`` (``+z`` if ``e`` is degenerate too) and drops the ``1/ρ`` term of ``d̈``.
:mod:`hrc_gym.safety.geometry` is the public, documented interface to this kernel.
"""
from __future__ import annotations

import numba
import numpy as np

SEG_EPS2 = 1e-18
RHO_EPS = 1e-12


@numba.njit(cache=True, fastmath=False)
def _pair_kinematics(P, Pd, Pdd, A, Ad, Add, B, Bd, Bdd, r_r, r_h, t, rho, n, d, clamped, v, td, ddot):
    N = P.shape[0]
    for i in range(N):
        e0, e1, e2 = B[i, 0] - A[i, 0], B[i, 1] - A[i, 1], B[i, 2] - A[i, 2]
        w0, w1, w2 = P[i, 0] - A[i, 0], P[i, 1] - A[i, 1], P[i, 2] - A[i, 2]
        ee = e0 * e0 + e1 * e1 + e2 * e2
        we = w0 * e0 + w1 * e1 + w2 * e2
        degenerate = ee < SEG_EPS2
        if degenerate:
            traw = 0.0
            ee_s = 1.0
        else:
            traw = we / ee
            ee_s = ee
        ti = min(max(traw, 0.0), 1.0)
        cl = degenerate or traw <= 0.0 or traw >= 1.0
        r0, r1, r2 = w0 - ti * e0, w1 - ti * e1, w2 - ti * e2
        rh = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
        small = rh < RHO_EPS
        if small:
            a0, a1, a2 = abs(e0), abs(e1), abs(e2)
            if a0 <= a1 and a0 <= a2:
                u0, u1, u2 = 1.0, 0.0, 0.0
            elif a1 <= a2:
                u0, u1, u2 = 0.0, 1.0, 0.0
            else:
                u0, u1, u2 = 0.0, 0.0, 1.0
            c0, c1, c2 = e1 * u2 - e2 * u1, e2 * u0 - e0 * u2, e0 * u1 - e1 * u0
            cn = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
            if cn > 1e-300:
                n0, n1, n2 = c0 / cn, c1 / cn, c2 / cn
            else:
                n0, n1, n2 = 0.0, 0.0, 1.0
        else:
            n0, n1, n2 = r0 / rh, r1 / rh, r2 / rh
        # rates
        ed0, ed1, ed2 = Bd[i, 0] - Ad[i, 0], Bd[i, 1] - Ad[i, 1], Bd[i, 2] - Ad[i, 2]
        wd0, wd1, wd2 = Pd[i, 0] - Ad[i, 0], Pd[i, 1] - Ad[i, 1], Pd[i, 2] - Ad[i, 2]
        g0, g1, g2 = wd0 - ti * ed0, wd1 - ti * ed1, wd2 - ti * ed2
        ng = n0 * g0 + n1 * g1 + n2 * g2
        if cl:
            tdi = 0.0
        else:
            eed = e0 * ed0 + e1 * ed1 + e2 * ed2
            tdi = (wd0 * e0 + wd1 * e1 + wd2 * e2 + w0 * ed0 + w1 * ed1 + w2 * ed2) / ee_s - 2.0 * we * eed / (ee_s * ee_s)
        if small:
            curv = 0.0
        else:
            curv = (g0 * g0 + g1 * g1 + g2 * g2 - ng * ng - tdi * (e0 * g0 + e1 * g1 + e2 * g2)) / rh
        edd0, edd1, edd2 = Bdd[i, 0] - Add[i, 0], Bdd[i, 1] - Add[i, 1], Bdd[i, 2] - Add[i, 2]
        q0 = Pdd[i, 0] - Add[i, 0] - ti * edd0
        q1 = Pdd[i, 1] - Add[i, 1] - ti * edd1
        q2 = Pdd[i, 2] - Add[i, 2] - ti * edd2
        ddot[i] = curv - tdi * (n0 * ed0 + n1 * ed1 + n2 * ed2) + n0 * q0 + n1 * q1 + n2 * q2
        t[i] = ti
        rho[i] = rh
        n[i, 0], n[i, 1], n[i, 2] = n0, n1, n2
        d[i] = rh - r_r[i] - r_h[i]
        clamped[i] = cl
        v[i] = ng
        td[i] = tdi


def pair_kinematics(P, Pd, Pdd, A, Ad, Add, B, Bd, Bdd, r_r, r_h):
    """All pair quantities for ``(N, 3)`` inputs and ``(N,)`` radii.

    Returns ``(t, rho, n, d, clamped, v, t_dot, d_ddot)``.
    """
    N = P.shape[0]
    t, rho, d, v, td, ddot = (np.empty(N) for _ in range(6))
    n = np.empty((N, 3))
    clamped = np.empty(N, dtype=np.bool_)
    _pair_kinematics(P, Pd, Pdd, A, Ad, Add, B, Bd, Bdd, r_r, r_h, t, rho, n, d, clamped, v, td, ddot)
    return t, rho, n, d, clamped, v, td, ddot
