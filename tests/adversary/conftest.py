"""Shared fixtures of the adversary tests: a tiny real training run within the slow limits."""
from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def slow_policy(tmp_path_factory):
    """``hrc-gym attack --limits slow`` in miniature (one 64-step PPO rollout, 40-step episodes):
    the ``model.zip`` and the ``model.json`` beside it, whose ``limits`` are ``HumanLimits.slow()``."""
    from hrc_gym.adversary.limits import HumanLimits
    from hrc_gym.adversary.train import train

    out = tmp_path_factory.mktemp("slow_policy")
    train("none", "approach", 64, 0, out, workers=1, limits=HumanLimits.slow(), max_steps=40, checkpoint_every=64,
          eval_every=64, eval_episodes=1, final_eval_seeds=1, progress_bar=False, command="test --limits slow")
    return out / "model.zip"
