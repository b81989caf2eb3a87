"""Behaviour registry: every built-in behaviour registered, ``BEHAVIOURS`` and ``make_behaviour``.

Importing this module imports every behaviour module (each registers its classes in
:mod:`hrc_gym.human.spec`), so ``BEHAVIOURS`` is complete here.
"""

from __future__ import annotations

import hrc_gym.human.behaviours  # noqa: F401  (registers the built-ins)
from hrc_gym.human.spec import BEHAVIOURS, BehaviourSpec, behaviour_params, make_behaviour, register

__all__ = ["BEHAVIOURS", "BehaviourSpec", "make_behaviour", "behaviour_params", "register"]
