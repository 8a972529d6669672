"""Factor-by-factor evaluation of an analytic open loop.

``L0(j w) = k prod(j w - z_i) / prod(j w - p_i) exp(-j 2 pi tau w)``.

Each factor's phase ``angle(j w - z)`` is continuous and monotone in ``w``
(increasing for ``Re z < 0``, decreasing for ``Re z > 0``), so the unwrapped phase
of the loop is a signed sum of monotone functions. That gives exact bounds on the
phase range and on the phase rate over any interval, which is what makes the
bracketing search in :mod:`vibstab._crossings` unable to miss a crossing.
Loops with measured blocks multiply these factors by the sampled terms of
:mod:`vibstab._terms` (:class:`SampledTerm`, :class:`Terms`, re-exported here).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ._roots import add_unique, bracket_near, brent, real_positive_roots
from ._terms import SampledTerm, Terms
from ._types import ComplexArray, FloatArray

__all__ = ["Factors", "SampledTerm", "Terms"]

_HALF_PI = 0.5 * math.pi


@dataclass(frozen=True)
class Factors:
    """Zeros, poles, gain constant and delay of an analytic loop."""

    zeros: ComplexArray
    poles: ComplexArray
    k: float
    tau: float
    plant_zeta: float | None = None
    """If set, ``poles[:2]`` are the plant's pair ``p^2 + 2 zeta p + 1`` (``zeta < 1``),
    evaluated in that quadratic form: ``1 - w^2 = (1 - w)(1 + w)`` keeps full relative
    accuracy near resonance, where the distances to the two poles do not."""

    def _split(self) -> tuple[ComplexArray, FloatArray]:
        """Roots and signs evaluated factor by factor (the plant pair excluded)."""
        if self.plant_zeta is None:
            return self.roots, self.signs
        n = self.zeros.size
        keep = np.ones(self.roots.size, dtype=bool)
        keep[n : n + 2] = False
        return self.roots[keep], self.signs[keep]

    def _pair_parts(self, w: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Angle of ``1 - w^2 + j 2 zeta w`` as ``q pi/2 + r``."""
        z = float(self.plant_zeta)  # type: ignore[arg-type]
        re = (1.0 - w) * (1.0 + w)
        im = 2.0 * z * w
        q = np.where(re >= im, 0.0, np.where(-re >= im, 2.0, 1.0))
        r = np.where(
            q == 0.0,
            np.arctan2(im, re),
            np.where(q == 2.0, -np.arctan2(im, -re), -np.arctan2(re, im)),
        )
        return np.asarray(q, dtype=float), np.asarray(r, dtype=float)

    def _pair_logmag(self, w: FloatArray) -> FloatArray:
        z = float(self.plant_zeta)  # type: ignore[arg-type]
        return np.asarray(np.log(np.hypot((1.0 - w) * (1.0 + w), 2.0 * z * w)))

    def _pair_dlogmag(self, w: FloatArray) -> FloatArray:
        z = float(self.plant_zeta)  # type: ignore[arg-type]
        re = (1.0 - w) * (1.0 + w)
        im = 2.0 * z * w
        return np.asarray((-2.0 * w * re + 2.0 * z * im) / (re * re + im * im))

    @property
    def roots(self) -> ComplexArray:
        """All zeros and poles."""
        return np.concatenate([self.zeros, self.poles])

    @property
    def signs(self) -> FloatArray:
        """+1 for zeros, -1 for poles, in the order of :attr:`roots`."""
        return np.concatenate([np.ones(self.zeros.size), -np.ones(self.poles.size)])

    @property
    def relative_degree(self) -> int:
        """Number of poles minus number of zeros."""
        return int(self.poles.size - self.zeros.size)

    # --- per-factor functions, shape (n_roots, n_w) -------------------------------
    def _angle_parts(
        self, w: FloatArray, roots: ComplexArray | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Each factor's angle as ``q pi/2 + r`` with integer ``q`` and a small ``r``.

        Splitting off the quarter turns keeps the residual accurate to a few ulps
        of itself, so phase differences near a level are not lost to rounding of
        terms close to pi/2.
        """
        r = (self.roots if roots is None else roots)[:, None]
        a, b = r.real, r.imag
        x = w[None, :] - b
        ax = np.abs(x)
        left = a < 0.0
        # a < 0: angle = atan2(x, -a) = sign(x) (pi/2 - atan2(-a, |x|))
        # a > 0: angle = pi - atan2(x, a) = pi - sign(x) (pi/2 - atan2(a, |x|))
        sgn = np.where(x >= 0.0, 1.0, -1.0)
        small = np.arctan2(np.abs(a), ax)
        q = np.where(left, sgn, 2.0 - sgn)
        res = np.where(left, -sgn * small, sgn * small)
        axis = a == 0.0
        if np.any(axis):
            q = np.where(axis, np.where((b == 0.0) | (x > 0.0), 1.0, -1.0), q)
            res = np.where(axis, 0.0, res)
        return np.asarray(q, dtype=float), np.asarray(res, dtype=float)

    def _angles(self, w: FloatArray) -> FloatArray:
        q, res = self._angle_parts(w)
        return np.asarray(q * _HALF_PI + res, dtype=float)

    def _rates(self, w: FloatArray) -> FloatArray:
        r = self.roots[:, None]
        a, b = r.real, r.imag
        x = w[None, :] - b
        with np.errstate(divide="ignore", invalid="ignore"):
            out = np.where(a == 0.0, 0.0, -a / (x * x + a * a))
        return np.asarray(out, dtype=float)

    # --- loop functions ------------------------------------------------------------
    def phase_parts(self, w: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Unwrapped phase as ``Q pi/2 + R`` with integer ``Q`` (see :meth:`_angle_parts`)."""
        w = np.atleast_1d(np.asarray(w, dtype=float))
        q0 = 0.0 if self.k > 0 else 2.0
        roots, signs = self._split()
        if roots.size:
            q, res = self._angle_parts(w, roots)
            Q = q0 + signs @ q
            R = signs @ res
        else:
            Q = np.full(w.shape, q0)
            R = np.zeros(w.shape)
        if self.plant_zeta is not None:
            pq, pr = self._pair_parts(w)
            Q = Q - pq
            R = R - pr
        return np.asarray(Q, dtype=float), np.asarray(R - 2.0 * math.pi * self.tau * w, dtype=float)

    def phase_rounding(self, w: FloatArray) -> FloatArray:
        """A bound on the rounding error of :meth:`phase_offset` at ``w`` (radians).

        The quarter turns are exact integers; each residual angle carries a few ulps
        of itself, and the delay term a few ulps of ``2 pi tau w``.
        """
        w = np.atleast_1d(np.asarray(w, dtype=float))
        roots, _ = self._split()
        total = np.zeros(w.shape)
        if roots.size:
            total = total + np.sum(np.abs(self._angle_parts(w, roots)[1]), axis=0)
        if self.plant_zeta is not None:
            total = total + np.abs(self._pair_parts(w)[1])
        total = total + 2.0 * math.pi * self.tau * w
        eps = float(np.finfo(float).eps)
        return np.asarray(4.0 * eps * total, dtype=float)

    @cached_property
    def _scalar_roots(self) -> tuple[tuple[float, float, float], ...]:
        """``(Re r, Im r, sign)`` of each factor evaluated one by one (plant pair excluded)."""
        roots, signs = self._split()
        return tuple((float(r.real), float(r.imag), float(s))
                     for r, s in zip(roots, signs, strict=True))

    def phase_parts1(self, w: float) -> tuple[float, float]:
        """:meth:`phase_parts` at one frequency, in plain floats (the search's inner loop).

        The same formulas as :meth:`_angle_parts` and :meth:`_pair_parts`, factor by
        factor, without the cost of small arrays.
        """
        Q = 0.0 if self.k > 0 else 2.0
        R = 0.0
        atan2 = math.atan2
        for a, b, sign in self._scalar_roots:
            x = w - b
            if a == 0.0:
                Q += sign * (1.0 if (b == 0.0 or x > 0.0) else -1.0)
                continue
            sgn = 1.0 if x >= 0.0 else -1.0
            small = atan2(abs(a), abs(x))
            if a < 0.0:
                Q += sign * sgn
                R -= sign * sgn * small
            else:
                Q += sign * (2.0 - sgn)
                R += sign * sgn * small
        if self.plant_zeta is not None:
            re = (1.0 - w) * (1.0 + w)
            im = 2.0 * self.plant_zeta * w
            if re >= im:
                R -= atan2(im, re)
            elif -re >= im:
                Q -= 2.0
                R += atan2(im, -re)
            else:
                Q -= 1.0
                R += atan2(re, im)
        return Q, R - 2.0 * math.pi * self.tau * w

    @cached_property
    def _all_roots(self) -> tuple[tuple[float, float, float], ...]:
        """``(Re r, Im r, sign)`` of every zero and pole, the plant pair included."""
        return tuple((float(r.real), float(r.imag), float(s))
                     for r, s in zip(self.roots, self.signs, strict=True))

    def dphase1(self, w: float) -> float:
        """:meth:`dphase` at one frequency, as a float."""
        out = -2.0 * math.pi * self.tau
        for a, b, sign in self._all_roots:
            if a != 0.0:
                x = w - b
                d = x * x + a * a
                out -= sign * a / d if d > 0.0 else math.copysign(math.inf, sign * a)
        return out

    def phase1(self, w: float) -> float:
        """:meth:`phase` at one frequency, as a float."""
        Q, R = self.phase_parts1(w)
        return Q * _HALF_PI + R

    def phase_offset1(self, w: float, level_quarters: int) -> float:
        """:meth:`phase_offset` at one frequency, as a float."""
        Q, R = self.phase_parts1(w)
        return (Q - level_quarters) * _HALF_PI + R

    def phase(self, w: FloatArray) -> FloatArray:
        """Unwrapped phase of ``L0(j w)`` in radians (continuous in ``w >= 0``)."""
        Q, R = self.phase_parts(w)
        return np.asarray(Q * _HALF_PI + R, dtype=float)

    def phase_offset(self, w: FloatArray, level_quarters: int) -> FloatArray:
        """``phase(w) - level_quarters * pi/2``, computed without cancellation."""
        Q, R = self.phase_parts(w)
        return np.asarray((Q - level_quarters) * _HALF_PI + R, dtype=float)

    def dphase(self, w: FloatArray) -> FloatArray:
        """Derivative of :meth:`phase` with respect to ``w``."""
        w = np.atleast_1d(np.asarray(w, dtype=float))
        rates = self.signs @ self._rates(w) if self.roots.size else np.zeros_like(w)
        return np.asarray(rates - 2.0 * math.pi * self.tau, dtype=float)

    def logmag(self, w: FloatArray) -> FloatArray:
        """Natural logarithm of ``|L0(j w)|``."""
        w = np.atleast_1d(np.asarray(w, dtype=float))
        roots, signs = self._split()
        out = np.full(w.shape, math.log(abs(self.k)))
        if roots.size:
            with np.errstate(divide="ignore"):
                logs = np.log(np.abs(1j * w[None, :] - roots[:, None]))
            out = out + signs @ logs
        if self.plant_zeta is not None:
            out = out - self._pair_logmag(w)
        return np.asarray(out, dtype=float)

    def dlogmag(self, w: FloatArray) -> FloatArray:
        """Derivative of :meth:`logmag` with respect to ``w``."""
        w = np.atleast_1d(np.asarray(w, dtype=float))
        roots, signs = self._split()
        out = np.zeros_like(w)
        if roots.size:
            r = roots[:, None]
            x = w[None, :] - r.imag
            with np.errstate(divide="ignore", invalid="ignore"):
                d = x / (x * x + r.real**2)
            out = out + signs @ d
        if self.plant_zeta is not None:
            out = out - self._pair_dlogmag(w)
        return np.asarray(out, dtype=float)

    def value(self, w: FloatArray) -> ComplexArray:
        """``L0(j w)`` from magnitude and phase."""
        return np.asarray(np.exp(self.logmag(w) + 1j * self.phase(w)))

    # --- limits ----------------------------------------------------------------------
    @property
    def zeros_at_origin(self) -> int:
        """Number of zeros at ``p = 0``."""
        return int(np.count_nonzero(self.zeros == 0.0))

    def value_at_zero(self) -> complex:
        """``L0(0)`` (the limit ``w -> 0+``; real for real coefficients)."""
        if self.zeros_at_origin:
            return 0.0j
        return complex(self.k * np.prod(-self.zeros) / np.prod(-self.poles))

    def magnitude_at_infinity(self) -> float:
        """``lim |L0(j w)|`` as ``w -> infinity`` (0, a finite value, or ``inf``)."""
        rd = self.relative_degree
        if rd > 0:
            return 0.0
        if rd < 0:
            return math.inf
        return abs(self.k)

    def phase_at_infinity(self) -> float:
        """Limit of the rational part's phase as ``w -> infinity``."""
        base = 0.0 if self.k > 0 else math.pi
        return base - self.relative_degree * _HALF_PI

    # --- exact bounds on an interval ---------------------------------------------------
    def _factor_increments(self, w1: float, w2: float) -> FloatArray:
        """Absolute phase change of each factor over ``[w1, w2]`` (``w2`` may be inf)."""
        if not self.roots.size:
            return np.zeros(0)
        a1 = self._angles(np.array([w1]))[:, 0]
        if math.isinf(w2):
            a2 = np.full(self.roots.size, _HALF_PI)
        else:
            a2 = self._angles(np.array([w2]))[:, 0]
        return np.asarray(np.abs(a2 - a1))

    def _factor_direction(self) -> FloatArray:
        """+1 where a factor's contribution to the phase increases with ``w``, -1 otherwise."""
        a = self.roots.real
        d = np.where(a < 0.0, 1.0, np.where(a > 0.0, -1.0, 1.0))
        return np.asarray(self.signs * d)

    def phase_range(self, w1: float, w2: float, ph1: float, ph2: float) -> tuple[float, float]:
        """Exact enclosure of the phase over ``[w1, w2]`` given its end values."""
        inc = self._factor_increments(w1, w2)
        d = self._factor_direction()
        up = float(np.sum(inc[d > 0]))
        down = float(np.sum(inc[d < 0]))
        if self.tau:
            down += math.inf if math.isinf(w2) else 2.0 * math.pi * self.tau * (w2 - w1)
        lo = max(ph1 - down, ph2 - up) if math.isfinite(ph2) else ph1 - down
        hi = min(ph1 + up, ph2 + down) if math.isfinite(ph2) else ph1 + up
        return lo, hi

    def rate_bounds(self, w1: float, w2: float) -> tuple[float, float]:
        """Exact bounds ``(min, max)`` of the phase rate over the finite interval ``[w1, w2]``."""
        if not self.roots.size:
            r = -2.0 * math.pi * self.tau
            return r, r
        a = self.roots.real
        b = self.roots.imag
        nearest = np.clip(b, w1, w2)
        far = np.where(np.abs(w1 - b) > np.abs(w2 - b), w1, w2)
        with np.errstate(divide="ignore", invalid="ignore"):
            big = np.where(a == 0.0, 0.0, np.abs(a) / ((nearest - b) ** 2 + a * a))
            small = np.where(a == 0.0, 0.0, np.abs(a) / ((far - b) ** 2 + a * a))
        jump = (a == 0.0) & (b != 0.0) & (b >= w1) & (b <= w2)
        if np.any(jump):
            return -math.inf, math.inf
        d = self._factor_direction()
        lo = float(np.sum(np.where(d > 0, small, -big))) - 2.0 * math.pi * self.tau
        hi = float(np.sum(np.where(d > 0, big, -small))) - 2.0 * math.pi * self.tau
        return lo, hi

    def magnitude_bound_above(self, w0: float) -> float:
        """An upper bound of ``|L0(j w)|`` for all ``w >= w0``; needs a proper loop.

        For ``w0 > max |p_i|``, ``|L0| <= |k| prod(w + |z_i|) / prod(w - |p_i|)``,
        which decreases in ``w`` when the loop is proper, so its value at ``w0``
        bounds the tail. Returns ``inf`` if ``w0`` is too small for the bound.
        """
        rmax = float(np.max(np.abs(self.poles))) if self.poles.size else 0.0
        if w0 <= rmax or self.relative_degree < 0:
            return math.inf
        num = np.sum(np.log(w0 + np.abs(self.zeros))) if self.zeros.size else 0.0
        den = np.sum(np.log(w0 - np.abs(self.poles))) if self.poles.size else 0.0
        return float(abs(self.k) * math.exp(num - den))

    def scales(self) -> FloatArray:
        """Characteristic frequencies: moduli of the nonzero roots."""
        m = np.abs(self.roots)
        return np.asarray(m[m > 0.0])

    def scale_range(self) -> tuple[float, float]:
        """Smallest and largest modulus of the nonzero roots (1, 1 if none)."""
        scales = self.scales()
        if not scales.size:
            return 1.0, 1.0
        return float(scales.min()), float(scales.max())

    def squared_magnitude(self) -> tuple[np.polynomial.Polynomial, np.polynomial.Polynomial]:
        """``|L0(j w)|^2`` as numerator and denominator polynomials in ``w``."""
        P = np.polynomial.Polynomial
        num = P([abs(self.k) ** 2])
        for z in self.zeros:
            num = num * P([abs(z) ** 2, -2.0 * z.imag, 1.0])
        den = P([1.0])
        for q in self.poles:
            den = den * P([abs(q) ** 2, -2.0 * q.imag, 1.0])
        return num, den

    def magnitude_crossings(self, magnitude: float) -> list[float]:
        """Every ``w > 0`` with ``|L0(j w)| = magnitude``: polynomial roots, then polished.

        The polynomial is ``N - D m^2`` for ``m <= 1`` and ``N / m^2 - D`` above, so that
        neither side overflows for any representable ``m``.
        """
        num, den = self.squared_magnitude()
        if not (magnitude > 0.0 and math.isfinite(magnitude)):
            return []
        poly = num - den * magnitude**2 if magnitude <= 1.0 else num * magnitude**-2 - den
        target = math.log(magnitude)
        out: list[float] = []

        def g(w: float) -> float:
            return float(self.logmag(np.array([w]))[0]) - target

        for r in real_positive_roots(poly.coef, "magnitude polynomial"):
            br = bracket_near(g, r)
            if br is not None:
                add_unique(out, br[0] if br[0] == br[1] else brent(g, *br))
        return sorted(out)

    def magnitude_turns(self) -> list[float]:
        """Every ``w > 0`` where ``|L0(j w)|`` is stationary, sorted.

        ``|L0(j w)|^2 = N(w)/D(w)`` is a ratio of polynomials; its stationary points are
        the real positive roots of ``N' D - N D'``.
        """
        num, den = self.squared_magnitude()
        crit = num.deriv() * den - num * den.deriv()
        return real_positive_roots(crit.coef, "magnitude derivative")

    def last_magnitude_turn(self) -> float:
        """Largest ``w > 0`` where ``|L0(j w)|`` has a stationary point (0 if none).

        Beyond it ``|L0|`` is monotone (see :meth:`magnitude_turns`).
        """
        roots = self.magnitude_turns()
        return roots[-1] if roots else 0.0

    def rate_negative_from(self, w0: float) -> float:
        """A frequency ``>= w0`` beyond which the phase rate is provably negative.

        Needs a delay (``tau > 0``); returns ``inf`` if none is found.
        """
        d = self._factor_direction()
        a = self.roots.real[d > 0]
        b = self.roots.imag[d > 0]
        w = max(w0, 1e-300)
        for _ in range(400):
            dist = np.where(b >= w, 0.0, w - b)
            with np.errstate(divide="ignore", invalid="ignore"):
                up = np.where(a == 0.0, 0.0, np.abs(a) / (dist**2 + a**2))
            if float(np.sum(up)) < 2.0 * math.pi * self.tau:
                return w
            w *= 2.0
        return math.inf
