"""Registration of the hrc_gym ids, with argument checking.

``gym.make("hrc_gym/Track-v0", bogus=1)`` would otherwise fail with Python's bare
``TypeError``; the entry points below name the bad argument and list the valid ones.
"""
from __future__ import annotations

import inspect

import gymnasium as gym

from hrc_gym.errors import UnknownNameError


def check_kwargs(cls: type, env_id: str, kwargs: dict) -> None:
    """Raise :class:`UnknownNameError` for a keyword ``cls`` does not take."""
    params = inspect.signature(cls.__init__).parameters
    valid = [p for p in params if p != "self"]
    for key in kwargs:
        if key not in valid:
            raise UnknownNameError(f"argument of {env_id}", key, valid)


def make_track(**kwargs):
    from hrc_gym.envs.track import TrackEnv

    check_kwargs(TrackEnv, "hrc_gym/Track-v0", kwargs)
    return TrackEnv(**kwargs)


ENVS = {
    "hrc_gym/Track-v0": ("hrc_gym.registration:make_track", 1000),
}


def register_envs() -> None:
    for env_id, (entry, steps) in ENVS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry, max_episode_steps=steps)
