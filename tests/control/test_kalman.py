import numpy as np
import pytest

from hrc_gym.control.kalman import ForceKalman


def test_tracks_force_and_its_rate_on_a_noisy_ramp():
    dt = 0.01
    kf = ForceKalman(dt)
    rng = np.random.default_rng(0)
    rate = np.array([20.0, -10.0, 5.0])  # N/s
    rates = []
    for k in range(400):
        F_true = rate * k * dt
        F, dF = kf.update(F_true + rng.normal(0, 0.5, 3))
        rates.append(dF)
    np.testing.assert_allclose(F, F_true, atol=0.6)
    rates = np.array(rates[200:])
    np.testing.assert_allclose(rates.mean(axis=0), rate, atol=1.0)  # unbiased
    assert rates.std(axis=0).max() < 5.0


def test_follows_a_force_step_within_a_few_steps():
    kf = ForceKalman(0.01)
    out = [kf.update(np.full(3, 10.0 if k >= 10 else 0.0))[0][0] for k in range(40)]
    assert np.argmax(np.array(out) > 9.0) - 10 <= 4


def test_bad_parameters():
    with pytest.raises(ValueError):
        ForceKalman(0.0)
