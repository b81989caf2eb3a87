"""PolicyHuman: the observation it builds in another id is the env's, step for step; it is
registered as "policy" after ``import hrc_gym``; its hand keeps the limits."""
from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hrc_gym  # noqa: F401
from hrc_gym.adversary.env import HumanAdversaryEnv
from hrc_gym.adversary.limits import HumanLimits
from hrc_gym.adversary.policy_human import PolicyHuman
from hrc_gym.control import UnifiedTaskController
from hrc_gym.human import HandDrive
from hrc_gym.human.registry import BEHAVIOURS, make_behaviour


@pytest.fixture(scope="module")
def model():
    """A real SB3 PPO policy (random initial weights, seeded): its actions vary with the
    observation, so any disagreement in the observation shows in the trajectory."""
    from stable_baselines3 import PPO

    return PPO("MlpPolicy", HumanAdversaryEnv(scenario="track", robot_filter="tvzcbf", max_steps=10),
               seed=0, device="cpu")


def test_policy_human_sees_what_the_env_shows(model):
    """The same seed and policy: PolicyHuman in Track-v0 (behind TV-ZCBF) builds, before each
    step, exactly the observation HumanAdversary-v0 returned after the previous one, and the
    two runs stay bit-identical."""
    steps = 120
    env = HumanAdversaryEnv(scenario="track", robot_filter="tvzcbf", max_steps=steps)
    obs, _ = env.reset(seed=4)
    env_obs, env_hand = [obs], []
    for _ in range(steps):
        action, _ = model.predict(obs, deterministic=True)
        obs, _, _, _, info = env.step(action)
        env_obs.append(obs)
        env_hand.append(info["hand_pos"])
    human = PolicyHuman(model=model)
    ctrl = UnifiedTaskController()
    track = gym.make("hrc_gym/Track-v0", safety_filter="tvzcbf", filter_kwargs={"controller": ctrl},
                     human=human, hand_drive=HandDrive(m_h=5.6, v_max=HumanLimits().v_max))
    _, info = track.reset(seed=4)
    pol_obs, pol_hand = [human.last_obs], []
    for _ in range(steps):
        _, _, _, _, info = track.step(ctrl(info))
        pol_hand.append(info["hand_pos"])
        pol_obs.append(human.last_obs)
    # pol_obs[k + 1] is what the behaviour acted on in step k + 1, built from the state after
    # k steps: what the env showed after its k-th step, env_obs[k].
    assert len(pol_obs) == len(env_obs) == steps + 1
    assert all(np.array_equal(a, b) for a, b in zip(pol_obs[1:], env_obs[:-1]))
    assert all(np.array_equal(a, b) for a, b in zip(pol_hand, env_hand))
    assert float(np.linalg.norm(env_hand[-1] - env_hand[0])) > 0.01  # the policy moved the hand


def test_registered_and_arguments(model):
    assert BEHAVIOURS["policy"] is PolicyHuman
    assert isinstance(make_behaviour(("policy", {"model": model})), PolicyHuman)
    with pytest.raises(ValueError, match="exactly one of path= .* and model="):
        PolicyHuman()
    with pytest.raises(TypeError, match="unknown parameter"):
        make_behaviour(("policy", {"model": model, "bogus": 1}))


def test_policy_hand_keeps_the_limits(model):
    lim = HumanLimits.slow()
    human = PolicyHuman(model=model, limits=lim, deterministic=False)
    env = gym.make("hrc_gym/Approach-v0", human=human)
    env.reset(seed=0)
    for _ in range(100):
        _, _, _, _, info = env.step(np.zeros(6))
        assert np.linalg.norm(human._v) <= lim.v_max + 1e-12


def test_policy_hand_steps_at_the_env_control_period(model):
    """With control_dt = 0.02 s the policy's hand is integrated and observed at 0.02 s (it read
    the env's period from the context), and the env's hand follows its command."""
    env = gym.make("hrc_gym/Approach-v0", control_dt=0.02, human=PolicyHuman(model=model))
    env.reset(seed=0)
    human = env.unwrapped.behaviour
    assert human.dt == human.observer.dt == 0.02
    fixed = PolicyHuman(model=model, dt=0.01)  # an explicit dt is kept
    env2 = gym.make("hrc_gym/Approach-v0", control_dt=0.02, human=fixed)
    env2.reset(seed=0)
    assert env2.unwrapped.behaviour.dt == 0.01
