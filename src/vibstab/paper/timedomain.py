"""The loops of Figs 4 and 6 in the time domain: onset of instability and root loci.

For each loop, the impulse response of primary force at 99.9 % and 100.1 % of the
exact max gain (:func:`vibstab.simulate`), the growth rate fitted to it, the rightmost
closed-loop pole (:func:`vibstab.closed_loop_poles`, the delay treated exactly) and the
root locus (:func:`vibstab.root_locus`). The audit compares the time-domain onset with
the frequency-domain limit; the report draws figures ``td4a`` ... ``td6c``.

Notes
-----
A response dominated by the pole ``p`` (normalised, ``p = s/omega_n``) grows as
``exp(2 pi Re(p) t)`` with ``t`` in natural periods, so the slope of ``ln`` of its
peaks against ``t`` is ``2 pi Re(p)``. The fit uses the positive peaks of the
displacement over the second half of the run, once the faster modes have died out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np

from .._types import FloatArray
from ..limits import stability_limits
from .figures import FIGURE_LOOPS, Curve, FigureData, Panel

LOOPS: tuple[str, ...] = ("fig4a", "fig4b", "fig4c", "fig6a", "fig6b", "fig6c")
"""The figures whose loops are studied (Fig. 5's loops are Fig. 6's)."""
FRACTIONS: tuple[float, float] = (0.999, 1.001)
"""The gains, as fractions of the exact max gain (issue 9)."""
MAX_PERIODS = 2000.0
"""Longest run, in natural periods."""


@dataclass(frozen=True)
class Onset:
    """One loop at ``FRACTIONS`` of its max gain: poles against simulated growth.

    ``pole_rate[i]`` is ``2 pi Re(p)`` of the rightmost pole at ``FRACTIONS[i]``,
    ``fitted_rate[i]`` the slope of ``ln`` of the simulated peaks (per natural period),
    ``time`` and ``peaks[i]`` the peaks' times and values, ``certified[i]`` whether the
    pole count was certified against the encirclement count.
    """

    figure: str
    max_gain: float
    gain_unit: str
    duration: float
    pole_rate: tuple[float, float]
    fitted_rate: tuple[float, float]
    stable: tuple[bool, bool]
    certified: tuple[bool, bool]
    time: tuple[FloatArray, FloatArray]
    response: tuple[FloatArray, FloatArray]

    @property
    def onset_confirmed(self) -> bool:
        """Decay below the limit and growth above it, in the poles and the simulation."""
        return (self.fitted_rate[0] < 0.0 < self.fitted_rate[1] and self.stable == (True, False)
                and self.pole_rate[0] < 0.0 < self.pole_rate[1])

    @property
    def rate_error(self) -> float:
        """Largest ``|fitted/pole - 1|`` of the two gains."""
        return max(abs(f / p - 1.0) for f, p in zip(self.fitted_rate, self.pole_rate,
                                                     strict=True))


def _fit_rate(t: FloatArray, x: FloatArray) -> float:
    """Slope of ``ln`` of the positive peaks of ``x`` over the second half of ``t``."""
    i = np.flatnonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]) & (x[1:-1] > 0.0)) + 1
    i = i[t[i] >= 0.5 * t[-1]]
    if i.size < 3:
        return math.nan
    slope, _ = np.polyfit(t[i], np.log(x[i]), 1)
    return float(slope)


@cache
def onset(figure: str) -> Onset:
    """:class:`Onset` of the loop of ``figure`` (one of :data:`LOOPS`)."""
    from ..dynamics import closed_loop_poles, simulate

    loop = FIGURE_LOOPS[figure]
    lim = stability_limits(loop)
    assert lim.max_gain is not None
    poles = [closed_loop_poles(loop, f * lim.max_gain, limits=lim) for f in FRACTIONS]
    rates = [2.0 * math.pi * p.poles[0].real for p in poles]
    duration = float(np.clip(4.0 / min(abs(r) for r in rates), 50.0, MAX_PERIODS))
    sims = [simulate(loop, f * lim.max_gain, input="impulse", duration=duration)
            for f in FRACTIONS]
    return Onset(
        figure, lim.max_gain, loop.gain_unit, duration, (rates[0], rates[1]),
        (_fit_rate(sims[0].time, sims[0].displacement),
         _fit_rate(sims[1].time, sims[1].displacement)),
        (poles[0].stable, poles[1].stable), (poles[0].certified, poles[1].certified),
        (sims[0].time, sims[1].time), (sims[0].displacement, sims[1].displacement))


def _envelope(t: FloatArray, x: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The positive peaks of ``x`` (for a log plot of the envelope)."""
    i = np.flatnonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]) & (x[1:-1] > 0.0)) + 1
    return np.asarray(t[i]), np.asarray(x[i])


def td_figure(figure: str) -> FigureData:
    """Figure ``td<N><letter>``: impulse-response envelopes and the root locus.

    Parameters
    ----------
    figure : str
        One of the paper's figures in :data:`LOOPS` (``"fig4a"`` ... ``"fig6c"``),
        whose loop is simulated at the gains of :data:`FRACTIONS`.
    """
    from ..dynamics import root_locus

    o = onset(figure)
    loop = FIGURE_LOOPS[figure]
    env = []
    for k, (f, style) in enumerate(zip(FRACTIONS, ("-", "--"), strict=True)):
        t, x = _envelope(o.time[k], o.response[k])
        env.append(Curve(f"{100 * f:g} % of g_max: fitted {o.fitted_rate[k]:+.3g}/period, "
                         f"pole {o.pole_rate[k]:+.3g}", t, x, style))
    gains = o.max_gain * np.linspace(0.0, 1.5, 61)[1:]
    rl = root_locus(loop, gains)
    p = rl.poles.ravel()
    p = p[np.isfinite(p)]
    crit = rl.at_max_gain.poles[0] if rl.at_max_gain is not None else complex("nan")
    locus = (Curve(f"poles, 0 < g <= 1.5 g_max ({loop.gain_unit})", np.asarray(p.real),
                   np.asarray(p.imag), "."),
             Curve(f"at g_max: {crit.real:+.2g} + {crit.imag:.5g} j", np.asarray([crit.real]),
                   np.asarray([crit.imag]), "k*"))
    letter = figure[-1]
    fid = f"td{figure[3]}{letter}"
    return FigureData(
        fid, f"{figure.replace('fig', 'Fig. ')}'s loop in the time domain",
        (Panel("impulse response: positive peaks of the displacement", "semilogy",
               "Time (natural periods)", "Displacement peaks (normalised)", tuple(env)),
         Panel("root locus (p = s/omega_n)", "linear", "Re p", "Im p", locus)),
        {"figure": figure, "exact max gain": o.max_gain, "gain_unit": o.gain_unit,
         "duration (periods)": o.duration},
        ("impulse of primary force; rates are d ln(peak)/dt per natural period",),
    )


__all__ = ["FRACTIONS", "LOOPS", "Onset", "onset", "td_figure"]
