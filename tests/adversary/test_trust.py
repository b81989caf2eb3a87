"""Trusted policy files: only the committed policies load by default; others need trusted=True."""
from __future__ import annotations

import numpy as np
import pytest

from hrc_gym.adversary.trust import (POLICY_DIR, UntrustedPolicyError, committed_policies, load_policy,
                                     policy_record, resolve_policy)


def test_untrusted_path_is_refused(tmp_path):
    f = tmp_path / "evil.zip"
    f.write_bytes(b"not even a zip")
    with pytest.raises(UntrustedPolicyError, match="unpickles Python objects.*trusted=True"):
        load_policy(f)
    with pytest.raises(UntrustedPolicyError):
        resolve_policy(str(POLICY_DIR / ".." / "policies" / ".." / "evil.zip"))
    assert resolve_policy(f, trusted=True) == f.resolve()  # trusted: allowed (and it exists)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        resolve_policy(tmp_path / "missing.zip", trusted=True)
    with pytest.raises(FileNotFoundError, match="no committed policy 'bogus'"):
        resolve_policy("bogus")


def test_the_committed_policies_load_and_act():
    names = committed_policies()
    assert {"none_approach", "ssm_approach", "tvzcbf_approach"} <= set(names)
    for name in names:
        rec = policy_record(resolve_policy(name))
        assert rec["robot_filter"] in ("none", "ssm", "tvzcbf") and rec["steps"] > 0 and rec["command"]
        model = load_policy(name)
        action, _ = model.predict(np.zeros(106, np.float32), deterministic=True)
        assert action.shape == (3,)


def test_the_committed_slow_policies_load_by_name_with_their_limits():
    """The adversaries trained with ``--limits slow`` are committed (``<filter>_approach_slow``),
    load by name without ``trusted=`` and drive the hand in another id at 0.25 m/s, 2.5 m/s²."""
    import gymnasium as gym

    import hrc_gym  # noqa: F401
    from hrc_gym.adversary.limits import HumanLimits
    from hrc_gym.adversary.policy_human import PolicyHuman

    slow = {f"{f}_approach_slow" for f in ("none", "ssm", "tvzcbf")}
    assert slow <= set(committed_policies())
    for name in sorted(slow):
        assert policy_record(resolve_policy(name))["limits"] == HumanLimits.slow().to_dict()
        assert PolicyHuman(path=name).limits == HumanLimits.slow()
    env = gym.make("hrc_gym/Approach-v0", safety_filter="none", human=("policy", {"path": "none_approach_slow"}))
    env.reset(seed=0)
    human = env.unwrapped.behaviour
    assert human.limits == HumanLimits.slow()
    for _ in range(50):
        env.step(np.zeros(6))
        assert np.linalg.norm(human._v) <= 0.25 + 1e-12
