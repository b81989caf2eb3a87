"""hrc_gym environments: the shared simulation and one class per scenario."""
from hrc_gym.envs.approach import ApproachEnv
from hrc_gym.envs.handguide import HandGuideEnv
from hrc_gym.envs.hrc_env import OBS_LAYOUT, HRCEnv
from hrc_gym.envs.pickplace import PickPlaceEnv
from hrc_gym.envs.track import TrackEnv

__all__ = ["ApproachEnv", "HRCEnv", "HandGuideEnv", "OBS_LAYOUT", "PickPlaceEnv", "TrackEnv"]
