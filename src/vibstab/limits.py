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
from . import _tolerances as tol
from ._factors import Factors
from ._results import REAL, SKIP, DictResult
from ._types import FloatArray, Method, Quantity
from .errors import CannotAssessError, ModelError, ParameterError
from .loop import Loop

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from .approximations import Approximation

LimitsMethod: TypeAlias = Literal["polynomial-roots", "bracketing"]
"""How the crossings were found: exact polynomial roots (rational) or bracketing."""

MAX_TAIL_WINDOWS = tol.MAX_TAIL_WINDOWS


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
    feedback : {"acceleration", "velocity", "displacement"}
        The fed-back quantity.
    gain_unit : str
        The unit of all gains here (``"g/m"``, ``"g/c_crit"`` or ``"g/k"``).
    stable_for_all_gains : bool
        Whether every gain > 0 gives a stable closed loop.
    max_gain : float or None
        Upper end of the stable interval that starts at 0 (None if unbounded).
    critical_frequency : float or None
        ``Omega`` at which the loop goes unstable at ``max_gain``.
    stable_gain_intervals : tuple of (float, float or None)
        Open intervals of normalised gain with a stable closed loop; ``None`` as the
        upper end means unbounded.
    crossings : tuple of Crossing
        Crossings of the negative real axis at ``0 < Omega < inf``, by frequency.
    method : {"polynomial-roots", "bracketing"}
        How the crossings were found.
    accuracy : float
        Estimated relative error of ``max_gain`` and ``critical_frequency``.
    gain_checked_up_to : float or None
        For loops with a delay: intervals are exact for gains below this value and
        the tail of the locus above it was not enumerated. None when complete.
    low_frequency_limit : complex
        ``L0(j0)`` (its real part in :meth:`to_dict`).
    high_frequency_magnitude : float
        ``lim |L0(j Omega)|`` as ``Omega -> inf``.
    approximation : Approximation or None
        The paper's closed form for this set-up, if the loop matches one.
    loop : Loop or None
        The loop (not compared, not in :meth:`to_dict`).

    Notes
    -----
    :meth:`to_dict` is the JSON of ``vibstab limit --json``: the fields in this
    order (non-finite numbers as null), with ``zeta`` and ``chain`` after
    ``gain_unit``, ``max_gain_g_per_c`` for velocity feedback and the SI views
    (``si_unit``, ``natural_frequency_hz``, ``max_gain_si``,
    ``critical_frequency_hz``) for a physical plant at the end.
    """

    # the order of the fields is the order of the keys of ``to_dict()`` (the CLI's JSON)
    feedback: Quantity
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
        """Whether the closed loop is stable at normalised gain ``gain``.

        Parameters
        ----------
        gain : float
            Normalised gain (unit ``gain_unit``).
        """
        return any(lo < gain and (hi is None or gain < hi) for lo, hi in self.stable_gain_intervals)

    def encirclements(self, gain: float) -> int | None:
        """Clockwise encirclements of ``-1`` by ``g L0`` over the whole Nyquist contour.

        ``N = Z - P`` with ``P = 0`` (the open loop is stable), so ``N`` is the number
        of closed-loop poles in the right half-plane; 0 exactly where
        :meth:`is_stable`. Counted from the engine's crossings below ``gain`` (each at
        ``0 < Omega < inf`` twice, once for the mirrored half; ``Omega = 0`` and
        ``Omega = inf`` once). None when the count is unbounded (a loop with a delay
        and ``|L0| -> M > 0``: infinitely many crossings above ``1/M``), when ``gain``
        is above ``gain_checked_up_to``, when ``-1/g`` lies on a crossing (the
        closed loop is marginal there), or without the loop. For a delay loop the
        limits list the crossings only up to the one that settles every larger gain;
        the crossings that count at ``gain`` (those with ``|L0| >= 1/g``, all below
        the last frequency where ``|L0| = 1/g``) are completed by the same bracketed
        search beyond the last listed one.

        Parameters
        ----------
        gain : float
            Normalised gain (unit ``gain_unit``).

        Returns
        -------
        int or None
        """
        if self.loop is None or gain <= 0.0:
            return None if self.loop is None else 0
        if self.gain_checked_up_to is not None and gain >= self.gain_checked_up_to:
            return None
        f = loop_factors(self.loop)
        m_inf = self.high_frequency_magnitude
        if f.tau > 0.0 and m_inf > 0.0 and gain >= 1.0 / m_inf:
            return None
        crossings = self._crossings_up_to(f, gain)
        if any(c.gain == gain for c in crossings):
            return None
        ccw = sum(2 * c.direction for c in crossings if c.gain < gain)
        l_zero = self.low_frequency_limit
        if l_zero.real < 0.0 and -1.0 / l_zero.real < gain:
            ccw += _direction(f, 0.0)
        at_inf = f.tau == 0.0 and m_inf > 0.0 and _is_level(f.phase_at_infinity())
        if at_inf and 1.0 / m_inf < gain:
            sc = f.scales()
            ccw += _direction(f, 1e8 * (float(sc.max()) if sc.size else 1.0))
        return -ccw

    def _crossings_up_to(self, f: Factors, gain: float) -> tuple[Crossing, ...]:
        """The crossings with ``|L0| >= 1/gain``, listed or found beyond the list.

        A delay loop's crossings between the last listed one and the last frequency
        where ``|L0| = 1/gain`` are found by the engine's bracketed search.
        """
        if f.tau == 0.0:
            return self.crossings
        listed = np.sort([c.frequency for c in self.crossings])
        last = float(listed[-1]) if listed.size else 0.0
        found: list[float] = []
        region = reducible_region(f)
        if region is not None:
            # the clockwise crossings a reduced region does not list (found again here)
            found += cx.bracketed_crossings(f, *region)
        w_g = max(f.magnitude_crossings(1.0 / gain), default=0.0)
        if w_g > last:
            found += cx.bracketed_crossings(f, last, w_g)
        new = [w for w in found if not _near(listed, w)]
        more, _, _ = crossing_events(f, new)
        return self.crossings + tuple(more)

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

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; a new figure if None.
        gain : float, optional
            Normalised gain; the max gain by default (1 if stable for all gains).
        **kw
            Passed to :func:`vibstab.plot.nyquist` (``Omega``, ``mirror``, line style).

        Returns
        -------
        matplotlib.axes.Axes
            Needs matplotlib and the loop.
        """
        from . import plot

        return plot.nyquist(self, ax=ax, gain=gain, **kw)


def loop_factors(loop: Loop) -> Factors:
    """The analytic loop as :class:`~vibstab._factors.Factors` (what the engine searches).

    Raises
    ------
    ParameterError
        If ``loop`` is not a :class:`~vibstab.Loop`.
    ModelError
        If it has non-analytic (measured) blocks.
    """
    if not isinstance(loop, Loop):
        raise ParameterError("loop", type(loop).__name__, "a vibstab.Loop",
                             "build one with vibstab.make_loop or vibstab.Loop")
    if not loop.is_analytic:
        raise ModelError(
            "this loop has non-analytic (measured) blocks: use the measured-data analysis"
        )
    return analytic_factors(loop)


def analytic_factors(loop: Loop) -> Factors:
    """Factors of the analytic blocks of ``loop`` (measured blocks must be left out)."""
    z, p, k = loop.zpk()
    zeta = loop.plant.zeta
    return Factors(zeros=z, poles=p, k=k, tau=loop.tau, plant_zeta=zeta if zeta < 1.0 else None)


def _near(sorted_w: FloatArray, w: float) -> bool:
    """Whether ``w`` is within 1e-9 relative of a frequency of ``sorted_w``."""
    i = int(np.searchsorted(sorted_w, w))
    return any(abs(sorted_w[j] - w) <= 1e-9 * w for j in (i - 1, i) if 0 <= j < sorted_w.size)


def _direction(f: Factors, w: float) -> int:
    d = float(f.dphase(np.array([w]))[0])
    return 1 if d > 0 else (-1 if d < 0 else 0)


def _is_level(phase: float) -> bool:
    return abs(phase - cx.nearest_level(phase)) <= tol.LEVEL_RTOL * max(1.0, abs(phase))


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


def stability_limits(loop: Loop, *, method: Method = "auto") -> StabilityLimits:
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

    Raises
    ------
    ParameterError
        If ``loop`` is not a :class:`~vibstab.Loop` or ``method`` is unknown.
    ModelError
        If the loop has measured blocks, is improper, or ``polynomial-roots`` is asked
        for a loop with a delay.
    CannotAssessError
        If a search exceeds its work bound (see :mod:`vibstab._tolerances`): a delay
        of thousands of natural periods, say.

    Notes
    -----
    Rational loops: the crossings are the real positive roots of
    ``Im[N(j Omega) D(-j Omega)]``, polished to full precision on the unwrapped
    phase (computed factor by factor). Loops with a delay: recursive subdivision
    with exact enclosures of the phase and of its rate over each interval (each
    factor's phase is monotone), then Brent's method, up to the frequency where the
    tail is proved monotone; past it the tail rule of ``delay_tail`` stops at the
    first crossing that settles every larger gain. If ``|L0|`` tends to ``M > 0`` at
    high frequency with a delay (acceleration feedback without a low-pass), all gains
    ``>= 1/M`` are unstable (the closed loop is of neutral type).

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

    f = loop_factors(loop)
    chosen = _choose_method(f, method)
    budget = cx.Budget()
    reduced = reduced_crossings(f, budget) if chosen == "bracketing" and f.tau > 0.0 else None
    if reduced is not None:
        freqs, checked, g_r = reduced
        crossings, events, accuracy = crossing_events(f, freqs)
        intervals, max_gain, crit = sweep_winding(events + limit_events(f), checked)
        if not all(hi is not None and hi <= g_r for _, hi in intervals):
            reduced = None  # a stable interval above the reduced region's gains: search it
    if reduced is None:
        freqs, checked = find_crossings(f, chosen, budget)
        crossings, events, accuracy = crossing_events(f, freqs)
        intervals, max_gain, crit = sweep_winding(events + limit_events(f), checked)
    if checked is not None and max_gain is None:
        # the tail was not followed to the end: the limit is at least ``checked``
        max_gain, crit = checked, math.inf
    return StabilityLimits(
        feedback=loop.feedback,
        gain_unit=loop.gain_unit,
        crossings=tuple(crossings),
        stable_gain_intervals=intervals,
        max_gain=max_gain,
        critical_frequency=crit,
        stable_for_all_gains=max_gain is None and checked is None,
        method=chosen,
        accuracy=accuracy,
        gain_checked_up_to=checked,
        low_frequency_limit=f.value_at_zero(),
        high_frequency_magnitude=f.magnitude_at_infinity(),
        approximation=paper_approximation(loop),
        loop=loop,
    )


def _choose_method(f: Factors, method: str) -> LimitsMethod:
    """The method to use for ``f``; refuses an unknown or unsuitable one."""
    if method == "auto":
        method = "polynomial-roots" if f.tau == 0.0 else "bracketing"
    if method not in ("polynomial-roots", "bracketing"):
        raise ParameterError("method", method, "'auto', 'polynomial-roots' or 'bracketing'")
    if method == "polynomial-roots" and f.tau != 0.0:
        raise ModelError("polynomial-roots needs a rational loop (no delay)")
    if f.relative_degree < 0:
        raise ModelError("the open loop is improper")
    return "polynomial-roots" if method == "polynomial-roots" else "bracketing"


def _scale_range(f: Factors) -> tuple[float, float]:
    """Smallest and largest modulus of the nonzero roots (1, 1 if none)."""
    scales = f.scales()
    if not scales.size:
        return 1.0, 1.0
    return float(scales.min()), float(scales.max())


def find_crossings(
    f: Factors, method: LimitsMethod, budget: cx.Budget | None = None
) -> tuple[list[float], float | None]:
    """Every crossing frequency that can matter, and the gain checked up to (or None).

    Rational loops by ``method`` (polynomial roots, or bracketing up to ``1e4`` times
    the largest root modulus and then by the exact phase limit at infinity); loops
    with a delay by bracketing up to where the tail is monotone, then
    :func:`delay_tail`.
    """
    if method == "polynomial-roots":
        return cx.polynomial_crossings(f), None
    smin, smax = _scale_range(f)
    w_lo = tol.LOW_GRID_FACTOR * smin
    freqs = cx.low_tail_crossings(f, w_lo, budget)
    if not f.tau:
        w_hi = tol.RATIONAL_GRID_FACTOR * smax
        freqs += cx.bracketed_crossings(f, w_lo, w_hi, budget)
        return freqs + _rational_tail(f, w_hi, budget), None
    w_mid, w_star = _delay_bounds(f)
    freqs += cx.bracketed_crossings(f, w_lo, w_mid, budget)
    tail, checked = delay_tail(f, w_mid, w_star, freqs, budget)
    return freqs + tail, checked


def _delay_bounds(f: Factors) -> tuple[float, float]:
    """``(w_mid, w_star)``: where the full search of a delay loop ends, and the tail start."""
    smin, smax = _scale_range(f)
    w_star = tail_start(f)
    w_lo = tol.LOW_GRID_FACTOR * smin
    return max(w_lo, min(w_star, max(10.0 * smax, 2.0 / f.tau), tol.MAX_FREQUENCY)), w_star


def rising_region(f: Factors, w_lo: float, w_hi: float) -> tuple[float, float] | None:
    """An interval of ``[w_lo, w_hi]`` where ``|L0|`` rises and the phase falls, or None.

    ``[w_a, w_r]`` between the last two stationary points of ``|L0|`` below ``w_hi`` (or
    from ``w_lo``), where ``|L0(w_r)| > |L0(w_a)|``, the phase rate is provably
    negative (:meth:`Factors.rate_bounds`) and at least
    :data:`~vibstab._tolerances.RISING_MIN_CROSSINGS` levels are crossed.
    """
    turns = [t for t in f.magnitude_turns() if w_lo < t < w_hi]
    if not turns:
        return None
    w_r = turns[-1]
    w_a = turns[-2] if len(turns) > 1 else w_lo
    lm = f.logmag(np.array([w_a, w_r]))
    if not lm[1] > lm[0] or not f.rate_bounds(w_a, w_r)[1] < 0.0:
        return None
    if cx.count_levels(f.phase1(w_r), f.phase1(w_a)) < tol.RISING_MIN_CROSSINGS:
        return None
    return w_a, w_r


def reducible_region(f: Factors) -> tuple[float, float] | None:
    """The :func:`rising_region` that :func:`reduced_crossings` reduces (delay loops)."""
    if f.tau <= 0.0:
        return None
    w_lo = tol.LOW_GRID_FACTOR * _scale_range(f)[0]
    return rising_region(f, w_lo, _delay_bounds(f)[0])


def reduced_crossings(
    f: Factors, budget: cx.Budget | None = None
) -> tuple[list[float], float | None, float] | None:
    """The crossings of a delay loop with its rising region reduced to one, or None.

    In :func:`rising_region` ``[w_a, w_r]`` every crossing is clockwise (the phase
    falls) and, ``|L0|`` rising, its gain is smaller than that of every crossing before
    it: the last crossing there has the smallest gain ``g_r`` and the others lie above
    it. They can only subtract from the winding number, so the stable intervals found
    without them are exact below ``g_r``, and above ``g_r`` wherever the winding
    number is already negative. The caller must check that no stable interval found
    extends above ``g_r`` (else search the region in full).

    Returns
    -------
    (freqs, checked, g_r) or None
        None when the loop has no such region (or no crossing in it).
    """
    smin, _ = _scale_range(f)
    w_lo = tol.LOW_GRID_FACTOR * smin
    w_mid, w_star = _delay_bounds(f)
    region = reducible_region(f)
    if region is None:
        return None
    w_a, w_r = region
    level = (2 * math.ceil((f.phase1(w_r) / math.pi - 1.0) / 2.0) + 1) * math.pi
    kept = cx.bracketed_root(f, w_a, w_r, level) if f.phase1(w_a) >= level else None
    if kept is None:
        return None
    freqs = cx.low_tail_crossings(f, w_lo, budget)
    if w_a > w_lo:
        freqs += cx.bracketed_crossings(f, w_lo, w_a, budget)
    freqs += [kept, *cx.bracketed_crossings(f, w_r, w_mid, budget)]
    tail, checked = delay_tail(f, w_mid, w_star, freqs, budget)
    g_r = 1.0 / float(crossing_magnitudes(f, np.array([kept]))[0])
    return freqs + tail, checked, g_r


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
        w_big = 1e8 * _scale_range(f)[1]
        events.append((1.0 / m_inf, float(_direction(f, w_big)), math.inf))
    if f.tau > 0.0 and m_inf > 0.0:
        events.append((1.0 / m_inf, -math.inf, math.inf))
    return events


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


def tail_start(f: Factors) -> float:
    """``w_star``: beyond it ``|L0|`` is monotone and the phase rate negative (delay).

    ``|L0|^2`` is a ratio of polynomials, monotone beyond the largest real root of the
    numerator of its derivative (:meth:`Factors.last_magnitude_turn`); the phase rate
    is ``sum`` of the factors' rates ``- 2 pi tau``, negative once the increasing
    factors' rates, bounded by :meth:`Factors.rate_negative_from`, fall below
    ``2 pi tau``.
    """
    return f.rate_negative_from(1.01 * f.last_magnitude_turn())


def delay_tail(
    f: Factors,
    w_from: float,
    w_star: float,
    freqs: list[float],
    budget: cx.Budget | None = None,
) -> tuple[list[float], float | None]:
    """Crossings above ``w_from`` of a loop with a delay, up to the one that settles it.

    Parameters
    ----------
    f : Factors
        The loop (``tau > 0``).
    w_from : float
        Where the search of ``freqs`` stopped.
    w_star : float
        :func:`tail_start`: beyond it ``|L0|`` is monotone and the phase decreasing.
    freqs : list of float
        The crossings below ``w_from``.
    budget : Budget, optional
        Work bound of the subdivision.

    Returns
    -------
    crossings : list of float
        The tail crossings that can matter.
    checked : float or None
        None when complete; else the gain up to which the intervals are exact (the
        window budget :data:`~vibstab._tolerances.MAX_TAIL_WINDOWS` ran out first).

    Notes
    -----
    The tail rule, and why it is exact. Write ``W(g)`` for the counter-clockwise
    winding number of the locus about ``-1/g``; with a stable open loop the closed
    loop has ``-W(g) >= 0`` unstable poles, so ``W(g) <= 0`` for every gain, and the
    gain is stable exactly where ``W(g) = 0``. ``W`` changes only at the gains
    ``1/|L0|`` of the crossings (by ``+-2``) and of the limits at 0 and infinity.

    Beyond ``w_star`` the phase decreases, so every crossing there is clockwise
    (``-2``), and ``|L0|`` is monotone:

    * if ``|L0|`` *rises* towards ``M = lim |L0| > 0``, each tail crossing lies at a
      gain above ``1/M``, where the neutral-type closed loop is unstable anyway: no
      tail crossing can matter and the search stops at ``w_star``;
    * if ``|L0|`` *falls*, the tail crossings' gains increase with frequency. Let
      ``G`` be the largest gain of all events found so far. Once the cumulative
      winding over all found events is negative at ``G``, every gain above ``G`` is
      unstable: later events are tail crossings, each subtracts 2, so ``W`` stays
      negative. The search stops there. It stops at the latest at the first tail
      crossing whose gain exceeds every gain found before it: just below that gain
      ``W = W_total <= 0`` (every earlier event counted), so just above it
      ``W <= -2``. Below ``G`` every event has been found, so the intervals are
      exact. In the usual case the earlier events end at ``W = 0`` and the first
      tail crossing settles it: only the first crossing of the tail can matter.

    Windows are ``4/tau`` wide past ``w_star`` (about 0.6 crossings each; at most a
    decade when the delay turns the phase slowly); below it they grow geometrically,
    so an unbounded tail cannot hold the search. No window goes above
    :data:`~vibstab._tolerances.MAX_FREQUENCY`.
    """
    out: list[float] = []
    m_inf = f.magnitude_at_infinity()
    width = 4.0 / f.tau
    a = w_from
    # past w_star |L0| is monotone: it rises iff its limit exceeds its value at w_star
    rising = (math.isfinite(w_star) and m_inf > 0.0
              and m_inf > float(np.exp(f.logmag(np.array([w_star]))[0])))
    for _ in range(tol.MAX_TAIL_WINDOWS):
        if a >= w_star and (rising or (out and _unstable_beyond(f, freqs + out, m_inf))):
            return out, None
        b = a + max(width, 0.25 * a) if a < w_star else a + min(width, 9.0 * a)
        if a < w_star < b:
            b = w_star
        if not b <= tol.MAX_FREQUENCY or b <= a:
            break
        cx.search(f, a, b, out, None, budget)
        a = b
    here = float(np.exp(f.logmag(np.array([a]))[0]))
    falling = a >= w_star and not rising
    # beyond w_star a falling |L0| is bounded by its value at a; else by the rational bound
    bound = here if falling else max(here, f.magnitude_bound_above(a))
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


def _rational_tail(f: Factors, w_hi: float, budget: cx.Budget | None = None) -> list[float]:
    """Crossings above ``w_hi`` of a rational loop, by the exact phase limit at infinity."""
    out: list[float] = []
    ph_inf = f.phase_at_infinity()
    a = w_hi
    for _ in range(60):
        pa = float(f.phase(np.array([a]))[0])
        lo, hi = f.phase_range(a, math.inf, pa, ph_inf)
        if not [lev for lev in cx.odd_levels(lo, hi) if abs(lev - ph_inf) > tol.LEVEL_RTOL]:
            return out
        if 10.0 * a > tol.MAX_FREQUENCY:
            break
        cx.search(f, a, 10.0 * a, out, None, budget)
        a *= 10.0
    raise CannotAssessError(f"cannot assess: the phase has not settled by Omega = {a:.3g} "
                            "(the loop's time scales are too far apart)")
