"""What the gain buys: damping of the plant mode, its optimum, the settling time."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _validate as v
from .._types import ArrayLike, ComplexArray, FloatArray
from ..errors import ModelError, ParameterError
from ..limits import StabilityLimits, stability_limits
from ..loop import Loop
from . import _spectrum as sp
from ._realise import CharFunction
from .locus import gain_array

if TYPE_CHECKING:
    from matplotlib.axes import Axes

SETTLING_FRACTION = 0.02
"""The settling time is when the mode's envelope falls to 2 % of its start."""

_RATIO = 1.25
"""Largest gain ratio between two steps of the continuation of the plant mode."""


@dataclass(frozen=True)
class PlantMode:
    """The closed-loop plant mode at one gain.

    Attributes
    ----------
    gain : float
        Normalised gain.
    poles : tuple of complex
        The two closed-loop poles continued from the plant's ``-zeta +- j sqrt(1 -
        zeta^2)`` as the gain grows from 0 (a conjugate pair, or two real poles once
        the mode is overdamped), the one with the larger real part first.
    damping_ratio : float
        ``-Re p / |p|`` of the pair; 1 once the mode is critically damped or
        overdamped (two real poles; -1 if one of them is unstable).
    frequency : float
        ``sqrt(p1 p2)``, the mode's natural frequency over ``omega_n``.
    settling_time : float
        ``ln(1 / 0.02) / (-max Re p)`` in natural periods (``inf`` if not decaying):
        the 2 % settling time of the mode's envelope.
    """

    gain: float
    poles: tuple[complex, complex]
    damping_ratio: float
    frequency: float
    settling_time: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values."""
        return {
            "gain": self.gain,
            "damping_ratio": self.damping_ratio,
            "frequency": self.frequency,
            "settling_time": self.settling_time if math.isfinite(self.settling_time) else None,
            "poles": [{"real": p.real, "imag": p.imag} for p in self.poles],
        }


@dataclass(frozen=True, eq=False)
class DampingCurve:
    """Damping of the plant mode against gain, with the gain that maximises it.

    Attributes
    ----------
    gains : ndarray
        Normalised gains, increasing, below the max gain.
    damping_ratio, frequency, settling_time : ndarray
        Of the plant mode at each gain (see :class:`PlantMode`).
    optimum : PlantMode
        At the gain that maximises the damping ratio.
    max_gain : float or None
        The engine's max gain.
    loop : Loop
        The loop.
    """

    gains: FloatArray
    damping_ratio: FloatArray
    frequency: FloatArray
    settling_time: FloatArray
    optimum: PlantMode
    max_gain: float | None
    loop: Loop = field(repr=False)

    @property
    def optimum_gain(self) -> float:
        """The gain of the best damping."""
        return self.optimum.gain

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the curve and the optimum."""
        def fin(a: FloatArray) -> list[float | None]:
            return [float(x) if math.isfinite(x) else None for x in a]

        return {
            "gains": fin(self.gains),
            "damping_ratio": fin(self.damping_ratio),
            "frequency": fin(self.frequency),
            "settling_time": fin(self.settling_time),
            "optimum": self.optimum.to_dict(),
            "max_gain": self.max_gain,
        }

    def plot(self, ax: Axes | None = None) -> Axes:
        """Damping ratio against gain, the optimum and the max gain marked.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw (a new figure if None).
        """
        from ._plots import damping_plot

        return damping_plot(self, ax=ax)


def _is_real(p: complex) -> bool:
    return abs(p.imag) <= 1e-9 * abs(p)


def _mode(gain: float, pair: ComplexArray) -> PlantMode:
    p1, p2 = sorted((complex(pair[0]), complex(pair[1])), key=lambda z: (-z.real, -z.imag))
    w = math.sqrt(abs((p1 * p2).real))
    zeta = -p1.real / abs(p1) if p1 != 0 else 1.0
    if _is_real(p1) and _is_real(p2):
        zeta = 1.0 if p1.real < 0 else -1.0
    sigma = -max(p1.real, p2.real)
    settle = math.log(1.0 / SETTLING_FRACTION) / sigma / (2.0 * math.pi) if sigma > 0 else math.inf
    return PlantMode(gain=gain, poles=(p1, p2), damping_ratio=zeta, frequency=w,
                     settling_time=settle)


def _match(roots: ComplexArray, pred: ComplexArray) -> tuple[ComplexArray, float]:
    """The pair of roots continuing ``pred``; and how clear the choice was.

    The first member is the root nearest ``pred[0]``; if it is complex the second is
    its conjugate, else the nearest other real root to ``pred[1]``. The clarity is
    the distance from the chosen roots to the nearest other root over the distance
    moved (large is clear).
    """
    d0 = np.abs(roots - pred[0])
    i = int(np.argmin(d0))
    if _is_real(complex(roots[i])):
        d1 = np.abs(roots - pred[1])
        d1[i] = np.inf
        d1[np.abs(roots.imag) > 1e-9 * np.abs(roots)] = np.inf
        j = int(np.argmin(d1))
        if not math.isfinite(d1[j]):
            d1 = np.abs(roots - pred[1])
            d1[i] = np.inf
            j = int(np.argmin(d1))
    else:
        j = int(np.argmin(np.abs(roots - roots[i].conjugate())))
    moved = max(float(d0[i]), float(abs(roots[j] - pred[1])), 1e-300)
    rest = np.delete(roots, [i, j])
    gap = float(np.min(np.abs(rest[:, None] - roots[[i, j]][None, :]))) if rest.size else np.inf
    return roots[[i, j]], gap / moved


def _track(loop: Loop, g0: float, pair0: ComplexArray, g1: float,
           depth: int = 0) -> ComplexArray:
    """Continue the plant pair from gain ``g0`` to ``g1``, halving ambiguous steps."""
    steps = max(1, math.ceil(abs(math.log(g1 / g0)) / math.log(_RATIO)))
    gains = g0 * (g1 / g0) ** (np.arange(1, steps + 1) / steps)
    pair, prev_g = pair0, g0
    for g in gains:
        new, clarity = _match(sp.roots(loop, float(g), complete=False)[0], pair)
        if clarity < 3.0 and depth < 6:
            new = _track(loop, prev_g, pair, float(g), depth + 1)
        prev_g, pair = float(g), new
    return pair


def _start(loop: Loop, gain: float) -> tuple[float, ComplexArray]:
    """A small gain and the plant pair there, continued from the open-loop poles."""
    g0 = gain * 1e-4
    if loop.tau > 0.0:
        # the delay term must be negligible at the plant's poles: with a long delay
        # exp(-h p) is large there, and the roots at small gains are elsewhere
        F = CharFunction.of(loop, 1.0)
        pp = loop.plant.poles()[:1]
        _, dP, E, _ = F.terms(pp)
        shift = float(np.abs(E[0] / dP[0])) if dP[0] != 0 else math.inf
        g0 = min(g0, 1e-6 / shift) if shift > 0 else g0
        if not g0 >= gain * 1e-8:
            raise ModelError(
                "cannot follow the plant mode from the open loop: with this delay the "
                "closed-loop roots are far from the plant's already at small gains"
            )
    roots = sp.roots(loop, g0, complete=False)[0]
    if roots.size < 2:
        raise ModelError(
            "cannot follow the plant mode: the delay is too long for the collocation "
            f"grid of {sp.MAX_NODES} nodes"
        )
    pair, _ = _match(roots, loop.plant.poles())
    return g0, pair


def plant_mode(loop: Loop, gain: float) -> PlantMode:
    """The damping ratio, frequency and settling time of the plant mode at ``gain``.

    Parameters
    ----------
    loop : Loop
        An analytic loop.
    gain : float
        Normalised gain, finite and > 0.

    Returns
    -------
    PlantMode

    Notes
    -----
    The plant mode is followed from the open-loop poles ``-zeta +- j sqrt(1 -
    zeta^2)`` along gains in steps of at most 25 %, each step matched to the
    closed-loop poles (:func:`vibstab.closed_loop_poles`) and halved where the
    match is ambiguous. Its damping ratio is ``zeta_cl = -Re p / |p|`` (1 when the
    two poles are real) and its 2 % settling time ``ln 50 / sigma``,
    ``sigma = -max Re p``.

    Examples
    --------
    Ideal velocity feedback adds ``g/c_crit`` to the damping ratio:

    >>> import vibstab as vs
    >>> round(vs.plant_mode(vs.make_loop("velocity", 0.05), 0.2).damping_ratio, 12)
    0.25
    """
    g = v.positive("gain", gain)
    g0, pair = _start(loop, g)
    return _mode(g, _track(loop, g0, pair, g))


def damping_vs_gain(
    loop: Loop, gains: ArrayLike | None = None, *, limits: StabilityLimits | None = None
) -> DampingCurve:
    """The plant mode's damping against gain, and the gain that maximises it.

    Parameters
    ----------
    loop : Loop
        An analytic loop.
    gains : array_like, optional
        Normalised gains (> 0). Default: 80 log-spaced gains from 1e-3 to 1 times the
        max gain (to 1e3 when the loop is stable for all gains).
    limits : StabilityLimits, optional
        The loop's limits, if already computed.

    Returns
    -------
    DampingCurve

    Notes
    -----
    The optimum is the largest damping ratio on the grid, refined by Brent's
    method on ``log g`` between its neighbours (the classic optimum of velocity
    feedback with filters: more gain first adds damping, then the filters' phase
    takes it away again). Where the mode becomes critically damped (two real
    poles, damping ratio 1), the optimum is the gain of fastest settling among
    those. Only gains below the max gain are considered.

    Examples
    --------
    Velocity feedback through a first-order low-pass at ``beta = 1``:

    >>> import vibstab as vs
    >>> curve = vs.damping_vs_gain(vs.make_loop("velocity", 0.01, lowpass=(1.0,)))
    >>> round(curve.optimum_gain, 4), round(curve.optimum.damping_ratio, 4)
    (1.0762, 0.1983)
    """
    lim = stability_limits(loop) if limits is None else limits
    top = lim.max_gain if lim.max_gain is not None and math.isfinite(lim.max_gain) else None
    if gains is None:
        hi = top * (1.0 - 1e-9) if top is not None else 1e3
        gs = np.geomspace(1e-3 * (top or 1.0), hi, 80)
    else:
        gs = gain_array(gains)
        if top is not None:
            gs = gs[gs < top]
        if gs.size == 0:
            raise ParameterError("gains", gains, "gains below the max gain", f"{top:g}")
    g0, pair = _start(loop, float(gs[0]))
    pairs = []
    for g in gs:
        pair = _track(loop, g0, pair, float(g))
        g0 = float(g)
        pairs.append(pair)
    modes = [_mode(float(g), p) for g, p in zip(gs, pairs, strict=True)]
    zeta = np.array([m.damping_ratio for m in modes])
    best = _refine(loop, gs, pairs, modes)
    return DampingCurve(
        gains=gs, damping_ratio=zeta, frequency=np.array([m.frequency for m in modes]),
        settling_time=np.array([m.settling_time for m in modes]), optimum=best,
        max_gain=lim.max_gain, loop=loop,
    )


def _score(m: PlantMode) -> float:
    """Damping first; among critically damped or overdamped gains, fast settling."""
    if m.damping_ratio < 1.0:
        return m.damping_ratio
    return 1.0 + 1.0 / (1.0 + m.settling_time)


def _refine(loop: Loop, gs: FloatArray, pairs: list[ComplexArray],
            modes: list[PlantMode]) -> PlantMode:
    score = np.array([_score(m) for m in modes])
    i = int(np.argmax(score))
    if i == 0 or i == gs.size - 1:
        return modes[i]
    import scipy.optimize

    lo, hi = float(gs[i - 1]), float(gs[i + 1])

    def neg(x: float) -> float:
        return -_score(_mode(math.exp(x), _track(loop, lo, pairs[i - 1], math.exp(x))))

    res = scipy.optimize.minimize_scalar(
        neg, bounds=(math.log(lo), math.log(hi)), method="bounded",
        options={"xatol": 1e-10},
    )
    g = math.exp(float(res.x))
    best = _mode(g, _track(loop, lo, pairs[i - 1], g))
    return best if _score(best) >= score[i] else modes[i]
