"""Tolerances and work bounds shared by the crossing search (one place, with reasons).

Every numerical threshold the engine compares against lives here, so that the
analytic, delayed and measured searches (and the maps' scalar fallback) agree on
what "the same root", "real", "a level" or "too much work" means.
"""

from __future__ import annotations

import numpy as np

EPS = float(np.finfo(float).eps)
"""Machine epsilon of float64 (2.2e-16)."""

BRENT_RTOL = 8.9e-16
"""Relative tolerance of Brent's method: scipy's smallest allowed value is ``4 eps``
(8.88e-16); this is the nearest round number above it, i.e. full double precision."""

BRENT_MAXITER = 500
"""Brent's method converges in well under 100 steps at full precision on a bracket of
any width representable in doubles (it bisects at worst, and 2**-1074 .. 2**1024 is
2098 halvings of the log-width, far fewer of the width near the root)."""

REAL_ROOT_RTOL = 1e-6
"""A polynomial root ``r`` is taken as real when ``|Im r| <= 1e-6 |r|``. ``np.roots``
loses about half the digits on a double root (two crossings merging), so a genuinely
real root may come back with an imaginary part near ``sqrt(eps) |r| = 1.5e-8 |r|``;
1e-6 keeps those with a margin, and every candidate is re-checked on the phase (or the
magnitude) and polished by a bracketed root anyway, so a spurious one is discarded."""

SAME_ROOT_RTOL = 1e-12
"""Two polished crossings closer than ``1e-12`` relative are one root found twice
(from two nearby polynomial roots, say): far below any physical separation and far
above the ``~1e-15`` to which each is polished."""

SAME_GAIN_RTOL = 1e-12
"""Winding-number events whose gains agree to 1e-12 are taken as simultaneous (a
locus through the same point at two frequencies, e.g. by symmetry)."""

LEVEL_RTOL = 1e-12
"""A limiting phase (at ``Omega = 0`` or ``inf``) within ``1e-12 max(1, |phase|)`` of
an odd multiple of pi is on the negative real axis: these limits are sums of exact
multiples of pi/2, so the only error is the rounding of that sum."""

NOTCH_RTOL = 1e-9
"""A bracketed sign change of the phase offset is a crossing only if the offset left at
the root is below ``1e-9 max(rate, 1) w``: a few ulps of ``w`` times the rate at a true
crossing, while a jump of the phase by pi (a zero of ``L0`` on the imaginary axis, where
the locus passes through the origin) leaves an offset of order pi."""

MIN_WIDTH_RTOL = 4e-16
"""An interval narrower than 4e-16 of its right end (two ulps) cannot be subdivided
further in floating point."""

MAX_DEPTH = 120
"""Subdivision depth bound. Geometric bisection halves the log-width and arithmetic
bisection the width; 120 halvings resolve any bracket of doubles below the
:data:`MIN_WIDTH_RTOL` width, so the bound is only reached where the phase rate is not
of one sign at the resolution of doubles (then the end values decide)."""

MAX_INTERVALS = 2_000_000
"""Work bound of one crossing search: intervals examined (a few microseconds each).
Well-posed loops use a few thousand; past it the search raises
:class:`~vibstab.errors.CannotAssessError` with the reason, instead of running on."""

MAX_CROSSINGS = 20_000
"""Work bound on the crossings enumerated by one search (about 0.1 ms each). A loop
with more crossings below the frequency where its tail is monotone (a delay of
thousands of natural periods) is refused with a reason, not computed for minutes."""

MAX_TAIL_WINDOWS = 20_000
"""Budget of frequency windows for following the tail of a locus with a delay; past it
the intervals are reported exact only below ``gain_checked_up_to``."""

SAMPLED_PHASE_PAD = 1e-9
"""Relative widening of a sampled (measured) term's phase enclosure: interpolated
values at an interval's ends and inside it are rounded separately, so the enclosure is
padded by far more than that rounding (``~1e-16 |phase|``), and far less than any phase
difference the data resolve."""

SUP_MAGNITUDE_PAD = 1e-9
"""Relative safety factor on an exact ``sup |A|`` taken over polynomial critical
points: covers the rounding of the roots and of the log-magnitude at them."""

POLISH_START = 1e-10
"""First relative half-width of the bracket around a polynomial root candidate; it
grows tenfold up to :data:`POLISH_STOP` until the sign changes."""

POLISH_STOP = 0.5
"""Largest relative half-width tried when bracketing a polynomial root candidate."""

LOW_GRID_FACTOR = 1e-4
"""The bracketing grid starts at ``1e-4`` times the smallest root modulus: below it
every factor's phase is within 1e-4 rad of its limit at 0, and the interval down to
0 is searched in one piece with the exact phase limit there."""

RATIONAL_GRID_FACTOR = 1e4
"""A rational loop is bracketed up to ``1e4`` times its largest root modulus; beyond,
the exact phase limit at infinity decides whether any level is left to cross."""

MAX_FREQUENCY = 1e150
"""No search goes above ``Omega = 1e150``: beyond it ``Omega**2`` overflows in the
factors' magnitudes and rates. A delay loop whose tail is not settled by then is
reported exact only below ``gain_checked_up_to``; a rational loop is refused."""

RISING_MIN_CROSSINGS = 20
"""A region below the tail where ``|L0|`` rises and the phase falls is reduced to its
one crossing of smallest gain only when it holds at least 20 (fewer cost less to
enumerate than to reason about)."""
