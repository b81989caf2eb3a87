"""Nominal robot control: task trajectories, the unified task controller (eqs. 25-28, 32)
and its sets, the force Kalman filter, the gripper logic."""
from hrc_gym.control.computed_torque import ComputedTorqueTracker
from hrc_gym.control.gripper import GripperLogic
from hrc_gym.control.kalman import ForceKalman
from hrc_gym.control.orientation_set import OrientationSet
from hrc_gym.control.task_set import TaskSet
from hrc_gym.control.trajectory import (
    LissajousTrajectory,
    TaskReference,
    Waypoint,
    WaypointTrajectory,
    min_jerk,
)
from hrc_gym.control.unified import UnifiedTaskController

__all__ = [
    "ComputedTorqueTracker",
    "ForceKalman",
    "GripperLogic",
    "LissajousTrajectory",
    "OrientationSet",
    "TaskReference",
    "TaskSet",
    "UnifiedTaskController",
    "Waypoint",
    "WaypointTrajectory",
    "min_jerk",
]
