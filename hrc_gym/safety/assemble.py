"""Assembly of eq. (30) from constraint rows into a :class:`~hrc_gym.safety.qp.QPProblem`.

    min ‖A_t τ + a_t‖²  s.t.  A_s τ + a_s >= 0,  A_c τ + a_c = 0,  τ_min <= τ <= τ_max   (30)

becomes ``min ½ τᵀPτ + qᵀτ`` with ``P = 2 A_tᵀA_t``, ``q = 2 A_tᵀa_t``, ``G = -A_s``,
``h = a_s``, ``A = A_c``, ``b = -a_c``.
"""
from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np

from hrc_gym.safety.barrier import Rows
from hrc_gym.safety.qp import QPProblem


def least_squares(rows: Rows, weight: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """``weight ‖A τ + a‖²`` as ``(P, q)`` of ``½ τᵀPτ + qᵀτ`` (constant dropped)."""
    return 2.0 * weight * rows.A.T @ rows.A, 2.0 * weight * rows.A.T @ rows.a


def distance_to(tau_nom: np.ndarray, W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(τ - τ_nom)ᵀ W (τ - τ_nom)`` as ``(P, q)``."""
    return 2.0 * W, -2.0 * W @ tau_nom


@numba.njit(cache=True)
def _task_distance(J_v, J_w, Minv, tau_nom, rho, P, q):
    n = Minv.shape[0]
    B = np.empty((6, n))  # [J_v; J_ω] M^-1
    for r in range(6):
        for c in range(n):
            s = 0.0
            for k in range(n):
                s += (J_v[r, k] if r < 3 else J_w[r - 3, k]) * Minv[k, c]
            B[r, c] = s
    for i in range(n):
        for j in range(i, n):
            s = 0.0
            for r in range(6):
                s += B[r, i] * B[r, j]
            P[i, j] = P[j, i] = 2.0 * s + (2.0 * rho if i == j else 0.0)
    for i in range(n):
        s = 0.0
        for j in range(n):
            s -= P[i, j] * tau_nom[j]
        q[i] = s


def task_distance(J_v, J_w, Minv, tau_nom, rho: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """``‖J M^-1 (τ - τ_nom)‖² + ρ‖τ - τ_nom‖²`` with ``J = [J_v; J_ω]`` (the EE linear and
    angular acceleration difference) as ``(P, q)``: :func:`distance_to` with
    ``W = (J M^-1)ᵀ(J M^-1) + ρ I``, in one compiled pass."""
    n = Minv.shape[0]
    P, q = np.empty((n, n)), np.empty(n)
    _task_distance(J_v, J_w, Minv, tau_nom, float(rho), P, q)
    return P, q


def _stack(rows: Sequence[Rows], n: int) -> tuple[np.ndarray, np.ndarray]:
    rows = [r for r in rows if r.m]
    if not rows:
        return np.zeros((0, n)), np.zeros(0)
    if len(rows) == 1:
        return rows[0].A, rows[0].a
    return np.vstack([r.A for r in rows]), np.concatenate([r.a for r in rows])


def problem(P, q, ineq: Sequence[Rows], eq: Sequence[Rows], lb, ub) -> QPProblem:
    """Eq. (30) with inequality rows ``ineq`` (``A τ + a >= 0``) and equality rows ``eq``."""
    n = P.shape[0]
    A_s, a_s = _stack(ineq, n)
    A_c, a_c = _stack(eq, n)
    # Rows are float64 arrays built by the constraint sets: skip QPProblem's conversions.
    return QPProblem.trusted(P, q, -A_s, a_s, A_c, -a_c, np.asarray(lb, float), np.asarray(ub, float))
