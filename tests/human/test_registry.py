"""Registry: spec forms, error messages, constructor conventions."""

import inspect

import numpy as np
import pytest

from hrc_gym.errors import HrcGymError, UnknownNameError
from hrc_gym.human import (
    BEHAVIOURS, Approach, Guide, HumanBehaviour, Reach, Sequence, Still, Trajectory,
    make_behaviour,
)

EXPECTED = {"still", "reach", "approach", "pass_by", "random_reach", "callable", "guide",
            "handover", "sequence", "wait_for_task", "recording", "replay",
            "policy"}  # hrc_gym.adversary.policy_human, registered by ``import hrc_gym`` (needs a path or model)


def test_registry_names_match_classes():
    assert set(BEHAVIOURS) == EXPECTED
    for name, cls in BEHAVIOURS.items():
        assert issubclass(cls, HumanBehaviour) and cls.name == name


@pytest.mark.parametrize("name", sorted(EXPECTED - {"callable", "sequence", "replay", "policy"}))
def test_make_by_name_uses_defaults(name):
    b = make_behaviour(name)
    assert type(b) is BEHAVIOURS[name]


def test_spec_forms():
    inst = Still()
    assert make_behaviour(inst) is inst
    r = make_behaviour(("reach", {"target": (1, 2, 3), "duration": 0.4}))
    assert isinstance(r, Reach) and r.duration == 0.4 and np.allclose(r.target, [1, 2, 3])
    a = make_behaviour({"name": "approach", "link": "forearm", "speed": 0.2})
    assert isinstance(a, Approach) and a.link == "forearm" and a.speed == 0.2
    assert isinstance(make_behaviour(Guide), Guide)
    f = lambda t: (np.zeros(3), np.zeros(3), np.zeros(3))  # noqa: E731
    tr = make_behaviour(f)
    assert isinstance(tr, Trajectory) and tr.fn is f
    seq = make_behaviour({"name": "sequence", "behaviours": ["still", ("reach", {}), f]})
    assert isinstance(seq, Sequence)
    assert [type(b) for b in seq.behaviours] == [Still, Reach, Trajectory]


def test_unknown_name_lists_sorted_choices():
    with pytest.raises(UnknownNameError) as ei:
        make_behaviour("jump")
    err = ei.value
    assert isinstance(err, KeyError) and isinstance(err, HrcGymError)
    msg = str(err)
    assert "'jump'" in msg and not msg.startswith("'")
    assert msg.endswith(", ".join(sorted(EXPECTED)))
    with pytest.raises(UnknownNameError):
        make_behaviour(("nope", {}))


def test_unknown_param_names_it_and_lists_valid():
    with pytest.raises(TypeError) as ei:
        make_behaviour(("reach", {"targte": (0, 0, 0)}))
    msg = str(ei.value)
    assert "targte" in msg and "'reach'" in msg
    assert all(p in msg for p in ("target", "duration", "start_time"))


@pytest.mark.parametrize("bad", [42, ("reach",), ("reach", 3), {"link": "ee"}, None])
def test_malformed_specs(bad):
    with pytest.raises(TypeError):
        make_behaviour(bad)


@pytest.mark.parametrize("cls", sorted(BEHAVIOURS.values(), key=lambda c: c.name))
def test_constructors_keyword_only_with_immutable_defaults(cls):
    params = [p for n, p in inspect.signature(cls.__init__).parameters.items() if n != "self"]
    assert params
    for p in params:
        assert p.kind is p.KEYWORD_ONLY, (cls.name, p.name)
        assert p.default is not p.empty, (cls.name, p.name)
        assert not isinstance(p.default, (list, dict, set, np.ndarray)), (cls.name, p.name)


def test_a_list_spec_is_the_tuple_after_a_json_round_trip():
    from hrc_gym.human import make_behaviour
    b = make_behaviour(["approach", {"link": "forearm", "speed": 0.3}])
    assert b.name == "approach"
