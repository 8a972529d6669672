"""The search of a loop with a delay: where it may take a short cut, and why.

Below the tail, a region where ``|L0|`` rises while the phase falls is reduced to
its crossing of smallest gain (:func:`reduced_crossings`, checked by the caller
after the sweep); the search of the band in full ends at :func:`delay_bounds`; past
it, the tail rule of :func:`delay_tail` (the proof is in its Notes) stops at the
first crossing that settles every larger gain, beyond :func:`tail_start`, where
``|L0|`` is monotone and the phase falls.
"""

from __future__ import annotations

import math

import numpy as np

from . import _crossings as cx
from . import _tolerances as tol
from ._factors import Factors
from ._winding import crossing_magnitudes


def delay_bounds(f: Factors) -> tuple[float, float]:
    """``(w_mid, w_star)``: where the full search of a delay loop ends, and the tail start."""
    smin, smax = f.scale_range()
    w_star = tail_start(f)
    w_lo = tol.LOW_GRID_FACTOR * smin
    return max(w_lo, min(w_star, max(10.0 * smax, 2.0 / f.tau), tol.MAX_FREQUENCY)), w_star


def tail_start(f: Factors) -> float:
    """``w_star``: beyond it ``|L0|`` is monotone and the phase rate negative (delay).

    ``|L0|^2`` is a ratio of polynomials, monotone beyond the largest real root of the
    numerator of its derivative (:meth:`Factors.last_magnitude_turn`); the phase rate
    is ``sum`` of the factors' rates ``- 2 pi tau``, negative once the increasing
    factors' rates, bounded by :meth:`Factors.rate_negative_from`, fall below
    ``2 pi tau``.
    """
    return f.rate_negative_from(1.01 * f.last_magnitude_turn())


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
    w_lo = tol.LOW_GRID_FACTOR * f.scale_range()[0]
    return rising_region(f, w_lo, delay_bounds(f)[0])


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
    smin, _ = f.scale_range()
    w_lo = tol.LOW_GRID_FACTOR * smin
    w_mid, w_star = delay_bounds(f)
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
