"""python-control agrees with the engine on seeded random rational chains (issue 2).

Oracle: ``control.phase_crossover_frequencies`` (every real-axis crossing at
``omega >= 0``, with the real part of ``L`` there: python-control keeps the
positive-real-axis crossings and ``omega = 0``, so we keep ``omega > 0`` and
``Re L < 0``) and ``control.stability_margins(returnall=True)`` (gain margins
``1/|L(j w180)|`` at the negative-real-axis crossings). Both find the roots of
``Im L(j w)`` as a polynomial, which is the same idea as the engine's rational method
but a separate implementation, evaluated on a transfer function that python-control
builds itself from the blocks (not from the engine's zeros and poles).
"""

from __future__ import annotations

import control
import numpy as np
import pytest

import vibstab as vs
from test_oracle_models import BASE_NUM, Spec, random_specs

N_CHAINS = 60
SPECS = random_specs(2024, N_CHAINS)
RTOL = 1e-11
"""Both sides solve a polynomial of degree <= 14 whose simple real roots are
well separated on these chains; python-control's roots are unpolished and it evaluates
``L(j w)`` directly, losing a few digits near resonance (measured worst 4.4e-14,
benchmarks/agreement.py), so 1e-11 leaves a factor of 200."""


def control_tf(spec: Spec) -> control.TransferFunction:
    """L0 assembled in python-control, block by block."""
    sys = control.tf(BASE_NUM[spec.feedback], [1.0, 2.0 * spec.zeta, 1.0])
    for a in spec.alphas:
        sys = sys * control.tf([a, 0.0], [a, 1.0])
    for b in spec.betas:
        sys = sys * control.tf([b], [1.0, b])
    return sys


def control_crossings(spec: Spec) -> tuple[np.ndarray, np.ndarray]:
    w, re = control.phase_crossover_frequencies(control_tf(spec))
    keep = (w > 0.0) & (re < 0.0)
    order = np.argsort(w[keep])
    return w[keep][order], re[keep][order]


def test_enough_distinct_chains():
    assert len(SPECS) >= 50
    feedbacks = {s.feedback for s in SPECS}
    assert feedbacks == {"acceleration", "velocity", "displacement"}
    assert sum(len(s.alphas) >= 2 for s in SPECS) >= 10
    assert all(len(s.betas) >= 1 for s in SPECS)
    assert all(len(set(s.alphas)) == len(s.alphas) for s in SPECS)
    assert sum(len(vs.stability_limits(s.loop()).crossings) > 0 for s in SPECS) >= 40


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: f"{s.feedback[:3]}-{len(s.alphas)}hp")
def test_crossings_agree_with_phase_crossover_frequencies(spec):
    lim = vs.stability_limits(spec.loop())
    w_ref, re_ref = control_crossings(spec)
    w = np.array([c.frequency for c in lim.crossings])
    re = np.array([c.real for c in lim.crossings])
    assert w.size == w_ref.size
    np.testing.assert_allclose(w, w_ref, rtol=RTOL, atol=0.0)
    np.testing.assert_allclose(re, re_ref, rtol=RTOL, atol=0.0)


@pytest.mark.parametrize("spec", SPECS[:30], ids=lambda s: f"{s.feedback[:3]}-{len(s.alphas)}hp")
def test_gain_margins_agree_with_stability_margins(spec):
    loop = spec.loop()
    lim = vs.stability_limits(loop)
    gm, _, _, w180, _, _ = control.stability_margins(loop.to_control(), returnall=True)
    keep = w180 > 0.0
    order = np.argsort(w180[keep])
    np.testing.assert_allclose(
        [c.gain for c in lim.crossings], gm[keep][order], rtol=RTOL, atol=0.0
    )
    np.testing.assert_allclose(
        [c.frequency for c in lim.crossings], w180[keep][order], rtol=RTOL, atol=0.0
    )
    if lim.crossings:
        # stability_margins' single gm is the crossing whose gain is closest to 1 in log
        gm1, _, _, wpc1, _, _ = control.stability_margins(loop.to_control())
        best = min(lim.crossings, key=lambda c: abs(np.log(c.gain)))
        assert gm1 == pytest.approx(best.gain, rel=RTOL)
        assert wpc1 == pytest.approx(best.frequency, rel=RTOL)


@pytest.mark.parametrize("spec", SPECS[:10], ids=lambda s: f"{s.feedback[:3]}-{len(s.alphas)}hp")
def test_to_control_is_the_loop(spec):
    ours = spec.loop().to_control()
    ref = control_tf(spec)
    w = np.geomspace(1e-3, 1e3, 61)
    np.testing.assert_allclose(ours(1j * w), ref(1j * w), rtol=1e-12, atol=0.0)
