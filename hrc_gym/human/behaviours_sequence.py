"""Composite behaviour: run several behaviours one after another."""

from __future__ import annotations

from collections.abc import Iterable
from typing import ClassVar

import numpy as np

from hrc_gym.human.behaviour import HumanBehaviour
from hrc_gym.human.context import HandCommand, HumanContext
from hrc_gym.human.spec import make_behaviour, register

__all__ = ["Sequence", "WaitForTask"]


@register
class Sequence(HumanBehaviour):
    """Run ``behaviours`` in order, switching when the current one is ``done``.

    Items are anything :func:`hrc_gym.human.make_behaviour` accepts. Each child is
    reset with the context of its switch step and its own generator, seeded at the
    Sequence's reset (so equal seeds give equal runs). The last child keeps
    commanding after it is done; the Sequence is ``done`` when the last child is.
    """

    name: ClassVar[str] = "sequence"

    def __init__(self, *, behaviours: Iterable[object] = ()) -> None:
        if isinstance(behaviours, (str, bytes)) or not isinstance(behaviours, Iterable):
            raise ValueError(f"Sequence.behaviours must be a list of specs, got {behaviours!r}")
        self.behaviours: tuple[HumanBehaviour, ...] = tuple(make_behaviour(b) for b in behaviours)
        if not self.behaviours:
            raise ValueError("Sequence needs at least one behaviour")
        self.index = 0

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        super().reset(rng, ctx)
        seeds = rng.integers(0, 2**63 - 1, size=len(self.behaviours))
        self._rngs = [np.random.default_rng(int(s)) for s in seeds]
        self.index = 0
        self.behaviours[0].reset(self._rngs[0], ctx)

    @property
    def current(self) -> HumanBehaviour:
        """The behaviour currently in charge."""
        return self.behaviours[self.index]

    def command(self, ctx: HumanContext) -> HandCommand:
        self._require_reset()
        while self.current.done and self.index + 1 < len(self.behaviours):
            self.index += 1
            self.current.reset(self._rngs[self.index], ctx)
        return self.current.command(ctx)

    @property
    def done(self) -> bool:
        return (
            hasattr(self, "_rngs")
            and self.index == len(self.behaviours) - 1
            and self.current.done
        )

    def __repr__(self) -> str:
        return f"Sequence(behaviours={list(self.behaviours)!r})"


@register
class WaitForTask(HumanBehaviour):
    """Hold still until the robot's task clock (``ctx.task_time``) reaches ``task_time`` s,
    then run ``behaviour`` (reset at that moment). A cooperative human times an intervention
    by what the robot is doing (e.g. "when it carries the block"), not by the wall clock,
    which the robot's schedule no longer follows once it has been paused by guidance."""

    name: ClassVar[str] = "wait_for_task"

    def __init__(self, *, task_time: float = 0.0, behaviour: object = "still") -> None:
        self.task_time = float(task_time)
        self.behaviour = make_behaviour(behaviour)
        self.started = False

    def reset(self, rng: np.random.Generator, ctx: HumanContext) -> None:
        super().reset(rng, ctx)
        self._rng = np.random.default_rng(int(rng.integers(0, 2**63 - 1)))
        self._hold = ctx.p.copy()
        self.started = False

    def command(self, ctx: HumanContext) -> HandCommand:
        if not self.started and ctx.task_time >= self.task_time:
            self.behaviour.reset(self._rng, ctx)
            self.started = True
        if not self.started:
            return HandCommand.hold(self._hold)
        return self.behaviour.command(ctx)

    @property
    def done(self) -> bool:
        return self.started and self.behaviour.done
