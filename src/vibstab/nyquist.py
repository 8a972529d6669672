"""The Nyquist response of a loop at one gain: the data of a Nyquist plot.

:func:`nyquist_response` computes, :meth:`NyquistResponse.plot` draws (with
:func:`vibstab.plot.nyquist`), as python-control's ``nyquist_response`` and
``NyquistResponseData``. The crossings of the negative real axis and the
encirclement count come from the exact engine (:func:`vibstab.stability_limits`, or
the measured-data limits for a loop with measured blocks), not from the sampled
locus, so they do not depend on the grid.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _validate as v
from ._results import SKIP, DictResult
from ._types import ArrayLike, ComplexArray, FloatArray
from .grids import frequency_grid
from .limits import Crossing, StabilityLimits, stability_limits
from .loop import Loop

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from .rig.measured_limits import MeasuredLimits

__all__ = ["NyquistResponse", "nyquist_response"]


@dataclass(frozen=True, eq=False)
class NyquistResponse(DictResult):
    """The open-loop locus ``L0(j Omega)`` of a loop and where ``-1/g`` lies against it.

    Attributes
    ----------
    gain : float
        Normalised gain ``g`` (unit ``gain_unit``).
    gain_unit : str
        ``"g/m"``, ``"g/c_crit"`` or ``"g/k"``.
    critical_point : float
        ``-1/g``: the closed loop is stable iff the locus of ``L0`` does not
        encircle it (``g L0`` does not encircle ``-1``).
    stable : bool or None
        Whether the closed loop is stable at ``gain`` (None: the data cannot tell).
    encirclements : int or None
        Clockwise encirclements ``N`` of ``-1/g`` by ``L0`` over the whole contour;
        ``N = Z - P`` with ``P = 0``, so ``N`` closed-loop poles lie in the right
        half-plane (see :meth:`vibstab.StabilityLimits.encirclements`; None when
        unbounded, when ``-1/g`` lies on the locus, or not decided by the data).
    crossings : tuple of Crossing
        The engine's crossings of the negative real axis by ``L0`` (all gains).
    frequencies : numpy.ndarray
        ``Omega`` of the sampled locus, increasing, > 0.
    response : numpy.ndarray
        ``L0(j Omega)`` at ``frequencies`` (complex; without the gain).
    limits : StabilityLimits or MeasuredLimits
        The limits the crossings and the count come from (not in :meth:`to_dict`).
    loop : Loop
        The loop (not in :meth:`to_dict`).
    """

    gain: float
    gain_unit: str
    critical_point: float
    stable: bool | None
    encirclements: int | None
    crossings: tuple[Crossing, ...]
    frequencies: FloatArray = field(repr=False)
    response: ComplexArray = field(repr=False)
    limits: StabilityLimits | MeasuredLimits = field(repr=False, metadata=SKIP)
    loop: Loop = field(repr=False, metadata=SKIP)

    @property
    def open_loop(self) -> ComplexArray:
        """``g L0(j Omega)``: the locus that the plot draws against ``-1``."""
        return np.asarray(self.gain * self.response)

    def plot(self, ax: Axes | None = None, **kw: Any) -> Axes:
        """Draw the locus ``g L0`` with ``-1`` and the crossings.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; a new figure if None.
        **kw
            Passed to :func:`vibstab.plot.nyquist` (``mirror``, line style).

        Returns
        -------
        matplotlib.axes.Axes
        """
        from . import plot

        return plot.nyquist(self, ax=ax, **kw)


def nyquist_response(
    loop: Loop,
    gain: float = 1.0,
    Omega: ArrayLike | None = None,
    *,
    limits: StabilityLimits | MeasuredLimits | None = None,
) -> NyquistResponse:
    """The Nyquist response of ``loop`` at normalised gain ``gain``.

    Parameters
    ----------
    loop : Loop
        The loop; a loop with measured blocks is sampled on its measured range.
    gain : float, optional
        Normalised gain ``g`` (``g/m``, ``g/c_crit`` or ``g/k``), > 0.
    Omega : array_like, optional
        Frequencies of the locus; by default :func:`vibstab.grids.frequency_grid`,
        which resolves the crossings and the closed-loop peaks at ``gain``.
    limits : StabilityLimits or MeasuredLimits, optional
        The limits of ``loop`` if already computed.

    Returns
    -------
    NyquistResponse

    Notes
    -----
    With a stable open loop (``P = 0``) the closed loop at gain ``g`` has ``Z = N``
    poles in the right half-plane, ``N`` the clockwise encirclements of ``-1/g`` by
    ``L0`` over the Nyquist contour (Nyquist's criterion). ``N`` is counted from the
    exact crossings of the negative real axis to the left of ``-1/g``: each crossing
    at ``0 < Omega < inf`` counts twice, with sign -1 when counter-clockwise.

    References
    ----------
    H. Nyquist, "Regeneration theory", Bell System Technical Journal 11 (1932) 126-147.

    Examples
    --------
    Velocity feedback with two high-pass filters, just above its max gain: one
    crossing, clockwise, so -1/g is encircled clockwise twice (two unstable poles).

    >>> from vibstab import make_loop, stability_limits
    >>> loop = make_loop("velocity", 0.05, highpass=2, alpha=10.0)
    >>> g = 1.01 * stability_limits(loop).max_gain
    >>> r = nyquist_response(loop, g)
    >>> r.stable, r.encirclements, len(r.crossings)
    (False, 2, 1)
    """
    g = v.positive("gain", gain)
    if limits is None:
        if loop.is_analytic:
            limits = stability_limits(loop)
        else:
            from .rig.measured_limits import measured_limits

            limits = measured_limits(loop)
    if Omega is not None:
        W = np.asarray(Omega, dtype=float)
    elif isinstance(limits, StabilityLimits):
        W = frequency_grid(loop, (g,), limits=limits)
    else:
        lo, hi = limits.frequency_range
        W = frequency_grid(loop, (g,), lo=lo, hi=hi)
    return NyquistResponse(
        gain=g,
        gain_unit=loop.gain_unit,
        critical_point=-1.0 / g,
        stable=limits.is_stable(g),
        encirclements=limits.encirclements(g),
        crossings=limits.crossings,
        frequencies=W,
        response=np.asarray(loop.l0(W), dtype=complex),
        limits=limits,
        loop=loop,
    )
