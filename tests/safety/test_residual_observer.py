"""ResidualObserver: the correction's formula, its resets, and its premise in the physics."""
import gymnasium as gym
import numpy as np
import pytest

import hrc_gym  # noqa: F401
from hrc_gym.control.unified import UnifiedTaskController
from hrc_gym.safety.barrier import Rows
from hrc_gym.safety.residual_observer import ResidualObserver

DT, LAM = 0.01, 10.0


def _rows(h, A, a):
    """Continuous rows for ``h`` plus one sampled ``@end`` row (which is never corrected)."""
    A = np.vstack([A, np.ones((1, A.shape[1]))])
    a = np.append(a, 7.0)
    labels = tuple(f"r{i}" for i in range(h.size)) + ("r0@end",)
    return Rows(A=A, a=a, labels=labels, info={"h": np.asarray(h, float)})


def test_correction_is_the_clipped_negative_residual():
    rng = np.random.default_rng(0)
    obs = ResidualObserver(DT, LAM, r_max=1.0)
    h0, A0, a0 = np.array([0.1, 0.2, 0.3]), rng.normal(size=(3, 6)), rng.normal(size=3)
    first = obs.correct(_rows(h0, A0, a0))
    np.testing.assert_array_equal(first.info["residual"], 0.0)  # no prediction yet
    tau = rng.normal(size=6)
    obs.predict(tau)
    h_pred = h0 + DT * (A0 @ tau + a0 - LAM * h0)
    r = np.array([-0.5, 0.3, -5.0])  # m/s²: short, ahead, a jump beyond r_max
    rows = _rows(h_pred + DT * r, A0, a0)
    out = obs.correct(rows)
    np.testing.assert_allclose(out.info["residual"], r, atol=1e-12)
    np.testing.assert_allclose(out.a[:3] - rows.a[:3], [-0.5, 0.0, -1.0], atol=1e-12)
    assert out.a[3] == rows.a[3]  # the sampled row predicts its own end state
    np.testing.assert_array_equal(out.A, rows.A)
    assert out.labels == rows.labels


def test_the_prediction_is_of_the_uncorrected_rows():
    # a corrected step predicts with the model's own a: the residual measures the model, not the margin
    obs = ResidualObserver(DT, LAM)
    h, A, a = np.array([0.0]), np.zeros((1, 6)), np.array([0.0])
    obs.correct(_rows(h, A, a))
    obs.predict(np.zeros(6))
    obs.correct(_rows(h - 0.004, A, a))  # r = -0.4: corrected
    obs.predict(np.zeros(6))
    out = obs.correct(_rows((h - 0.004) * (1 - LAM * DT), A, a))  # exactly what the model predicted
    np.testing.assert_allclose(out.info["residual"], 0.0, atol=1e-12)


def test_reset_shape_change_and_r_max_zero():
    obs = ResidualObserver(DT, LAM, r_max=0.0)
    h, A, a = np.array([0.1, 0.1]), np.zeros((2, 6)), np.zeros(2)
    obs.correct(_rows(h, A, a))
    obs.predict(np.zeros(6))
    out = obs.correct(_rows(h * (1 - LAM * DT) - 0.01, A, a))  # 1 m/s² short
    np.testing.assert_allclose(out.info["residual"], -1.0, atol=1e-12)
    assert np.array_equal(out.a, _rows(h, A, a).a)  # measured, not applied
    obs.predict(np.zeros(6))
    obs.reset()
    assert not obs.correct(_rows(h - 0.05, A, a)).info["residual"].any()
    obs.predict(np.zeros(6))
    assert not obs.correct(_rows(np.zeros(3), np.zeros((3, 6)), np.zeros(3))).info["residual"].any()  # other pairs


def test_bad_arguments():
    with pytest.raises(ValueError, match="sample_time"):
        ResidualObserver(0.0, LAM)
    with pytest.raises(ValueError, match="r_max"):
        ResidualObserver(DT, LAM, r_max=-1.0)
    with pytest.raises(ValueError, match="residual_max"):
        gym.make("hrc_gym/Track-v0", safety_filter="tvzcbf", filter_kwargs={"residual_max": float("nan")})


def _shortfalls(residual_max):
    """PickPlace-v0 under TV-ZCBF against a random 1.6 m/s hand: after every ``optimal`` step,
    the worst near-boundary row's true ``ḣ`` shortfall against ``-λ h``: uncorrected ``r_{k+1}``
    and corrected ``r_{k+1} - c_k`` (the base-fixed shoulder's rows, which no torque changes,
    left out)."""
    ctrl = UnifiedTaskController()
    env = gym.make("hrc_gym/PickPlace-v0", safety_filter="tvzcbf",
                   filter_kwargs={"controller": ctrl, "residual_max": residual_max},
                   human=("random_reach", {"max_speed": 1.6}))
    _, info = env.reset(seed=2)
    movable = np.array([c != "shoulder" for c in env.unwrapped.capsule_names])
    raw, cor, prev, dropped = [], [], None, 0
    for _ in range(1500):
        status = info.get("filter_status")
        _, _, term, trunc, info = env.step(ctrl(info))
        h, r = info["barrier_h"], info["barrier_residual"]
        dropped += info["filter_residual_dropped"]
        if prev is not None and status == "optimal":
            near = (prev[0] < 0.05) & movable
            if near.any():
                raw.append(r[near].min())
                cor.append((r[near] - prev[1][near]).min())
        prev = (h.copy(), np.maximum(np.minimum(r, 0.0), -1.0))
        if term or trunc:
            break
    env.close()
    return np.array(raw), np.array(cor), dropped


def test_the_residual_changes_slowly_in_the_physics():
    # the observer's premise: the held-torque prediction's error is nearly the same from one step
    # to the next (the hand's acceleration and the robot's drift change smoothly), so the last
    # step's residual predicts this step's. Measured: steps whose true ḣ falls short of -λ h by
    # more than 0.01 m/s², 27% -> 7% (what is left: jumps, e.g. a contact starting)
    raw, cor, dropped = _shortfalls(0.0)
    assert raw.size > 100
    short_raw, short_cor = np.mean(raw < -0.01), np.mean(cor < -0.01)
    assert short_raw > 0.15  # the uncorrected rows fall short, step after step
    assert short_cor < short_raw / 3
    assert dropped == 0  # with the correction off there is nothing to drop


def test_with_a_noisy_tracker_only_the_robot_part_is_measured():
    # 5 mm of position noise: the whole miss would be mostly noise (median max |r| 0.36 m/s²,
    # measured); the robot's part, h at the hand the last step predicted, is not (0.002)
    from hrc_gym.wrappers import HumanTracker

    ctrl = UnifiedTaskController()
    env = gym.make("hrc_gym/Approach-v0", safety_filter="tvzcbf",
                   filter_kwargs={"controller": ctrl, "tracker": HumanTracker(position_noise=0.005, compensate=False)})
    _, info = env.reset(seed=0)
    movable = np.array([c != "shoulder" for c in env.unwrapped.capsule_names])
    worst = []
    for k in range(200):
        _, _, _, _, info = env.step(ctrl(info))
        if k >= 2:
            worst.append(np.abs(info["barrier_residual"][movable]).max())
    env.close()
    assert np.median(worst) < 0.05


def test_h_at_is_terms_h_and_keeps_the_set_state():
    env = gym.make("hrc_gym/HandGuide-v0", safety_filter="tvzcbf")
    _, info = env.reset(seed=0)
    f = env
    while not hasattr(f, "set"):
        f = f.env
    from hrc_gym.safety.context import SafetyContext

    s = f.robot.compute(info["q"], info["qd"], info.get("q_fingers"), info.get("qd_fingers"), info.get("payload", 0.0))
    ctx = SafetyContext.build(s, info["F_h"], info["T_h"], f.tracker.observe(info))
    f.set.holding, f.set._suspended = False, True  # a held-EE lag the evaluation must not end
    h = f.set.h_at(ctx)
    assert f.set._suspended
    np.testing.assert_array_equal(h, f.set.terms(ctx)[0])
    env.close()
