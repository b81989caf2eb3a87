import numpy as np
import pytest

from hrc_gym.wrappers import HumanTracker


def _info(k):
    return {"hand_pos": np.array([k, 0.0, 0.0]), "hand_vel": np.array([1.0, 0, 0]), "hand_acc": np.zeros(3)}


def test_ideal_tracker_reports_the_truth():
    tr = HumanTracker()
    s = tr.observe(_info(3))
    np.testing.assert_array_equal(s.p, [[3.0, 0, 0]])
    assert s.r[0] == 0.05


def test_latency_delays_by_whole_steps():
    tr = HumanTracker(latency_steps=3)
    seen = [tr.observe(_info(k)).p[0, 0] for k in range(8)]
    assert seen == [0, 0, 0, 0, 1, 2, 3, 4]


def test_noise_is_seeded_and_has_the_given_scale():
    a = [HumanTracker(position_noise=0.01, seed=4).observe(_info(0)).p for _ in range(2)]
    np.testing.assert_array_equal(a[0], a[1])
    tr = HumanTracker(position_noise=0.01, seed=5)
    samples = np.array([tr.observe(_info(0)).p[0] for _ in range(4000)])
    assert 0.009 < samples.std() < 0.011
    assert HumanTracker(radius_margin=0.02).observe(_info(0)).r[0] == pytest.approx(0.07)


def test_bad_options():
    with pytest.raises(ValueError, match="latency_steps"):
        HumanTracker(latency_steps=-1)
    with pytest.raises(ValueError, match="position_noise"):
        HumanTracker(position_noise=np.nan)
