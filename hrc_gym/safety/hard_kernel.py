"""One compiled pass for every hard row of :class:`~hrc_gym.safety.hard_set.HardSet`.

The same rows, in the same order, as :class:`~hrc_gym.safety.limits.JointVelocityLimit`,
:class:`~hrc_gym.safety.limits.JointPositionLimit` and
:class:`~hrc_gym.safety.environment.EnvironmentSet` (their docstrings hold the formulas;
``tests/safety/test_hard_set.py`` checks the two agree to 1e-12), with the rows that no torque
in the box can violate (``a - |A| τ_max > 0``) dropped. ~10x faster than the three sets in
numpy (measured: ~200 µs -> a few µs per step).
"""
from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def _emit(Lg, drift, h, lam, tau_max, k, r, A, a, hh, idx):
    """Row ``Lg τ + drift + λ h >= 0`` (index ``r``) unless no torque in the box violates it."""
    n = Lg.shape[0]
    s = drift + lam * h
    bound = s
    for j in range(n):
        bound -= abs(Lg[j]) * tau_max[j]
    if bound > 0.0:
        return k
    for j in range(n):
        A[k, j] = Lg[j]
    a[k], hh[k], idx[k] = s, h, r
    return k + 1


@numba.njit(cache=True)
def hard_rows(q, qd, Minv, qdd0, cap_pos, cap_vel, cap_jac, cap_dJdq, tau_max,
              qd_max, qd_lam, q_lo, q_hi, gamma, lam, keep, radii, margin, normals, offsets, nfaces,
              A, a, hh, idx):
    """Fill ``A, a, h`` (and the row's index in the full, unpruned order) with the kept rows;
    returns their number. ``qd_max`` / ``q_lo`` empty: no speed / position rows; ``normals``
    (O, 6, 3) and ``offsets`` (O, 6) with ``nfaces`` (O,) faces each."""
    n = q.shape[0]
    Lg = np.empty(n)
    k, r = 0, 0
    if qd_max.shape[0]:
        for j in range(n):
            for sgn in (-1.0, 1.0):  # row +: ḣ = -q̈; row -: ḣ = +q̈
                h = qd_max[j] + sgn * qd[j]
                for c in range(n):
                    Lg[c] = sgn * Minv[j, c]
                k = _emit(Lg, sgn * qdd0[j], h, qd_lam, tau_max, k, r, A, a, hh, idx)
                r += 1
    if q_lo.shape[0]:
        for j in range(n):
            for sgn in (-1.0, 1.0):
                h1 = q_hi[j] - q[j] if sgn < 0 else q[j] - q_lo[j]
                h = sgn * qd[j] + gamma * h1
                for c in range(n):
                    Lg[c] = sgn * Minv[j, c]
                k = _emit(Lg, sgn * qdd0[j] + sgn * gamma * qd[j], h, lam, tau_max, k, r, A, a, hh, idx)
                r += 1
    for o in range(normals.shape[0]):
        for i in range(keep.shape[0]):
            c_ = keep[i]
            best, face = -np.inf, 0
            for f in range(nfaces[o]):
                m = np.inf
                for e in range(2):
                    sep = 0.0
                    for x in range(3):
                        sep += normals[o, f, x] * cap_pos[c_, e, x]
                    m = min(m, sep - offsets[o, f])
                if m > best:
                    best, face = m, f
            nrm = normals[o, face]
            for e in range(2):
                sep, h1dot, acc0 = -offsets[o, face], 0.0, 0.0
                for x in range(3):
                    sep += nrm[x] * cap_pos[c_, e, x]
                    h1dot += nrm[x] * cap_vel[c_, e, x]
                    s = cap_dJdq[c_, e, x]
                    for j in range(n):
                        s += cap_jac[c_, e, x, j] * qdd0[j]
                    acc0 += nrm[x] * s
                for c in range(n):
                    s = 0.0
                    for j in range(n):
                        nj = 0.0
                        for x in range(3):
                            nj += nrm[x] * cap_jac[c_, e, x, j]
                        s += nj * Minv[j, c]
                    Lg[c] = s
                h1 = sep - radii[i] - margin
                k = _emit(Lg, acc0 + gamma * h1dot, h1dot + gamma * h1, lam, tau_max, k, r, A, a, hh, idx)
                r += 1
    return k
