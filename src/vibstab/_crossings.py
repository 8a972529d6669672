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

import numpy as np
from scipy.optimize import brentq

from ._factors import Factors

_PI = math.pi
_RTOL = 8.9e-16
MAX_DEPTH = 120


def _levels(lo: float, hi: float) -> list[float]:
    """Odd multiples of pi in the closed interval [lo, hi]."""
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return [math.nan]
    m0 = math.ceil((lo / _PI - 1.0) / 2.0)
    m1 = math.floor((hi / _PI - 1.0) / 2.0)
    return [(2 * m + 1) * _PI for m in range(m0, m1 + 1)]


def _phase1(f: Factors, w: float) -> float:
    return float(f.phase(np.array([w]))[0])


def _quarters(level: float) -> int:
    """``level`` (an odd multiple of pi) in quarter turns."""
    return 2 * round(level / _PI)


def offset(f: Factors, w: float, level: float) -> float:
    """``phase(w) - level`` without cancellation."""
    return float(f.phase_offset(np.array([w]), _quarters(level))[0])


def _refine(f: Factors, w1: float, w2: float, level: float) -> float | None:
    """The root of ``phase(w) = level`` bracketed by ``[w1, w2]``.

    None if the sign change is a jump of the phase by pi, not a crossing: at a zero of
    ``L0`` on the imaginary axis (a notch) the locus passes through the origin.
    """
    g1 = offset(f, w1, level)
    g2 = offset(f, w2, level)
    if g2 == 0.0:
        return w2
    if g1 == 0.0:
        return w1
    if g1 * g2 > 0.0:
        # the enclosure said there is a crossing but rounding hides the sign change
        return w1 if abs(g1) < abs(g2) else w2
    root = float(
        brentq(lambda w: offset(f, w, level), w1, w2, xtol=1e-300, rtol=_RTOL, maxiter=500)
    )
    rate = abs(float(f.dphase(np.array([root]))[0]))
    # at a true crossing the offset left is a few ulps of the frequency times the rate
    return root if abs(offset(f, root, level)) <= 1e-9 * max(rate, 1.0) * root else None


def _search(f: Factors, w1: float, w2: float, out: list[float]) -> None:
    """Append to ``out`` every crossing in the half-open interval ``(w1, w2]``."""
    stack = [(w1, w2, _phase1(f, w1), _phase1(f, w2), 0)]
    while stack:
        a, b, pa, pb, depth = stack.pop()
        lo, hi = f.phase_range(a, b, pa, pb)
        levels = _levels(lo, hi)
        if not levels:
            continue
        rlo, rhi = f.rate_bounds(a, b)
        if rlo > 0.0 or rhi < 0.0 or depth >= MAX_DEPTH or b - a <= 4e-16 * b:
            inc = pb >= pa
            for lev in levels:
                hit = (pa < lev <= pb) if inc else (pb <= lev < pa)
                root = _refine(f, a, b, lev) if hit else None
                if root is not None:
                    out.append(root)
            continue
        m = math.sqrt(a * b) if a > 0.0 and b > 4.0 * a else 0.5 * (a + b)
        pm = _phase1(f, m)
        stack.append((m, b, pm, pb, depth + 1))
        stack.append((a, m, pa, pm, depth + 1))


def initial_grid(f: Factors, w_lo: float, w_hi: float, per_decade: int = 4) -> np.ndarray:
    """Log-spaced points on ``[w_lo, w_hi]`` plus each root's imaginary part."""
    n = max(2, int(per_decade * math.log10(w_hi / w_lo)) + 1)
    pts = np.geomspace(w_lo, w_hi, n)
    b = np.abs(f.roots.imag)
    b = b[(b > w_lo) & (b < w_hi)]
    return np.unique(np.concatenate([pts, b]))


def bracketed_crossings(f: Factors, w_lo: float, w_hi: float) -> list[float]:
    """Every crossing on ``(w_lo, w_hi]``, by rigorous subdivision."""
    grid = initial_grid(f, w_lo, w_hi)
    out: list[float] = []
    for a, b in itertools.pairwise(grid):
        _search(f, float(a), float(b), out)
    return out


def low_tail_crossings(f: Factors, w_lo: float) -> list[float]:
    """Every crossing on ``(0, w_lo]``; uses the exact limit of the phase at 0."""
    out: list[float] = []
    _search(f, 0.0, w_lo, out)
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
    coeffs = _imag_polynomial(f)
    if coeffs.size < 2:
        return []
    roots = np.roots(coeffs)
    cand = sorted(
        float(r.real) for r in roots if r.real > 0.0 and abs(r.imag) <= 1e-6 * abs(r)
    )
    out: list[float] = []
    for w in cand:
        ph = _phase1(f, w)
        m = round((ph / _PI - 1.0) / 2.0)
        level = (2 * m + 1) * _PI
        if abs(ph - level) > 0.5 * _PI:
            continue  # a crossing of the positive real axis
        root = _polish(f, w, level)
        if root is not None and not any(abs(root - r) <= 1e-12 * r for r in out):
            out.append(root)
    return sorted(out)


def _polish(f: Factors, w: float, level: float) -> float | None:
    """Bracket the root near ``w`` and refine it; None if there is no sign change."""
    g0 = offset(f, w, level)
    if g0 == 0.0:
        return w
    delta = 1e-10
    while delta < 0.5:
        a, b = w / (1.0 + delta), w * (1.0 + delta)
        ga, gb = offset(f, a, level), offset(f, b, level)
        if ga * g0 <= 0.0:
            return _refine(f, a, w, level)
        if gb * g0 <= 0.0:
            return _refine(f, w, b, level)
        delta *= 10.0
    return None
