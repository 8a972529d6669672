"""State-space realisation of a loop and its characteristic function in product form.

The rational part of the loop, from the force on the mass ``f`` to the fed-back
signal ``y`` (before the gain and the delay), is realised as the plant in series
with first- and second-order sections built from the zeros and poles of each
block. A series of small sections keeps every coefficient of the order of the
block's own corner frequencies, where a companion form of the whole chain (the
coefficients of ``prod(p - p_i)``) loses digits on clustered filter poles.

Normalised variables: time ``t' = omega_n t``, ``p = s / omega_n``; the plant is
``x'' + 2 zeta x' + x = f`` with ``f = f_p - g y(t' - h)``, ``h = 2 pi tau``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._types import ComplexArray, FloatArray
from ..errors import ModelError
from ..loop import Loop

_BASE_GAIN = {"acceleration": 1.0, "velocity": 2.0, "displacement": 1.0}


@dataclass(frozen=True)
class Realisation:
    """``x' = A x + B f``, ``y = C x + D f``; states 0 and 1 are the plant's ``x``, ``x'``.

    Attributes
    ----------
    A, B, C : ndarray
        The matrices (``B`` and ``C`` as 1-D arrays).
    D : float
        The feedthrough ``lim L0`` at infinity (nonzero only for acceleration
        feedback without low-pass: a loop of neutral type with a delay).
    zeta : float
        The plant's damping ratio.
    h : float
        The delay in normalised time, ``2 pi tau``.
    """

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: float
    zeta: float
    h: float

    @property
    def order(self) -> int:
        """Number of states."""
        return int(self.A.shape[0])


def _groups(roots: ComplexArray) -> tuple[list[float], list[complex]]:
    """Real roots and one member (imag > 0) of each conjugate pair."""
    real: list[float] = []
    pairs: list[complex] = []
    for r in roots:
        scale = max(abs(r), 1e-300)
        if abs(r.imag) <= 1e-13 * scale:
            real.append(float(r.real))
        elif r.imag > 0:
            pairs.append(complex(r))
    return real, pairs


def _section(zeros: list[complex], poles: list[complex], k: float) -> tuple[
    FloatArray, FloatArray, FloatArray, float
]:
    """Realise ``k prod(p - z) / prod(p - q)`` (order 1 or 2, real coefficients)."""
    num = np.real(np.poly(zeros)) * k if zeros else np.array([k])
    den = np.real(np.poly(poles))
    if den.size == 2:
        a0 = den[1]
        b = np.concatenate([np.zeros(2 - num.size), num])
        return (np.array([[-a0]]), np.array([1.0]), np.array([b[1] - b[0] * a0]), float(b[0]))
    a1, a0 = den[1], den[2]
    b = np.concatenate([np.zeros(3 - num.size), num])
    A = np.array([[0.0, 1.0], [-a0, -a1]])
    C = np.array([b[2] - b[0] * a0, b[1] - b[0] * a1])
    return A, np.array([0.0, 1.0]), C, float(b[0])


def _sections(zeros: ComplexArray, poles: ComplexArray, k: float) -> list[
    tuple[FloatArray, FloatArray, FloatArray, float]
]:
    """Split a proper zero-pole-gain block into sections of order 1 and 2."""
    zr, zc = _groups(zeros)
    pr, pc = _groups(poles)
    # each section: (zeros, poles); complex zero pairs go with complex pole pairs first
    secs: list[tuple[list[complex], list[complex]]] = []
    for q in pc:
        secs.append(([], [q, q.conjugate()]))
    pr_left = list(pr)
    for i, z in enumerate(zc):
        if i < len(secs):
            secs[i][0].extend([z, z.conjugate()])
        elif len(pr_left) >= 2:
            secs.append(([z, z.conjugate()], [complex(pr_left.pop()), complex(pr_left.pop())]))
        else:
            raise ModelError("cannot realise this block: improper zero-pole structure")
    secs.extend(([], [complex(r)]) for r in pr_left)
    for z in zr:
        for zs, ps in secs:
            if len(zs) < len(ps):
                zs.append(complex(z))
                break
        else:
            raise ModelError("cannot realise an improper block")
    if not secs:
        return [(np.zeros((0, 0)), np.zeros(0), np.zeros(0), k)]
    out = [_section(zs, ps, 1.0) for zs, ps in secs]
    A, B, C, D = out[-1]
    out[-1] = (A, B, C * k, D * k)
    return out


def _series(
    first: tuple[FloatArray, FloatArray, FloatArray, float],
    second: tuple[FloatArray, FloatArray, FloatArray, float],
) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """``second`` driven by the output of ``first``."""
    A1, B1, C1, D1 = first
    A2, B2, C2, D2 = second
    n1, n2 = A1.shape[0], A2.shape[0]
    A = np.zeros((n1 + n2, n1 + n2))
    A[:n1, :n1] = A1
    A[n1:, n1:] = A2
    A[n1:, :n1] = np.outer(B2, C1)
    B = np.concatenate([B1, B2 * D1])
    C = np.concatenate([D2 * C1, C2])
    return A, B, C, D2 * D1


def realise(loop: Loop) -> Realisation:
    """The realisation of the rational part of ``loop`` (force ``f`` to signal ``y``)."""
    if not loop.is_analytic:
        raise ModelError(
            "this loop has non-analytic (measured) blocks: closed-loop poles and time "
            "responses need a model (fit one with vibstab fit)"
        )
    z = loop.plant.zeta
    A = np.array([[0.0, 1.0], [-1.0, -2.0 * z]])
    B = np.array([0.0, 1.0])
    k = _BASE_GAIN[loop.feedback]
    if loop.feedback == "displacement":
        C, D = np.array([k, 0.0]), 0.0
    elif loop.feedback == "velocity":
        C, D = np.array([0.0, k]), 0.0
    else:
        C, D = np.array([-k, -2.0 * z * k]), k
    sys = (A, B, C, D)
    for b in loop.chain:
        if b.zeros().size == 0 and b.poles().size == 0:
            sys = (sys[0], sys[1], sys[2] * b.gain_constant(), sys[3] * b.gain_constant())
            continue
        for sec in _sections(b.zeros(), b.poles(), b.gain_constant()):
            sys = _series(sys, sec)
    A, B, C, D = sys
    return Realisation(A=A, B=B, C=C, D=float(D), zeta=z, h=2.0 * math.pi * loop.tau)


@dataclass(frozen=True)
class CharFunction:
    """``F(p) = P(p) + g K Z(p) exp(-h p)``, the closed-loop characteristic function.

    ``P`` and ``Z`` are the products over the open-loop poles and zeros of ``L0``
    (``L0 = K Z / P``), evaluated factor by factor.
    """

    zeros: ComplexArray
    poles: ComplexArray
    k: float
    h: float
    gain: float

    @classmethod
    def of(cls, loop: Loop, gain: float) -> CharFunction:
        """The characteristic function of ``loop`` at normalised gain ``gain``."""
        z, p, k = loop.zpk()
        return cls(zeros=z, poles=p, k=k, h=2.0 * math.pi * loop.tau, gain=gain)

    def terms(self, p: ComplexArray) -> tuple[ComplexArray, ComplexArray, ComplexArray,
                                               ComplexArray]:
        """``P``, ``P'``, ``g K Z e^{-hp}`` and its derivative, at each ``p``."""
        P, dP = _prod_and_derivative(p, self.poles)
        Z, dZ = _prod_and_derivative(p, self.zeros)
        with np.errstate(over="ignore", invalid="ignore"):
            e = self.gain * self.k * np.exp(-self.h * p)
            return P, dP, e * Z, e * (dZ - self.h * Z)

    def newton(self, p0: ComplexArray, iterations: int = 40) -> tuple[ComplexArray, np.ndarray]:
        """Newton's method from each ``p0``; returns the roots and a converged mask.

        A root is accepted when the last step is below ``1e-13 (1 + |p|)`` and the
        residual is below ``1e-10`` of the size of the terms that cancel in it, or
        below what a rounding of ``p`` by ``1e-12 (1 + |p|)`` leaves.
        """
        p = np.array(p0, dtype=complex)
        done = np.zeros(p.shape, dtype=bool)
        ok = np.zeros(p.shape, dtype=bool)
        for _ in range(iterations):
            idx = np.flatnonzero(~done)
            if idx.size == 0:
                break
            P, dP, E, dE = self.terms(p[idx])
            with np.errstate(all="ignore"):
                step = (P + E) / (dP + dE)
            bad = ~np.isfinite(step)
            step[bad] = 0.0
            p[idx] -= step
            small = np.abs(step) <= 1e-13 * (1.0 + np.abs(p[idx]))
            done[idx[small | bad]] = True
            ok[idx[small & ~bad]] = True
        P, dP, E, dE = self.terms(p)
        with np.errstate(all="ignore"):
            # the residual allowed: 1e-10 of the terms, or what rounding p itself
            # leaves (near an open-loop pole both terms are small)
            allowed = 1e-10 * (np.abs(P) + np.abs(E)) + 1e-12 * (1.0 + np.abs(p)) * np.abs(dP + dE)
            good = np.abs(P + E) <= allowed
        ok &= np.isfinite(allowed) & good
        return p, ok


def _prod_and_derivative(p: ComplexArray, roots: ComplexArray) -> tuple[ComplexArray,
                                                                       ComplexArray]:
    """``prod(p - r)`` and its derivative, without dividing by ``p - r``."""
    p = np.asarray(p, dtype=complex)
    if roots.size == 0:
        return np.ones(p.shape, dtype=complex), np.zeros(p.shape, dtype=complex)
    d = p[..., None] - roots  # (..., n)
    n = roots.size
    ones = np.ones((*p.shape, 1), dtype=complex)
    pre = np.concatenate([ones, np.cumprod(d[..., :-1], axis=-1)], axis=-1)
    suf = np.concatenate([np.cumprod(d[..., :0:-1], axis=-1)[..., ::-1], ones], axis=-1)
    with np.errstate(over="ignore", invalid="ignore"):
        prod = pre[..., n - 1] * d[..., n - 1]
        deriv = np.sum(pre * suf, axis=-1)
    return prod, deriv
