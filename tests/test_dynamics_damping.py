"""What the gain buys (issue 9, item 4): plant-mode damping, its optimum, settling time."""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import vibstab as vs


@pytest.mark.parametrize("g", [0.01, 0.3, 0.9])
def test_ideal_velocity_feedback_adds_its_gain_to_the_damping(g):
    m = vs.plant_mode(vs.make_loop("velocity", 0.05), g)
    assert m.damping_ratio == pytest.approx(0.05 + g, rel=1e-12)
    assert m.frequency == pytest.approx(1.0, rel=1e-12)
    assert m.settling_time == pytest.approx(math.log(50) / (0.05 + g) / (2 * math.pi))


def test_lowpass_optimum_against_polynomial_roots():
    # velocity feedback through beta / (p + beta): (D (p + beta) + 2 g beta p) = 0
    zeta, beta = 0.01, 1.0

    def pair_zeta(g):
        r = np.roots(np.polyadd(np.polymul([1, 2 * zeta, 1], [1, beta]), [2 * g * beta, 0]))
        c = r[r.imag > 1e-9]
        return float((-c.real / np.abs(c)).max())

    ref = minimize_scalar(lambda g: -pair_zeta(g), bounds=(0.5, 2.0), method="bounded",
                          options={"xatol": 1e-10})
    curve = vs.damping_vs_gain(vs.make_loop("velocity", zeta, lowpass=(beta,)))
    assert curve.optimum_gain == pytest.approx(ref.x, rel=1e-6)
    assert curve.optimum.damping_ratio == pytest.approx(pair_zeta(ref.x), rel=1e-9)
    assert curve.max_gain is None
    assert np.all(np.diff(curve.gains) > 0)
    d = curve.to_dict()
    assert d["optimum"]["gain"] == curve.optimum_gain
    curve.plot()


def test_highpass_optimum_is_critical_damping():
    # two high-pass filters: the plant pair reaches the real axis; the optimum is where
    # the two poles meet (fastest settling among the critically damped gains)
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0)
    curve = vs.damping_vs_gain(loop)
    p1, p2 = curve.optimum.poles
    assert curve.optimum.damping_ratio == 1.0
    assert abs(p1 - p2) < 2e-3 * abs(p1)
    assert curve.optimum_gain < curve.max_gain
    # the damping ratio first grows with gain
    i = int(np.argmax(curve.damping_ratio >= 1.0))
    assert np.all(np.diff(curve.damping_ratio[: i]) > 0)


def test_plant_mode_with_delay_against_mpmath_continuation():
    loop = vs.make_loop("velocity", 0.05, highpass=1, alpha=20.0, delay=0.05)
    z, p, k = loop.zpk()
    h = 2 * math.pi * loop.tau
    mp.mp.dps = 25

    def f(s, g):
        P = mp.mpf(1)
        for r in p:
            P *= s - mp.mpc(r.real, r.imag)
        Z = mp.mpf(k)
        for r in z:
            Z *= s - mp.mpc(r.real, r.imag)
        return P + g * Z * mp.exp(-h * s)

    gmax = vs.stability_limits(loop).max_gain
    s = mp.mpc(-0.05, math.sqrt(1 - 0.05**2))
    g0 = 0.0
    for fraction in (0.05, 0.5):  # still a pair, then overdamped (two real poles)
        for g in np.linspace(g0, fraction * gmax, 60)[1:]:
            s = mp.findroot(lambda x, g=g: f(x, g), s)
        g0 = fraction * gmax
        m = vs.plant_mode(loop, g0)
        assert min(abs(q - complex(s)) for q in m.poles) < 1e-10
        if abs(s.imag) > 1e-9:
            assert m.damping_ratio == pytest.approx(-float(s.real) / abs(complex(s)),
                                                    rel=1e-10)
        else:
            assert m.damping_ratio == 1.0


def test_damping_vs_gain_rejects_gains_above_the_limit():
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0)
    with pytest.raises(vs.ParameterError) as exc:
        vs.damping_vs_gain(loop, [20.0, 30.0])
    assert exc.value.name == "gains"


def test_plant_mode_at_tiny_gain_next_to_the_open_loop_pole():
    # regression: the root is 1e-10 from the open-loop pole, where both terms of the
    # characteristic function are small
    loop = vs.make_loop("displacement", 0.00138636, delay=0.0388947)
    g = 1e-7 * vs.stability_limits(loop).max_gain
    m = vs.plant_mode(loop, g)
    assert abs(m.poles[0] - loop.plant.poles()[0]) < 1e-6


def test_settling_time_against_the_simulated_envelope():
    loop = vs.make_loop("velocity", 0.02, lowpass=(3.0,), delay=0.02)
    g = 0.3
    m = vs.plant_mode(loop, g)
    sim = vs.simulate(loop, g, input="impulse", duration=3 * m.settling_time)
    x = np.abs(sim.displacement)
    # envelope of the tail, fitted: exp(-sigma t')
    t = sim.time * 2 * math.pi
    half = t > t[-1] / 3
    peaks = np.flatnonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:])) + 1
    peaks = peaks[half[peaks]]
    sigma = -np.polyfit(t[peaks], np.log(x[peaks]), 1)[0]
    assert math.log(50) / sigma / (2 * math.pi) == pytest.approx(m.settling_time, rel=0.01)


def test_rig_analysis_states_the_damping_at_the_recommended_gain(tmp_path):
    from importlib.resources import files

    from vibstab.rig.analysis import analyse, to_text
    from vibstab.rig.rigfile import load_rig

    text = (files("vibstab") / "data" / "section5_rig.toml").read_text()
    measured = analyse(load_rig(None))
    assert measured.damping_ratio is None and "needs a model" in to_text(measured)
    model = tmp_path / "rig.toml"
    model.write_text(text.replace('type = "measured"', 'type = "lowpass"')
                     .replace('file = "power_amp.csv"', "corner_hz = 3000.0"))
    a = analyse(load_rig(str(model)))
    poles = vs.closed_loop_poles(a.loop, a.recommended_gain).poles
    zetas = [-p.real / abs(p) for p in poles]
    assert min(abs(z - a.damping_ratio) for z in zetas) < 1e-9
    assert a.mode_frequency_hz > 0 and a.settling_time_s > 0
    assert f"closed-loop damping {a.damping_ratio:.4g}" in to_text(a)
    assert a.to_dict()["damping_ratio"] == a.damping_ratio
