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
    valid = [p for p in params if p not in ("self", "env")]
    for key in kwargs:
        if key not in valid:
            raise UnknownNameError(f"argument of {env_id}", key, valid)


def _make(cls: type, env_id: str, safety_filter: str | None, filter_kwargs: dict | None, kwargs: dict):
    check_kwargs(cls, env_id, kwargs)
    env = cls(**kwargs)
    if safety_filter is None:
        if filter_kwargs:
            raise ValueError("filter_kwargs given without safety_filter")
        return env
    from hrc_gym.wrappers import get_filter

    wrapper = get_filter(safety_filter)
    fkw = dict(filter_kwargs or {})
    if "body_region" in kwargs and "body_region" in inspect.signature(wrapper.__init__).parameters:
        fkw.setdefault("body_region", kwargs["body_region"])
    check_kwargs(wrapper, f"the {safety_filter!r} filter", fkw)
    return wrapper(env, **fkw)


def make_track(safety_filter: str | None = None, filter_kwargs: dict | None = None, **kwargs):
    from hrc_gym.envs.track import TrackEnv

    return _make(TrackEnv, "hrc_gym/Track-v0", safety_filter, filter_kwargs, kwargs)


ENVS = {
    "hrc_gym/Track-v0": ("hrc_gym.registration:make_track", 1000),
}


def register_envs() -> None:
    for env_id, (entry, steps) in ENVS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry, max_episode_steps=steps)
