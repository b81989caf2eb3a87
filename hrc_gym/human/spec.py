"""Behaviour specs: the name registry and ``make_behaviour(spec)``.

Depends only on the base class: every behaviour module registers its classes with
:func:`register`, and :mod:`hrc_gym.human.registry` imports them all, so the arrows run
``behaviour <- spec <- behaviours_* <- registry`` (composite behaviours such as
:class:`~hrc_gym.human.behaviours_sequence.Sequence` build their children here).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from typing import Any, TypeVar, Union

from hrc_gym.errors import UnknownNameError
from hrc_gym.human.behaviour import HumanBehaviour

__all__ = ["BEHAVIOURS", "BehaviourSpec", "register", "make_behaviour", "behaviour_params"]

BEHAVIOURS: dict[str, type[HumanBehaviour]] = {}

_B = TypeVar("_B", bound=type[HumanBehaviour])


def register(cls: _B) -> _B:
    """Class decorator: make ``cls`` available by its ``name`` to :func:`make_behaviour`."""
    if not cls.name:
        raise ValueError(f"{cls.__name__} needs a non-empty class attribute 'name' to be registered")
    if cls.name in BEHAVIOURS and BEHAVIOURS[cls.name] is not cls:
        raise ValueError(f"behaviour name {cls.name!r} is already taken by {BEHAVIOURS[cls.name].__name__}")
    BEHAVIOURS[cls.name] = cls
    return cls


BehaviourSpec = Union[
    HumanBehaviour, str, tuple[str, Mapping[str, Any]], Mapping[str, Any], Callable[..., Any]
]


def behaviour_params(cls: type[HumanBehaviour]) -> tuple[str, ...]:
    """Keyword parameters accepted by ``cls``'s constructor."""
    sig = inspect.signature(cls.__init__)
    return tuple(
        n for n, p in sig.parameters.items()
        if n != "self" and p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)
    )


def _build(name: object, params: Mapping[str, Any]) -> HumanBehaviour:
    if not isinstance(name, str) or name not in BEHAVIOURS:
        raise UnknownNameError("behaviour", name, BEHAVIOURS)
    cls = BEHAVIOURS[name]
    valid = behaviour_params(cls)
    bad = sorted(str(k) for k in params if k not in valid)
    if bad:
        raise TypeError(
            f"unknown parameter(s) {', '.join(bad)} for behaviour {name!r}; "
            f"valid parameters: {', '.join(valid)}"
        )
    return cls(**params)


def make_behaviour(spec: BehaviourSpec) -> HumanBehaviour:
    """Build a behaviour from ``spec``.

    Accepts a :class:`HumanBehaviour` instance (returned as is), a registered name
    (default parameters), ``(name, params)``, ``{"name": name, **params}``, or a
    callable ``f(t) -> (p, v, a)`` (wrapped in :class:`Trajectory`).
    """
    if isinstance(spec, HumanBehaviour):
        return spec
    if isinstance(spec, str):
        return _build(spec, {})
    if isinstance(spec, (tuple, list)):  # a list: the tuple after a JSON round trip (env.spec.to_json)
        if len(spec) != 2 or not isinstance(spec[1], Mapping):
            raise TypeError(f"a tuple behaviour spec must be (name, params_dict), got {spec!r}")
        return _build(spec[0], spec[1])
    if isinstance(spec, Mapping):
        if "name" not in spec:
            raise TypeError(f"a dict behaviour spec needs a 'name' key, got keys {sorted(spec)}")
        params = {k: v for k, v in spec.items() if k != "name"}
        return _build(spec["name"], params)
    if isinstance(spec, type) and issubclass(spec, HumanBehaviour):
        return spec()
    if callable(spec):
        return BEHAVIOURS["callable"](fn=spec)
    raise TypeError(
        "behaviour spec must be a HumanBehaviour, a name, (name, params), "
        f"a dict with 'name', or a callable; got {type(spec).__name__}"
    )
