"""Checks of :mod:`hrc_gym.safety.qp`: data finiteness and the verification of a candidate
solution (module docstring of ``qp``, stage 1), compiled (numba) so that the common filter
step costs one call instead of ~20 numpy ops, and their Python-side helpers.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

BOX_FAILED = -1
BAD_INEQUALITY = 1
BAD_EQUALITY = 2


CLIPPED = 4
NONFINITE = 8
DUAL_INFEASIBLE = 32  # set by kkt.certify
_EMPTY = np.zeros(0, dtype=np.intp)


@numba.njit(cache=True, inline="always")
def _finite(x) -> bool:
    for v in x.flat:
        if not np.isfinite(v):
            return False
    return True


@numba.njit(cache=True)
def data_finite(P, q, G, h, A, b, lb, ub) -> bool:
    """True if every entry of the eight arrays is finite."""
    return (_finite(P) and _finite(q) and _finite(G) and _finite(h) and _finite(A) and _finite(b)
            and _finite(lb) and _finite(ub))


@numba.njit(cache=True, inline="always")
def row_residual(M, r, i, x):
    """``(M_i x - r_i, 1 + |r_i| + |M_i|·|x|)``: a row's residual and its tolerance scale."""
    res, scale = -r[i], 1.0 + abs(r[i])
    for j in range(x.shape[0]):
        res += M[i, j] * x[j]
        scale += abs(M[i, j] * x[j])
    return res, scale


@numba.njit(cache=True)
def verify(P, q, G, h, A, b, lb, ub, x, tol, xc, r_in, slack):
    """Check ``x`` against the box and the rows; fill ``xc = clip(x, lb, ub)``,
    ``r_in = G xc - h``, ``slack = max(r_in, 0)``. ``P``, ``q`` are only tested for
    finiteness (a non-finite entry anywhere in the data sets ``NONFINITE``).

    Returns ``(code, max |A xc - b|)``: ``code`` is ``BOX_FAILED`` (-1) if an entry is
    outside ``[lb - t_i, ub + t_i]``, ``t_i = tol (1 + max(|lb_i|, |ub_i|))``, or NaN;
    else the bit set of ``BAD_INEQUALITY``, ``BAD_EQUALITY`` (a row of that kind is beyond its
    tolerance ``tol (1 + |rhs_j| + |row_j| . |xc|)``), ``CLIPPED`` (``xc != x``) and
    ``NONFINITE``; 0: ``x`` itself is verified (and the data are finite).
    """
    n = xc.shape[0]
    clipped = 0
    for i in range(n):
        xi, lo, hi = x[i], lb[i], ub[i]
        t = tol * (1.0 + max(abs(lo), abs(hi)))
        if not (xi >= lo - t and xi <= hi + t):
            return BOX_FAILED, np.inf
        xc[i] = min(max(xi, lo), hi)
        if xc[i] != xi:
            clipped = CLIPPED
    code = clipped
    if not data_finite(P, q, G, h, A, b, lb, ub):
        code |= NONFINITE
    for j in range(h.shape[0]):
        r, scale = row_residual(G, h, j, xc)
        r_in[j] = r
        slack[j] = max(r, 0.0)
        if not r <= tol * scale:
            code |= BAD_INEQUALITY
    eq_max = 0.0
    for j in range(b.shape[0]):
        r, scale = row_residual(A, b, j, xc)
        r = abs(r)
        eq_max = max(eq_max, r) if r == r else np.inf
        if not r <= tol * scale:
            code |= BAD_EQUALITY
    return code, eq_max


def bad_rows(M, r, res, x, tol):
    """Indices of rows with ``res`` beyond ``tol·(1 + |r_i| + |M_i|·|x|)``; NaN is bad
    (for messages; :func:`~hrc_gym.safety.qp.check.verify` decides)."""
    if not res.size:
        return _EMPTY
    return np.flatnonzero(~(res <= tol * (1.0 + np.abs(r) + np.abs(M) @ np.abs(x))))


class Checked(NamedTuple):
    """A candidate that passed the box test: ``x`` clipped to the box, ``r_in = G x - h``,
    ``slack = max(r_in, 0)``, ``eq = max |A x - b|``, ``code`` of :func:`verify`."""

    x: np.ndarray
    r_in: np.ndarray
    slack: np.ndarray
    eq: float
    code: int

    @property
    def verified(self) -> bool:
        return not self.code & (BAD_INEQUALITY | BAD_EQUALITY | NONFINITE | DUAL_INFEASIBLE)


def check(pb, x, n, tol) -> Checked | None:
    """Verify a candidate (module docstring, stage 1); None if it fails the box or is absent."""
    if x is None or x.shape[0] < n:
        return None
    x = np.ascontiguousarray(x[:n], dtype=np.float64)
    m = pb.h.shape[0]
    xc, r_in, slack = np.empty(n), np.empty(m), np.empty(m)
    code, eq = verify(pb.P, pb.q, pb.G, pb.h, pb.A, pb.b, pb.lb, pb.ub, x, tol, xc, r_in, slack)
    if code == BOX_FAILED:
        return None
    return Checked(xc, r_in, slack, eq if math.isfinite(eq) else math.inf, code)


def accepted(chk: Checked | None, hint) -> bool:
    """Stage 0 accepts the hint only as it is (it must be the answer exactly); a KKT point
    may touch the box by round-off (clipped)."""
    return chk is not None and (chk.code == 0 or (hint is None and chk.verified))


def why(pb, c: Checked, tol) -> str:
    bad_in = bad_rows(pb.G, pb.h, c.r_in, c.x, tol)
    bad_eq = bad_rows(pb.A, pb.b, np.abs(pb.A @ c.x - pb.b), c.x, tol)
    return f"inequality rows {bad_in.tolist()}, equality rows {bad_eq.tolist()}"
