"""Finding every frequency where the unwrapped phase of ``L0`` is an odd multiple of pi.

Two independent methods:

* :func:`polynomial_crossings` (rational loops): the real positive roots of
  ``Im[N(j w) D(-j w)]``, a polynomial in ``w``, each polished on the phase.
  No frequency grid (as python-control's ``margins.py`` does for rational systems).
* :func:`bracketed_crossings` (any analytic loop, delay included): recursive
  subdivision with exact phase-range and phase-rate enclosures from
  :class:`~vibstab._factors.Factors`. An interval is discarded only when its phase
  enclosure contains no odd multiple of pi, and a root is accepted only on an
  interval where the phase is provably strictly monotone, so no crossing is
  missed and none is counted twice.
"""

from __future__ import annotations

import itertools
import math
from typing import Protocol

import numpy as np

from . import _tolerances as tol
from ._factors import Factors
from ._roots import add_unique, bracket_near, brent, real_positive_roots
from ._types import FloatArray
from .errors import CannotAssessError

_PI = math.pi
_HALF_PI = 0.5 * math.pi
MAX_DEPTH = tol.MAX_DEPTH


class PhaseModel(Protocol):
    """What the crossing search needs of an open loop.

    :class:`~vibstab._factors.Factors` for analytic loops,
    :class:`~vibstab._terms.Terms` for loops with measured terms.
    """

    @property
    def roots(self) -> np.ndarray: ...

    @property
    def tau(self) -> float: ...

    def phase(self, w: FloatArray) -> FloatArray: ...

    def phase1(self, w: float) -> float: ...

    def phase_parts1(self, w: float) -> tuple[float, float]: ...

    def dphase1(self, w: float) -> float: ...

    def phase_offset1(self, w: float, level_quarters: int) -> float: ...

    def phase_offset(self, w: FloatArray, level_quarters: int) -> FloatArray: ...

    def dphase(self, w: FloatArray) -> FloatArray: ...

    def phase_range(
        self, w1: float, w2: float, ph1: float, ph2: float
    ) -> tuple[float, float]: ...

    def rate_bounds(self, w1: float, w2: float) -> tuple[float, float]: ...


class Budget:
    """Work bound shared by every search of one computation.

    Counts the intervals examined and the crossings found; past
    :data:`~vibstab._tolerances.MAX_INTERVALS` or
    :data:`~vibstab._tolerances.MAX_CROSSINGS` it raises
    :class:`~vibstab.errors.CannotAssessError` naming the frequency reached.
    """

    def __init__(self, intervals: int = tol.MAX_INTERVALS,
                 crossings: int = tol.MAX_CROSSINGS) -> None:
        self.intervals_left = intervals
        self.crossings_left: float = crossings
        self.max_intervals = intervals
        self.max_crossings = crossings

    def interval(self, w: float) -> None:
        """Spend one interval examined at frequency ``w``."""
        self.intervals_left -= 1
        if self.intervals_left < 0:
            raise CannotAssessError(
                f"cannot assess: the crossing search examined {self.max_intervals} "
                f"intervals without finishing (reached Omega = {w:.6g}); the phase "
                "of this loop varies too fast or too irregularly to be followed")

    def crossing(self, w: float, n: float = 1) -> None:
        """Spend ``n`` crossings found at (or below) frequency ``w``."""
        self.crossings_left -= n
        if self.crossings_left < 0:
            raise CannotAssessError(
                f"cannot assess: more than {self.max_crossings} crossings of the "
                f"negative real axis below Omega = {w:.6g} (a delay of many natural "
                "periods turns the phase many times); not enumerated")


def odd_levels(lo: float, hi: float) -> list[float]:
    """Odd multiples of pi in the closed interval ``[lo, hi]`` (``[nan]`` if not finite)."""
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return [math.nan]
    m0 = math.ceil((lo / _PI - 1.0) / 2.0)
    m1 = math.floor((hi / _PI - 1.0) / 2.0)
    return [(2 * m + 1) * _PI for m in range(m0, m1 + 1)]


def count_levels(lo: float, hi: float) -> float:
    """How many odd multiples of pi lie in ``[lo, hi]`` (``inf`` if not finite).

    The count without the list, so that an enclosure spanning 1e11 turns costs nothing.
    """
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return math.inf
    return float(max(0, math.floor((hi / _PI - 1.0) / 2.0) - math.ceil((lo / _PI - 1.0) / 2.0)
                     + 1))


def levels_crossed(p1: float, p2: float) -> list[float]:
    """Odd multiples of pi crossed going from phase ``p1`` to ``p2``.

    Half-open towards the start: a level equal to ``p1`` belongs to the previous
    interval, one equal to ``p2`` to this one, so that consecutive intervals count
    each crossing once.
    """
    inc = p2 >= p1
    return [lev for lev in odd_levels(min(p1, p2), max(p1, p2))
            if ((p1 < lev <= p2) if inc else (p2 <= lev < p1))]


def _phase1(f: PhaseModel, w: float) -> float:
    return f.phase1(w)


def _quarters(level: float) -> int:
    """``level`` (an odd multiple of pi) in quarter turns."""
    return 2 * round(level / _PI)


def nearest_level(phase: float) -> float:
    """The odd multiple of pi nearest ``phase``."""
    return (2 * round((phase / _PI - 1.0) / 2.0) + 1) * _PI


def offset(f: PhaseModel, w: float, level: float) -> float:
    """``phase(w) - level`` without cancellation."""
    return _offset_from(f.phase_parts1(w), _quarters(level))


Parts = tuple[float, float]
"""A phase as ``(Q, R)``: ``Q`` quarter turns (an integer) plus a small residual ``R``."""


def _offset_from(parts: Parts, quarters: int) -> float:
    return (parts[0] - quarters) * _HALF_PI + parts[1]


def bracketed_root(
    f: PhaseModel,
    w1: float,
    w2: float,
    level: float,
    ends: tuple[Parts, Parts] | None = None,
) -> float | None:
    """The root of ``phase(w) = level`` bracketed by ``[w1, w2]`` (the one root finder).

    None if the sign change is a jump of the phase by pi, not a crossing: at a zero of
    ``L0`` on the imaginary axis (a notch) the locus passes through the origin. When
    rounding hides the sign change that the enclosure proved, the nearer end is taken.
    ``ends`` are the phase parts at ``w1`` and ``w2`` if already known (the search
    passes them once for all the levels of an interval).
    """
    q = _quarters(level)
    p1, p2 = ends if ends is not None else (f.phase_parts1(w1), f.phase_parts1(w2))
    g1 = _offset_from(p1, q)
    g2 = _offset_from(p2, q)
    if g2 == 0.0:
        return w2
    if g1 == 0.0:
        return w1
    if g1 * g2 > 0.0:
        # the enclosure said there is a crossing but rounding hides the sign change
        return w1 if abs(g1) < abs(g2) else w2
    if not (math.isfinite(g1) and math.isfinite(g2)):
        return None
    seen: dict[float, float] = {}

    def g(w: float) -> float:
        seen[w] = value = _offset_from(f.phase_parts1(w), q)
        return value

    root = brent(g, w1, w2)
    left = seen[root] if root in seen else g(root)
    rate = abs(f.dphase1(root))
    # at a true crossing the offset left is a few ulps of the frequency times the rate
    return root if abs(left) <= tol.NOTCH_RTOL * max(rate, 1.0) * root else None


def search(
    f: PhaseModel,
    w1: float,
    w2: float,
    out: list[float],
    directions: list[int] | None = None,
    budget: Budget | None = None,
) -> None:
    """Append to ``out`` every crossing in the half-open interval ``(w1, w2]``.

    The one subdivision of the engine. An interval is discarded when its phase
    enclosure holds no odd multiple of pi; roots are taken by :func:`bracketed_root`
    where the phase rate is provably of one sign (so each level crossed is crossed
    once), or at the depth bound :data:`MAX_DEPTH` or the floating-point width
    bound, where the end values decide. ``directions`` (if given) receives +1 or -1
    for each root: whether the phase increases through it. ``budget`` bounds the
    work (see :class:`Budget`; a fresh one if not given, so that every search is
    bounded).
    """
    if budget is None:
        budget = Budget()
    stack = [(w1, w2, _phase1(f, w1), _phase1(f, w2), 0)]
    while stack:
        a, b, pa, pb, depth = stack.pop()
        budget.interval(b)
        lo, hi = f.phase_range(a, b, pa, pb)
        if count_levels(lo, hi) == 0:
            continue
        rlo, rhi = f.rate_bounds(a, b)
        if (rlo > 0.0 or rhi < 0.0 or depth >= MAX_DEPTH
                or b - a <= tol.MIN_WIDTH_RTOL * b):
            if count_levels(min(pa, pb), max(pa, pb)) > budget.crossings_left:
                budget.crossing(b, math.inf)
            crossed = levels_crossed(pa, pb)
            ends = (f.phase_parts1(a), f.phase_parts1(b)) if crossed else None
            for lev in crossed:
                root = bracketed_root(f, a, b, lev, ends)
                if root is None:
                    continue
                budget.crossing(root)
                out.append(root)
                if directions is not None:
                    directions.append(1 if pb >= pa else -1)
            continue
        m = math.sqrt(a) * math.sqrt(b) if a > 0.0 and b > 4.0 * a else 0.5 * a + 0.5 * b
        pm = _phase1(f, m)
        stack.append((m, b, pm, pb, depth + 1))
        stack.append((a, m, pa, pm, depth + 1))


def initial_grid(f: PhaseModel, w_lo: float, w_hi: float, per_decade: int = 4) -> FloatArray:
    """Log-spaced points on ``[w_lo, w_hi]`` plus each root's imaginary part."""
    decades = math.log10(w_hi) - math.log10(w_lo)
    n = max(2, min(int(per_decade * decades) + 1, 100_000))
    pts = np.geomspace(w_lo, w_hi, n)
    b = np.abs(f.roots.imag)
    b = b[(b > w_lo) & (b < w_hi)]
    return np.asarray(np.unique(np.concatenate([pts, b])))


def grid_search(
    f: PhaseModel,
    grid: FloatArray,
    directions: list[int] | None = None,
    budget: Budget | None = None,
) -> list[float]:
    """Every crossing on ``(grid[0], grid[-1]]``, searching each grid interval."""
    out: list[float] = []
    for a, b in itertools.pairwise(grid):
        search(f, float(a), float(b), out, directions, budget)
    return out


def bracketed_crossings(
    f: PhaseModel, w_lo: float, w_hi: float, budget: Budget | None = None
) -> list[float]:
    """Every crossing on ``(w_lo, w_hi]``, by rigorous subdivision."""
    return grid_search(f, initial_grid(f, w_lo, w_hi), None, budget)


def low_tail_crossings(
    f: PhaseModel, w_lo: float, budget: Budget | None = None
) -> list[float]:
    """Every crossing on ``(0, w_lo]``; uses the exact limit of the phase at 0."""
    out: list[float] = []
    search(f, 0.0, w_lo, out, None, budget)
    return [w for w in out if w > 0.0]


def _imag_polynomial(f: Factors) -> np.ndarray:
    """Coefficients (highest first) of ``Im[N(j w) D(-j w)]`` as a polynomial in ``w``."""
    num = np.real(np.poly(f.zeros)) if f.zeros.size else np.ones(1)
    den = np.real(np.poly(f.poles)) if f.poles.size else np.ones(1)
    nd = den.size - 1
    den_neg = den * (-1.0) ** np.arange(nd, -1, -1)
    q = np.polymul(num, den_neg)
    deg = q.size - 1
    powers = np.arange(deg, -1, -1)
    im_unit = np.where(powers % 2 == 1, np.where(powers % 4 == 1, 1.0, -1.0), 0.0)
    return np.trim_zeros(q * im_unit, "f")


def polynomial_crossings(f: Factors) -> list[float]:
    """Every crossing of a rational loop, from the roots of the imaginary-part polynomial."""
    out: list[float] = []
    for w in real_positive_roots(_imag_polynomial(f)[::-1], "crossing polynomial"):
        level = nearest_level(f.phase1(w))
        if abs(f.phase1(w) - level) > 0.5 * _PI:
            continue  # a crossing of the positive real axis
        root = _polish(f, w, level)
        if root is not None:
            add_unique(out, root)
    return sorted(out)


def _polish(f: Factors, w: float, level: float) -> float | None:
    """Bracket the root near ``w`` and refine it; None if there is no sign change."""
    br = bracket_near(lambda x: offset(f, x, level), w)
    if br is None:
        return None
    return br[0] if br[0] == br[1] else bracketed_root(f, br[0], br[1], level)
