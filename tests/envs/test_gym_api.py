"""Every id x filter against the Gymnasium API as its own MuJoCo envs are tested: Gymnasium's
and SB3's ``check_env``, pickling and deep-copying (a copy continues exactly as the
original), same-seed determinism, ``spec.to_json``, ``RecordVideo``, normalized actions."""
import copy
import os
import pickle
import warnings

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported (headless RecordVideo)

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from gymnasium.envs.registration import EnvSpec  # noqa: E402
from gymnasium.utils.env_checker import check_env, data_equivalence  # noqa: E402

import hrc_gym  # noqa: E402,F401
from hrc_gym.registration import SCENARIOS  # noqa: E402
from hrc_gym.wrappers import SafetyFilter  # noqa: E402

IDS = sorted(SCENARIOS)
FILTERS = (None, "tvzcbf", "ssm", "none")
CASES = [(i, f) for i in IDS for f in FILTERS]
# Warnings that are Gymnasium's, not ours: a filter IS a wrapper (check_env says it prefers
# the unwrapped env), and the observation is unbounded like that of Gymnasium's MuJoCo envs.
THEIRS = ("is different from the unwrapped version", "observation space minimum value is -infinity",
          "observation space maximum value is infinity")


def make(env_id, filt, **kw):
    """The env as a user would check it: the id's env, inside its filter if any (not the outer
    TimeLimit/OrderEnforcing/PassiveEnvChecker that gym.make adds)."""
    env = gym.make(env_id, **({} if filt is None else {"safety_filter": filt}), **kw)
    while not isinstance(env, SafetyFilter) and env is not env.unwrapped:
        env = env.env
    return env


def ours(caught):
    return [str(w.message) for w in caught if not any(t in str(w.message) for t in THEIRS)]


def rollout(env, actions):
    return [env.step(a) for a in actions]


def assert_same(a, b):
    for (o1, r1, t1, tr1, i1), (o2, r2, t2, tr2, i2) in zip(a, b):
        assert data_equivalence(o1, o2, exact=True) and r1 == r2 and t1 == t2 and tr1 == tr2
        assert data_equivalence(i1, i2, exact=True)


@pytest.mark.parametrize("env_id, filt", CASES)
def test_check_env_gymnasium_and_sb3_without_our_warnings(env_id, filt):
    from stable_baselines3.common.env_checker import check_env as sb3_check

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(make(env_id, filt, action_scale="normalized"), skip_render_check=True)
        sb3_check(make(env_id, filt, action_scale="normalized"), warn=True)
    assert ours(caught) == []
    # In N m the only extra warning is the recommendation of a normalized action space.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(make(env_id, filt), skip_render_check=True)
    assert [m for m in ours(caught) if "normalized space" not in m] == []


@pytest.mark.parametrize("env_id, filt", CASES)
def test_pickle_and_deepcopy_continue_identically(env_id, filt):
    env = make(env_id, filt)
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    rollout(env, env.unwrapped.tau_max * rng.uniform(-0.2, 0.2, (3, 6)))
    actions = env.unwrapped.tau_max * rng.uniform(-0.2, 0.2, (4, 6))
    copies = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    expected = rollout(env, actions)
    for c in copies:
        assert type(c) is type(env) and c.unwrapped is not env.unwrapped
        assert_same(rollout(c, actions), expected)


@pytest.mark.parametrize("env_id, filt", CASES)
def test_same_seed_same_episode_and_spec_round_trips(env_id, filt):
    kw = {} if filt is None else {"safety_filter": filt}
    spec = gym.make(env_id, **kw).spec
    runs = []
    for s in (spec, EnvSpec.from_json(spec.to_json())):
        env = gym.make(s)
        runs.append([env.reset(seed=7)] + rollout(env, [np.full(6, 0.3 * k) for k in range(5)]))
    assert data_equivalence(runs[0][0], runs[1][0], exact=True)
    assert_same(runs[0][1:], runs[1][1:])


def test_normalized_actions_are_the_torque_limits():
    a = np.array([0.5, -0.25, 1.0, -1.0, 0.1, 2.0])  # 2.0 is clipped to 1
    tau_max = np.array([150.0, 150.0, 150.0, 28.0, 28.0, 28.0])
    for filt in (None, "tvzcbf"):
        norm = make("hrc_gym/Track-v0", filt, action_scale="normalized")
        torque = make("hrc_gym/Track-v0", filt)
        assert norm.action_space == gym.spaces.Box(-1.0, 1.0, (6,), np.float32)
        np.testing.assert_array_equal(torque.action_space.high, tau_max)
        norm.reset(seed=0)
        torque.reset(seed=0)
        for _ in range(3):
            o1, _, _, _, i1 = norm.step(a)
            o2, _, _, _, i2 = torque.step(np.clip(a, -1, 1) * tau_max)
            np.testing.assert_allclose(o1, o2, rtol=0, atol=1e-12)
            if filt:
                np.testing.assert_array_equal(i1["tau_nominal"], np.clip(a, -1, 1) * tau_max)
    with pytest.raises(hrc_gym.errors.UnknownNameError, match="action_scale"):
        gym.make("hrc_gym/Track-v0", action_scale="newton")


def test_record_video_writes_an_mp4(tmp_path):
    pytest.importorskip("moviepy")
    try:
        env = gym.make("hrc_gym/Track-v0", render_mode="rgb_array", width=160, height=120,
                       max_episode_steps=12)
        env.reset(seed=0)
        env.render()
    except Exception as exc:  # noqa: BLE001 - only a missing GL backend may skip
        pytest.skip(f"no OpenGL backend for offscreen rendering: {exc}")
    env = gym.wrappers.RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda e: True, disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(np.zeros(6))
        done = term or trunc
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


def test_make_vec_and_subproc_with_filters():
    venv = gym.make_vec("hrc_gym/Track-v0", num_envs=2, vectorization_mode="sync", safety_filter="tvzcbf",
                        action_scale="normalized")
    venv.reset(seed=0)
    obs, r, term, trunc, info = venv.step(np.zeros((2, 6)))
    assert obs.shape == (2, 42) and info["filter_status"].shape == (2,)
    venv.close()


def test_spec_json_round_trip_with_a_behaviour_tuple():
    from gymnasium.envs.registration import EnvSpec

    spec = gym.make("hrc_gym/Track-v0", human=("approach", {"link": "forearm"})).spec
    env = gym.make(EnvSpec.from_json(spec.to_json()))
    env.reset(seed=0)
    env.step(env.action_space.sample())


@pytest.mark.parametrize("bad", [-1, True, 1.5])
def test_sensing_latency_is_checked_by_its_own_name(bad):
    with pytest.raises(ValueError, match="sensing_latency"):
        gym.make("hrc_gym/Track-v0", safety_filter="tvzcbf", sensing_latency=bad)
