"""The row boundary beyond the paper: per-row effective mass, contact types, penetration bound."""
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from hrc_gym.errors import UnknownNameError
from hrc_gym.safety import Boundary
from hrc_gym.safety.body_regions import BODY_REGIONS, get_region
from hrc_gym.safety.contact_boundary import RHO, RowBoundary

PAPER = Boundary.paper()
REGIONS = sorted(BODY_REGIONS)
d_any = st.floats(-0.01, 0.5, allow_nan=False)
m_any = st.floats(0.2, 200.0, allow_nan=False)


def _rb(region="hand", **kw):
    return RowBoundary.from_region(get_region(region), **kw)


def test_paper_mode_reproduces_eq13_outside_contact_and_the_paper_inside_without_the_bound():
    d = np.linspace(0.0, 0.5, 101)
    np.testing.assert_allclose(_rb(effective_mass="paper").v_bar(d), PAPER.v_bar(d), rtol=0, atol=1e-15)
    d_in = np.linspace(-0.01, 0.0, 51)
    paper_inside = _rb(effective_mass="paper", contact_margin=None)
    np.testing.assert_allclose(paper_inside.v_bar(d_in), PAPER.v_bar(d_in), rtol=0, atol=1e-15)
    assert _rb(effective_mass="paper").v_c() == pytest.approx(PAPER.v_c, rel=1e-12)


@pytest.mark.parametrize("region", REGIONS)
def test_contact_types_imply_their_force_limit_and_effective_mass(region):
    r = get_region(region)
    m_r = 30.0
    t = _rb(region, contact_type="transient")
    q = _rb(region, contact_type="quasi_static")
    # transient: F_transient with the two-body mass; quasi-static: F_c with m_e = m_r (m_h -> inf)
    m_tilde = 0.5 * (m_r + 15.4 + np.sqrt((m_r - 15.4) ** 2 + 1.0))
    assert t.v_c(m_r) == pytest.approx(-r.F_transient / np.sqrt(r.k / (1 / r.m_h + 1 / m_tilde)), rel=1e-12)
    assert q.v_c(m_r) == pytest.approx(-r.F_c / np.sqrt(m_tilde * r.k), rel=1e-12)
    assert t.F_lim == r.F_transient and q.F_lim == r.F_c
    assert q.delta_max == t.delta_max == pytest.approx(0.8 * r.F_c / r.k)


def test_paper_hand_is_transient_with_the_quasi_static_force():
    hand = get_region("hand")
    assert hand.F_c == hand.F_transient == 140.0  # the paper's choice: 2x below Table A.2's transient
    assert get_region("hand_finger").F_transient == 2 * get_region("hand_finger").F_c  # Table A.2
    assert get_region("face").F_transient == get_region("face").F_c  # head: no transient allowance


def test_bad_options_name_the_argument():
    with pytest.raises(UnknownNameError, match="contact_type"):
        _rb(contact_type="clamped")
    with pytest.raises(UnknownNameError, match="effective_mass"):
        _rb(effective_mass="rigid")
    with pytest.raises(ValueError, match="contact_margin"):
        _rb(contact_margin=1.5)


@settings(max_examples=300, deadline=None)
@given(d=d_any, m_r=m_any, region=st.sampled_from(REGIONS), ct=st.sampled_from(["transient", "quasi_static"]))
def test_never_more_permissive_than_the_safe_reference(d, m_r, region, ct):
    """Per row, floored mass, penetration bound: v̄ >= min(v̄_c,i, v̄_b0(d)) (eq. 13's guarantee
    with the row's own v̄_c,i), v̄_c,i never more permissive than the paper-mass v̄_c, v̄ >= the
    unbounded continuation, and for d >= 0 the bound changes nothing. (v̄ itself is not monotone
    in v̄_c: eq. 13's tanh switch moves with v̄_c², so far from the human a stricter v̄_c can
    leave v̄ up to 6 mm/s below the paper-mass v̄, still above min(v̄_c,i, v̄_b0).)"""
    rb = _rb(region, contact_type=ct)
    per_row = rb.v_bar(d, m_r)
    v_c = rb.v_c(m_r)
    assert v_c >= _rb(region, contact_type=ct, effective_mass="paper").v_c() - 1e-12
    assert per_row >= min(v_c, -np.sqrt(2 * 0.18 * max(d, 0.0))) - 1e-12
    unbounded = _rb(region, contact_type=ct, contact_margin=None).v_bar(d, m_r)
    assert per_row >= unbounded - 1e-12
    if d >= 0:
        assert per_row == unbounded


@settings(max_examples=200, deadline=None)
@given(u=st.floats(0.0, 3.0), m_r=m_any, region=st.sampled_from(REGIONS))
def test_penetration_is_bounded(u, m_r, region):
    """At δ = δ_max the boundary asks v >= 0, deeper a retreat (v̄ > 0, at most v_ret)."""
    rb = _rb(region)
    vb = rb.v_bar(-u * rb.delta_max, m_r)
    if u < 1.0:
        assert vb < 0.0
    elif u == 1.0:
        assert vb == pytest.approx(0.0, abs=1e-15)
    else:
        assert 0.0 < vb <= rb.v_retreat


@settings(max_examples=200, deadline=None)
@given(d=st.floats(-0.004, 0.3), m_r=m_any, region=st.sampled_from(REGIONS), ct=st.sampled_from(["transient", "quasi_static"]))
def test_derivatives_match_finite_differences(d, m_r, region, ct):
    rb = _rb(region, contact_type=ct)
    # away from the points where a second derivative jumps (s(d) at 0 and δ, φ at 0 and -δ_max)
    assume(min(abs(d), abs(d - PAPER.delta), abs(d + rb.delta_max)) > 1e-6)
    w = 1.0 / m_r
    _, vd, vw = rb.v_bar_all(d, m_r)
    h_d, h_w = 1e-8, 1e-7 * w

    def f(dd, ww):
        return rb.v_bar_all(dd, 1.0 / ww)[0]

    fd_d = (f(d + h_d, w) - f(d - h_d, w)) / (2 * h_d)
    fd_w = (f(d, w + h_w) - f(d, w - h_w)) / (2 * h_w)
    scale_d = abs(rb.v_c(m_r)) / rb.delta_max
    assert vd == pytest.approx(fd_d, rel=1e-5, abs=1e-6 * scale_d)
    assert vw == pytest.approx(fd_w, rel=1e-5, abs=1e-6)


@pytest.mark.parametrize("region", REGIONS)
@pytest.mark.parametrize("m_r", [0.8, 15.4, 49.0, np.inf])
def test_c1_at_contact_and_at_delta_max(region, m_r):
    rb = _rb(region)
    curvature = abs(rb.v_c(m_r)) / (rb.delta_max**2 * RHO**3)  # |d²v̄/dd²| scale near δ_max
    for x0 in (0.0, -rb.delta_max):
        for e in (1e-9, 1e-10):
            lo, hi = rb.v_bar_all(x0 - e, m_r), rb.v_bar_all(x0 + e, m_r)
            assert lo[0] == pytest.approx(hi[0], abs=3 * e * (1 + abs(rb.v_bar_all(x0, m_r)[1])))
            assert lo[1] == pytest.approx(hi[1], rel=1e-4, abs=4 * e * curvature)  # no jump of v̄


def test_the_floor_keeps_light_links_at_the_paper_mass_and_heavy_links_per_row():
    rb = _rb()
    paper = PAPER.v_c
    assert rb.v_c(1.5) == pytest.approx(paper, rel=1e-3)  # a light link: the paper's m_r
    m_e = 1 / (1 / 5.6 + 1 / 49.0)
    assert rb.v_c(49.0) == pytest.approx(-140 / np.sqrt(m_e * 75000), rel=1e-3)  # heavy: its own
    assert rb.v_c(np.inf) == pytest.approx(-140 / np.sqrt(5.6 * 75000), rel=1e-12)  # m_e -> m_h
