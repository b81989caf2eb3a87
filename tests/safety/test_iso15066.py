"""Tests of the ISO/TS 15066 boundary (eqs. (7)-(13)) and its regularisation."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hrc_gym.safety.iso15066 import (
    DEFAULT_DELTA,
    Boundary,
    braking_acceleration,
    braking_distance,
    effective_mass,
    smooth_positive_part,
    smooth_positive_part_prime,
    transferred_energy_limit,
    v_bar,
    v_bar_b,
    v_bar_b_exact,
    v_bar_b_prime,
    v_bar_c,
    v_bar_prime,
)


def test_paper_numbers():
    b = Boundary.paper()
    assert b.m_e == pytest.approx(4.107, abs=5e-4)
    assert b.v_c == pytest.approx(-0.2523, abs=5e-5)
    assert b.d_switch == pytest.approx(0.1768, abs=5e-5)
    assert b.E_max == pytest.approx(0.1307, abs=5e-5)
    assert effective_mass(5.6, 15.4) == pytest.approx(b.m_e)
    assert v_bar_c(140.0, b.m_e, 75000.0) == pytest.approx(b.v_c)
    assert transferred_energy_limit(140.0, 75000.0) == pytest.approx(b.E_max)
    # eq. (7): F^2/(2k) = m_e v_c^2 / 2
    assert b.m_e * b.v_c**2 / 2 == pytest.approx(b.E_max)
    assert braking_distance(b.v_c, b.a_b) == pytest.approx(b.d_switch)
    np.testing.assert_allclose(braking_distance(np.array([0.0, 0.6]), 0.18), [0.0, 1.0])


def test_boundary_rejects_bad_parameters():
    with pytest.raises(ValueError):
        Boundary(F_c=140.0, k=75000.0, m_h=5.6, m_r=15.4, a_b=0.0)
    with pytest.raises(ValueError):
        Boundary(F_c=140.0, k=75000.0, m_h=-1.0, m_r=15.4, a_b=0.18)


def test_smooth_positive_part_bounds():
    d = np.linspace(-1, 1, 20001)
    s = smooth_positive_part(d, 1e-3)
    assert np.all(s >= 0) and np.all(s <= np.maximum(d, 0))


def test_compiled_bounds_match_the_closed_forms():
    """The compiled s, v_b, v̄ against the module docstring's formulas written in numpy."""
    delta, a_b, v_c, eps = 1e-3, 0.18, -0.25, 0.1
    d = np.linspace(-0.05, 1.0, 4001)
    s_ref = np.where(d >= delta, d - delta / 2, np.where(d > 0, d * d / (2 * delta), 0.0))
    vb_ref = -(np.sqrt(2 * a_b * (s_ref + delta)) - np.sqrt(2 * a_b * delta))
    T = np.tanh((d - v_c**2 / (2 * a_b)) / eps)
    vbar_ref = (v_c + vb_ref) / 2 - (v_c - vb_ref) / 2 * T  # eq. (13) as printed (tanh erratum)
    np.testing.assert_allclose(smooth_positive_part(d, delta), s_ref, rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(smooth_positive_part_prime(d, delta), np.clip(d / delta, 0, 1), atol=1e-15)
    np.testing.assert_allclose(v_bar_b(d, a_b, delta), vb_ref, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(v_bar(d, v_c, a_b, eps, delta), vbar_ref, rtol=1e-12, atol=1e-15)


def test_regularised_braking_bound_never_more_permissive():
    d = np.concatenate([np.linspace(-1, 3, 4001), np.linspace(-1e-3, 1e-3, 2001)])
    for a_b in (0.05, 0.18, 3.0):
        assert np.all(v_bar_b(d, a_b) >= v_bar_b_exact(d, a_b) - 1e-15)
        assert np.all(v_bar_b(d[d <= 0], a_b) == 0.0)
        assert np.all(v_bar_b_prime(d[d <= 0], a_b) == 0.0)


params = st.fixed_dictionaries(
    {
        "F_c": st.floats(30.0, 300.0),
        "k": st.floats(5e3, 2e5),
        "m_h": st.floats(0.3, 90.0),
        "m_r": st.floats(0.5, 60.0),
        "a_b": st.floats(0.02, 5.0),
        "eps": st.floats(0.005, 0.5),
        "delta": st.sampled_from([1e-6, 1e-5, DEFAULT_DELTA, 1e-3]),
    }
)


@settings(max_examples=300, deadline=None)
@given(params, st.floats(-1.0, 3.0))
def test_vbar_never_more_permissive(prm, d):
    b = Boundary(**prm)
    ref = min(b.v_c, float(v_bar_b_exact(max(d, 0.0), b.a_b)))
    assert b.v_bar(d) >= ref - 1e-12
    assert b.v_bar(d) <= 0.0


@settings(max_examples=60, deadline=None)
@given(params)
def test_vbar_never_more_permissive_dense(prm):
    b = Boundary(**prm)
    d = np.concatenate([np.linspace(-1, 3, 3001), b.d_switch + np.linspace(-3, 3, 601) * b.eps])
    ref = np.minimum(b.v_c, v_bar_b_exact(d, b.a_b))
    assert np.all(b.v_bar(d) >= ref - 1e-12)


def _special_points(b):
    return [0.0, b.delta, 0.5 * b.delta, b.d_switch]


@settings(max_examples=60, deadline=None)
@given(params)
def test_vbar_prime_matches_fd_generic(prm):
    b = Boundary(**prm)
    d = np.linspace(-1, 3, 401) + 1e-3
    d = d[(d < -1e-4) | (d > 0.01)]  # the band near contact is tested below, with scaled steps
    h = 1e-6
    fd = (b.v_bar(d + h) - b.v_bar(d - h)) / (2 * h)
    an = b.v_bar_prime(d)
    assert np.all(np.abs(fd - an) <= 1e-5 * (1.0 + np.abs(an)))


@settings(max_examples=100, deadline=None)
@given(params)
def test_vbar_prime_matches_fd_across_contact_and_blend(prm):
    """Across d = 0 and the blend point d = delta (C^1 but not C^2 there): one-sided
    second-order FDs from both sides converge to the analytic v_bar'. Step and tolerance
    scale with delta; S = sqrt(2 a_b / delta) is the natural slope scale of v_b there."""
    b = Boundary(**prm)
    h = 1e-4 * b.delta
    tol = 1e-6 * (1.0 + np.sqrt(2 * b.a_b / b.delta))
    for x in (0.0, b.delta, -1e-3 * b.delta, 1e-3 * b.delta, 0.999 * b.delta, 1.001 * b.delta, b.d_switch):
        an = float(b.v_bar_prime(x))
        right = (-3 * b.v_bar(x) + 4 * b.v_bar(x + h) - b.v_bar(x + 2 * h)) / (2 * h)
        left = (3 * b.v_bar(x) - 4 * b.v_bar(x - h) + b.v_bar(x - 2 * h)) / (2 * h)
        assert abs(right - an) <= tol and abs(left - an) <= tol
    for x in b.delta * np.array([0.25, 0.5, 0.75, 1.5, 3.0, 10.0, 100.0]):
        central = (b.v_bar(x + h) - b.v_bar(x - h)) / (2 * h)
        assert abs(central - b.v_bar_prime(x)) <= tol


@settings(max_examples=60, deadline=None)
@given(params)
def test_vbar_prime_continuous_at_special_points(prm):
    b = Boundary(**prm)
    slope_bound = np.sqrt(2 * b.a_b) / b.delta**1.5 + 10.0 / b.eps**2  # |v_bar''| bound (loose)
    for x in _special_points(b):
        jumps = []
        for h in (1e-3, 1e-5, 1e-7, 1e-9):
            hh = h * b.delta
            jumps.append(abs(b.v_bar_prime(x + hh) - b.v_bar_prime(x - hh)))
            assert jumps[-1] <= 2 * hh * slope_bound
        assert jumps[-1] <= 1e-6 * (1.0 + abs(b.v_bar_prime(x)))


def test_max_positive_part_would_not_be_c1():
    """Sanity check of the motivation: max(d, 0) gives a derivative jump at 0."""
    a_b, delta = 0.18, DEFAULT_DELTA
    jump = np.sqrt(2 * a_b) / (2 * np.sqrt(delta))
    assert jump > 1.0  # would be a big jump; ours is continuous:
    assert abs(v_bar_b_prime(1e-12, a_b) - v_bar_b_prime(-1e-12, a_b)) < 1e-6


def test_vbar_limits_and_vectorisation():
    b = Boundary.paper()
    d = np.array([-5.0, 0.0, b.d_switch, 5.0])
    vb = b.v_bar(d)
    assert vb.shape == (4,)
    assert vb[0] == pytest.approx(b.v_c, rel=1e-6)  # deep in contact: v_c
    assert vb[-1] == pytest.approx(v_bar_b(5.0, b.a_b), rel=1e-6)  # far: braking bound
    # eq. (13) printed form (with tanh) equals our convex-combination form
    z = np.tanh((d - b.d_switch) / b.eps)
    vbd = v_bar_b(d, b.a_b)
    np.testing.assert_allclose(vb, (b.v_c + vbd) / 2 - (b.v_c - vbd) / 2 * z, rtol=1e-12, atol=1e-15)
    assert isinstance(b.v_bar(0.1), float) and isinstance(b.v_bar_prime(0.1), float)
    np.testing.assert_allclose(b.v_bar_prime(d), v_bar_prime(d, b.v_c, b.a_b, b.eps, b.delta))
    np.testing.assert_allclose(vb, v_bar(d, b.v_c, b.a_b, b.eps, b.delta))


# --- eq. (11): braking acceleration on a planar 2R arm -------------------------

L1, L2 = 0.6, 0.4


def _fk(q):
    c1, s1 = np.cos(q[0]), np.sin(q[0])
    c12, s12 = np.cos(q[0] + q[1]), np.sin(q[0] + q[1])
    return np.array([L1 * c1 + L2 * c12, L1 * s1 + L2 * s12, 0.0])


def _jac(q):
    s1, c1 = np.sin(q[0]), np.cos(q[0])
    s12, c12 = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
    return np.array([[-L1 * s1 - L2 * s12, -L2 * s12], [L1 * c1 + L2 * c12, L2 * c12], [0.0, 0.0]])


QDD = np.array([2.0, 3.0])
QB = np.array([[-np.pi, np.pi], [-np.pi, np.pi]])
P_MIN, P_MAX = np.array([0.3, -0.2, -0.1]), np.array([0.8, 0.4, 0.1])


def _grid_min(n):
    g = np.linspace(-np.pi, np.pi, n)
    q1, q2 = np.meshgrid(g, g, indexing="ij")
    c1, s1, c12, s12 = np.cos(q1), np.sin(q1), np.cos(q1 + q2), np.sin(q1 + q2)
    x, y = L1 * c1 + L2 * c12, L1 * s1 + L2 * s12
    ok = (x >= P_MIN[0]) & (x <= P_MAX[0]) & (y >= P_MIN[1]) & (y <= P_MAX[1])
    J = np.stack([np.stack([-L1 * s1 - L2 * s12, -L2 * s12], -1), np.stack([L1 * c1 + L2 * c12, L2 * c12], -1)], -2)
    norms = np.linalg.norm(J, ord=2, axis=(-2, -1))
    return float(norms[ok].min() * np.linalg.norm(QDD))


def test_braking_acceleration_matches_grid_and_is_deterministic():
    ref = _grid_min(801)
    a1 = braking_acceleration(_jac, _fk, QDD, P_MIN, P_MAX, QB, n_samples=1500, seed=3)
    a2 = braking_acceleration(_jac, _fk, QDD, P_MIN, P_MAX, QB, n_samples=1500, seed=3)
    assert a1 == a2
    assert a1 <= ref + 1e-9  # local refinement beats (or equals) the grid
    assert a1 == pytest.approx(ref, rel=2e-3)
    a3 = braking_acceleration(_jac, _fk, QDD, P_MIN, P_MAX, QB, n_samples=1500, seed=4)
    assert a3 == pytest.approx(a1, rel=1e-6)  # refinement makes the seed irrelevant here


def test_braking_acceleration_infeasible_box():
    with pytest.raises(ValueError):
        braking_acceleration(_jac, _fk, QDD, [5.0, 5.0, 5.0], [6.0, 6.0, 6.0], QB, n_samples=50)
