"""Vectorised closed-form kernels for rational chains of degree <= 3 (numba, SIMD).

:func:`fast_rational_kernel` compiles one kernel per chain *structure* (feedback,
numbers of filters, which levels are odd multiples of pi): the structure is frozen
into the kernel as constants, so the loops over the filters unroll, every branch
of the per-configuration body folds to a select, and LLVM [2]_ vectorises the loop over
configurations (four doubles per AVX2 instruction on x86-64). The only fast-math flag
is ``contract``: LLVM may fuse a product and a sum into one multiply-add, rounded once
(where the processor has them; :data:`JIT_OPTIONS`). Without them the kernels take
1.00-1.10x as long, the cubic 1.10x
(``python benchmarks/ab_simd_kernel.py --interleave 4 --without-contract``). Every
bound below holds for it, since a fused operation rounds less; nothing reassociates,
and infinities and NaNs keep their meaning, so the checks on them stand. The kernels
and the NumPy path then round differently, and agree to 1e-14
(``benchmarks/check_map_backends.py --n 15000``).
Each compiled structure is cached on disk by numba (``cache=True``; closures are
cached by the values of their constants), so the compilation is paid once per install.

The algorithm is the polynomial route of :mod:`vibstab.maps._kernels` (which see
for the error analysis) with a fixed amount of work per configuration, which is
what vectorisation needs:

* The crossings are the roots ``u = w^2`` of ``p(u) = sum_k c_k u^k`` (degree
  ``d <= 3``, coefficients of alternating sign, ``c_0 > 0``; one positive root per
  level, :mod:`vibstab.maps._chain`).
* First guesses: degree 1, ``-c_0/c_1``; degree 2, the stable quadratic formula
  (``c_1 < 0``, so ``q = (sqrt(disc) - c_1)/2 > 0`` and the roots are ``c_0/q`` and
  ``q/c_2``); degree 3, the smallest root from the smaller root of the quadratic
  part ``c_0 + c_1 u + c_2 u^2`` (exact when the cubic term is negligible there),
  the largest from the larger root of ``c_1 + c_2 u + c_3 u^2`` (``p(u)/u`` without
  ``c_0/u``: exact when that term is negligible), so the two chains of work are
  independent, and the middle one from the quadratic left by deflating ``p`` by the
  smallest. Where a quadratic part has no real root, ``-c_0/c_1`` (the first Newton
  step from 0) and ``-c_2/c_3`` (the sum of the roots) stand in.
* Each root is refined: one Newton step for degrees 1 and 2 (their closed forms are
  accurate to a few ulps), a Halley step and then a Newton step for the cubic. The last
  (Newton) step evaluates ``p`` in factored form,
  ``p = (1 - u) T_s[F] -+ 2 zeta u^(1-s) T_(1-s)[F]``, and is applied to ``u`` and to
  ``delta = 1 - u`` separately, so that ``|D|^2 = delta^2 + 4 zeta^2 u`` keeps its
  accuracy next to a lightly damped resonance (:func:`vibstab.maps._chain.sq_magnitude`
  has the analysis). A root is accepted only if it has converged, by the
  Newton-Kantorovich estimate of the error the last step ``s`` leaves,
  ``|p''| s^2 / (2 |p'|) <= eps min(u, |delta|)`` (with ``|p''|`` bounded over the step;
  [3]_), and ``p`` has certified opposite signs at ``u (1 -+ 2^-40)`` (Horner's rounding
  bound, as in :func:`vibstab.maps._kernels.rational_kernel`), with the sign below that
  its rank needs, and for the cubic's levels 0 and 2 disjoint brackets. The guesses
  only decide the speed: the certificate alone decides correctness.
* ``g_max^2 = min_k |D_k|^2 |F_k|^2 / |N_k|^2``, a ratio of products of positive
  factors. The coefficients come from ``F = prod(1 + a x) prod(b + x)``, built with
  only its nonzero terms, and ``E = (1 + 2 zeta x + x^2) F``.

A configuration whose roots are not certified (or whose products leave
``[1e-200, 1e200]``) is flagged in ``todo``; the caller computes it with
:func:`vibstab.maps._kernels.rational_kernel`.

Each kernel is compiled with LLVM's loop vectoriser told to interleave
:data:`INTERLEAVE` vectors per iteration (``-force-vector-interleave``; [4]_). Its cost
model keeps one vector for bodies this long, and one configuration is a long chain of
dependent divisions, square roots and Horner steps: with one vector in flight the core
waits on their latency, with four side by side it keeps its arithmetic units busy.
``python benchmarks/ab_simd_kernel.py --interleave 1 4`` measured the kernels 0.72-1.00x
as long as with one vector (the cubic 0.72x, the four-filter chains 0.83-0.84x). The
option is set only while one of these kernels is compiled, under numba's compiler lock,
and reset after, so no other compilation in the process sees it. It changes which
configurations share an iteration, never the operations on one: the results are bit
for bit those of one vector.

References
----------
.. [1] N. J. Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed.,
   SIAM, 2002, Sec. 5.1 (Horner's rule).
.. [2] C. Lattner and V. Adve, "LLVM: a compilation framework for lifelong program
   analysis & transformation", CGO 2004 (the loop vectoriser numba relies on).
.. [3] J. M. Ortega and W. C. Rheinboldt, *Iterative Solution of Nonlinear Equations
   in Several Variables*, SIAM, 2000, Sec. 12.6 (the Newton-Kantorovich theorem).
.. [4] The LLVM Project, "Auto-Vectorization in LLVM",
   https://llvm.org/docs/Vectorizers.html (interleaving, and the options that force
   the vectorisation and interleave counts).
"""

from __future__ import annotations

import contextlib
import functools
import math
from collections.abc import Callable, Iterator
from typing import Any

from numba import njit  # type: ignore[import-untyped,unused-ignore]

from .._tolerances import EPS
from ._chain import ROOT_RADIUS, ChainStructure

JIT_OPTIONS: dict[str, Any] = {"error_model": "numpy", "fastmath": {"contract"}}
"""numba's options for the SIMD kernels: NumPy's floating-point semantics (no exception
on a division by zero) and fused multiply-adds (module docstring)."""

INTERLEAVE = 4
"""Vectors per loop iteration of the SIMD kernels (``benchmarks/ab_simd_kernel.py
--interleave`` measures the choice)."""


def kernel_for(s: ChainStructure) -> Callable[..., Any] | None:
    """The kernel of rational chain structure ``s``, or None if it has none.

    Parameters
    ----------
    s : ChainStructure
        The chain.

    Returns
    -------
    callable or None
        :func:`fast_rational_kernel` of the structure; None for a delay, a chain with
        no odd level, or one with more than three levels (no closed form).

    Examples
    --------
    >>> kernel_for(ChainStructure("velocity", 4, 2)) is None  # degree 4
    True
    """
    levels = s.levels_rational() if not s.delay else ()
    odd = s.odd_levels_rational() if not s.delay else ()
    if not odd or len(levels) > 3:
        return None
    start = 0 if s.quarters_at_zero % 2 == 1 else 1
    nc = (3 + s.highpass + s.lowpass - start + 1) // 2
    m0, m1, m2 = [*(int(q in odd) for q in levels), 0, 0][:3]
    return fast_rational_kernel(s.nz, s.k0, start, nc, s.highpass, s.lowpass,
                                (m0, m1, m2), len(levels))


@functools.cache
def fast_rational_kernel(
    nz: int, k0: float, start: int, nc: int, na: int, nb: int,
    odd: tuple[int, int, int], n_levels: int,
) -> Callable[..., Any]:
    """The compiled kernel of one rational chain structure with ``nc - 1 <= 3``.

    Parameters
    ----------
    nz : int
        Zeros at the origin of the plant's transfer function (2, 1, 0 for
        acceleration, velocity, displacement feedback).
    k0 : float
        Gain of the normalised plant.
    start : int
        Parity of the crossing polynomial: its coefficients are ``(-1)^k e_{start+2k}``.
    nc : int
        Number of its coefficients (degree + 1), 2 to 4.
    na, nb : int
        Numbers of high-pass and low-pass filters.
    odd : tuple of int
        1 where level ``k`` (ascending frequency) is an odd multiple of pi.
    n_levels : int
        Number of levels crossed (``nc - 1``).

    Returns
    -------
    callable
        ``kernel(zeta, alphas, betas, gmax, crit, todo) -> declined``: 1-D float arrays,
        tuples of them (one array per filter; pass any one-array tuple when there is
        no filter of a kind), and outputs written in place (``todo`` boolean).
        ``declined`` counts the configurations flagged in ``todo``; it is -1 if any
        input is not finite and > 0 (outputs then undefined).
    """
    if not 2 <= nc <= 4 or n_levels != nc - 1:
        raise ValueError(f"closed forms need 1 to 3 levels (nc={nc}, n_levels={n_levels})")
    return interleaved(_build(nz, k0 * k0, start, nc, na, nb, odd[0], odd[1], odd[2],
                              n_levels), INTERLEAVE)


@contextlib.contextmanager
def _interleaving(count: int) -> Iterator[None]:
    """LLVM's loop vectoriser interleaves ``count`` vectors, for this compilation only.

    Holds numba's compiler lock, so that no other compilation (in any thread) runs
    while the option is set; ``0``, restored after, is LLVM's default (its cost model).
    """
    import llvmlite.binding as llvm  # type: ignore[import-untyped,unused-ignore]
    from numba.core.compiler_lock import (  # type: ignore[import-untyped,unused-ignore]
        global_compiler_lock,
    )

    with global_compiler_lock:
        llvm.set_option("vibstab", f"-force-vector-interleave={count}")
        try:
            yield
        finally:
            llvm.set_option("vibstab", "-force-vector-interleave=0")


def interleaved(dispatcher: Any, count: int) -> Callable[..., Any]:
    """``dispatcher``, which from now on compiles with ``count`` vectors per iteration.

    numba's dispatcher calls its ``_compile_for_args`` when no compiled version matches
    the arguments' types; it is wrapped here in :func:`_interleaving`, so a call costs
    nothing more once compiled. A version loaded from numba's cache was compiled so
    too. Where numba has no such hook the kernel is still correct, only compiled with
    LLVM's own choice.

    Parameters
    ----------
    dispatcher : numba dispatcher
        A jitted kernel.
    count : int
        Vectors per loop iteration for LLVM's loop vectoriser (module docstring).

    Returns
    -------
    numba dispatcher
        The same object, with ``interleave = count``.
    """
    kernel: Callable[..., Any] = dispatcher
    compile_for_args = getattr(dispatcher, "_compile_for_args", None)
    if compile_for_args is None:  # another numba: LLVM's own choice
        return kernel

    def compile_interleaved(*args: Any, **kws: Any) -> Any:
        with _interleaving(count):
            return compile_for_args(*args, **kws)

    dispatcher._compile_for_args = compile_interleaved
    dispatcher.interleave = count
    return kernel


def _stable_uuid(dispatcher: Any, name: str) -> None:
    """Give a jitted helper the same pickle in every process.

    numba's on-disk cache keys a closure by the pickle of its closure variables, and a
    jitted function pickles with a random UUID (drawn lazily, for deserialisation), so
    a kernel calling jitted closures would be compiled again in every process. A UUID
    derived from the structure makes the key reproducible. Where numba has no such
    hook the kernel is still correct, only compiled once per process.
    """
    with contextlib.suppress(AttributeError, AssertionError):  # other numba versions
        dispatcher._set_uuid(name)


def _build(nz: int, k2: float, start: int, nc: int, na: int, nb: int,
           o0: int, o1: int, o2: int, nl: int) -> Any:
    """Compile the kernel with the structure frozen in (see :func:`fast_rational_kernel`)."""
    ne = 3 + na + nb
    n = na + nb  # degree of F
    nq = (n - start) // 2 + 1 if n >= start else 0  # coefficients of T_start[F]
    nr = (n - 1 + start) // 2 + 1 if n >= 1 - start else 0  # of T_(1-start)[F]
    err = 2.0 * (2 * nc + ne + 4) * EPS  # Horner's rounding bound (module docstring)
    pair = nl == 3 and o0 == 1
    # steps per root: the closed forms of degrees 1-2 are accurate to a few ulps, the
    # cubic's guesses (quadratic parts) less: a Halley step first, then Newton
    steps = 1 if nc <= 3 else 2
    rr = ROOT_RADIUS
    eps = EPS

    @njit(inline="always", **JIT_OPTIONS)  # type: ignore[misc,unused-ignore]
    def horner(c0, c1, c2, c3, u):  # type: ignore[no-untyped-def]
        if nc == 4:
            return ((c3 * u + c2) * u + c1) * u + c0, (3.0 * c3 * u + 2.0 * c2) * u + c1
        if nc == 3:
            return (c2 * u + c1) * u + c0, 2.0 * c2 * u + c1
        return c1 * u + c0, c1

    @njit(inline="always", **JIT_OPTIONS)  # type: ignore[misc,unused-ignore]
    def horner4(h0, h1, h2, h3, nh, u):  # type: ignore[no-untyped-def]
        if nh == 4:
            return ((h3 * u + h2) * u + h1) * u + h0
        if nh == 3:
            return (h2 * u + h1) * u + h0
        if nh == 2:
            return h1 * u + h0
        return h0 if nh == 1 else 0.0

    @njit(inline="always", **JIT_OPTIONS)  # type: ignore[misc,unused-ignore]
    def factored(parts, x, dx):  # type: ignore[no-untyped-def]
        """``p(x)`` as ``dx T_s[F](x) -+ 2 zeta x^(1-s) T_(1-s)[F](x)``, ``dx = 1 - x``.

        Its rounding error is relative to those two terms, which are small near the
        resonance, so the Newton step it gives keeps ``delta = 1 - u`` accurate there
        (:func:`vibstab.maps._chain.sq_magnitude`).
        """
        q0, q1, q2, q3, r0, r1, r2, r3, tz = parts
        return (dx * horner4(q0, q1, q2, q3, nq, x)
                + (-tz * x if start == 0 else tz) * horner4(r0, r1, r2, r3, nr, x))

    @njit(inline="always", **JIT_OPTIONS)  # type: ignore[misc,unused-ignore]
    def check(c0, c1, c2, c3, x, dx, st, dp, index):  # type: ignore[no-untyped-def]
        """``(u, 1 - u, ok)`` after the last Newton step ``st`` from ``x``, certified."""
        u2 = x - st
        d2 = dx + st  # each carries its own relative accuracy
        # Newton-Kantorovich: the last step leaves an error of about |p''| st^2 / (2 |p'|);
        # |p''| <= curv between x, u2 and the root (within about |st| of x). It must be
        # below an ulp of u2 and of delta (whose accuracy |D|^2 needs near the resonance)
        curv = abs(6.0 * c3) * (max(x, u2) + abs(st)) + abs(2.0 * c2)
        done = curv * st * st <= 2.0 * eps * min(u2, abs(d2)) * abs(dp)
        fine = u2 > 0.0 and u2 < math.inf  # False for NaN
        # Horner's bound err * sum |c_k| v^k at both ends v = u2 (1 -+ rr): the sum grows
        # with v, and (1 + rr)^3 < 1 + 4 rr. The index-th root needs the sign
        # (-1)^index below it (p(0) = c0 > 0) and the opposite one above.
        bound, _ = horner(abs(c0), abs(c1), abs(c2), abs(c3), u2)
        bound *= err * (1.0 + 4.0 * rr)
        below, _ = horner(c0, c1, c2, c3, u2 * (1.0 - rr))
        above, _ = horner(c0, c1, c2, c3, u2 * (1.0 + rr))
        want = 1.0 if index % 2 == 0 else -1.0
        return u2, d2, done and fine and want * below > bound and -want * above > bound

    @njit(inline="always", **JIT_OPTIONS)  # type: ignore[misc,unused-ignore]
    def certify(c0, c1, c2, c3, parts, u, index):  # type: ignore[no-untyped-def]
        """``(u, 1 - u, ok)``: the root refined, its distance to the resonance, certified."""
        x = u
        for _ in range(steps - 1):  # Halley: cubic convergence for one more product
            p, dp = horner(c0, c1, c2, c3, x)
            x = x - 2.0 * p * dp / (2.0 * dp * dp - p * (6.0 * c3 * x + 2.0 * c2))
        _, dp = horner(c0, c1, c2, c3, x)  # the last step, Newton on the factored p
        dx = 1.0 - x
        return check(c0, c1, c2, c3, x, dx, factored(parts, x, dx) / dp, dp, index)

    @njit(inline="always", **JIT_OPTIONS)  # type: ignore[misc,unused-ignore]
    def roots(c0, c1, c2, c3, parts):  # type: ignore[no-untyped-def]
        """The certified roots (ascending) that the odd levels need: ``(u, delta, ok)`` x 3."""
        nan = math.nan
        no = (nan, nan, False)
        if nc == 2:
            return certify(c0, c1, c2, c3, parts, -c0 / c1, 0), no, no
        if nc == 3:
            q = 0.5 * (math.sqrt(c1 * c1 - 4.0 * c0 * c2) - c1)  # c1 < 0: q > 0
            res0 = certify(c0, c1, c2, c3, parts, c0 / q, 0) if o0 else no
            res1 = certify(c0, c1, c2, c3, parts, q / c2, 1) if o1 else no
            return res0, res1, no
        # cubic: the smallest root from the smaller root c0/q of c0 + c1 u + c2 u^2 (or,
        # where that has none, from the first Newton step from 0, -c0/c1), the largest
        # from the larger root of c1 + c2 u + c3 u^2 (c2 > 0 > c3; or -c2/c3, the sum of
        # the roots), independent, so the two run side by side, and the middle one by
        # deflating p by the smallest
        d0 = c1 * c1 - 4.0 * c0 * c2
        q = 0.5 * (math.sqrt(max(d0, 0.0)) - c1)
        res0 = certify(c0, c1, c2, c3, parts, c0 / (q if d0 >= 0.0 else -c1), 0)
        u0 = res0[0]
        if o1:
            q1 = c2 + u0 * c3  # deflated: c3 u^2 + q1 u + q0, with q1 > 0 > c3
            q0 = c1 + u0 * q1
            res1 = certify(c0, c1, c2, c3, parts, q0 / (-0.5 * (q1 + math.sqrt(
                q1 * q1 - 4.0 * q0 * c3))), 1)
        else:
            res1 = no
        if o2:
            d2 = c2 * c2 - 4.0 * c1 * c3
            h = 0.5 * (c2 + math.sqrt(max(d2, 0.0))) if d2 >= 0.0 else c2
            res2 = certify(c0, c1, c2, c3, parts, -h / c3, 2)
            if pair:  # levels 0 and 2 are both falling: their brackets must be disjoint
                res2 = (res2[0], res2[1], res2[2] and u0 * (1.0 + rr) < res2[0] * (1.0 - rr))
        else:
            res2 = no
        return res0, res1, res2

    key = f"{nz}/{k2!r}/{start}/{nc}/{na}/{nb}/{o0}{o1}{o2}/{nl}"
    for name, helper in (("horner", horner), ("horner4", horner4), ("factored", factored),
                         ("check", check), ("certify", certify), ("roots", roots)):
        _stable_uuid(helper, f"vibstab.maps._fast:{name}:{key}")

    @njit(cache=True, nogil=True, **JIT_OPTIONS)  # type: ignore[misc,unused-ignore]
    def kernel(zeta, al, be, gmax, crit, todo):  # type: ignore[no-untyped-def]
        valid = True  # every input finite and > 0 (the caller names the culprit if not)
        declined = 0
        for i in range(zeta.shape[0]):
            z = zeta[i]
            valid &= (z > 0.0) & (z < math.inf)
            # F(x) = prod(1 + a x) prod(b + x) (degree n), only its nonzero terms
            f0, f1, f2, f3, f4, f5, f6 = 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
            for k in range(na):  # times (1 + a x): degree k to k + 1
                a = al[k][i]
                valid &= (a > 0.0) & (a < math.inf)
                if k >= 5:
                    f6 += a * f5
                if k >= 4:
                    f5 += a * f4
                if k >= 3:
                    f4 += a * f3
                if k >= 2:
                    f3 += a * f2
                if k >= 1:
                    f2 += a * f1
                f1 += a * f0
            for k in range(nb):  # times (b + x): degree na + k to na + k + 1
                b = be[k][i]
                valid &= (b > 0.0) & (b < math.inf)
                if na + k >= 5:
                    f6 = b * f6 + f5
                if na + k >= 4:
                    f5 = b * f5 + f4
                if na + k >= 3:
                    f4 = b * f4 + f3
                if na + k >= 2:
                    f3 = b * f3 + f2
                if na + k >= 1:
                    f2 = b * f2 + f1
                f1 = b * f1 + f0
                f0 = b * f0
            # E = (1 + 2 zeta x + x^2) F; the f_k above degree n (<= 6) are exact zeros
            tz = 2.0 * z
            if start == 0:
                c0 = f0
                c1 = -(f2 + tz * f1 + f0)
                c2 = f4 + tz * f3 + f2
                c3 = -(f6 + tz * f5 + f4)  # e6
                q0, q1, q2, q3 = f0, -f2, f4, -f6  # F's parts T_0[F], T_1[F]
                r0, r1, r2, r3 = f1, -f3, f5, 0.0
            else:
                c0 = tz * f0 + f1
                c1 = -(f3 + tz * f2 + f1)
                c2 = f5 + tz * f4 + f3
                c3 = -(tz * f6 + f5)  # e7 (f7 = 0)
                q0, q1, q2, q3 = f1, -f3, f5, 0.0
                r0, r1, r2, r3 = f0, -f2, f4, -f6
            if nc < 4:
                c3 = 0.0
            if nc < 3:
                c2 = 0.0
            # num = k0^2 u^(nz + na) prod a^2 prod b^2, and prod a = f_n, prod b = f_0
            # (n = 0: f_0 = 1)
            lead = f0 * (f0, f1, f2, f3, f4, f5, f6)[n]
            pref = k2 * lead * lead
            z2 = 4.0 * z * z
            parts = (q0, q1, q2, q3, r0, r1, r2, r3, tz)
            res0, res1, res2 = roots(c0, c1, c2, c3, parts)
            ok = True
            best = math.inf
            u_best = math.nan
            for lv in range(3):
                if lv >= nl or (lv == 0 and o0 == 0) or (lv == 1 and o1 == 0) or (
                        lv == 2 and o2 == 0):
                    continue
                u, delta, cert = res0 if lv == 0 else (res1 if lv == 1 else res2)
                den = delta * delta + z2 * u
                num = pref
                for _ in range(nz + na):
                    num *= u
                for k in range(na):
                    den *= 1.0 + al[k][i] * al[k][i] * u
                for k in range(nb):
                    den *= be[k][i] * be[k][i] + u
                cert = cert and 1e-200 < num < 1e200 and 1e-200 < den < 1e200
                ok = ok and cert
                sq = den / num  # g^2 at this crossing
                better = sq < best
                best = sq if better else best
                u_best = u if better else u_best
            todo[i] = not ok
            declined += not ok
            gmax[i] = math.sqrt(best)
            crit[i] = math.sqrt(u_best)
        return declined if valid else -1

    return kernel
