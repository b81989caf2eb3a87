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
