"""Sampled (measured) terms of an open loop, and the product the crossing search works on.

A measured block is known only at its samples; :class:`SampledTerm` interpolates it
linearly in ``ln w`` and gives exact enclosures of that interpolation's phase and
phase rate. :class:`Terms` multiplies the analytic :class:`~vibstab._factors.Factors`
by such terms: its enclosures are the sums of the parts' enclosures, which is what
the search of :mod:`vibstab._crossings` needs of a loop with measured blocks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import _tolerances as tol
from ._types import ComplexArray, FloatArray

if TYPE_CHECKING:
    from ._factors import Factors


@dataclass(frozen=True)
class SampledTerm:
    """A factor known only by samples (a measured block), as the crossing search sees it.

    Between consecutive samples the log-magnitude and the unwrapped phase are linear in
    ``ln w`` (straight lines on a Bode plot), exactly as
    :class:`vibstab.rig.Measured` interpolates them, so on any interval the phase range
    is that of its values at the ends and at the samples inside, and the phase rate
    ``d phase/d w = s_i / w`` (``s_i`` the slope of segment ``i`` in ``ln w``) is
    bounded by its values at the ends of each segment.

    Parameters
    ----------
    log_w : numpy.ndarray
        ``ln`` of the sample frequencies, strictly increasing.
    phase_samples, logmag_samples : numpy.ndarray
        Unwrapped phase (rad) and ``ln |H|`` at the samples.
    """

    log_w: FloatArray
    phase_samples: FloatArray
    logmag_samples: FloatArray

    @classmethod
    def from_samples(cls, w: FloatArray, phase: FloatArray, logmag: FloatArray) -> SampledTerm:
        """Build from sample frequencies ``w > 0``, their unwrapped phase and ``ln |H|``."""
        return cls(np.log(np.asarray(w, dtype=float)), np.asarray(phase, dtype=float),
                   np.asarray(logmag, dtype=float))

    @property
    def w_min(self) -> float:
        """Lowest sample frequency."""
        return float(math.exp(self.log_w[0]))

    @property
    def w_max(self) -> float:
        """Highest sample frequency."""
        return float(math.exp(self.log_w[-1]))

    def phase(self, w: FloatArray) -> FloatArray:
        """Interpolated unwrapped phase at ``w`` (clamped outside the samples)."""
        x = np.log(np.atleast_1d(np.asarray(w, dtype=float)))
        return np.asarray(np.interp(x, self.log_w, self.phase_samples))

    def logmag(self, w: FloatArray) -> FloatArray:
        """Interpolated ``ln |H|`` at ``w`` (clamped outside the samples)."""
        x = np.log(np.atleast_1d(np.asarray(w, dtype=float)))
        return np.asarray(np.interp(x, self.log_w, self.logmag_samples))

    def _segments(self, a: float, b: float) -> tuple[int, int]:
        """Indices ``i0 <= i1`` of the segments that meet ``[a, b]``."""
        n = self.log_w.size - 1
        i0 = int(np.searchsorted(self.log_w, math.log(a), side="right")) - 1
        i1 = int(np.searchsorted(self.log_w, math.log(b), side="left")) - 1
        return min(max(i0, 0), n - 1), min(max(i1, 0), n - 1)

    def _slopes(self) -> FloatArray:
        return np.asarray(np.diff(self.phase_samples) / np.diff(self.log_w))

    def dphase(self, w: FloatArray) -> FloatArray:
        """Phase rate ``d phase/d w`` at ``w`` (the right segment's at a sample)."""
        w = np.atleast_1d(np.asarray(w, dtype=float))
        i = np.clip(np.searchsorted(self.log_w, np.log(w), side="right") - 1, 0,
                    self.log_w.size - 2)
        return np.asarray(self._slopes()[i] / w)

    def phase_range(self, a: float, b: float) -> tuple[float, float]:
        """Exact ``(min, max)`` of the interpolated phase over ``[a, b]``."""
        ends = self.phase(np.array([a, b]))
        inside = self.phase_samples[(self.log_w > math.log(a)) & (self.log_w < math.log(b))]
        vals = np.concatenate([ends, inside])
        return float(vals.min()), float(vals.max())

    def rate_bounds(self, a: float, b: float) -> tuple[float, float]:
        """Exact ``(min, max)`` of the phase rate over ``[a, b]``."""
        i0, i1 = self._segments(a, b)
        s = self._slopes()[i0 : i1 + 1]
        lo_w = np.maximum(np.exp(self.log_w[i0 : i1 + 1]), a)
        hi_w = np.minimum(np.exp(self.log_w[i0 + 1 : i1 + 2]), b)
        r = np.concatenate([s / lo_w, s / hi_w])
        return float(r.min()), float(r.max())


@dataclass(frozen=True)
class Terms:
    """An open loop as analytic :class:`~vibstab._factors.Factors` times sampled terms.

    This is what the crossing search of :mod:`vibstab._crossings` works on: it needs
    the unwrapped phase, its offset from a level, its rate, and exact enclosures of
    the phase and of the rate over an interval. Analytic factors give those from the
    monotone angle of each factor; each :class:`SampledTerm` from its piecewise-linear
    interpolation. Both enclosures are sums of the parts' enclosures.
    """

    factors: Factors
    sampled: tuple[SampledTerm, ...] = ()

    @property
    def roots(self) -> ComplexArray:
        """The analytic part's zeros and poles."""
        return self.factors.roots

    @property
    def tau(self) -> float:
        """The analytic part's delay."""
        return self.factors.tau

    def _sampled_phase(self, w: FloatArray) -> FloatArray:
        out = np.zeros(np.atleast_1d(w).shape)
        for s in self.sampled:
            out = out + s.phase(w)
        return out

    def phase(self, w: FloatArray) -> FloatArray:
        """Unwrapped phase of the product."""
        return np.asarray(self.factors.phase(w) + self._sampled_phase(w))

    def _sampled_phase1(self, w: float) -> float:
        x = np.array([w])
        return float(sum(float(s.phase(x)[0]) for s in self.sampled))

    def dphase1(self, w: float) -> float:
        """:meth:`dphase` at one frequency, as a float."""
        return float(self.dphase(np.array([w]))[0])

    def phase1(self, w: float) -> float:
        """:meth:`phase` at one frequency, as a float."""
        return self.factors.phase1(w) + self._sampled_phase1(w)

    def phase_offset1(self, w: float, level_quarters: int) -> float:
        """:meth:`phase_offset` at one frequency, as a float."""
        return self.factors.phase_offset1(w, level_quarters) + self._sampled_phase1(w)

    def phase_parts1(self, w: float) -> tuple[float, float]:
        """The phase at one frequency as ``(Q, R)``: the sampled terms join ``R``."""
        Q, R = self.factors.phase_parts1(w)
        return Q, R + self._sampled_phase1(w)

    def phase_offset(self, w: FloatArray, level_quarters: int) -> FloatArray:
        """``phase(w) - level_quarters * pi/2``; the analytic part without cancellation."""
        return np.asarray(self.factors.phase_offset(w, level_quarters) + self._sampled_phase(w))

    def dphase(self, w: FloatArray) -> FloatArray:
        """Phase rate of the product."""
        out = self.factors.dphase(w)
        for s in self.sampled:
            out = out + s.dphase(w)
        return np.asarray(out)

    def logmag(self, w: FloatArray) -> FloatArray:
        """``ln |L0|`` of the product."""
        out = self.factors.logmag(w)
        for s in self.sampled:
            out = out + s.logmag(w)
        return np.asarray(out)

    def phase_range(self, w1: float, w2: float, ph1: float, ph2: float) -> tuple[float, float]:
        """Enclosure of the total phase over ``[w1, w2]`` (``ph1, ph2``: its end values).

        The analytic part's enclosure (exact, from its own end values) plus each sampled
        term's exact range, widened by :data:`~vibstab._tolerances.SAMPLED_PHASE_PAD`.
        """
        if not self.sampled:
            return self.factors.phase_range(w1, w2, ph1, ph2)
        fa, fb = self.factors.phase(np.array([w1, w2]))
        lo, hi = self.factors.phase_range(w1, w2, float(fa), float(fb))
        m_lo = m_hi = 0.0
        for s in self.sampled:
            a, b = s.phase_range(w1, w2)
            m_lo += a
            m_hi += b
        pad = tol.SAMPLED_PHASE_PAD * (1.0 + abs(float(fa)) + abs(m_lo))
        return lo + m_lo - pad, hi + m_hi + pad

    def rate_bounds(self, w1: float, w2: float) -> tuple[float, float]:
        """Bounds of the total phase rate over ``[w1, w2]``."""
        lo, hi = self.factors.rate_bounds(w1, w2)
        for s in self.sampled:
            a, b = s.rate_bounds(w1, w2)
            lo += a
            hi += b
        return lo, hi
