"""Plots shared by every area: Nyquist locus, closed-loop mobility, Bode diagram.

Each function takes a :class:`~vibstab.loop.Loop` (and gains), an optional
matplotlib ``ax`` to draw into, and returns the Axes it drew on. The data are
computed by the library (:meth:`Loop.l0`, :meth:`Loop.closed_loop_mobility`);
this module only draws. :func:`frequency_grid` builds the frequency grid used by
default: logarithmic, plus dense clusters at the plant resonance, at the
crossings of the negative real axis and at the closed-loop resonances, so that
the narrow peaks of loops near their stability limit are resolved.

This is the only module of vibstab that imports matplotlib; the computation
modules never do.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ._types import ArrayLike, FloatArray
from .loop import Loop

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["bode", "frequency_grid", "mobility", "nyquist"]

_CLUSTER = np.tan(np.linspace(-1.55, 1.55, 81))
"""Offsets, in half-widths, of the points placed around each resonance (dense at 0)."""


def _scales(loop: Loop) -> list[float]:
    """Characteristic frequencies of the loop: plant resonance, block corners, 1/tau."""
    z, p, _ = loop.zpk()
    out = [1.0]
    out.extend(float(abs(r)) for r in np.concatenate([z, p]) if abs(r) > 0.0)
    if loop.tau > 0.0:
        out.append(1.0 / (2.0 * math.pi * loop.tau))
    return out


def _closed_loop_resonances(loop: Loop, gain: float) -> list[tuple[float, float]]:
    """(frequency, half-width) of the lightly damped closed-loop poles of a rational loop."""
    num, den = loop.tf()
    n = max(num.size, den.size)
    poly = np.pad(den, (n - den.size, 0)) + gain * np.pad(num, (n - num.size, 0))
    if not np.any(poly):
        return []
    out = []
    for r in np.roots(np.trim_zeros(poly, "f")):
        if r.imag > 0.0 and abs(r.real) < r.imag:
            out.append((float(r.imag), max(abs(float(r.real)), 1e-14 * float(r.imag))))
    return out


def frequency_grid(
    loop: Loop,
    gains: Iterable[float] = (),
    *,
    lo: float | None = None,
    hi: float | None = None,
    n: int = 1500,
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

    Returns
    -------
    numpy.ndarray
        Sorted, unique frequencies in ``[lo, hi]``.

    Notes
    -----
    Around each resonance of half-width ``s`` (``s = zeta`` for the plant,
    ``|Re p|`` for a closed-loop pole ``p``) 81 points ``Omega_0 + s tan(x)``,
    ``x`` uniform in ``(-1.55, 1.55)``, are added, so a peak of any width is
    sampled within a small fraction of its half-width. For loops with a delay,
    where closed-loop poles are not computed, clusters of relative width down to
    1e-7 are placed at each crossing of the negative real axis (a loop near its
    limit resonates there).
    """
    from .limits import stability_limits

    sc = _scales(loop)
    lo_ = lo if lo is not None else 1e-3 * min(sc)
    hi_ = hi if hi is not None else 1e3 * max(sc)
    base = np.geomspace(lo_, hi_, n)
    extra: list[FloatArray] = [base]
    zeta = loop.plant.zeta
    if zeta < 1.0:
        extra.append(math.sqrt(1.0 - zeta**2) + zeta * _CLUSTER)
    gains = [float(g) for g in gains if g > 0.0]
    if loop.is_analytic:
        if loop.is_rational:
            for g in gains:
                for w0, s in _closed_loop_resonances(loop, g):
                    extra.append(w0 + s * _CLUSTER)
        lim = stability_limits(loop)
        rel = np.concatenate([-np.geomspace(1e-1, 1e-7, 40), [0.0], np.geomspace(1e-7, 1e-1, 40)])
        for c in lim.crossings:
            extra.append(c.frequency * (1.0 + rel))
    grid = np.concatenate(extra)
    grid = grid[(grid >= lo_) & (grid <= hi_)]
    return np.unique(grid)


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, new = plt.subplots()
    return new


def _gain_label(loop: Loop, gain: float) -> str:
    return f"{loop.gain_unit} = {gain:.4g}"


def nyquist(
    loop: Loop,
    gain: float = 1.0,
    ax: Axes | None = None,
    Omega: ArrayLike | None = None,
    *,
    mirror: bool = False,
    mark_minus_one: bool = True,
    **kw: Any,
) -> Axes:
    """Nyquist locus of the open loop ``g L0(j Omega)``.

    Parameters
    ----------
    loop : Loop
        The loop.
    gain : float, optional
        Normalised gain ``g`` (``g/m``, ``g/c_crit`` or ``g/k``).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure if None.
    Omega : array_like, optional
        Frequencies; :func:`frequency_grid` by default.
    mirror : bool, optional
        Also draw the negative-frequency half (the complex conjugate), thinner.
    mark_minus_one : bool, optional
        Mark the critical point ``(-1, 0)``.
    **kw
        Passed to ``ax.plot`` for the locus (``label``, ``ls``, ``color`` ...).

    Returns
    -------
    matplotlib.axes.Axes

    Notes
    -----
    The closed loop is stable iff the locus, over the whole Nyquist contour, does
    not encircle ``-1`` (the open loop is stable).
    """
    ax = _axes(ax)
    W = frequency_grid(loop, (gain,)) if Omega is None else np.asarray(Omega, dtype=float)
    L = loop.open_loop(W, gain)
    kw.setdefault("label", _gain_label(loop, gain))
    (line,) = ax.plot(L.real, L.imag, **kw)
    if mirror:
        ax.plot(L.real, -L.imag, color=line.get_color(), lw=0.5 * line.get_linewidth(),
                ls=line.get_linestyle())
    if mark_minus_one:
        ax.plot([-1.0], [0.0], "k+", ms=10, mew=1.5)
    ax.axhline(0.0, color="0.7", lw=0.5)
    ax.axvline(0.0, color="0.7", lw=0.5)
    ax.set_xlabel("Real")
    ax.set_ylabel("Imaginary")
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
        Frequencies; :func:`frequency_grid` (resolving every closed-loop peak) by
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
    loop: Loop,
    gain: float = 1.0,
    ax: tuple[Axes, Axes] | None = None,
    Omega: ArrayLike | None = None,
    **kw: Any,
) -> tuple[Axes, Axes]:
    """Bode diagram of the open loop ``g L0(j Omega)``: magnitude (dB) and phase (deg).

    Parameters
    ----------
    loop : Loop
        The loop.
    gain : float, optional
        Normalised gain.
    ax : (Axes, Axes), optional
        Magnitude and phase axes; a new figure with two stacked axes if None.
    Omega : array_like, optional
        Frequencies; :func:`frequency_grid` by default.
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
    W = frequency_grid(loop, (gain,)) if Omega is None else np.asarray(Omega, dtype=float)
    L = loop.open_loop(W, gain)
    kw.setdefault("label", _gain_label(loop, gain))
    a_mag.semilogx(W, 20.0 * np.log10(np.abs(L)), **kw)
    a_ph.semilogx(W, np.degrees(np.unwrap(np.angle(L))), **kw)
    a_mag.set_ylabel(r"$|g L_0|$ (dB)")
    a_ph.set_ylabel("Phase (deg)")
    a_ph.set_xlabel(r"Non-dimensional frequency $\Omega$")
    return a_mag, a_ph
