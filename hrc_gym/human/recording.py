"""Recording and Replay: log every HandCommand a behaviour returns, and play a log back.

A hand trajectory is stored as plain arrays, one row per control step (the *hand log*,
the ``"hand"`` field of a :class:`~hrc_gym.adversary.failure.FailureCase`)::

    {"p": [[x, y, z], ...], "v": [...], "a": [...],       # m, m/s, m/s^2
     "force_ee": [...], "torque_ee": [...], "holding": [bool, ...]}   # N, N m

:class:`Replay` returns row ``k`` at its ``k``-th ``command`` call after ``reset``: every
HandCommand field, as the float64 values recorded, so the env sees bit-identical commands
and — with the same id, seed, filter and kwargs — replays the episode bit for bit (the
env draws its own randomness from the seed, independently of the behaviour: a behaviour
gets a child generator). JSON keeps float64 exactly (``repr`` round trip).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from hrc_gym.human.behaviour import HumanBehaviour
from hrc_gym.human.context import HandCommand, HumanContext
from hrc_gym.human.spec import BehaviourSpec, make_behaviour, register

__all__ = ["HAND_FIELDS", "Recording", "Replay", "commands_to_log", "log_to_arrays"]

HAND_FIELDS = ("p", "v", "a", "force_ee", "torque_ee", "holding")
_VEC_FIELDS = HAND_FIELDS[:5]


def commands_to_log(commands: Sequence[HandCommand]) -> dict[str, list]:
    """HandCommands -> a JSON-able hand log (lists of floats / bools)."""
    log: dict[str, list] = {f: [[float(x) for x in getattr(c, f)] for c in commands] for f in _VEC_FIELDS}
    log["holding"] = [bool(c.holding) for c in commands]
    return log


def log_to_arrays(log: Mapping[str, Any], what: str = "hand") -> dict[str, np.ndarray]:
    """Check a hand log and return its fields as arrays (``(N, 3)`` float64, ``(N,)`` bool).

    ValueError naming the field on a missing field, a wrong shape, a non-finite value or
    fields of different lengths."""
    if not isinstance(log, Mapping):
        raise ValueError(f"{what} must be a mapping with fields {', '.join(HAND_FIELDS)}, got {type(log).__name__}")
    missing = [f for f in HAND_FIELDS if f not in log]
    if missing:
        raise ValueError(f"{what} lacks field(s) {', '.join(missing)}; a hand log has {', '.join(HAND_FIELDS)}")
    unknown = sorted(str(k) for k in log if k not in HAND_FIELDS)
    if unknown:
        raise ValueError(f"{what} has unknown field(s) {', '.join(unknown)}; valid: {', '.join(HAND_FIELDS)}")
    out: dict[str, np.ndarray] = {}
    for f in _VEC_FIELDS:
        try:
            arr = np.array(log[f], dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{what}.{f} must be a list of [x, y, z] numbers") from exc
        if arr.ndim != 2 or arr.shape[1] != 3:
            if not (arr.size == 0 and arr.ndim in (1, 2)):
                raise ValueError(f"{what}.{f} must have shape (steps, 3), got {arr.shape}")
            arr = arr.reshape(0, 3)
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{what}.{f} must be finite")
        out[f] = arr
    hold = log["holding"]
    if not isinstance(hold, (list, tuple, np.ndarray)) or not all(isinstance(h, (bool, np.bool_)) for h in hold):
        raise ValueError(f"{what}.holding must be a list of booleans")
    out["holding"] = np.array(hold, dtype=bool).reshape(-1)
    lengths = {f: len(a) for f, a in out.items()}
    if len(set(lengths.values())) != 1:
        raise ValueError(f"{what} fields have different lengths: {lengths}")
    return out


@register
class Recording(HumanBehaviour):
    """Wraps any behaviour and logs every HandCommand it returns (since the last ``reset``).

    ``behaviour``: anything :func:`~hrc_gym.human.make_behaviour` accepts. ``commands`` is
    the list of commands of the current episode, :meth:`log` the JSON-able hand log.
    A Recording may also wrap a behaviour that is already reset (e.g. an env's scenario
    human right after ``env.reset``): it then logs from its first ``command`` call on.
    """

    name: ClassVar[str] = "recording"

    def __init__(self, *, behaviour: BehaviourSpec = "still") -> None:
        self.behaviour = make_behaviour(behaviour)
        self.commands: list[HandCommand] = []

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        super().reset(rng, ctx)
        self.commands = []
        self.behaviour.reset(rng, ctx)  # the same generator: recording changes nothing

    def command(self, ctx: HumanContext) -> HandCommand:
        cmd = self.behaviour.command(ctx)
        self.commands.append(cmd)
        return cmd

    @property
    def done(self) -> bool:
        return self.behaviour.done

    def log(self) -> dict[str, list]:
        """The hand log of this episode so far (module docstring)."""
        return commands_to_log(self.commands)


@register
class Replay(HumanBehaviour):
    """Returns recorded commands step by step: row ``k`` of ``commands`` at the ``k``-th
    ``command`` call after ``reset`` (all HandCommand fields, bit-identical).

    ``commands``: a hand log (module docstring) or a list of HandCommands. After the last
    row the hand holds still at the last recorded position (zero velocity, acceleration
    and wrench, not holding) and ``done`` is True; ``steps`` is the number of rows.
    """

    name: ClassVar[str] = "replay"

    def __init__(self, *, commands: Mapping[str, Any] | Sequence[HandCommand] = ()) -> None:
        if isinstance(commands, Mapping):
            arrays = log_to_arrays(commands, "Replay.commands")
        elif all(isinstance(c, HandCommand) for c in commands):
            arrays = log_to_arrays(commands_to_log(list(commands)), "Replay.commands")
        else:
            raise ValueError("Replay.commands must be a hand log (a mapping of p, v, a, force_ee, torque_ee, "
                             "holding) or a list of HandCommand")
        if len(arrays["p"]) == 0:
            raise ValueError("Replay.commands is empty: record at least one step")
        self._rows = [
            HandCommand(p=arrays["p"][k], v=arrays["v"][k], a=arrays["a"][k], force_ee=arrays["force_ee"][k],
                        torque_ee=arrays["torque_ee"][k], holding=bool(arrays["holding"][k]))
            for k in range(len(arrays["p"]))
        ]
        self._k = 0

    @property
    def steps(self) -> int:
        return len(self._rows)

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        super().reset(rng, ctx)
        self._k = 0

    def command(self, ctx: HumanContext) -> HandCommand:
        self._require_reset()
        k, self._k = self._k, self._k + 1
        if k < len(self._rows):
            return self._rows[k]
        return HandCommand.hold(self._rows[-1].p)

    @property
    def done(self) -> bool:
        return self._k >= len(self._rows)
