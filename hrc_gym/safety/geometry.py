"""Sphere-capsule distance and its time derivatives (paper eqs. (5)-(6)).

The hand is a sphere of radius ``r_h`` centred at ``p``; a robot link is a capsule
of radius ``r_r`` around the segment ``a``-``b``. With

    e = b - a,  w = p - a,  t = clamp(w.e / e.e, 0, 1),  r = p - (a + t e),
    rho = |r|,  n = r / rho,  d = rho - r_r - r_h                       (eq. 5)

the gradients are ``dd/dp = n``, ``dd/da = -(1-t) n``, ``dd/db = -t n`` (the same
expression in the interior and at the clamped ends), and

    v = d_dot = n.g,  g = p_dot - a_dot - t e_dot                       (eq. 6)
    t_dot = (w_dot.e + w.e_dot)/(e.e) - 2 (w.e)(e.e_dot)/(e.e)^2   (0 if clamped)
    d_ddot = (|g|^2 - (n.g)^2 - t_dot (e.g))/rho - t_dot (n.e_dot)
             + n.(p_ddot - a_ddot - t e_ddot)

(derivation in ``/work/shared/seed/NOTES.md``; it uses ``r.e = 0`` in the interior).

Every function accepts either single points (shape ``(3,)``) or batches of
``N`` independent (sphere, capsule) pairs (shape ``(N, 3)``; radii scalar or
``(N,)``). :func:`segment_distance` returns Python floats for single points,
:func:`segment_distance_batch` always returns arrays.

Degenerate cases (documented choices, deterministic):

* ``a == b`` (``|e| < 1e-9`` m): point-point distance, ``t = 0``, ``clamped = True``.
* ``rho < 1e-12`` m (the hand centre on the segment): ``n`` is chosen
  perpendicular to ``e``: ``n = normalize(e x u)`` where ``u`` is the coordinate
  axis along which ``|e_k|`` is smallest (lowest index on ties); if ``e`` is
  also degenerate, ``n = +z``. ``d`` is then ``-(r_r + r_h)`` and the gradients
  are a valid one-sided (directional) choice; the curvature term ``1/rho`` of
  ``d_ddot`` is dropped (set to 0) there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "SegmentDistance",
    "segment_distance",
    "segment_distance_batch",
    "t_dot",
    "distance_rate",
    "distance_accel",
]

_SEG_EPS2 = 1e-18  # |e|^2 below this: a == b (|e| < 1e-9 m)
_RHO_EPS = 1e-12  # rho below this: the hand centre lies on the segment


def _dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.sum(x * y, axis=-1)


@dataclass(frozen=True)
class SegmentDistance:
    """Closest-point data between a sphere and a capsule (eq. (5)).

    ``t``: clamped segment parameter of the nearest point ``a + t e``;
    ``rho``: centre-to-segment distance; ``n``: unit normal from the nearest
    point to ``p``; ``d = rho - r_r - r_h``; ``clamped``: ``t`` hit 0 or 1 (or
    the segment is degenerate). For batches, every field has a leading ``N``.
    """

    t: float | np.ndarray
    rho: float | np.ndarray
    n: np.ndarray
    d: float | np.ndarray
    clamped: bool | np.ndarray

    @property
    def dd_dp(self) -> np.ndarray:
        """Gradient of ``d`` w.r.t. the sphere centre ``p``: ``n``."""
        return self.n

    @property
    def dd_da(self) -> np.ndarray:
        """Gradient of ``d`` w.r.t. segment end ``a``: ``-(1-t) n``."""
        return -(1.0 - np.asarray(self.t))[..., None] * self.n

    @property
    def dd_db(self) -> np.ndarray:
        """Gradient of ``d`` w.r.t. segment end ``b``: ``-t n``."""
        return -np.asarray(self.t)[..., None] * self.n


def _fallback_normal(e: np.ndarray) -> np.ndarray:
    """Deterministic unit normal perpendicular to ``e`` (``+z`` if ``e`` ~ 0)."""
    k = np.argmin(np.abs(e), axis=-1)
    u = np.zeros_like(e)
    np.put_along_axis(u, k[..., None], 1.0, axis=-1)
    c = np.cross(e, u)
    cn = np.linalg.norm(c, axis=-1, keepdims=True)
    z = np.zeros_like(e)
    z[..., 2] = 1.0
    ok = cn > 1e-300
    return np.where(ok, c / np.where(ok, cn, 1.0), z)


def _closest(p, a, b, r_r, r_h):
    p = np.asarray(p, dtype=float)
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    e = b - a
    w = p - a
    ee = _dot(e, e)
    degenerate = ee < _SEG_EPS2
    t_raw = _dot(w, e) / np.where(degenerate, 1.0, ee)
    t_raw = np.where(degenerate, 0.0, t_raw)
    t = np.clip(t_raw, 0.0, 1.0)
    clamped = degenerate | (t_raw <= 0.0) | (t_raw >= 1.0)
    r = w - t[..., None] * e
    rho = np.linalg.norm(r, axis=-1)
    small = rho < _RHO_EPS
    if np.any(small):
        n = np.where(small[..., None], _fallback_normal(e), r / np.where(small, 1.0, rho)[..., None])
    else:
        n = r / rho[..., None]
    d = rho - np.asarray(r_r, dtype=float) - np.asarray(r_h, dtype=float)
    return t, rho, n, d, clamped


def segment_distance(p, a, b, r_r: float, r_h: float) -> SegmentDistance:
    """Distance of eq. (5) between sphere ``(p, r_h)`` and capsule ``(a, b, r_r)``.

    Single points give float/bool scalar fields; ``(N, 3)`` inputs give arrays
    (same as :func:`segment_distance_batch`).
    """
    t, rho, n, d, clamped = _closest(p, a, b, r_r, r_h)
    if np.ndim(t) == 0:
        return SegmentDistance(float(t), float(rho), n, float(d), bool(clamped))
    return SegmentDistance(t, rho, n, d, clamped)


def segment_distance_batch(p, a, b, r_r, r_h) -> SegmentDistance:
    """Vectorised eq. (5) over ``N`` pairs: ``p, a, b`` of shape ``(N, 3)``."""
    t, rho, n, d, clamped = _closest(np.atleast_2d(p), np.atleast_2d(a), np.atleast_2d(b), r_r, r_h)
    return SegmentDistance(t, rho, n, d, clamped)


def _as_out(x):
    return float(x) if np.ndim(x) == 0 else x


def t_dot(sd: SegmentDistance, p, a, b, p_dot, a_dot, b_dot):
    """Rate of the nearest-point parameter ``t``; 0 where ``t`` is clamped."""
    e = np.asarray(b, float) - np.asarray(a, float)
    w = np.asarray(p, float) - np.asarray(a, float)
    e_dot = np.asarray(b_dot, float) - np.asarray(a_dot, float)
    w_dot = np.asarray(p_dot, float) - np.asarray(a_dot, float)
    ee = _dot(e, e)
    ee_safe = np.where(ee < _SEG_EPS2, 1.0, ee)
    td = (_dot(w_dot, e) + _dot(w, e_dot)) / ee_safe - 2.0 * _dot(w, e) * _dot(e, e_dot) / ee_safe**2
    return _as_out(np.where(sd.clamped, 0.0, td))


def distance_rate(sd: SegmentDistance, p_dot, a_dot, b_dot):
    """Approach velocity ``v = d_dot = n.g``, ``g = p_dot - a_dot - t e_dot`` (eq. (6))."""
    a_dot = np.asarray(a_dot, float)
    e_dot = np.asarray(b_dot, float) - a_dot
    g = np.asarray(p_dot, float) - a_dot - np.asarray(sd.t)[..., None] * e_dot
    return _as_out(_dot(sd.n, g))


def distance_accel(sd: SegmentDistance, p, a, b, p_dot, a_dot, b_dot, p_ddot, a_ddot, b_ddot):
    """Second time derivative of ``d`` (derivative of eq. (6)); formula in the module doc."""
    a = np.asarray(a, float)
    a_dot = np.asarray(a_dot, float)
    a_ddot = np.asarray(a_ddot, float)
    e = np.asarray(b, float) - a
    e_dot = np.asarray(b_dot, float) - a_dot
    e_ddot = np.asarray(b_ddot, float) - a_ddot
    t = np.asarray(sd.t)[..., None]
    n = sd.n
    g = np.asarray(p_dot, float) - a_dot - t * e_dot
    td = np.asarray(t_dot(sd, p, a, b, p_dot, a_dot, b_dot))
    ng = _dot(n, g)
    rho = np.asarray(sd.rho)
    small = rho < _RHO_EPS
    curv = (_dot(g, g) - ng * ng - td * _dot(e, g)) / np.where(small, 1.0, rho)
    curv = np.where(small, 0.0, curv)
    acc = curv - td * _dot(n, e_dot) + _dot(n, np.asarray(p_ddot, float) - a_ddot - t * e_ddot)
    return _as_out(acc)
