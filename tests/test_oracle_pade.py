"""High-order Pade approximants of the delay agree with the engine's max gain (issue 2).

Oracle: the delay ``exp(-2 pi tau p)`` is replaced by ``m`` sections of the [10/10]
Pade approximant of ``exp(-2 pi tau p / m)`` (``control.pade``); the loop is then
rational, and the max gain is found by bisection on the gain of the largest real
part of the closed-loop poles (eigenvalues of a series state-space realisation in
which the approximant is a cascade of all-pass biquads; no polynomial products, no
crossing search).

Tolerance. The [n/n] Pade approximant is all-pass, so only the phase is in error,
by ``2 (n!)^2 / ((2n)! (2n+1)!) x^(2n+1)`` at ``x = omega T`` (leading term). With
``m`` chosen so that each section sees ``x <= 2`` up to three times the critical
frequency (``x <= 2/3`` at it), the phase error at the crossing is below
``m * 2.1e-25 * (2/3)^21 ~ m * 4e-29``, and below ``m * 5e-19`` up to ``3 Omega_c``:
nothing. What is
left is rounding of the eigenvalues near the imaginary axis (``eps ||A|| ~ 1e-14``
against a pole speed ``d Re(lambda) / d ln g`` of order ``Omega_c``), and the
bisection's ``1e-12``; 1e-10 relative bounds both with room (measured worst 1.3e-11,
benchmarks/agreement.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import vibstab as vs
from test_oracle_models import (
    Spec,
    bisect_max_gain,
    max_real_part,
    random_specs,
    spec_state_space,
)

PADE_ORDER = 10
RTOL = 1e-10
SPECS = [
    *random_specs(77, 24, delay=True),
    Spec("acceleration", 1e-2, (), (), 0.1),  # Table 3, Eqs 12-13 (neutral type, |L0| -> 1)
    Spec("velocity", 1e-2, (), (), 0.1),  # Eqs 15-16
    Spec("displacement", 1e-2, (), (), 0.1),  # Eqs 18-19
    Spec("velocity", 0.05, (10.0, 10.0), (30.0,), 0.02),
]


def pade_sections(spec: Spec, critical_frequency: float) -> int:
    """Sections so that each sees ``omega T <= 2`` up to ``3 Omega_c`` (``<= 2/3`` at it)."""
    return max(1, math.ceil(2.0 * math.pi * spec.tau * 3.0 * critical_frequency / 2.0))


def pade_max_gain(spec: Spec, g_guess: float, w_c: float) -> float:
    ss = spec_state_space(spec, pade=(PADE_ORDER, pade_sections(spec, w_c)))
    # the interval that starts at 0: stable on a grid of gains well below the guess
    for g in g_guess * np.geomspace(1e-4, 0.99, 12):
        assert max_real_part(ss, g)[0] < 0.0
    return bisect_max_gain(ss, 0.99 * g_guess, 1.01 * g_guess)


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: f"{s.feedback[:3]}-tau{s.tau:.2g}")
def test_max_gain_agrees_with_pade_poles(spec):
    lim = vs.stability_limits(spec.loop())
    assert lim.method == "bracketing"
    assert lim.max_gain is not None and lim.gain_checked_up_to is None
    g = pade_max_gain(spec, lim.max_gain, lim.critical_frequency)
    assert g == pytest.approx(lim.max_gain, rel=RTOL)


def test_pade_order_is_what_the_tolerance_assumes():
    """[10/10] Pade vs the exact delay: phase error at omega T = 1 is at the rounding level."""
    from test_oracle_models import pade_section

    num, den = pade_section(1.0, PADE_ORDER)
    x = np.linspace(0.0, 1.0, 11)
    approx = np.polyval(num, 1j * x) / np.polyval(den, 1j * x)
    np.testing.assert_allclose(approx, np.exp(-1j * x), rtol=0.0, atol=1e-14)
    np.testing.assert_allclose(np.abs(approx), 1.0, rtol=0.0, atol=1e-14)
