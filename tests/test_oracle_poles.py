"""Just below the max gain the closed loop is stable, just above it is not (issue 2).

Oracles, none of which looks for crossings:

* rational chains: the roots of ``den(p) + g num(p)`` at 40 digits (mpmath), with the
  polynomials rebuilt from the block parameters;
* chains with a delay: the eigenvalues of the [10/10] Pade loop (see
  ``test_oracle_pade``), and the argument principle: the number of zeros of
  ``1 + g L0(p)`` (delay exact) in the right half-plane from the winding of a densely
  sampled, adaptively refined Nyquist contour;
* a conditionally stable chain with two stable gain intervals: the poles over the
  whole gain range, and at both ends of every interval.
"""

from __future__ import annotations

import numpy as np
import pytest

import vibstab as vs
from test_oracle_models import (
    Spec,
    is_stable_by_poles,
    max_real_part,
    mp_max_real_part,
    random_specs,
    rhp_zero_count,
    spec_state_space,
    tail_frequency,
)
from test_oracle_pade import PADE_ORDER, pade_sections

DELTA = 1e-6
RATIONAL = [s for s in random_specs(99, 40) if vs.stability_limits(s.loop()).crossings][:30]
DELAYED = [
    *random_specs(5, 12, delay=True),
    Spec("acceleration", 1e-2, (), (), 0.1),
    Spec("velocity", 1e-2, (), (), 0.1),
    Spec("displacement", 1e-2, (), (), 0.1),
]
LEAD = ((0.2, 1.0), (0.002, 1.0))
CONDITIONAL = Spec("displacement", 0.05, (), (1.5,), 0.0, (LEAD, LEAD))
"""Displacement feedback, a low-pass at 1.5 omega_n and two lead sections
``(p/5 + 1)/(p/500 + 1)``: the phase dips below -180 deg just above resonance, comes
back above it near Omega = 3 and goes below again near Omega = 500. Three crossings,
two stable gain intervals."""


def test_enough_rational_chains():
    assert len(RATIONAL) >= 25


@pytest.mark.parametrize("spec", RATIONAL, ids=lambda s: f"{s.feedback[:3]}-{len(s.alphas)}hp")
def test_rational_poles_either_side_of_max_gain(spec):
    lim = vs.stability_limits(spec.loop())
    g = lim.max_gain
    assert g is not None
    below = mp_max_real_part(spec, g * (1.0 - DELTA))
    above = mp_max_real_part(spec, g * (1.0 + DELTA))
    # the critical pair crosses at p = +-j Omega_c with a speed of order Omega_c per
    # unit ln g, so it lies about DELTA * Omega_c off the axis; 40-digit roots resolve it
    scale = DELTA * lim.critical_frequency * 1e-3
    assert below < -scale
    assert above > scale
    assert lim.is_stable(g * (1.0 - DELTA)) and not lim.is_stable(g * (1.0 + DELTA))


@pytest.mark.parametrize("spec", DELAYED, ids=lambda s: f"{s.feedback[:3]}-tau{s.tau:.2g}")
def test_delay_pade_poles_either_side_of_max_gain(spec):
    lim = vs.stability_limits(spec.loop())
    g = lim.max_gain
    ss = spec_state_space(spec, pade=(PADE_ORDER, pade_sections(spec, lim.critical_frequency)))
    below, noise_b = max_real_part(ss, g * (1.0 - DELTA))
    above, noise_a = max_real_part(ss, g * (1.0 + DELTA))
    assert below < -noise_b
    assert above > noise_a


@pytest.mark.parametrize("spec", DELAYED[::2], ids=lambda s: f"{s.feedback[:3]}-tau{s.tau:.2g}")
def test_delay_argument_principle_either_side_of_max_gain(spec):
    lim = vs.stability_limits(spec.loop())
    g = lim.max_gain
    w_end = tail_frequency(spec, g * (1.0 + DELTA))
    below = rhp_zero_count(spec, g * (1.0 - DELTA), w_end)
    above = rhp_zero_count(spec, g * (1.0 + DELTA), w_end)
    assert below == pytest.approx(0.0, abs=1e-6)
    assert above == pytest.approx(2.0, abs=1e-6)  # one complex pair, at +-j Omega_c


def test_conditionally_stable_chain_has_two_intervals():
    lim = vs.stability_limits(CONDITIONAL.loop())
    assert len(lim.stable_gain_intervals) == 2
    (lo1, hi1), (lo2, hi2) = lim.stable_gain_intervals
    assert lo1 == 0.0 and hi1 == lim.max_gain
    assert hi1 < lo2 < hi2
    assert [c.direction for c in lim.crossings] == [-1, +1, -1]


def test_conditionally_stable_chain_intervals_by_poles():
    lim = vs.stability_limits(CONDITIONAL.loop())
    ends = [x for iv in lim.stable_gain_intervals for x in iv if x]
    grid = np.geomspace(1e-3, 1e6, 55)
    near = [e * (1.0 + s * DELTA) for e in ends for s in (-1.0, 1.0)]
    for g in [*grid, *near]:
        stable = mp_max_real_part(CONDITIONAL, g) < 0.0
        assert stable == lim.is_stable(g), g
    # and the unstable gap between the intervals has exactly one pair in the RHP
    num, den = CONDITIONAL.polys()
    mid = np.sqrt(lim.stable_gain_intervals[0][1] * lim.stable_gain_intervals[1][0])
    roots = np.roots(np.polyadd(den, mid * num))
    assert int(np.sum(roots.real > 0.0)) == 2


def test_conditionally_stable_chain_by_argument_principle():
    lim = vs.stability_limits(CONDITIONAL.loop())
    (_, hi1), (lo2, hi2) = lim.stable_gain_intervals
    for g, z in ((0.5 * hi1, 0), (2.0 * hi1, 2), (2.0 * lo2, 0), (2.0 * hi2, 2)):
        assert rhp_zero_count(CONDITIONAL, g, tail_frequency(CONDITIONAL, g)) == pytest.approx(
            z, abs=1e-6
        )


def _random_rational(rng: np.random.Generator) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """A stable block of order 1 or 2; zeros anywhere (non-minimum phase too), either sign."""
    if rng.integers(2):
        den = (1.0, float(10 ** rng.uniform(-1, 1)))
    else:
        wn, z = 10 ** rng.uniform(-1, 1), rng.uniform(0.05, 1.0)
        den = (1.0, float(2 * z * wn), float(wn * wn))
    n_zeros = int(rng.integers(0, len(den)))
    k = float(rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(-1, 1))
    num = np.poly(rng.normal(size=n_zeros) * 3.0) * k if n_zeros else np.array([k])
    return tuple(float(x) for x in num), den


def _random_rational_specs(seed: int, count: int) -> list[Spec]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        s = random_specs(int(rng.integers(1 << 30)), 1)[0]
        rats = tuple(_random_rational(rng) for _ in range(int(rng.integers(1, 3))))
        out.append(Spec(s.feedback, s.zeta, s.alphas, s.betas, 0.0, rats))
    return out


@pytest.mark.parametrize("spec", _random_rational_specs(3, 30), ids=lambda s: s.feedback[:3])
def test_intervals_with_general_rational_blocks_by_poles(spec):
    """Negative DC gains, right-half-plane zeros, resonant blocks: the winding count from
    the crossings (with the Omega = 0 and Omega = inf end points) against the poles."""
    lim = vs.stability_limits(spec.loop())
    ends = [x for iv in lim.stable_gain_intervals for x in iv if x]
    num, den = spec.polys()
    for g in [*np.geomspace(1e-4, 1e5, 19), *(e * (1 + s * 1e-5) for e in ends for s in (-1, 1))]:
        if abs(den[0] + g * (num[0] if num.size == den.size else 0.0)) < 1e-9:
            continue  # the closed loop loses order: an end point at Omega = inf
        assert is_stable_by_poles(spec, g) == lim.is_stable(g), g


def _delay_rational_specs(seed: int, count: int) -> list[Spec]:
    rng = np.random.default_rng(seed)
    out = []
    for s in random_specs(seed, count, delay=True):
        rats = (_random_rational(rng),)
        out.append(Spec(s.feedback, s.zeta, s.alphas, s.betas, s.tau, rats))
    return out


@pytest.mark.parametrize("spec", _delay_rational_specs(11, 5), ids=lambda s: s.feedback[:3])
def test_intervals_with_delay_and_rational_blocks_by_argument_principle(spec):
    lim = vs.stability_limits(spec.loop())
    ends = [x for iv in lim.stable_gain_intervals for x in iv if x]
    top = lim.gain_checked_up_to or np.inf
    grid = [g for g in np.geomspace(1e-3, 1e3, 7) if g < top]
    for g in [*grid, *(e * (1 + s * 1e-5) for e in ends for s in (-1, 1))]:
        z = rhp_zero_count(spec, g, tail_frequency(spec, g))
        assert z == pytest.approx(round(z), abs=1e-6)
        assert (round(z) == 0) == lim.is_stable(g), (g, z)


NOTCHES = [
    Spec(fb, 0.05, (10.0,), (20.0,), tau, (((1.0, 0.0, w0 * w0), (1.0, 0.3 * w0, w0 * w0)),))
    for fb in ("acceleration", "velocity", "displacement")
    for w0 in (0.5, 1.5)
    for tau in (0.0, 0.01)
]
"""A notch ``(p^2 + w0^2)/(p^2 + 0.3 w0 p + w0^2)``: ``L0`` has zeros on the imaginary
axis, where the locus passes through the origin and the phase jumps by pi. That jump is
not a crossing (regression: it used to be taken for one, which overflowed in the
crossing magnitude or, with a delay, sent the tail search on for minutes)."""


@pytest.mark.parametrize("spec", NOTCHES, ids=lambda s: f"{s.feedback[:3]}-tau{s.tau:g}")
def test_notch_on_the_imaginary_axis(spec):
    methods = ("polynomial-roots", "bracketing") if spec.tau == 0.0 else ("bracketing",)
    for method in methods:
        lim = vs.stability_limits(spec.loop(), method=method)
        w0 = abs(spec.rationals[0][0][2]) ** 0.5
        assert all(abs(c.frequency / w0 - 1.0) > 1e-6 for c in lim.crossings)
        ends = [x for iv in lim.stable_gain_intervals for x in iv if x]
        near = [e * (1 + s * 1e-5) for e in ends for s in (-1, 1)]
        for g in [*np.geomspace(1e-3, 1e4, 8), *near]:
            if spec.tau == 0.0:
                stable = is_stable_by_poles(spec, g)
            else:
                stable = round(rhp_zero_count(spec, g, tail_frequency(spec, g))) == 0
            assert stable == lim.is_stable(g), (method, g)


def _heavy(seed: int, count: int) -> list[Spec]:
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        s = random_specs(seed + i, 1, delay=bool(i % 2))[0]
        out.append(Spec(s.feedback, float(10 ** rng.uniform(0, 1)), s.alphas, s.betas, s.tau))
    return out


@pytest.mark.parametrize("spec", _heavy(8, 8), ids=lambda s: f"{s.feedback[:3]}-tau{s.tau:.2g}")
def test_heavily_damped_plants(spec):
    """zeta >= 1: the plant's poles are real (the engine's factor-by-factor path)."""
    lim = vs.stability_limits(spec.loop())
    ends = [x for iv in lim.stable_gain_intervals for x in iv if x]
    near = [e * (1 + s * 1e-5) for e in ends for s in (-1, 1)]
    for g in [*np.geomspace(1.3e-3, 0.77e4, 8), *near]:
        if spec.tau == 0.0:
            stable = is_stable_by_poles(spec, g)
        else:
            stable = round(rhp_zero_count(spec, g, tail_frequency(spec, g))) == 0
        assert stable == lim.is_stable(g), g
