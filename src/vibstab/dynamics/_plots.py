"""Figures of the dynamics results (imported lazily by their ``.plot()`` methods)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .damping import DampingCurve
    from .locus import RootLocus
    from .poles import ClosedLoopPoles
    from .simulate import Simulation


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=(6.0, 4.5))[1]


def pole_map(r: ClosedLoopPoles, ax: Axes | None = None) -> Axes:
    """Closed-loop poles (both members of each pair) in the ``p`` plane."""
    ax = _axes(ax)
    p = np.asarray(r.poles, dtype=complex)
    both = np.concatenate([p, np.conj(p[p.imag > 0])])
    ax.axvline(0.0, color="0.6", lw=0.8)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.plot(both.real, both.imag, "x", color="C3", ms=7, label="closed-loop poles")
    if r.neutral_abscissa is not None:
        ax.axvline(r.neutral_abscissa, color="C1", ls="--", lw=1.0,
                   label=f"neutral abscissa {r.neutral_abscissa:.3g}")
    ax.set_xlabel("Re p  (p = s / omega_n)")
    ax.set_ylabel("Im p")
    state = "stable" if r.stable else "unstable"
    ax.set_title(f"gain {r.gain:.4g}: {state}, {'certified' if r.certified else 'NOT certified'}")
    ax.legend(loc="best", fontsize=8)
    return ax


def root_locus_plot(rl: RootLocus, ax: Axes | None = None) -> Axes:
    """The locus coloured by log gain, the critical pair at the max gain marked."""
    ax = _axes(ax)
    G = np.repeat(rl.gains[:, None], rl.poles.shape[1], axis=1)
    ok = np.isfinite(rl.poles)
    pts = rl.poles[ok]
    sc = ax.scatter(np.concatenate([pts.real, pts.real]), np.concatenate([pts.imag, -pts.imag]),
                    c=np.log10(np.concatenate([G[ok], G[ok]])), s=6, cmap="viridis")
    ax.figure.colorbar(sc, ax=ax, label="log10 gain")
    ax.axvline(0.0, color="0.6", lw=0.8)
    if rl.at_max_gain is not None and rl.critical_frequency is not None:
        w = rl.critical_frequency
        ax.plot([0.0, 0.0], [w, -w], "o", mfc="none", color="C3", ms=9,
                label=f"max gain {rl.max_gain:.4g}: +-j {w:.4g}")
        ax.legend(loc="best", fontsize=8)
    ax.set_xlabel("Re p")
    ax.set_ylabel("Im p")
    ax.set_title("root locus")
    return ax


def time_response(sim: Simulation, fig: Figure | None = None) -> Figure:
    """Four stacked panels: displacement, velocity, acceleration, control force."""
    import matplotlib.pyplot as plt

    if fig is None:
        fig = plt.figure(figsize=(7.0, 7.0))
    axes = fig.subplots(4, 1, sharex=True)
    physical = sim.loop.plant.is_physical
    if physical:
        t, data = sim.time_s, sim.si()
        units = {"displacement": "m", "velocity": "m/s", "acceleration": "m/s^2",
                 "control_force": "N"}
    else:
        t = sim.time
        data = {"displacement": sim.displacement, "velocity": sim.velocity,
                "acceleration": sim.acceleration, "control_force": sim.control_force}
        units = dict.fromkeys(data, "normalised")
    for ax, (key, y) in zip(axes, data.items(), strict=True):
        ax.plot(t, y, lw=0.9)
        ax.set_ylabel(f"{key.replace('_', ' ')}\n({units[key]})", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)" if physical else "time (natural periods)")
    axes[0].set_title(f"{sim.input} response at gain {sim.gain:.4g} ({sim.loop.gain_unit})")
    fig.tight_layout()
    return fig


def damping_plot(c: DampingCurve, ax: Axes | None = None) -> Axes:
    """Damping ratio of the plant mode against gain."""
    ax = _axes(ax)
    ax.semilogx(c.gains, c.damping_ratio, color="C0", label="plant mode")
    ax.plot([c.optimum.gain], [c.optimum.damping_ratio], "o", color="C3",
            label=f"optimum {c.optimum.gain:.4g}: zeta {c.optimum.damping_ratio:.3g}")
    if c.max_gain is not None:
        ax.axvline(c.max_gain, color="C1", ls="--", label=f"max gain {c.max_gain:.4g}")
    ax.set_xlabel(f"gain ({c.loop.gain_unit})")
    ax.set_ylabel("closed-loop damping ratio")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3, which="both")
    return ax
