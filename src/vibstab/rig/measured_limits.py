"""Stability limits of loops that contain measured blocks.

``L0 = A M``: ``A`` is the analytic part (plant, fed-back quantity, analytic
blocks), known at every frequency; ``M`` the product of the measured blocks, known
only on the measured range ``[Omega_a, Omega_b]`` (the intersection of their
ranges). Inside the range the crossings of the negative real axis come from the
data. Outside it nothing is known about ``M`` but a bound on its magnitude, so a
crossing there cannot be excluded; what can be shown is that it cannot matter below
a gain:

    beyond the range ``|L0| <= B = sup |A| * prod max|M_i|`` (exact sup of the
    rational ``|A|``), so the ray ``(-inf, -1/g)`` meets that part of the locus
    only if ``g >= 1/B``.

Below ``g_checked = 1/B`` the winding number is therefore exact from the
in-range crossings. If the closed loop goes unstable below ``g_checked`` the max
gain is known; otherwise the answer is *cannot assess* (as MATLAB's ``allmargin``
answers ``Stable = NaN``), with the lower bound ``g_checked`` -- never a guess.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from .._factors import Factors
from .._types import FloatArray
from ..blocks import Block
from ..errors import CannotAssessError, ModelError
from ..limits import Crossing, SIResult, StabilityLimits, stability_limits, sweep_winding
from ..loop import Loop
from .measured import Measured

_PI = math.pi
POINTS_PER_DECADE = 20
"""Points per decade of the initial partition (added to the measured samples)."""


@dataclass(frozen=True)
class MeasuredLimits(SIResult):
    """Stability limits of a loop with measured blocks, from the data.

    Attributes
    ----------
    feedback, gain_unit : str
        The fed-back quantity and the normalised gain unit.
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
    method : str
        ``"measured-data"``.
    """

    feedback: str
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
    method: str = "measured-data"
    loop: Loop | None = field(default=None, repr=False, compare=False)

    stable_for_all_gains = False

    @property
    def frequency_range_hz(self) -> tuple[float, float] | None:
        """The measured range in Hz (None for a non-physical plant)."""
        if self.loop is None or not self.loop.plant.is_physical:
            return None
        a, b = self.frequency_range
        return self.loop.frequency_to_hz(a), self.loop.frequency_to_hz(b)

    def is_stable(self, gain: float) -> bool | None:
        """Whether the closed loop is stable at ``gain``; None when the data cannot tell."""
        if gain >= self.gain_checked_up_to:
            return None
        return any(lo < gain < hi for lo, hi in self.stable_gain_intervals)

    def gain_margin(self, gain: float) -> float | None:
        """Factor by which ``gain`` can grow before instability (None: cannot tell)."""
        for lo, hi in self.stable_gain_intervals:
            if lo < gain < hi:
                return None if hi >= self.gain_checked_up_to else hi / gain
        return 0.0 if gain < self.gain_checked_up_to else None

    def require_assessable(self) -> MeasuredLimits:
        """Return self, or raise :class:`~vibstab.errors.CannotAssessError`."""
        if not self.assessable:
            raise CannotAssessError(self.reason)
        return self


def _analytic_factors(loop: Loop) -> Factors:
    z, p, k = loop.zpk()
    zeta = loop.plant.zeta
    return Factors(zeros=z, poles=p, k=k, tau=loop.tau,
                   plant_zeta=zeta if zeta < 1.0 else None)


def sup_magnitude(f: Factors, a: float, b: float) -> float:
    """Exact ``sup |A(j w)|`` over ``a <= w <= b`` (``a`` may be 0, ``b`` infinite).

    Notes
    -----
    ``|A(j w)|^2 = N(w)/D(w)`` is a ratio of polynomials; its sup over an interval is
    at an end (or its limit) or at a real root of ``N' D - N D'``.
    """
    P = np.polynomial.Polynomial
    num = P([f.k**2])
    for z in f.zeros:
        num = num * P([abs(z) ** 2, -2.0 * z.imag, 1.0])
    den = P([1.0])
    for q in f.poles:
        den = den * P([abs(q) ** 2, -2.0 * q.imag, 1.0])
    cand: list[float] = []
    crit = (num.deriv() * den - num * den.deriv()).trim()
    if crit.degree() >= 1:
        for r in np.asarray(crit.roots(), dtype=complex):
            x = float(r.real)
            if abs(r.imag) <= 1e-6 * max(abs(r), 1e-300) and a <= x <= b and x > 0.0:
                cand.append(x)
    hi_end = b if math.isfinite(b) else max(1e6 * max(a, 1.0), 1e6 * float(np.max(f.scales(),
                                                                                  initial=1.0)))
    lo_end = a if a > 0.0 else 1e-6 * min(b, float(np.min(f.scales(), initial=1.0)))
    cand.extend(np.geomspace(lo_end, hi_end, 64).tolist())
    vals = [float(np.exp(f.logmag(np.asarray(cand))).max())]
    if a == 0.0:
        vals.append(abs(f.value_at_zero()))
    if math.isinf(b):
        vals.append(f.magnitude_at_infinity())
    return max(vals) * (1.0 + 1e-9)


def _odd_levels(p1: float, p2: float) -> list[float]:
    """Odd multiples of pi crossed going from ``p1`` to ``p2`` (half-open, as the core)."""
    lo, hi = min(p1, p2), max(p1, p2)
    m0 = math.ceil((lo / _PI - 1.0) / 2.0)
    m1 = math.floor((hi / _PI - 1.0) / 2.0)
    out = []
    for m in range(m0, m1 + 1):
        lev = (2 * m + 1) * _PI
        if (p1 < lev <= p2) or (p2 <= lev < p1):
            out.append(lev)
    return out


def grid_crossings(
    grid: FloatArray,
    phase: FloatArray,
    phase_fn: object,
) -> list[tuple[float, int]]:
    """Crossings of odd multiples of pi by a phase sampled on ``grid``.

    Parameters
    ----------
    grid : numpy.ndarray
        Increasing frequencies.
    phase : numpy.ndarray
        Unwrapped phase at ``grid``.
    phase_fn : callable
        ``phase_fn(w) -> float``, the interpolated phase, for refinement.

    Returns
    -------
    list of (float, int)
        Frequency (refined by Brent's method) and direction (+1 phase increasing).
    """
    fn = phase_fn
    out: list[tuple[float, int]] = []
    for i in range(grid.size - 1):
        p1, p2 = float(phase[i]), float(phase[i + 1])
        for lev in _odd_levels(p1, p2):
            a, b = float(grid[i]), float(grid[i + 1])

            def g(w: float, lev: float = lev) -> float:
                return float(fn(w)) - lev  # type: ignore[operator]

            out.append((_bracketed_root(g, a, b), 1 if p2 > p1 else -1))
    return out


MAX_DEPTH = 60


def _factor_tables(f: Factors, w: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Per-factor continuous angles at ``w``, their signed direction, and their roots' parts.

    Each factor ``(j w - r)^(+-1)`` has a monotone continuous angle on ``w >= 0``:
    ``atan2(w - Im r, -Re r)`` for ``Re r < 0`` (increasing), ``pi - atan2(w - Im r, Re r)``
    for ``Re r > 0`` (decreasing), constant for ``Re r = 0``.
    """
    roots = f.roots
    sign = f.signs
    a = roots.real[:, None]
    b = roots.imag[:, None]
    x = w[None, :] - b
    ang = np.where(a < 0.0, np.arctan2(x, -a), np.where(a > 0.0, math.pi - np.arctan2(x, a),
                                                        0.5 * math.pi))
    direction = sign * np.where(a[:, 0] < 0.0, 1.0, np.where(a[:, 0] > 0.0, -1.0, 0.0))
    return np.asarray(ang), np.asarray(direction), np.stack([roots.real, roots.imag])


def _interval_bounds(
    f: Factors, w: FloatArray, ph_a: FloatArray, ph_m: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Vectorised exact enclosures of the total phase and its rate on each ``[w_i, w_i+1]``."""
    ang, direction, (re, im) = _factor_tables(f, w)
    inc = np.abs(np.diff(ang, axis=1)) if ang.size else np.zeros((0, w.size - 1))
    up = np.sum(inc[direction > 0], axis=0) if inc.size else np.zeros(w.size - 1)
    down = np.sum(inc[direction < 0], axis=0) if inc.size else np.zeros(w.size - 1)
    down = down + 2.0 * math.pi * f.tau * np.diff(w)
    pa, pb = ph_a[:-1], ph_a[1:]
    lo_a = np.maximum(pa - down, pb - up)
    hi_a = np.minimum(pa + up, pb + down)
    ma, mb = ph_m[:-1], ph_m[1:]
    pad = 1e-9 * (1.0 + np.abs(pa) + np.abs(ma))
    lo = lo_a + np.minimum(ma, mb) - pad
    hi = hi_a + np.maximum(ma, mb) + pad
    w1, w2 = w[:-1][None, :], w[1:][None, :]
    a = re[:, None]
    b = im[:, None]
    near = np.clip(b, w1, w2)
    far = np.where(np.abs(w1 - b) > np.abs(w2 - b), w1, w2)
    with np.errstate(divide="ignore", invalid="ignore"):
        big = np.where(a == 0.0, 0.0, np.abs(a) / ((near - b) ** 2 + a * a))
        small = np.where(a == 0.0, 0.0, np.abs(a) / ((far - b) ** 2 + a * a))
    d = direction[:, None]
    r_lo = np.sum(np.where(d > 0, small, np.where(d < 0, -big, 0.0)), axis=0)
    r_hi = np.sum(np.where(d > 0, big, np.where(d < 0, -small, 0.0)), axis=0)
    r_lo = r_lo - 2.0 * math.pi * f.tau
    r_hi = r_hi - 2.0 * math.pi * f.tau
    slope = (mb - ma) / np.log(w[1:] / w[:-1])  # d(phase of M)/d ln w, constant per interval
    m1, m2 = slope / w[:-1], slope / w[1:]
    return lo, hi, r_lo + np.minimum(m1, m2), r_hi + np.maximum(m1, m2)


def _enclosed_crossings(
    f: Factors, measured: list[Measured], grid: FloatArray
) -> list[tuple[float, int]]:
    """Every crossing of an odd multiple of pi by ``angle A + sum angle M_i`` on ``grid``.

    Between consecutive points of ``grid`` (which holds every sample) each measured
    phase is linear in ``ln w``, so its range and its rate are known exactly; the
    analytic part's factors each have a monotone angle, which gives exact enclosures
    of its phase and phase rate. An interval is discarded only when the enclosure of
    the total phase holds no odd multiple of pi, and roots are taken only where the
    total phase is provably monotone (else it is bisected), so no crossing of the
    interpolated locus is missed, however fast a delay turns the phase.
    """

    def m_phase(w: FloatArray) -> FloatArray:
        out = np.zeros(w.shape)
        for m in measured:
            out = out + m.phase(w)
        return np.asarray(out)

    def total(w: float) -> float:
        x = np.array([w])
        return float(f.phase(x)[0] + m_phase(x)[0])

    out: list[tuple[float, int]] = []
    todo = [grid]
    depth = 0
    while todo and depth <= MAX_DEPTH:
        nxt: list[FloatArray] = []
        for w in todo:
            ph_a = f.phase(w)
            ph_m = m_phase(w)
            lo, hi, r_lo, r_hi = _interval_bounds(f, w, ph_a, ph_m)
            m0 = np.ceil((lo / _PI - 1.0) / 2.0)
            m1 = np.floor((hi / _PI - 1.0) / 2.0)
            live = m1 >= m0
            mono = (r_lo > 0.0) | (r_hi < 0.0) | (depth == MAX_DEPTH)
            p = ph_a + ph_m
            for i in np.flatnonzero(live & mono):
                a, b = float(w[i]), float(w[i + 1])
                p1, p2 = float(p[i]), float(p[i + 1])
                for lev in _odd_levels(p1, p2):
                    def g(x: float, lev: float = lev) -> float:
                        return total(x) - lev

                    out.append((_bracketed_root(g, a, b), 1 if p2 > p1 else -1))
            split = np.flatnonzero(live & ~mono)
            if split.size:
                left, right = w[split], w[split + 1]
                mid = np.sqrt(left * right)
                ok = (right - left) > 1e-13 * right
                pieces = np.stack([left, mid, right], axis=1)[ok]
                nxt.extend(pieces)
        todo = nxt
        depth += 1
    return sorted(out)

def _bracketed_root(g: Callable[[float], float], a: float, b: float) -> float:
    """The root of ``g`` on ``[a, b]``; the nearer end when rounding hides the sign change."""
    ga, gb = g(a), g(b)
    if gb == 0.0:
        return b
    if ga * gb > 0.0:
        return a if abs(ga) < abs(gb) else b
    return float(brentq(g, a, b, xtol=1e-15 * b, rtol=8.9e-16))


def _sweep(
    events: list[tuple[float, float, float]], cap: float
) -> tuple[tuple[tuple[float, float], ...], float | None, float | None]:
    """Stable intervals below ``cap``, max gain and its frequency, from (gain, weight, w)."""
    intervals, max_gain, crit = sweep_winding(events, cap)
    return tuple((lo, cap if hi is None else hi) for lo, hi in intervals), max_gain, crit


def measured_limits(
    loop: Loop,
    *,
    points_per_decade: int = POINTS_PER_DECADE,
    outside_magnitude: float | None = None,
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
        Bound of ``prod |M_i|`` outside the measured range; by default the product
        of each block's :attr:`Measured.bound_outside` (its largest measured
        magnitude unless stated: a device has no more gain outside its measured band
        than inside it).

    Returns
    -------
    MeasuredLimits

    Notes
    -----
    The unwrapped phase ``angle A + sum angle M_i`` is searched on the union of the
    samples and a log grid by rigorous subdivision (exact phase and rate enclosures
    of the analytic part, the measured phases being linear in ``ln Omega`` between
    samples); every bracket of an odd multiple of pi is refined by Brent's method on
    the interpolated phase, and ``|L0|`` there is the interpolated magnitude. The
    accuracy is that of the interpolation: for first-order shapes sampled at 10 to 80
    points per decade, 1e-4 to 1e-5 relative. See the module docstring for the bound
    beyond the range.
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
    a_loop = Loop(loop.plant, loop.feedback, tuple(analytic))
    f = _analytic_factors(a_loop)
    lo = max(m.omega_min for m in measured)
    hi = min(m.omega_max for m in measured)
    if not lo < hi:
        raise ModelError("the measured blocks' frequency ranges do not overlap")
    n = max(2, int(points_per_decade * math.log10(hi / lo)) + 1)
    parts = [np.geomspace(lo, hi, n)] + [m.Omega for m in measured]
    b_im = np.abs(f.roots.imag)
    parts.append(b_im)
    grid = np.unique(np.concatenate(parts))
    grid = grid[(grid >= lo) & (grid <= hi)]

    def phase(w: FloatArray) -> FloatArray:
        out = f.phase(w)
        for m in measured:
            out = out + m.phase(w)
        return np.asarray(out)

    def logmag(w: FloatArray) -> FloatArray:
        out = f.logmag(w)
        for m in measured:
            out = out + m.logmag(w)
        return np.asarray(out)

    found = _enclosed_crossings(f, measured, grid)
    crossings: list[Crossing] = []
    events: list[tuple[float, float, float]] = []
    for w, d in found:
        mag = float(np.exp(logmag(np.array([w]))[0]))
        crossings.append(Crossing(frequency=w, real=-mag, direction=d))
        events.append((1.0 / mag, 2.0 * d, w))
    m_out = (float(np.prod([m.bound_outside for m in measured]))
             if outside_magnitude is None else float(outside_magnitude))
    b_low = sup_magnitude(f, 0.0, lo) * m_out
    b_high = sup_magnitude(f, hi, math.inf) * m_out
    bound = max(b_low, b_high)
    cap = math.inf if bound == 0.0 else 1.0 / bound
    intervals, max_gain, crit = _sweep(events, cap)
    fn = loop.plant.natural_frequency_hz if loop.plant.is_physical else None

    def where(w: float) -> str:
        return f"{w * fn:.4g} Hz" if fn is not None else f"Omega = {w:.4g}"

    def gain(g: float) -> str:
        text = f"{g:.4g} {loop.gain_unit}"
        if fn is not None:
            text += f" ({loop.gain_to_si(g):.4g} {loop.si_unit})"
        return text

    if max_gain is not None:
        reason = (f"the crossing at {where(crit or 0.0)} inside the measured range sets the "
                  f"max gain; outside the range ({where(lo)} to {where(hi)}) |L0| <= "
                  f"{bound:.3g}, so no crossing there can act below gain {gain(cap)}")
    else:
        side = "below" if b_low >= b_high else "above"
        edge = lo if side == "below" else hi
        reason = (f"cannot assess: the loop is stable for every gain below {gain(cap)}, "
                  f"but {side} the measured range (beyond {where(edge)}) "
                  f"|L0| may reach {bound:.3g}, so a crossing there may limit the gain; "
                  "measure over a wider range")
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
    )


def loop_limits(loop: Loop, **kw: object) -> StabilityLimits | MeasuredLimits:
    """Exact limits of an analytic loop, or limits from the data for a measured one.

    Dispatches to :func:`vibstab.stability_limits` (analytic blocks only) or
    :func:`measured_limits` (keywords go there).
    """
    if loop.is_analytic:
        return stability_limits(loop)
    return measured_limits(loop, **kw)  # type: ignore[arg-type]


__all__ = ["MeasuredLimits", "grid_crossings", "loop_limits", "measured_limits",
           "sup_magnitude"]
