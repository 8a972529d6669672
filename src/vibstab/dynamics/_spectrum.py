"""The roots of the closed-loop characteristic function, without the certification.

Rational loops: eigenvalues of the balanced closed-loop realisation, polished by
Newton's method on the characteristic function in product form. Loops with a
delay: pseudospectral collocation of the infinitesimal generator of the delay
equation on Chebyshev nodes, then Newton on the exact characteristic function.
"""

from __future__ import annotations

import math

import numpy as np

from .._types import ComplexArray, FloatArray
from ..errors import ModelError
from ..loop import Loop
from ._realise import CharFunction, Realisation, realise

MAX_NODES = 400
"""The largest Chebyshev collocation grid (nodes on ``[-h, 0]``)."""


def closed_loop_matrix(r: Realisation, gain: float) -> FloatArray:
    """``A - g B C / (1 + g D)``: the closed loop without delay."""
    den = 1.0 + gain * r.D
    if abs(den) <= 1e-14 * (1.0 + abs(gain * r.D)):
        raise ModelError(
            f"the closed loop is ill-posed at gain {gain:g}: 1 + g L0(inf) = 0"
        )
    return np.asarray(r.A - gain * np.outer(r.B, r.C) / den)


def rational_roots(loop: Loop, gain: float, r: Realisation | None = None) -> ComplexArray:
    """All closed-loop poles of a rational loop."""
    import scipy.linalg

    r = realise(loop) if r is None else r
    Acl = closed_loop_matrix(r, gain)
    balanced, _ = scipy.linalg.matrix_balance(Acl)
    ev = np.asarray(np.linalg.eigvals(balanced), dtype=complex)
    return polish(CharFunction.of(loop, gain), ev)


def polish(F: CharFunction, ev: ComplexArray) -> ComplexArray:
    """Newton-polish eigenvalues; keep an eigenvalue where Newton wanders or merges.

    A polished value is kept only if it stays within ``1e-6 (1 + |p|)`` of its
    starting point (clustered roots, where Newton is slow, keep the eigenvalue) and
    does not land on the polished value of another eigenvalue.
    """
    p, ok = F.newton(ev, iterations=8)
    moved = np.abs(p - ev) <= 1e-6 * (1.0 + np.abs(ev))
    out = np.where(ok & moved, p, ev)
    # two eigenvalues polished onto one root: keep both eigenvalues
    order = np.argsort(out.real)
    s = out[order]
    close = np.abs(np.diff(s)) <= 1e-10 * (1.0 + np.abs(s[1:]))
    for i in np.flatnonzero(close):
        a, b = order[i], order[i + 1]
        out[a], out[b] = ev[a], ev[b]
    return np.asarray(out, dtype=complex)


def chebyshev(n: int) -> tuple[FloatArray, FloatArray]:
    """Chebyshev extreme points ``cos(j pi / n)`` and the differentiation matrix.

    Trefethen, *Spectral Methods in MATLAB* (SIAM 2000), program ``cheb``.
    """
    x = np.cos(np.pi * np.arange(n + 1) / n)
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(n + 1)
    X = x[:, None] - x[None, :]
    D = np.outer(c, 1.0 / c) / (X + np.eye(n + 1))
    D -= np.diag(D.sum(axis=1))
    return x, D


def unstable_reach(loop: Loop, gain: float) -> float:
    """The highest frequency where ``|g L0(j Omega)| = 1`` (0 if nowhere).

    Right-half-plane roots need ``|g L0 e^{-hp}| = 1`` with ``|e^{-hp}| <= 1``; they
    lie near the imaginary axis below this frequency (the crossings of the
    negative real axis with ``|L0| > 1/g`` are where they cross into it).
    """
    from ..limits import loop_factors

    w = loop_factors(loop).magnitude_crossings(1.0 / gain)
    return float(w[-1]) if w else 0.0


def nodes_for(r: Realisation, loop: Loop, gain: float | None) -> int:
    """Collocation nodes that resolve the roots with ``|p| h`` up to ``3 pi`` and beyond.

    The first roots brought by the delay have ``Im p`` near ``pi / h`` to ``3 pi / h``;
    the open-loop poles and zeros of moderate size, and every frequency where
    ``|g L0| >= 1`` (where unstable roots can be; not with ``gain=None``), are
    resolved as well, up to :data:`MAX_NODES`.
    """
    z, p, _ = loop.zpk()
    sizes = np.abs(np.concatenate([z, p]))
    sizes = sizes[(sizes * r.h < 40.0) | (sizes <= 20.0)]  # the plant's poles always
    n = max(16, math.ceil(1.5 * 6.0 * math.pi) + 12,
            math.ceil(2.2 * r.h * float(sizes.max())) + 16 if sizes.size else 0)
    if gain is not None:
        n = max(n, math.ceil(2.5 * r.h * unstable_reach(loop, gain)) + 16)
    return int(min(MAX_NODES, n))


def generator_matrix(r: Realisation, gain: float, n: int) -> FloatArray:
    """Pseudospectral collocation of the infinitesimal generator (Breda et al. 2005).

    The state is ``x`` and the history ``z(theta) = y(t' + theta)``,
    ``theta in [-h, 0]``, at Chebyshev nodes ``theta_1 .. theta_n`` (``theta_n = -h``);
    ``z(0) = C x - g D z(-h)`` closes the boundary (neutral when ``D != 0``).
    """
    _, Dx = chebyshev(n)
    Dt = Dx * (2.0 / r.h)
    m = r.order
    M = np.zeros((m + n, m + n))
    M[:m, :m] = r.A
    M[:m, m + n - 1] = -gain * r.B
    M[m:, :m] = np.outer(Dt[1:, 0], r.C)
    M[m:, m:] = Dt[1:, 1:]
    M[m:, m + n - 1] -= gain * r.D * Dt[1:, 0]
    return M


def delay_roots(
    loop: Loop, gain: float, r: Realisation | None = None, nodes: int | None = None
) -> tuple[ComplexArray, float, int]:
    """Closed-loop poles of a loop with a delay: ``(roots, trusted radius, nodes)``.

    Every returned root is a Newton-converged root of the exact characteristic
    function. The roots with ``|p| <= radius`` are resolved by the collocation grid
    (a few beyond it may be returned too).
    """
    import scipy.linalg

    r = realise(loop) if r is None else r
    n = nodes_for(r, loop, gain) if nodes is None else int(nodes)
    M = generator_matrix(r, gain, n)
    balanced, _ = scipy.linalg.matrix_balance(M)
    ev = np.asarray(np.linalg.eigvals(balanced), dtype=complex)
    radius = 0.5 * n / r.h
    # also the open-loop poles beyond the grid's reach: they are (nearly) roots when
    # the delay term is negligible there
    ev = ev[np.abs(ev) <= 1.5 * radius]
    F = CharFunction.of(loop, gain)
    p, ok = F.newton(ev)
    p = p[ok]
    return dedupe(p), radius, n


def dedupe(p: ComplexArray) -> ComplexArray:
    """Roots with duplicates (within ``1e-8 (1 + |p|)``) removed, rightmost first."""
    out: list[complex] = []
    for q in p[np.argsort(-p.real, kind="stable")]:
        if all(abs(q - o) > 1e-8 * (1.0 + abs(q)) for o in out):
            out.append(complex(q))
    return np.array(out, dtype=complex)


def neutral_abscissa(r: Realisation, gain: float) -> float | None:
    """``ln(g |L0(inf)|) / h``: where the roots of a neutral-type loop accumulate.

    None unless the loop has a delay and ``L0(inf) != 0``.
    """
    if r.h <= 0.0 or r.D == 0.0:
        return None
    return math.log(gain * abs(r.D)) / r.h


def roots(loop: Loop, gain: float, *, complete: bool = True) -> tuple[
    ComplexArray, str, float | None
]:
    """All computed roots (both members of each pair), the method and the radius.

    With a delay and ``complete=False`` the grid resolves the roots of moderate size
    only (``|p| h`` up to ``3 pi`` and the open-loop poles and zeros), not every
    unstable root at large gains: enough to follow one mode.
    """
    r = realise(loop)
    if r.h == 0.0:
        return rational_roots(loop, gain, r), "eigenvalues", None
    nodes = None if complete else nodes_for(r, loop, None)
    p, radius, _ = delay_roots(loop, gain, r, nodes)
    return p, "pseudospectral collocation + Newton", radius


def one_per_pair(p: ComplexArray) -> ComplexArray:
    """One root per conjugate pair (imag >= 0), real roots once; rightmost first."""
    keep = p[p.imag >= -1e-12 * (1.0 + np.abs(p))]
    keep = np.where(np.abs(keep.imag) <= 1e-12 * (1.0 + np.abs(keep)), keep.real + 0j, keep)
    order = np.lexsort((-keep.imag, -keep.real))
    return np.asarray(keep[order], dtype=complex)
