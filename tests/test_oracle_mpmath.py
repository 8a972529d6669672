"""Crossings recomputed with mpmath at 40 digits (issue 2).

Oracle: ``L0(j Omega)`` rebuilt from the block parameters in mpmath arithmetic, and
``Im L0 = 0`` solved with ``mp.findroot`` started from the engine's frequency; the
gain there, ``-1/Re L0``, is compared with the engine's. The cases include the hard
ones: crossings within ``zeta`` of a lightly damped resonance, where double precision
loses digits unless the phase is evaluated factor by factor.
"""

from __future__ import annotations

import mpmath
import pytest

import vibstab as vs
from test_oracle_models import BASE_NUM, Spec, random_specs

DPS = 40


def mp_l0(spec: Spec, w):
    """``L0(j w)`` in mpmath arithmetic (``w`` an mpf)."""
    p = mpmath.mpc(0, w)
    base = {"acceleration": p**2, "velocity": 2 * p, "displacement": mpmath.mpf(1)}
    assert set(base) == set(BASE_NUM)
    out = base[spec.feedback] / (p**2 + 2 * mpmath.mpf(spec.zeta) * p + 1)
    for a in spec.alphas:
        a = mpmath.mpf(a)
        out *= a * p / (a * p + 1)
    for b in spec.betas:
        b = mpmath.mpf(b)
        out *= b / (p + b)
    for n, d in spec.rationals:
        out *= mpmath.polyval([mpmath.mpf(x) for x in n], p) / mpmath.polyval(
            [mpmath.mpf(x) for x in d], p
        )
    if spec.tau:
        out *= mpmath.exp(-2 * mpmath.pi * mpmath.mpf(spec.tau) * p)
    return out


def mp_crossing(spec: Spec, w0: float) -> tuple[float, float]:
    """Frequency and gain of the crossing next to ``w0``, at ``DPS`` digits."""
    with mpmath.workdps(DPS):
        def sin_phase(x):
            v = mp_l0(spec, x)
            return mpmath.im(v) / abs(v)

        w = mpmath.findroot(sin_phase, mpmath.mpf(w0), tol=mpmath.mpf(10) ** (-2 * DPS + 10))
        return float(w), float(-1 / mpmath.re(mp_l0(spec, w)))


def max_crossing_errors(spec: Spec) -> tuple[float, float, float]:
    """Largest relative errors of the engine's crossing frequencies and gains, and the
    engine's own accuracy estimate."""
    lim = vs.stability_limits(spec.loop())
    ew = eg = 0.0
    for c in lim.crossings[:6]:
        w, g = mp_crossing(spec, c.frequency)
        ew = max(ew, abs(c.frequency / w - 1))
        eg = max(eg, abs(c.gain / g - 1))
    return ew, eg, lim.accuracy


HARD = [
    Spec("acceleration", 1e-5, (1e5,)),  # Eq. 6a at zeta alpha = 1
    Spec("acceleration", 1e-6, (10.0, 20.0)),  # crossing within 1e-6 of resonance
    Spec("velocity", 1e-4, (1e4, 1e4, 1e4)),  # Table 1, 4 alpha / 9
    Spec("displacement", 1e-6, (), (), 1e-4),  # Eq. 18: Omega_c - 1 = 1.6e-3
    Spec("displacement", 1e-8, (), (), 1e-3),  # Omega_c - 1 = 1.6e-6
    Spec("velocity", 1e-3, (), (), 1e-3),  # Eq. 16
    Spec("acceleration", 0.05, (), (), 0.1),  # Fig. 5 (several crossings)
]
CASES = HARD + random_specs(404, 8) + random_specs(405, 8, delay=True)


def _id(s: Spec) -> str:
    return f"{s.feedback[:3]}-z{s.zeta:.1g}-t{s.tau:.1g}"


@pytest.mark.parametrize("spec", CASES, ids=_id)
def test_crossings_agree_with_mpmath(spec):
    ew, eg, accuracy = max_crossing_errors(spec)
    # measured worst 8.9e-15 (benchmarks/agreement.py); the target is 1e-10
    assert ew <= 1e-13
    assert eg <= 1e-13
    # the engine's own estimate is an upper bound of the true error
    assert max(ew, eg) <= accuracy


def test_accuracy_estimate_bounds_the_error_near_a_light_resonance():
    """``accuracy`` is the phase rounding over the phase rate (times the magnitude
    slope for the gain): it bounds the mpmath error and meets the 1e-10 target even
    for crossings within ~1e-6 of a resonance."""
    ew, eg, accuracy = max_crossing_errors(HARD[1])
    assert max(ew, eg) < 1e-14
    assert max(ew, eg) <= accuracy < 1e-10
