import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hrc_gym  # noqa: F401  (registers the ids)
from hrc_gym.errors import UnknownNameError
from hrc_gym.envs import OBS_LAYOUT, TrackEnv
from hrc_gym.robot import RobotModel


def test_registered_with_time_limit():
    env = gym.make("hrc_gym/Track-v0")
    assert env.spec.max_episode_steps == 1000
    assert env.unwrapped.dt == pytest.approx(0.01)
    assert env.action_space.shape == (6,)
    np.testing.assert_array_equal(env.action_space.high, [150, 150, 150, 28, 28, 28])
    assert env.observation_space.shape == (sum(n for _, n, _ in OBS_LAYOUT),) == (42,)
    env.close()


def test_check_env_passes():
    env = gym.make("hrc_gym/Track-v0").unwrapped
    check_env(env, skip_render_check=True)


def test_control_and_physics_rates_are_configurable():
    env = TrackEnv(control_dt=0.02, physics_dt=0.001)
    assert env.frame_skip == 20 and env.model.opt.timestep == 0.001
    assert env.metadata["render_fps"] == 50
    with pytest.raises(ValueError, match="multiple"):
        TrackEnv(control_dt=0.01, physics_dt=0.003)


def _rollout(env, seed, n=60):
    obs, info = env.reset(seed=seed)
    robot = RobotModel()
    out = [obs]
    for _ in range(n):
        s = robot.compute(info["q"], info["qd"], info["q_fingers"], info["qd_fingers"])
        obs, _, _, _, info = env.step(s.bias)
        out.append(obs)
    return np.array(out)


def test_seeded_reset_is_deterministic():
    a = _rollout(TrackEnv(human="random_reach"), seed=7)
    b = _rollout(TrackEnv(human="random_reach"), seed=7)
    c = _rollout(TrackEnv(human="random_reach"), seed=8)
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 1e-3


def test_unknown_kwarg_lists_valid_ones():
    with pytest.raises(UnknownNameError, match="bogus") as err:
        gym.make("hrc_gym/Track-v0", bogus=1)
    assert "body_region" in str(err.value) and "human" in str(err.value)


def test_unknown_behaviour_and_link_and_region_names():
    with pytest.raises(UnknownNameError, match="approach"):
        TrackEnv(human="dance")
    env = TrackEnv(human=("approach", {"link": "elbow"}))
    with pytest.raises(UnknownNameError, match="forearm"):
        env.reset(seed=0)
    with pytest.raises(UnknownNameError, match="hand"):
        TrackEnv(body_region="tentacle")


@pytest.mark.parametrize(
    "action, match",
    [
        (np.full(6, np.nan), "finite"),
        (np.array([0, 0, np.inf, 0, 0, 0]), "joints \\[2\\]"),
        (np.zeros(5), "shape"),
        (np.zeros((6, 1)), "shape"),
        ("torque", "joint torques"),
    ],
)
def test_bad_actions_raise_and_leave_state_untouched(action, match):
    env = TrackEnv()
    env.reset(seed=0)
    env.step(np.zeros(6))
    qpos, qvel, t = env.data.qpos.copy(), env.data.qvel.copy(), env.t
    with pytest.raises(ValueError, match=match):
        env.step(action)
    np.testing.assert_array_equal(env.data.qpos, qpos)
    np.testing.assert_array_equal(env.data.qvel, qvel)
    assert env.t == t


def test_info_has_the_measurements():
    env = TrackEnv()
    _, info = env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(6))
    K = len(env.capsule_names)
    assert info["distances"].shape == (K,) and info["contact_forces"].shape == (K,)
    for key in ("F_h", "T_h", "hand_pos", "hand_vel", "hand_acc", "p_d", "ee_pos"):
        assert info[key].shape == (3,), key
    assert np.all(np.isfinite(info["distances"]))


def test_rgb_array_render_headless():
    env = TrackEnv(render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    img = env.render()
    env.close()
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert img.std() > 5  # not a blank frame
