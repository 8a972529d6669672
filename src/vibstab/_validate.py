"""Small validators that raise :class:`~vibstab.errors.ParameterError`."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TypeVar

from .errors import ParameterError

T = TypeVar("T", bound=str)


def as_float(name: str, value: object) -> float:
    """Return ``value`` as a float, or raise naming ``name``."""
    if isinstance(value, bool):
        raise ParameterError(name, value, "a number")
    try:
        out = float(value)  # type: ignore[arg-type,unused-ignore]
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a number") from None
    return out


def positive(name: str, value: object) -> float:
    """Return ``value`` as a finite float > 0, or raise naming ``name``."""
    out = as_float(name, value)
    if not (math.isfinite(out) and out > 0.0):
        raise ParameterError(name, value, "a finite number > 0")
    return out


def nonnegative(name: str, value: object) -> float:
    """Return ``value`` as a finite float >= 0, or raise naming ``name``."""
    out = as_float(name, value)
    if not (math.isfinite(out) and out >= 0.0):
        raise ParameterError(name, value, "a finite number >= 0")
    return out


def finite(name: str, value: object) -> float:
    """Return ``value`` as a finite float, or raise naming ``name``."""
    out = as_float(name, value)
    if not math.isfinite(out):
        raise ParameterError(name, value, "a finite number")
    return out


def choice(name: str, value: object, allowed: Iterable[T]) -> T:
    """Return ``value`` if it is one of ``allowed``, or raise naming ``name``."""
    options = tuple(allowed)
    for option in options:
        if value == option:
            return option
    raise ParameterError(name, value, "one of " + ", ".join(options))
