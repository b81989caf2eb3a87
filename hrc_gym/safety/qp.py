"""The QP layer of eq. (30), shared by every safety filter and the task controller.

    min_τ ½ τᵀPτ + qᵀτ   s.t.  G τ <= h,  A τ = b,  lb <= τ <= ub

``QPSolver.solve`` never raises for numerical reasons and never returns a torque it has
not checked; it goes through three stages:

1. **hard** QP. The candidate is verified: finite; inside the box up to
   ``tol·max(1, |bound|)`` (then clipped to the box); every row
   ``G_i x - h_i <= tol·(1 + |h_i| + |G_i|·|x|)`` and ``|A_j x - b_j| <= tol·(1 + |b_j| +
   |A_j|·|x|)`` (a per-row *absolute* tolerance scaled by the row's magnitude).
   Verified -> ``"optimal"``.
2. **relaxed** QP (hard QP infeasible, solver error, or candidate not verified), always
   feasible when ``lb <= ub``: slacks ``s >= 0`` with ``G τ - s <= h`` and ``e`` with
   ``A τ - e = b``, objective + ``w (‖s‖² + 10 ‖e‖²)``, where
   ``w = relax_weight · max(1, max|P|)`` (scaled so a badly scaled task term cannot out-weigh
   the slacks). ``e`` is eliminated exactly (``e = Aτ - b`` gives ``+20w AᵀA`` and
   ``-20w Aᵀb``), and ``s`` gets the finite bound ``s <= |G|·max(|lb|,|ub|) + |h| + 1``, which
   no optimal slack can reach, so every backend sees a plain box-bounded QP. ->
   ``"relaxed"``, ``slack`` = true violations of the original rows at ``x``.
3. **fallback**: ``clip(fallback, lb, ub)`` (non-finite entries of ``fallback`` -> 0).
   Non-finite problem data skip straight to this stage.

Solver names (``SOLVERS``): ``"clarabel"`` is the direct Clarabel backend with a fixed
sparsity pattern (:mod:`hrc_gym.safety.qp_clarabel`); every solver installed for qpsolvers
is ``"qpsolvers:<name>"`` (``"qpsolvers:clarabel"`` is Clarabel through qpsolvers). A bare
name other than ``"clarabel"`` (e.g. ``"daqp"``) is accepted as ``"qpsolvers:<name>"``.
``DEFAULT_SOLVER`` is the first installed one of ``_PREFERENCE`` (measured by
``baselines/bench_solvers.py``: fastest that agrees with clarabel to 1e-6).

Regularisation: the solvers in ``_NEEDS_PD`` factorise ``P`` (Cholesky) and need strict
convexity; they get ``P + regularization·I``. With ``rank(P) = 3`` and 3 equality rows whose
null space ``Z`` meets ``null(P)`` only at 0, the reduced Hessian ``ZᵀPZ`` is PD, the
solution is unique and the regulariser moves it by ``≈ regularization·‖τ‖/λ_min(ZᵀPZ)``
(1e-9 → far below the 1e-6 agreement tolerance). Clarabel and the other backends accept a
PSD ``P`` and get no regulariser.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np

from hrc_gym.errors import UnknownNameError

from .qp_clarabel import ClarabelBackend

__all__ = [
    "DEFAULT_SOLVER", "SOLVERS", "QPProblem", "QPResult", "QPSolver",
    "load_samples", "resolve_solver", "save_samples",
]

try:  # qpsolvers is a hard dependency, but keep "clarabel" usable without it
    import qpsolvers as _qps

    _QPS = tuple(sorted(_qps.available_solvers))
    _QPS_SPARSE = frozenset(_qps.sparse_solvers) - frozenset(_qps.dense_solvers)
except Exception:  # pragma: no cover
    _qps, _QPS, _QPS_SPARSE = None, (), frozenset()

SOLVERS: tuple[str, ...] = ("clarabel",) + tuple(f"qpsolvers:{s}" for s in _QPS)

# Speed order measured by baselines/bench_solvers.py among solvers that agree with clarabel.
_PREFERENCE = ("qpsolvers:daqp", "qpsolvers:quadprog", "qpsolvers:piqp", "clarabel")
DEFAULT_SOLVER: str = next(s for s in _PREFERENCE if s in SOLVERS)

_NEEDS_PD = frozenset({"quadprog", "ecos"})
# Tight tolerances so that every backend can agree with clarabel to 1e-6.
_EPS = 1e-9
_QPS_OPTIONS: dict[str, dict] = {
    "clarabel": {"tol_gap_abs": _EPS, "tol_gap_rel": _EPS, "tol_feas": _EPS},
    "daqp": {"primal_tol": _EPS},  # eps_prox < 0 (default): DAQP regularises a PSD P itself
    "cvxopt": {"abstol": _EPS, "reltol": _EPS, "feastol": _EPS},
    "ecos": {"abstol": _EPS, "reltol": _EPS, "feastol": _EPS},
    "highs": {"output_flag": False},
    "osqp": {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iter": 200000, "polishing": True},
    "piqp": {"eps_abs": _EPS, "eps_rel": _EPS},
    "proxqp": {"eps_abs": _EPS, "eps_rel": 0.0},
    "qpalm": {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iter": 100000},
    "scs": {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iters": 200000},
}


def resolve_solver(name: str) -> str:
    """Canonical name in ``SOLVERS``; ``UnknownNameError`` listing ``SOLVERS`` otherwise."""
    if name in SOLVERS:
        return name
    if isinstance(name, str) and f"qpsolvers:{name}" in SOLVERS:
        return f"qpsolvers:{name}"
    raise UnknownNameError("QP solver", name, SOLVERS)


@dataclass(frozen=True)
class QPProblem:
    """Eq. (30) data. Empty row blocks have shapes ``(0, n)`` / ``(0,)`` (or pass ``None``
    to :meth:`make`). Arrays are converted to float64 and shape-checked (``ValueError``)."""

    P: np.ndarray
    q: np.ndarray
    G: np.ndarray
    h: np.ndarray
    A: np.ndarray
    b: np.ndarray
    lb: np.ndarray
    ub: np.ndarray

    def __post_init__(self) -> None:
        n = np.shape(self.q)[0] if np.ndim(self.q) == 1 else -1
        for name in ("P", "q", "G", "h", "A", "b", "lb", "ub"):
            v = getattr(self, name)
            if type(v) is not np.ndarray or v.dtype != np.float64:
                v = np.asarray(v, dtype=np.float64)
                if name in ("G", "A") and v.size == 0:
                    v = v.reshape(0, max(n, 0))
                object.__setattr__(self, name, v)
        m, p = self.h.shape[0] if self.h.ndim == 1 else -1, self.b.shape[0] if self.b.ndim == 1 else -1
        if (n < 0 or self.P.shape != (n, n) or self.G.shape != (m, n) or self.A.shape != (p, n)
                or self.lb.shape != (n,) or self.ub.shape != (n,)):
            raise ValueError(
                "QPProblem shapes: P %s q %s G %s h %s A %s b %s lb %s ub %s" % tuple(
                    np.shape(getattr(self, k)) for k in ("P", "q", "G", "h", "A", "b", "lb", "ub")))

    @classmethod
    def make(cls, P, q, lb, ub, G=None, h=None, A=None, b=None) -> QPProblem:
        n = len(q)
        G, h = (np.zeros((0, n)), np.zeros(0)) if G is None else (G, h)
        A, b = (np.zeros((0, n)), np.zeros(0)) if A is None else (A, b)
        return cls(P, q, G, h, A, b, lb, ub)

    @property
    def n(self) -> int:
        return self.q.shape[0]

    @property
    def m(self) -> int:
        return self.h.shape[0]

    @property
    def p(self) -> int:
        return self.b.shape[0]


@dataclass
class QPResult:
    x: np.ndarray  # ALWAYS finite, inside [lb, ub] (whenever the box is finite and lb <= ub)
    status: str  # "optimal" | "relaxed" | "fallback"
    slack: np.ndarray  # (m,) max(0, G x - h); +inf where it cannot be evaluated (NaN data)
    eq_residual: float  # max |A x - b| (0 if p = 0; +inf if NaN)
    solve_time: float  # s, wall time of the whole solve() call
    solver: str
    message: str  # reason when not optimal

    @property
    def ok(self) -> bool:
        return self.status == "optimal"


class _QpsolversBackend:
    def __init__(self, name: str, regularization: float) -> None:
        self.name = name
        self.reg = regularization if name in _NEEDS_PD else 0.0
        self.sparse = name in _QPS_SPARSE
        self.options = _QPS_OPTIONS.get(name, {})

    def solve(self, P, q, G, h, A, b, lb, ub):
        if self.reg:
            P = P + self.reg * np.eye(len(q))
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


def _row_tol(M, r, x, tol):
    return tol * (1.0 + np.abs(r) + np.abs(M) @ np.abs(x))


def _violations(pb: QPProblem, x):
    """(slack (m,), eq_residual) at x; NaN -> inf."""
    slack = np.maximum(pb.G @ x - pb.h, 0.0) if pb.m else np.zeros(0)
    eq = float(np.max(np.abs(pb.A @ x - pb.b))) if pb.p else 0.0
    if not np.all(np.isfinite(slack)):
        slack = np.where(np.isfinite(slack), slack, np.inf)
    return slack, (eq if math.isfinite(eq) else math.inf)


def _call(backend, args):
    """Run a backend; any exception (including Rust panics) -> (None, message)."""
    try:
        return backend.solve(*args)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as exc:  # noqa: BLE001 - pyo3 PanicException is a BaseException
        return None, f"{type(exc).__name__}: {exc}"


def _in_box(x, lb, ub, n, tol):
    """Finite x[:n] inside the box up to tol -> clipped copy, else None."""
    if x is None or x.shape[0] < n:
        return None
    x = x[:n]
    if not np.all(np.isfinite(x)):
        return None
    btol = tol * np.maximum(1.0, np.maximum(np.abs(lb), np.abs(ub)))
    if np.any(x < lb - btol) or np.any(x > ub + btol):
        return None
    return np.clip(x, lb, ub)


class QPSolver:
    """Solve eq. (30) with verification, relaxation and fallback (see module docstring)."""

    def __init__(self, solver: str = DEFAULT_SOLVER, *, n: int = 6, tol: float = 1e-6,
                 relax_weight: float = 1e6, regularization: float = 1e-9) -> None:
        self.solver = resolve_solver(solver)
        self.n, self.tol = int(n), float(tol)
        self.relax_weight, self.regularization = float(relax_weight), float(regularization)
        if self.solver == "clarabel":
            self._backend = ClarabelBackend()
        else:
            self._backend = _QpsolversBackend(self.solver.split(":", 1)[1], self.regularization)

    def __repr__(self) -> str:
        return f"QPSolver({self.solver!r}, n={self.n}, tol={self.tol})"

    def solve(self, problem: QPProblem, fallback: np.ndarray) -> QPResult:
        t0 = time.perf_counter()
        pb, n, tol = problem, problem.n, self.tol
        if n != self.n:
            raise ValueError(f"QPSolver(n={self.n}) got a problem with n={n}")
        total = (float(pb.P.sum()) + float(pb.q.sum()) + float(pb.G.sum()) + float(pb.h.sum())
                 + float(pb.A.sum()) + float(pb.b.sum()) + float(pb.lb.sum()) + float(pb.ub.sum()))
        if not math.isfinite(total):
            return self._fallback(pb, fallback, t0, "non-finite problem data")
        # 1. hard QP
        x, msg = _call(self._backend, (pb.P, pb.q, pb.G, pb.h, pb.A, pb.b, pb.lb, pb.ub))
        x = _in_box(x, pb.lb, pb.ub, n, tol)
        if x is None:
            reason = f"hard QP failed ({msg})"
        else:
            r_in = pb.G @ x - pb.h
            r_eq = pb.A @ x - pb.b
            bad_in = np.flatnonzero(r_in > _row_tol(pb.G, pb.h, x, tol))
            bad_eq = np.flatnonzero(np.abs(r_eq) > _row_tol(pb.A, pb.b, x, tol))
            if not bad_in.size and not bad_eq.size:
                return QPResult(x, "optimal", np.maximum(r_in, 0.0),
                                float(np.max(np.abs(r_eq))) if pb.p else 0.0,
                                time.perf_counter() - t0, self.solver, "")
            reason = (f"hard QP solution not verified (inequality rows {bad_in.tolist()}, "
                      f"equality rows {bad_eq.tolist()})")
        # 2. relaxed QP
        x, msg = _call(self._backend, self._relaxed(pb))
        x = _in_box(x, pb.lb, pb.ub, n, tol)
        if x is None:
            return self._fallback(pb, fallback, t0, f"{reason}; relaxed QP failed ({msg})")
        slack, eq = _violations(pb, x)
        viol = np.flatnonzero(slack > _row_tol(pb.G, pb.h, x, tol)) if pb.m else slack[:0]
        eq_viol = (np.flatnonzero(np.abs(pb.A @ x - pb.b) > _row_tol(pb.A, pb.b, x, tol))
                   if pb.p else [])
        parts = [f"violated inequality rows {viol.tolist()} (max {slack.max():.3g})"
                 if len(viol) else "no inequality row violated"]
        if len(eq_viol):
            parts.append(f"violated equality rows {list(eq_viol)} (max {eq:.3g})")
        return QPResult(x, "relaxed", slack, eq, time.perf_counter() - t0, self.solver,
                        f"relaxed: {'; '.join(parts)}; {reason}")

    def _relaxed(self, pb: QPProblem):
        """Relaxed QP in the variables z = [τ; s] (equality slack e eliminated)."""
        n, m = pb.n, pb.m
        w = self.relax_weight * max(1.0, float(np.max(np.abs(pb.P))))
        P = np.zeros((n + m, n + m))
        P[:n, :n] = pb.P
        q = np.zeros(n + m)
        q[:n] = pb.q
        if pb.p:
            P[:n, :n] += (20.0 * w) * (pb.A.T @ pb.A)
            q[:n] -= (20.0 * w) * (pb.A.T @ pb.b)
        P[n:, n:] = (2.0 * w) * np.eye(m)
        G = np.hstack([pb.G, -np.eye(m)])
        s_ub = np.abs(pb.G) @ np.maximum(np.abs(pb.lb), np.abs(pb.ub)) + np.abs(pb.h) + 1.0
        return (P, q, G, pb.h, np.zeros((0, n + m)), np.zeros(0),
                np.concatenate([pb.lb, np.zeros(m)]), np.concatenate([pb.ub, s_ub]))

    def _fallback(self, pb, fallback, t0, reason) -> QPResult:
        x = np.nan_to_num(np.asarray(fallback, dtype=float).reshape(-1)[: pb.n], nan=0.0,
                          posinf=0.0, neginf=0.0)
        lb = np.nan_to_num(pb.lb, nan=-np.inf)
        ub = np.nan_to_num(pb.ub, nan=np.inf)
        x = np.nan_to_num(np.clip(x, lb, np.maximum(ub, lb)))
        slack, eq = _violations(pb, x)
        return QPResult(x, "fallback", slack, eq, time.perf_counter() - t0, self.solver,
                        f"fallback torque returned: {reason}")


def save_samples(path, problems: list[QPProblem]) -> None:
    """Dump QPs to ``.npz`` (format in ``baselines/bench_solvers.py``): P (N,n,n), q (N,n),
    G (N,M,n), h (N,M), A (N,Pm,n), b (N,Pm), lb, ub (N,n), m (N,), p (N,) with
    M = max m, Pm = max p; rows beyond m[i] / p[i] are zero padding."""
    N, n = len(problems), problems[0].n
    M, Pm = max(pb.m for pb in problems), max(pb.p for pb in problems)
    out = {"P": np.zeros((N, n, n)), "q": np.zeros((N, n)), "G": np.zeros((N, M, n)),
           "h": np.zeros((N, M)), "A": np.zeros((N, Pm, n)), "b": np.zeros((N, Pm)),
           "lb": np.zeros((N, n)), "ub": np.zeros((N, n)),
           "m": np.array([pb.m for pb in problems]), "p": np.array([pb.p for pb in problems])}
    for i, pb in enumerate(problems):
        for k in ("P", "q", "lb", "ub"):
            out[k][i] = getattr(pb, k)
        out["G"][i, : pb.m], out["h"][i, : pb.m] = pb.G, pb.h
        out["A"][i, : pb.p], out["b"][i, : pb.p] = pb.A, pb.b
    np.savez_compressed(path, **out)


def load_samples(path) -> list[QPProblem]:
    """Inverse of :func:`save_samples` (``m`` / ``p`` optional: all rows used)."""
    d = np.load(path)
    N, M, Pm = d["q"].shape[0], d["G"].shape[1], d["A"].shape[1]
    ms = d["m"] if "m" in d else np.full(N, M)
    ps = d["p"] if "p" in d else np.full(N, Pm)
    return [QPProblem(d["P"][i], d["q"][i], d["G"][i, : ms[i]], d["h"][i, : ms[i]],
                      d["A"][i, : ps[i]], d["b"][i, : ps[i]], d["lb"][i], d["ub"][i])
            for i in range(N)]
