"""Construction of frozen dataclasses without ``__init__`` (for the filter's hot path)."""
from __future__ import annotations

from typing import TypeVar

T = TypeVar("T")


def trusted(cls: type[T], **fields) -> T:
    """An instance of the (frozen) dataclass ``cls`` with ``fields`` set as given: no
    ``__post_init__`` checks or conversions, ~2x faster than the frozen ``__init__``. For
    callers that built every field themselves with the right types and shapes."""
    obj = object.__new__(cls)
    obj.__dict__.update(fields)
    return obj
