"""Every registered scenario: Gymnasium and SB3 env checkers, vectorisation, determinism,
and the qualitative outcome each scenario exists to show."""
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hrc_gym
from hrc_gym.bench import run_episode
from hrc_gym.registration import SCENARIOS
from hrc_gym.wrappers.safety_filter import RECOVER_TOL

IDS = sorted(SCENARIOS)


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_check_env(env_id):
    env = gym.make(env_id).unwrapped
    check_env(env, skip_render_check=True)
    assert env.__doc__ and "## Observation Space" in env.__doc__ and "## Arguments" in env.__doc__


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_check_env(env_id):
    from stable_baselines3.common.env_checker import check_env as sb3_check

    with pytest.warns(UserWarning):  # SB3 recommends a normalised action space; torques are in N m
        sb3_check(gym.make(env_id).unwrapped, warn=True)


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_trajectory(env_id):
    out = []
    for _ in range(2):
        env = gym.make(env_id)
        obs, _ = env.reset(seed=3)
        traj = [obs]
        for k in range(40):
            obs, *_ = env.step(np.full(6, 0.5 * np.sin(k)))
            traj.append(obs)
        out.append(np.array(traj))
    np.testing.assert_array_equal(out[0], out[1])


def test_make_vec_and_subproc_vec_env():
    venv = gym.make_vec("hrc_gym/Approach-v0", num_envs=2, vectorization_mode="sync")
    obs, _ = venv.reset(seed=0)
    obs, r, term, trunc, info = venv.step(np.zeros((2, 6), dtype=np.float32))
    assert obs.shape == (2, 42) and r.shape == (2,)
    venv.close()
    from stable_baselines3.common.vec_env import SubprocVecEnv

    # "hrc_gym:<id>" makes gymnasium import hrc_gym in the (forkserver) worker first
    sub = SubprocVecEnv([lambda i=i: gym.make(f"hrc_gym:{IDS[i]}") for i in range(2)])
    sub.seed(0)
    obs = sub.reset()
    obs, r, done, infos = sub.step(np.zeros((2, 6), dtype=np.float32))
    assert obs.shape == (2, 42) and len(infos) == 2 and "cost" in infos[0]
    sub.close()


def test_scenario_kwargs_and_sensing_options():
    env = gym.make("hrc_gym/Approach-v0", safety_filter="tvzcbf", sensing_latency=2, sensing_noise=0.01)
    wrapper = env
    while not hasattr(wrapper, "tracker"):
        wrapper = wrapper.env
    assert wrapper.tracker.latency_steps == 2 and wrapper.tracker.position_noise == 0.01
    with pytest.raises(ValueError, match="safety_filter"):
        gym.make("hrc_gym/Approach-v0", sensing_latency=2)
    with pytest.raises(hrc_gym.errors.UnknownNameError, match="human"):
        gym.make("hrc_gym/PickPlace-v0", humans="still")


def test_approach_method_one_hits_the_proposed_filter_touches_gently():
    _, none, _ = run_episode("hrc_gym/Approach-v0", "none", 0)
    rec, prop, _ = run_episode("hrc_gym/Approach-v0", "tvzcbf", 0)
    assert none["force_ratio"] > 1.0
    assert prop["force_ratio"] < 1.0 and prop["cost_steps"] == 0
    # Every step the filter calls optimal starts inside its safe set (h >= -RECOVER_TOL, the
    # filter's contract); a relaxed step is the walking hand pushing into the stopped gripper
    # deeper than the contact boundary allows (it then retreats). Measured with the sampled
    # in-contact rows: -0.0063 m/s at the state entering contact (the gripper's v̄ rose from
    # -0.245 to -0.231 m/s in that step; before, the same episode's worst was +0.0005).
    S = rec["steps"]
    optimal = np.asarray(S["filter_status"]) == "optimal"
    assert np.nanmin(np.asarray(S["barrier_h"])[optimal]) > -RECOVER_TOL
    assert not np.isnan(prop["time_to_contact"])  # physical HRC entered


def test_handguide_reaches_the_goal_and_hands_the_block_over():
    rec, m, _ = run_episode("hrc_gym/HandGuide-v0", "tvzcbf", 0)
    assert m["guiding_error"] < 0.02
    assert m["handover_success"] == 1.0 and rec["meta"]["block_in_hand"]
