"""Gain, phase and delay margins of a loop at a given gain."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _validate as v
from ._results import SKIP, DictResult
from .limits import StabilityLimits, loop_factors, stability_limits
from .loop import Loop

if TYPE_CHECKING:
    from matplotlib.axes import Axes


@dataclass(frozen=True)
class Margins(DictResult):
    """Stability margins of a loop at normalised gain ``gain``.

    Attributes
    ----------
    gain : float
        The normalised gain analysed.
    stable : bool
        Whether the closed loop is stable at ``gain``.
    gain_margin : float or None
        Factor by which the gain can grow before instability (None: unbounded).
    gain_margin_db : float or None
        ``20 log10(gain_margin)``.
    lower_gain_margin : float or None
        Factor (< 1) by which the gain can shrink before instability, when the
        stable interval does not start at 0.
    phase_margin_deg : float or None
        ``180 deg + angle L`` at the gain crossover with the smallest absolute
        margin (None if ``|g L0| = 1`` nowhere).
    crossover_frequency : float or None
        ``Omega`` of that crossover.
    delay_margin : float or None
        Smallest extra normalised delay ``tau`` that destabilises the loop (None if
        no crossover; 0 when unstable).
    crossovers : tuple of float
        All gain crossover frequencies (not in :meth:`to_dict`, the CLI's JSON).
    loop : Loop or None
        The loop analysed (for :meth:`plot`).
    """

    gain: float
    stable: bool
    gain_margin: float | None
    gain_margin_db: float | None
    lower_gain_margin: float | None
    phase_margin_deg: float | None
    crossover_frequency: float | None
    delay_margin: float | None
    crossovers: tuple[float, ...] = field(metadata=SKIP)
    loop: Loop | None = field(default=None, repr=False, compare=False, metadata=SKIP)

    def plot(self, ax: Axes | None = None, **kw: Any) -> Axes:
        """Nyquist locus near ``-1`` with the gain and phase margins drawn.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; a new figure if None.
        **kw
            Passed to :func:`vibstab.plot.margins` (``Omega``, line style).

        Returns
        -------
        matplotlib.axes.Axes
            Needs matplotlib and the loop.
        """
        from . import plot

        return plot.margins(self, ax=ax, **kw)


def margins(loop: Loop, gain: float, limits: StabilityLimits | None = None) -> Margins:
    """Gain, phase and delay margins of ``loop`` at normalised gain ``gain``.

    Parameters
    ----------
    loop : Loop
        The loop (analytic blocks only).
    gain : float
        Normalised gain (``g/m``, ``g/c_crit`` or ``g/k``), > 0.
    limits : StabilityLimits, optional
        Precomputed limits of ``loop``, to avoid recomputing them.

    Notes
    -----
    The gain margins come from the exact stable gain intervals. Gain crossovers
    solve ``|L0(j Omega)| = 1/g`` by polynomial roots (a delay does not change the
    magnitude). The delay margin at a crossover ``Omega_k`` is the extra lag
    ``((angle L + pi) mod 2 pi)`` divided by ``2 pi Omega_k``.

    Examples
    --------
    >>> from vibstab import make_loop
    >>> m = margins(make_loop("velocity", 0.05, highpass=2, alpha=10.0), gain=5.0)
    >>> m.stable, m.gain_margin > 1
    (True, True)
    """
    g = v.in_domain("gain", gain)
    lim = limits if limits is not None else stability_limits(loop)
    f = loop_factors(loop)
    stable = lim.is_stable(g)
    gm: float | None = None
    lower: float | None = None
    if stable:
        for lo, hi in lim.stable_gain_intervals:
            if lo < g and (hi is None or g < hi):
                gm = None if hi is None else hi / g
                lower = lo / g if lo > 0.0 else None
    else:
        nxt = [hi for lo, hi in lim.stable_gain_intervals if hi is not None and hi <= g]
        gm = max(nxt) / g if nxt else 0.0
    cross = f.magnitude_crossings(1.0 / g)
    pm_deg: float | None = None
    w_pm: float | None = None
    dm: float | None = None
    if cross:
        ph = f.phase(np.asarray(cross))
        pm = np.mod(ph + math.pi + math.pi, 2.0 * math.pi) - math.pi  # in [-pi, pi)
        i = int(np.argmin(np.abs(pm)))
        pm_deg = float(np.degrees(pm[i]))
        w_pm = float(cross[i])
        lag = np.mod(ph + math.pi, 2.0 * math.pi)
        dm = float(np.min(lag / (2.0 * math.pi * np.asarray(cross)))) if stable else 0.0
    gm_db = None if gm is None else (20.0 * math.log10(gm) if gm > 0 else -math.inf)
    return Margins(
        gain=g,
        stable=stable,
        gain_margin=gm,
        gain_margin_db=gm_db,
        lower_gain_margin=lower,
        phase_margin_deg=pm_deg,
        crossover_frequency=w_pm,
        delay_margin=dm,
        crossovers=tuple(cross),
        loop=loop,
    )
