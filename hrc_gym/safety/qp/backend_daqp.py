"""Direct DAQP backend of :mod:`hrc_gym.safety.qp` (no qpsolvers layer: ~5x less overhead).

DAQP (dual active-set, Arnström et al.) takes ``blower <= [I; A_eq; G] x <= bupper`` with
the simple bounds first and a ``sense`` flag per row (5 = equality).

The paper's objective is only PSD (``rank P = 3``). DAQP would handle that with its
proximal-point outer loop (``eps_prox < 0``: ~5 outer iterations on the filter's QPs);
instead the backend adds the exact augmented-Lagrangian term ``½ρ‖A x - b‖²``
(``P += ρ AᵀA``, ``q -= ρ Aᵀb``, ``ρ = max|P| / max|AᵀA|``), which is zero with zero
gradient on ``A x = b`` and so leaves the solution unchanged, and makes ``P`` definite
whenever ``null(P) ∩ null(A) = {0}`` (task + orientation rows away from a singularity).
DAQP then runs without proximal iterations (``eps_prox = 0``); measured on 247 real
filter QPs: 5.1 µs vs 7.7 µs p50, solutions equal to 5e-12. If DAQP still reports a
non-convex problem (exit flag -5: a singular ``P``), it is solved again with its proximal
regularisation.
"""
from __future__ import annotations

import daqp
import numba
import numpy as np

_EQUALITY = 5
_NONCONVEX = -5


@numba.njit(cache=True)
def _pack(P, q, G, h, A, b, lb, ub, H, f, C, upper, lower):
    """Fill DAQP's ``H, f`` (augmented, module docstring), ``C = [A; G]`` and the bounds."""
    n, p, m = q.shape[0], b.shape[0], h.shape[0]
    pmax, amax = 0.0, 0.0
    for i in range(n):
        for j in range(n):
            pmax = max(pmax, abs(P[i, j]))
            s = 0.0
            for k in range(p):
                s += A[k, i] * A[k, j]
            H[i, j] = s
            amax = max(amax, abs(s))
    rho = pmax / amax if amax > 0.0 else 0.0
    for i in range(n):
        s = 0.0
        for k in range(p):
            s += A[k, i] * b[k]
        f[i] = q[i] - rho * s
        for j in range(n):
            H[i, j] = P[i, j] + rho * H[i, j]
        upper[i], lower[i] = ub[i], lb[i]
    for k in range(p):
        C[k, :] = A[k, :]
        upper[n + k] = lower[n + k] = b[k]
    for k in range(m):
        C[p + k, :] = G[k, :]
        upper[n + p + k] = h[k]


class DaqpBackend:
    """``solve(P, q, G, h, A, b, lb, ub) -> (x | None, message)``."""

    def __init__(self, primal_tol: float = 1e-9, dual_tol: float = 1e-14):
        # dual_tol: DAQP's default 1e-12 left up to 7.5e-6 N m from Clarabel on the real filter
        # QPs (baselines/bench_solvers.py); 1e-14 agrees to 3e-8 at the same speed.
        self.primal_tol, self.dual_tol = float(primal_tol), float(dual_tol)
        self._buffers: dict[tuple[int, int, int], tuple] = {}

    def _workspace(self, n: int, p: int, m: int):
        """``(H, f, C, upper, lower, sense)`` per shape, reused (DAQP copies what it needs;
        nothing is kept between calls)."""
        key = (n, p, m)
        buf = self._buffers.get(key)
        if buf is None:
            sense = np.zeros(n + p + m, dtype=np.intc)
            sense[n : n + p] = _EQUALITY
            lower = np.empty(n + p + m)
            lower[n + p :] = -1e30
            buf = (np.empty((n, n)), np.empty(n), np.empty((p + m, n)), np.empty(n + p + m), lower, sense)
            self._buffers[key] = buf
        return buf

    def solve(self, P, q, G, h, A, b, lb, ub):
        H, f, C, upper, lower, sense = self._workspace(q.shape[0], b.shape[0], h.shape[0])
        _pack(P, q, G, h, A, b, lb, ub, H, f, C, upper, lower)
        x, _, flag, _ = daqp.solve(H, f, C, upper, lower, sense, primal_tol=self.primal_tol, dual_tol=self.dual_tol, eps_prox=0.0)
        if flag == _NONCONVEX:
            x, _, flag, _ = daqp.solve(np.ascontiguousarray(P), np.ascontiguousarray(q), C, upper, lower, sense,
                                       primal_tol=self.primal_tol, dual_tol=self.dual_tol)
        if flag < 1:
            return None, f"daqp exit flag {flag}"
        return x, "found"
