"""qpsolvers backend of :mod:`hrc_gym.safety.qp`: every solver qpsolvers finds installed.

Options are tight so that each backend can agree with the direct Clarabel backend to 1e-6
(measured by ``baselines/bench_solvers.py``); solvers in ``NEEDS_PD`` get the strictly
convex objective described in :mod:`hrc_gym.safety.qp` (regularisation section).
"""

from __future__ import annotations

import warnings

import numpy as np

__all__ = ["NEEDS_PD", "QPSOLVERS_NAMES", "QPS_OPTIONS", "QpsolversBackend"]

try:  # qpsolvers is a hard dependency, but keep "clarabel" usable without it
    import qpsolvers as _qps

    QPSOLVERS_NAMES: tuple[str, ...] = tuple(sorted(_qps.available_solvers))
    _QPS_SPARSE = frozenset(_qps.sparse_solvers) - frozenset(_qps.dense_solvers)
except Exception:  # pragma: no cover
    _qps, QPSOLVERS_NAMES, _QPS_SPARSE = None, (), frozenset()

NEEDS_PD = frozenset({"quadprog", "ecos", "cvxopt"})
# Tight tolerances so that every backend can agree with clarabel to 1e-6.
_EPS = 1e-9
QPS_OPTIONS: dict[str, dict] = {
    "clarabel": {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-12, "tol_feas": 1e-10,
                 "tol_ktratio": 1e-10},  # as the direct backend (backend_clarabel._settings)
    "daqp": {"primal_tol": _EPS},  # eps_prox < 0 (default): DAQP regularises a PSD P itself
    "cvxopt": {"abstol": _EPS, "reltol": _EPS, "feastol": _EPS},
    "ecos": {"abstol": _EPS, "reltol": _EPS, "feastol": _EPS},
    "highs": {"output_flag": False, "qp_regularization_value": 1e-12},  # default 1e-7 biases
    "osqp": {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iter": 200000, "polishing": True},
    "piqp": {"eps_abs": 1e-12, "eps_rel": 1e-12},
    "proxqp": {"eps_abs": 1e-11, "eps_rel": 0.0, "max_iter": 1000},  # default: 1 s if infeasible
    "qpalm": {"eps_abs": _EPS, "eps_rel": _EPS, "max_iter": 100000},  # 1e-10 stalls
    "scs": {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iters": 200000},
}


class QpsolversBackend:
    """``solve(P, q, G, h, A, b, lb, ub) -> (x | None, message)``; may raise."""

    def __init__(self, name: str, regularization: float) -> None:
        self.name = name
        self.pd = name in NEEDS_PD
        self.reg = regularization if self.pd else 0.0
        self.sparse = name in _QPS_SPARSE
        self.options = QPS_OPTIONS.get(name, {})

    def solve(self, P, q, G, h, A, b, lb, ub):
        if self.pd:  # strictly convex: exact augmented term ρ‖Aτ-b‖² + regularization·I
            P = P + self.reg * np.eye(len(q))
            if len(b):
                AtA = A.T @ A
                rho = float(np.max(np.abs(P))) / max(float(np.max(np.abs(AtA))), 1e-300)
                P += rho * AtA
                q = q - rho * (A.T @ b)
        G, h = (G, h) if len(h) else (None, None)
        A, b = (A, b) if len(b) else (None, None)
        if self.sparse:
            from scipy import sparse

            P = sparse.csc_matrix(P)
            G = None if G is None else sparse.csc_matrix(G)
            A = None if A is None else sparse.csc_matrix(A)
        with warnings.catch_warnings():  # qpsolvers warns on every infeasible status
            warnings.simplefilter("ignore")
            sol = _qps.solve_problem(_qps.Problem(P, q, G, h, A, b, lb, ub),
                                     solver=self.name, **self.options)
        if not sol.found or sol.x is None:
            return None, f"{self.name}: no solution found"
        return np.asarray(sol.x, dtype=float), "found"
