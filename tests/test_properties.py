"""Invariants of the stability limits (issue 2), as hypothesis property tests.

The profile in ``conftest.py`` is derandomized (seeded), so these run the same
examples every time.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import vibstab as vs

FEEDBACK = st.sampled_from(["acceleration", "velocity", "displacement"])
ZETA = st.floats(1e-3, 0.5)
ALPHAS = st.lists(st.floats(1.0, 200.0), min_size=0, max_size=3)
BETAS = st.lists(st.floats(3.0, 300.0), min_size=1, max_size=2)
TAU = st.floats(1e-3, 0.1)


def _loop(feedback, zeta, alphas, betas, tau=0.0, extra=()):
    blocks = [vs.HighPass(a) for a in alphas] + [vs.LowPass(b) for b in betas] + list(extra)
    if tau:
        blocks.append(vs.Delay(tau))
    return vs.Loop(vs.Plant(zeta), feedback, tuple(blocks))


def _same_intervals(a, b, rel):
    assert len(a.stable_gain_intervals) == len(b.stable_gain_intervals)
    pairs = zip(a.stable_gain_intervals, b.stable_gain_intervals, strict=True)
    for (lo1, hi1), (lo2, hi2) in pairs:
        assert lo1 == pytest.approx(lo2, rel=rel)
        assert (hi1 is None) == (hi2 is None)
        if hi1 is not None:
            assert hi1 == pytest.approx(hi2, rel=rel)


@settings(max_examples=40)
@given(FEEDBACK, ZETA, ALPHAS, BETAS, st.floats(1e-3, 1e3), st.booleans())
def test_scaling_the_loop_by_k_divides_the_gains_by_k(feedback, zeta, alphas, betas, k, delay):
    tau = 0.01 if delay else 0.0
    base = vs.stability_limits(_loop(feedback, zeta, alphas, betas, tau))
    scaled = vs.stability_limits(
        _loop(feedback, zeta, alphas, betas, tau, extra=(vs.Rational([k], [1.0]),))
    )
    assert scaled.stable_for_all_gains == base.stable_for_all_gains
    if base.max_gain is not None:
        assert scaled.max_gain == pytest.approx(base.max_gain / k, rel=1e-11)
        assert scaled.critical_frequency == pytest.approx(base.critical_frequency, rel=1e-11)
    assert len(scaled.stable_gain_intervals) == len(base.stable_gain_intervals)
    for (lo1, hi1), (lo2, hi2) in zip(
        scaled.stable_gain_intervals, base.stable_gain_intervals, strict=True
    ):
        assert lo1 == pytest.approx(lo2 / k, rel=1e-11)
        assert (hi1 is None) == (hi2 is None)
        if hi1 is not None:
            assert hi1 == pytest.approx(hi2 / k, rel=1e-11)


@settings(max_examples=40)
@given(FEEDBACK, ZETA, ALPHAS, BETAS, st.randoms(use_true_random=False), st.booleans())
def test_order_of_blocks_does_not_matter(feedback, zeta, alphas, betas, rnd, delay):
    tau = 0.02 if delay else 0.0
    loop = _loop(feedback, zeta, alphas, betas, tau)
    blocks = list(loop.chain)
    rnd.shuffle(blocks)
    shuffled = vs.Loop(loop.plant, feedback, tuple(blocks))
    a, b = vs.stability_limits(loop), vs.stability_limits(shuffled)
    assert a.stable_for_all_gains == b.stable_for_all_gains
    _same_intervals(a, b, rel=1e-12)
    assert len(a.crossings) == len(b.crossings)
    for c1, c2 in zip(a.crossings, b.crossings, strict=True):
        assert c1.frequency == pytest.approx(c2.frequency, rel=1e-12)
        assert c1.real == pytest.approx(c2.real, rel=1e-12)
        assert c1.direction == c2.direction


@settings(max_examples=60)
@given(FEEDBACK, ZETA, ALPHAS, st.lists(st.floats(3.0, 300.0), max_size=2))
def test_polynomial_roots_and_bracketing_agree(feedback, zeta, alphas, betas):
    loop = _loop(feedback, zeta, alphas, betas)
    a = vs.stability_limits(loop, method="polynomial-roots")
    b = vs.stability_limits(loop, method="bracketing")
    assert (a.method, b.method) == ("polynomial-roots", "bracketing")
    assert a.stable_for_all_gains == b.stable_for_all_gains
    _same_intervals(a, b, rel=1e-11)
    assert [c.direction for c in a.crossings] == [c.direction for c in b.crossings]
    for c1, c2 in zip(a.crossings, b.crossings, strict=True):
        assert c1.frequency == pytest.approx(c2.frequency, rel=1e-11)
        assert c1.real == pytest.approx(c2.real, rel=1e-11)


RIG_M = st.floats(0.1, 100.0)
RIG_K = st.floats(10.0, 1e6)
RIG_ZETA = st.floats(1e-3, 0.5)


@settings(max_examples=40)
@given(
    FEEDBACK,
    RIG_M,
    RIG_K,
    RIG_ZETA,
    st.lists(st.floats(0.01, 10.0), max_size=3),
    st.lists(st.floats(2.0, 50.0), min_size=0, max_size=2),
    st.sampled_from([0.0, 1e-3]),
)
def test_physical_loop_equals_the_non_dimensional_one(feedback, m, k, zeta, hp_ratio, lp_ratio, t):
    c = 2.0 * zeta * math.sqrt(k * m)
    fn = math.sqrt(k / m) / (2.0 * math.pi)
    hp_hz = [r * fn for r in hp_ratio]
    lp_hz = [r * fn for r in lp_ratio]
    phys = vs.make_physical_loop(
        feedback, m, k, c, highpass_hz=hp_hz, lowpass_hz=lp_hz, delay_s=t / fn
    )
    # SI corners by hand: alpha = f_n / f_c, beta = f_lp / f_n, tau = T f_n
    plant = vs.Plant.physical(m, k, c)
    assert plant.zeta == pytest.approx(zeta, rel=1e-13)
    built = vs.Loop(
        plant,
        feedback,
        tuple(
            [vs.HighPass(fn / f) for f in hp_hz]
            + [vs.LowPass(f / fn) for f in lp_hz]
            + ([vs.Delay(t)] if t else [])
        ),
    )
    nondim = vs.make_loop(
        feedback, zeta, alphas=[1.0 / r for r in hp_ratio], lowpass=lp_ratio, delay=t
    )
    w = np.geomspace(1e-3, 1e3, 50)
    np.testing.assert_allclose(phys.l0(w), nondim.l0(w), rtol=1e-10, atol=0.0)
    np.testing.assert_allclose(built.l0(w), nondim.l0(w), rtol=1e-10, atol=0.0)
    lp, ln = vs.stability_limits(phys), vs.stability_limits(nondim)
    assert lp.stable_for_all_gains == ln.stable_for_all_gains
    _same_intervals(lp, ln, rel=1e-9)
    if ln.max_gain is not None:
        scale = {"acceleration": m, "velocity": 2.0 * math.sqrt(k * m), "displacement": k}
        # max_gain_si = max_gain * (m, c_crit or k)
        assert lp.max_gain_si == pytest.approx(ln.max_gain * scale[feedback], rel=1e-9)
        assert lp.critical_frequency_hz == pytest.approx(ln.critical_frequency * fn, rel=1e-9)
        assert phys.gain_from_si(lp.max_gain_si) == pytest.approx(lp.max_gain, rel=1e-14)


@settings(max_examples=30)
@given(FEEDBACK, ZETA, ALPHAS, BETAS, TAU)
def test_max_gain_is_the_end_of_the_first_interval(feedback, zeta, alphas, betas, tau):
    lim = vs.stability_limits(_loop(feedback, zeta, alphas, betas, tau))
    assert lim.max_gain is not None  # a delay always destabilises eventually
    assert lim.stable_gain_intervals[0] == (0.0, lim.max_gain)
    assert lim.is_stable(lim.max_gain * (1 - 1e-9))
    assert not lim.is_stable(lim.max_gain * (1 + 1e-9))
    # at the critical frequency the loop passes through -1 at the max gain
    l_crit = lim.max_gain * _loop(feedback, zeta, alphas, betas, tau).l0(lim.critical_frequency)
    assert complex(l_crit) == pytest.approx(-1.0, abs=1e-8)
