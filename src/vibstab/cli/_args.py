"""Parsing helpers shared by the subcommands: numbers and lists with clear errors."""

from __future__ import annotations

from collections.abc import Callable

from .. import _validate as v
from ..errors import ParameterError


def number(name: str, text: str | None, check: Callable[[str, object], float]) -> float | None:
    """Parse ``text`` with ``check`` (for example :func:`vibstab._validate.positive`)."""
    if text is None:
        return None
    return check(name, text)


def number_list(name: str, text: str | None, check: Callable[[str, object], float]) -> list[float]:
    """Parse a comma-separated list of numbers, each checked by ``check``."""
    if text is None:
        return []
    parts = [p.strip() for p in text.split(",")]
    if any(p == "" for p in parts):
        raise ParameterError(name, text, "a comma-separated list of numbers")
    return [check(name, p) for p in parts]


def count(name: str, text: str | None) -> int | None:
    """Parse a non-negative integer."""
    if text is None:
        return None
    try:
        n = int(text)
    except ValueError:
        raise ParameterError(name, text, "an integer >= 0") from None
    if n < 0:
        raise ParameterError(name, text, "an integer >= 0")
    return n


positive = v.positive
nonnegative = v.nonnegative
