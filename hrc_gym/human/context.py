"""Data exchanged between the env and a human behaviour (SI units, world frame, z up)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = ["HumanContext", "HandCommand", "as_vec3"]


def as_vec3(x: object, what: str) -> np.ndarray:
    """Copy ``x`` to a finite float64 array of shape (3,); ValueError naming ``what`` otherwise."""
    if type(x) is np.ndarray and x.dtype == np.float64 and x.shape == (3,):  # the hot path (behaviours' commands)
        arr = x.copy()
        a0, a1, a2 = arr.tolist()
        if math.isfinite(a0) and math.isfinite(a1) and math.isfinite(a2):
            return arr
    try:
        arr = np.array(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be a 3-vector of floats, got {x!r}") from exc
    if arr.shape != (3,):
        raise ValueError(f"{what} must have shape (3,), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite, got {arr}")
    return arr


@dataclass(frozen=True)
class HumanContext:
    """What a behaviour may observe each control step.

    Vectors are copied to float64 (3,) arrays on construction, so a context never
    aliases simulator buffers.
    """

    t: float  # s since episode start
    p: np.ndarray  # hand centre position, m
    v: np.ndarray  # hand velocity, m/s
    ee_pos: np.ndarray  # robot end-effector (TCP) position, m
    ee_vel: np.ndarray  # m/s
    ee_rot: np.ndarray  # (3,3) EE rotation matrix; column 2 is the tool axis
    segments: Mapping[str, tuple[np.ndarray, np.ndarray]]  # capsule -> (a, b), m
    radii: Mapping[str, float]  # capsule -> radius r_r,i, m
    r_h: float  # hand sphere radius, m
    contact_force: float = 0.0  # max normal contact force hand-robot this step, N
    in_contact_with: tuple[str, ...] = ()  # capsules currently touching the hand
    task_time: float = float("nan")  # the robot's task clock (s): where it is in its schedule
    dt: float = float("nan")  # the env's control period (s): a behaviour's step; NaN if not given

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        t = float(self.t)
        if not np.isfinite(t):
            raise ValueError(f"HumanContext.t must be finite, got {self.t!r}")
        set_(self, "t", t)
        for name in ("p", "v", "ee_pos", "ee_vel"):
            set_(self, name, as_vec3(getattr(self, name), f"HumanContext.{name}"))
        rot = np.array(self.ee_rot, dtype=float)
        if rot.shape != (3, 3) or not np.all(np.isfinite(rot)):
            raise ValueError(
                f"HumanContext.ee_rot must be a finite (3, 3) matrix, got shape {rot.shape}"
            )
        set_(self, "ee_rot", rot)
        missing = sorted(set(self.segments) - set(self.radii))
        if missing:
            raise ValueError(f"HumanContext.radii lacks capsule(s) {missing}")
        r_h = float(self.r_h)
        if not (np.isfinite(r_h) and r_h >= 0.0):
            raise ValueError(f"HumanContext.r_h must be finite and >= 0, got {self.r_h!r}")
        set_(self, "r_h", r_h)
        dt = float(self.dt)
        if not (np.isnan(dt) or (np.isfinite(dt) and dt > 0.0)):
            raise ValueError(f"HumanContext.dt must be a positive control period (s) or NaN, got {self.dt!r}")
        set_(self, "dt", dt)
        f = float(self.contact_force)
        if not np.isfinite(f):
            raise ValueError(f"HumanContext.contact_force must be finite, got {f!r}")
        set_(self, "contact_force", f)
        set_(self, "in_contact_with", tuple(str(n) for n in self.in_contact_with))

    @property
    def in_contact(self) -> bool:
        """True if any hand-robot contact is reported this step."""
        return bool(self.in_contact_with) or self.contact_force > 0.0


def _zeros3() -> np.ndarray:
    return np.zeros(3)


@dataclass(frozen=True)
class HandCommand:
    """A behaviour's output: intended hand trajectory point plus EE wrench while holding."""

    p: np.ndarray  # m
    v: np.ndarray  # m/s
    a: np.ndarray  # m/s^2
    force_ee: np.ndarray = field(default_factory=_zeros3)  # N, applied at the EE (eq. 4)
    torque_ee: np.ndarray = field(default_factory=_zeros3)  # N m, applied at the EE
    holding: bool = False  # True while the hand holds the EE

    def __post_init__(self) -> None:
        for name in ("p", "v", "a", "force_ee", "torque_ee"):
            object.__setattr__(self, name, as_vec3(getattr(self, name), f"HandCommand.{name}"))
        object.__setattr__(self, "holding", bool(self.holding))

    @classmethod
    def hold(cls, p: np.ndarray) -> HandCommand:
        """Stand still at ``p`` (zero velocity, acceleration and EE wrench)."""
        return cls(p=p, v=np.zeros(3), a=np.zeros(3))
