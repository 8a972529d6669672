"""Exact stability limits of a feedback loop.

For a stable open loop (``P = 0``) the closed loop at gain ``g > 0`` is stable
if and only if ``L0(j Omega)``, over the whole Nyquist contour, does not encircle
``-1/g``. The winding number about a point ``x < 0`` of the real axis is counted
from the crossings of the ray ``(-inf, x)``: each crossing at ``0 < Omega < inf``
counts twice (the negative frequencies mirror it), a crossing at ``Omega = 0`` or
``Omega = inf`` once, with sign +1 when the phase increases through it
(counter-clockwise). The gains between consecutive crossings where the count is
zero are the stable gain intervals.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, TypeAlias

import numpy as np

from . import _crossings as cx
from ._factors import Factors
from ._results import REAL, SKIP, DictResult
from .errors import ModelError
from .loop import Loop

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from .approximations import Approximation

LimitsMethod: TypeAlias = Literal["polynomial-roots", "bracketing"]
"""How the crossings were found: exact polynomial roots (rational) or bracketing."""

_PI = math.pi
_EPS = float(np.finfo(float).eps)
MAX_TAIL_WINDOWS = 20000
"""Budget of frequency windows for following the tail of a locus with a delay."""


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


class SIResult:
    """SI views of a result with ``max_gain``, ``critical_frequency`` and ``loop``."""

    max_gain: float | None
    critical_frequency: float | None
    loop: Loop | None

    @property
    def max_gain_si(self) -> float | None:
        """Max gain in SI units (kg, N s/m or N/m); needs a physical plant."""
        if self.max_gain is None or self.loop is None:
            return None
        return self.loop.gain_to_si(self.max_gain)

    @property
    def critical_frequency_hz(self) -> float | None:
        """Critical frequency in Hz; needs a physical plant."""
        if self.critical_frequency is None or self.loop is None:
            return None
        return self.loop.frequency_to_hz(self.critical_frequency)


@dataclass(frozen=True)
class StabilityLimits(SIResult, DictResult):
    """Exact stability limits of a loop, at all positive gains.

    Attributes
    ----------
    feedback, gain_unit : str
        The fed-back quantity and the unit of all gains here.
    crossings : tuple of Crossing
        Crossings of the negative real axis at ``0 < Omega < inf``, by frequency.
    stable_gain_intervals : tuple of (float, float or None)
        Open intervals of normalised gain with a stable closed loop; ``None`` as the
        upper end means unbounded.
    max_gain : float or None
        Upper end of the stable interval that starts at 0 (None if unbounded).
    critical_frequency : float or None
        ``Omega`` at which the loop goes unstable at ``max_gain``.
    stable_for_all_gains : bool
        Whether every gain > 0 gives a stable closed loop.
    method : str
        ``"polynomial-roots"`` or ``"bracketing"``.
    accuracy : float
        Estimated relative error of ``max_gain`` and ``critical_frequency``.
    gain_checked_up_to : float or None
        For loops with a delay: intervals are exact for gains below this value and
        the tail of the locus above it was not enumerated. None when complete.
    low_frequency_limit : complex
        ``L0(j0)``.
    high_frequency_magnitude : float
        ``lim |L0(j Omega)|`` as ``Omega -> inf``.
    approximation : Approximation or None
        The paper's closed form for this set-up, if the loop matches one.
    """

    # the order of the fields is the order of the keys of ``to_dict()`` (the CLI's JSON)
    feedback: str
    gain_unit: str
    stable_for_all_gains: bool
    max_gain: float | None
    critical_frequency: float | None
    stable_gain_intervals: tuple[tuple[float, float | None], ...]
    crossings: tuple[Crossing, ...]
    method: LimitsMethod
    accuracy: float
    gain_checked_up_to: float | None
    low_frequency_limit: complex = field(metadata=REAL)
    high_frequency_magnitude: float
    approximation: Approximation | None = None
    loop: Loop | None = field(default=None, repr=False, compare=False, metadata=SKIP)

    def is_stable(self, gain: float) -> bool:
        """Whether the closed loop is stable at normalised gain ``gain``."""
        return any(lo < gain and (hi is None or gain < hi) for lo, hi in self.stable_gain_intervals)

    def encirclements(self, gain: float) -> int | None:
        """Clockwise encirclements of ``-1`` by ``g L0`` over the whole Nyquist contour.

        ``N = Z - P`` with ``P = 0`` (the open loop is stable), so ``N`` is the number
        of closed-loop poles in the right half-plane; 0 exactly where
        :meth:`is_stable`. Counted from the engine's crossings below ``gain`` (each at
        ``0 < Omega < inf`` twice, once for the mirrored half; ``Omega = 0`` and
        ``Omega = inf`` once). None when the count is unbounded (a loop with a delay
        and ``|L0| -> M > 0``: infinitely many crossings above ``1/M``), when ``gain``
        is above :attr:`gain_checked_up_to`, or without the loop. For a delay loop
        whose tail search stopped early (every further crossing is clockwise at a
        larger gain) the count above the last listed crossing is a lower bound.
        """
        if self.loop is None or gain <= 0.0:
            return None if self.loop is None else 0
        if self.gain_checked_up_to is not None and gain >= self.gain_checked_up_to:
            return None
        f = _factors(self.loop)
        m_inf = self.high_frequency_magnitude
        if f.tau > 0.0 and m_inf > 0.0 and gain >= 1.0 / m_inf:
            return None
        ccw = sum(2 * c.direction for c in self.crossings if c.gain < gain)
        l_zero = self.low_frequency_limit
        if l_zero.real < 0.0 and -1.0 / l_zero.real < gain:
            ccw += _direction(f, 0.0)
        at_inf = f.tau == 0.0 and m_inf > 0.0 and _is_level(f.phase_at_infinity())
        if at_inf and 1.0 / m_inf < gain:
            sc = f.scales()
            ccw += _direction(f, 1e8 * (float(sc.max()) if sc.size else 1.0))
        return -ccw

    def _json_extra(self) -> Iterable[tuple[str, Any, str | None]]:
        """The loop's description and, for a physical plant, the SI views."""
        loop = self.loop
        if loop is None:
            return []
        out: list[tuple[str, Any, str | None]] = [
            ("zeta", loop.plant.zeta, "gain_unit"),
            ("chain", [b.label() for b in loop.chain], "zeta"),
        ]
        if self.feedback == "velocity" and self.max_gain is not None:
            out.append(("max_gain_g_per_c", self.max_gain / loop.plant.zeta, None))
        if loop.plant.is_physical:
            out += [("si_unit", loop.si_unit, None),
                    ("natural_frequency_hz", loop.plant.natural_frequency_hz, None),
                    ("max_gain_si", self.max_gain_si, None),
                    ("critical_frequency_hz", self.critical_frequency_hz, None)]
        return out

    def plot(self, ax: Axes | None = None, gain: float | None = None, **kw: Any) -> Axes:
        """Nyquist locus at ``gain`` (default: the max gain) with the crossings marked.

        See :func:`vibstab.plot.nyquist`; needs matplotlib and the loop.
        """
        from . import plot

        return plot.nyquist(self, ax=ax, gain=gain, **kw)


def _factors(loop: Loop) -> Factors:
    if not loop.is_analytic:
        raise ModelError(
            "this loop has non-analytic (measured) blocks: use the measured-data analysis"
        )
    z, p, k = loop.zpk()
    zeta = loop.plant.zeta
    return Factors(zeros=z, poles=p, k=k, tau=loop.tau, plant_zeta=zeta if zeta < 1.0 else None)


def _direction(f: Factors, w: float) -> int:
    d = float(f.dphase(np.array([w]))[0])
    return 1 if d > 0 else (-1 if d < 0 else 0)


def _is_level(phase: float) -> bool:
    m = round((phase / _PI - 1.0) / 2.0)
    return abs(phase - (2 * m + 1) * _PI) <= 1e-12 * max(1.0, abs(phase))


Event = tuple[float, float, float]
"""A breakpoint of the winding number: (gain, change of the counter-clockwise winding
number about ``-1/g`` as ``g`` passes it, frequency of the crossing)."""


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
        j = i
        total = 0.0
        while j < len(items) and items[j][0] <= g * (1.0 + 1e-12):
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


def stability_limits(loop: Loop, *, method: str = "auto") -> StabilityLimits:
    """Compute the exact stability limits of ``loop`` over all positive gains.

    Parameters
    ----------
    loop : Loop
        The loop; its blocks must be analytic (rational, delay).
    method : {"auto", "polynomial-roots", "bracketing"}
        ``"auto"`` uses polynomial roots for rational loops and bracketing with a
        delay.

    Returns
    -------
    StabilityLimits

    Notes
    -----
    Rational loops: the crossings are the real positive roots of
    ``Im[N(j Omega) D(-j Omega)]``, polished to full precision on the unwrapped
    phase (computed factor by factor). Loops with a delay: recursive subdivision
    with exact enclosures of the phase and of its rate over each interval (each
    factor's phase is monotone), then Brent's method; the tail of the locus is
    followed until ``|L0|`` is provably monotone and every further crossing
    clockwise, so that no later crossing can open a stable interval. If ``|L0|`` tends to
    ``M > 0`` at high frequency with a delay (acceleration feedback without a
    low-pass), all gains ``>= 1/M`` are unstable (the closed loop is of neutral type).

    Examples
    --------
    Eq. (6a): acceleration feedback with one high-pass filter.

    >>> from vibstab import make_loop
    >>> lim = stability_limits(make_loop("acceleration", 0.05, highpass=1, alpha=10.0))
    >>> round(lim.max_gain, 12), round(2 * 0.05 * 10 * (1 + 2 * 0.05 / 10 + 1 / 100), 12)
    (1.02, 1.02)
    >>> lim.critical_frequency  # 1/sqrt(1 + 2 zeta alpha)
    0.7071067811865476
    """
    from .approximations import paper_approximation

    f = _factors(loop)
    if method == "auto":
        method = "polynomial-roots" if f.tau == 0.0 else "bracketing"
    if method not in ("polynomial-roots", "bracketing"):
        raise ModelError(f"unknown method {method!r}")
    if method == "polynomial-roots" and f.tau != 0.0:
        raise ModelError("polynomial-roots needs a rational loop (no delay)")
    if f.relative_degree < 0:
        raise ModelError("the open loop is improper")

    scales = f.scales()
    smin = float(scales.min()) if scales.size else 1.0
    smax = float(scales.max()) if scales.size else 1.0
    m_inf = f.magnitude_at_infinity()
    checked: float | None = None

    if method == "polynomial-roots":
        freqs = cx.polynomial_crossings(f)
    else:
        w_lo = 1e-4 * smin
        w_hi = max(10.0 * smax, 2.0 / f.tau) if f.tau else 1e4 * smax
        freqs = cx.low_tail_crossings(f, w_lo) + cx.bracketed_crossings(f, w_lo, w_hi)
        if f.tau:
            tail, checked = _tail(f, w_hi, freqs)
        else:
            tail = _rational_tail(f, w_hi)
        freqs += tail

    crossings: list[Crossing] = []
    accuracy = 4.0 * _EPS * max(1, f.roots.size)
    events: list[Event] = []
    for w in sorted(freqs):
        if not (w > 0.0 and math.isfinite(w)):
            continue
        mag = _crossing_magnitude(f, w)
        if mag == 0.0:
            continue
        d = _direction(f, w)
        crossings.append(Crossing(frequency=w, real=-mag, direction=d))
        events.append((1.0 / mag, 2.0 * d, w))
        accuracy = max(accuracy, _crossing_accuracy(f, w))

    l_zero = f.value_at_zero()
    if l_zero.real < 0.0:
        events.append((-1.0 / l_zero.real, float(_direction(f, 0.0)), 0.0))
    if f.tau == 0.0 and m_inf > 0.0 and _is_level(f.phase_at_infinity()):
        w_big = 1e8 * smax
        events.append((1.0 / m_inf, float(_direction(f, w_big)), math.inf))
    if f.tau > 0.0 and m_inf > 0.0:
        events.append((1.0 / m_inf, -math.inf, math.inf))

    intervals, max_gain, crit = sweep_winding(events, checked)
    if checked is not None and max_gain is None:
        # the tail was not followed to the end: the limit is at least ``checked``
        max_gain, crit = checked, math.inf
    stable_all = max_gain is None and checked is None
    return StabilityLimits(
        feedback=loop.feedback,
        gain_unit=loop.gain_unit,
        crossings=tuple(crossings),
        stable_gain_intervals=intervals,
        max_gain=max_gain,
        critical_frequency=crit,
        stable_for_all_gains=stable_all,
        method="polynomial-roots" if method == "polynomial-roots" else "bracketing",
        accuracy=accuracy,
        gain_checked_up_to=checked,
        low_frequency_limit=l_zero,
        high_frequency_magnitude=m_inf,
        approximation=paper_approximation(loop),
        loop=loop,
    )


def _crossing_magnitude(f: Factors, w: float) -> float:
    """``|L0|`` at the crossing nearest ``w``, to better than the rounding of ``w``.

    Near a lightly damped resonance ``|L0|`` can change by 1e-11 relative within one
    ulp of the frequency. The phase offset at ``w`` (computed without cancellation)
    gives the sub-ulp distance to the true crossing, and a first-order step in
    ``log |L0|`` carries the magnitude there.
    """
    x = np.array([w])
    phase = float(f.phase(x)[0])
    level = (2 * round((phase / _PI - 1.0) / 2.0) + 1) * _PI
    rate = float(f.dphase(x)[0])
    log_mag = float(f.logmag(x)[0])
    if rate != 0.0:
        log_mag -= float(f.dlogmag(x)[0]) * cx.offset(f, w, level) / rate
    return math.exp(log_mag)


def _crossing_accuracy(f: Factors, w: float) -> float:
    """Estimated relative error of a crossing's frequency and gain.

    The frequency is uncertain by the phase rounding over the phase rate; the gain by
    that times the magnitude slope (the sub-ulp correction of
    :func:`_crossing_magnitude` removes the error of rounding ``w`` itself), plus the
    rounding of the magnitude's factors.
    """
    x = np.array([w])
    rate = abs(float(f.dphase(x)[0]))
    dw = float(f.phase_rounding(x)[0]) / rate if rate > 0.0 else math.inf
    freq_err = max(dw / w, 2.0 * _EPS)
    gain_err = abs(float(f.dlogmag(x)[0])) * dw + 4.0 * _EPS * max(1, f.roots.size)
    return max(freq_err, gain_err)


def _tail(f: Factors, w_hi: float, freqs: list[float]) -> tuple[list[float], float | None]:
    """Crossings above ``w_hi`` for a loop with a delay, until the rest cannot matter.

    Beyond ``w_star`` the magnitude is monotone and every crossing is clockwise, so
    each later crossing only lowers the winding number. The search stops past
    ``w_star`` once the winding number is negative for every gain above the last
    crossing found (every larger gain is then unstable), or, when the magnitude
    rises towards ``M = lim |L0| > 0``, at once (those crossings lie above ``1/M``,
    where the neutral-type closed loop is unstable anyway).

    Returns the crossings and None (complete), or the gain up to which the
    intervals are exact if the window budget ran out.
    """
    out: list[float] = []
    m_inf = f.magnitude_at_infinity()
    w_star = f.rate_negative_from(max(w_hi, 1.01 * f.last_magnitude_turn()))
    width = 4.0 / f.tau
    a = w_hi
    for _ in range(MAX_TAIL_WINDOWS):
        if a >= w_star:
            rising = float(f.dlogmag(np.array([a]))[0]) > 0.0
            if (rising and m_inf > 0.0) or (out and _unstable_beyond(f, freqs + out, m_inf)):
                return out, None
        b = a + max(width, 0.25 * a) if a < w_star else a + width
        if a < w_star < b:
            b = w_star
        cx._search(f, a, b, out)
        a = b
    bound = max(float(np.exp(f.logmag(np.array([a]))[0])), f.magnitude_bound_above(a))
    return out, 1.0 / bound


def _unstable_beyond(f: Factors, freqs: list[float], m_inf: float) -> bool:
    """Whether every gain above the largest crossing gain is unstable.

    True when the winding number from these crossings is nonzero above the gain of
    the crossing with the smallest ``|L0|``.
    """
    w = np.asarray(freqs)
    mags = np.exp(f.logmag(w))
    dirs = np.sign(f.dphase(w))
    order = np.argsort(1.0 / mags)
    gains = (1.0 / mags)[order]
    winding = np.cumsum(2.0 * dirs[order])
    last = gains[-1]
    l_zero = f.value_at_zero()
    total = float(winding[-1])
    if l_zero.real < 0.0 and -1.0 / l_zero.real > last:
        return False  # an endpoint event lies beyond; keep it simple and keep searching
    if m_inf > 0.0 and last >= 1.0 / m_inf:
        return True
    return total < 0.0


def _rational_tail(f: Factors, w_hi: float) -> list[float]:
    """Crossings above ``w_hi`` of a rational loop, by the exact phase limit at infinity."""
    out: list[float] = []
    ph_inf = f.phase_at_infinity()
    a = w_hi
    for _ in range(60):
        pa = float(f.phase(np.array([a]))[0])
        lo, hi = f.phase_range(a, math.inf, pa, ph_inf)
        if not [lev for lev in cx._levels(lo, hi) if abs(lev - ph_inf) > 1e-12]:
            break
        cx._search(f, a, 10.0 * a, out)
        a *= 10.0
    return out
