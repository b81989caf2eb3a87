"""All concrete behaviours (re-exported from ``behaviours_*`` modules)."""

from __future__ import annotations

from hrc_gym.human.behaviours_approach import Approach
from hrc_gym.human.behaviours_contact import Guide, Handover
from hrc_gym.human.behaviours_motion import PassBy, RandomReach, Reach, Still, Trajectory
from hrc_gym.human.behaviours_sequence import Sequence, WaitForTask
from hrc_gym.human.recording import Recording, Replay

__all__ = [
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
    "Recording",
    "Replay",
]
