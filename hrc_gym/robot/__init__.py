"""The robot layer: MJCF names and the Pinocchio model built from the same file."""
from hrc_gym.robot.names import ARM_JOINTS, CAPSULES, EE_SITE
from hrc_gym.robot.robot_model import RobotModel, RobotState

__all__ = ["ARM_JOINTS", "CAPSULES", "EE_SITE", "RobotModel", "RobotState"]
