"""Plots shared by every area: Nyquist locus, margins, closed-loop mobility, Bode diagram.

The presentation layer: each function takes a result (a
:class:`~vibstab.nyquist.NyquistResponse`, :class:`~vibstab.StabilityLimits`,
:class:`~vibstab.rig.MeasuredLimits` or :class:`~vibstab.Margins`), or a
:class:`~vibstab.loop.Loop` for convenience (the data then come from
:func:`vibstab.nyquist_response`), an optional matplotlib ``ax`` to draw into, and
returns the Axes it drew on. Nothing is computed here; the default frequency grid is
:func:`vibstab.grids.frequency_grid` (re-exported here as ``vibstab.plot.frequency_grid``).

matplotlib is imported only when a figure is made, and no computation module imports
this one: the ``.plot()`` methods of the results import it inside the method.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ._types import ArrayLike
from .grids import frequency_grid
from .limits import StabilityLimits
from .loop import Loop
from .margins import Margins
from .nyquist import NyquistResponse, nyquist_response

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from .rig.measured_limits import MeasuredLimits

__all__ = ["bode", "frequency_grid", "margins", "mobility", "nyquist"]

def _response(
    data: NyquistResponse | StabilityLimits | MeasuredLimits | Loop,
    gain: float | None,
    Omega: ArrayLike | None,
) -> NyquistResponse:
    """The Nyquist response to draw, computed by :func:`nyquist_response` if needed."""
    if isinstance(data, NyquistResponse):
        if gain is not None and gain != data.gain:
            raise ValueError("gain differs from the response's; compute a new response")
        if Omega is not None:
            return nyquist_response(data.loop, data.gain, Omega, limits=data.limits)
        return data
    if isinstance(data, Loop):
        return nyquist_response(data, 1.0 if gain is None else gain, Omega)
    if data.loop is None:
        raise ValueError("these limits carry no loop to draw")
    if gain is None and data.max_gain is not None:
        gain = data.max_gain
    elif gain is None:
        checked = data.gain_checked_up_to
        gain = 0.5 * checked if checked is not None and math.isfinite(checked) else 1.0
    return nyquist_response(data.loop, gain, Omega, limits=data)


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, new = plt.subplots()
    return new


def _gain_label(loop: Loop, gain: float) -> str:
    return f"{loop.gain_unit} = {gain:.4g}"


def nyquist(
    data: NyquistResponse | StabilityLimits | MeasuredLimits | Loop,
    gain: float | None = None,
    ax: Axes | None = None,
    Omega: ArrayLike | None = None,
    *,
    mirror: bool = False,
    mark_minus_one: bool = True,
    mark_crossings: bool = True,
    **kw: Any,
) -> Axes:
    """Nyquist locus of the open loop ``g L0(j Omega)`` against ``-1``.

    Parameters
    ----------
    data : NyquistResponse, StabilityLimits, MeasuredLimits or Loop
        What to draw: a response as is; limits at ``gain`` (default: their max gain,
        else half the gain checked, else 1); a loop at ``gain`` (default 1). Limits
        and loops go through :func:`vibstab.nyquist_response`.
    gain : float, optional
        Normalised gain ``g`` (``g/m``, ``g/c_crit`` or ``g/k``); for a response, None
        or its own gain.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure if None.
    Omega : array_like, optional
        Frequencies; :func:`~vibstab.grids.frequency_grid` (or the response's) by default.
    mirror : bool, optional
        Also draw the negative-frequency half (the complex conjugate), thinner.
    mark_minus_one : bool, optional
        Mark the critical point ``(-1, 0)``.
    mark_crossings : bool, optional
        Mark the engine's crossings of the negative real axis inside the drawn
        frequency range, at ``g Re L0``, as open circles.
    **kw
        Passed to ``ax.plot`` for the locus (``label``, ``ls``, ``color`` ...).

    Returns
    -------
    matplotlib.axes.Axes
        The first line is the locus; then the mirror, ``-1`` and the crossings, each
        only if asked for (and there are crossings).

    Notes
    -----
    The closed loop is stable iff the locus, over the whole Nyquist contour, does
    not encircle ``-1`` (the open loop is stable).
    """
    r = _response(data, gain, Omega)
    ax = _axes(ax)
    L = r.open_loop
    kw.setdefault("label", _gain_label(r.loop, r.gain))
    (line,) = ax.plot(L.real, L.imag, **kw)
    if mirror:
        ax.plot(L.real, -L.imag, color=line.get_color(), lw=0.5 * line.get_linewidth(),
                ls=line.get_linestyle())
    if mark_minus_one:
        ax.plot([-1.0], [0.0], "k+", ms=10, mew=1.5)
    W = r.frequencies
    shown = [c for c in r.crossings if W.size and W[0] <= c.frequency <= W[-1]]
    if mark_crossings and shown:
        ax.plot([r.gain * c.real for c in shown], [0.0] * len(shown), "o", ls="none",
                mfc="none", color=line.get_color(), label="crossings")
    ax.axhline(0.0, color="0.7", lw=0.5)
    ax.axvline(0.0, color="0.7", lw=0.5)
    ax.set_xlabel("Real")
    ax.set_ylabel("Imaginary")
    return ax


def margins(
    m: Margins, ax: Axes | None = None, Omega: ArrayLike | None = None, **kw: Any
) -> Axes:
    """Nyquist locus near ``-1`` with the gain and phase margins of ``m`` drawn.

    Parameters
    ----------
    m : Margins
        The margins, with their loop (as :func:`vibstab.margins` returns them).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure if None.
    Omega : array_like, optional
        Frequencies of the locus.
    **kw
        Passed to :func:`nyquist` for the locus.

    Returns
    -------
    matplotlib.axes.Axes
        Lines in order: the locus, ``-1``, the unit circle ``|g L0| = 1``, then the
        gain-margin point ``(-1/GM, 0)`` and the phase-margin point
        ``-exp(j PM)`` on the unit circle, where they exist.

    Notes
    -----
    The locus meets the negative real axis at ``-1/GM`` and the unit circle at
    angle ``PM - 180 deg``; the view is the square ``[-2.5, 1.5] x [-2, 2]``.
    """
    if m.loop is None:
        raise ValueError("these margins carry no loop to draw")
    ax = nyquist(m.loop, m.gain, ax=ax, Omega=Omega, mark_crossings=False, **kw)
    t = np.linspace(0.0, 2.0 * math.pi, 361)
    ax.plot(np.cos(t), np.sin(t), ":", color="0.5", lw=0.8, label="|g L0| = 1")
    if m.gain_margin is not None and m.gain_margin > 0.0 and m.gain_margin_db is not None:
        ax.plot([-1.0 / m.gain_margin], [0.0], "s", ls="none",
                label=f"gain margin {m.gain_margin_db:.3g} dB")
    if m.phase_margin_deg is not None:
        p = -np.exp(1j * math.radians(m.phase_margin_deg))
        ax.plot([p.real], [p.imag], "^", ls="none",
                label=f"phase margin {m.phase_margin_deg:.3g} deg")
    ax.set_xlim(-2.5, 1.5)
    ax.set_ylim(-2.0, 2.0)
    return ax


def mobility(
    loop: Loop,
    gains: float | Sequence[float] = 0.0,
    ax: Axes | None = None,
    Omega: ArrayLike | None = None,
    *,
    labels: Sequence[str] | None = None,
    **kw: Any,
) -> Axes:
    """Closed-loop non-dimensional mobility ``|c Xdot/F_p|`` in dB against ``Omega``.

    Parameters
    ----------
    loop : Loop
        The loop.
    gains : float or sequence of float, optional
        Normalised gains, one curve each (0 is the uncontrolled plant).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure if None.
    Omega : array_like, optional
        Frequencies; :func:`~vibstab.grids.frequency_grid` (resolving every closed-loop peak) by
        default.
    labels : sequence of str, optional
        One legend label per gain; ``"<unit> = <gain>"`` by default.
    **kw
        Passed to ``ax.plot`` for every curve.

    Returns
    -------
    matplotlib.axes.Axes

    Notes
    -----
    Plots ``20 log10 |G / (1 + g L0)|`` (Eq. 1) on a logarithmic frequency axis.
    """
    ax = _axes(ax)
    gs = [float(gains)] if isinstance(gains, int | float) else [float(g) for g in gains]
    W = frequency_grid(loop, gs) if Omega is None else np.asarray(Omega, dtype=float)
    if labels is not None and len(labels) != len(gs):
        raise ValueError("labels must have one entry per gain")
    for i, g in enumerate(gs):
        y = 20.0 * np.log10(np.abs(loop.closed_loop_mobility(W, g)))
        lab = labels[i] if labels is not None else _gain_label(loop, g)
        ax.semilogx(W, y, label=lab, **kw)
    ax.set_xlabel(r"Non-dimensional frequency $\Omega$")
    ax.set_ylabel(r"Mobility $|c\dot X/F_p|$ (dB)")
    return ax


def bode(
    data: NyquistResponse | StabilityLimits | MeasuredLimits | Loop,
    gain: float | None = None,
    ax: tuple[Axes, Axes] | None = None,
    Omega: ArrayLike | None = None,
    **kw: Any,
) -> tuple[Axes, Axes]:
    """Bode diagram of the open loop ``g L0(j Omega)``: magnitude (dB) and phase (deg).

    Parameters
    ----------
    data : NyquistResponse, StabilityLimits, MeasuredLimits or Loop
        The response to draw, or what :func:`vibstab.nyquist_response` computes it
        from (as in :func:`nyquist`).
    gain : float, optional
        Normalised gain (a loop's default: 1).
    ax : (Axes, Axes), optional
        Magnitude and phase axes; a new figure with two stacked axes if None.
    Omega : array_like, optional
        Frequencies; :func:`~vibstab.grids.frequency_grid` by default.
    **kw
        Passed to ``ax.plot`` for both curves.

    Returns
    -------
    (matplotlib.axes.Axes, matplotlib.axes.Axes)
        The magnitude and the phase axes.

    Notes
    -----
    The phase is unwrapped along the grid; the negative real axis is at odd
    multiples of 180 degrees.
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, (a_mag, a_ph) = plt.subplots(2, 1, sharex=True)
    else:
        a_mag, a_ph = ax
    r = _response(data, gain, Omega)
    W = r.frequencies
    L = r.open_loop
    kw.setdefault("label", _gain_label(r.loop, r.gain))
    a_mag.semilogx(W, 20.0 * np.log10(np.abs(L)), **kw)
    a_ph.semilogx(W, np.degrees(np.unwrap(np.angle(L))), **kw)
    a_mag.set_ylabel(r"$|g L_0|$ (dB)")
    a_ph.set_ylabel("Phase (deg)")
    a_ph.set_xlabel(r"Non-dimensional frequency $\Omega$")
    return a_mag, a_ph
