"""``info_level``: lean info is a subset of full info with the same values, and the simulation,
the filters and the paper's controller run the same at both levels."""
import gymnasium as gym
import numpy as np
import pytest

import hrc_gym  # noqa: F401
from hrc_gym.control.unified import UnifiedTaskController
from hrc_gym.envs.step_info import LEAN_KEYS
from hrc_gym.errors import UnknownNameError


def _same(a, b) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b))
    return a == b


def test_unknown_info_level_names_the_valid_choices():
    with pytest.raises(UnknownNameError, match="info_level.*full, lean"):
        gym.make("hrc_gym/Track-v0", info_level="minimal")


@pytest.mark.parametrize("env_id", ["hrc_gym/Approach-v0", "hrc_gym/PickPlace-v0"])
def test_lean_info_is_the_full_info_restricted_to_its_keys(env_id):
    full, lean = gym.make(env_id), gym.make(env_id, info_level="lean")
    rng = np.random.default_rng(0)
    (o_f, i_f), (o_l, i_l) = full.reset(seed=1), lean.reset(seed=1)
    for step in range(60):
        assert set(i_l) == set(LEAN_KEYS) and set(LEAN_KEYS) <= set(i_f)
        assert np.array_equal(o_f, o_l)
        for k in LEAN_KEYS:
            assert _same(i_l[k], i_f[k]), (step, k)
        a = rng.uniform(-0.2, 0.2, 6) * full.unwrapped.tau_max
        o_f, r_f, *_, i_f = full.step(a)
        o_l, r_l, *_, i_l = lean.step(a)
        assert r_f == r_l


@pytest.mark.parametrize("safety_filter", ["tvzcbf", "ssm"])
def test_filter_and_controller_run_the_same_on_lean_info(safety_filter):
    """The wrappers and UnifiedTaskController read only lean keys: the same torques, states and costs."""
    runs = []
    for level in ("full", "lean"):
        env = gym.make("hrc_gym/Approach-v0", safety_filter=safety_filter, info_level=level)
        ctrl = UnifiedTaskController()
        _, info = env.reset(seed=0)
        rows = []
        for _ in range(150):
            obs, _, term, _, info = env.step(ctrl(info))
            rows.append(np.concatenate([obs, info["tau"], [info["cost"], info["cost_robot"], info["contact_force"]]]))
            assert "filter_status" in info
            if term:
                break
        runs.append(np.array(rows))
    assert runs[0].shape == runs[1].shape and np.array_equal(runs[0], runs[1])


def test_lean_info_through_a_vector_env():
    envs = gym.make_vec("hrc_gym/Track-v0", 2, vectorization_mode="sync", info_level="lean")
    envs.reset(seed=0)
    _, _, _, _, info = envs.step(np.zeros((2, 6), np.float32))
    assert set(LEAN_KEYS) <= set(info) and "distances" not in info and info["cost"].shape == (2,)
    envs.close()
