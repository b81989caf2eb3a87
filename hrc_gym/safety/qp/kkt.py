"""Compiled KKT solve on a guessed active set, and its optimality certificate (stage 0 of
:class:`~hrc_gym.safety.qp.QPSolver`).

For the convex QP ``min ½xᵀPx + qᵀx  s.t.  G x <= h,  A x = b,  lb <= x <= ub`` and a guess
of the active set (rows ``S`` of ``G``, bounds ``B``), one linear solve gives the point that
minimises the objective with those constraints held as equalities::

    [P  Cᵀ] [x]   [-q]        C = [A; G_S; ±e_B],  d = [b; h_S; bound_B]
    [C  0 ] [y] = [ d]

``x`` is *the* optimum (KKT conditions: stationarity and the active constraints hold by
construction) iff it also satisfies every other row and bound (primal feasibility,
checked by :func:`~hrc_gym.safety.qp.check.verify`) and the multipliers of the guessed
inequalities are non-negative (dual feasibility, up to a tolerance scaled by the data).
An empty guess is the equality-constrained minimiser (the filter's "no active row" step);
the previous step's active set is the usual guess while a row stays active. A wrong guess
is detected, never returned. :func:`search` corrects a failed guess a bounded number of
times (drop the rows with negative multipliers, add the violated ones: one step of the
primal-dual active-set iteration), each correction certified the same way; it has no
convergence guarantee (it may cycle or stop), so whatever it does not certify goes to the
solver.
"""
from __future__ import annotations

import numba
import numpy as np

from .check import BAD_EQUALITY, BAD_INEQUALITY, DUAL_INFEASIBLE, NONFINITE, row_residual, verify

SINGULAR = 16
_NOT_OPTIMAL = BAD_INEQUALITY | BAD_EQUALITY | NONFINITE | DUAL_INFEASIBLE


@numba.njit(cache=True)
def _solve_in_place(K, rhs) -> bool:
    """``rhs <- K^-1 rhs`` by Gaussian elimination with partial pivoting (K is overwritten);
    False if a pivot is below ``1e-13 max|K|`` (singular: dependent active constraints)."""
    N = rhs.shape[0]
    scale = 0.0
    for i in range(N):
        for j in range(N):
            scale = max(scale, abs(K[i, j]))
    for c in range(N):
        piv, best = c, abs(K[c, c])
        for r in range(c + 1, N):
            if abs(K[r, c]) > best:
                piv, best = r, abs(K[r, c])
        if not best > 1e-13 * scale:
            return False
        if piv != c:
            for j in range(c, N):
                K[c, j], K[piv, j] = K[piv, j], K[c, j]
            rhs[c], rhs[piv] = rhs[piv], rhs[c]
        inv = 1.0 / K[c, c]
        for r in range(c + 1, N):
            f = K[r, c] * inv
            if f != 0.0:
                for j in range(c + 1, N):
                    K[r, j] -= f * K[c, j]
                rhs[r] -= f * rhs[c]
    for c in range(N - 1, -1, -1):
        s = rhs[c]
        for j in range(c + 1, N):
            s -= K[c, j] * rhs[j]
        rhs[c] = s / K[c, c]
    return True


@numba.njit(cache=True, inline="always")
def _dual_scale(P, q, x):
    """Scale of the multipliers' tolerance: ``max(1, |q|_inf, max |P_ij x_j|)``."""
    scale = 1.0
    for i in range(q.shape[0]):
        scale = max(scale, abs(q[i]))
        for j in range(q.shape[0]):
            scale = max(scale, abs(P[i, j] * x[j]))
    return scale


@numba.njit(cache=True, inline="always")
def _finite_vector(x) -> bool:
    for i in range(x.shape[0]):
        if not np.isfinite(x[i]):
            return False
    return True


@numba.njit(cache=True, inline="always")
def _indices(mask):
    """Indices (int64) of the True entries of ``mask``."""
    count = 0
    for i in range(mask.shape[0]):
        count += mask[i]
    out = np.empty(count, dtype=np.int64)
    c = 0
    for i in range(mask.shape[0]):
        if mask[i]:
            out[c] = i
            c += 1
    return out


@numba.njit(cache=True)
def kkt_point(P, q, G, h, A, b, lb, ub, rows, box, x, mult):
    """Solve the KKT system for the active set ``rows`` (indices into ``G``) and ``box``
    (``+1`` at the upper bound, ``-1`` at the lower, ``0`` free); fill ``x`` and ``mult``
    (multipliers of ``rows`` then of the active bounds, in the ``<=`` sense: >= 0 at an
    optimum). Returns the number of multipliers, or -1 if the system is singular."""
    n, p, k = q.shape[0], b.shape[0], rows.shape[0]
    nb = 0
    for j in range(n):
        if box[j] != 0:
            nb += 1
    N = n + p + k + nb
    K = np.zeros((N, N))
    rhs = np.zeros(N)
    for i in range(n):
        rhs[i] = -q[i]
        for j in range(n):
            K[i, j] = P[i, j]
    r = n
    for i in range(p):
        for j in range(n):
            K[r, j] = K[j, r] = A[i, j]
        rhs[r] = b[i]
        r += 1
    for i in range(k):
        for j in range(n):
            K[r, j] = K[j, r] = G[rows[i], j]
        rhs[r] = h[rows[i]]
        r += 1
    for j in range(n):
        if box[j] != 0:
            K[r, j] = K[j, r] = float(box[j])
            rhs[r] = ub[j] if box[j] > 0 else -lb[j]
            r += 1
    if not _solve_in_place(K, rhs):
        return -1
    sol = rhs
    for i in range(n):
        x[i] = sol[i]
    for i in range(k + nb):
        mult[i] = sol[n + p + i]
    return k + nb


@numba.njit(cache=True)
def search(P, q, G, h, A, b, lb, ub, rows, box, tol, corrections, x, xc, r_in, slack, rows_out, box_out):
    """Certify an active-set guess; while it fails and ``corrections`` remain, replace it by
    its correction (:func:`_correct`) and certify that: at most ``corrections + 1`` KKT
    solves, no other loop. Each certificate is :func:`kkt_point`, primal feasibility
    (``verify``, which fills ``xc``, ``r_in``, ``slack``) and dual feasibility (multipliers
    ``>= -tol·scale``, ``scale`` of :func:`_dual_scale`).

    Returns ``(code, max |A x - b|, used)``: ``code`` as in ``verify`` (0: ``xc`` is the
    optimum), or with ``SINGULAR`` / ``DUAL_INFEASIBLE`` set, for the last guess tried,
    reached after ``used`` corrections and written to ``rows_out[:len]``, ``box_out`` when
    ``used > 0`` (``len = (rows_out >= 0).sum()``, the rest is -1). It stops early when a
    correction changes nothing or the data are not finite."""
    n = q.shape[0]
    mult = np.empty(h.shape[0] + n)
    for used in range(corrections + 1):
        if used:
            rows_out[:] = -1
            rows_out[: rows.shape[0]] = rows
            box_out[:] = box
        k = kkt_point(P, q, G, h, A, b, lb, ub, rows, box, x, mult)
        if k < 0 or not _finite_vector(x):
            return SINGULAR, np.inf, used
        scale = _dual_scale(P, q, x)
        code, eq = verify(P, q, G, h, A, b, lb, ub, x, tol, xc, r_in, slack)
        for i in range(k):
            if not mult[i] >= -tol * scale:
                code |= DUAL_INFEASIBLE
        done = code >= 0 and (not code & _NOT_OPTIMAL or code & NONFINITE)  # optimum, or hopeless
        if done or used == corrections:
            return code, eq, used
        rows, box, changed = _correct(G, h, lb, ub, rows, box, x, mult, scale, tol)
        if not changed:
            return code, eq, used
    return SINGULAR, np.inf, corrections  # not reached


@numba.njit(cache=True)
def certify(P, q, G, h, A, b, lb, ub, rows, box, tol, x, xc, r_in, slack):
    """:func:`search` without corrections: ``(code, max |A x - b|)`` of the guess itself."""
    code, eq, _ = search(P, q, G, h, A, b, lb, ub, rows, box, tol, 0, x, xc, r_in, slack, rows, box)
    return code, eq


@numba.njit(cache=True)
def active_set(G, h, x, lb, ub, tol):
    """The rows and bounds a verified solution holds with equality, to ``tol (1 + |h_i| +
    |G_i|·|x|)``: ``(rows, box)`` for :func:`certify` at the next, similar problem."""
    m, n = h.shape[0], x.shape[0]
    mask = np.zeros(m, dtype=np.bool_)
    for i in range(m):
        r, scale = row_residual(G, h, i, x)
        mask[i] = r >= -tol * scale
    rows = _indices(mask)
    box = np.zeros(n, dtype=np.int8)
    for j in range(n):
        t = tol * (1.0 + max(abs(lb[j]), abs(ub[j])))
        if x[j] >= ub[j] - t:
            box[j] = 1
        elif x[j] <= lb[j] + t:
            box[j] = -1
    return rows, box


@numba.njit(cache=True)
def _correct(G, h, lb, ub, rows, box, x, mult, scale, tol):
    """One correction of an active-set guess from its KKT point ``x`` and multipliers
    ``mult`` (:func:`kkt_point`): drop the guessed rows and bounds whose multipliers are
    below ``-tol·scale``, add the rows and bounds ``x`` violates. Returns
    ``(rows', box', changed)``: only a new guess, for the next certificate."""
    n, m, k = x.shape[0], h.shape[0], rows.shape[0]
    member = np.zeros(m, dtype=np.bool_)
    guessed = np.zeros(m, dtype=np.bool_)
    changed = False
    for i in range(k):
        guessed[rows[i]] = True
        member[rows[i]] = mult[i] >= -tol * scale
        changed |= not member[rows[i]]
    new_box = box.copy()
    c = k
    for j in range(n):
        if box[j] != 0:
            if mult[c] < -tol * scale:
                new_box[j] = 0
                changed = True
            c += 1
    for i in range(m):
        if guessed[i]:
            continue
        r, sc = row_residual(G, h, i, x)
        if r > tol * sc:
            member[i] = True
            changed = True
    for j in range(n):
        if box[j] == 0:
            t = tol * (1.0 + max(abs(lb[j]), abs(ub[j])))
            if x[j] > ub[j] + t:
                new_box[j], changed = 1, True
            elif x[j] < lb[j] - t:
                new_box[j], changed = -1, True
    return _indices(member), new_box, changed
