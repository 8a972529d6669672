"""The delay tail rule and the work bounds of the one crossing search (issues 8, 10)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import vibstab as vs
from vibstab import _crossings as cx
from vibstab._factors import Factors
from vibstab._roots import real_positive_roots
from vibstab.errors import CannotAssessError
from vibstab.limits import (
    crossing_events,
    find_crossings,
    limit_events,
    loop_factors,
    sweep_winding,
    tail_start,
)

# Reference values computed with the engine BEFORE the tail rule (commit e2fbabe, which
# enumerated every crossing up to max(10 max|root|, 2/tau): 22,647, 10,004 and 11,793
# crossings, 15 to 23 s each on one core), by /tmp/eng/ref.py:
#   r = vs.stability_limits(loop); repr(r.max_gain), repr(r.critical_frequency), ...
TAIL_CASES = [
    # (loop, max_gain, critical_frequency, first crossing frequencies)
    (vs.make_loop("acceleration", 1.964e-4, lowpass=[3693.2], delay=0.6131),
     0.0006012289445489419, 1.000227703879278,
     [1.000227703879278, 2.446461020569272, 4.077378246651883, 5.7083107233329455,
      7.339247107677776]),
    (vs.make_loop("velocity", 0.05, highpass=1, alpha=10.0, lowpass=[20.0], delay=50.0),
     0.05117779508387183, 0.9907477327617842,
     [0.01938137072671855, 0.03880323946641604, 0.05829216914386416, 0.0778569402823435,
      0.09749354910357928]),
    (vs.make_loop("velocity", 0.0022, lowpass=[620.8, 908.9], delay=1.297),
     0.006457303351058016, 1.0060893923039371,
     [0.5775973795480985, 1.0060893923039371, 1.7346616576941722, 2.505205531899537,
      3.2758845596222392]),
]


@pytest.mark.parametrize(("loop", "max_gain", "crit", "first"), TAIL_CASES)
def test_tail_rule_keeps_the_answers(loop: vs.Loop, max_gain: float, crit: float,
                                     first: list[float]) -> None:
    lim = vs.stability_limits(loop)
    assert lim.max_gain == pytest.approx(max_gain, rel=1e-12)
    assert lim.critical_frequency == pytest.approx(crit, rel=1e-12)
    assert lim.stable_gain_intervals[0][0] == 0.0
    assert lim.stable_gain_intervals[0][1] == pytest.approx(max_gain, rel=1e-12)
    assert len(lim.stable_gain_intervals) == 1 and lim.gain_checked_up_to is None
    # the crossings listed are crossings of the full enumeration (whose first ones are
    # the old engine's), and the search stopped early
    f = loop_factors(loop)
    w_lo = 1e-4 * float(f.scales().min())
    top = 1.2 * max(c.frequency for c in lim.crossings)
    full = sorted(cx.low_tail_crossings(f, w_lo) + cx.bracketed_crossings(f, w_lo, top))
    assert full[: len(first)] == pytest.approx(first, rel=1e-12)
    for c in lim.crossings:
        assert min(abs(c.frequency / w - 1.0) for w in full) < 1e-12
    assert len(lim.crossings) < 100
    # every crossing past the tail start is clockwise
    w_star = tail_start(loop_factors(loop))
    assert all(c.direction == -1 for c in lim.crossings if c.frequency > w_star)


def test_tail_rule_agrees_with_full_enumeration_on_random_delay_loops() -> None:
    # the crossings past the stop point cannot change the answer: enumerate them up to
    # a large frequency by the same subdivision and sweep the winding number again
    rng = np.random.default_rng(8)
    for _ in range(8):
        fb = str(rng.choice(["acceleration", "velocity", "displacement"]))
        loop = vs.make_loop(fb, float(10 ** rng.uniform(-3, -0.5)),  # type: ignore[arg-type]
                            highpass=int(rng.integers(0, 3)), alpha=float(10 ** rng.uniform(-1, 2)),
                            lowpass=[float(10 ** rng.uniform(0, 2))],
                            delay=float(10 ** rng.uniform(-2, 0.0)))
        lim = vs.stability_limits(loop)
        f = loop_factors(loop)
        w_top = 3.0 * max(10.0 * float(f.scales().max()), 2.0 / f.tau)
        freqs = cx.low_tail_crossings(f, 1e-4 * float(f.scales().min()))
        freqs += cx.bracketed_crossings(f, 1e-4 * float(f.scales().min()), w_top)
        _, events, _ = crossing_events(f, freqs)
        intervals, max_gain, _ = sweep_winding(events + limit_events(f), None)
        assert lim.max_gain == pytest.approx(max_gain, rel=1e-12)
        top = 1.0 / float(np.exp(f.logmag(np.array([w_top]))[0]))
        for (a, b), (c, d) in zip(lim.stable_gain_intervals, intervals, strict=False):
            assert a == pytest.approx(c, rel=1e-12)
            if b is not None and b < top:
                assert b == pytest.approx(d, rel=1e-12)


def test_crossing_budget_gives_cannot_assess() -> None:
    f = loop_factors(vs.make_loop("acceleration", 0.05, delay=50.0))
    with pytest.raises(CannotAssessError, match="crossings"):
        cx.bracketed_crossings(f, 1e-3, 10.0, cx.Budget(crossings=20))
    with pytest.raises(CannotAssessError, match="intervals"):
        cx.bracketed_crossings(f, 1e-3, 10.0, cx.Budget(intervals=5))
    # a budget large enough gives the same crossings as no budget
    assert (cx.bracketed_crossings(f, 1e-3, 10.0, cx.Budget())
            == cx.bracketed_crossings(f, 1e-3, 10.0))


def test_levels() -> None:
    assert cx.odd_levels(0.0, 3 * math.pi) == [math.pi, 3 * math.pi]
    assert cx.levels_crossed(math.pi, 3.5 * math.pi) == [3 * math.pi]  # start excluded
    assert cx.levels_crossed(3.5 * math.pi, math.pi) == [math.pi, 3 * math.pi]
    assert cx.nearest_level(-2.9) == -math.pi


def _factors_with_delay(tau: float, feedback: str = "acceleration", zeta: float = 0.05
                        ) -> Factors:
    # the engine below the parameter domains: the search must be bounded for any input
    f = loop_factors(vs.make_loop(feedback, zeta, delay=1.0))  # type: ignore[arg-type]
    return dataclasses.replace(f, tau=tau)


def _engine(f: Factors) -> tuple[float | None, float | None, int]:
    freqs, checked = find_crossings(f, "bracketing", cx.Budget())
    crossings, events, _ = crossing_events(f, freqs)
    _, max_gain, _ = sweep_winding(events + limit_events(f), checked)
    return max_gain, checked, len(crossings)


def test_long_delay_is_computed_or_refused_not_hung() -> None:
    # issue 10: "acceleration, zeta 0.05, delay 1e4" hung. 10,129 crossings below the
    # tail; the limit is the first clockwise crossing near resonance, where
    # |L0| ~ 1/(2 zeta sqrt(1 - zeta^2)) (about 0.0999 as the issue expects)
    max_gain, checked, n = _engine(_factors_with_delay(1e4))
    assert checked is None and n > 10000
    assert max_gain == pytest.approx(2 * 0.05 * math.sqrt(1 - 0.05**2), rel=2e-3)
    # a delay of 1e8, 1e15 or 1e300 natural periods: more crossings than the budget
    for tau in (1e8, 1e15, 1e300):
        with pytest.raises(CannotAssessError, match="crossings"):
            _engine(_factors_with_delay(tau))


def test_vanishing_delay_gives_the_neutral_type_limit() -> None:
    # tau -> 0 with |L0| -> 1: every gain >= 1 is unstable (neutral type); the tail
    # crossings lie above Omega = 1e150 and are bounded, not enumerated
    for tau in (1e-200, 1e-300, 5e-324):
        max_gain, checked, _ = _engine(_factors_with_delay(tau, zeta=2.0))
        assert max_gain == pytest.approx(1.0, rel=1e-12)
    # lightly damped: |L0| falls towards 1 past resonance; the intervals are exact below
    # gain 1/|L0(1e150)| = 1 (stability_limits reports that as max_gain, crit = inf)
    max_gain, checked, _ = _engine(_factors_with_delay(1e-300))
    assert checked == pytest.approx(1.0, rel=1e-12) and max_gain is None


def test_degenerate_polynomials_are_refused_clearly() -> None:
    # issue 10: np.roots raised LinAlgError on underflowed coefficients
    f = Factors(zeros=np.zeros(3, complex),  # alpha = 1e-320: poles at -1/alpha = -inf
                poles=np.array([-1e-4 + 1j, -1e-4 - 1j, -math.inf, -math.inf, -5.0, -500.0]),
                k=2.0 * 5.0 * 500.0, tau=0.0)
    with pytest.raises(CannotAssessError):
        cx.polynomial_crossings(f)
    assert real_positive_roots([-2.0, 0.0, 1.0]) == [pytest.approx(math.sqrt(2.0))]
    with pytest.raises(CannotAssessError, match="overflow"):
        real_positive_roots([1.0, math.inf, 1.0])
    # magnitude crossings at a huge or tiny magnitude: no OverflowError
    g = loop_factors(vs.make_loop("displacement", 1e-4, delay=0.1))
    assert g.magnitude_crossings(1e300) == []
    assert len(g.magnitude_crossings(1e-3)) == 1


def test_non_loop_is_a_parameter_error() -> None:
    from vibstab.errors import ParameterError

    with pytest.raises(ParameterError, match="loop"):
        vs.stability_limits("velocity")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="method"):
        vs.stability_limits(vs.make_loop("velocity", 0.05), method="newton")  # type: ignore[arg-type]


def test_sampled_term_enclosures_hold_on_dense_samples() -> None:
    # the measured terms' exact enclosures against dense evaluation of the interpolant
    from vibstab._factors import SampledTerm, Terms

    rng = np.random.default_rng(10)
    w = np.geomspace(0.1, 100.0, 25)
    phase = np.cumsum(rng.normal(0.0, 0.4, w.size))
    s = SampledTerm.from_samples(w, phase, rng.normal(0.0, 0.1, w.size))
    terms = Terms(loop_factors(vs.make_loop("velocity", 0.05, highpass=1, alpha=3.0,
                                            delay=0.2)), (s,))
    for a, b in [(0.1, 100.0), (0.13, 0.2), (0.9, 1.1), (5.0, 7.5), (0.5, 60.0)]:
        x = np.union1d(np.geomspace(a, b, 4001), w[(w >= a) & (w <= b)])  # with the knots
        p = terms.phase(x)
        lo, hi = terms.phase_range(a, b, float(p[0]), float(p[-1]))
        assert lo <= p.min() and p.max() <= hi
        r = np.diff(p) / np.diff(x)  # mean rates: each lies within the rate bounds
        rlo, rhi = terms.rate_bounds(a, b)
        assert rlo <= r.min() + 1e-9 * abs(r.min()) and r.max() <= rhi + 1e-9 * abs(r.max())
        slo, shi = s.phase_range(a, b)
        q = s.phase(x)
        assert slo == pytest.approx(q.min(), abs=1e-12) and shi == pytest.approx(q.max(),
                                                                                abs=1e-12)


def test_rising_region_reduction_agrees_with_the_full_search() -> None:
    # below the tail, a region where |L0| rises and the phase falls is reduced to its
    # crossing of smallest gain; the answer must equal the full search's (seeded sample
    # of delay loops with high-pass filters; over 400 such loops, 152 reduced, 3 fell
    # back to the full search, none differed)
    from vibstab.limits import reduced_crossings

    rng = np.random.default_rng(12)
    applied = 0
    for _ in range(60):
        fb = ("acceleration", "velocity", "displacement")[int(rng.integers(0, 3))]
        loop = vs.make_loop(fb, float(10 ** rng.uniform(-4, 0.5)),  # type: ignore[arg-type]
                            alphas=[float(10 ** rng.uniform(-1, 2.5))
                                    for _ in range(rng.integers(0, 4))],
                            lowpass=[float(10 ** rng.uniform(0, 4))
                                     for _ in range(rng.integers(0, 3))],
                            delay=float(10 ** rng.uniform(0, 2)))
        f = loop_factors(loop)
        if reduced_crossings(f) is None:
            continue
        applied += 1
        lim = vs.stability_limits(loop)
        freqs, checked = find_crossings(f, "bracketing", cx.Budget())
        _, events, _ = crossing_events(f, freqs)
        intervals, max_gain, _ = sweep_winding(events + limit_events(f), checked)
        assert lim.gain_checked_up_to == checked
        assert lim.max_gain == pytest.approx(max_gain, rel=1e-12)
        assert len(lim.stable_gain_intervals) == len(intervals)
        for (a, b), (c, d) in zip(lim.stable_gain_intervals, intervals, strict=True):
            assert a == pytest.approx(c, rel=1e-12)
            assert (b is None and d is None) or b == pytest.approx(d, rel=1e-12)
    assert applied >= 10


def test_encirclements_count_the_crossings_a_reduced_region_does_not_list() -> None:
    from vibstab.limits import reduced_crossings

    loop = vs.make_loop("velocity", 0.05, highpass=1, alpha=10.0, lowpass=[20.0], delay=50.0)
    f = loop_factors(loop)
    red = reduced_crossings(f)
    assert red is not None
    g_r = red[2]
    lim = vs.stability_limits(loop)
    w_lo = 1e-4 * float(f.scales().min())
    for g in (0.5 * g_r, 1.5 * g_r, 3.0 * g_r, 10.0 * g_r):
        # every crossing with |L0| >= 1/g lies below the last frequency where |L0| = 1/g
        top = 1.5 * max(f.magnitude_crossings(1.0 / g), default=1.0)
        freqs = cx.low_tail_crossings(f, w_lo) + cx.bracketed_crossings(f, w_lo, top)
        full, _, _ = crossing_events(f, freqs)
        assert len(full) > len(lim.crossings)
        expected = -sum(2 * c.direction for c in full if c.gain < g)
        assert lim.encirclements(g) == expected
