"""Polynomial roots and bracketing shared by the engine (one implementation of each).

* :func:`real_positive_roots`: the real positive roots of a polynomial, guarded
  against overflowed or degenerate coefficients (an explicit
  :class:`~vibstab.errors.CannotAssessError`, never a ``LinAlgError``);
* :func:`bracket_near`: a sign-change bracket around a polynomial root candidate;
* :func:`brent`: Brent's method with the shared tolerances.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from . import _tolerances as tol
from ._types import ArrayLike
from .errors import CannotAssessError


def real_positive_roots(coef: ArrayLike, what: str = "polynomial") -> list[float]:
    """Sorted real positive roots of ``sum coef[i] w**i`` (coefficients lowest first).

    A root ``r`` is real when ``|Im r| <= REAL_ROOT_RTOL |r|`` (see
    :data:`~vibstab._tolerances.REAL_ROOT_RTOL`). The coefficients are scaled by a power
    of two (exact) so that the largest is about 1, which keeps the companion matrix
    finite when they are tiny or huge.

    Raises
    ------
    CannotAssessError
        If a coefficient is not finite (it overflowed) or the eigenvalue solver fails
        to converge.

    Examples
    --------
    >>> real_positive_roots([-2.0, 0.0, 1.0])  # w^2 - 2
    [1.4142135623730951]
    """
    c = np.trim_zeros(np.asarray(coef, dtype=float), "b")
    if c.size < 2:
        return []
    if not np.all(np.isfinite(c)):
        raise CannotAssessError(f"cannot assess: the {what}'s coefficients overflow "
                                "(parameters too far apart in scale)")
    c = np.ldexp(c, -math.frexp(float(np.max(np.abs(c))))[1])
    try:
        roots = np.asarray(np.polynomial.polynomial.polyroots(c), dtype=complex)
    except np.linalg.LinAlgError as exc:
        raise CannotAssessError(f"cannot assess: the {what}'s roots did not converge "
                                "(degenerate coefficients)") from exc
    keep = (roots.real > 0.0) & (np.abs(roots.imag) <= tol.REAL_ROOT_RTOL * np.abs(roots))
    return sorted(float(x) for x in roots.real[keep])


def bracket_near(g: Callable[[float], float], w: float) -> tuple[float, float] | None:
    """A bracket of a sign change of ``g`` next to ``w``, or None.

    ``(w, w)`` if ``g(w) == 0``; else ``[w/(1+d), w]`` or ``[w, w(1+d)]`` for the first
    ``d = POLISH_START * 10**k < POLISH_STOP`` with a sign change (lower side first).
    """
    g0 = g(w)
    if g0 == 0.0:
        return w, w
    delta = tol.POLISH_START
    while delta < tol.POLISH_STOP:
        a, b = w / (1.0 + delta), w * (1.0 + delta)
        if g(a) * g0 <= 0.0:
            return a, w
        if g(b) * g0 <= 0.0:
            return w, b
        delta *= 10.0
    return None


def brent(g: Callable[[float], float], a: float, b: float) -> float:
    """The root of ``g`` on the bracket ``[a, b]`` to full precision (Brent's method)."""
    from ._brent import brentq  # SciPy's brentq ported: no scipy.optimize import

    return float(brentq(g, a, b, xtol=1e-300, rtol=tol.BRENT_RTOL, maxiter=tol.BRENT_MAXITER))


def add_unique(out: list[float], root: float) -> None:
    """Append ``root`` unless it is one already in ``out`` (``SAME_ROOT_RTOL``)."""
    if not any(abs(root - x) <= tol.SAME_ROOT_RTOL * x for x in out):
        out.append(root)
