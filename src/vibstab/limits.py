"""Exact stability limits of a feedback loop.

For a stable open loop (``P = 0``) the closed loop at gain ``g > 0`` is stable
if and only if ``L0(j Omega)``, over the whole Nyquist contour, does not encircle
``-1/g``. The winding number about a point ``x < 0`` of the real axis is counted
from the crossings of the ray ``(-inf, x)``: each crossing at ``0 < Omega < inf``
counts twice (the negative frequencies mirror it), a crossing at ``Omega = 0`` or
``Omega = inf`` once, with sign +1 when the phase increases through it
(counter-clockwise). The gains between consecutive crossings where the count is
zero are the stable gain intervals.

:func:`stability_limits` chooses where to search (:func:`find_crossings`); the short
cuts of a delay loop's search (the tail rule among them) are in :mod:`vibstab._delay`,
the winding-number sweep in :mod:`vibstab._winding`; their public names are
importable from here too.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, TypeAlias

import numpy as np

from . import _crossings as cx
from . import _tolerances as tol
from ._delay import (
    delay_bounds,
    delay_tail,
    reduced_crossings,
    reducible_region,
    rising_region,
    tail_start,
)
from ._factors import Factors
from ._results import REAL, SKIP, DictResult
from ._types import FloatArray, Method, Quantity
from ._winding import (
    Crossing,
    Event,
    crossing_accuracies,
    crossing_events,
    crossing_magnitudes,
    limit_events,
    sweep_winding,
)
from .errors import CannotAssessError, ModelError, ParameterError
from .loop import Loop

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from .approximations import Approximation

__all__ = [
    "MAX_TAIL_WINDOWS",
    "Crossing",
    "Event",
    "LimitsMethod",
    "SIResult",
    "StabilityLimits",
    "analytic_factors",
    "crossing_accuracies",
    "crossing_events",
    "crossing_magnitudes",
    "delay_tail",
    "find_crossings",
    "limit_events",
    "loop_factors",
    "reduced_crossings",
    "reducible_region",
    "rising_region",
    "stability_limits",
    "sweep_winding",
    "tail_start",
]


LimitsMethod: TypeAlias = Literal["polynomial-roots", "bracketing"]
"""How the crossings were found: exact polynomial roots (rational) or bracketing."""

MAX_TAIL_WINDOWS = tol.MAX_TAIL_WINDOWS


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
        # the limits at 0 and infinity (with a delay, the event at 1/M lies above gain)
        ccw += sum(int(d) for g, d, _ in limit_events(f) if g < gain)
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
    smin, smax = f.scale_range()
    w_lo = tol.LOW_GRID_FACTOR * smin
    freqs = cx.low_tail_crossings(f, w_lo, budget)
    if not f.tau:
        w_hi = tol.RATIONAL_GRID_FACTOR * smax
        freqs += cx.bracketed_crossings(f, w_lo, w_hi, budget)
        return freqs + _rational_tail(f, w_hi, budget), None
    w_mid, w_star = delay_bounds(f)
    freqs += cx.bracketed_crossings(f, w_lo, w_mid, budget)
    tail, checked = delay_tail(f, w_mid, w_star, freqs, budget)
    return freqs + tail, checked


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
