"""Validators that raise :class:`~vibstab.errors.ParameterError`, and the parameter domains.

:data:`DOMAINS` is the one table of the values vibstab accepts. Each entry is a
closed range chosen inside the region where the engine has been run and checked
against an independent oracle (closed-loop poles ``D + g N`` for rational loops,
a dense argument-principle count for delayed ones), with about a decade of margin
where the check allowed it. Outside a domain the constructors (:class:`~vibstab.Plant`,
the blocks, :func:`~vibstab.make_loop`, :func:`~vibstab.make_physical_loop`,
:func:`~vibstab.margins`) raise a ParameterError naming the parameter, the value and
the range, so every entry point (Python, the CLI, rig files) refuses the same values.

The evidence (``benchmarks/domain_edges.py``; ``docs/notes/issue-10.md`` has the
figures): ``zeta`` from 1e-7 to 1e6 agrees with the double-precision pole oracle at
every edge probed, and at ``zeta = 1e-9`` the critical pole is closer to the imaginary
axis than that oracle resolves (the existing oracle and table tests run the engine
down to 1e-9, hence the lower bound); ``alpha`` from 1e-8 and ``beta`` from 1e-6 up to
1e10 agree, and where the double oracle disagrees (``alpha = 1e8`` at ``zeta = 1e-6``,
1e12, ``beta = 1e-8``) an mpmath oracle at 60 digits sides with the engine; up to 30
identical filters, and chains of 60 blocks, agree; delays of ``tau = 1e-9`` to ``100``
give limits in seconds, while past ``tau = 100`` the number of crossings below the
tail bound grows like ``tau`` times the bandwidth. The searches' own work bounds, not
the domains, decide how long a loop inside them may take.

Examples
--------
>>> in_domain("zeta", 0.05)
0.05
>>> in_domain("zeta", 1e30, name="--zeta")
Traceback (most recent call last):
...
vibstab.errors.ParameterError: --zeta must be a number in [1e-09, 1000] (got 1e+30)
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TypeVar

from .errors import ParameterError

T = TypeVar("T", bound=str)


@dataclass(frozen=True)
class Domain:
    """A closed range of accepted values, optionally with zero as well.

    Attributes
    ----------
    low, high : float
        The bounds, both included.
    zero : bool
        Whether 0 is accepted too (a delay, a filter count).
    integer : bool
        Whether the value must be an integer.
    unit : str
        Unit of the value, for the README table.
    meaning : str
        What the parameter is, for the README table.
    why_zero, why_negative : str
        Added to the message when the value is exactly 0, or below 0 (and refused).
    """

    low: float
    high: float
    zero: bool = False
    integer: bool = False
    unit: str = ""
    meaning: str = ""
    why_zero: str = ""
    why_negative: str = ""

    def allowed(self) -> str:
        """The range in words, as error messages show it."""
        if self.integer:
            return f"an integer in [{self.low:g}, {self.high:g}]"
        rng = f"a number in [{self.low:g}, {self.high:g}]"
        return f"0 or {rng}" if self.zero else rng

    def contains(self, x: float) -> bool:
        """Whether ``x`` is in the domain."""
        if self.zero and x == 0.0:
            return True
        return self.low <= x <= self.high


DOMAINS: dict[str, Domain] = {
    "zeta": Domain(1e-9, 1e3, meaning="damping ratio c / c_crit",
                   why_zero="zeta must be > 0: with zeta = 0 the open loop has poles on the "
                            "imaginary axis and the Nyquist argument does not apply",
                   why_negative="zeta must be > 0: with zeta < 0 the open loop is unstable "
                                "and the Nyquist argument used here does not apply"),
    "alpha": Domain(1e-6, 1e8, meaning="omega_n / omega_c of a high-pass or leaky integrator"),
    "beta": Domain(1e-6, 1e8, meaning="omega_lp / omega_n of a low-pass"),
    "tau": Domain(1e-9, 1e2, zero=True, meaning="normalised delay T / T_n"),
    "gain": Domain(1e-15, 1e15, meaning="normalised gain (g/m, g/c_crit, g/k) for margins"),
    "filter_count": Domain(0, 20, integer=True,
                           meaning="identical filters of one kind (make_loop, --highpass)"),
    "chain_length": Domain(0, 60, integer=True, meaning="blocks in the chain of a Loop"),
    "mass_kg": Domain(1e-9, 1e9, unit="kg", meaning="mass"),
    "stiffness_n_per_m": Domain(1e-6, 1e12, unit="N/m", meaning="stiffness"),
    "damping_ns_per_m": Domain(1e-9, 1e9, unit="N s/m", meaning="viscous damping"),
    "corner_hz": Domain(1e-9, 1e12, unit="Hz",
                        meaning="filter corner; also f_n/f_c or f_c/f_n in the alpha or "
                                "beta domain"),
    "delay_s": Domain(1e-15, 1e6, zero=True, unit="s",
                      meaning="delay; also tau = T f_n in the tau domain"),
    "damping_2nd": Domain(1e-6, 1e3, meaning="damping ratio of a second-order filter"),
    "gain_margin_db": Domain(0.0, 200.0, unit="dB", meaning="required gain margin"),
    "frequency_hz": Domain(1e-9, 1e12, unit="Hz", meaning="a band edge or measured frequency"),
    "magnitude_db": Domain(-300.0, 300.0, unit="dB",
                           meaning="a measured magnitude (CSV column magnitude_db)"),
    "magnitude": Domain(1e-15, 1e15, meaning="abs(real + j imag) of a measured response, "
                                             "or a bound on a measured block's magnitude"),
}
"""The accepted range of each parameter (see the module docstring for the evidence)."""


def as_float(name: str, value: object) -> float:
    """Return ``value`` as a float, or raise naming ``name``."""
    if isinstance(value, bool):
        raise ParameterError(name, value, "a number")
    try:
        out = float(value)  # type: ignore[arg-type,unused-ignore]
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(name, value, "a number") from None
    return out


def in_domain(key: str, value: object, name: str | None = None) -> float:
    """Return ``value`` as a float if it lies in ``DOMAINS[key]``, or raise naming ``name``.

    Parameters
    ----------
    key : str
        A key of :data:`DOMAINS`.
    value : object
        The value as the user gave it (a number or a string).
    name : str, optional
        The name to show, default ``key`` (a CLI flag, a rig-file key).

    Examples
    --------
    >>> in_domain("tau", 0)
    0.0
    >>> in_domain("beta", "1e9")
    Traceback (most recent call last):
    ...
    vibstab.errors.ParameterError: beta must be a number in [1e-06, 1e+08] (got '1e9')
    """
    d = DOMAINS[key]
    label = key if name is None else name
    x = as_float(label, value)
    if not (math.isfinite(x) and d.contains(x)):
        why = d.why_zero if x == 0.0 else d.why_negative if x < 0.0 else ""
        raise ParameterError(label, value, d.allowed(), why)
    return x


def count_in_domain(key: str, value: object, name: str | None = None) -> int:
    """Return ``value`` as an int if it is an integer in ``DOMAINS[key]``, or raise."""
    d = DOMAINS[key]
    label = key if name is None else name
    n: int | None = None
    if not isinstance(value, bool):
        try:
            n = int(value) if isinstance(value, int | str) else None
        except ValueError:
            n = None
        if n is None and hasattr(value, "__index__"):
            n = int(value.__index__())  # numpy integers
    if n is None or not d.low <= n <= d.high:
        raise ParameterError(label, value, d.allowed())
    return n


def derived(key: str, derived_value: float, name: str, value: object, how: str) -> None:
    """Check a quantity derived from the user's input, naming the input.

    Parameters
    ----------
    key : str
        The :data:`DOMAINS` key of the derived quantity.
    derived_value : float
        Its value.
    name, value : str, object
        The input as the user gave it.
    how : str
        How the quantity is derived, for the message (``"zeta = c / (2 sqrt(k m))"``).
    """
    d = DOMAINS[key]
    if not (math.isfinite(derived_value) and d.contains(derived_value)):
        raise ParameterError(
            name, value, f"values giving {key} in [{d.low:g}, {d.high:g}]",
            f"{how} = {derived_value:.6g}",
        )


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
