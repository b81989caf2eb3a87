"""ActionHuman's limiter on its own: 20 000 random and wall-pushing actions keep the commanded
motion within v_max, a_max and the box; the command is the exact quadratic it integrates;
the leash holds the commanded point near a blocked hand."""
from __future__ import annotations

import numpy as np
import pytest

from hrc_gym.adversary.action_human import ActionHuman
from hrc_gym.adversary.limits import HumanLimits
from hrc_gym.human.context import HumanContext


def _ctx(p):
    return HumanContext(t=0.0, p=p, v=np.zeros(3), ee_pos=np.zeros(3), ee_vel=np.zeros(3), ee_rot=np.eye(3),
                        segments={}, radii={}, r_h=0.05)


@pytest.mark.parametrize("limits", [HumanLimits(), HumanLimits.slow()])
def test_random_actions_keep_every_limit(limits):
    dt = 0.01
    h = ActionHuman(limits=limits, dt=dt)
    rng = np.random.default_rng(0)
    h.reset(rng, _ctx(np.array([0.5, 0.0, 0.3])))
    low, high = limits.box(0.05)
    for k in range(20_000):
        act = rng.uniform(-3, 3, 3) if k % 2 else rng.choice([-5.0, 5.0], 3) * (rng.random(3) < 0.5)
        h.set_action(act)
        p0, v0 = h._p.copy(), h._v.copy()
        cmd = h.command(_ctx(p0))  # a hand that tracks perfectly
        assert np.array_equal(cmd.p, p0) and np.array_equal(cmd.v, v0)
        assert np.linalg.norm(cmd.a) <= limits.a_max * (1 + 1e-12)
        assert np.linalg.norm(h._v) <= limits.v_max * (1 + 1e-12)
        assert np.linalg.norm(h._v - v0) <= limits.a_max * dt * (1 + 1e-12)
        assert np.all(h._p >= low) and np.all(h._p <= high)
        inside = np.all(p0 + v0 * dt + 0.5 * cmd.a * dt * dt == h._p)
        assert inside or np.any((h._p == low) | (h._p == high))  # only a wall changes the quadratic
        if np.linalg.norm(np.clip(act, -1, 1)) > 1.0 + 1e-9:
            assert h.excess > 0.0  # asking beyond v_max is penalised


def test_excess_is_zero_within_the_limits_and_the_leash_holds():
    h = ActionHuman(dt=0.01)
    h.reset(np.random.default_rng(0), _ctx(np.array([0.5, 0.0, 0.3])))
    h.set_action([0.5, -0.5, 0.3])
    h.command(_ctx(h._p.copy()))
    assert h.excess == 0.0
    h.set_action([1.0, 1.0, 1.0])  # norm sqrt(3) > 1: asks for 2.77 m/s
    h.command(_ctx(h._p.copy()))
    assert h.excess == pytest.approx(np.sqrt(3) - 1)
    blocked = np.array([0.5, 0.0, 0.3])  # the hand does not move (a link is in the way)
    for _ in range(200):
        h.set_action([1.0, 0.0, 0.0])
        h.command(_ctx(blocked))
        assert np.linalg.norm(h._p - blocked) <= h.limits.leash + h.limits.v_max * 0.01 + 1e-12
    with pytest.raises(ValueError, match="action"):
        h.set_action([np.inf, 0, 0])
    with pytest.raises(TypeError, match="limits must be a HumanLimits"):
        ActionHuman(limits={"v_max": 1.0})


def test_limits_arguments():
    with pytest.raises(ValueError, match="v_max"):
        HumanLimits(v_max=0.0)
    with pytest.raises(ValueError, match="workspace_low"):
        HumanLimits(workspace_low=(1.0, 0.0, 0.0), workspace_high=(0.5, 1.0, 1.0))
    assert HumanLimits(**HumanLimits().to_dict()) == HumanLimits()
