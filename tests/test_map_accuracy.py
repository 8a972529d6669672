"""Map answers against mpmath where they are hardest: crossings near a lightly damped resonance.

Within a few tens of ``zeta`` of the resonance, ``|L0|`` moves by about ``1/|1 - w^2|``
relative per unit relative error of the crossing, so a root good to a few ulps, taken
as it is, gives ``g_max`` to 1e-12 only (zeta = 1e-4). The map paths polish
``1 - w^2`` on the factored crossing polynomial (``vibstab.maps._chain.sq_magnitude``);
these tests hold both backends to 1e-14 of a 40-digit solution of ``Im L0 = 0``, on
the configurations of each family's hard sample where ``g_max`` is most sensitive to
the crossing. Before the polish the same configurations were off by up to 1.8e-12.
With a delay, the crossing is solved on the phase offset
(``vibstab.maps._chain.phase_offset``).
"""

from __future__ import annotations

import functools
import importlib.util

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from test_vectorised_engine import _sample
from vibstab.maps import ChainStructure, stability_map
from vibstab.maps._chain import Params, sq_magnitude
from vibstab.maps._solve import crossing_polynomials

TOL = 1e-14

BACKENDS = ["numpy"] + (["numba"] if importlib.util.find_spec("numba") else [])

# polynomial route: quadratic and cubic crossing polynomials of every parity (all on
# SIMD kernels under numba); degree 4 (the phase route); delays (bracketed Newton)
FAMILIES = [
    ("velocity", 2, 2, False), ("acceleration", 3, 1, False), ("displacement", 4, 1, False),
    ("velocity", 3, 0, False), ("displacement", 2, 1, False), ("velocity", 0, 2, False),
    ("acceleration", 1, 0, False), ("velocity", 4, 2, False), ("velocity", 2, 0, True),
    ("acceleration", 1, 1, True),
]


def _loop(s: ChainStructure, zeta: float, alphas: list[float], betas: list[float],
          tau: float | None):
    """``L0(j w)`` at 40 digits (the normalised loop of ``vibstab.maps._chain``)."""
    z = mp.mpf(zeta)
    a = [mp.mpf(x) for x in alphas]
    b = [mp.mpf(x) for x in betas]
    k = mp.mpf(s.k0) * mp.fprod(a) * mp.fprod(b)
    n_zeros = s.nz + len(a)

    def loop(w):
        x = mp.mpc(0, w)
        e = (x * x + 2 * z * x + 1) * mp.fprod(1 + ai * x for ai in a) * mp.fprod(
            bj + x for bj in b)
        out = k * x**n_zeros / e
        return out * mp.expj(-2 * mp.pi * mp.mpf(tau) * w) if tau else out

    return loop


def _reference(loop, w0: float) -> mp.mpf:
    """``g_max = 1/|L0|`` at the crossing next to ``w0``, solved at 40 digits."""
    with mp.workdps(40):
        w0 = mp.mpf(w0)
        w = mp.findroot(lambda v: mp.im(loop(v)), (w0 * (1 - mp.mpf(10)**-9),
                                                    w0 * (1 + mp.mpf(10)**-9)), solver="secant")
        assert abs(w / w0 - 1) < 1e-8 and mp.re(loop(w)) < 0  # the same crossing, negative
        return 1 / abs(loop(w))


def sensitive(r, zeta: np.ndarray, k: int) -> list[int]:
    """The ``k`` configurations of map ``r`` where ``g_max`` is most sensitive to the
    crossing (``|1 - w^2| / |D|^2``), and ``k`` drawn among those where that exceeds 30
    (the crossing within about 30 zeta of the resonance)."""
    fin = np.flatnonzero(np.isfinite(r.max_gain) & np.isfinite(r.critical_frequency))
    w = r.critical_frequency[fin]
    d = 1.0 - w * w
    sens = np.abs(d) / (d * d + 4.0 * zeta[fin] ** 2 * w * w)
    pool = fin[sens > 30.0]
    drawn = np.random.default_rng(12).choice(pool, min(k, pool.size), replace=False)
    return sorted({*fin[np.argsort(-sens)[:k]].tolist(), *drawn.tolist()})


def _hardest(s: ChainStructure, n: int, k: int):
    """The family's seeded hard sample, its NumPy map and its :func:`sensitive` indices."""
    args = _sample(np.random.default_rng(11), s, n)
    r = stability_map(s, *args, backend="numpy")
    return args, r, sensitive(r, args[0], k)


@functools.cache
def _case(family: tuple[str, int, int, bool]):
    """The family's hardest configurations and their 40-digit ``g_max``."""
    f, hp, lp, delay = family
    s = ChainStructure(f, hp, lp, delay)
    args, ref_map, idx = _hardest(s, 3000 if not delay else 600, 8)
    zeta, alphas, betas, tau = args
    refs = {}
    for i in idx:
        loop = _loop(s, zeta[i], [a[i] for a in alphas], [b[i] for b in betas],
                     None if tau is None else tau[i])
        refs[i] = _reference(loop, ref_map.critical_frequency[i])
    return s, args, refs


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("family", FAMILIES, ids=lambda f: "-".join(map(str, f)))
def test_near_resonance_crossings_against_mpmath(family, backend):
    s, args, refs = _case(family)
    assert len(refs) >= 8
    r = stability_map(s, *args, backend=backend)
    errors = {i: abs(float(r.max_gain[i] / ref - 1)) for i, ref in refs.items()}
    worst = max(errors, key=errors.__getitem__)
    assert errors[worst] < TOL, (worst, errors[worst])


_POSITIVE = st.floats(min_value=-3.0, max_value=3.0).map(lambda x: 10.0**x)


@given(feedback=st.sampled_from(["acceleration", "velocity", "displacement"]),
       hp=st.integers(0, 4), lp=st.integers(0, 2), zeta=_POSITIVE,
       corners=st.lists(_POSITIVE, min_size=6, max_size=6), u=_POSITIVE)
def test_factored_form_is_the_crossing_polynomial(feedback, hp, lp, zeta, corners, u):
    # T_s[E] = (1 - u) T_s[F] -+ 2 zeta u^(1-s) T_(1-s)[F]: the identity the polish rests
    # on, against the expanded coefficients, to rounding of the terms
    s = ChainStructure(feedback, hp, lp)
    p = Params(np.array([zeta]), tuple(np.array([a]) for a in corners[:hp]),
               tuple(np.array([b]) for b in corners[hp:hp + lp]), np.zeros(1))
    c, q, r = crossing_polynomials(s, p)
    start = 0 if s.quarters_at_zero % 2 == 1 else 1

    def at(coef, x):
        return sum(ck[0] * x**k for k, ck in enumerate(coef)), sum(
            abs(ck[0]) * x**k for k, ck in enumerate(coef))

    pc, pa = at(c, u)
    qv, qa = at(q, u)
    rv, ra = at(r, u)
    fac = -2.0 * zeta * u if start == 0 else 2.0 * zeta
    scale = pa + abs(1.0 - u) * qa + abs(fac) * ra
    assert abs(pc - ((1.0 - u) * qv + fac * rv)) <= 64 * np.finfo(float).eps * scale


def test_polish_stays_inside_the_certified_bracket():
    # a point that is not a root: the Newton step would leave u (1 -+ 2^-40), so it is
    # not taken and |L0|^2 is the direct form's at that point
    s = ChainStructure("velocity", 2, 1)
    zeta, alphas, betas = np.array([1e-3]), (np.array([3.0]), np.array([7.0])), (np.array([20.0]),)
    p = Params(zeta, alphas, betas, np.zeros(1))
    c, q, r = crossing_polynomials(s, p)
    u = np.array([0.9])
    sq, u_out = sq_magnitude(s, p, u, c, q, r)
    assert u_out[0] == 0.9
    w2 = 0.9
    direct = 4.0 * w2 / ((1 - w2) ** 2 + 4e-6 * w2) * (9 * w2 / (1 + 9 * w2)) * (
        49 * w2 / (1 + 49 * w2)) * (400 / (400 + w2))
    assert sq[0] == pytest.approx(direct, rel=1e-14)


@pytest.mark.parametrize("backend", BACKENDS)
def test_slow_phase_fast_magnitude_crossing_against_mpmath(backend):
    # just above a lightly damped resonance with a delay: the phase moves by 0.02 rad per
    # unit of w while log|L0| moves by 12, so a few ulps of pi in the phase offset moved
    # g_max by 3e-13 (the NumPy path, before the offset took out its multiples of pi/2)
    s = ChainStructure("displacement", 2, 0, True)
    zeta, alphas, tau = 1e-4, [1e4, 125.98715984635771], 1e-3
    r = stability_map(s, np.array([zeta]), [np.array([a]) for a in alphas], [],
                      np.array([tau]), backend=backend)
    ref = _reference(_loop(s, zeta, alphas, [], tau), r.critical_frequency[0])
    assert abs(float(r.max_gain[0] / ref - 1)) < TOL
