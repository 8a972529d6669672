"""One-line loop constructors: the paper's set-ups (normalised) and a rig's (SI).

Each checks every value against its domain (:data:`vibstab._validate.DOMAINS`) and
builds the :class:`~vibstab.Loop`. :mod:`vibstab.loop` re-exports them, so each
imports the loop's module when it runs, not when this one is imported.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from . import _validate as v
from ._types import QUANTITIES, Quantity
from .blocks import Block, Delay, HighPass, LowPass
from .errors import MissingParameterError, ParameterError, UsageError
from .plant import Plant

if TYPE_CHECKING:
    from .loop import Loop


def make_loop(
    feedback: Quantity,
    zeta: float,
    *,
    highpass: int = 0,
    alpha: float | None = None,
    alphas: Iterable[float] | None = None,
    lowpass: Iterable[float] | float = (),
    delay: float = 0.0,
) -> Loop:
    """Build one of the paper's set-ups in one line (non-dimensional).

    Every value is checked against its domain (:data:`vibstab._validate.DOMAINS`).

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        Fed-back quantity.
    zeta : float
        Damping ratio, > 0.
    highpass : int, optional
        Number of identical first-order high-pass filters of ratio ``alpha``.
    alpha : float, optional
        ``omega_n / omega_c`` of the identical filters.
    alphas : sequence of float, optional
        One high-pass filter per value (instead of ``highpass`` and ``alpha``).
    lowpass : sequence of float, optional
        ``beta = omega_lp / omega_n`` of each first-order low-pass filter.
    delay : float, optional
        Normalised delay ``tau = T / T_n``.

    Examples
    --------
    >>> make_loop("velocity", 0.05, highpass=2, alpha=100.0).describe()
    'velocity feedback, zeta=0.05; high-pass (alpha=100), high-pass (alpha=100)'
    """
    from .loop import Loop

    v.choice("feedback", feedback, QUANTITIES)
    plant = Plant(zeta)
    blocks: list[Block] = []
    if alphas is not None:
        if highpass or alpha is not None:
            raise UsageError("alphas must be given alone, not with highpass and alpha")
        blocks.extend(HighPass(a) for a in _values("alphas", alphas))
    elif highpass:
        if isinstance(highpass, bool) or not isinstance(highpass, int | np.integer):
            raise ParameterError("highpass", highpass, v.DOMAINS["filter_count"].allowed())
        n = v.count_in_domain("filter_count", highpass, "highpass")
        if alpha is None:
            raise MissingParameterError("alpha", "needed with highpass")
        blocks.extend(HighPass(alpha) for _ in range(n))
    blocks.extend(LowPass(b) for b in _values("lowpass", lowpass))
    if v.in_domain("tau", delay, "delay") > 0.0:
        blocks.append(Delay(delay))
    return Loop(plant, feedback, tuple(blocks))


def _values(name: str, values: Iterable[float] | float) -> list[float]:
    """A list of filter parameters from a sequence or a single number, at most a domain's worth.

    A single number is one filter; a string, a mapping or a sequence longer than the
    ``filter_count`` domain is refused.
    """
    if isinstance(values, int | float | np.number) and not isinstance(values, bool):
        return [float(values)]
    if isinstance(values, str | bytes | dict) or not isinstance(values, Iterable):
        raise ParameterError(name, values, "a number or a sequence of numbers")
    out = list(values)
    limit = int(v.DOMAINS["filter_count"].high)
    if len(out) > limit:
        raise ParameterError(f"len({name})", len(out), f"at most {limit} filters")
    return out


def make_physical_loop(
    feedback: Quantity,
    mass_kg: float,
    stiffness_n_per_m: float,
    damping_ns_per_m: float,
    *,
    highpass_hz: Iterable[float] | float = (),
    lowpass_hz: Iterable[float] | float = (),
    delay_s: float = 0.0,
) -> Loop:
    """Build a loop from SI quantities: a rig with first-order filters and a delay.

    ``highpass_hz`` and ``lowpass_hz`` are corners in Hz, one filter each (a single
    number is one filter). Every value is checked against its domain as given
    (:data:`vibstab._validate.DOMAINS`); a corner or delay whose normalised value
    (``alpha``, ``beta``, ``tau``) falls outside its domain is reported in Hz or s.

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        Fed-back quantity.
    mass_kg : float
        Mass ``m`` in kg, in [1e-9, 1e9].
    stiffness_n_per_m : float
        Stiffness ``k`` in N/m, in [1e-6, 1e12].
    damping_ns_per_m : float
        Viscous damping ``c`` in N s/m, in [1e-9, 1e9] (the derived ``zeta`` must be in
        [1e-9, 1000]).
    highpass_hz : float or sequence of float, default ()
        Corner of each first-order high-pass filter in Hz; ``f_n / f_c`` must lie in
        alpha's domain [1e-6, 1e8]. At most 20 filters.
    lowpass_hz : float or sequence of float, default ()
        Corner of each first-order low-pass filter in Hz; ``f_lp / f_n`` must lie in
        beta's domain [1e-6, 1e8]. At most 20 filters.
    delay_s : float, default 0.0
        Pure delay in seconds: 0, or with ``tau = T f_n`` in [1e-9, 100].

    Returns
    -------
    Loop
        The loop around the physical plant (:meth:`Loop.gain_to_si` converts gains).

    Examples
    --------
    The paper's rig (two mounts in parallel) with a 1 Hz charge amplifier and a
    0.1 Hz integrator:

    >>> loop = make_physical_loop("velocity", 2.9, 4800.0, 36.0, highpass_hz=(1.0, 0.1))
    >>> loop.si_unit
    'N s/m'
    """
    from .loop import Loop

    v.choice("feedback", feedback, QUANTITIES)
    plant = Plant.physical(mass_kg, stiffness_n_per_m, damping_ns_per_m)
    fn = plant.natural_frequency_hz
    blocks: list[Block] = [
        HighPass.from_corner_hz(f, fn, name=f"highpass_hz[{i}]")
        for i, f in enumerate(_values("highpass_hz", highpass_hz))
    ]
    blocks.extend(LowPass.from_corner_hz(f, fn, name=f"lowpass_hz[{i}]")
                  for i, f in enumerate(_values("lowpass_hz", lowpass_hz)))
    if v.in_domain("delay_s", delay_s) > 0.0:
        blocks.append(Delay.from_seconds(delay_s, fn))
    return Loop(plant, feedback, tuple(blocks))
