"""Figures of a rig analysis and of a fit (matplotlib imported only when called).

The Nyquist, mobility and Bode panels are drawn by :mod:`vibstab.plot`; this module
adds a frequency axis in Hz, the measured-against-simulated Nyquist overlay
(Fig. 8 of the paper) and the residual plot of a fit.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import plot
from .._types import FloatArray
from ..grids import frequency_grid
from .analysis import RigAnalysis
from .compare import OpenLoopComparison
from .fit import FitResult
from .measured_limits import MeasuredLimits

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def _omega_grid(a: RigAnalysis) -> FloatArray:
    loop = a.loop
    gains = [a.recommended_gain] if a.recommended_gain else []
    if isinstance(a.limits, MeasuredLimits):
        lo, hi = a.limits.frequency_range
        return frequency_grid(loop, gains, lo=lo, hi=hi)
    return frequency_grid(loop, gains, limits=a.limits)


def _hz_axis(ax: Axes, fn: float) -> None:
    def to_hz(w: Any) -> Any:
        return np.asarray(w) * fn

    def to_omega(f: Any) -> Any:
        return np.asarray(f) / fn

    sec = ax.secondary_xaxis("top", functions=(to_hz, to_omega))
    sec.set_xlabel("Frequency (Hz)")


def figures(a: RigAnalysis, comparison: OpenLoopComparison | None = None) -> dict[str, Figure]:
    """The figures of an analysis: ``nyquist``, ``mobility``, ``bode`` (``nyquist_measured``).

    Parameters
    ----------
    a : RigAnalysis
        The analysis.
    comparison : OpenLoopComparison, optional
        A measured open loop to overlay on the model's Nyquist plot.

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        The Nyquist locus at the recommended gain (half the gain checked when the data
        cannot assess the limit) with the crossings, the closed-loop mobility without
        control, at that gain and at 99.9 % of the max gain, the Bode diagram, and the
        measured overlay if given. Close them when done.
    """
    import matplotlib.pyplot as plt

    loop = a.loop
    fn = loop.plant.natural_frequency_hz
    W = _omega_grid(a)
    g = a.recommended_gain if a.recommended_gain is not None else 1.0
    if a.recommended_gain is None and isinstance(a.limits, MeasuredLimits):
        g = 0.5 * a.limits.gain_checked_up_to  # cannot assess: half the gain checked
    unit = a.si_unit
    out: dict[str, Figure] = {}

    fig, ax = plt.subplots(figsize=(6, 5))
    plot.nyquist(a.limits, g, ax=ax, Omega=W, label=f"{loop.gain_to_si(g):.4g} {unit}")
    ax.set_title(f"{a.rig.name}\nopen loop at the recommended gain")
    ax.legend()
    out["nyquist"] = fig

    fig, ax = plt.subplots(figsize=(7, 4.5))
    gains = [0.0, g] + ([0.999 * a.limits.max_gain] if a.limits.max_gain else [])
    labels = ["no control", f"recommended, {loop.gain_to_si(g):.4g} {unit}"]
    if len(gains) == 3:
        labels.append(f"99.9 % of max, {loop.gain_to_si(gains[2]):.4g} {unit}")
    plot.mobility(loop, gains, ax=ax, Omega=W, labels=labels)
    _hz_axis(ax, fn)
    ax.legend()
    out["mobility"] = fig

    fig, (am, ap) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    plot.bode(a.limits, g, ax=(am, ap), Omega=W, label=f"{loop.gain_to_si(g):.4g} {unit}")
    _hz_axis(am, fn)
    am.legend()
    out["bode"] = fig

    if comparison is not None:
        fig, ax = plt.subplots(figsize=(6, 5))
        nyquist_overlay(comparison, ax)
        out["nyquist_measured"] = fig
    return out


def analysis_figures(
    a: RigAnalysis, out_dir: str | Path, comparison: OpenLoopComparison | None = None
) -> list[Path]:
    """Write ``nyquist.png``, ``mobility.png``, ``bode.png`` (and ``nyquist_measured.png``).

    Parameters
    ----------
    a : RigAnalysis
        The analysis.
    out_dir : str or Path
        Folder, created if needed.
    comparison : OpenLoopComparison, optional
        A measured open loop to overlay on the model's Nyquist plot.

    Returns
    -------
    list of Path
        The files written (the figures of :func:`figures`, closed once saved).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [save_figure(fig, out / f"{name}.png")
            for name, fig in figures(a, comparison).items()]


def nyquist_overlay(c: OpenLoopComparison, ax: Axes | None = None) -> Axes:
    """Simulated (solid) and measured (dotted) Nyquist loci, as the paper's Fig. 8.

    Parameters
    ----------
    c : OpenLoopComparison
        A model against a measured open loop (:func:`vibstab.rig.compare_open_loop`).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure if None.
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    ax.plot(c.dense_model.real, c.dense_model.imag, "-", label="simulation")
    ax.plot(c.measured.real, c.measured.imag, ":", marker=".", ms=3,
            label=f"measured ({c.source})")
    ax.plot([-1.0], [0.0], "k+", ms=10, mew=1.5)
    ax.axhline(0.0, color="0.7", lw=0.5)
    ax.axvline(0.0, color="0.7", lw=0.5)
    how = "fitted" if c.gain_fitted else "given"
    ax.set_title(f"open loop at {c.gain_si:.4g} {c.loop.si_unit} ({how})")
    ax.set_xlabel("Real")
    ax.set_ylabel("Imaginary")
    ax.legend()
    return ax


def fit_figure(fit: FitResult) -> Figure:
    """Data against fit (magnitude, phase) and the residuals in dB and degrees.

    Parameters
    ----------
    fit : FitResult
        A fit from :func:`vibstab.rig.fit_response`.
    """
    import matplotlib.pyplot as plt

    f = fit.frequency_hz
    h = fit.data
    m = fit.response(f)
    r = m / h
    fig, axes = plt.subplots(2, 2, sharex=True, figsize=(10, 6))
    axes[0, 0].semilogx(f, 20 * np.log10(np.abs(h)), ".", ms=3, label="data")
    axes[0, 0].semilogx(f, 20 * np.log10(np.abs(m)), "-", label=f"fit: {fit.model}")
    axes[0, 0].set_ylabel("Magnitude (dB)")
    axes[0, 0].legend()
    axes[1, 0].semilogx(f, np.degrees(np.unwrap(np.angle(h))), ".", ms=3)
    axes[1, 0].semilogx(f, np.degrees(np.unwrap(np.angle(m))), "-")
    axes[1, 0].set_ylabel("Phase (deg)")
    axes[1, 0].set_xlabel("Frequency (Hz)")
    axes[0, 1].semilogx(f, 20 * np.log10(np.abs(r)), ".", ms=3)
    axes[0, 1].axhline(0.0, color="0.5", lw=0.5)
    axes[0, 1].set_ylabel("Residual, fit/data (dB)")
    axes[1, 1].semilogx(f, np.degrees(np.angle(r)), ".", ms=3)
    axes[1, 1].axhline(0.0, color="0.5", lw=0.5)
    axes[1, 1].set_ylabel("Residual, fit - data (deg)")
    axes[1, 1].set_xlabel("Frequency (Hz)")
    fig.suptitle(f"{fit.source}: rms relative residual {fit.residual_rms:.3g}")
    fig.tight_layout()
    return fig


def save_figure(fig: Figure, path: Path) -> Path:
    """Write ``fig`` to ``path`` (110 dpi, tight) and close it; returns ``path``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure; it is closed after writing.
    path : pathlib.Path
        Output file; the format follows its suffix (``.png``, ``.svg``, ``.pdf``).
    """
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path



__all__ = ["analysis_figures", "figures", "fit_figure", "nyquist_overlay", "save_figure"]
