"""Nominal robot control: task trajectories (and, from the safety-layer issue, the
unified task controller of eqs. 25-28, 32)."""
from hrc_gym.control.trajectory import (
    LissajousTrajectory,
    TaskReference,
    Waypoint,
    WaypointTrajectory,
    min_jerk,
)

__all__ = ["LissajousTrajectory", "TaskReference", "Waypoint", "WaypointTrajectory", "min_jerk"]
