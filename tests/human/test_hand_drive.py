"""HandDrive: tracking, force bound, speed limit."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hrc_gym.human import HandCommand, HandDrive, min_jerk

DT = 0.002


def simulate(drive, cmd_fn, p0, v0, T):
    """Point mass under the drive force, semi-implicit Euler; returns t, p, v, F arrays."""
    p, v = np.array(p0, float), np.array(v0, float)
    ts, ps, vs, fs = [], [], [], []
    for k in range(int(round(T / DT))):
        t = k * DT
        f = drive.force(p, v, cmd_fn(t))
        ts.append(t), ps.append(p.copy()), vs.append(v.copy()), fs.append(f)
        v = v + DT * f / drive.m_h
        p = p + DT * v
    return np.array(ts), np.array(ps), np.array(vs), np.array(fs)


def test_defaults():
    d = HandDrive()
    assert (d.m_h, d.kp, d.kd, d.f_max, d.v_max) == (5.6, 400.0, 40.0, 150.0, 2.0)
    assert d.kd == pytest.approx(2 * np.sqrt(d.kp))  # critically damped


def test_tracks_min_jerk_reach():
    drive = HandDrive()
    p0, p1 = np.array([0.3, 0.2, 0.5]), np.array([0.7, -0.1, 0.8])
    T = 0.6  # peak speed 1.875*0.583/0.6 = 1.82 m/s, close to v_max

    def cmd(t):
        p, v, a = min_jerk(p0, p1, T, t - 0.1)
        return HandCommand(p=p, v=v, a=a)

    ts, ps, vs, fs = simulate(drive, cmd, p0, np.zeros(3), 1.2)
    ref = np.array([cmd(t).p for t in ts])
    err = np.linalg.norm(ps - ref, axis=1)
    assert err.max() < 2e-3
    assert err[-1] < 2e-4
    peak = 1.875 * np.linalg.norm(p1 - p0) / T
    assert np.linalg.norm(vs, axis=1).max() == pytest.approx(peak, rel=0.02)


def test_feedforward_only_when_on_track():
    drive = HandDrive()
    cmd = HandCommand(p=[1.0, 2.0, 3.0], v=[0.1, 0.0, 0.0], a=[0.0, 0.0, 2.0])
    f = drive.force(cmd.p, cmd.v, cmd)
    np.testing.assert_allclose(f, [0.0, 0.0, 5.6 * 2.0])


def test_pd_terms_signs():
    drive = HandDrive()
    cmd = HandCommand.hold([0.0, 0.0, 0.0])
    f = drive.force([0.01, 0.0, 0.0], [0.0, 0.1, 0.0], cmd)
    np.testing.assert_allclose(f, 5.6 * np.array([-400 * 0.01, -40 * 0.1, 0.0]))


vec = st.lists(st.floats(-10, 10, allow_nan=False), min_size=3, max_size=3)


@settings(max_examples=200, deadline=None)
@given(p=vec, v=vec, pd=vec, vd=vec, ad=vec)
def test_force_bounded_and_never_speeds_up_past_limit(p, v, pd, vd, ad):
    drive = HandDrive()
    f = drive.force(p, v, HandCommand(p=pd, v=vd, a=ad))
    assert f.shape == (3,)
    assert np.linalg.norm(f) <= drive.f_max * (1 + 1e-12)
    if np.linalg.norm(v) >= drive.v_max:
        assert f @ np.asarray(v) <= 1e-9


def test_speed_limited_under_far_step():
    drive = HandDrive()
    target = HandCommand.hold([10.0, 0.0, 0.0])
    ts, ps, vs, fs = simulate(drive, lambda t: target, np.zeros(3), np.zeros(3), 2.0)
    speed = np.linalg.norm(vs, axis=1)
    assert speed.max() <= drive.v_max + 1e-3
    assert speed.max() > 0.99 * drive.v_max  # the limit, not sluggishness, caps the speed
    assert np.linalg.norm(fs, axis=1).max() <= drive.f_max + 1e-9
    assert np.linalg.norm(fs[0]) == pytest.approx(drive.f_max)  # saturated push at start


def test_overspeed_is_brought_back():
    drive = HandDrive()
    target = HandCommand.hold([10.0, 0.0, 0.0])
    ts, ps, vs, fs = simulate(drive, lambda t: target, np.zeros(3), [3.0, 0.0, 0.0], 0.3)
    speed = np.linalg.norm(vs, axis=1)
    assert np.all(np.diff(speed[: int(0.1 / DT)]) < 0)  # decelerates despite the far target
    assert speed[-1] <= drive.v_max + 1e-3


@pytest.mark.parametrize("kw", [dict(m_h=0.0), dict(f_max=-1.0), dict(v_max=np.nan), dict(kp="x")])
def test_invalid_params(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        HandDrive(**kw)


def test_bad_state_shape():
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        HandDrive().force(np.zeros(2), np.zeros(3), HandCommand.hold(np.zeros(3)))
