"""Mean-square response of the closed loop (the paper's Fig. 2b).

The closed-loop non-dimensional mobility is ``T = G / (1 + g L0)`` (Eq. 1). Its
mean-square response over a band ``[Omega1, Omega2]`` is

* ``"uniform"`` weighting (white-noise force, the paper's stated motivation):
  ``int |T(j Omega)|^2 dOmega``;
* ``"log"`` weighting (equal weight per logarithmic frequency interval, what a
  sum over a logarithmically spaced grid computes): ``int |T(j Omega)|^2 dOmega / Omega``,

normalised to the same integral for the uncontrolled plant ``G`` (Eq. 2). The
integrals are computed by vectorised adaptive Gauss-Legendre quadrature split at
every resonance. For rational loops the infinite-band white-noise value is also given
exactly as an H2 norm by a Lyapunov equation (:func:`h2_mean_square`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, TypeAlias

import numpy as np

from . import _validate as v
from ._results import DictResult
from ._types import FloatArray
from .errors import ModelError, ParameterError
from .grids import resonances
from .loop import Loop

Weighting: TypeAlias = Literal["uniform", "log"]
WEIGHTINGS: tuple[Weighting, ...] = ("uniform", "log")
MeanSquareMethod: TypeAlias = Literal["quadrature", "lyapunov"]

__all__ = [
    "WEIGHTINGS",
    "MeanSquare",
    "MeanSquareMethod",
    "Weighting",
    "closed_loop_tf",
    "h2_mean_square",
    "mean_square",
    "mean_square_ratio",
]


@dataclass(frozen=True)
class MeanSquare(DictResult):
    """Mean-square closed-loop mobility over a band, relative to the uncontrolled plant.

    Attributes
    ----------
    gain : float
        Normalised gain (unit ``gain_unit``).
    gain_unit : str
        ``"g/m"``, ``"g/c_crit"`` or ``"g/k"``.
    band : (float, float)
        ``(Omega1, Omega2)``; ``Omega2`` may be ``inf``.
    weighting : {"uniform", "log"}
        ``dOmega`` (white noise) or ``dOmega / Omega`` (per logarithmic frequency).
    controlled, uncontrolled : float
        ``int |T|^2 w`` and ``int |G|^2 w`` over the band.
    ratio : float
        ``controlled / uncontrolled``.
    ratio_db : float
        ``10 log10(ratio)``: the change in mean-square response (negative is a reduction).
    closed_loop_stable : bool or None
        Whether the closed loop is stable at ``gain`` (the integral of an unstable loop's
        frequency response exists but is no stationary response); None if unknown.
    method : {"quadrature", "lyapunov"}
        Adaptive quadrature or the exact H2 norm (:meth:`to_dict`: every field, an
        infinite band end as null).
    accuracy : float
        Estimated relative error of ``ratio``.
    """

    gain: float
    gain_unit: str
    band: tuple[float, float]
    weighting: Weighting
    controlled: float
    uncontrolled: float
    ratio: float
    ratio_db: float
    closed_loop_stable: bool | None
    method: MeanSquareMethod
    accuracy: float


def closed_loop_tf(loop: Loop, gain: float) -> tuple[FloatArray, FloatArray]:
    """Numerator and denominator, in ``p``, of the closed-loop mobility of a rational loop.

    Parameters
    ----------
    loop : Loop
        A rational loop (no delay, analytic blocks only).
    gain : float
        Normalised gain.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Coefficients, highest power first.

    Notes
    -----
    With ``L0 = N / (D B)``, ``D = p^2 + 2 zeta p + 1`` and ``B`` the product of the
    blocks' denominators, ``T = G / (1 + g L0) = 2 zeta p B / (D B + g N)``.
    """
    if not loop.is_rational:
        raise ModelError("the closed-loop transfer function needs a rational loop (no delay)")
    num, den = loop.tf()
    block_poles = [b.poles() for b in loop.chain]
    b_poly = np.real(np.poly(np.concatenate(block_poles))) if block_poles else np.array([1.0])
    t_num = np.convolve([2.0 * loop.plant.zeta, 0.0], np.atleast_1d(b_poly))
    n = max(num.size, den.size)
    t_den = np.pad(den, (n - den.size, 0)) + gain * np.pad(num, (n - num.size, 0))
    return np.trim_zeros(t_num, "f"), np.trim_zeros(t_den, "f")


def _closed_loop_poles(loop: Loop, gain: float) -> np.ndarray:
    _, den = closed_loop_tf(loop, gain)
    return np.roots(den)


def _breakpoints(lo: float, hi: float, res: list[tuple[float, float]]) -> FloatArray:
    pts = [lo, hi]
    for w0, s in res:
        for k in (0.0, 1.0, 3.0, 10.0, 30.0, 100.0, 1e3, 1e4):
            pts.extend((w0 - k * s, w0 + k * s))
    arr = np.unique(np.asarray(pts, dtype=float))
    arr = arr[(arr >= lo) & (arr <= hi) & (arr > 0.0)]
    # at most a factor 10 between breakpoints so every piece is well scaled in log Omega
    if math.isfinite(hi):
        decades = np.geomspace(lo, hi, max(2, math.ceil(math.log10(hi / lo)) + 1))
        arr = np.unique(np.concatenate([arr, decades]))
    return arr


_GL_LO = np.polynomial.legendre.leggauss(24)
_GL_HI = np.polynomial.legendre.leggauss(48)
MAX_LEVELS = 40


def _gauss(
    fn: Callable[[FloatArray], FloatArray], a: FloatArray, b: FloatArray, rule: tuple[
        FloatArray, FloatArray]
) -> FloatArray:
    x, wts = rule
    half = 0.5 * (b - a)
    nodes = 0.5 * (a + b)[:, None] + half[:, None] * x[None, :]
    vals = fn(nodes.ravel()).reshape(nodes.shape)
    return np.asarray(half * (vals @ wts), dtype=float)


def _adaptive(
    fn: Callable[[FloatArray], FloatArray], a: FloatArray, b: FloatArray, epsrel: float
) -> tuple[float, float]:
    """Vectorised adaptive Gauss-Legendre (24 and 48 points) over the pieces ``[a_i, b_i]``.

    A piece is accepted when the two rules agree to ``epsrel`` relative to the piece or
    to ``1e-3 epsrel`` relative to the whole integral; others are bisected.
    """
    total = 0.0
    err = 0.0
    estimate = float(np.sum(_gauss(fn, a, b, _GL_LO)))
    for _ in range(MAX_LEVELS):
        if a.size == 0:
            break
        lo = _gauss(fn, a, b, _GL_LO)
        hi = _gauss(fn, a, b, _GL_HI)
        e = np.abs(hi - lo)
        scale = max(abs(estimate), abs(total + float(np.sum(hi))))
        ok = (e <= epsrel * np.abs(hi)) | (e <= 1e-3 * epsrel * scale)
        total += float(np.sum(hi[ok]))
        err += float(np.sum(e[ok]))
        a, b = a[~ok], b[~ok]
        mid = 0.5 * (a + b)
        a, b = np.concatenate([a, mid]), np.concatenate([mid, b])
    if a.size:
        rest = _gauss(fn, a, b, _GL_HI)
        total += float(np.sum(rest))
        err += float(np.sum(np.abs(rest)))
    return total, err


def _integral(
    f_sq: Callable[[FloatArray], FloatArray], lo: float, hi: float,
    res: list[tuple[float, float]], weighting: Weighting, epsrel: float,
) -> tuple[float, float]:
    """``int f_sq(Omega) w(Omega) dOmega`` over ``[lo, hi]``, split at the resonances.

    The finite part is integrated in ``u = ln Omega``; an infinite tail ``[top, inf)``
    in ``t = top / Omega``.
    """

    def in_u(u: FloatArray) -> FloatArray:
        w = np.exp(u)
        val = f_sq(w)
        return val * w if weighting == "uniform" else val

    top = hi
    if not math.isfinite(hi):
        top = 1e3 * max([1.0, lo] + [w0 for w0, _ in res])
    pts = np.log(_breakpoints(lo, top, res))
    total, err = _adaptive(in_u, pts[:-1], pts[1:], epsrel)
    if not math.isfinite(hi):

        def in_t(t: FloatArray) -> FloatArray:
            tt = np.maximum(t, 1e-300)
            w = top / tt
            val = np.asarray(f_sq(w) * top / tt**2, dtype=float)
            return val if weighting == "uniform" else np.asarray(val / w, dtype=float)

        t_pts = np.linspace(0.0, 1.0, 9)
        val, e = _adaptive(in_t, t_pts[:-1], t_pts[1:], epsrel)
        total += val
        err += e
    return total, err


def _is_stable(loop: Loop, gain: float) -> bool | None:
    if gain == 0.0:
        return True
    if loop.is_rational:
        return bool(np.all(_closed_loop_poles(loop, gain).real < 0.0))
    if loop.is_analytic:
        from .limits import stability_limits

        return stability_limits(loop).is_stable(gain)
    return None


def mean_square(
    loop: Loop,
    gain: float,
    band: tuple[float, float] = (0.01, 100.0),
    *,
    weighting: Weighting = "uniform",
    epsrel: float = 1e-11,
) -> MeanSquare:
    """Mean-square closed-loop mobility over a band, relative to the uncontrolled plant.

    Parameters
    ----------
    loop : Loop
        The loop (any analytic chain; ``Omega2 = inf`` needs a rational loop).
    gain : float
        Normalised gain, >= 0.
    band : (float, float), optional
        ``(Omega1, Omega2)`` with ``0 < Omega1 < Omega2 <= inf``; the paper's Fig. 2b
        uses ``(0.01, 100)``.
    weighting : {"uniform", "log"}, optional
        ``"uniform"``: ``dOmega`` (white-noise force); ``"log"``: ``dOmega/Omega``.
    epsrel : float, optional
        Relative tolerance of each quadrature piece (the whole integral is typically
        accurate to better than 1e-10).

    Returns
    -------
    MeanSquare

    Notes
    -----
    ``ratio = int |G/(1 + g L0)|^2 w dOmega / int |G|^2 w dOmega`` with ``w = 1`` or
    ``1/Omega``. The integral is taken in ``u = ln Omega`` by adaptive Gauss-Legendre
    quadrature (24- and 48-point rules compared on each piece, pieces bisected until
    they agree to ``epsrel``) on pieces split at each resonance ``Omega_0`` (plant,
    closed-loop poles, or for a loop with a delay the crossings of the negative real
    axis) at offsets of 0, 1, 3, 10, ... 1e4 half-widths, and at every decade, so peaks
    of any width are resolved.
    An infinite band's tail ``[top, inf)`` is integrated in ``t = top/Omega``. The
    estimated relative error is the sum of the pieces' error estimates.

    Examples
    --------
    White noise on an ideal velocity loop: the ratio is ``1/(1 + g/c)`` over the
    infinite band, ``g/c = (g/c_crit)/zeta``.

    >>> from vibstab import make_loop
    >>> r = mean_square(make_loop("velocity", 0.05), 0.5, (1e-9, float("inf")))
    >>> round(r.ratio, 8)
    0.09090909
    """
    g = v.nonnegative("gain", gain)
    w = v.choice("weighting", weighting, WEIGHTINGS)
    lo = v.positive("band[0]", band[0])
    hi = v.as_float("band[1]", band[1])
    if not hi > lo:
        raise ParameterError("band", band, "(Omega1, Omega2) with 0 < Omega1 < Omega2")
    if not loop.is_analytic:
        raise ModelError("mean_square needs an analytic loop (no measured blocks)")
    if not math.isfinite(hi) and not loop.is_rational:
        raise ParameterError("band[1]", hi, "finite for a loop with a delay")
    plant = loop.plant

    def t_sq(W: FloatArray) -> FloatArray:
        return np.asarray(np.abs(loop.closed_loop_mobility(W, g)) ** 2, dtype=float)

    def g_sq(W: FloatArray) -> FloatArray:
        return np.asarray(np.abs(plant.mobility(W)) ** 2, dtype=float)

    res = resonances(loop, g)
    ctl, e1 = _integral(t_sq, lo, hi, res, w, epsrel)
    unc, e2 = _integral(g_sq, lo, hi, res[:1], w, epsrel)
    ratio = ctl / unc
    acc = e1 / ctl + e2 / unc if ctl > 0 else math.inf
    return MeanSquare(
        gain=g, gain_unit=loop.gain_unit, band=(lo, hi), weighting=w, controlled=ctl,
        uncontrolled=unc, ratio=ratio, ratio_db=10.0 * math.log10(ratio),
        closed_loop_stable=_is_stable(loop, g), method="quadrature", accuracy=acc,
    )


def _h2_squared(num: FloatArray, den: FloatArray) -> float | None:
    """``int_0^inf |T(j Omega)|^2 dOmega`` of a strictly proper stable ``T``; None otherwise."""
    if num.size >= den.size:
        return None
    poles = np.roots(den)
    if np.any(poles.real >= 0.0):
        return None
    from scipy import linalg, signal

    a, b, c, _ = signal.tf2ss(num, den)
    _, scale = linalg.matrix_balance(a, permute=False, separate=True)
    s = np.asarray(scale[0] if isinstance(scale, tuple) else scale, dtype=float)
    a = a * (1.0 / s)[:, None] * s[None, :]
    b = b / s[:, None]
    c = c * s[None, :]
    p = linalg.solve_continuous_lyapunov(a, -b @ b.T)
    # int_{-inf}^{inf} |T|^2 domega / (2 pi) = C P C^T; half the line is pi C P C^T
    return float(math.pi * (c @ p @ c.T)[0, 0])


def h2_mean_square(loop: Loop, gain: float) -> MeanSquare | None:
    """Exact infinite-band white-noise mean-square response (H2 norm) of a rational loop.

    Parameters
    ----------
    loop : Loop
        A rational loop (no delay).
    gain : float
        Normalised gain, >= 0.

    Returns
    -------
    MeanSquare or None
        ``band = (0, inf)``, ``weighting = "uniform"``, ``method = "lyapunov"``; None
        when the closed loop is unstable (no stationary response, no H2 norm).

    Raises
    ------
    ModelError
        If the loop has a delay or measured blocks (no finite state-space realisation).

    Notes
    -----
    With a minimal realisation ``(A, B, C)`` of ``T = G/(1 + g L0)`` (strictly proper:
    ``T ~ 2 zeta / p`` or faster at high frequency), ``int_0^inf |T|^2 dOmega =
    pi C P C^T`` where ``A P + P A^T + B B^T = 0``. For the plant alone this is
    ``pi zeta``. The realisation is diagonally balanced before solving.

    Examples
    --------
    >>> from vibstab import make_loop
    >>> round(h2_mean_square(make_loop("acceleration", 0.05), 1.0).ratio, 12)
    0.5
    """
    g = v.nonnegative("gain", gain)
    if not loop.is_rational:
        raise ModelError("the H2 norm needs a rational loop (a delay has no finite realisation)")
    ctl = _h2_squared(*closed_loop_tf(loop, g))
    if ctl is None:
        return None
    unc = math.pi * loop.plant.zeta
    ratio = ctl / unc
    return MeanSquare(
        gain=g, gain_unit=loop.gain_unit, band=(0.0, math.inf), weighting="uniform",
        controlled=ctl, uncontrolled=unc, ratio=ratio, ratio_db=10.0 * math.log10(ratio),
        closed_loop_stable=True, method="lyapunov", accuracy=1e-10,
    )


def mean_square_ratio(
    loop: Loop,
    gains: np.ndarray | list[float],
    band: tuple[float, float] = (0.01, 100.0),
    *,
    weighting: Weighting = "uniform",
) -> FloatArray:
    """``mean_square(loop, g, band, weighting=...).ratio`` for each gain, as an array.

    Parameters
    ----------
    loop : Loop
        The loop, as for :func:`mean_square`.
    gains : array_like of float
        Normalised gains, >= 0.
    band : (float, float), optional
        ``(Omega1, Omega2)``.
    weighting : {"uniform", "log"}, optional
        As for :func:`mean_square`.

    Returns
    -------
    numpy.ndarray
    """
    out = [mean_square(loop, float(g), band, weighting=weighting).ratio for g in gains]
    return np.asarray(out, dtype=float)
