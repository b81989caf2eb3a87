"""The three filters in simulation, with the unified task controller as nominal (eq. 30).

Scene: the EE sweeps 0.5 m along y in 1 s (peak 0.94 m/s) through a stopped hand.
"""
import gymnasium as gym
import numpy as np
import pytest

import hrc_gym  # noqa: F401
from hrc_gym.control.trajectory import Waypoint, WaypointTrajectory
from hrc_gym.control.unified import UnifiedTaskController
from hrc_gym.envs.track import HOME_EE

F_C = 140.0
H_TOL = 1e-3  # m/s: min h over the episode must stay above -H_TOL


def _sweep(filter_name, hand, steps=300, hand_start=(0.45, 0.15, 0.40), **filter_kwargs):
    a, b = HOME_EE + [0, -0.25, 0], HOME_EE + [0, 0.25, 0]
    traj = WaypointTrajectory([Waypoint(0.0, a), Waypoint(0.5, a), Waypoint(1.5, b), Waypoint(3.0, b)])
    ctrl = UnifiedTaskController()
    env = gym.make(
        "hrc_gym/Track-v0",
        safety_filter=filter_name,
        filter_kwargs={"controller": ctrl, **filter_kwargs},
        trajectory=traj,
        human=hand,
        hand_start=list(hand_start),
        hand_start_noise=0.0,
        reset_noise_scale=0.0,
    )
    _, info = env.reset(seed=0)
    infos = []
    for _ in range(steps):
        _, _, term, trunc, info = env.step(ctrl(info))
        infos.append(info)
        assert not term
    env.close()
    return infos


STOPPED_HAND = ("still", {"position": [0.45, 0.15, 0.40]})


@pytest.fixture(scope="module")
def method_one():
    return _sweep("none", STOPPED_HAND)


@pytest.fixture(scope="module")
def proposed():
    return _sweep("tvzcbf", STOPPED_HAND)


def test_method_one_hits_the_hand_above_F_c(method_one):
    assert max(i["contact_force"] for i in method_one) > F_C
    assert sum(i["cost"] for i in method_one) > 0


def test_tvzcbf_keeps_h_nonnegative_and_force_under_F_c(proposed):
    h_min = min(i["barrier_h"][i["barrier_d"] >= 0].min() for i in proposed)
    assert h_min > -H_TOL
    # Inside contact v̄ rises from v̄_c to 0 within δ_max ~ 1.5 mm, less than one 10 ms step at
    # |v̄_c|: the zero-order hold leaves h at up to -2.4 mm/s on the step that enters contact,
    # within the monitor's hold tolerance (SafetyMonitor.v_tol = 0.01 m/s).
    assert min(i["barrier_h"].min() for i in proposed) > -0.01
    assert max(i["contact_force"] for i in proposed) < F_C
    assert all(i["filter_status"] == "optimal" for i in proposed)
    assert sum(i["cost"] for i in proposed) == 0  # ground-truth monitor agrees
    # and it still reaches the hand: physical contact is allowed at a safe speed
    assert max(i["contact_force"] for i in proposed) > 0


def test_ssm_stops_the_ee_whenever_d_below_0_2():
    # the hand stands 0.45 m down the sweep (SSM slows the EE as it nears), then walks in to
    # 5 cm of the gripper: below 0.2 m the EE must be stopped
    hand = ("approach", {"link": "gripper", "speed": 0.15, "start_time": 1.2, "stop_distance": 0.05})
    infos = _sweep("ssm", hand, hand_start=(0.45, 0.55, 0.40))
    d = np.array([i["barrier_d"][0] for i in infos])
    speed = np.array([np.linalg.norm(i["ee_vel"]) for i in infos])
    assert (d < 0.2).any() and (d > 0.25).any()
    assert speed[d < 0.2].max() < 0.01
    assert speed.max() > 0.2  # it did move fast while far


def test_too_fast_hand_is_flagged_not_crashed():
    """A hand thrown at the waiting gripper at 2 m/s, along the line through the EE: Assumption 1
    fails (measured: 5 relaxed steps; the robot escapes, the hand passes 12 cm away). At 10 cm
    above that line (passing 6 cm from the links, min h 0.02 m/s) its 10 relaxed steps were all
    the base-fixed shoulder's rows (``Rows.controllable``): now every step is ``optimal``."""
    infos = _sweep(
        "tvzcbf",
        ("pass_by", {"start": [0.45, 0.25, 0.30], "end": [0.45, -0.6, 0.30], "speed": 2.0}),
        steps=150,
        hand_start=(0.45, 0.25, 0.30),
    )
    statuses = {i["filter_status"] for i in infos}
    assert "relaxed" in statuses
    for i in infos:
        assert np.all(np.isfinite(i["tau"]))
        assert np.all(np.abs(i["tau"]) <= np.array([150, 150, 150, 28, 28, 28]) + 1e-6)
        if i["filter_status"] == "relaxed":
            assert i["filter_slack"] > 0 and i["filter_message"]
