"""Finite-difference checks of the sphere-capsule distance (eqs. (5)-(6))."""

import numpy as np
import pytest

from hrc_gym.safety.geometry import (
    distance_accel,
    distance_rate,
    segment_distance,
    segment_distance_batch,
    t_dot,
)

R_R, R_H = 0.05, 0.04


def _raw_t(p, a, b):
    e = b - a
    return float(np.dot(p - a, e) / np.dot(e, e))


def _config(rng, regime):
    """Random (p, a, b) with unclamped t well inside (0, 1) or well outside it."""
    while True:
        a, b = rng.normal(size=3), rng.normal(size=3)
        if np.linalg.norm(b - a) < 0.3:
            continue
        e = b - a
        perp = np.cross(e, rng.normal(size=3))
        perp *= rng.uniform(0.2, 1.5) / np.linalg.norm(perp)
        if regime == "interior":
            t = rng.uniform(0.15, 0.85)
        else:
            t = rng.choice([rng.uniform(-1.0, -0.2), rng.uniform(1.2, 2.0)])
        return a + t * e + perp, a, b


class _Motion:
    """Smooth trajectory x(s) = x0 + v s + c sin(w s + phi) with exact derivatives."""

    def __init__(self, rng, x0):
        self.x0, self.v = x0, rng.normal(size=3)
        self.c, self.w, self.phi = 0.3 * rng.normal(size=3), rng.uniform(0.5, 3, 3), rng.uniform(0, 6, 3)

    def pos(self, s):
        return self.x0 + self.v * s + self.c * (np.sin(self.w * s + self.phi) - np.sin(self.phi))

    def vel(self, s):
        return self.v + self.c * self.w * np.cos(self.w * s + self.phi)

    def acc(self, s):
        return -self.c * self.w**2 * np.sin(self.w * s + self.phi)


def _d(p, a, b):
    return segment_distance(p, a, b, R_R, R_H).d


@pytest.mark.parametrize("regime", ["interior", "clamped"])
def test_gradients_match_central_fd(regime):
    rng = np.random.default_rng(1 if regime == "interior" else 2)
    h = 1e-6
    for _ in range(100):
        p, a, b = _config(rng, regime)
        sd = segment_distance(p, a, b, R_R, R_H)
        assert sd.clamped == (regime == "clamped")
        assert np.isclose(np.linalg.norm(sd.n), 1.0)
        assert np.isclose(sd.d, sd.rho - R_R - R_H)
        for grad, which in ((sd.dd_dp, 0), (sd.dd_da, 1), (sd.dd_db, 2)):
            fd = np.zeros(3)
            for k in range(3):
                args_p = [p.copy(), a.copy(), b.copy()]
                args_m = [p.copy(), a.copy(), b.copy()]
                args_p[which][k] += h
                args_m[which][k] -= h
                fd[k] = (_d(*args_p) - _d(*args_m)) / (2 * h)
            np.testing.assert_allclose(grad, fd, rtol=1e-6, atol=1e-8)


def _trajectory(rng, regime):
    """Motion that stays in one regime over the FD stencil around s = 0."""
    while True:
        p0, a0, b0 = _config(rng, regime)
        mp, ma, mb = _Motion(rng, p0), _Motion(rng, a0), _Motion(rng, b0)
        ok = True
        for s in (-0.01, 0.0, 0.01):
            t = _raw_t(mp.pos(s), ma.pos(s), mb.pos(s))
            inside = 0.05 < t < 0.95
            outside = t < -0.05 or t > 1.05
            ok &= inside if regime == "interior" else outside
        if ok:
            return mp, ma, mb


@pytest.mark.parametrize("regime", ["interior", "clamped"])
def test_rate_and_accel_match_fd_along_motion(regime):
    rng = np.random.default_rng(3 if regime == "interior" else 4)
    for _ in range(60):
        mp, ma, mb = _trajectory(rng, regime)

        def f(s):
            return _d(mp.pos(s), ma.pos(s), mb.pos(s))

        p, a, b = mp.pos(0.0), ma.pos(0.0), mb.pos(0.0)
        sd = segment_distance(p, a, b, R_R, R_H)
        v = distance_rate(sd, mp.vel(0.0), ma.vel(0.0), mb.vel(0.0))
        acc = distance_accel(
            sd, p, a, b, mp.vel(0.0), ma.vel(0.0), mb.vel(0.0), mp.acc(0.0), ma.acc(0.0), mb.acc(0.0)
        )
        # 4th-order central stencils
        h = 1e-3
        f2, f1, f0, fm1, fm2 = f(2 * h), f(h), f(0.0), f(-h), f(-2 * h)
        v_fd = (-f2 + 8 * f1 - 8 * fm1 + fm2) / (12 * h)
        a_fd = (-f2 + 16 * f1 - 30 * f0 + 16 * fm1 - fm2) / (12 * h * h)
        assert abs(v - v_fd) <= 1e-6 * max(1.0, abs(v))
        assert abs(acc - a_fd) <= 1e-6 * max(1.0, abs(acc))
        # t_dot vs FD of the (clamped) parameter
        td = t_dot(sd, p, a, b, mp.vel(0.0), ma.vel(0.0), mb.vel(0.0))

        def tt(s):
            return segment_distance(mp.pos(s), ma.pos(s), mb.pos(s), R_R, R_H).t

        td_fd = (-tt(2 * h) + 8 * tt(h) - 8 * tt(-h) + tt(-2 * h)) / (12 * h)
        assert abs(td - td_fd) <= 1e-6 * max(1.0, abs(td))
        if regime == "clamped":
            assert td == 0.0


def test_batch_matches_scalar():
    rng = np.random.default_rng(5)
    cfgs = [_config(rng, r) for r in ["interior", "clamped"] * 10]
    P, A, B = (np.array([c[i] for c in cfgs]) for i in range(3))
    Pd, Ad, Bd, Pdd, Add, Bdd = (rng.normal(size=(20, 3)) for _ in range(6))
    rr = rng.uniform(0.01, 0.1, 20)
    sdb = segment_distance_batch(P, A, B, rr, R_H)
    vb = distance_rate(sdb, Pd, Ad, Bd)
    ab = distance_accel(sdb, P, A, B, Pd, Ad, Bd, Pdd, Add, Bdd)
    tdb = t_dot(sdb, P, A, B, Pd, Ad, Bd)
    for i in range(20):
        sd = segment_distance(P[i], A[i], B[i], rr[i], R_H)
        assert np.isclose(sd.d, sdb.d[i]) and np.isclose(sd.t, sdb.t[i])
        assert sd.clamped == bool(sdb.clamped[i])
        np.testing.assert_allclose(sd.dd_da, sdb.dd_da[i])
        np.testing.assert_allclose(sd.dd_db, sdb.dd_db[i])
        assert np.isclose(distance_rate(sd, Pd[i], Ad[i], Bd[i]), vb[i])
        assert np.isclose(distance_accel(sd, P[i], A[i], B[i], Pd[i], Ad[i], Bd[i], Pdd[i], Add[i], Bdd[i]), ab[i])
        assert np.isclose(t_dot(sd, P[i], A[i], B[i], Pd[i], Ad[i], Bd[i]), tdb[i])


def test_scalar_types():
    sd = segment_distance([0, 0, 1.0], [0, 0, 0], [1.0, 0, 0], R_R, R_H)
    assert isinstance(sd.d, float) and isinstance(sd.t, float) and isinstance(sd.clamped, bool)
    assert sd.n.shape == (3,) and sd.dd_da.shape == (3,)
    assert sd.t == 0.0 and np.isclose(sd.rho, 1.0)
    assert isinstance(distance_rate(sd, [0, 0, -1.0], [0, 0, 0], [0, 0, 0]), float)


def test_degenerate_point_segment():
    p, a = np.array([1.0, 2.0, 3.0]), np.array([0.5, 2.0, 3.0])
    sd = segment_distance(p, a, a.copy(), R_R, R_H)
    assert sd.clamped and sd.t == 0.0
    assert np.isclose(sd.rho, 0.5)
    np.testing.assert_allclose(sd.n, [1.0, 0.0, 0.0])
    assert np.isfinite(distance_rate(sd, np.ones(3), np.zeros(3), np.zeros(3)))
    acc = distance_accel(sd, p, a, a, np.ones(3), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    # point-point: d_ddot = (|g|^2 - (n.g)^2)/rho
    assert np.isclose(acc, (3.0 - 1.0) / 0.5)


@pytest.mark.parametrize(
    "p, a, b",
    [
        ([0.3, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),  # on the segment interior
        ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),  # at an end point
        ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),  # everything coincides
    ],
)
def test_rho_zero_is_finite_and_deterministic(p, a, b):
    sd1 = segment_distance(p, a, b, R_R, R_H)
    sd2 = segment_distance(p, a, b, R_R, R_H)
    assert np.isclose(sd1.d, -(R_R + R_H))
    assert np.isclose(np.linalg.norm(sd1.n), 1.0)
    np.testing.assert_array_equal(sd1.n, sd2.n)
    e = np.subtract(b, a)
    assert abs(np.dot(sd1.n, e)) < 1e-12
    args = [np.ones(3)] * 3
    assert np.isfinite(distance_rate(sd1, *args))
    assert np.isfinite(distance_accel(sd1, p, a, b, *args, *args))
    sdb = segment_distance_batch([p, [0, 0, 1.0]], [a, a], [b, b], R_R, R_H)
    np.testing.assert_allclose(sdb.n[0], sd1.n)
    assert np.all(np.isfinite(sdb.n))
