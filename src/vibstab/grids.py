"""Frequency grids and resonances of a loop (compute layer: no matplotlib).

:func:`resonances` is the one resonance finder of vibstab: the plant's resonance and
the closed-loop peaks at a gain, each as a frequency and a half-width. It places the
quadrature breakpoints of :mod:`vibstab.response` and the clusters of
:func:`frequency_grid`, the default grid of the plots, the paper's figures and the
Nyquist responses: logarithmic, plus dense clusters at the plant resonance, at the
crossings of the negative real axis and at the closed-loop resonances, so that the
narrow peaks of loops near their stability limit are resolved.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from ._types import FloatArray
from .loop import Loop

if TYPE_CHECKING:
    from .limits import StabilityLimits

__all__ = ["closed_loop_resonances", "frequency_grid", "resonances"]

_CLUSTER = np.tan(np.linspace(-1.55, 1.55, 81))
"""Offsets, in half-widths, of the points placed around each resonance (dense at 0)."""


def closed_loop_resonances(
    loop: Loop, gain: float, *, min_width: float = 1e-15
) -> list[tuple[float, float]]:
    """(frequency, half-width) of the closed-loop peaks of ``loop`` at ``gain``.

    Parameters
    ----------
    loop : Loop
        An analytic loop (measured blocks give no resonances).
    gain : float
        Normalised gain; 0 gives none.
    min_width : float, optional
        Floor of the half-width, relative to the frequency (a pole on the imaginary
        axis still gets a cluster of nonzero width).

    Returns
    -------
    list of (float, float)

    Notes
    -----
    Rational loops: every closed-loop pole ``p`` with ``Im p > 0`` (roots of
    ``D + g N``) gives ``(Im p, |Re p|)``. Loops with a delay: each crossing
    ``Omega_0`` of the negative real axis gives ``(Omega_0, |1 + g L0| / |g L0'|)``,
    the distance to ``-1`` over the speed of the locus (the half-width of the peak
    of ``1/|1 + g L0|`` to first order).

    Examples
    --------
    >>> from vibstab import make_loop
    >>> [(round(w, 6), round(s, 6)) for w, s in closed_loop_resonances(
    ...     make_loop("velocity", 0.05), 0.05)]  # zeta + g = 0.1
    [(0.994987, 0.1)]
    """
    if gain == 0.0 or not loop.is_analytic:
        return []
    out: list[tuple[float, float]] = []
    if loop.is_rational:
        num, den = loop.tf()
        n = max(num.size, den.size)
        poly = np.pad(den, (n - den.size, 0)) + gain * np.pad(num, (n - num.size, 0))
        if not np.any(poly):
            return []
        for r in np.roots(np.trim_zeros(poly, "f")):
            if r.imag > 0.0:
                out.append((float(r.imag), max(abs(float(r.real)), min_width * float(r.imag))))
        return out
    from .limits import stability_limits

    for c in stability_limits(loop).crossings:
        w0 = c.frequency
        h = 1e-7 * w0
        dl = (loop.l0(w0 + h) - loop.l0(w0 - h)) / (2.0 * h)
        dist = abs(1.0 + gain * complex(loop.l0(w0)))
        slope = abs(gain * complex(dl))
        out.append((w0, max(dist / slope if slope > 0 else w0, min_width * w0)))
    return out


def resonances(loop: Loop, gain: float) -> list[tuple[float, float]]:
    """(frequency, half-width) of the peaks of ``|T|`` and ``|G|``: plant first.

    The plant's resonance ``(sqrt(1 - zeta^2), zeta)`` (when ``zeta < 1``), then
    :func:`closed_loop_resonances`.

    Parameters
    ----------
    loop : Loop
        Any loop; only the plant's resonance is returned for one with measured
        blocks.
    gain : float
        Normalised gain (in the loop's ``gain_unit``); 0 gives the plant's alone.

    Returns
    -------
    list of (float, float)
        Normalised frequency ``Omega`` and half-width of each peak.
    """
    z = loop.plant.zeta
    out: list[tuple[float, float]] = []
    if z < 1.0:
        out.append((math.sqrt(1.0 - z * z), z))
    return out + closed_loop_resonances(loop, gain)


def _scales(loop: Loop) -> list[float]:
    """Characteristic frequencies of the loop: plant resonance, block corners, 1/tau."""
    z, p, _ = loop.zpk()
    out = [1.0]
    out.extend(float(abs(r)) for r in np.concatenate([z, p]) if abs(r) > 0.0)
    if loop.tau > 0.0:
        out.append(1.0 / (2.0 * math.pi * loop.tau))
    return out


def frequency_grid(
    loop: Loop,
    gains: Iterable[float] = (),
    *,
    lo: float | None = None,
    hi: float | None = None,
    n: int = 1500,
    limits: StabilityLimits | None = None,
) -> FloatArray:
    """A frequency grid that resolves the features of ``loop`` at ``gains``.

    Parameters
    ----------
    loop : Loop
        The loop.
    gains : iterable of float, optional
        Normalised gains whose closed-loop resonances must be resolved.
    lo, hi : float, optional
        Range of ``Omega``; by default three decades beyond the slowest and the
        fastest characteristic frequency (plant resonance, block corners,
        ``1/(2 pi tau)``).
    n : int, optional
        Number of logarithmically spaced base points.
    limits : StabilityLimits, optional
        The limits of ``loop`` if already computed (their crossings are clustered).

    Returns
    -------
    numpy.ndarray
        Sorted, unique frequencies in ``[lo, hi]``.

    Notes
    -----
    Around each resonance of half-width ``s`` (``s = zeta`` for the plant,
    ``|Re p|`` for a lightly damped closed-loop pole ``p``, ``|Re p| < Im p``) 81
    points ``Omega_0 + s tan(x)``, ``x`` uniform in ``(-1.55, 1.55)``, are added, so
    a peak of any width is sampled within a small fraction of its half-width. For
    loops with a delay, where closed-loop poles are not computed, clusters of
    relative width down to 1e-7 are placed at each crossing of the negative real
    axis (a loop near its limit resonates there).

    Examples
    --------
    >>> from vibstab import make_loop
    >>> W = frequency_grid(make_loop("velocity", 0.05), [1.0])
    >>> bool(W[0] >= 1e-3 and W[-1] <= 1e3 and (W.size > 1500))
    True
    """
    sc = _scales(loop)
    lo_ = lo if lo is not None else 1e-3 * min(sc)
    hi_ = hi if hi is not None else 1e3 * max(sc)
    base = np.geomspace(lo_, hi_, n)
    extra: list[FloatArray] = [base]
    zeta = loop.plant.zeta
    if zeta < 1.0:
        extra.append(math.sqrt(1.0 - zeta**2) + zeta * _CLUSTER)
    gs = [float(g) for g in gains if g > 0.0]
    if loop.is_analytic:
        if loop.is_rational:
            for g in gs:
                for w0, s in closed_loop_resonances(loop, g, min_width=1e-14):
                    if s < w0:
                        extra.append(w0 + s * _CLUSTER)
        if limits is None:
            from .limits import stability_limits

            limits = stability_limits(loop)
        rel = np.concatenate([-np.geomspace(1e-1, 1e-7, 40), [0.0], np.geomspace(1e-7, 1e-1, 40)])
        for c in limits.crossings:
            extra.append(c.frequency * (1.0 + rel))
    grid = np.concatenate(extra)
    grid = grid[(grid >= lo_) & (grid <= hi_)]
    return np.unique(grid)
