"""The data behind the paper's figures, computed from the engine (no drawing here).

Each ``figN()`` returns a :class:`FigureData`: panels of curves (arrays) with the
parameters and the assumptions where the paper leaves a value unstated. Drawing is
in :mod:`vibstab.paper.draw`.

Conventions of Section 2 (Figs 2 and 3a): the paper's gains there are ``g/m``,
``g/c`` and ``g/k`` (Eqs 3a-3c); vibstab's velocity gain is ``g/c_crit = zeta g/c``.
From Section 3 on, the paper uses ``g/c_crit`` (Table 1), as vibstab does.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from typing import Any, Literal

import numpy as np

from .._types import GAIN_UNITS, QUANTITIES, FloatArray, Quantity
from ..grids import frequency_grid
from ..limits import stability_limits
from ..loop import Loop, make_loop
from ..plant import Plant
from ..response import Weighting, mean_square
from . import section5

ZETA = 0.05
FRACTION = 0.999
"""Figs 4 to 6 use 99.9 % of each maximum gain (Section 3)."""
STYLE: dict[str, str] = {"acceleration": "--", "velocity": "-.", "displacement": ":"}
"""Line styles of Fig. 2a (no control: solid)."""


@dataclass(frozen=True)
class Curve:
    """One line of a panel: ``x``, ``y`` and its legend label and line style."""

    label: str
    x: FloatArray
    y: FloatArray
    style: str = "-"
    frequency: FloatArray | None = None
    """For Nyquist curves, the normalised frequency ``Omega`` of each point."""
    width: float = 1.2
    """Line width (points); a wide light line stays visible under a curve drawn on it."""
    color: str | None = None

    def __repr__(self) -> str:
        return f"Curve({self.label!r}, {self.x.size} points, style={self.style!r})"


@dataclass(frozen=True)
class Panel:
    """One axes of a figure.

    ``kind`` is ``"nyquist"`` (real vs imaginary, the point -1 marked), ``"semilogx"``
    (frequency axes) or ``"linear"``. ``inset`` (Nyquist panels) is the ``(x0, x1, y0,
    y1)`` box drawn enlarged in an inset, around the critical point ``marker``.
    """

    title: str
    kind: Literal["nyquist", "semilogx", "semilogy", "loglog", "linear"]
    xlabel: str
    ylabel: str
    curves: tuple[Curve, ...]
    note: str = ""
    xlim: tuple[float, float] | None = None
    ylim: tuple[float, float] | None = None
    inset: tuple[float, float, float, float] | None = None
    marker: complex = -1.0 + 0.0j


@dataclass(frozen=True)
class FigureData:
    """A figure's data: id (e.g. ``"fig4a"``), panels, parameters and assumptions."""

    id: str
    title: str
    panels: tuple[Panel, ...]
    parameters: dict[str, Any] = field(default_factory=dict)
    assumptions: tuple[str, ...] = ()

    def caption(self) -> str:
        """The parameters and assumptions in one line, as written on the figure."""
        parts = [f"{k} = {_fmt(v)}" for k, v in self.parameters.items()]
        text = "; ".join(parts)
        if self.assumptions:
            text += ". Assumed: " + "; ".join(self.assumptions)
        return text


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_fmt(x)}" for k, x in v.items()) + "}"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


def _db(x: np.ndarray) -> FloatArray:
    return np.asarray(20.0 * np.log10(np.abs(x)), dtype=float)


MOBILITY_DB = r"Mobility $|c\dot X/F_p|$ (dB)"
OMEGA = r"Non-dimensional frequency $\Omega$"

# --- Section 2 ------------------------------------------------------------------


def section2_gain(feedback: Quantity, paper_gain: float, zeta: float = ZETA) -> float:
    """Convert a Section 2 gain (``g/m``, ``g/c``, ``g/k``) to vibstab's (``g/c_crit``)."""
    return paper_gain * zeta if feedback == "velocity" else paper_gain


def _section2_label(feedback: str) -> str:
    return {"acceleration": "g/m", "velocity": "g/c", "displacement": "g/k"}[feedback]


def fig2a(zeta: float = ZETA, gain: float = 10.0) -> FigureData:
    """Fig. 2a: closed-loop mobility of the ideal loops (Eqs 3a-3c), gains 10.

    Parameters
    ----------
    zeta : float, default 0.05
        Damping ratio of the plant (the paper's figures use 0.05).
    gain : float, default 10.0
        The Section 2 gain ``g/m``, ``g/c`` or ``g/k`` of each loop (velocity is
        normalised by the plant's damping ``c``, not ``c_crit``, as the paper's
        Section 2 does).
    """
    W = np.unique(np.concatenate([
        np.geomspace(0.01, 100.0, 2001),
        *[w0 + zeta * np.tan(np.linspace(-1.5, 1.5, 61)) * w0
          for w0 in (1.0, 1.0 / math.sqrt(1 + gain), math.sqrt(1 + gain))]]))
    W = W[(W >= 0.01) & (W <= 100.0)]
    curves = [Curve("no control", W, _db(Plant(zeta).mobility(W)), "-")]
    for fb in QUANTITIES:
        loop = make_loop(fb, zeta)
        g = section2_gain(fb, gain, zeta)
        curves.append(Curve(f"{fb} feedback, {_section2_label(fb)} = {gain:g}", W,
                            _db(loop.closed_loop_mobility(W, g)), STYLE[fb]))
    return FigureData(
        "fig2a", "Fig. 2a: closed-loop mobility, ideal feedback",
        (Panel("", "semilogx", OMEGA, MOBILITY_DB, tuple(curves)),),
        {"zeta": zeta, "g/m": gain, "g/c": gain, "g/k": gain, "g/c_crit (velocity)": gain * zeta},
    )


def fig2b(zeta: float = ZETA, gains: FloatArray | None = None,
          band: tuple[float, float] = (0.01, 100.0)) -> FigureData:
    """Fig. 2b: change in mean-square mobility over ``0.01 <= Omega <= 100`` against gain.

    Two panels: per logarithmic frequency (``dOmega/Omega``, which reproduces the paper's
    single dashed line for acceleration and displacement) and white noise
    (``dOmega``, the weighting the text motivates).

    Parameters
    ----------
    zeta : float, default 0.05
        Damping ratio of the plant (the paper's figures use 0.05).
    gains : array_like of float, optional
        Section 2 gains ``g/m``, ``g/c``, ``g/k`` (>= 0); by default 41 values from 0
        to 10.
    band : (float, float), default (0.01, 100.0)
        Normalised frequency band ``(Omega_lo, Omega_hi)`` of the mean square,
        ``0 < Omega_lo < Omega_hi``.
    """
    gs = np.linspace(0.0, 10.0, 41) if gains is None else np.asarray(gains, dtype=float)
    panels = []
    options: tuple[tuple[Weighting, str], ...] = (
        ("log", "per logarithmic frequency, dOmega/Omega"), ("uniform", "white noise, dOmega"))
    for weighting, title in options:
        curves = []
        order: tuple[Quantity, ...] = ("velocity", "acceleration", "displacement")
        for fb in order:
            loop = make_loop(fb, zeta)
            y = [mean_square(loop, section2_gain(fb, float(g), zeta), band,
                             weighting=weighting).ratio_db for g in gs]
            style = "-" if fb == "velocity" else ("--" if fb == "acceleration" else ":")
            curves.append(Curve(f"{fb} ({_section2_label(fb)})", gs, np.asarray(y), style))
        panels.append(Panel(f"weighting: {title}", "linear",
                            "Non-dimensional gain (g/m, g/c, g/k)",
                            "Change in mean-square response (dB)", tuple(curves)))
    return FigureData(
        "fig2b", "Fig. 2b: change in mean-square response", tuple(panels),
        {"zeta": zeta, "band": list(band), "gains": [float(gs[0]), float(gs[-1])]},
        ("the paper does not state its frequency weighting: both are shown",),
    )


def _nyquist_curve(loop: Loop, gain: float, label: str, style: str,
                   W: FloatArray | None = None) -> Curve:
    W = frequency_grid(loop, (gain,), lo=1e-4, hi=1e4) if W is None else W
    L = loop.open_loop(W, gain)
    return Curve(label, np.asarray(L.real), np.asarray(L.imag), style, W)


def _box(center: complex, half: float) -> tuple[float, float, float, float]:
    """The inset box ``center +- half`` (real and imaginary)."""
    return (center.real - half, center.real + half, center.imag - half, center.imag + half)


def fig3a(zeta: float = ZETA, gain: float = 2.0) -> FigureData:
    """Fig. 3a: Nyquist plots of the ideal loops (Eqs 4a-4c), gains 2.

    Parameters
    ----------
    zeta : float, default 0.05
        Damping ratio of the plant (the paper's figures use 0.05).
    gain : float, default 2.0
        The Section 2 gain ``g/m``, ``g/c`` or ``g/k`` of each loop (velocity is
        normalised by the plant's damping ``c``, not ``c_crit``, as the paper's
        Section 2 does).
    """
    curves = [
        _nyquist_curve(make_loop(fb, zeta), section2_gain(fb, gain, zeta),
                       f"{fb}, {_section2_label(fb)} = {gain:g}", s)
        for fb, s in zip(QUANTITIES, ("-", "--", ":"), strict=True)
    ]
    return FigureData(
        "fig3a", "Fig. 3a: Nyquist plots, ideal system",
        (Panel("", "nyquist", "Real", "Imaginary", tuple(curves), inset=_box(-1.0, 0.5)),),
        {"zeta": zeta, "g/m": gain, "g/c": gain, "g/k": gain},
    )


FIG3B_FILTERS: dict[Quantity, int] = {"acceleration": 1, "velocity": 2, "displacement": 3}


def fig3b(zeta: float = ZETA, alpha: float = 2.0, gain: float = 10.0) -> FigureData:
    """Fig. 3b: Nyquist plots with 1, 2 and 3 high-pass filters, ``alpha = 2``, gain 10.

    Parameters
    ----------
    zeta : float, default 0.05
        Damping ratio of the plant (the paper's figures use 0.05).
    alpha : float, default 2.0
        ``omega_n / omega_c`` of the identical high-pass filters.
    gain : float, default 10.0
        The Section 2 gain ``g/m``, ``g/c`` or ``g/k`` of each loop (velocity is
        normalised by the plant's damping ``c``, not ``c_crit``, as the paper's
        Section 2 does).
    """
    curves = []
    for fb, s in zip(QUANTITIES, ("-", "--", ":"), strict=True):
        n = FIG3B_FILTERS[fb]
        loop = make_loop(fb, zeta, highpass=n, alpha=alpha)
        curves.append(_nyquist_curve(loop, section2_gain(fb, gain, zeta),
                                     f"{fb}, {n} high-pass, {_section2_label(fb)} = {gain:g}", s))
    return FigureData(
        "fig3b", "Fig. 3b: Nyquist plots, realistic system",
        (Panel("", "nyquist", "Real", "Imaginary", tuple(curves), inset=_box(-1.0, 0.5)),),
        {"zeta": zeta, "alpha": alpha, "g/m": gain, "g/c": gain, "g/k": gain,
         "high-pass filters": dict(FIG3B_FILTERS)},
        ("non-dimensional gain 10 read as g/c for velocity (Section 2 units), "
         "i.e. g/c_crit = 0.5",),
    )


# --- Section 3: Fig. 4 ------------------------------------------------------------

FIG4_ALPHA = 10.0
"""Assumed: the paper does not state alpha for Fig. 4."""


def fig4_loop(feedback: Quantity, zeta: float = ZETA, alpha: float = FIG4_ALPHA) -> Loop:
    """The loop of Fig. 4: 1, 2, 3 high-pass filters (acceleration, velocity, displacement)."""
    return make_loop(feedback, zeta, highpass=FIG3B_FILTERS[feedback], alpha=alpha)


def _mobility_panel(title: str, loop: Loop, gain: float, real_label: str,
                    lo: float = 1e-3, hi: float = 1e2) -> Panel:
    W = frequency_grid(loop, (gain,), lo=lo, hi=hi, n=2500)
    ideal = loop.ideal()
    W = np.unique(np.concatenate([W, frequency_grid(ideal, (gain,), lo=lo, hi=hi, n=10)]))
    curves = (
        Curve("no control", W, _db(loop.plant.mobility(W)), "-"),
        Curve(f"ideal, {loop.gain_unit} = {gain:.4g}", W, _db(ideal.closed_loop_mobility(W, gain)),
              "-", width=4.0, color="#9ecae1"),
        Curve(real_label, W, _db(loop.closed_loop_mobility(W, gain)), "--"),
    )
    return Panel(title, "semilogx", OMEGA, MOBILITY_DB, curves)


def fig4(zeta: float = ZETA, alpha: float = FIG4_ALPHA) -> list[FigureData]:
    """Figs 4a-c: closed-loop mobility at 99.9 % of the max gain with 1, 2, 3 filters.

    Parameters
    ----------
    zeta : float, default 0.05
        Damping ratio of the plant (the paper's figures use 0.05).
    alpha : float, default 10.0
        ``omega_n / omega_c`` of the identical high-pass filters.
    """
    return [fig4_one(letter, zeta, alpha) for letter in "abc"]


def fig4_one(letter: str, zeta: float = ZETA, alpha: float = FIG4_ALPHA) -> FigureData:
    """One panel of Fig. 4 (``letter`` a, b or c)."""
    fb = QUANTITIES["abc".index(letter)]
    loop = fig4_loop(fb, zeta, alpha)
    lim = stability_limits(loop)
    assert lim.max_gain is not None
    g = FRACTION * lim.max_gain
    n = FIG3B_FILTERS[fb]
    panel = _mobility_panel(
        f"{fb} feedback, {n} high-pass filter(s)", loop, g,
        f"{n} high-pass, {loop.gain_unit} = {g:.4g} (99.9 % of {lim.max_gain:.4g})")
    return FigureData(
        f"fig4{letter}", f"Fig. 4{letter}: closed-loop mobility, {fb} feedback",
        (panel,),
        {"zeta": zeta, "alpha": alpha, "high-pass filters": n, "gain_unit": loop.gain_unit,
         "exact max gain": lim.max_gain, "gain": g,
         "critical frequency": lim.critical_frequency},
        (f"alpha = {alpha:g} (not stated in the paper)",),
    )


# --- Section 4: Figs 5 and 6 ------------------------------------------------------

TAU = 0.1


def delay_loop(feedback: Quantity, zeta: float = ZETA, tau: float = TAU) -> Loop:
    """The loop of Figs 5 and 6: a pure delay ``tau``."""
    return make_loop(feedback, zeta, delay=tau)


def fig5(zeta: float = ZETA, tau: float = TAU) -> FigureData:
    """Fig. 5: Nyquist plots with a delay ``tau = 0.1`` at 99.9 % of each max gain.

    Parameters
    ----------
    zeta : float, default 0.05
        Damping ratio of the plant (the paper's figures use 0.05).
    tau : float, default 0.1
        Normalised delay ``T / T_n`` (in [1e-9, 100]).
    """
    curves = []
    gains: dict[str, float] = {}
    for fb, s in zip(QUANTITIES, ("-", "--", ":"), strict=True):
        loop = delay_loop(fb, zeta, tau)
        lim = stability_limits(loop)
        assert lim.max_gain is not None
        g = FRACTION * lim.max_gain
        gains[f"{fb} ({loop.gain_unit})"] = g
        W = frequency_grid(loop, (g,), lo=1e-3, hi=200.0, n=6000)
        curves.append(_nyquist_curve(loop, g, f"{fb}, {loop.gain_unit} = {g:.4g}", s, W))
    return FigureData(
        "fig5", "Fig. 5: Nyquist plots with a time delay",
        (Panel("", "nyquist", "Real", "Imaginary", tuple(curves), inset=_box(-1.0, 0.3)),),
        {"zeta": zeta, "tau": tau, "gains (99.9 % of max)": gains},
        ("frequency range 0.001 <= Omega <= 200",),
    )


def fig6(zeta: float = ZETA, tau: float = TAU) -> list[FigureData]:
    """Figs 6a-c: closed-loop mobility with a delay ``tau = 0.1`` at 99.9 % of the max gain.

    Parameters
    ----------
    zeta : float, default 0.05
        Damping ratio of the plant (the paper's figures use 0.05).
    tau : float, default 0.1
        Normalised delay ``T / T_n`` (in [1e-9, 100]).
    """
    return [fig6_one(letter, zeta, tau) for letter in "abc"]


def fig6_one(letter: str, zeta: float = ZETA, tau: float = TAU) -> FigureData:
    """One panel of Fig. 6 (``letter`` a, b or c)."""
    fb = QUANTITIES["abc".index(letter)]
    loop = delay_loop(fb, zeta, tau)
    lim = stability_limits(loop)
    assert lim.max_gain is not None
    g = FRACTION * lim.max_gain
    panel = _mobility_panel(f"{fb} feedback, tau = {tau:g}", loop, g,
                            f"delay, {loop.gain_unit} = {g:.4g} (99.9 % of max)",
                            lo=0.01, hi=100.0)
    return FigureData(
        f"fig6{letter}", f"Fig. 6{letter}: closed-loop mobility with delay, {fb} feedback",
        (panel,),
        {"zeta": zeta, "tau": tau, "gain_unit": loop.gain_unit, "exact max gain": lim.max_gain,
         "gain": g, "critical frequency": lim.critical_frequency},
    )


# --- Section 5: the rig, Figs 8 and 9 ---------------------------------------------


def rig_loop(feedback: Quantity, cutoff_hz: float, **kw: Any) -> Loop:
    """The Section 5 rig's loop: :func:`vibstab.paper.section5.rig_loop`.

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        Fed-back quantity: 0, 1 or 2 leaky integrators after the charge amplifier.
    cutoff_hz : float
        Charge amplifier cut-off (a first-order high-pass), Hz.
    **kw
        ``power_amp_hz`` and ``integrator_hz`` of
        :func:`vibstab.paper.section5.rig_loop`.
    """
    return section5.rig_loop(feedback, cutoff_hz, **kw)


FIG8: tuple[tuple[str, Quantity, float], ...] = (
    ("a", "acceleration", section5.CUTOFFS_HZ["fig8a"].value),
    ("b", "velocity", section5.CUTOFFS_HZ["fig8b"].value),
    ("c", "velocity", section5.CUTOFFS_HZ["fig8c"].value),
    ("d", "displacement", section5.CUTOFFS_HZ["fig8d"].value),
)


def fig8() -> list[FigureData]:
    """Figs 8a-d (simulation): Nyquist plots of the rig at unit normalised gain."""
    return [fig8_one(letter) for letter in "abcd"]


def fig8_one(letter: str) -> FigureData:
    """One panel of Fig. 8 (simulation) at unit normalised gain.

    The paper does not say which gain its Fig. 8 shows; ``L0`` (unit normalised gain)
    is drawn, so the locus crosses the negative real axis at ``-1/g_max``, the point
    marked and enlarged in the inset.
    """
    _, fb, cutoff = next(c for c in FIG8 if c[0] == letter)
    loop = rig_loop(fb, cutoff)
    lim = stability_limits(loop)
    W = frequency_grid(loop, (), lo=1e-4, hi=1e3)
    curve = _nyquist_curve(loop, 1.0, f"simulation, {loop.gain_unit} = 1", "-", W)
    params: dict[str, Any] = dict(section5.loop_parameters(fb, cutoff))
    params.update({"gain": 1.0, "gain_unit": loop.gain_unit, "exact max gain": lim.max_gain,
                   "exact max gain (SI)": lim.max_gain_si, "si_unit": loop.si_unit,
                   "critical frequency (Hz)": lim.critical_frequency_hz})
    crit = complex(-1.0 / lim.max_gain) if lim.max_gain else -1.0 + 0.0j
    return FigureData(
        f"fig8{letter}", f"Fig. 8{letter}: {fb} feedback, {cutoff:g} Hz cut-off (simulation)",
        (Panel(f"{fb}, {cutoff:g} Hz cut-off", "nyquist", "Real", "Imaginary", (curve,),
               inset=_box(crit, 0.5 * abs(crit)), marker=crit),),
        params, (*section5.assumptions(fb), "plotted at unit normalised gain (L0); + marks "
                 "-1/g_max"),
    )


def fig9() -> list[FigureData]:
    """Figs 9a-b (simulation): the rig's mobility with velocity feedback, 1 and 10 Hz."""
    return [fig9_one(letter) for letter in "ab"]


def fig9_one(letter: str) -> FigureData:
    """One panel of Fig. 9 (simulation): the rig's mobility at 99.9 % of the max gain."""
    cutoff = section5.CUTOFFS_HZ[f"fig9{letter}"].value
    loop = rig_loop("velocity", cutoff)
    lim = stability_limits(loop)
    assert lim.max_gain is not None
    g = section5.FIG9_FRACTION.value * lim.max_gain
    pl = loop.plant
    fn = pl.natural_frequency_hz
    W = frequency_grid(loop, (g,), lo=0.1 / fn, hi=1000.0 / fn, n=2500)
    assert pl.damping_ns_per_m is not None
    c = pl.damping_ns_per_m
    # dimensional mobility Xdot/F = (c Xdot/F) / c, in dB re 1 m/(N s)
    curves = (
        Curve("no control", W * fn, _db(pl.mobility(W) / c), "--"),
        Curve(f"with control, {loop.gain_to_si(g):.4g} N s/m", W * fn,
              _db(loop.closed_loop_mobility(W, g) / c), "-"),
    )
    params: dict[str, Any] = dict(section5.loop_parameters("velocity", cutoff))
    params.update({"gain_unit": loop.gain_unit, "gain": g, "gain (N s/m)": loop.gain_to_si(g),
                   "exact max gain": lim.max_gain, "exact max gain (N s/m)": lim.max_gain_si,
                   "critical frequency (Hz)": lim.critical_frequency_hz})
    return FigureData(
        f"fig9{letter}", f"Fig. 9{letter}: velocity feedback, {cutoff:g} Hz cut-off "
        "(simulation)",
        (Panel(f"velocity feedback, {cutoff:g} Hz cut-off", "semilogx", "Frequency (Hz)",
               "Mobility (dB re 1 m/(N s))", curves),),
        params, (*section5.assumptions("velocity"), "gain: 99.9 % of the exact max gain"),
    )


def sec5() -> FigureData:
    """The Section 5 conclusions against the two assumed corners (not a figure of the paper).

    Max gain of each loop of Figs 8 and 9 against the power amplifier's high-pass corner,
    for the integrator corner at the cut-off (canonical, solid), fixed at 1 Hz (dashed)
    and at 0.1 Hz (dotted).
    """
    pa = np.geomspace(0.05, 2.0, 33)
    styles = {None: "-", 1.0: "--", 0.1: ":"}
    vel: list[Curve] = []
    other: list[Curve] = []
    for figs, fb, cut in section5.FIGURE_CASES:
        for integ in (None,) if fb == "acceleration" else section5.INTEGRATOR_CHOICES:
            if integ == cut:
                continue  # the same loop as the canonical one (integrator corner = cut-off)
            g = []
            for f in pa:
                lim = stability_limits(rig_loop(fb, cut, power_amp_hz=float(f),
                                                integrator_hz=integ))
                g.append(lim.max_gain_si if fb == "velocity" else lim.max_gain)
            where = "cut-off" if integ is None else f"{integ:g} Hz"
            label = (f"{figs}: {cut:g} Hz cut-off" + ("" if fb == "acceleration" else
                                                      f", integrator {where}"))
            curve = Curve(label, pa, np.asarray(g, dtype=float), styles[integ])
            (vel if fb == "velocity" else other).append(curve)
    return FigureData(
        "sec5", "Section 5: max gain against the assumed amplifier corners",
        (Panel("velocity feedback (Figs 8b, 8c, 9)", "loglog", "Power amplifier corner (Hz)",
               "Max gain (N s/m)", tuple(vel)),
         Panel("acceleration (Fig. 8a), displacement (Fig. 8d)", "loglog",
               "Power amplifier corner (Hz)", "Max gain (g/m, g/k)", tuple(other))),
        {"mass_kg": section5.MASS_KG.value, "zeta": section5.plant().zeta,
         "power amplifier corners (Hz)": [float(pa[0]), float(pa[-1])]},
        (f"canonical model: power amplifier {section5.POWER_AMP_HIGHPASS_HZ.value:g} Hz, "
         "integrator corner = cut-off",),
    )


def _td(figure: str) -> FigureData:
    from .timedomain import td_figure

    return td_figure(figure)


FIGURES: dict[str, Callable[[], FigureData]] = {
    "fig2a": fig2a, "fig2b": fig2b, "fig3a": fig3a, "fig3b": fig3b,
    **{f"fig4{c}": partial(fig4_one, c) for c in "abc"},
    **{f"td4{c}": partial(_td, f"fig4{c}") for c in "abc"},
    "fig5": fig5,
    **{f"fig6{c}": partial(fig6_one, c) for c in "abc"},
    **{f"td6{c}": partial(_td, f"fig6{c}") for c in "abc"},
    **{f"fig8{c}": partial(fig8_one, c) for c in "abcd"},
    **{f"fig9{c}": partial(fig9_one, c) for c in "ab"},
    "sec5": sec5,
}
"""Every figure of the report by id, in the paper's order; each builds only itself.

``td4a`` ... ``td6c``: the loops of Figs 4 and 6 in the time domain (impulse responses
at 99.9 % and 100.1 % of the max gain, root loci; :mod:`vibstab.paper.timedomain`);
``sec5``: the Section 5 max gains against the assumed corners."""


def figure_groups() -> dict[str, tuple[str, ...]]:
    """Ids that stand for several figures: ``fig4`` for ``fig4a, fig4b, fig4c``, ..."""
    groups: dict[str, list[str]] = {}
    for fid in FIGURES:
        if fid[-1] in "abcd" and fid[:-1].startswith(("fig", "td")):
            groups.setdefault(fid[:-1], []).append(fid)
    return {k: tuple(v) for k, v in groups.items()}


def all_figures() -> list[FigureData]:
    """Every figure of the report, in the paper's order."""
    return [build() for build in FIGURES.values()]


def _figure_loops() -> dict[str, Loop]:
    loops: dict[str, Loop] = {}
    for fb in QUANTITIES:
        loops[f"fig3b-{fb}"] = make_loop(fb, ZETA, highpass=FIG3B_FILTERS[fb], alpha=2.0)
    for letter, fb in zip("abc", QUANTITIES, strict=True):
        loops[f"fig4{letter}"] = fig4_loop(fb)
    for letter, fb in zip("abc", QUANTITIES, strict=True):
        loops[f"fig6{letter}"] = delay_loop(fb)
    for letter, fb, cut in FIG8:
        loops[f"fig8{letter}"] = rig_loop(fb, cut)
    for letter in "ab":
        loops[f"fig9{letter}"] = rig_loop("velocity", section5.CUTOFFS_HZ[f"fig9{letter}"].value)
    return loops


FIGURE_LOOPS: dict[str, Loop] = _figure_loops()
"""The loop of each figure with feedback instrumentation, by figure id (Fig. 5's loops
are Fig. 6's: ``fig6a-c``; Fig. 3b has three: ``fig3b-acceleration``, ...)."""


__all__ = [
    "FIGURES",
    "FIGURE_LOOPS",
    "GAIN_UNITS",
    "Curve",
    "FigureData",
    "Panel",
    "all_figures",
    "fig2a",
    "fig2b",
    "fig3a",
    "fig3b",
    "fig4",
    "fig5",
    "fig6",
    "fig8",
    "fig9",
    "figure_groups",
    "rig_loop",
    "sec5",
]
