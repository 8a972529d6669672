"""Vectorised root finding for ``phi(w) = level`` (``phi`` strictly decreasing).

Two ways in:

* :func:`rational_roots`: for a rational chain, the crossings of the real axis are
  the positive roots in ``u = w^2`` of ``Re E(j w)`` (``A`` odd) or
  ``Im E(j w)/w`` (``A`` even), ``E`` the denominator of ``L0`` over its
  numerator's ``(j w)^A``. All coefficients of ``E`` are positive sums, so the
  polynomial's coefficients carry full relative accuracy; degree 1 and 2 are
  solved in closed form, degree 3 by Newton from 0 to its smallest root, deflation
  and the quadratic formula (all its roots are real and positive). Each root is
  refined by Newton on the polynomial and *certified* by :func:`certify_roots`: a
  sign change, certified against rounding, within ``2^-40`` relative, with the sign
  below that the root's rank requires. The phase's monotonicity fixes which root is
  which level.
* :func:`bracketed_newton`: safeguarded Newton on the phase, bisection (geometric
  while the bracket spans more than a factor 4) whenever a step leaves the bracket;
  a root is *certified* when the phase offset there is below ``1e-12`` rad or 16
  ulps of ``w`` times the phase rate (a lightly damped resonance): the phase being
  strictly monotone, such a point is within that distance of the unique crossing
  of that level. Used for delays, degrees above 3, and any polynomial root that is
  not certified.

The compiled kernels (:mod:`vibstab.maps._kernels`) take the same steps.
"""

from __future__ import annotations

import math

import numpy as np

from .._tolerances import EPS
from .._types import FloatArray
from ._chain import ROOT_RADIUS, ChainStructure, Params, dphase, horner, phase_offset

_HALF_PI = 0.5 * math.pi
_EPS = EPS  # the engine's machine epsilon (vibstab._tolerances)
CERTIFY_RAD = 1e-12
"""A root is accepted when ``|phi(w) - level|`` is below this many radians."""


def _tolerance(w: FloatArray, rate: FloatArray) -> FloatArray:
    """Accepted phase offset: ``1e-12`` rad, or 16 ulps of ``w`` times the phase rate."""
    return np.asarray(np.maximum(CERTIFY_RAD, 16.0 * _EPS * w * np.abs(rate)))


def filter_polynomial(p: Params) -> list[FloatArray]:
    """Coefficients (lowest power first) of ``F(x) = prod(1 + a_i x) prod(b_j + x)``.

    All are sums of positive products, computed without cancellation.
    """
    f: list[FloatArray] = [np.ones_like(p.zeta)]
    for a in p.alphas:  # times (1 + a x)
        f = [f[0]] + [f[k] + a * f[k - 1] for k in range(1, len(f))] + [a * f[-1]]
    for b in p.betas:  # times (b + x)
        f = [b * f[0]] + [b * f[k] + f[k - 1] for k in range(1, len(f))] + [f[-1]]
    return f


def crossing_polynomials(
    s: ChainStructure, p: Params
) -> tuple[list[FloatArray], list[FloatArray], list[FloatArray]]:
    """The crossing polynomial and the two parts of ``F``, coefficients lowest power first.

    Returns
    -------
    (c, q, r)
        ``c``: the crossing polynomial ``T_s[E]`` in ``u = w^2`` (see
        :func:`u_polynomial`); ``q = T_s[F]`` and ``r = T_{1-s}[F]``, where
        ``T_t[g](u) = sum_k (-1)^k g_{t+2k} u^k`` (so that
        ``g(j w) = T_0[g](u) + j w T_1[g](u)``), ``F`` is
        :func:`filter_polynomial` and ``s`` is 0 for odd ``A``, 1 for even ``A``.
        :func:`vibstab.maps._chain.sq_magnitude` needs ``q`` and ``r`` to polish a
        crossing close to the resonance.

    Notes
    -----
    ``E(x) = (x^2 + 2 zeta x + 1) F(x)``, so ``e_k = f_k + 2 zeta f_{k-1} + f_{k-2}``:
    sums of positive terms, like the ``f_k``.
    """
    f = filter_polynomial(p)
    n = len(f)
    two_z = 2.0 * p.zeta
    e: list[FloatArray] = []
    for k in range(n + 2):
        ek = f[k] if k < n else np.zeros_like(p.zeta)
        if 1 <= k <= n:
            ek = ek + two_z * f[k - 1]
        if k >= 2:
            ek = ek + f[k - 2]
        e.append(ek)
    start = 0 if s.quarters_at_zero % 2 == 1 else 1

    def part(g: list[FloatArray], t: int) -> list[FloatArray]:
        return [g[i] if k % 2 == 0 else -g[i] for k, i in enumerate(range(t, len(g), 2))]

    return part(e, start), part(f, start), part(f, 1 - start)


def u_polynomial(s: ChainStructure, p: Params) -> list[FloatArray]:
    """Coefficients (lowest power first) of the crossing polynomial in ``u = w^2``.

    Notes
    -----
    ``L0 = k0 prod(a_i) prod(b_j) (j w)^A / E(j w)`` with
    ``E(x) = (x^2 + 2 zeta x + 1) prod(1 + a_i x) prod(b_j + x)``. ``L0`` is real iff
    ``Im[j^A conj E] = 0``: ``Re E = sum_k (-1)^k e_{2k} u^k = 0`` for odd ``A`` and
    ``Im E / w = sum_k (-1)^k e_{2k+1} u^k = 0`` for even ``A``. Every ``e_k`` is a
    sum of positive products, computed without cancellation
    (:func:`crossing_polynomials`).
    """
    return crossing_polynomials(s, p)[0]


def rational_roots(
    s: ChainStructure, p: Params, c: list[FloatArray] | None = None
) -> list[FloatArray] | None:
    """Initial crossing frequencies of a rational chain, one array per level.

    Returns the estimates of ``u = w^2`` in the order of
    :meth:`ChainStructure.levels_rational` (NaN where the closed form fails), or
    None when the degree is above 3. ``c``: the coefficients of
    :func:`u_polynomial`, if already computed.
    """
    if c is None:
        c = u_polynomial(s, p)
    deg = len(c) - 1
    if deg == 0:
        return []
    if deg == 1:
        return [-c[0] / c[1]]
    if deg == 2:
        c0, c1, c2 = c
        disc = c1 * c1 - 4.0 * c0 * c2
        with np.errstate(invalid="ignore"):
            sq = np.sqrt(disc)
        q = -0.5 * (c1 + np.copysign(sq, c1))
        u1 = q / c2
        u2 = c0 / q
        return [np.minimum(u1, u2), np.maximum(u1, u2)]
    if deg == 3:
        return _real_cubic_roots(*c)
    return None


def certify_roots(
    c: list[FloatArray], u: FloatArray, index: int, n_ops: int
) -> tuple[FloatArray, np.ndarray]:
    """Refine the ``index``-th root (ascending) ``u`` of ``p(u) = sum c_k u^k`` and certify it.

    Up to four Newton steps on ``p``; then ``p`` is evaluated at
    ``u (1 -+ ROOT_RADIUS)``. The root is certified where both signs exceed the
    rounding bound ``2 (2 n_c + n_ops + 4) eps sum |c_k| u^k`` (``n_c``
    coefficients, ``n_ops`` factors of ``E``), differ, and the sign below is
    ``(-1)^index`` (:mod:`vibstab.maps._kernels` gives the argument; for a cubic, the
    caller also checks that the brackets of roots 0 and 2 are disjoint).

    Returns
    -------
    (u, ok)
        The refined roots and where they are certified.
    """
    nc = len(c)
    err = 2.0 * (2 * nc + n_ops + 4) * _EPS

    ca = [np.abs(ck) for ck in c]

    def sign(x: FloatArray) -> FloatArray:
        p = c[-1]
        sa = ca[-1]
        for ck, ak in zip(reversed(c[:-1]), reversed(ca[:-1]), strict=True):
            p = p * x + ck
            sa = sa * x + ak
        return np.where(np.abs(p) <= err * sa, 0.0, np.sign(p))

    u = np.array(u, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        live = np.isfinite(u) & (u > 0.0)
        valid = live.copy()
        for _ in range(4):
            p, dp = horner(c, u)
            un = u - p / dp
            move = live & np.isfinite(un) & (un > 0.0)
            valid &= move | ~live
            live = move & ~(np.abs(un - u) <= 4.0 * _EPS * u)
            u = np.where(move, un, u)
            if not live.any():  # all converged (the others no longer move)
                break
        want = 1.0 if index % 2 == 0 else -1.0
        below = sign(u * (1.0 - ROOT_RADIUS))
        above = sign(u * (1.0 + ROOT_RADIUS))
        ok = valid & (below == want) & (above == -want)
    return u, ok


def _real_cubic_roots(
    c0: FloatArray, c1: FloatArray, c2: FloatArray, c3: FloatArray
) -> list[FloatArray]:
    """The three real roots, ascending, of ``c3 u^3 + c2 u^2 + c1 u + c0`` (all positive).

    The smallest root by Newton's method from ``u = 0``: to the left of the first
    root ``p > 0``, ``p' < 0`` and ``p'' > 0`` (``c_0 > 0``, three positive roots), so
    the iterates rise monotonically to it. Then deflation by that root (stable for the
    smallest one) and the quadratic formula. The SIMD kernel (:mod:`vibstab.maps._fast`)
    starts instead from the roots of the cubic's quadratic parts, which need no loop.
    The results are only first guesses: the caller refines and certifies each
    (:func:`certify_roots`).
    """
    u = np.zeros_like(c0)
    live = np.ones(u.shape, dtype=bool)
    ok = np.zeros(u.shape, dtype=bool)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for _ in range(60):
            if not live.any():
                break
            p = ((c3 * u + c2) * u + c1) * u + c0
            dp = (3.0 * c3 * u + 2.0 * c2) * u + c1
            un = u - p / dp
            finite = un < np.inf
            conv = live & finite & (un - u <= 4.0 * _EPS * un)
            ok |= conv
            u = np.where(conv, np.maximum(u, un), np.where(live & finite, un, u))
            live &= finite & ~conv
        q1 = c2 + u * c3
        q0 = c1 + u * q1
        disc = q1 * q1 - 4.0 * q0 * c3
        q = -0.5 * (q1 + np.copysign(np.sqrt(disc), q1))
        u1 = q / c3
        u2 = q0 / q
    nan = np.full(u.shape, np.nan)
    good = ok & (disc >= 0.0)
    return [np.where(good, u, nan), np.where(good, np.minimum(u1, u2), nan),
            np.where(good, np.maximum(u1, u2), nan)]


def bracketed_newton(
    s: ChainStructure,
    p: Params,
    level: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    x0: FloatArray,
    maxiter: int = 200,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Solve ``phi(w) = level`` on ``[lo, hi]`` (``phi(lo) >= level >= phi(hi)``).

    Returns ``(w, offset, rate, certified)``; ``offset`` and ``rate`` are
    ``phi(w) - level`` (:func:`vibstab.maps._chain.phase_offset`) and ``phi'(w)`` at the
    returned ``w``.
    """
    n = level.size
    x = np.clip(np.asarray(x0, dtype=float).copy(), lo, hi)
    lo = lo.copy()
    hi = hi.copy()
    g_out = np.full(n, np.nan)
    d_out = np.full(n, np.nan)
    done = np.zeros(n, dtype=bool)
    last = np.full(n, np.inf)
    idx = np.arange(n)
    for _ in range(maxiter):
        if idx.size == 0:
            break
        sub = p.take(idx)
        xi = x[idx]
        g = phase_offset(s, sub, xi, level[idx])
        d = dphase(s, sub, xi)
        g_out[idx] = g
        d_out[idx] = d
        a = np.where(g > 0.0, xi, lo[idx])
        b = np.where(g < 0.0, xi, hi[idx])
        lo[idx] = a
        hi[idx] = b
        step = g / d
        xn = xi - step
        inside = (xn > a) & (xn < b)
        # Newton unless it leaves the bracket or the offset fell by less than half
        ag = np.abs(g)
        slow = ag > 0.5 * last[idx]
        last[idx] = ag
        mid = np.where((a > 0.0) & (b > 4.0 * a), np.sqrt(a * b), 0.5 * (a + b))
        xn = np.where(inside & ~slow, xn, mid)
        # done: a Newton step below 4 ulps (in or out of the bracket: a step that rounds
        # to x itself is not 'inside'), or an offset that stopped falling inside the
        # certified tolerance (the rounding floor of the phase), or a bracket of 2 ulps
        conv = ((g == 0.0) | (np.abs(step) <= 4.0 * _EPS * xi) | (b - a <= 2 * _EPS * b)
                | (slow & (ag <= _tolerance(xi, d))))
        x[idx] = np.where(conv, xi, xn)
        done[idx[conv]] = True
        idx = idx[~conv]
    certified = done & np.isfinite(x) & (x > 0.0) & (np.abs(g_out) <= _tolerance(x, d_out))
    return x, g_out, d_out, certified.astype(float)
