"""Independent oracles shared by the verification suite (issue 2), and their self-checks.

Nothing here calls the engine's numerics: the loops are rebuilt from the block
parameters as polynomials in ``p = s / omega_n`` (the paper's Eqs 2, 4a-4c, 5a, 7, 9,
11, 14, 17), and stability is decided from closed-loop poles (eigenvalues of a
state-space realisation, or mpmath polynomial roots) or from the argument principle
on a dense, adaptively refined contour. Other ``test_oracle_*`` modules import
these helpers (pytest puts ``tests/`` on ``sys.path``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mpmath
import numpy as np
import pytest
import scipy.linalg
import scipy.signal

import vibstab as vs

FEEDBACKS = ("acceleration", "velocity", "displacement")
BASE_NUM = {"acceleration": [1.0, 0.0, 0.0], "velocity": [2.0, 0.0], "displacement": [1.0]}


@dataclass(frozen=True)
class Spec:
    """A loop described by its parameters only (the oracle's own model)."""

    feedback: str
    zeta: float
    alphas: tuple[float, ...] = ()
    betas: tuple[float, ...] = ()
    tau: float = 0.0
    rationals: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] = ()
    order: tuple[int, ...] = field(default=())

    def blocks(self) -> list[vs.Block]:
        out: list[vs.Block] = [vs.HighPass(a) for a in self.alphas]
        out += [vs.LowPass(b) for b in self.betas]
        out += [vs.Rational(n, d) for n, d in self.rationals]
        if self.tau:
            out.append(vs.Delay(self.tau))
        if self.order:
            out = [out[i] for i in self.order]
        return out

    def loop(self) -> vs.Loop:
        return vs.Loop(vs.Plant(self.zeta), self.feedback, tuple(self.blocks()))

    def polys(self) -> tuple[np.ndarray, np.ndarray]:
        """Numerator and denominator of the rational part of L0 in ``p``, highest first."""
        num = np.array(BASE_NUM[self.feedback])
        den = np.array([1.0, 2.0 * self.zeta, 1.0])
        for a in self.alphas:  # j alpha W / (1 + j alpha W)
            num = np.polymul(num, [a, 0.0])
            den = np.polymul(den, [a, 1.0])
        for b in self.betas:  # beta / (p + beta)
            num = num * b
            den = np.polymul(den, [1.0, b])
        for n, d in self.rationals:
            num = np.polymul(num, n)
            den = np.polymul(den, d)
        return num, den

    def l0(self, Omega: np.ndarray) -> np.ndarray:
        num, den = self.polys()
        p = 1j * np.asarray(Omega, dtype=float)
        return np.polyval(num, p) / np.polyval(den, p) * np.exp(-2j * math.pi * self.tau * p.imag)


def random_spec(rng: np.random.Generator, *, delay: bool = False) -> Spec:
    """A random chain: distinct high-pass corners, low-pass blocks, random zeta."""
    feedback = FEEDBACKS[int(rng.integers(3))]
    zeta = float(10 ** rng.uniform(-2.5, -0.5))
    n_hp = int(rng.integers(0, 4))
    n_lp = int(rng.integers(0 if delay else 1, 3))
    alphas = tuple(float(a) for a in 10 ** rng.uniform(0.0, 2.0, n_hp))
    betas = tuple(float(b) for b in 10 ** rng.uniform(0.5, 2.0, n_lp))
    tau = float(10 ** rng.uniform(-3.0, -1.0)) if delay else 0.0
    n_blocks = n_hp + n_lp + (1 if delay else 0)
    order = tuple(int(i) for i in rng.permutation(n_blocks))
    return Spec(feedback, zeta, alphas, betas, tau, (), order)


def random_specs(seed: int, count: int, *, delay: bool = False) -> list[Spec]:
    rng = np.random.default_rng(seed)
    return [random_spec(rng, delay=delay) for _ in range(count)]


# --- closed-loop poles --------------------------------------------------------------------


def _ss(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, ...]:
    a, b, c, d = scipy.signal.tf2ss(num, den)
    return a, b, c, d


def _series(*systems: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
    """Series connection of state-space systems (block triangular, no polynomial products)."""
    a, b, c, d = systems[0]
    for a2, b2, c2, d2 in systems[1:]:
        n1, n2 = a.shape[0], a2.shape[0]
        a = np.block([[a, np.zeros((n1, n2))], [b2 @ c, a2]])
        b = np.vstack([b, b2 @ d])
        c = np.hstack([d2 @ c, c2])
        d = d2 @ d
    return a, b, c, d


def spec_state_space(spec: Spec, pade: tuple[int, int] | None = None) -> tuple[np.ndarray, ...]:
    """State space of L0 as a series of first- and second-order sections (plus Pade)."""
    base = np.array(BASE_NUM[spec.feedback])
    parts = [_ss(base, np.array([1.0, 2.0 * spec.zeta, 1.0]))]
    parts += [_ss(np.array([a, 0.0]), np.array([a, 1.0])) for a in spec.alphas]
    parts += [_ss(np.array([b]), np.array([1.0, b])) for b in spec.betas]
    parts += [_ss(np.asarray(n), np.asarray(d)) for n, d in spec.rationals]
    if pade is not None and spec.tau:
        order, sections = pade
        t = 2.0 * math.pi * spec.tau / sections
        parts += pade_biquads(t, order) * sections
    return _series(*parts)


def pade_section(T: float, order: int) -> tuple[np.ndarray, np.ndarray]:
    """[n/n] Pade approximant of ``exp(-T p)`` (python-control's ``pade``)."""
    import control

    num, den = control.pade(T, order)
    return np.asarray(num, dtype=float), np.asarray(den, dtype=float)


def pade_biquads(T: float, order: int) -> list[tuple[np.ndarray, ...]]:
    """The [n/n] Pade approximant of ``exp(-T p)`` as a cascade of all-pass biquads.

    Its poles are those of the ``T = 1`` approximant divided by ``T``, and its zeros
    their mirror images (``num(p) = den(-p)`` for even ``n``); each pair
    ``(p^2 + 2 a p + r^2)/(p^2 - 2 a p + r^2)`` (``a = Re q < 0``, ``r = |q|``) is
    realised on its own, which keeps the state matrix well conditioned for any ``T``
    (the companion form of the whole approximant has coefficients up to ``T^-n``).
    """
    assert order % 2 == 0
    _, den = pade_section(1.0, order)
    q = np.roots(den)
    q = q[q.imag > 0.0] / T
    assert q.size == order // 2
    biquads = []
    for x in q:  # zeros -q, -conj(q); poles q, conj(q)
        num = np.array([1.0, 2.0 * x.real, abs(x) ** 2])
        den = np.array([1.0, -2.0 * x.real, abs(x) ** 2])
        biquads.append(_ss(num, den))
    return biquads


def closed_loop_poles(ss: tuple[np.ndarray, ...], gain: float) -> np.ndarray:
    """Eigenvalues of the negative-feedback loop ``u = -g y`` around ``ss``."""
    a, b, c, d = ss
    k = gain / (1.0 + gain * float(d[0, 0]))
    return np.asarray(np.linalg.eigvals(a - k * (b @ c)))


def max_real_part(ss: tuple[np.ndarray, ...], gain: float) -> tuple[float, float]:
    """Largest real part of the closed-loop poles and a rounding scale ``100 eps ||A_b||``.

    ``A_b`` is the closed-loop matrix after diagonal balancing (LAPACK ``gebal``), the
    matrix whose eigenvalues are actually computed.
    """
    a, b, c, d = ss
    k = gain / (1.0 + gain * float(d[0, 0]))
    acl = a - k * (b @ c)
    balanced = scipy.linalg.matrix_balance(acl, permute=False)[0]
    lam = np.linalg.eigvals(balanced)
    return float(np.max(lam.real)), 1e2 * np.finfo(float).eps * float(np.linalg.norm(balanced, 1))


def mp_max_real_part(spec: Spec, gain: float, dps: int = 40) -> float:
    """Largest real part of the roots of ``den + g num`` (rational loops), with mpmath."""
    num, den = spec.polys()
    with mpmath.workdps(dps):
        n = [mpmath.mpf(x) for x in num]
        d = [mpmath.mpf(x) for x in den]
        n = [mpmath.mpf(0)] * (len(d) - len(n)) + n
        poly = [di + mpmath.mpf(gain) * ni for di, ni in zip(d, n, strict=True)]
        roots = mpmath.polyroots(poly, maxsteps=200, extraprec=4 * dps)
        return float(max(mpmath.re(r) for r in roots))


def is_stable_by_poles(spec: Spec, gain: float) -> bool:
    """Closed-loop stability of a rational loop from its poles.

    Eigenvalues of the series state-space realisation decide when the largest real
    part is clear of its rounding scale; otherwise the 40-digit roots of
    ``den + g num`` do.
    """
    re, noise = max_real_part(spec_state_space(spec), gain)
    if abs(re) > noise:
        return re < 0.0
    return mp_max_real_part(spec, gain) < 0.0


def bisect_max_gain(
    ss: tuple[np.ndarray, ...], g_lo: float, g_hi: float, rtol: float = 1e-12
) -> float:
    """Bisection on the gain for the sign change of the largest closed-loop real part."""
    assert max_real_part(ss, g_lo)[0] < 0.0
    assert max_real_part(ss, g_hi)[0] > 0.0
    while g_hi - g_lo > rtol * g_hi:
        g = math.sqrt(g_lo * g_hi)
        if max_real_part(ss, g)[0] < 0.0:
            g_lo = g
        else:
            g_hi = g
    return math.sqrt(g_lo * g_hi)


# --- argument principle on a dense contour ---------------------------------------------------


def rhp_zero_count(spec: Spec, gain: float, w_end: float) -> float:
    """Closed-loop poles in the right half-plane, ``Z = -(1/2pi) Delta arg(1 + g L0)``.

    The Nyquist contour is the imaginary axis closed through the right half-plane.
    ``F = 1 + g L0`` is sampled on ``0 <= Omega <= w_end`` and every sample pair whose
    phase step exceeds 0.2 rad is subdivided until none does, so a near pass of the
    origin is resolved; the negative frequencies mirror the positive ones. Beyond
    ``w_end`` the caller guarantees ``|g L0| < 1`` (so ``Re F > 0`` and the phase of
    ``F`` returns to its limit without winding). The open loop is stable (``P = 0``).
    """
    scales = [1.0] + [1.0 / a for a in spec.alphas] + list(spec.betas)
    lo = 1e-4 * min(scales)
    w = np.unique(
        np.concatenate(
            [
                [0.0],
                np.geomspace(lo, w_end, 4000),
                1.0 + spec.zeta * np.linspace(-40.0, 40.0, 801),
                np.arange(0.0, w_end, 0.05 / (2.0 * math.pi * spec.tau)) if spec.tau else [],
            ]
        )
    )
    w = w[(w >= 0.0) & (w <= w_end)]
    for _ in range(80):
        f = 1.0 + gain * spec.l0(w)
        step = np.angle(f[1:] / f[:-1])
        bad = np.flatnonzero(np.abs(step) > 0.2)
        if bad.size == 0:
            break
        fill = (w[bad, None] + (w[bad + 1] - w[bad])[:, None] * np.linspace(0, 1, 10)[1:-1]).ravel()
        w = np.sort(np.concatenate([w, fill]))
    else:  # pragma: no cover - refinement did not settle
        raise AssertionError("contour refinement did not converge")
    total = float(np.sum(step))
    f_end = 1.0 + gain * spec.l0(np.array([w_end]))[0]
    total += -math.atan2(f_end.imag, f_end.real)  # back to the real axis (Re F > 0 there)
    return -2.0 * total / (2.0 * math.pi)


def tail_frequency(spec: Spec, gain: float, level: float = 1.0) -> float:
    """A frequency beyond which ``|g L0| < level`` on a dense log grid up to 1e8."""
    w = np.geomspace(1e-6, 1e8, 200001)
    big = np.flatnonzero(gain * np.abs(spec.l0(w)) >= level)
    if big.size == 0:
        return 10.0
    assert big[-1] < w.size - 1, "|g L0| does not fall below the level"
    return float(w[big[-1] + 1])


# --- self-checks of the oracles ---------------------------------------------------------------


@pytest.mark.parametrize("seed", range(5))
def test_independent_model_matches_loop_response(seed):
    """The oracle's polynomials and the engine's L0 are the same function (Eqs 4a-4c, 5a)."""
    w = np.geomspace(1e-3, 1e3, 301)
    for spec in random_specs(seed, 10, delay=seed % 2 == 1):
        ref = spec.l0(w)
        assert np.allclose(spec.loop().l0(w), ref, rtol=1e-12, atol=0.0)


def test_state_space_matches_polynomials():
    spec = random_specs(7, 1)[0]
    a, b, c, d = spec_state_space(spec)
    num, den = spec.polys()
    for s in (0.3j, 1.0j, 4.0j, 0.2 + 2.0j):
        h = (c @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b) + d)[0, 0]
        assert h == pytest.approx(np.polyval(num, s) / np.polyval(den, s), rel=1e-12)


def test_argument_principle_counts_a_known_pair():
    """Velocity feedback with three high-pass filters: Routh-Hurwitz decides the count."""
    spec = Spec("velocity", 0.05, (10.0, 10.0, 10.0))
    num, den = spec.polys()
    for g, expected in ((1.0, 0), (1e3, 2)):
        poly = np.polyadd(den, g * num)
        assert int(np.sum(np.roots(poly).real > 0)) == expected
        assert rhp_zero_count(spec, g, tail_frequency(spec, g)) == pytest.approx(expected, abs=1e-9)


def test_pade_biquads_are_the_pade_approximant():
    for T in (1e-3, 0.3, 2.0):
        num, den = pade_section(T, 10)
        a, b, c, d = _series(*pade_biquads(T, 10))
        for w in (0.1 / T, 1.0 / T, 3.0 / T):
            s = 1j * w
            h = (c @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b) + d)[0, 0]
            assert h == pytest.approx(np.polyval(num, s) / np.polyval(den, s), rel=1e-11)
