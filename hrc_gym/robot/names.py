"""Names shared by the MJCF (envs_assets/ur5e.xml) and the code.

Only *names* live here; every number (geometry, masses, radii, limits) is read
from the model file, so the safety layer never duplicates it.
"""
from __future__ import annotations

ARM_JOINTS: tuple[str, ...] = tuple(f"joint{i}" for i in range(1, 7))
ARM_MOTORS: tuple[str, ...] = tuple(f"motor{i}" for i in range(1, 7))
FINGER_JOINTS: tuple[str, ...] = ("finger_left_joint", "finger_right_joint")
FINGER_ACTUATORS: tuple[str, ...] = ("finger_left", "finger_right")
EE_SITE = "ee"
FLANGE_SITE = "flange"
GRIPPER_BODY = "gripper"
# Link capsules, base to tool: geom "<name>_capsule", end-point sites "<name>_a", "<name>_b".
CAPSULES: tuple[str, ...] = (
    "shoulder",
    "upper_arm",
    "forearm",
    "wrist_1",
    "wrist_2",
    "wrist_3",
    "gripper",
)


def capsule_geom(name: str) -> str:
    return f"{name}_capsule"


def capsule_sites(name: str) -> tuple[str, str]:
    return f"{name}_a", f"{name}_b"
