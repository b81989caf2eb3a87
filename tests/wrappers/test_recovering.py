"""``filter_status == "recovering"``: a step solved from a state already outside the filter's
own safe set is never called ``optimal`` (a newcomer's case: a latency-inflated hand sphere
crosses into the steep in-contact boundary of a light region within one 10 ms step)."""
import collections

import gymnasium as gym
import numpy as np

import hrc_gym  # noqa: F401
from hrc_gym.control import UnifiedTaskController
from hrc_gym.metrics import EpisodeRecorder, episode_metrics
from hrc_gym.wrappers.safety_filter import RECOVER_TOL
from hrc_gym.wrappers.tracker import HumanTracker


def test_no_robot_caused_violation_is_called_optimal_under_latency():
    ctrl = UnifiedTaskController()
    # the reviewer's case: 5 steps of latency, compensated (the tracker's default until this
    # version; uncompensated the state stays in the set here)
    env = gym.make("hrc_gym/Track-v0", safety_filter="tvzcbf",
                   filter_kwargs={"controller": ctrl, "tracker": HumanTracker(latency_steps=5, compensate=True)},
                   human=("approach", {"link": "forearm", "speed": 0.4, "stop_distance": None}),
                   body_region="hand_finger")
    _, info = env.reset(seed=2)
    statuses, rec = collections.Counter(), EpisodeRecorder({"dt": 0.01})
    for _ in range(300):
        _, _, term, _, info = env.step(ctrl(info))
        statuses[info["filter_status"]] += 1
        rec.add(info, 0.0)
        if info["filter_status"] == "optimal":
            assert info["cost_robot"] == 0.0, "a robot-caused violation in a step called optimal"
            assert np.min(info["barrier_h"]) >= -RECOVER_TOL
        if info["filter_status"] == "recovering":
            assert np.min(info["barrier_h"]) < -RECOVER_TOL
        if term:
            break
    assert statuses["recovering"] > 0  # the case does leave the safe set (measured: 54 of 400 steps)
    m = episode_metrics(rec.record())
    assert m["unflagged_robot_steps"] == 0.0 and m["recovering_steps"] == statuses["recovering"]
