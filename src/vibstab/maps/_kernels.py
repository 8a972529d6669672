"""Compiled (numba) kernels of the map engine: one fused loop per chunk, no temporaries.

This module imports numba; :mod:`vibstab.maps.engine` imports it only when the
compiled path is chosen (see :func:`vibstab.maps.engine.backend`). Each kernel runs
the algorithm of the NumPy path (:mod:`vibstab.maps._chain`, :mod:`vibstab.maps._solve`)
configuration by configuration (:mod:`vibstab.maps._fast` holds the vectorised
kernels of rational chains of degree <= 3, which call :func:`rational_kernel` where
they decline), with one change for rational chains of degree <= 3:
the closed-form root in ``u = w^2`` is refined by Newton's method on the crossing
polynomial itself and *certified by a sign change* of that polynomial, instead of
on the phase. That needs no ``arctan`` at all, which is what makes it fast:

* The coefficients ``e_k`` of ``E(x) = (x^2 + 2 zeta x + 1) prod(1 + a_i x)
  prod(b_j + x)`` are sums of positive products, each with relative error at most
  ``gamma_n = n eps/(1 - n eps)`` (``n`` operations). Horner's rule on
  ``p(u) = sum c_k u^k`` adds at most ``gamma_{2d}`` times ``sum |c_k| u^k``
  ([1]_, Sec. 5.1). So when ``|fl(p(u))|`` exceeds the bound
  ``beta(u) = 2 (2 d + n + 4) eps sum |c_k| u^k``, the sign of ``p(u)`` is the
  computed sign.
* If ``p`` has certified opposite signs at ``u (1 - delta)`` and ``u (1 + delta)``,
  a root lies between them. ``p`` has exactly ``d`` positive roots, one per level
  (the phase is strictly decreasing; :mod:`vibstab.maps._chain`), so ``d`` disjoint
  certified brackets locate every root, and their order assigns the levels.
* The root is then polished by one Newton step on the crossing polynomial in factored
  form, applied to ``u`` and to ``1 - u`` separately, which keeps ``|D|^2`` accurate
  next to a lightly damped resonance (:func:`_polish`,
  :func:`vibstab.maps._chain.sq_magnitude`), and ``|L0|^2`` is evaluated there as a
  product of positive factors.

Where a bracket cannot be certified (the closed form was too inaccurate, or the
degree is above 3), the phase route of the NumPy path is used for that level: a
bracket on the phase and safeguarded Newton, certified by the phase offset. Delay
chains use that route throughout. What neither certifies is flagged for the scalar
engine, exactly as on the NumPy path.

References
----------
.. [1] N. J. Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed.,
   SIAM, 2002.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit  # type: ignore[import-untyped,unused-ignore]

from .._tolerances import EPS
from .._types import FloatArray
from ._chain import ROOT_RADIUS
from ._solve import CERTIFY_RAD

_HALF_PI = 0.5 * math.pi
_TWO_PI = 2.0 * math.pi
_EPS = EPS  # the engine's machine epsilon (vibstab._tolerances)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _offset(a_rad, zeta, al, be, i, tau, level, w):  # type: ignore[no-untyped-def]
    """:func:`vibstab.maps._chain.phase_offset` (``phi(w) - level``) and the phase rate."""
    k = round((a_rad - level) / _HALF_PI)
    re = (1.0 - w) * (1.0 + w)
    im = 2.0 * zeta * w
    rate = -2.0 * zeta * (1.0 + w * w) / (re * re + im * im)
    if re < 0.0:
        r = -math.atan2(im, -re)
        m = 2
    else:
        r = math.atan2(im, re)
        m = 0
    for kk in range(al.shape[0]):
        a = al[kk, i]
        x = a * w
        if x > 1.0:
            r -= math.atan(1.0 / x)
            m += 1
        else:
            r += math.atan(x)
        rate -= a / (1.0 + x * x)
    for kk in range(be.shape[0]):
        b = be[kk, i]
        x = w / b
        if x > 1.0:
            r -= math.atan(b / w)
            m += 1
        else:
            r += math.atan(x)
        rate -= b / (b * b + w * w)
    return (k - m) * _HALF_PI - r - _TWO_PI * tau * w, rate - _TWO_PI * tau


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _logmag_corrected(nz, k0, zeta, al, be, i, w, g, d):  # type: ignore[no-untyped-def]
    """``log|L0|`` carried from ``w`` to the crossing ``w - g/d`` (first order)."""
    re = (1.0 - w) * (1.0 + w)
    im = 2.0 * zeta * w
    w2 = w * w
    q = re * re + im * im
    sq = (k0 * k0) / q
    for _ in range(nz):
        sq *= w2
    slope = (2.0 * w * re - 2.0 * zeta * im) / q + nz / w
    for k in range(al.shape[0]):
        a = al[k, i]
        aw2 = a * a * w2
        sq *= aw2 / (1.0 + aw2)
        slope += 1.0 / (w * (1.0 + aw2))
    for k in range(be.shape[0]):
        b2 = be[k, i] * be[k, i]
        sq *= b2 / (b2 + w2)
        slope -= w / (b2 + w2)
    return 0.5 * math.log(sq) - slope * (g / d)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _tol(w, rate):  # type: ignore[no-untyped-def]
    return max(CERTIFY_RAD, 16.0 * _EPS * w * abs(rate))


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _bracketed_newton(a_rad, zeta, al, be, i, tau, level, lo, hi, x0):  # type: ignore[no-untyped-def]
    """Scalar :func:`vibstab.maps._solve.bracketed_newton`: (w, offset, rate, certified)."""
    x = min(max(x0, lo), hi)
    last = math.inf
    g = math.nan
    d = math.nan
    done = False
    for _ in range(200):
        g, d = _offset(a_rad, zeta, al, be, i, tau, level, x)
        if g > 0.0:
            lo = x
        if g < 0.0:
            hi = x
        step = g / d
        xn = x - step
        inside = (xn > lo) and (xn < hi)
        ag = abs(g)
        slow = ag > 0.5 * last
        last = ag
        if (g == 0.0 or abs(step) <= 4.0 * _EPS * x or hi - lo <= 2 * _EPS * hi
                or (slow and ag <= _tol(x, d))):  # as in _solve.bracketed_newton
            done = True
            break
        if inside and not slow:
            x = xn
        elif lo > 0.0 and hi > 4.0 * lo:
            x = math.sqrt(lo * hi)
        else:
            x = 0.5 * (lo + hi)
    ok = done and math.isfinite(x) and x > 0.0 and abs(g) <= _tol(x, d)
    return x, g, d, ok


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _generic_level(a_rad, zeta, al, be, i, level, prev):  # type: ignore[no-untyped-def]
    """Scalar ``engine._generic_level``: bracket one rational crossing, then Newton."""
    lo = 1.0
    hi = 1.0
    for k in range(al.shape[0]):
        s = 1.0 / al[k, i]
        lo = min(lo, s)
        hi = max(hi, s)
    for k in range(be.shape[0]):
        s = be[k, i]
        lo = min(lo, s)
        hi = max(hi, s)
    lo = max(lo * 1e-3, prev)
    hi = hi * 1e3
    for _ in range(60):
        low = _offset(a_rad, zeta, al, be, i, 0.0, level, lo)[0] <= 0.0
        high = _offset(a_rad, zeta, al, be, i, 0.0, level, hi)[0] >= 0.0
        if not (low or high):
            break
        if low:
            lo = lo / 16.0
        if high:
            hi = hi * 16.0
    return _bracketed_newton(a_rad, zeta, al, be, i, 0.0, level, lo, hi, math.sqrt(lo * hi))


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _horner(c, nc, u):  # type: ignore[no-untyped-def]
    """``p(u)`` and ``p'(u)`` by Horner's rule."""
    p = c[nc - 1]
    dp = 0.0
    for k in range(nc - 2, -1, -1):
        dp = dp * u + p
        p = p * u + c[k]
    return p, dp


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _sign(c, nc, u, err):  # type: ignore[no-untyped-def]
    """The certified sign of ``p(u)`` (+1 or -1), 0 when rounding could change it."""
    p = c[nc - 1]
    s = abs(p)
    for k in range(nc - 2, -1, -1):
        p = p * u + c[k]
        s = s * u + abs(c[k])
    if abs(p) <= err * s:
        return 0
    return 1 if p > 0.0 else -1


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _certify(c, nc, u, index, err):  # type: ignore[no-untyped-def]
    """Newton-refine the root ``u`` of ``p`` and certify it is the ``index``-th (ascending).

    Returns ``(u, ok)``. ``ok`` says that ``p`` changes sign, with signs certified
    against rounding, between ``u (1 -+ ROOT_RADIUS)``, the sign below being
    ``(-1)^index`` (``p(0) = c_0 > 0``): an odd number of roots below, or an even
    one, as the ``index``-th root needs.
    """
    if not (u > 0.0 and math.isfinite(u)):
        return u, False
    for _ in range(4):
        p, dp = _horner(c, nc, u)
        un = u - p / dp
        if not (un > 0.0 and math.isfinite(un)):
            return u, False
        done = abs(un - u) <= 4.0 * _EPS * u
        u = un
        if done:
            break
    below = _sign(c, nc, u * (1.0 - ROOT_RADIUS), err)
    above = _sign(c, nc, u * (1.0 + ROOT_RADIUS), err)
    want = 1 if index % 2 == 0 else -1
    return u, below == want and above == -want


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _polish(zeta, c, nc, q, nq, r, nr, start, u):  # type: ignore[no-untyped-def]
    """``(u, 1 - u)`` at a certified root, refined on the factored crossing polynomial.

    One Newton step, kept inside the certified bracket and applied to ``u`` and
    ``delta = 1 - u`` separately: see :func:`vibstab.maps._chain.sq_magnitude`.
    """
    delta = 1.0 - u
    qu = 0.0
    for k in range(nq - 1, -1, -1):
        qu = qu * u + q[k]
    ru = 0.0
    for k in range(nr - 1, -1, -1):
        ru = ru * u + r[k]
    _, dp = _horner(c, nc, u)
    fac = -2.0 * zeta * u if start == 0 else 2.0 * zeta
    step = (delta * qu + fac * ru) / dp
    if not abs(step) <= ROOT_RADIUS * u:
        step = 0.0
    return u - step, delta + step


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _sq_mag_factors(nz, k0, zeta, al, be, i, u, delta):  # type: ignore[no-untyped-def]
    """``|L0|^2`` one factor at a time (the rare case where the products leave range)."""
    sq = (k0 * k0) / (delta * delta + 4.0 * zeta * zeta * u)
    for _ in range(nz):
        sq *= u
    for k in range(al.shape[0]):
        a2u = al[k, i] * al[k, i] * u
        sq *= a2u / (1.0 + a2u)
    for k in range(be.shape[0]):
        b2 = be[k, i] * be[k, i]
        sq *= b2 / (b2 + u)
    return sq


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _sq_mag(nz, k0, zeta, al, be, i, u, delta):  # type: ignore[no-untyped-def]
    """``|L0|^2`` at a crossing ``u = 1 - delta``: a ratio of products of positive factors.

    Each factor is at most about 1e32 in the parameter domain, but the products
    are checked: outside ``[1e-200, 1e200]`` the factors are taken one at a time.
    """
    num = k0 * k0
    den = delta * delta + 4.0 * zeta * zeta * u
    for _ in range(nz):
        num *= u
    for k in range(al.shape[0]):
        a2u = al[k, i] * al[k, i] * u
        num *= a2u
        den *= 1.0 + a2u
    for k in range(be.shape[0]):
        b2 = be[k, i] * be[k, i]
        num *= b2
        den *= b2 + u
    if 1e-200 < num < 1e200 and 1e-200 < den < 1e200:
        return num / den
    return _sq_mag_factors(nz, k0, zeta, al, be, i, u, delta)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _roots(c, nc, est):  # type: ignore[no-untyped-def]
    """Closed-form roots (ascending) of degree ``nc - 1 <= 3`` into ``est`` (NaN on failure)."""
    deg = nc - 1
    if deg == 1:
        est[0] = -c[0] / c[1]
    elif deg == 2:
        c0, c1, c2 = c[0], c[1], c[2]
        disc = c1 * c1 - 4.0 * c0 * c2
        if disc < 0.0:
            est[0] = math.nan
            est[1] = math.nan
            return
        q = -0.5 * (c1 + math.copysign(math.sqrt(disc), c1))
        u1 = q / c2
        u2 = c0 / q
        est[0] = min(u1, u2)
        est[1] = max(u1, u2)
    else:
        b, cc, d = c[2] / c[3], c[1] / c[3], c[0] / c[3]
        shift = b / 3.0
        p = cc - b * shift
        q = (2.0 * shift * shift - cc) * shift + d
        if not p < 0.0:
            est[0] = math.nan
            est[1] = math.nan
            est[2] = math.nan
            return
        m = 2.0 * math.sqrt(-p / 3.0)
        arg = min(max(3.0 * q / (p * m), -1.0), 1.0)
        theta = math.acos(arg) / 3.0
        r3 = m * math.cos(theta) - shift
        r2 = m * math.cos(theta - 2.0 * math.pi / 3.0) - shift
        r1 = m * math.cos(theta + 2.0 * math.pi / 3.0) - shift
        lo = min(min(r1, r2), r3)
        hi = max(max(r1, r2), r3)
        mid = r1 + r2 + r3 - lo - hi
        small = -d / (mid * hi)
        if math.isfinite(small) and small > 0.0:
            lo = small
        est[0] = lo
        est[1] = mid
        est[2] = hi


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _crossing_polynomial(z, al, be, i, start, nc, e, c, q, r):  # type: ignore[no-untyped-def]
    """The crossing polynomial's ``nc`` coefficients into ``c``, ``F``'s parts into ``q``, ``r``.

    ``F(x) = prod(1 + a_i x) prod(b_j + x)`` into ``e``, then its parts
    ``(-1)^k f_{start + 2k}`` into ``q`` and ``(-1)^k f_{1 - start + 2k}`` into ``r``,
    ``E(x) = (x^2 + 2 zeta x + 1) F(x)`` into ``e`` and ``c_k = (-1)^k e_{start + 2k}``
    (:func:`vibstab.maps._solve.crossing_polynomials`). Returns the numbers of
    coefficients of ``q`` and ``r``.
    """
    na = al.shape[0]
    nb = be.shape[0]
    e[0] = 1.0
    m = 1
    for k in range(na):  # times (1 + a x)
        a = al[k, i]
        e[m] = a * e[m - 1]
        for j in range(m - 1, 0, -1):
            e[j] = e[j] + a * e[j - 1]
        m += 1
    for k in range(nb):  # times (b + x)
        b = be[k, i]
        e[m] = e[m - 1]
        for j in range(m - 1, 0, -1):
            e[j] = b * e[j] + e[j - 1]
        e[0] = b * e[0]
        m += 1
    nq = 0
    for j in range(start, m, 2):
        q[nq] = e[j] if nq % 2 == 0 else -e[j]
        nq += 1
    nr = 0
    for j in range(1 - start, m, 2):
        r[nr] = e[j] if nr % 2 == 0 else -e[j]
        nr += 1
    # times (1 + 2 zeta x + x^2), from the top: e_j = f_j + 2 zeta f_{j-1} + f_{j-2}
    two_z = 2.0 * z
    e[m + 1] = e[m - 1]
    e[m] = two_z * e[m - 1] + (e[m - 2] if m >= 2 else 0.0)
    for j in range(m - 1, 1, -1):
        e[j] = e[j] + two_z * e[j - 1] + e[j - 2]
    if m >= 2:
        e[1] = e[1] + two_z * e[0]
    else:
        e[1] = two_z * e[0]
    for k in range(nc):
        c[k] = e[start + 2 * k] if k % 2 == 0 else -e[start + 2 * k]
    return nq, nr


@njit(cache=True, nogil=True, error_model="numpy")  # type: ignore[misc,unused-ignore]
def rational_kernel(  # type: ignore[no-untyped-def]
    nz, k0, a_quarters, quarters, odd_mask, zeta, al, be, gmax, crit, bad
):
    """Max gain and critical frequency of each rational configuration (in place).

    ``quarters[k]`` is the ``k``-th level crossed (ascending frequency) in quarter
    turns, ``odd_mask[k]`` 1 where it is an odd multiple of pi; ``bad[i]`` is set
    where nothing certified the answer.
    """
    n = zeta.shape[0]
    n_levels = quarters.shape[0]
    na = al.shape[0]
    nb = be.shape[0]
    ne = 3 + na + nb
    e = np.empty(ne)
    c = np.empty(ne)
    q = np.empty(ne)
    r = np.empty(ne)
    est = np.empty(4)
    uu = np.empty(4)
    okk = np.zeros(4, dtype=np.bool_)
    start = 0 if a_quarters % 2 == 1 else 1
    nc = (ne - start + 1) // 2
    a_rad = a_quarters * _HALF_PI
    err = 2.0 * (2 * nc + ne + 4) * _EPS
    closed = nc - 1 <= 3
    pair = nc - 1 == 3 and odd_mask[0] == 1  # cubic with odd levels 0 and 2
    for i in range(n):
        z = zeta[i]
        nq, nr = _crossing_polynomial(z, al, be, i, start, nc, e, c, q, r)
        if closed:
            _roots(c, nc, est)
            for lv in range(n_levels):
                if odd_mask[lv] == 1:
                    uu[lv], okk[lv] = _certify(c, nc, est[lv], lv, err)
            if pair and okk[0] and okk[2] and not uu[0] * (1.0 + ROOT_RADIUS) < uu[2] * (
                1.0 - ROOT_RADIUS
            ):
                okk[0] = False
                okk[2] = False
        best = -1.0
        w_best = math.nan
        failed = False
        prev_w = 0.0
        for lv in range(n_levels):
            if odd_mask[lv] == 0:
                continue
            if closed and okk[lv]:  # certified on the polynomial
                u, delta = _polish(z, c, nc, q, nq, r, nr, start, uu[lv])
                sq = _sq_mag(nz, k0, z, al, be, i, u, delta)
                w = math.sqrt(u)
            else:  # the phase route, as on the NumPy path
                level = quarters[lv] * _HALF_PI
                w, g, d, ok = _generic_level(a_rad, z, al, be, i, level,
                                             0.0 if closed else prev_w)
                if not ok:
                    failed = True
                    continue
                prev_w = w
                sq = math.exp(2.0 * _logmag_corrected(nz, k0, z, al, be, i, w, g, d))
            if sq > best:
                best = sq
                w_best = w
        bad[i] = failed
        gmax[i] = 1.0 / math.sqrt(best) if best > 0.0 else math.inf
        crit[i] = w_best


@njit(cache=True, nogil=True, error_model="numpy", inline="always")  # type: ignore[misc,unused-ignore]
def _monotone_from(nz, lowpass, zeta, al, be, i):  # type: ignore[no-untyped-def]
    """Scalar :func:`vibstab.maps._chain.monotone_from`: ``(w_mono, certified)``."""
    c = 2.0 - 4.0 * zeta * zeta
    if nz == 2 and lowpass == 0:
        sigma = 0.0
        for k in range(al.shape[0]):
            sigma += 1.0 / (al[k, i] * al[k, i])
        if c > sigma:
            return math.sqrt(2.0 / (c - sigma) * (1.0 + 1e-12)), True
        if c <= 0.0:
            return 0.0, True
        if not c < sigma:
            return math.inf, False
        u = max(2.0 * abs(c), 1.0)
        for _ in range(200):
            lhs = 0.0
            for k in range(al.shape[0]):
                ia = 1.0 / (al[k, i] * al[k, i])
                lhs += ia / (1.0 + ia / u)
            if lhs > c / (1.0 - c / u):
                return math.sqrt(u), True
            u = u * 2.0
        return math.inf, False
    u = 1.0
    for _ in range(200):
        q = u * u - c * u + 1.0
        bound = (nz - 2.0) + max((2.0 - c * u) / q, 0.0)
        for k in range(al.shape[0]):
            bound += 1.0 / (1.0 + al[k, i] * al[k, i] * u)
        for k in range(be.shape[0]):
            bound -= u / (u + be[k, i] * be[k, i])
        if bound < 0.0:
            return math.sqrt(u), True
        u = u * 2.0
    return math.inf, False


@njit(cache=True, nogil=True, error_model="numpy")  # type: ignore[misc,unused-ignore]
def delay_kernel(  # type: ignore[no-untyped-def]
    nz, k0, a_quarters, b_quarters, first_odd, m_inf, max_crossings,
    zeta, al, be, tau, gmax, crit, bad,
):
    """Scalar ``engine._delay_chunk`` per configuration (in place)."""
    n = zeta.shape[0]
    nb = be.shape[0]
    a_rad = a_quarters * _HALF_PI
    b_rad = b_quarters * _HALF_PI
    # the rational part's crossings, in closed form (degree <= 3), guess the first
    # delayed crossing without a lower bound: the delay only adds lag, so the delayed
    # crossing of a level lies below the rational one, close to it where tau w is small
    ne = 3 + al.shape[0] + nb
    start = 0 if a_quarters % 2 == 1 else 1
    nc = (ne - start + 1) // 2
    closed = 2 <= nc <= 4
    e = np.empty(ne)
    c = np.empty(ne)
    qs = np.empty(ne)  # the parts of F (unused here)
    rs = np.empty(ne)
    est = np.full(4, math.nan)
    for i in range(n):
        z = zeta[i]
        t = tau[i]
        if closed:
            _crossing_polynomial(z, al, be, i, start, nc, e, c, qs, rs)
            _roots(c, nc, est)
        best = math.log(m_inf) if m_inf > 0.0 else -math.inf
        w_best = math.inf if m_inf > 0.0 else math.nan
        w_mono, mono_ok = _monotone_from(nz, nb, z, al, be, i)
        failed = not mono_ok
        prev = 0.0
        step = 0.0
        q = first_odd
        rate = _TWO_PI * t
        k = 0
        while not failed:
            if k >= max_crossings:
                failed = True
                break
            k += 1
            level = q * _HALF_PI
            lo = max(prev, (b_rad - level) / rate)
            hi = max((a_rad - level) / rate, lo)
            r = (a_quarters - 1 - q) // 2  # the rational root of this level, if any
            w_rat = math.sqrt(est[r]) if closed and 0 <= r < nc - 1 else math.nan
            if not (w_rat > lo and w_rat < hi):
                w_rat = math.nan
            if step > 0.0:  # one period of the delay on, or the rational crossing if below
                guess = min(prev + step, w_rat) if w_rat == w_rat else prev + step
            elif w_rat == w_rat:
                guess = w_rat
            elif lo > 0.0:
                guess = lo
            else:  # no lower bound yet: the geometric mean of the corners 1, 1/a_i, b_j
                lg = 0.0
                for kk in range(al.shape[0]):
                    lg -= math.log(al[kk, i])
                for kk in range(nb):
                    lg += math.log(be[kk, i])
                guess = min(0.5 * hi, math.exp(lg / (1 + al.shape[0] + nb)))
            w, g, d, ok = _bracketed_newton(a_rad, z, al, be, i, t, level, lo, hi, guess)
            step = 2.0 * math.pi / abs(d)
            if not ok:
                failed = True
                break
            logm = _logmag_corrected(nz, k0, z, al, be, i, w, g, d)
            if logm > best:
                best = logm
                w_best = w
            prev = w
            if not w < w_mono:
                break
            q -= 4
        bad[i] = failed
        gmax[i] = math.exp(-best)
        crit[i] = w_best


def as_rows(arrays: tuple[FloatArray, ...], n: int) -> FloatArray:
    """Stack per-filter arrays into a C-ordered ``(k, n)`` array (``(0, n)`` if none)."""
    if not arrays:
        return np.empty((0, n))
    return np.ascontiguousarray(np.stack(arrays))

