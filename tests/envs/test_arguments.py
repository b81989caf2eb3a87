"""Bad env arguments fail at construction with an error naming the argument; a diverging
simulation ends the episode and says why (hrc_gym/envs/arguments.py)."""
import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.error import ResetNeeded

import hrc_gym  # noqa: F401
from hrc_gym.envs import TrackEnv
from hrc_gym.envs.arguments import divergence, warning_counts
from hrc_gym.errors import UnknownNameError

NAN = float("nan")


@pytest.mark.parametrize("kw, match", [
    ({"reset_noise_scale": NAN}, "reset_noise_scale must be finite"),
    ({"reset_noise_scale": -0.1}, "reset_noise_scale must be >= 0"),
    ({"reset_noise_scale": "big"}, "reset_noise_scale must be a float"),
    ({"hand_start_noise": float("inf")}, "hand_start_noise must be finite"),
    ({"hand_start_noise": -1.0}, "hand_start_noise must be >= 0"),
    ({"control_dt": 0.0}, "control_dt must be > 0"),
    ({"physics_dt": NAN}, "physics_dt must be finite"),
    ({"control_dt": 0.011}, "whole multiple of physics_dt"),
    ({"contact_damping_ratio": -0.5}, "contact_damping_ratio must be >= 0"),
    ({"width": 0}, "width must be > 0"),
    ({"height": -480}, "height must be > 0"),
    ({"width": 64.5}, "width must be a positive int"),
    ({"height": True}, "height must be a positive int"),
    ({"trajectory": [0.4, 0.0, 0.3]}, "trajectory must be a callable"),
    ({"hand_start": [NAN, 0.4, 0.4]}, "hand_start must be finite"),
    ({"hand_start": [0.7, 0.4]}, r"hand_start must have shape \(3,\)"),
    ({"hand_start": "near"}, "hand_start must be 3 floats"),
    ({"hand_start": [0.45, 0.0, 0.30]}, "hand_start=.*inside the robot's gripper capsule"),  # the TCP
    ({"hand_start": [0.0, 0.0, 0.2]}, "hand_start=.*inside the robot's"),  # the base
    ({"hand_start": [0.5, 0.3, 0.03]}, "hand_start=.*below the table top"),
    ({"hand_start": [2.0, 2.0, -0.9]}, "hand_start=.*below the floor"),
])
def test_bad_argument_is_named(kw, match):
    with pytest.raises(ValueError, match=match):
        TrackEnv(**kw)


def test_unknown_camera_lists_the_scene_cameras():
    with pytest.raises(UnknownNameError, match="camera_name 'top'; valid choices: contact, front, side"):
        TrackEnv(camera_name="top")
    for cam in ("side", "contact", "front"):
        TrackEnv(camera_name=cam)


def test_hand_start_clear_of_robot_and_above_the_table_is_accepted():
    env = TrackEnv(hand_start=[0.5, 0.3, 0.06])  # 1 cm above the table top
    _, info = env.reset(seed=0, options={})
    assert info["hand_pos"][2] > 0.0


def test_reset_options():
    env = TrackEnv()
    env.reset(seed=0, options=None)
    with pytest.raises(UnknownNameError, match="reset option 'hand_start'.*takes no options"):
        env.reset(options={"hand_start": [0.7, 0.4, 0.4]})
    with pytest.raises(ValueError, match="reset options must be a mapping"):
        env.reset(options=["hand_start"])


@pytest.mark.parametrize("action, match", [
    (np.ones(6, dtype=bool), "dtype bool"),
    (np.ones(6, dtype=complex), "dtype complex"),
    ([1 + 0j] * 6, "dtype complex"),
    ([True] * 6, "dtype bool"),
])
def test_bool_and_complex_actions_are_refused_not_cast(action, match):
    for env in (TrackEnv(), gym.make("hrc_gym/Track-v0", safety_filter="tvzcbf")):
        env.reset(seed=0)
        with pytest.raises(ValueError, match=match):
            env.step(action)


def test_divergence_ends_the_episode_with_the_reason(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo logs its warning to ./MUJOCO_LOG.TXT
    env = gym.make("hrc_gym/Track-v0", reset_noise_scale=100.0)  # 100 rad: the arm spins up and diverges
    obs, info = env.reset(seed=0)
    assert info["diverged"] == ""
    for k in range(50):
        obs, reward, terminated, truncated, info = env.step(np.zeros(6))
        if terminated:
            break
    assert terminated and not truncated
    assert info["diverged"].startswith("mujoco warning: mjWARN_BAD")
    assert np.all(np.isfinite(obs)) and obs in env.observation_space
    with pytest.raises(ResetNeeded, match="diverged"):
        env.step(np.zeros(6))
    _, info = env.reset(seed=0)
    assert info["diverged"] == ""


def test_divergence_check_reads_warnings_and_state():
    env = TrackEnv()
    env.reset(seed=0)
    d = env.data
    before = warning_counts(d)
    assert divergence(d, before) == ""
    d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number += 1
    assert divergence(d, before) == "mujoco warning: mjWARN_BADQACC"
    before = warning_counts(d)
    d.qvel[2] = np.inf
    assert divergence(d, before) == "non-finite qvel"
    d.qpos[0] = np.nan
    assert divergence(d, before) == "non-finite qpos"
