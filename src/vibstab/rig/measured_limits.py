"""Stability limits of loops that contain measured blocks.

``L0 = A M``: ``A`` is the analytic part (plant, fed-back quantity, analytic
blocks), known at every frequency; ``M`` the product of the measured blocks, known
only on the measured range ``[Omega_a, Omega_b]`` (the intersection of their
ranges). Inside the range the crossings of the negative real axis come from the
data. Outside it nothing is known about ``M`` but a bound on its magnitude, so a
crossing there cannot be excluded; what can be shown is that it cannot matter below
a gain:

    beyond the range ``|L0| <= B = sup |A| * (bound of prod |M_i|)`` (exact sup of
    the rational ``|A|``, separately below and above), so the ray ``(-inf, -1/g)``
    meets that part of the locus only if ``g >= 1/B``.

The bound of ``|M_i|`` beyond the range is an assumption, stated in every answer
(:mod:`vibstab.rig.measured_bounds`): by default, beyond each end a block's
magnitude does not exceed its value at that end; ``outside="trend"`` follows the
last decade's trend, ``outside="peak"`` takes the peak, and ``strict=True`` uses
only bounds stated with the blocks. The max gain and critical frequency come with
intervals that contain the true limit when the response curves between samples no
more than twice as fast as the samples show and each sample is within its stated
noise of the truth.

Below ``g_checked = 1/B`` the winding number is therefore exact from the
in-range crossings. If the closed loop goes unstable below ``g_checked`` the max
gain is known; otherwise the answer is *cannot assess* (as MATLAB's ``allmargin``
answers ``Stable = NaN``), with the lower bound ``g_checked`` -- never a guess.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .. import _crossings as cx
from .. import _tolerances as tol
from .._factors import Factors
from .._results import SKIP, DictResult
from .._terms import SampledTerm, Terms
from .._types import Quantity
from ..blocks import Block
from ..errors import CannotAssessError, ModelError
from ..limits import (
    Crossing,
    Event,
    SIResult,
    StabilityLimits,
    analytic_factors,
    stability_limits,
    sweep_winding,
)
from ..loop import Loop
from . import measured_bounds as mb
from .measured import Measured
from .measured_bounds import Outside

if TYPE_CHECKING:
    from matplotlib.axes import Axes

POINTS_PER_DECADE = 20
"""Points per decade of the initial partition (added to the measured samples)."""


@dataclass(frozen=True)
class MeasuredLimits(SIResult, DictResult):
    """Stability limits of a loop with measured blocks, from the data.

    Attributes
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        The fed-back quantity.
    gain_unit : str
        The normalised gain unit.
    assessable : bool
        Whether the data decide the max gain. If False, ``max_gain`` is None and
        the closed loop is only known to be stable below ``gain_checked_up_to``.
    max_gain : float or None
        Normalised max gain (upper end of the stable interval from 0).
    critical_frequency : float or None
        Normalised frequency of the crossing that sets it.
    crossings : tuple of Crossing
        In-range crossings of the negative real axis.
    stable_gain_intervals : tuple of (float, float)
        Stable intervals of normalised gain, exact below ``gain_checked_up_to``.
    gain_checked_up_to : float
        ``1/B``: no part of the locus outside the measured range can reach the ray
        ``(-inf, -1/g)`` for ``g`` below it.
    frequency_range : (float, float)
        The measured range ``(Omega_a, Omega_b)``.
    bound_below, bound_above : float
        Bounds ``B`` of ``|L0|`` below and above the range.
    reason : str
        Why the answer is what it is, in words.
    method : {"measured-data"}
        How the limits were found.
    max_gain_interval, critical_frequency_interval : (float, float) or None
        Enclosures of the true max gain and critical frequency (normalised) under
        ``assumption`` (the upper end may be ``inf``); None when not assessable.
    outside : {"end", "trend", "peak"}
        The assumption beyond the measured range (see
        :mod:`vibstab.rig.measured_bounds`).
    strict : bool
        Whether only bounds stated with the blocks were used.
    assumption : str
        What the answer rests on, in words (beyond the range, between samples).
    warnings : tuple of str
        Reasons to doubt the data (a phase step above 90 degrees between samples).
    loop : Loop or None
        The loop (not in :meth:`to_dict`, which adds ``stable_for_all_gains`` and,
        for a physical plant, the SI views).
    """

    feedback: Quantity
    gain_unit: str
    assessable: bool
    max_gain: float | None
    critical_frequency: float | None
    crossings: tuple[Crossing, ...]
    stable_gain_intervals: tuple[tuple[float, float], ...]
    gain_checked_up_to: float
    frequency_range: tuple[float, float]
    bound_below: float
    bound_above: float
    reason: str
    method: Literal["measured-data"] = "measured-data"
    loop: Loop | None = field(default=None, repr=False, compare=False, metadata=SKIP)
    max_gain_interval: tuple[float, float] | None = None
    critical_frequency_interval: tuple[float, float] | None = None
    outside: str = "end"
    strict: bool = False
    assumption: str = ""
    warnings: tuple[str, ...] = ()

    stable_for_all_gains = False

    @property
    def max_gain_si_interval(self) -> tuple[float, float] | None:
        """``max_gain_interval`` in SI units (None for a non-physical plant)."""
        iv = self.max_gain_interval
        if iv is None or self.loop is None or not self.loop.plant.is_physical:
            return None
        return self.loop.gain_to_si(iv[0]), self.loop.gain_to_si(iv[1])

    @property
    def critical_frequency_hz_interval(self) -> tuple[float, float] | None:
        """``critical_frequency_interval`` in Hz (None for a non-physical plant)."""
        iv = self.critical_frequency_interval
        if iv is None or self.loop is None or not self.loop.plant.is_physical:
            return None
        return self.loop.frequency_to_hz(iv[0]), self.loop.frequency_to_hz(iv[1])

    @property
    def frequency_range_hz(self) -> tuple[float, float] | None:
        """The measured range in Hz (None for a non-physical plant)."""
        if self.loop is None or not self.loop.plant.is_physical:
            return None
        a, b = self.frequency_range
        return self.loop.frequency_to_hz(a), self.loop.frequency_to_hz(b)

    def is_stable(self, gain: float) -> bool | None:
        """Whether the closed loop is stable at ``gain``; None when the data cannot tell.

        Parameters
        ----------
        gain : float
            Normalised gain (unit ``gain_unit``, >= 0).
        """
        if gain >= self.gain_checked_up_to:
            return None
        return any(lo < gain < hi for lo, hi in self.stable_gain_intervals)

    def encirclements(self, gain: float) -> int | None:
        """Clockwise encirclements of ``-1`` by ``g L0`` (None when the data cannot tell).

        Counted from the in-range crossings below ``gain`` (twice each: the mirrored
        half of the contour), exact for ``gain < gain_checked_up_to``; None also when
        ``-1/g`` lies on a crossing (a marginal closed loop).

        Parameters
        ----------
        gain : float
            Normalised gain (unit ``gain_unit``).

        Returns
        -------
        int or None
        """
        if gain >= self.gain_checked_up_to or any(c.gain == gain for c in self.crossings):
            return None
        return -sum(2 * c.direction for c in self.crossings if c.gain < gain)

    def gain_margin(self, gain: float) -> float | None:
        """Factor by which ``gain`` can grow before instability (None: cannot tell).

        Parameters
        ----------
        gain : float
            Normalised gain (unit ``gain_unit``, >= 0).
        """
        for lo, hi in self.stable_gain_intervals:
            if lo < gain < hi:
                return None if hi >= self.gain_checked_up_to else hi / gain
        return 0.0 if gain < self.gain_checked_up_to else None

    def _json_extra(self) -> Iterable[tuple[str, Any, str | None]]:
        """``stable_for_all_gains`` (always False) and, for a physical plant, SI views."""
        out: list[tuple[str, Any, str | None]] = [("stable_for_all_gains", False, "gain_unit")]
        loop = self.loop
        if loop is not None and loop.plant.is_physical:
            rng = self.frequency_range_hz
            out += [("si_unit", loop.si_unit, None),
                    ("max_gain_si", self.max_gain_si, None),
                    ("critical_frequency_hz", self.critical_frequency_hz, None),
                    ("gain_checked_up_to_si", loop.gain_to_si(self.gain_checked_up_to), None),
                    ("frequency_range_hz", rng, None),
                    ("max_gain_si_interval", self.max_gain_si_interval, None),
                    ("critical_frequency_hz_interval", self.critical_frequency_hz_interval,
                     None)]
        return out

    def plot(self, ax: Axes | None = None, gain: float | None = None, **kw: Any) -> Axes:
        """Nyquist locus on the measured range with the in-range crossings marked.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; a new figure if None.
        gain : float, optional
            Normalised gain; by default the max gain (half the gain checked when the
            data cannot assess it).
        **kw
            Passed to :func:`vibstab.plot.nyquist`.

        Returns
        -------
        matplotlib.axes.Axes
            Needs matplotlib and the loop.
        """
        from .. import plot

        return plot.nyquist(self, ax=ax, gain=gain, **kw)

    def require_assessable(self) -> MeasuredLimits:
        """Return self, or raise :class:`~vibstab.errors.CannotAssessError`."""
        if not self.assessable:
            raise CannotAssessError(self.reason)
        return self


_analytic_factors = analytic_factors  # the engine's, under the name the tests import


def sup_magnitude(f: Factors, a: float, b: float) -> float:
    """Exact ``sup |A(j w)|`` over ``a <= w <= b`` (``a`` may be 0, ``b`` infinite).

    Notes
    -----
    ``|A(j w)|^2 = N(w)/D(w)`` is a ratio of polynomials; its sup over an interval is
    at an end (or its limit) or at a real root of ``N' D - N D'``.
    """
    cand = [x for x in f.magnitude_turns() if a <= x <= b]
    hi_end = b if math.isfinite(b) else max(1e6 * max(a, 1.0), 1e6 * float(np.max(f.scales(),
                                                                                  initial=1.0)))
    lo_end = a if a > 0.0 else 1e-6 * min(b, float(np.min(f.scales(), initial=1.0)))
    cand.extend(np.geomspace(lo_end, hi_end, 64).tolist())
    vals = [float(np.exp(f.logmag(np.asarray(cand))).max())]
    if a == 0.0:
        vals.append(abs(f.value_at_zero()))
    if math.isinf(b):
        vals.append(f.magnitude_at_infinity())
    return max(vals) * (1.0 + tol.SUP_MAGNITUDE_PAD)


def measured_terms(f: Factors, measured: list[Measured]) -> Terms:
    """The loop as the engine's :class:`~vibstab._terms.Terms`: ``A`` times the data.

    Each measured block becomes a :class:`~vibstab._terms.SampledTerm` with the same
    interpolation as :class:`Measured` (linear in ``ln Omega`` between samples).
    """
    sampled = tuple(SampledTerm.from_samples(m.Omega, m.phase(m.Omega), m.logmag(m.Omega))
                    for m in measured)
    return Terms(f, sampled)


def in_range_crossings(
    terms: Terms, lo: float, hi: float, points_per_decade: int = POINTS_PER_DECADE
) -> list[tuple[float, int]]:
    """Every crossing of the interpolated locus on ``[lo, hi]``, with its direction.

    The engine's one subdivision (:func:`vibstab._crossings.search`) on the union of a
    log grid, every sample and each analytic root's imaginary part: no crossing of the
    interpolated locus is missed, however fast a delay turns the phase.
    """
    n = max(2, int(points_per_decade * math.log10(hi / lo)) + 1)
    parts = [np.geomspace(lo, hi, n), np.abs(terms.roots.imag)]
    parts += [np.exp(s.log_w) for s in terms.sampled]
    grid = np.unique(np.concatenate(parts))
    grid = grid[(grid >= lo) & (grid <= hi)]
    directions: list[int] = []
    found = cx.grid_search(terms, grid, directions, cx.Budget())
    return sorted(zip(found, directions, strict=True))


def measured_limits(
    loop: Loop,
    *,
    points_per_decade: int = POINTS_PER_DECADE,
    outside_magnitude: float | None = None,
    outside: Outside = "end",
    strict: bool = False,
) -> MeasuredLimits:
    """Stability limits of a loop with measured blocks, from the data within their range.

    Parameters
    ----------
    loop : Loop
        A loop whose non-analytic blocks are :class:`~vibstab.rig.Measured`.
    points_per_decade : int, optional
        Points per decade of the initial partition, added to the measured samples;
        intervals are then subdivided where the phase enclosure requires it.
    outside_magnitude : float, optional
        A stated bound of ``prod |M_i|`` on both sides outside the measured range
        (overrides the blocks' bounds).
    outside : {"end", "trend", "peak"}, optional
        The assumption beyond the range for a block without a stated bound: its
        magnitude at that end (default), its last-decade trend, or its peak.
    strict : bool, optional
        Use only bounds stated with the blocks (``max_magnitude_below``,
        ``_above``, ``_outside``): the answer is proved from them alone.

    Returns
    -------
    MeasuredLimits

    Notes
    -----
    The unwrapped phase ``angle A + sum angle M_i`` is searched on the union of the
    samples and a log grid by rigorous subdivision (exact phase and rate enclosures
    of the analytic part, the measured phases being linear in ``ln Omega`` between
    samples); every bracket of an odd multiple of pi is refined by Brent's method on
    the interpolated phase, and ``|L0|`` there is the interpolated magnitude.

    The error of that interpolation is not assumed small: ``max_gain_interval`` and
    ``critical_frequency_interval`` enclose the true limit (see
    ``vibstab.rig.measured_bounds.limit_intervals``). Measured on the issue-15
    acceleration rig (2nd-order low-pass 1 kHz, damping 0.7, and a 200 us delay,
    measured 0.01 Hz-20 kHz, true 4.61695 kg), noise-free: relative width 0.29 at 5
    points per decade, 0.088 at 10, 1.3e-3 at 20, 2.9e-4 at 80, each containing the
    truth (``tests/test_measured_intervals.py``).

    Examples
    --------
    A measured 2nd-order low-pass (1 kHz, damping 0.7; 80 points per decade) and a
    200 us delay in an acceleration loop; the exact limit is 4.61515 kg:

    >>> import numpy as np
    >>> from vibstab import Loop, Plant
    >>> from vibstab.blocks import Delay
    >>> from vibstab.rig import Measured
    >>> plant = Plant.physical(2.9, 4800.0, 36.0)
    >>> fn = plant.natural_frequency_hz
    >>> f = np.geomspace(0.01, 2e4, 504)
    >>> s = 2j * np.pi * f
    >>> wc = 2 * np.pi * 1000.0
    >>> lp = Measured.from_response(f, wc**2 / (s * s + 1.4 * wc * s + wc**2),
    ...                             natural_frequency_hz=fn, normalise=False)
    >>> lim = measured_limits(Loop(plant, "acceleration", (lp, Delay.from_seconds(2e-4, fn))))
    >>> lim.assessable, round(lim.max_gain_si, 3)
    (True, 4.616)
    >>> lo, hi = lim.max_gain_si_interval
    >>> bool(lo <= 4.61515 <= hi), round(hi - lo, 4)
    (True, 0.0019)
    """
    analytic, measured = split_chain(loop)
    f = _analytic_factors(Loop(loop.plant, loop.feedback, analytic))
    lo = max(m.omega_min for m in measured)
    hi = min(m.omega_max for m in measured)
    if not lo < hi:
        raise ModelError("the measured blocks' frequency ranges do not overlap")
    terms = measured_terms(f, measured)
    crossings: list[Crossing] = []
    events: list[Event] = []
    found = in_range_crossings(terms, lo, hi, points_per_decade)
    for w, d in found:
        mag = float(np.exp(terms.logmag(np.array([w]))[0]))
        crossings.append(Crossing(frequency=w, real=-mag, direction=d))
        events.append((1.0 / mag, 2.0 * d, w))
    kw = {"outside": outside, "strict": strict, "outside_magnitude": outside_magnitude,
          "points_per_decade": points_per_decade}
    ass = mb.assess(f, terms, measured, lo, hi, found, **kw)  # type: ignore[arg-type]
    b_low, b_high, cap = ass.bound_below, ass.bound_above, ass.cap
    open_intervals, max_gain, crit = sweep_winding(events, cap)
    if max_gain is not None:
        ass = mb.assess(f, terms, measured, lo, hi, found, max_gain=max_gain,
                        **kw)  # type: ignore[arg-type]
    intervals = tuple((a, cap if b is None else b) for a, b in open_intervals)
    reason = _reason(loop, max_gain, crit, (lo, hi), (b_low, b_high), cap)
    return MeasuredLimits(
        feedback=loop.feedback,
        gain_unit=loop.gain_unit,
        assessable=max_gain is not None,
        max_gain=max_gain,
        critical_frequency=crit,
        crossings=tuple(crossings),
        stable_gain_intervals=intervals,
        gain_checked_up_to=cap,
        frequency_range=(lo, hi),
        bound_below=b_low,
        bound_above=b_high,
        reason=reason,
        loop=loop,
        max_gain_interval=ass.max_gain_interval,
        critical_frequency_interval=ass.critical_frequency_interval,
        outside=outside,
        strict=strict,
        assumption=ass.assumption,
        warnings=ass.warnings,
    )


def split_chain(loop: Loop) -> tuple[tuple[Block, ...], list[Measured]]:
    """The analytic blocks and the measured blocks of ``loop``'s chain.

    Raises
    ------
    ModelError
        If a block is neither analytic nor :class:`Measured`, or none is measured.
    """
    measured: list[Measured] = []
    analytic: list[Block] = []
    for b in loop.chain:
        if b.is_analytic:
            analytic.append(b)
        elif isinstance(b, Measured):
            measured.append(b)
        else:
            raise ModelError(f"unsupported non-analytic block {b.label()}")
    if not measured:
        raise ModelError("the loop has no measured block: use vibstab.stability_limits")
    return tuple(analytic), measured


def _reason(loop: Loop, max_gain: float | None, crit: float | None,
            band: tuple[float, float], bounds: tuple[float, float], cap: float) -> str:
    """Why the measured limits are what they are, in words (Hz and SI when physical)."""
    fn = loop.plant.natural_frequency_hz if loop.plant.is_physical else None
    lo, hi = band
    b_low, b_high = bounds

    def where(w: float) -> str:
        return f"{w * fn:.4g} Hz" if fn is not None else f"Omega = {w:.4g}"

    def gain(g: float) -> str:
        text = f"{g:.4g} {loop.gain_unit}"
        if fn is not None:
            text += f" ({loop.gain_to_si(g):.4g} {loop.si_unit})"
        return text

    if max_gain is not None:
        return (f"the crossing at {where(crit or 0.0)} inside the measured range sets the "
                f"max gain; outside the range ({where(lo)} to {where(hi)}) |L0| <= "
                f"{b_low:.3g} below and {b_high:.3g} above, so no crossing there can act "
                f"below gain {gain(cap)}")
    if cap == 0.0:
        return ("cannot assess: no bound of the measured blocks' magnitude beyond the "
                f"measured range ({where(lo)} to {where(hi)}) is stated, and strict mode "
                "proves nothing without one; state max_magnitude_below/above")
    side = "below" if b_low >= b_high else "above"
    edge = lo if side == "below" else hi
    return (f"cannot assess: the loop is stable for every gain below {gain(cap)}, "
            f"but {side} the measured range (beyond {where(edge)}) "
            f"|L0| may reach {max(bounds):.3g}, so a crossing there may limit the gain; "
            "measure over a wider range")


def loop_limits(loop: Loop, **kw: object) -> StabilityLimits | MeasuredLimits:
    """Exact limits of an analytic loop, or limits from the data for a measured one.

    Dispatches to :func:`vibstab.stability_limits` (analytic blocks only) or
    :func:`measured_limits` (keywords go there).

    Parameters
    ----------
    loop : Loop
        Any loop; analytic blocks only, or with :class:`Measured` blocks.
    **kw
        Keyword arguments of :func:`measured_limits`; ignored for an analytic
        loop.
    """
    if loop.is_analytic:
        return stability_limits(loop)
    return measured_limits(loop, **kw)  # type: ignore[arg-type]


__all__ = ["MeasuredLimits", "in_range_crossings", "loop_limits", "measured_limits",
           "measured_terms", "sup_magnitude"]
