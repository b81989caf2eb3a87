"""Recording logs every HandCommand; Replay plays a log back bit-identically."""

import json

import numpy as np
import pytest

from hrc_gym.bench import run_episode
from hrc_gym.human import HandCommand, make_behaviour
from hrc_gym.human.recording import HAND_FIELDS, Recording, Replay, log_to_arrays

HUMAN = ("approach", {"link": "wrist_3", "speed": 0.6, "mode": "fixed", "start_time": 0.3})


def test_record_replay_bit_identical_episode():
    """A moving hand in Track-v0 under TV-ZCBF: the replayed episode equals the recorded one in
    every recorded info array, bit for bit, after a JSON round trip of the hand log."""
    rec, _, _ = run_episode("hrc_gym/Track-v0", "tvzcbf", 3, max_steps=150, human=HUMAN, record_human=True)
    hand = json.loads(json.dumps(rec["hand"]))
    assert len(hand["p"]) == 150
    speeds = np.linalg.norm(np.array(hand["v"]), axis=1)
    assert speeds.max() > 0.3  # the hand moved
    rep, _, _ = run_episode("hrc_gym/Track-v0", "tvzcbf", 3, max_steps=150, human=("replay", {"commands": hand}))
    for key, arr in rec["steps"].items():
        if key == "filter_time":
            continue  # wall-clock timing
        assert np.array_equal(arr, rep["steps"][key], equal_nan=arr.dtype.kind == "f"), key


def test_recording_wraps_and_logs_every_command():
    r = make_behaviour(("recording", {"behaviour": ("reach", {"target": (0.5, 0.1, 0.4), "duration": 0.5})}))
    assert isinstance(r, Recording)
    rec, _, _ = run_episode("hrc_gym/Approach-v0", "none", 0, max_steps=40, human=r)
    assert len(r.commands) == 40 and all(isinstance(c, HandCommand) for c in r.commands)
    log = r.log()
    assert set(log) == set(HAND_FIELDS) and len(log["p"]) == 40
    assert np.array_equal(np.array(log["p"]), np.array([c.p for c in r.commands]))
    assert np.linalg.norm(rec["steps"]["hand_pos"][-1] - rec["steps"]["hand_pos"][0]) > 0.01  # it moved


def test_replay_holds_after_the_log_and_is_done():
    cmds = [HandCommand(p=[0.7, 0.3, 0.4 + 0.01 * k], v=[0, 0, 1.0], a=[0, 0, 0]) for k in range(3)]
    b = Replay(commands=cmds)
    assert b.steps == 3
    rec, _, _ = run_episode("hrc_gym/Approach-v0", "none", 0, max_steps=5, human=b)
    assert b.done


@pytest.mark.parametrize("bad, msg", [
    ({"p": [[0, 0, 0]]}, "lacks field"),
    ({**{f: [[0, 0, 0]] for f in HAND_FIELDS[:5]}, "holding": [False], "x": 1}, "unknown field"),
    ({**{f: [[0, 0]] for f in HAND_FIELDS[:5]}, "holding": [False]}, "shape"),
    ({**{f: [[0, 0, float("nan")]] for f in HAND_FIELDS[:5]}, "holding": [False]}, "finite"),
    ({**{f: [[0, 0, 0]] for f in HAND_FIELDS[:5]}, "holding": [False, True]}, "different lengths"),
    ({**{f: [[0, 0, 0]] for f in HAND_FIELDS[:5]}, "holding": [1]}, "booleans"),
])
def test_bad_logs_are_named(bad, msg):
    with pytest.raises(ValueError, match=msg):
        log_to_arrays(bad)


def test_empty_replay_is_an_error():
    with pytest.raises(ValueError, match="empty"):
        Replay()
    with pytest.raises(ValueError, match="hand log"):
        Replay(commands=[1, 2])
