"""The data of eq. (30) and of its solution: :class:`QPProblem` (``min ½xᵀPx + qᵀx`` s.t.
``Gx <= h``, ``Ax = b``, ``lb <= x <= ub``, with the rows never relaxed marked ``hard``) and
:class:`QPResult` (the solution, its status and where it came from;
:data:`~hrc_gym.safety.qp.solver.STAGES`). :mod:`.solver` solves one into the other."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hrc_gym._trusted import trusted

__all__ = ["QPProblem", "QPResult"]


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
    hard: np.ndarray | None = None  # (m,) bool: rows never relaxed in stage 2a (None: none)

    def __post_init__(self) -> None:
        n = np.shape(self.q)[0] if np.ndim(self.q) == 1 else -1
        for name in ("P", "q", "G", "h", "A", "b", "lb", "ub"):
            v = getattr(self, name)
            if type(v) is not np.ndarray or v.dtype != np.float64:
                v = np.asarray(v, dtype=np.float64)
                if name in ("G", "A") and v.size == 0:
                    v = v.reshape(0, max(n, 0))
                object.__setattr__(self, name, v)
        m = self.h.shape[0] if self.h.ndim == 1 else -1
        p = self.b.shape[0] if self.b.ndim == 1 else -1
        if (n < 0 or self.P.shape != (n, n) or self.G.shape != (m, n) or self.A.shape != (p, n)
                or self.lb.shape != (n,) or self.ub.shape != (n,)):
            raise ValueError(
                "QPProblem shapes: P %s q %s G %s h %s A %s b %s lb %s ub %s" % tuple(
                    np.shape(getattr(self, k)) for k in ("P", "q", "G", "h", "A", "b", "lb", "ub")))
        if self.hard is not None:
            hard = np.asarray(self.hard, dtype=bool).reshape(-1)
            if hard.shape != (m,):
                raise ValueError(f"QPProblem.hard must have shape ({m},), got {hard.shape}")
            object.__setattr__(self, "hard", hard)

    @classmethod
    def trusted(cls, P, q, G, h, A, b, lb, ub, hard=None) -> QPProblem:
        """Construct without conversion or shape checks: for callers (the filter's hot
        path) that already hold float64 arrays of consistent shapes."""
        return trusted(cls, P=P, q=q, G=G, h=h, A=A, b=b, lb=lb, ub=ub, hard=hard)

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
    residual: np.ndarray  # (m,) G x - h: <= 0 on a satisfied row, ~0 on an active one
    solve_time: float  # s, wall time of the whole solve() call
    solver: str
    message: str  # reason when not optimal
    stage: str = "solver"  # where x came from: one of STAGES

    @property
    def ok(self) -> bool:
        return self.status == "optimal"
