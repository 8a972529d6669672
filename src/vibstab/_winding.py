"""From crossings to stable gains: the winding number about ``-1/g``.

As the gain ``g`` passes ``1/|L0|`` of a crossing of the negative real axis at
``0 < Omega < inf``, the counter-clockwise winding number of the locus about
``-1/g`` changes by ``+-2`` (the negative frequencies mirror the crossing); a limit
of the locus on that axis at ``Omega = 0`` or ``inf`` changes it by ``+-1``.
:func:`crossing_events` and :func:`limit_events` turn them into :data:`Event`
breakpoints, and :func:`sweep_winding` turns the breakpoints into the stable gain
intervals, where the winding number is 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _crossings as cx
from . import _tolerances as tol
from ._factors import Factors
from ._results import DictResult
from ._types import FloatArray
from .errors import CannotAssessError


@dataclass(frozen=True)
class Crossing(DictResult):
    """A crossing of the negative real axis by ``L0(j Omega)``.

    Attributes
    ----------
    frequency : float
        Normalised frequency ``Omega`` (0 or ``inf`` for the limits).
    real : float
        ``Re L0`` at the crossing (< 0).
    direction : int
        +1 if the locus crosses counter-clockwise (phase increasing with
        frequency, ``Im L0`` going from + to -), -1 if clockwise.
    """

    frequency: float
    real: float
    direction: int

    @property
    def gain(self) -> float:
        """The normalised gain that puts ``-1/g`` on this crossing: ``-1/real``."""
        return -1.0 / self.real


Event = tuple[float, float, float]
"""A breakpoint of the winding number: (gain, change of the counter-clockwise winding
number about ``-1/g`` as ``g`` passes it, frequency of the crossing)."""


def crossing_events(
    f: Factors, freqs: list[float]
) -> tuple[list[Crossing], list[Event], float]:
    """The crossings at ``freqs``, their winding-number events and the accuracy.

    Evaluated on all crossings at once: the magnitude by :func:`crossing_magnitudes`,
    the direction from the sign of the phase rate, the accuracy by
    :func:`crossing_accuracies`.
    """
    accuracy = 4.0 * tol.EPS * max(1, f.roots.size)
    w = np.array(sorted(x for x in freqs if x > 0.0 and math.isfinite(x)), dtype=float)
    if not w.size:
        return [], [], accuracy
    mags = crossing_magnitudes(f, w)
    rates = f.dphase(w)
    if not np.all(np.isfinite(mags) & np.isfinite(rates)):
        raise CannotAssessError("cannot assess: |L0| or its phase rate is not finite at a "
                                "crossing (the loop's scales overflow)")
    accs = crossing_accuracies(f, w, rates)
    crossings: list[Crossing] = []
    events: list[Event] = []
    for wi, mag, rate, acc in zip(w.tolist(), mags.tolist(), rates.tolist(), accs.tolist(),
                                  strict=True):
        if mag == 0.0:
            continue
        d = 1 if rate > 0 else (-1 if rate < 0 else 0)
        crossings.append(Crossing(frequency=wi, real=-mag, direction=d))
        events.append((1.0 / mag, 2.0 * d, wi))
        accuracy = max(accuracy, acc)
    return crossings, events, accuracy


def crossing_magnitudes(f: Factors, w: FloatArray) -> FloatArray:
    """``|L0|`` at the crossings nearest ``w``, to better than the rounding of ``w``.

    Near a lightly damped resonance ``|L0|`` can change by 1e-11 relative within one
    ulp of the frequency. The phase offset at ``w`` (computed without cancellation)
    gives the sub-ulp distance to the true crossing, and a first-order step in
    ``log |L0|`` carries the magnitude there.

    Raises
    ------
    CannotAssessError
        If ``|L0|`` overflows at a crossing (a gain below 1e-308).
    """
    phase = f.phase(w)
    odd = 2 * np.round((phase / math.pi - 1.0) / 2.0) + 1.0  # the level is odd * pi
    rate = f.dphase(w)
    log_mag = f.logmag(w)
    off = f.phase_offset(w, 2 * odd)  # type: ignore[arg-type]
    with np.errstate(divide="ignore", invalid="ignore"):
        step = np.where(rate != 0.0, f.dlogmag(w) * off / rate, 0.0)
    log_mag = log_mag - step
    if np.any(log_mag >= 709.0):
        bad = float(w[np.argmax(log_mag)])
        raise CannotAssessError(f"cannot assess: |L0| overflows (> 1e308) at the crossing "
                                f"at Omega = {bad:.6g}")
    return np.asarray(np.exp(log_mag))


def crossing_accuracies(f: Factors, w: FloatArray, rates: FloatArray) -> FloatArray:
    """Estimated relative error of each crossing's frequency and gain.

    The frequency is uncertain by the phase rounding over the phase rate; the gain by
    that times the magnitude slope (the sub-ulp correction of
    :func:`crossing_magnitudes` removes the error of rounding ``w`` itself), plus the
    rounding of the magnitude's factors.
    """
    rate = np.abs(rates)
    with np.errstate(divide="ignore", invalid="ignore"):
        dw = np.where(rate > 0.0, f.phase_rounding(w) / rate, math.inf)
    freq_err = np.maximum(dw / w, 2.0 * tol.EPS)
    gain_err = np.abs(f.dlogmag(w)) * dw + 4.0 * tol.EPS * max(1, f.roots.size)
    return np.asarray(np.maximum(freq_err, gain_err))


def limit_events(f: Factors) -> list[Event]:
    """Winding-number events of the locus's limits at ``Omega = 0`` and ``inf``.

    A limit on the negative real axis counts once (the negative frequencies do not
    double it). With a delay and ``|L0| -> M > 0`` every gain ``>= 1/M`` is unstable
    (neutral type): an event of weight ``-inf`` there.
    """
    events: list[Event] = []
    l_zero = f.value_at_zero()
    if l_zero.real < 0.0:
        events.append((-1.0 / l_zero.real, float(_direction(f, 0.0)), 0.0))
    m_inf = f.magnitude_at_infinity()
    if f.tau == 0.0 and m_inf > 0.0 and _is_level(f.phase_at_infinity()):
        w_big = 1e8 * f.scale_range()[1]
        events.append((1.0 / m_inf, float(_direction(f, w_big)), math.inf))
    if f.tau > 0.0 and m_inf > 0.0:
        events.append((1.0 / m_inf, -math.inf, math.inf))
    return events


def _direction(f: Factors, w: float) -> int:
    d = float(f.dphase(np.array([w]))[0])
    return 1 if d > 0 else (-1 if d < 0 else 0)


def _is_level(phase: float) -> bool:
    return abs(phase - cx.nearest_level(phase)) <= tol.LEVEL_RTOL * max(1.0, abs(phase))


def sweep_winding(
    events: list[Event], cap: float | None
) -> tuple[tuple[tuple[float, float | None], ...], float | None, float | None]:
    """Stable gain intervals, the max gain and its frequency, from winding-number events.

    The winding number is 0 at small gains; the gains where it is 0 again are stable.
    Events at or above ``cap`` are ignored and the last interval ends at ``cap``. The
    max gain is None when the interval that starts at 0 reaches ``cap``.
    """
    items = sorted(e for e in events if cap is None or e[0] < cap)
    intervals: list[tuple[float, float | None]] = []
    winding = 0.0
    start: float | None = 0.0
    max_gain: float | None = None
    crit: float | None = None
    i = 0
    while i < len(items):
        g = items[i][0]
        j = i + 1
        total = items[i][1]
        while j < len(items) and items[j][0] <= g * (1.0 + tol.SAME_GAIN_RTOL):
            total += items[j][1]
            j += 1
        before = winding
        winding += total
        if before == 0.0 and winding != 0.0:
            if start is not None and start < g:
                intervals.append((start, g))
            if start == 0.0:
                max_gain, crit = g, items[i][2]
            start = None
        elif before != 0.0 and winding == 0.0:
            start = g
        i = j
    if start is not None:
        intervals.append((start, cap))
    return tuple(intervals), max_gain, crit
