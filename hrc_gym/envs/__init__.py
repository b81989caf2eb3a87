"""hrc_gym environments."""
from hrc_gym.envs.hrc_env import OBS_LAYOUT, HRCEnv
from hrc_gym.envs.track import TrackEnv

__all__ = ["HRCEnv", "OBS_LAYOUT", "TrackEnv"]
