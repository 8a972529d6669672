"""Gain, phase and delay margins against python-control and Pade poles (issue 2).

Oracle: ``control.stability_margins`` on the loop ``g L0`` assembled in python-control
from the blocks: ``gm`` (the crossing gain closest to 1 in log), ``pm`` (``angle L``
+ 180 deg at the gain crossover with the smallest ``|pm|``, wrapped to [-180, 180)),
``wpc`` and ``wgc``. The delay margin is checked by putting that delay into the loop:
the [10/10] Pade loop must then be on the edge of stability.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

import vibstab as vs
from test_oracle_control import control_tf
from test_oracle_models import Spec, max_real_part, random_specs, spec_state_space
from test_oracle_pade import PADE_ORDER, pade_sections

SPECS = random_specs(31, 40)
RTOL = 1e-9


def _gain_for(lim: vs.StabilityLimits, rng: np.random.Generator) -> float:
    if lim.max_gain is None:
        return float(10 ** rng.uniform(-1.0, 1.0))
    return float(lim.max_gain * 10 ** rng.uniform(-1.5, -0.05))


@pytest.mark.parametrize("i", range(len(SPECS)))
def test_margins_agree_with_stability_margins(i):
    spec = SPECS[i]
    rng = np.random.default_rng(1000 + i)
    loop = spec.loop()
    lim = vs.stability_limits(loop)
    g = _gain_for(lim, rng)
    m = vs.margins(loop, g)
    gm, pm, _, wpc, wgc, _ = control.stability_margins(g * control_tf(spec))
    assert m.stable
    if lim.crossings:
        # precondition for gm to be python-control's pick: no crossing gain below g_max
        assert min(c.gain for c in lim.crossings) == pytest.approx(lim.max_gain, rel=1e-15)
        assert m.gain_margin == pytest.approx(gm, rel=RTOL)
        assert lim.critical_frequency == pytest.approx(wpc, rel=RTOL)
        assert m.gain_margin_db == pytest.approx(20 * math.log10(gm), rel=RTOL, abs=1e-12)
    else:
        assert m.gain_margin is None and math.isinf(gm)
    if m.crossovers:
        assert m.phase_margin_deg == pytest.approx(pm, rel=RTOL, abs=1e-9)
        assert m.crossover_frequency == pytest.approx(wgc, rel=RTOL)
        _, _, _, _, wgc_all, _ = control.stability_margins(g * control_tf(spec), returnall=True)
        np.testing.assert_allclose(m.crossovers, np.sort(wgc_all), rtol=RTOL)
    else:
        assert m.phase_margin_deg is None and math.isinf(pm)


def test_enough_margin_cases():
    with_crossover = 0
    for i, spec in enumerate(SPECS):
        lim = vs.stability_limits(spec.loop())
        m = vs.margins(spec.loop(), _gain_for(lim, np.random.default_rng(1000 + i)))
        with_crossover += bool(m.crossovers)
    assert with_crossover >= 20


DELAY_CASES = [
    (Spec("velocity", 0.05, (10.0, 10.0), (30.0,)), 3.0),
    (Spec("velocity", 0.05, (), (20.0,)), 5.0),
    (Spec("displacement", 0.02, (50.0, 50.0, 50.0), (10.0,)), 0.3),
    (Spec("acceleration", 0.1, (5.0,), (8.0,)), 0.3),
]


@pytest.mark.parametrize(("spec", "g"), DELAY_CASES, ids=lambda x: str(x)[:30])
def test_delay_margin_puts_the_loop_on_the_edge(spec, g):
    m = vs.margins(spec.loop(), g)
    assert m.stable and m.delay_margin is not None and m.delay_margin > 0
    for factor, sign in ((1 - 1e-6, -1), (1 + 1e-6, +1)):
        delayed = Spec(spec.feedback, spec.zeta, spec.alphas, spec.betas, m.delay_margin * factor)
        sections = pade_sections(delayed, max(m.crossovers))
        re, noise = max_real_part(spec_state_space(delayed, pade=(PADE_ORDER, sections)), g)
        assert sign * re > noise
    # and the engine agrees: with that delay, g is the max gain (or an interval end)
    lim = vs.stability_limits(
        Spec(spec.feedback, spec.zeta, spec.alphas, spec.betas, m.delay_margin).loop()
    )
    ends = [x for iv in lim.stable_gain_intervals for x in iv if x]
    assert min(abs(e / g - 1) for e in ends) < 1e-9


def test_unstable_gain_has_zero_margins():
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0)
    lim = vs.stability_limits(loop)
    m = vs.margins(loop, 2 * lim.max_gain)
    assert not m.stable
    assert m.gain_margin == pytest.approx(0.5, rel=1e-14)
    assert m.delay_margin == 0.0
