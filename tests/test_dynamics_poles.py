"""Closed-loop poles and root locus (issue 9, items 1 and 2), against independent oracles."""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
from scipy.special import lambertw

import vibstab as vs
from vibstab.dynamics import _spectrum as sp
from vibstab.dynamics._realise import CharFunction, Realisation, realise
from vibstab.errors import ParameterError


def _mp_poly_roots(loop: vs.Loop, g: float) -> np.ndarray:
    """Roots of D + g N with the coefficients formed and solved at 80 digits."""
    mp.mp.dps = 50
    z, p, k = loop.zpk()

    def times(c: list, r: complex) -> list:
        out = [mp.mpc(0)] * (len(c) + 1)
        for i, a in enumerate(c):
            out[i] += a
            out[i + 1] -= a * mp.mpc(r.real, r.imag)
        return out

    P: list = [mp.mpf(1)]
    for r in p:
        P = times(P, r)
    Z: list = [mp.mpf(k)]
    for r in z:
        Z = times(Z, r)
    Z = [mp.mpc(0)] * (len(P) - len(Z)) + Z
    coeffs = [mp.re(a + g * b) for a, b in zip(P, Z, strict=True)]
    roots = mp.polyroots(coeffs, maxsteps=200, extraprec=300)
    return np.array([complex(x) for x in roots])


ILL_CONDITIONED = [
    ("velocity", 0.01, list(np.geomspace(10.0, 1e4, 8))),
    ("velocity", 0.01, [1e4] * 8),
    ("acceleration", 0.002, [1e3] * 8),
    ("displacement", 0.05, [30.0] * 4),
]


@pytest.mark.parametrize(("feedback", "zeta", "alphas"), ILL_CONDITIONED)
@pytest.mark.parametrize("fraction", [0.3, 2.0])
def test_rational_poles_match_mpmath(feedback, zeta, alphas, fraction):
    loop = vs.make_loop(feedback, zeta, alphas=alphas)
    lim = vs.stability_limits(loop)
    g = fraction * (lim.max_gain or 1.0)
    ref = _mp_poly_roots(loop, g)
    ours = np.asarray(vs.closed_loop_poles(loop, g, limits=lim).poles)
    assert ours.size == np.sum(ref.imag >= -1e-12 * np.abs(ref))
    for q in ours:
        assert np.min(np.abs(ref - q)) <= 1e-11 * abs(q)
    # every mpmath root (upper half) is found
    for q in ref[ref.imag >= 0]:
        assert np.min(np.abs(ours - q)) <= 1e-11 * abs(q)


def test_rational_beats_polynomial_roots_on_a_filter_cluster():
    # the companion matrix of D + g N loses digits on eight identical filters
    loop = vs.make_loop("velocity", 0.01, alphas=[1e4] * 8)
    g = 0.3 * vs.stability_limits(loop).max_gain
    ref = _mp_poly_roots(loop, g)
    num, den = loop.tf()
    naive = np.roots(np.polyadd(den, g * num))
    ours = sp.rational_roots(loop, g)

    def worst(x):
        return max(np.min(np.abs(ref - q)) / abs(q) for q in x)

    assert worst(ours) < 1e-13 < 1e-3 * worst(naive)


def _char(loop: vs.Loop, g: float):
    z, p, k = loop.zpk()
    h = 2 * math.pi * loop.tau

    def f(s):
        P = mp.mpf(1)
        for r in p:
            P *= s - mp.mpc(r.real, r.imag)
        Z = mp.mpf(k)
        for r in z:
            Z *= s - mp.mpc(r.real, r.imag)
        return P + g * Z * mp.exp(-h * s)

    return f


DELAY_LOOPS = [
    vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0, delay=0.05),
    vs.make_loop("acceleration", 0.05, highpass=2, alpha=10.0, lowpass=(5.0,), delay=0.05),
    vs.make_loop("acceleration", 0.05, highpass=1, alpha=30.0, delay=0.02),  # neutral
    vs.make_loop("displacement", 0.02, delay=0.1),
    vs.make_loop("velocity", 0.01, highpass=1, alpha=100.0, lowpass=(20.0,), delay=0.3),
]


@pytest.mark.parametrize("loop", DELAY_LOOPS, ids=lambda lp: lp.describe())
def test_delay_critical_pair_and_newton_continuation(loop):
    lim = vs.stability_limits(loop)
    gm, wc = lim.max_gain, lim.critical_frequency
    at = vs.closed_loop_poles(loop, gm, limits=lim)
    p0 = at.poles[0]
    assert abs(p0.real) < 1e-9 and abs(p0.imag - wc) < 1e-8 * wc
    assert at.certified and not at.stable
    # independent oracle: mpmath's Newton from j Omega_c at g_max (1 +- 1e-3)
    mp.mp.dps = 30
    for factor, sign in [(1 - 1e-3, -1), (1 + 1e-3, 1)]:
        g = gm * factor
        ref = complex(mp.findroot(_char(loop, g), mp.mpc(0, wc)))
        r = vs.closed_loop_poles(loop, g, limits=lim)
        assert r.certified
        assert abs(r.poles[0] - ref) < 1e-10 * abs(ref)
        assert np.sign(r.poles[0].real) == sign
        assert r.stable == (sign < 0)


def test_delay_unstable_count_certified_far_above():
    loop = vs.make_loop("acceleration", 0.05, highpass=2, alpha=10.0, lowpass=(5.0,),
                        delay=0.05)
    lim = vs.stability_limits(loop)
    r = vs.closed_loop_poles(loop, 3.0 * lim.max_gain, limits=lim)
    assert r.certified and r.unstable_count == r.encirclement_count == 4


@pytest.mark.parametrize(("g", "T"), [(1.0, 1.0), (0.5, 2.0), (2.0, 0.3), (0.1, 0.5)])
def test_scalar_delay_equation_against_lambert_w(g, T):
    # x' = -g x(t - T): roots p = W_k(-g T) / T on every branch k
    r = Realisation(A=np.zeros((1, 1)), B=np.ones(1), C=np.ones(1), D=0.0, zeta=0.0, h=T)
    F = CharFunction(zeros=np.zeros(0, dtype=complex), poles=np.zeros(1, dtype=complex),
                     k=1.0, h=T, gain=g)
    n = 40
    ev = np.linalg.eigvals(sp.generator_matrix(r, g, n))
    roots, ok = F.newton(ev)
    found = sp.dedupe(roots[ok & (np.abs(roots) < 0.5 * n / T)])
    exact = np.array([lambertw(-g * T, k) / T for k in range(-3, 4)])
    exact = exact[np.abs(exact) < 0.25 * n / T]
    for q in exact:
        assert np.min(np.abs(found - q)) < 1e-12 * max(1.0, abs(q))
    # the rightmost root is the principal branch's (and its conjugate)
    assert abs(found[0].real - (lambertw(-g * T, 0) / T).real) < 1e-12


@pytest.mark.parametrize("scale", [1.0, 0.5])
@pytest.mark.parametrize("fraction", [0.6, 1.5])
def test_neutral_abscissa(scale, fraction):
    # acceleration feedback, a high-pass, a delay, no low-pass: |L0| -> M = scale
    tau = 0.05
    plant = vs.Plant(0.05)
    loop = vs.Loop(plant, "acceleration", (vs.HighPass(20.0), vs.Rational([scale], [1.0]),
                                           vs.Delay(tau)))
    lim = vs.stability_limits(loop)
    assert lim.high_frequency_magnitude == pytest.approx(scale, rel=1e-12)
    g = fraction / scale  # g M = fraction
    r = vs.closed_loop_poles(loop, g, limits=lim)
    c = math.log(g * scale) / (2 * math.pi * tau)
    assert r.neutral_abscissa == pytest.approx(c, rel=1e-14)
    assert r.stable is (fraction < 1) is lim.is_stable(g)
    assert r.certified
    d = r.to_dict()
    assert d["infinitely_many_unstable"] is (fraction > 1)
    assert d["neutral_abscissa"] == r.neutral_abscissa
    # the chain of roots near Im p = (2k + 1) pi / h tends to that line (mpmath Newton)
    h = 2 * math.pi * tau
    mp.mp.dps = 30
    gaps = []
    for k in (20, 80, 320):
        guess = mp.mpc(c, (2 * k + 1) * math.pi / h)
        root = complex(mp.findroot(_char(loop, g), guess))
        gaps.append(abs(root.real - c))
    assert gaps[2] < gaps[1] < gaps[0] < 0.05 * abs(c) + 0.05
    assert gaps[2] < 1e-3


def test_root_locus_at_max_gain():
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0, delay=0.02)
    lim = vs.stability_limits(loop)
    rl = vs.root_locus(loop, np.geomspace(0.01, 3.0, 12) * lim.max_gain, limits=lim)
    assert lim.max_gain in rl.gains
    crit = rl.at_max_gain.poles[0]
    assert abs(crit.real) < 1e-8 and abs(crit.imag - lim.critical_frequency) < 1e-8
    i = int(np.flatnonzero(rl.gains == lim.max_gain)[0])
    assert rl.poles[i, 0] == crit
    # rational loop: the locus rows are the roots of D + g N
    loop0 = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0)
    rl0 = vs.root_locus(loop0, [0.5, 5.0])
    num, den = loop0.tf()
    for g, row in zip(rl0.gains, rl0.poles, strict=True):
        ref = np.roots(np.polyadd(den, g * num))
        for q in row[np.isfinite(row)]:
            assert np.min(np.abs(ref - q)) < 1e-10
    d = rl0.to_dict()
    assert set(d) == {"gains", "poles", "max_gain", "critical_frequency"}
    rl0.plot()


def test_poles_result_dict_and_si_views():
    rig = vs.make_physical_loop("velocity", 2.9, 4800.0, 36.0, highpass_hz=(1.0, 0.1),
                                delay_s=5e-4)
    lim = vs.stability_limits(rig)
    r = vs.closed_loop_poles(rig, 0.5 * lim.max_gain, limits=lim)
    d = r.to_dict()
    assert list(d)[:5] == ["gain", "stable", "certified", "method", "poles"]
    row = d["poles"][0]
    assert set(row) == {"real", "imag", "damping_ratio", "frequency", "real_per_s",
                        "frequency_hz"}
    p = r.poles[0]
    assert row["real_per_s"] == pytest.approx(p.real * rig.plant.omega_n)
    assert row["frequency_hz"] == pytest.approx(abs(p) * rig.plant.natural_frequency_hz)
    assert all(q.imag >= 0 for q in r.poles)
    reals = [q.real for q in r.poles]
    assert reals == sorted(reals, reverse=True)
    r.plot()


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, "x"])
def test_bad_gain(bad):
    loop = vs.make_loop("velocity", 0.05, highpass=1, alpha=10.0)
    for fn in (vs.closed_loop_poles, vs.simulate, vs.plant_mode):
        with pytest.raises(ParameterError) as exc:
            fn(loop, bad)
        assert exc.value.name == "gain"
    with pytest.raises(ParameterError) as exc:
        vs.root_locus(loop, [1.0, bad])
    assert exc.value.name == "gains"


def test_realisation_matches_l0():
    loop = vs.Loop(vs.Plant(0.05), "velocity", (
        vs.Rational([1.0, 0.3, 2.0], [1.0, 0.5, 4.0]), vs.Rational([1.0, 2.0], [1.0, 3.0, 5.0]),
        vs.LeakyIntegrator(10.0), vs.LowPass(7.0)))
    r = realise(loop)
    W = np.array([0.01, 0.3, 1.0, 2.5, 100.0])
    H = np.array([r.C @ np.linalg.solve(1j * w * np.eye(r.order) - r.A, r.B) + r.D for w in W])
    np.testing.assert_allclose(H, loop.l0(W), rtol=1e-12)


@pytest.mark.parametrize(("loop", "factor"), [
    (vs.make_loop("velocity", 0.09, delay=0.054), 10.0),
    (vs.make_loop("acceleration", 0.01, lowpass=(44.0,), delay=0.11), 3.0),
    (vs.make_loop("velocity", 0.01, highpass=1, alpha=100.0, lowpass=(20.0,), delay=0.1), 10.0),
], ids=lambda x: x.describe() if isinstance(x, vs.Loop) else str(x))
def test_many_unstable_poles_counted_beyond_the_engines_list(loop, factor):
    # far above the max gain the engine stops listing crossings; the count is
    # completed from the phase, and checked here on a dense grid: every crossing of
    # the ray (-inf, -1/g) adds two unstable poles (all are clockwise out there)
    lim = vs.stability_limits(loop)
    g = factor * lim.max_gain
    r = vs.closed_loop_poles(loop, g, limits=lim)
    reach = sp.unstable_reach(loop, g)  # beyond it |g L0| < 1: no crossing can count
    w = np.linspace(1e-3, 1.5 * reach, 300_001)
    L = loop.l0(w)
    s = np.sign(L.imag)
    hits = np.flatnonzero((s[:-1] != s[1:]) & (L.real[:-1] < -1.0 / g))
    assert r.certified
    assert r.unstable_count == r.encirclement_count == 2 * hits.size >= 4


def test_certification_fails_when_roots_are_missed(monkeypatch):
    # a collocation grid too coarse for the unstable roots: the count disagrees
    loop = vs.make_loop("acceleration", 0.01, lowpass=(44.0,), delay=0.11)
    lim = vs.stability_limits(loop)
    monkeypatch.setattr(sp, "MAX_NODES", 16)
    r = vs.closed_loop_poles(loop, 3 * lim.max_gain, limits=lim)
    assert not r.certified
    assert r.unstable_count < r.encirclement_count
    assert "missed" in r.note
