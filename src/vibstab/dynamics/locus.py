"""Root locus: the closed-loop poles over a range of gains."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _validate as v
from .._types import ArrayLike, ComplexArray, FloatArray
from ..errors import ParameterError
from ..limits import StabilityLimits, stability_limits
from ..loop import Loop
from . import _spectrum as sp
from .poles import ClosedLoopPoles, closed_loop_poles

if TYPE_CHECKING:
    from matplotlib.axes import Axes


@dataclass(frozen=True, eq=False)
class RootLocus:
    """Closed-loop poles against gain.

    Attributes
    ----------
    gains : ndarray
        Normalised gains, increasing (the max gain included when it exists).
    poles : ndarray of complex, shape (len(gains), n)
        At each gain the poles with ``imag >= 0``, rightmost first, padded with NaN.
    max_gain, critical_frequency : float or None
        From the stability engine.
    at_max_gain : ClosedLoopPoles or None
        The certified poles at the max gain: the critical pair is ``+- j Omega_c``.
    loop : Loop
        The loop.
    """

    gains: FloatArray
    poles: ComplexArray
    max_gain: float | None
    critical_frequency: float | None
    at_max_gain: ClosedLoopPoles | None
    loop: Loop = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: gains, the poles at each gain, and the max gain."""
        rows = []
        for row in self.poles:
            rows.append([{"real": float(p.real), "imag": float(p.imag)}
                         for p in row if np.isfinite(p)])
        return {
            "gains": [float(g) for g in self.gains],
            "poles": rows,
            "max_gain": self.max_gain,
            "critical_frequency": (None if self.critical_frequency is None
                                   or not math.isfinite(self.critical_frequency)
                                   else self.critical_frequency),
        }

    def plot(self, ax: Axes | None = None) -> Axes:
        """The locus in the ``p`` plane, coloured by gain, with the critical pair.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw (a new figure if None).
        """
        from ._plots import root_locus_plot

        return root_locus_plot(self, ax=ax)


def gain_array(gains: ArrayLike) -> FloatArray:
    """``gains`` as a sorted 1-D array, each checked finite and > 0."""
    arr = np.atleast_1d(np.asarray(gains, dtype=object))
    if arr.ndim != 1 or arr.size == 0:
        raise ParameterError("gains", gains, "a non-empty 1-D sequence of gains")
    return np.unique(np.array([v.positive("gains", g) for g in arr], dtype=float))


def default_gains(lim: StabilityLimits, count: int = 120) -> FloatArray:
    """Log-spaced gains from 1e-3 to 3 times the max gain (or 1e-3 to 1e3)."""
    ref = lim.max_gain if lim.max_gain is not None and math.isfinite(lim.max_gain) else 1.0
    hi = 3.0 if lim.max_gain is not None else 1e3
    return np.asarray(ref * np.geomspace(1e-3, hi, count))


def root_locus(
    loop: Loop, gains: ArrayLike | None = None, *, limits: StabilityLimits | None = None
) -> RootLocus:
    """The closed-loop poles of ``loop`` at each of ``gains``.

    Parameters
    ----------
    loop : Loop
        An analytic loop.
    gains : array_like, optional
        Normalised gains, each finite and > 0 (default: ``default_gains``). The
        max gain is added when the loop has one.
    limits : StabilityLimits, optional
        The loop's limits, if already computed.

    Returns
    -------
    RootLocus

    Notes
    -----
    Each gain is solved as in :func:`closed_loop_poles` (eigenvalues, or
    pseudospectral collocation and Newton with a delay); the max gain is solved
    with the certification.

    Examples
    --------
    >>> import vibstab as vs
    >>> loop = vs.make_loop("displacement", 0.05, delay=0.1)
    >>> rl = vs.root_locus(loop, [0.1, 1.0])
    >>> p = rl.at_max_gain.poles[0]
    >>> abs(p.real) < 1e-8, abs(p.imag - rl.critical_frequency) < 1e-8
    (True, True)
    """
    lim = stability_limits(loop) if limits is None else limits
    gs = default_gains(lim) if gains is None else gain_array(gains)
    at_max: ClosedLoopPoles | None = None
    if lim.max_gain is not None and math.isfinite(lim.max_gain) and lim.gain_checked_up_to is None:
        at_max = closed_loop_poles(loop, lim.max_gain, limits=lim)
        gs = np.union1d(gs, [lim.max_gain])
    gs = np.unique(gs)
    rows = [sp.one_per_pair(sp.roots(loop, float(g))[0]) for g in gs]
    if at_max is not None:
        rows[int(np.flatnonzero(gs == lim.max_gain)[0])] = np.asarray(at_max.poles)
    width = max(r.size for r in rows)
    poles = np.full((gs.size, width), np.nan + 0j, dtype=complex)
    for i, r in enumerate(rows):
        poles[i, :r.size] = r
    return RootLocus(gains=gs, poles=poles, max_gain=lim.max_gain,
                     critical_frequency=lim.critical_frequency, at_max_gain=at_max, loop=loop)
