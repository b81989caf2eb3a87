"""Argument types shared by the ``hrc-gym`` subcommands (``hrc_gym/cli.py`` and the adversary's
``attack``/``replay``/``evaluate``): each turns a bad value into argparse's usage error (exit 2,
one line naming the value and the valid choices)."""
from __future__ import annotations

import argparse
import numpy as np

__all__ = ["int_at_least", "positive_float", "scenario"]


def int_at_least(low: int):
    def parse(text: str) -> int:
        try:
            val = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer >= {low}, got {text!r}") from None
        if val < low:
            raise argparse.ArgumentTypeError(f"must be an integer >= {low}, got {val}")
        return val

    parse.__name__ = f"integer >= {low}"
    return parse


def positive_float(text: str) -> float:
    try:
        val = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}") from None
    if not (np.isfinite(val) and val > 0):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return val


def scenario(text: str) -> str:
    from hrc_gym import bench
    from hrc_gym.errors import UnknownNameError

    try:
        return bench.resolve_scenario(text)
    except UnknownNameError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
