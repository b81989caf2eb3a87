"""Direct Clarabel backend for :mod:`hrc_gym.safety.qp` with a fixed sparsity pattern.

Clarabel solves ``min ½ xᵀPx + qᵀx  s.t.  A_c x + s = b_c,  s ∈ K``. The QP of eq. (30) is
mapped to one constraint matrix with the rows, in this order::

    [ A ]  (p rows)  ZeroConeT(p)          A x = b
    [ G ]  (m rows)  ┐
    [ I ]  (n rows)  ├ NonnegativeConeT(m + 2n)   G x <= h,  x <= ub
    [-I ]  (n rows)  ┘                             -x <= -lb

The CSC structure is built ONCE per problem shape ``(n, m, p)``: every entry of the dense
blocks ``A`` and ``G`` is stored (zeros included) and the box blocks store their diagonals,
and ``P`` stores all ``n(n+1)/2`` upper-triangular entries. A call only writes into the
pre-allocated ``data`` buffers and hands them to ``DefaultSolver.update`` (Clarabel >= 0.9;
requires ``presolve_enable = False`` and ``input_sparse_dropzeros = False``). If an update
is refused the solver is rebuilt from the same pre-built CSC structure.

Clarabel handles a positive *semi*-definite ``P`` itself, so no regularisation is added.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ClarabelBackend"]

_ACCEPT = ("Solved", "AlmostSolved")


def _settings(eps: float):
    import clarabel

    s = clarabel.DefaultSettings()
    s.verbose = False
    s.presolve_enable = False  # data updates are refused when presolve is active
    s.input_sparse_dropzeros = False  # keep the explicit zeros of the fixed pattern
    # The relative gap must be far below eps: objectives of eq. (30) reach ~1e5 (τ ~ 1e2 N m),
    # and tol_gap_rel = 1e-9 left torques 5e-5 N m off. These cost ~10 % more time.
    s.tol_gap_abs = eps
    s.tol_gap_rel = eps * 1e-2
    s.tol_feas = eps
    s.tol_ktratio = eps
    s.max_iter = 100
    return s


class _Structure:
    """Pre-built CSC index arrays, data buffers and the solver for one shape (n, m, p)."""

    def __init__(self, n: int, m: int, p: int) -> None:
        from scipy import sparse

        self.n, self.m, self.p = n, m, p
        k = p + m  # dense rows per column
        # P: upper triangle, column-major (column j holds rows 0..j).
        prow = np.concatenate([np.arange(j + 1) for j in range(n)])
        pcol = np.concatenate([np.full(j + 1, j) for j in range(n)])
        self.p_flat = (prow * n + pcol).astype(np.intp)  # index into P.ravel()
        self.p_data = np.zeros(len(prow))
        self.P = sparse.csc_matrix(
            (self.p_data.copy(), prow, np.r_[0, np.cumsum(np.arange(1, n + 1))]), shape=(n, n)
        )
        # Constraint matrix: column j = [A[:, j]; G[:, j]; +1 at row k+j; -1 at row k+n+j].
        rows = np.concatenate([np.r_[np.arange(k), k + j, k + n + j] for j in range(n)])
        self.a_data = np.zeros(n * (k + 2))
        self.a_view = self.a_data.reshape(n, k + 2)  # row j of the view = column j of A_c
        self.a_view[:, k] = 1.0
        self.a_view[:, k + 1] = -1.0
        self.A = sparse.csc_matrix(
            (self.a_data.copy(), rows, np.arange(n + 1) * (k + 2)), shape=(k + 2 * n, n)
        )
        self.b = np.zeros(k + 2 * n)
        self.solver = None

    def fill(self, P, q, G, h, A, b, lb, ub) -> None:
        n, m, p = self.n, self.m, self.p
        np.take(P.reshape(-1), self.p_flat, out=self.p_data)
        if p:
            self.a_view[:, :p] = A.T
            self.b[:p] = b
        if m:
            self.a_view[:, p : p + m] = G.T
            self.b[p : p + m] = h
        self.b[p + m : p + m + n] = ub
        np.negative(lb, out=self.b[p + m + n :])


class ClarabelBackend:
    """``solve(P, q, G, h, A, b, lb, ub) -> (x | None, message)``; never raises."""

    name = "clarabel"

    def __init__(self, eps: float = 1e-10) -> None:
        import clarabel

        self._clarabel = clarabel
        self._settings = _settings(eps)
        self._cache: dict[tuple[int, int, int], _Structure] = {}
        self.version = getattr(clarabel, "__version__", "?")

    def _build(self, st: _Structure, q) -> None:
        cl = self._clarabel
        st.P.data[:] = st.p_data
        st.A.data[:] = st.a_data
        cones = [cl.NonnegativeConeT(st.m + 2 * st.n)]
        if st.p:
            cones.insert(0, cl.ZeroConeT(st.p))
        st.solver = cl.DefaultSolver(st.P, q, st.A, st.b, cones, self._settings)

    def solve(self, P, q, G, h, A, b, lb, ub):
        n, m, p = len(q), len(h), len(b)
        st = self._cache.get((n, m, p))
        if st is None:
            st = self._cache[(n, m, p)] = _Structure(n, m, p)
        st.fill(P, q, G, h, A, b, lb, ub)
        q = np.ascontiguousarray(q, dtype=float)
        reused = st.solver is not None
        if not reused:
            self._build(st, q)
        else:
            try:
                st.solver.update(P=st.p_data, q=q, A=st.a_data, b=st.b)
            except Exception:  # update refused: rebuild on the same CSC structure
                self._build(st, q)
        sol = st.solver.solve()
        status = str(sol.status).split(".")[-1]
        if status not in _ACCEPT and reused:
            # A data-updated solver can stall (MaxIterations on 1 of 247 real filter QPs
            # that a fresh solver solves): retry once from scratch.
            self._build(st, q)
            sol = st.solver.solve()
            status = str(sol.status).split(".")[-1]
        if status not in _ACCEPT:
            return None, f"clarabel status {status}"
        return np.asarray(sol.x, dtype=float), status
