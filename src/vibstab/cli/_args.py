"""Parsing helpers shared by the subcommands: numbers and lists with clear errors.

Values are checked as the user typed them, so that a message quotes the text of
the option (``--zeta must be a number in [1e-09, 1000] (got '-0.05')``).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

from .. import _validate as v
from ..errors import ParameterError

Check = Callable[[str, object], float]


def domain(key: str) -> Check:
    """A check against ``vibstab._validate.DOMAINS[key]``, for :func:`number` and friends.

    Examples
    --------
    >>> number("--zeta", "0.05", domain("zeta"))
    0.05
    """

    def check(name: str, value: object) -> float:
        return v.in_domain(key, value, name)

    return check


def number(name: str, text: str | None, check: Check) -> float | None:
    """Parse ``text`` with ``check`` (for example :func:`vibstab._validate.positive`)."""
    if text is None:
        return None
    return check(name, text)


def number_list(
    name: str, text: str | None, check: Check, *, max_items: int | None = None
) -> list[float]:
    """Parse a comma-separated list of numbers, each checked by ``check``.

    ``max_items`` bounds the length of the list (default: the ``filter_count`` domain).
    """
    if text is None:
        return []
    parts = [p.strip() for p in text.split(",")]
    if any(p == "" for p in parts):
        raise ParameterError(name, text, "a comma-separated list of numbers")
    limit = int(v.DOMAINS["filter_count"].high) if max_items is None else max_items
    if len(parts) > limit:
        raise ParameterError(name, text, f"a list of at most {limit} numbers")
    return [check(name, p) for p in parts]


def count(name: str, text: str | None, key: str | None = None) -> int | None:
    """Parse a non-negative integer; with ``key``, one in ``DOMAINS[key]``."""
    if text is None:
        return None
    if key is not None:
        return v.count_in_domain(key, text.strip(), name)
    try:
        n = int(text)
    except ValueError:
        raise ParameterError(name, text, "an integer >= 0") from None
    if n < 0:
        raise ParameterError(name, text, "an integer >= 0")
    return n


def add_loop_arguments(p: argparse.ArgumentParser) -> None:
    """The loop flags of ``vibstab limit``, shared by the commands that take one loop.

    Read them back with :func:`vibstab.cli.cmd_limit.loop_from_args`.
    """
    p.add_argument("--feedback", required=True, metavar="{acceleration,velocity,displacement}")
    nd = p.add_argument_group("non-dimensional form")
    nd.add_argument("--zeta", metavar="Z", help="damping ratio, > 0")
    nd.add_argument("--highpass", metavar="N", help="number of identical high-pass filters")
    nd.add_argument("--alpha", metavar="A[,A2,...]",
                    help="omega_n/omega_c: one value with --highpass N, or one per filter")
    nd.add_argument("--lowpass", metavar="B1[,B2,...]", help="beta = omega_lp/omega_n per filter")
    nd.add_argument("--delay", metavar="TAU", help="normalised delay tau = T/T_n")
    ph = p.add_argument_group("physical form (SI)")
    ph.add_argument("--mass", metavar="KG")
    ph.add_argument("--stiffness", metavar="N_PER_M")
    ph.add_argument("--damping", metavar="NS_PER_M")
    ph.add_argument("--highpass-hz", metavar="F1[,F2,...]", help="high-pass corners in Hz")
    ph.add_argument("--lowpass-hz", metavar="F1[,F2,...]", help="low-pass corners in Hz")
    ph.add_argument("--delay-s", metavar="T", help="delay in seconds")


positive = v.positive
nonnegative = v.nonnegative
