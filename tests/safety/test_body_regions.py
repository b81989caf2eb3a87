"""Tests of the body-region table (paper Table I, ISO/TS 15066 Tables A.2/A.3)."""

import numpy as np
import pytest

from hrc_gym.errors import HrcGymError, UnknownNameError
from hrc_gym.safety import BODY_REGIONS, BodyRegion, Boundary, get_region, v_bar_b_exact


def test_paper_hand_matches_table_1():
    for key in ("paper_hand", "hand"):
        r = get_region(key)
        assert (r.F_c, r.k, r.m_h) == (140.0, 75000.0, 5.6)
        assert "Table I" in r.source
    b = Boundary.from_region(get_region("hand"))
    assert b == Boundary.paper()


@pytest.mark.parametrize(
    "key, F_c, k, m_h",
    [
        ("hand_finger", 140, 75e3, 0.6),
        ("lower_arm_wrist", 160, 40e3, 2.0),
        ("upper_arm_elbow", 150, 30e3, 3.0),
        ("chest", 140, 25e3, 40.0),
        ("abdomen", 110, 10e3, 40.0),
        ("skull_forehead", 130, 150e3, 4.4),
        ("thigh_knee", 220, 50e3, 75.0),
    ],
)
def test_iso_lookups(key, F_c, k, m_h):
    r = get_region(key)
    assert r.name == key
    assert (r.F_c, r.k, r.m_h) == (F_c, k, m_h)
    assert "ISO/TS 15066" in r.source and "A.2" in r.source and "A.3" in r.source


def test_unknown_name_lists_choices():
    with pytest.raises(UnknownNameError) as info:
        get_region("elbow_pit")
    msg = str(info.value)
    assert "'elbow_pit'" in msg
    for key in BODY_REGIONS:
        assert key in msg
    assert isinstance(info.value, KeyError) and isinstance(info.value, HrcGymError)
    assert not msg.startswith('"')  # plain message, not KeyError's repr


def test_all_values_positive_and_boundaries_work():
    assert len(BODY_REGIONS) >= 14
    for key, r in BODY_REGIONS.items():
        assert isinstance(r, BodyRegion) and r.name == key
        assert r.F_c > 0 and r.k > 0 and r.m_h > 0 and r.source
        b = Boundary.from_region(r)
        assert b.v_c < 0 and b.d_switch > 0 and b.E_max > 0
        d = np.linspace(-0.5, 2.0, 101)
        assert np.all(np.isfinite(b.v_bar(d))) and np.all(np.isfinite(b.v_bar_prime(d)))
        assert np.all(b.v_bar(d) >= np.minimum(b.v_c, v_bar_b_exact(d, b.a_b)) - 1e-12)
        assert np.all(b.v_bar(d[d <= 0]) >= b.v_c - 1e-12)  # in contact: v_c-limited


def test_region_rejects_nonpositive():
    with pytest.raises(ValueError):
        BodyRegion("bad", 0.0, 1.0, 1.0, "test")
