"""Simulated human hand: behaviour library (what the hand intends) and drive law."""

from hrc_gym.human.behaviour import HumanBehaviour, min_jerk
from hrc_gym.human.behaviours import (
    Approach,
    Guide,
    Handover,
    PassBy,
    RandomReach,
    Reach,
    Sequence,
    WaitForTask,
    Still,
    Trajectory,
)
from hrc_gym.human.context import HandCommand, HumanContext
from hrc_gym.human.hand_drive import HandDrive
from hrc_gym.human.registry import BEHAVIOURS, make_behaviour

__all__ = [
    "HumanContext",
    "HandCommand",
    "HumanBehaviour",
    "HandDrive",
    "min_jerk",
    "Still",
    "Reach",
    "Approach",
    "PassBy",
    "RandomReach",
    "Trajectory",
    "Guide",
    "Handover",
    "Sequence",
    "WaitForTask",
    "BEHAVIOURS",
    "make_behaviour",
]
