"""hrc_gym: Gymnasium environments for benchmarking the safety of human-robot collaboration.

``import hrc_gym`` registers the environments (namespace ``hrc_gym``)::

    import gymnasium as gym, hrc_gym
    env = gym.make("hrc_gym/Track-v0")
"""
from hrc_gym.registration import ENVS, register_envs

__version__ = "0.1.0"

register_envs()

__all__ = ["ENVS", "__version__", "register_envs"]
