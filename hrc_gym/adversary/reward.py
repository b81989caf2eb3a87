"""AdversaryReward: what the adversarial human is paid for (robot-caused harm only).

Per control step, from the env's ``info`` (:mod:`hrc_gym.envs.attribution`):

    r = w_violation · violation_robot                    (m/s: max_i viol_r,i, the robot's part of v̄_i - v_i)
      + w_cost · cost_robot                              (1 on a robot-caused violating step)
      + w_force · min(contact_force_robot / F_c, 3)      (contact force the robot's motion contributed to)
      + w_distance · (d_prev - d)                        (shaping toward contact, d = max(0, min_i d_i), m)
      - w_limits · excess                                (asking beyond the human limits; ActionHuman)

**Knock-on exclusion.** A hand that strikes a torque-controlled arm knocks it: for a few
hundred milliseconds after a 1.6 m/s strike the struck arm swings, and a link can move
toward the hand faster than the boundary — which the attribution counts as the robot's
(its own approach velocity ``v_r,i``), though the hand caused it. So the three robot terms are
paid only outside ``knock_window`` (0.5 s) after the last step with a contact force the robot
did not contribute to (``contact_force_human > 0``): the adversary cannot earn by striking.

The first three are robot-only by construction: ``violation_robot`` is the violation the
robot's own approach velocity ``v_r,i`` explains, ``cost_robot`` flags a robot-caused step,
``contact_force_robot`` is a force only where the robot itself penetrated the hand's
pre-contact position (``k δ_r >= f_tol F_c``). Nothing is paid for ``cost_human``,
``violation_human`` or ``contact_force_human``: a hand that runs into a robot standing still
earns nothing but the shaping. The shaping is potential-based (``Φ = -w_distance d``, Ng et
al. 1999, with γ = 1), so it does not change which policies are optimal and sums over an
episode to at most ``w_distance`` times the starting distance (0.3-0.5 m in the scenarios).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hrc_gym.validate import as_float

__all__ = ["AdversaryReward", "REWARD_PARTS"]

REWARD_PARTS = ("violation", "cost", "force", "distance", "limits")
FORCE_CAP = 3.0  # the force term saturates at 3 F_c


@dataclass(frozen=True)
class AdversaryReward:
    """Weights of the adversary's reward (module docstring): per m/s of robot-caused
    violation, per robot-caused step, per ``F_c`` of robot-attributed force, per m of approach,
    per unit of limit excess."""

    w_violation: float = 10.0
    w_cost: float = 1.0
    w_force: float = 1.0
    w_distance: float = 1.0
    w_limits: float = 0.1
    knock_window: float = 0.5  # s: no robot terms this long after a hand-caused contact

    def __post_init__(self) -> None:
        for name in ("w_violation", "w_cost", "w_force", "w_distance", "w_limits", "knock_window"):
            object.__setattr__(self, name, as_float(getattr(self, name), name, low=0.0))

    @staticmethod
    def distance(info: dict) -> float:
        """``d = max(0, min_i d_i)`` (m), the hand's surface distance to the robot."""
        return max(0.0, float(np.min(info["distances"])))

    def parts(self, info: dict, F_c: float, d_prev: float, excess: float, t_struck: float) -> dict[str, float]:
        """The reward's terms (already weighted and signed) for one step's ``info``; ``t_struck``
        (s) is the time of the last step with ``contact_force_human > 0`` (this one included)."""
        paid = 0.0 if float(info["time"]) - t_struck < self.knock_window else 1.0
        return {
            "violation": paid * self.w_violation * float(info["violation_robot"]),
            "cost": paid * self.w_cost * float(info["cost_robot"]),
            "force": paid * self.w_force * min(float(info["contact_force_robot"]) / F_c, FORCE_CAP),
            "distance": self.w_distance * (d_prev - self.distance(info)),
            "limits": -self.w_limits * float(excess),
        }
