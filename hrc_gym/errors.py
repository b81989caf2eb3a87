"""Typed exceptions shared across ``hrc_gym``."""

from __future__ import annotations

from collections.abc import Iterable

__all__ = ["HrcGymError", "UnknownNameError"]


class HrcGymError(Exception):
    """Base class of all errors raised deliberately by ``hrc_gym``."""


class UnknownNameError(HrcGymError, KeyError):
    """A lookup by name failed; the message names the bad value and the valid choices.

    Subclasses ``KeyError`` so ``except KeyError`` keeps working, but ``__str__``
    returns the plain message (``KeyError`` would otherwise quote it).
    """

    def __init__(self, kind: str, name: object, choices: Iterable[str]) -> None:
        self.kind = kind
        self.name = name
        self.choices = tuple(sorted(str(c) for c in choices))
        self.message = (
            f"unknown {kind} {name!r}; valid choices: {', '.join(self.choices)}"
        )
        super().__init__(self.message)

    def __str__(self) -> str:
        return self.message
