"""Direct DAQP backend of :mod:`hrc_gym.safety.qp` (no qpsolvers layer: ~5x less overhead).

DAQP (dual active-set, Arnström et al.) takes ``blower <= [I; A_eq; G] x <= bupper`` with
the simple bounds first and a ``sense`` flag per row (5 = equality). A PSD ``P`` (the
paper's rank-3 objective) is handled by DAQP's automatic proximal regularisation
(``eps_prox < 0``, its default).
"""
from __future__ import annotations

import daqp
import numpy as np

_EQUALITY = 5


class DaqpBackend:
    """``solve(P, q, G, h, A, b, lb, ub) -> (x | None, message)``."""

    def __init__(self, primal_tol: float = 1e-9, dual_tol: float = 1e-14):
        # dual_tol: DAQP's default 1e-12 left up to 7.5e-6 N m from Clarabel on the real filter
        # QPs (baselines/bench_solvers.py); 1e-14 agrees to 3e-8 at the same speed.
        self.primal_tol, self.dual_tol = float(primal_tol), float(dual_tol)
        self._sense: dict[tuple[int, int], np.ndarray] = {}

    def solve(self, P, q, G, h, A, b, lb, ub):
        m, p = h.shape[0], b.shape[0]
        key = (p, m)
        sense = self._sense.get(key)
        if sense is None:
            sense = np.zeros(len(q) + p + m, dtype=np.intc)
            sense[len(q) : len(q) + p] = _EQUALITY
            self._sense[key] = sense
        C = np.ascontiguousarray(np.vstack([A, G])) if p + m else np.zeros((0, len(q)))
        upper = np.concatenate([ub, b, h])
        lower = np.concatenate([lb, b, np.full(m, -1e30)])
        x, _, flag, _ = daqp.solve(
            np.ascontiguousarray(P), np.ascontiguousarray(q), C, upper, lower, sense,
            primal_tol=self.primal_tol, dual_tol=self.dual_tol
        )
        if flag < 1:
            return None, f"daqp exit flag {flag}"
        return np.asarray(x, dtype=float), "found"
