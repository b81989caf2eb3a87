"""SafetyFilter's contract with its nominal torque: method I clips and nothing else; TV-ZCBF
and SSM clip first, then filter, and pass the clipped nominal bit-unchanged when no row is
active; info is a copy and timing is opt-in; conflicting or wrong arguments are errors."""
import gymnasium as gym
import numpy as np

from hrc_gym.safety.hard_set import HardRows
import pytest

import hrc_gym  # noqa: F401
from hrc_gym.control import UnifiedTaskController
from hrc_gym.envs import TrackEnv
from hrc_gym.wrappers import HumanTracker, NoFilter, SSMFilter, TVZCBFFilter

TAU_MAX = np.array([150.0, 150.0, 150.0, 28.0, 28.0, 28.0])
FAR = {"human": ("still", {"position": [0.9, 0.6, 0.5]}), "hand_start": [0.9, 0.6, 0.5]}
NOMINALS = [
    [0, 0, 0, 0, 0, 40],  # the issue's: "task" turned it into (-150, -150, 150, 18.6, -16.2, 28)
    [100, 100, 100, 30, 30, 30],
    [-400, 0.5, 0, -1e3, 0, 1],
    [1, -2, 3, -4, 5, -6],
]


@pytest.mark.parametrize("objective", ["auto", "task", "joint"])
def test_method_one_clips_each_joint_and_nothing_else(objective):
    env = NoFilter(TrackEnv(**FAR), objective=objective)
    env.reset(seed=0)
    rng = np.random.default_rng(1)
    for nominal in NOMINALS + list(rng.uniform(-2, 2, (20, 6)) * TAU_MAX):
        nominal = np.array(nominal, dtype=float)
        _, _, _, _, info = env.step(nominal)
        np.testing.assert_array_equal(info["tau"], np.clip(nominal, -TAU_MAX, TAU_MAX))
        assert info["filter_status"] == "optimal" and info["filter_stage"] == "hint"
        assert info["filter_active"] == ()


def test_method_one_with_the_controller_is_its_eq33_optimum():
    ctrl = UnifiedTaskController()
    env = gym.make("hrc_gym/Track-v0", safety_filter="none", filter_kwargs={"controller": ctrl},
                   human=("approach", {"link": "wrist_2", "speed": 0.6}))
    _, info = env.reset(seed=0)
    for _ in range(60):
        tau = ctrl(info)
        _, _, _, _, info = env.step(tau)
        assert info["filter_objective"] == "paper"
        np.testing.assert_array_equal(info["tau"], tau)
        np.testing.assert_array_equal(env.unwrapped.data.ctrl[:6], tau)  # what reached the robot


@pytest.mark.parametrize("cls", [TVZCBFFilter, SSMFilter])
@pytest.mark.parametrize("tau6", [40.0, -1e4, 28.5])
def test_filters_clip_first_and_pass_the_clipped_nominal_when_no_row_is_active(cls, tau6):
    # Gravity plus a little on joints 1-5 and a wrist-3 torque beyond its 28 N m limit: the
    # clipped wrist torque spins the tool about its axis, which moves no capsule end and not
    # the TCP, so no safety row becomes active and the clipped nominal must pass bit-unchanged.
    # The hard rows are off here: 28 N m on wrist 3 would reach its speed limit within a step.
    env = cls(TrackEnv(**FAR), hard_rows=HardRows.off())
    env.reset(seed=0)
    gravity = env.unwrapped.data.qfrc_bias[env.unwrapped.ix.arm_qvel].copy()  # at rest: G(q)
    nominal = gravity + np.array([0.3, -0.2, 0.1, 0.05, -0.05, 0.0])
    nominal[5] = tau6
    for _ in range(3):
        _, _, _, _, info = env.step(nominal)
        assert info["filter_active"] == () and info["filter_status"] == "optimal"
        np.testing.assert_array_equal(info["tau"], np.clip(nominal, -TAU_MAX, TAU_MAX))  # bit-unchanged
        assert abs(info["tau"][5]) == 28.0


@pytest.mark.parametrize("cls", [TVZCBFFilter, SSMFilter])
def test_a_filtered_torque_from_an_out_of_box_nominal_stays_in_the_box(cls):
    env = cls(TrackEnv(human=("approach", {"link": "gripper", "speed": 0.4})))
    env.reset(seed=0)
    rng = np.random.default_rng(2)
    for _ in range(40):
        _, _, _, _, info = env.step(rng.uniform(-3, 3, 6) * TAU_MAX)
        assert np.all(np.abs(info["tau"]) <= TAU_MAX) and info["filter_status"] in ("optimal", "relaxed", "fallback")


def test_info_is_a_copy_and_timing_is_opt_in():
    env = TVZCBFFilter(TrackEnv())
    env.reset(seed=0)
    nominal = np.zeros(6)
    _, _, _, _, info = env.step(nominal)
    assert info["tau_nominal"] is not nominal
    nominal[0] = 99.0
    assert info["tau_nominal"][0] == 0.0
    assert not any(k.startswith("filter_time") or k == "filter_solve_time" for k in info)
    timed = TVZCBFFilter(TrackEnv(), record_timing=True)
    timed.reset(seed=0)
    _, _, _, _, info = timed.step(np.zeros(6))
    for k in ("filter_time", "filter_time_model", "filter_time_rows", "filter_time_solve", "filter_solve_time"):
        assert info[k] >= 0.0
    assert info["filter_time"] > 0.0
    with pytest.raises(ValueError, match="record_timing must be a bool"):
        TVZCBFFilter(TrackEnv(), record_timing="yes")


def test_controller_of_the_wrong_type():
    with pytest.raises(ValueError, match="controller must be a UnifiedTaskController, got object"):
        gym.make("hrc_gym/Track-v0", safety_filter="tvzcbf", filter_kwargs={"controller": object()})
    with pytest.raises(ValueError, match="action_scale='normalized'"):
        TVZCBFFilter(TrackEnv(action_scale="normalized"), controller=UnifiedTaskController())


def test_body_region_conflicts_are_errors():
    with pytest.raises(ValueError, match="body_region='hand' of the filter differs from the env's body region 'chest'"):
        gym.make("hrc_gym/Track-v0", body_region="chest", safety_filter="tvzcbf",
                 filter_kwargs={"body_region": "hand"})
    with pytest.raises(ValueError, match="differs from the env's body region 'hand'"):
        TVZCBFFilter(TrackEnv(), body_region="face")
    env = gym.make("hrc_gym/Track-v0", body_region="chest", safety_filter="tvzcbf")
    f = env.env.env.env  # TimeLimit > OrderEnforcing > PassiveEnvChecker > the filter
    assert isinstance(f, TVZCBFFilter) and f.boundary.F_c == env.unwrapped.region.F_c
    gym.make("hrc_gym/Track-v0", body_region="chest", safety_filter="tvzcbf", filter_kwargs={"body_region": "chest"})


def test_tracker_and_sensing_options_conflict():
    with pytest.raises(ValueError, match="sensing_latency/sensing_noise and filter_kwargs\\['tracker'\\]"):
        gym.make("hrc_gym/Track-v0", safety_filter="tvzcbf", sensing_noise=0.01,
                 filter_kwargs={"tracker": HumanTracker(latency_steps=3)})
    with pytest.raises(ValueError, match="filter_kwargs must be a mapping"):
        gym.make("hrc_gym/Track-v0", safety_filter="tvzcbf", filter_kwargs=[("solver", "daqp")])
