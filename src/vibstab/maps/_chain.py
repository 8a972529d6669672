"""A fixed chain structure and its open loop, evaluated over arrays of parameters.

For a structure (feedback quantity, ``n`` high-pass filters, ``m`` low-pass
filters, delay or not) the open loop at unit normalised gain is

``L0(j w) = k0 (j w)^nz / D(j w) * prod_i j a_i w / (1 + j a_i w)
* prod_j b_j / (j w + b_j) * exp(-j 2 pi tau w)``

with ``D = 1 - w^2 + j 2 zeta w``, ``nz`` = 2, 1, 0 and ``k0`` = 1, 2, 1 for
acceleration, velocity and displacement feedback. Every factor's phase is
non-increasing in ``w`` and the plant's is strictly decreasing, so the unwrapped
phase

``phi(w) = A pi/2 - angle D - sum atan(a_i w) - sum atan(w/b_j) - 2 pi tau w``,
``A = nz + n``,

falls strictly from ``A pi/2`` (``w -> 0``) to ``B pi/2`` with ``B = nz - 2 - m``
(rational) or to ``-inf`` (delay). Hence every crossing of the negative real axis
is clockwise, each odd multiple of pi in the phase range is crossed exactly once,
and the max gain is ``1 / max_k |L0(w_k)|`` over those crossings (and over
``lim |L0|`` when a delay meets a non-vanishing high-frequency magnitude).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._results import DictResult
from .._types import BASE_GAIN, BASE_ZEROS, GAIN_UNITS, QUANTITIES, FloatArray, Quantity
from ..errors import ParameterError

ROOT_RADIUS = 2.0**-40
"""Relative radius (about 9.1e-13) of the bracket that certifies a polynomial root."""
_HALF_PI = 0.5 * math.pi
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class ChainStructure(DictResult):
    """The fixed structure of an instrument chain swept by a stability map.

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        The fed-back quantity.
    highpass : int
        Number of first-order high-pass filters (each with its own ``alpha``).
    lowpass : int
        Number of first-order low-pass filters (each with its own ``beta``).
    delay : bool
        Whether the chain has a pure delay ``tau``.

    Examples
    --------
    >>> s = ChainStructure("velocity", highpass=2)
    >>> s.gain_unit, s.odd_levels_rational()
    ('g/c_crit', (2,))
    """

    feedback: Quantity
    highpass: int = 0
    lowpass: int = 0
    delay: bool = False

    def __post_init__(self) -> None:
        if self.feedback not in QUANTITIES:
            raise ParameterError("feedback", self.feedback, "one of " + ", ".join(QUANTITIES))
        for name in ("highpass", "lowpass"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 8:
                raise ParameterError(name, value, "an integer from 0 to 8")

    @property
    def nz(self) -> int:
        """Zeros of the plant part at the origin (2, 1, 0)."""
        return BASE_ZEROS[self.feedback]

    @property
    def k0(self) -> float:
        """Gain constant of the plant part (1, 2, 1)."""
        return BASE_GAIN[self.feedback]

    @property
    def gain_unit(self) -> str:
        """The normalised gain unit."""
        return GAIN_UNITS[self.feedback]

    @property
    def quarters_at_zero(self) -> int:
        """``A``: the phase tends to ``A pi/2`` as ``w -> 0+``."""
        return self.nz + self.highpass

    @property
    def quarters_at_infinity(self) -> int:
        """``B``: the rational part's phase tends to ``B pi/2`` as ``w -> inf``."""
        return self.nz - 2 - self.lowpass

    @property
    def magnitude_at_infinity(self) -> float:
        """``lim |L0|`` as ``w -> inf``: 1 for acceleration without low-pass, else 0."""
        return 1.0 if (self.nz == 2 and self.lowpass == 0) else 0.0

    def levels_rational(self) -> tuple[int, ...]:
        """Multiples of pi (in quarter turns, descending) crossed by a rational chain."""
        a, b = self.quarters_at_zero, self.quarters_at_infinity
        return tuple(q for q in range(a - 1, b, -1) if q % 2 == 0)

    def odd_levels_rational(self) -> tuple[int, ...]:
        """Odd multiples of pi (quarter turns, descending): the negative-axis crossings."""
        return tuple(q for q in self.levels_rational() if q % 4 == 2)

    def first_odd_level(self) -> int:
        """Largest odd multiple of pi (quarter turns) below ``A pi/2``."""
        q = self.quarters_at_zero - 1
        while q % 4 != 2:
            q -= 1
        return q

    def describe(self) -> str:
        """One line naming the structure."""
        def count(n: int, what: str, sym: str) -> str:
            if n == 0:
                return f"no {what}"
            names = f"{sym}_1" if n == 1 else f"{sym}_1..{sym}_{n}"
            return f"{n} {what} ({names})"

        parts = [f"{self.feedback} feedback", count(self.highpass, "high-pass", "alpha"),
                 count(self.lowpass, "low-pass", "beta")]
        parts.append("delay tau" if self.delay else "no delay")
        return ", ".join(parts)


@dataclass(frozen=True)
class Params:
    """Flat parameter arrays of one chunk (all of length ``N``)."""

    zeta: FloatArray
    alphas: tuple[FloatArray, ...]
    betas: tuple[FloatArray, ...]
    tau: FloatArray

    def take(self, idx: FloatArray | np.ndarray) -> Params:
        """The sub-chunk at indices ``idx``."""
        return Params(
            self.zeta[idx],
            tuple(a[idx] for a in self.alphas),
            tuple(b[idx] for b in self.betas),
            self.tau[idx],
        )


def phase_offset(
    s: ChainStructure, p: Params, w: FloatArray, level: FloatArray | float
) -> FloatArray:
    """``phi(w) - level``, with each factor's nearest multiple of pi/2 taken out exactly.

    Notes
    -----
    Summed as in ``phi(w)`` (module docstring), angles of up to pi each leave a
    rounding error of a few ulps of pi whatever the offset; where the phase moves
    slowly but ``|L0|`` fast, that error, carried to the crossing (``g/phi'``), moves
    ``g_max`` by hundreds of times as much.
    Here the plant's angle is ``m pi/2 + r`` with ``m = 0`` (``1 - w^2 >= 0``) or
    ``m = 2`` and ``|r| = atan2(2 zeta w, |1 - w^2|)``, and each filter's is
    ``atan(x)`` (``x <= 1``) or ``pi/2 - atan(1/x)``: every ``r`` is computed with
    relative accuracy, and the integers ``m`` cancel exactly against
    ``(A - level/(pi/2))`` before the one product by pi/2. Where the multiples do not
    cancel, the result is as accurate as the plain sum; where they do (far from the
    resonance and the corners), it is accurate relative to the remaining angles. This is
    the scalar engine's ``phase_offset`` (:mod:`vibstab._factors`), vectorised for one
    chain structure.
    """
    k = np.rint((s.quarters_at_zero * _HALF_PI - level) / _HALF_PI)
    re = (1.0 - w) * (1.0 + w)
    r = np.copysign(np.arctan2(2.0 * p.zeta * w, np.abs(re)), re)  # -: above resonance
    m = 2.0 * np.signbit(re)
    for a in p.alphas:  # atan(x) or pi/2 - atan(1/x)
        x = a * w
        r += np.copysign(np.arctan(np.minimum(x, 1.0 / x)), 1.0 - x)
        m += x > 1.0
    for b in p.betas:
        x = w / b
        r += np.copysign(np.arctan(np.minimum(x, b / w)), 1.0 - x)
        m += x > 1.0
    out = (k - m) * _HALF_PI - r
    if s.delay:
        out = out - _TWO_PI * p.tau * w
    return np.asarray(out)


def dphase(s: ChainStructure, p: Params, w: FloatArray) -> FloatArray:
    """Phase rate ``d phi / d w`` (always < 0).

    ``-2 zeta (1 + w^2)/|D|^2 - sum a/(1 + a^2 w^2) - sum b/(b^2 + w^2) - 2 pi tau``.
    """
    re = (1.0 - w) * (1.0 + w)
    im = 2.0 * p.zeta * w
    out = -2.0 * p.zeta * (1.0 + w * w) / (re * re + im * im)
    for a in p.alphas:
        aw = a * w
        out -= a / (1.0 + aw * aw)
    for b in p.betas:
        out -= b / (b * b + w * w)
    if s.delay:
        out -= _TWO_PI * p.tau
    return np.asarray(out)


def logmag(s: ChainStructure, p: Params, w: FloatArray) -> FloatArray:
    """``log |L0(j w)|`` from the product of squared factor magnitudes (no cancellation)."""
    re = (1.0 - w) * (1.0 + w)
    im = 2.0 * p.zeta * w
    w2 = w * w
    sq = (s.k0 * s.k0) / (re * re + im * im)
    if s.nz:
        sq = sq * w2**s.nz
    for a in p.alphas:
        aw2 = a * a * w2
        sq = sq * (aw2 / (1.0 + aw2))
    for b in p.betas:
        b2 = b * b
        sq = sq * (b2 / (b2 + w2))
    return np.asarray(0.5 * np.log(sq))


def polyval(c: list[FloatArray], x: FloatArray) -> FloatArray:
    """``p(x)`` of ``p = sum c_k x^k`` (``c`` lowest power first) by Horner's rule."""
    v = np.zeros_like(x)
    for ck in reversed(c):
        v = v * x + ck
    return v


def horner(c: list[FloatArray], x: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``p(x)`` and ``p'(x)`` of ``p = sum c_k x^k`` (``c`` lowest power first, not empty)."""
    v = c[-1] + np.zeros_like(x)
    dv = np.zeros_like(x)
    for ck in reversed(c[:-1]):
        dv = dv * x + v
        v = v * x + ck
    return v, dv


def sq_magnitude(
    s: ChainStructure,
    p: Params,
    u: FloatArray,
    c: list[FloatArray],
    q: list[FloatArray],
    r: list[FloatArray],
) -> tuple[FloatArray, FloatArray]:
    """``|L0|^2`` at a crossing ``u = w^2``, its distance to the resonance polished.

    Parameters
    ----------
    s, p : ChainStructure, Params
        The chain.
    u : ndarray
        Certified roots of the crossing polynomial ``c``.
    c, q, r : list of ndarray
        The crossing polynomial and ``F``'s two parts
        (:func:`vibstab.maps._solve.crossing_polynomials`).

    Returns
    -------
    (sq, u)
        ``|L0|^2`` and the polished crossing.

    Notes
    -----
    ``|L0|^2 = k0^2 u^nz prod(a_i^2 u / (1 + a_i^2 u)) prod(b_j^2 / (b_j^2 + u)) / |D|^2``
    with ``|D|^2 = delta^2 + 4 zeta^2 u``, ``delta = 1 - u``: positive factors. Near a
    lightly damped resonance ``|D|^2`` moves by ``2 du / |delta|`` relative for an
    error ``du`` in the root: a root good to 10 ulps (the crossing polynomial's
    expanded coefficients cancel there) gives 5e-13 at ``zeta = 1e-4``. So ``delta``
    itself is refined, by one Newton step on the crossing polynomial in factored form:
    with ``g(j w) = T_0[g](u) + j w T_1[g](u)`` for any polynomial ``g`` and
    ``E = D F``,

    ``p(u) = T_s[E](u) = delta Q(u) - 2 zeta u R(u)`` (``s = 0``) or
    ``delta Q(u) + 2 zeta R(u)`` (``s = 1``),

    with ``Q = T_s[F]`` and ``R = T_{1-s}[F]``. Evaluated so, ``p``'s rounding error
    is relative to ``|delta Q|`` and ``2 zeta |R|``, both small near the resonance,
    instead of to the expanded coefficients, and ``delta + p/p'`` carries relative
    accuracy (``p'`` from the coefficients: only its first digits matter). The step
    is taken only where it stays inside the root's certified bracket
    (``ROOT_RADIUS``), and applied to ``u`` and ``delta`` separately: ``1 - delta``
    would lose ``u``'s relative accuracy far below the resonance. Against mpmath, on the
    rational configurations of the hard sample where ``g_max`` is most sensitive, the
    error falls from 1.8e-12 to 2.9e-15
    (``python benchmarks/check_map_backends.py --n 15000 --oracle 20``;
    ``tests/test_map_accuracy.py`` holds it to 1e-14).
    """
    start = 0 if s.quarters_at_zero % 2 == 1 else 1
    delta = 1.0 - u
    qu = polyval(q, u)
    ru = polyval(r, u)
    _, dp = horner(c, u)
    fac = -2.0 * p.zeta * u if start == 0 else 2.0 * p.zeta
    with np.errstate(divide="ignore", invalid="ignore"):
        step = (delta * qu + fac * ru) / dp
    step = np.where(np.abs(step) <= ROOT_RADIUS * u, step, 0.0)
    u = u - step  # each carries its own relative accuracy
    delta = delta + step
    sq = np.full_like(u, s.k0 * s.k0) / (delta * delta + 4.0 * p.zeta * p.zeta * u)
    if s.nz:
        sq = sq * u**s.nz
    for a in p.alphas:
        a2u = a * a * u
        sq = sq * (a2u / (1.0 + a2u))
    for b in p.betas:
        b2 = b * b
        sq = sq * (b2 / (b2 + u))
    return np.asarray(sq), np.asarray(u)


def dlogmag(s: ChainStructure, p: Params, w: FloatArray) -> FloatArray:
    """Magnitude slope ``d log|L0| / d w``.

    ``nz/w + (2 w Re D - 2 zeta Im D)/|D|^2 + sum 1/(w (1 + a^2 w^2)) - sum w/(b^2 + w^2)``.
    """
    re = (1.0 - w) * (1.0 + w)
    im = 2.0 * p.zeta * w
    out = (2.0 * w * re - 2.0 * p.zeta * im) / (re * re + im * im) + s.nz / w
    for a in p.alphas:
        aw = a * w
        out += 1.0 / (w * (1.0 + aw * aw))
    for b in p.betas:
        out -= w / (b * b + w * w)
    return np.asarray(out)


def monotone_from(s: ChainStructure, p: Params) -> tuple[FloatArray, FloatArray]:
    """Frequencies beyond which crossings cannot raise ``max |L0|`` any further.

    Returns ``(w_mono, certified)``: beyond ``w_mono`` the magnitude is strictly
    monotone, either decreasing (so the first crossing past ``w_mono`` bounds all
    later ones) or increasing towards ``lim |L0| = 1`` (acceleration feedback without
    low-pass; later crossings then have ``|L0| < 1``). ``certified`` is 0 where no
    such frequency was proved (those configurations go to the scalar engine).

    Notes
    -----
    With ``u = w^2``, ``c = 2 - 4 zeta^2`` and ``Q = u^2 - c u + 1 = |D|^2``,

    ``u d/du log|L0|^2 = (nz - 2) + (2 - c u)/Q + sum 1/(1 + a^2 u) - sum u/(u + b^2)``.

    For ``u >= U >= 1`` each term is bounded by its value at ``U``
    (``(2 - c u)/Q <= max((2 - c U)/Q(U), 0)``, the others are monotone), so a
    negative bound at ``U`` proves a decreasing magnitude on ``[U, inf)``. For
    acceleration without low-pass the bound is sharpened with
    ``Q <= u^2`` (``c u >= 1``) and ``1/(1 + a^2 u) < 1/(a^2 u)``: with
    ``sigma = sum a^-2 < c`` the magnitude decreases for ``u >= 2/(c - sigma)``; with
    ``sigma > c`` it increases once ``sum a^-2/(1 + a^-2/U) > c/(1 - c/U)``.
    """
    n = p.zeta.size
    c = 2.0 - 4.0 * p.zeta * p.zeta
    certified = np.zeros(n, dtype=bool)
    u_stop = np.full(n, np.inf)
    if s.nz == 2 and s.lowpass == 0:
        sigma = np.zeros(n)
        for a in p.alphas:
            sigma += 1.0 / (a * a)
        dec = c > sigma
        with np.errstate(divide="ignore"):
            u_dec = 2.0 / (c - sigma)
        u_stop = np.where(dec, u_dec * (1.0 + 1e-12), u_stop)
        certified |= dec
        inc = ~dec & (c <= 0.0)
        u_stop = np.where(inc, 0.0, u_stop)
        certified |= inc
        todo = ~certified & (c < sigma)
        u = np.maximum(2.0 * np.abs(c), 1.0)
        for _ in range(200):
            if not np.any(todo):
                break
            lhs = np.zeros(n)
            for a in p.alphas:
                ia = 1.0 / (a * a)
                lhs += ia / (1.0 + ia / u)
            ok = todo & (lhs > c / (1.0 - c / u))
            u_stop = np.where(ok, u, u_stop)
            certified |= ok
            todo &= ~ok
            u = u * 2.0
        return np.sqrt(u_stop), certified.astype(float)
    u = np.ones(n)
    todo = np.ones(n, dtype=bool)
    for _ in range(200):
        q = u * u - c * u + 1.0
        bound = (s.nz - 2.0) + np.maximum((2.0 - c * u) / q, 0.0)
        for a in p.alphas:
            bound += 1.0 / (1.0 + a * a * u)
        for b in p.betas:
            bound -= u / (u + b * b)
        ok = todo & (bound < 0.0)
        u_stop = np.where(ok, u, u_stop)
        certified |= ok
        todo &= ~ok
        if not np.any(todo):
            break
        u = np.where(todo, u * 2.0, u)
    return np.sqrt(u_stop), certified.astype(float)
