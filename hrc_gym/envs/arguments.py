"""Checks of :class:`~hrc_gym.envs.hrc_env.HRCEnv`'s arguments and of its simulation.

Every check raises ``ValueError`` (``UnknownNameError`` for a name) naming the argument
and what is valid, at construction (or at ``reset`` for ``options``), never later in the
middle of an episode. :func:`divergence` is the per-step check that the simulation has
not diverged (MuJoCo's warning counters, non-finite state).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import mujoco
import numpy as np

from hrc_gym.errors import UnknownNameError
from hrc_gym.robot import names
from hrc_gym.validate import as_float

RESET_OPTIONS: tuple[str, ...] = ()  # reset(options=...) keys: none
ACTION_SCALES = ("torque", "normalized")
TABLE_GEOM, FLOOR_GEOM = "table", "floor"


def as_positive_int(x: object, what: str) -> int:
    """``int(x) > 0``; bools and non-integers are refused."""
    if isinstance(x, bool) or not isinstance(x, (int, np.integer)):
        raise ValueError(f"{what} must be a positive int, got {x!r}")
    if int(x) <= 0:
        raise ValueError(f"{what} must be > 0, got {x}")
    return int(x)


def check_callable(x: object, what: str, signature: str) -> None:
    if not callable(x):
        raise ValueError(f"{what} must be a callable {signature}, got {x!r}")


def camera_names(model: mujoco.MjModel) -> list[str]:
    return [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_CAMERA, i) for i in range(model.ncam)]


def check_camera(model: mujoco.MjModel, camera_name: object) -> str:
    valid = camera_names(model)
    if not isinstance(camera_name, str) or camera_name not in valid:
        raise UnknownNameError("camera_name", camera_name, valid)
    return camera_name


def as_point(x: object, what: str) -> np.ndarray:
    """A finite float vector of shape (3,)."""
    try:
        p = np.array(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be 3 floats (x, y, z in m), got {x!r}") from exc
    if p.shape != (3,):
        raise ValueError(f"{what} must have shape (3,) (x, y, z in m), got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{what} must be finite, got {p.tolist()}")
    return p


def check_hand_start(model: mujoco.MjModel, data: mujoco.MjData, ix, home_qpos: np.ndarray,
                     p: np.ndarray, r_h: float, what: str = "hand_start") -> None:
    """The hand sphere (centre ``p``, radius ``r_h``) must start clear of every robot capsule
    at the home pose, above the table top where it is over the table and above the floor
    (the hand does not collide with either: it would fall through)."""
    g_table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TABLE_GEOM)
    g_floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_GEOM)
    mujoco.mj_resetData(model, data)
    data.qpos[ix.arm_qpos] = home_qpos
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    for name, (s0, s1), r in zip(names.CAPSULES, ix.capsule_sites, ix.capsule_radii):
        a, b = data.site_xpos[s0], data.site_xpos[s1]
        ab = b - a
        t = float(np.clip(np.dot(p - a, ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0))
        gap = float(np.linalg.norm(p - (a + t * ab))) - r - r_h
        if gap <= 0.0:
            raise ValueError(f"{what}={p.tolist()} puts the hand (radius {r_h} m) inside the robot's "
                             f"{name} capsule at the home pose (overlap {-gap:.3f} m)")
    if g_table >= 0:
        c, half = data.geom_xpos[g_table], model.geom_size[g_table]
        top = float(c[2] + half[2])
        over = abs(p[0] - c[0]) <= half[0] + r_h and abs(p[1] - c[1]) <= half[1] + r_h
        if over and p[2] - r_h < top:
            raise ValueError(f"{what}={p.tolist()} puts the hand below the table top (z = {top} m; "
                             f"the hand centre must be at z >= {top + r_h} m over the table)")
    if g_floor >= 0:
        floor = float(data.geom_xpos[g_floor][2])
        if p[2] - r_h < floor:
            raise ValueError(f"{what}={p.tolist()} puts the hand below the floor (z = {floor} m)")
    mujoco.mj_resetData(model, data)


def check_reset_options(options: object) -> None:
    """``reset(options=...)``: None or an empty mapping (the start state is configured by the
    constructor's ``hand_start``/``reset_noise_scale``/``hand_start_noise`` and the seed)."""
    if options is None:
        return
    if not isinstance(options, Mapping):
        raise ValueError(f"reset options must be a mapping (dict) or None, got {options!r}")
    for key in options:
        err = UnknownNameError("reset option", key, RESET_OPTIONS)
        err.message = (f"unknown reset option {key!r}: reset() takes no options (valid: none); "
                       "set the start state with the env's hand_start=, reset_noise_scale=, hand_start_noise=")
        raise err


def check_physics(control_dt: object, physics_dt: object, reset_noise_scale: object,
                  hand_start_noise: object, contact_damping_ratio: object) -> tuple[float, ...]:
    """The numeric env arguments as floats; ``frame_skip`` from the two periods."""
    cdt = as_float(control_dt, "control_dt", low=0.0, strict=True)
    pdt = as_float(physics_dt, "physics_dt", low=0.0, strict=True)
    frame_skip = int(round(cdt / pdt))
    if frame_skip < 1 or abs(frame_skip * pdt - cdt) > 1e-9:
        raise ValueError(f"control_dt={cdt} must be a whole multiple of physics_dt={pdt}")
    return (cdt, pdt, frame_skip, as_float(reset_noise_scale, "reset_noise_scale", low=0.0),
            as_float(hand_start_noise, "hand_start_noise", low=0.0),
            as_float(contact_damping_ratio, "contact_damping_ratio", low=0.0))


def _warning_name(i: int) -> str:
    try:
        return mujoco.mjtWarning(int(i)).name
    except ValueError:
        return f"warning {int(i)}"


def warning_counts(data: mujoco.MjData) -> np.ndarray:
    return data.warning.number.copy()  # one array read (iterating data.warning costs ~80 µs)


def divergence(data: mujoco.MjData, before: np.ndarray) -> str:
    """``""`` if the step was healthy, else the reason: a MuJoCo warning raised since
    ``before`` (:func:`warning_counts`; MuJoCo resets the state itself on bad qpos/qvel/qacc),
    or a non-finite position or velocity."""
    now = warning_counts(data)
    raised = now > before
    if raised.any():
        return "mujoco warning: " + ", ".join(_warning_name(i) for i in raised.nonzero()[0])
    # a finite sum means every entry is finite (the elementwise check only when it is not)
    if not math.isfinite(data.qpos.sum()) and not np.all(np.isfinite(data.qpos)):
        return "non-finite qpos"
    if not math.isfinite(data.qvel.sum()) and not np.all(np.isfinite(data.qvel)):
        return "non-finite qvel"
    return ""


def check_choice(x: object, what: str, valid: tuple[str, ...]) -> str:
    if not isinstance(x, str) or x not in valid:
        raise UnknownNameError(what, x, valid)
    return x


def check_trajectory(trajectory: Callable | None) -> None:
    if trajectory is not None:
        check_callable(trajectory, "trajectory", "t -> TaskReference")
