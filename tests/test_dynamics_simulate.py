"""Time responses (issue 9, item 3): exact solutions, convergence, growth rates vs poles."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

import vibstab as vs
from vibstab.dynamics import _stepper
from vibstab.dynamics._realise import realise
from vibstab.errors import ParameterError


@pytest.mark.parametrize("kind", ["impulse", "step", "initial"])
def test_ideal_velocity_feedback_closed_form(kind):
    # x'' + 2 (zeta + g) x' + x = f_p: a damped oscillator, in closed form
    zeta, g = 0.05, 0.1
    sim = vs.simulate(vs.make_loop("velocity", zeta), g, input=kind, duration=5.0)
    t = sim.time * 2 * math.pi
    z = zeta + g
    wd = math.sqrt(1 - z * z)
    e = np.exp(-z * t)
    if kind == "impulse":
        x = e * np.sin(wd * t) / wd
    elif kind == "step":
        x = 1 - e * (np.cos(wd * t) + z / wd * np.sin(wd * t))
    else:
        x = e * (np.cos(wd * t) + z / wd * np.sin(wd * t))
    np.testing.assert_allclose(sim.displacement, x, atol=1e-12)
    np.testing.assert_allclose(sim.control_force, 2 * g * sim.velocity, atol=1e-12)
    np.testing.assert_allclose(sim.acceleration,
                               (kind == "step") - sim.displacement - 2 * z * sim.velocity,
                               atol=1e-12)


@pytest.mark.parametrize("kind", ["impulse", "step"])
def test_filtered_rational_loop_against_scipy(kind):
    # X / F_p = D_chain / (D_plant D_chain + g N) from the polynomial coefficients
    loop = vs.make_loop("acceleration", 0.05, highpass=2, alpha=10.0, lowpass=(8.0,))
    g = 0.5 * vs.stability_limits(loop).max_gain
    num, den = loop.tf()
    chain_den = np.real(np.poly(np.concatenate([b.poles() for b in loop.chain])))
    sys = signal.lti(chain_den, np.polyadd(den, g * num))
    sim = vs.simulate(loop, g, input=kind, duration=8.0)
    t = sim.time * 2 * math.pi
    _, x = (signal.impulse if kind == "impulse" else signal.step)(sys, T=t)
    np.testing.assert_allclose(sim.displacement, x, atol=1e-8 * np.max(np.abs(x)))


def test_tiny_delay_converges_to_rational():
    base = dict(feedback="velocity", zeta=0.05, highpass=2, alpha=10.0)
    ref = vs.simulate(vs.make_loop(**base), 2.0, input="impulse", duration=10.0)
    errs = []
    for tau in (1e-3, 1e-4):
        sim = vs.simulate(vs.make_loop(**base, delay=tau), 2.0, input="impulse", duration=10.0)
        np.testing.assert_allclose(sim.time, ref.time, atol=1e-12)
        errs.append(np.max(np.abs(sim.displacement - ref.displacement)))
    # the effect of a delay is first order in tau
    assert errs[1] < 0.15 * errs[0]
    assert errs[1] < 2e-3 * np.max(np.abs(ref.displacement))


def _prony(sim: vs.Simulation, start: float) -> complex:
    """Dominant pole ``p`` fitted from the tail: y[k+1] = a1 y[k] + a2 y[k-1]."""
    keep = sim.time >= start
    y = sim.displacement[keep]
    y = y / np.max(np.abs(y))
    A = np.column_stack([y[1:-1], y[:-2]])
    a1, a2 = np.linalg.lstsq(A, y[2:], rcond=None)[0]
    z = np.roots([1.0, -a1, -a2])
    z = z[np.argmax(z.imag)]
    dt = 2 * math.pi * (sim.time[1] - sim.time[0])
    return complex(np.log(z) / dt)


GROWTH_CASES = [
    (vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0, delay=0.05), 1.05, 40.0),
    (vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0, delay=0.05), 1.3, 20.0),
    (vs.make_loop("displacement", 0.02, delay=0.1), 0.5, 40.0),
    (vs.make_loop("displacement", 0.02, delay=0.1), 1.1, 60.0),
    # neutral type, just above the crossing gain and below g M = 1
    (vs.make_loop("acceleration", 0.05, highpass=2, alpha=10.0, delay=0.05), 1.005, 100.0),
    (vs.make_loop("acceleration", 0.05, highpass=2, alpha=10.0, lowpass=(5.0,),
                  delay=0.05), 0.8, 40.0),
]


@pytest.mark.parametrize(("loop", "fraction", "periods"), GROWTH_CASES,
                         ids=lambda x: x.describe() if isinstance(x, vs.Loop) else str(x))
def test_fitted_growth_rate_and_frequency_match_rightmost_pole(loop, fraction, periods):
    lim = vs.stability_limits(loop)
    g = fraction * lim.max_gain
    p = vs.closed_loop_poles(loop, g, limits=lim).poles[0]
    sim = vs.simulate(loop, g, input="impulse", duration=periods)
    fit = _prony(sim, 0.5 * periods)
    assert abs(fit.real - p.real) <= 0.01 * abs(p.real)
    assert abs(fit.imag - p.imag) <= 0.01 * abs(p.imag)
    assert sim.method == "method of steps"
    # at least 50 samples per period of the rightmost mode
    assert (sim.time[1] - sim.time[0]) * p.imag <= 1 / 50 + 1e-12


def test_neutral_growth_follows_the_neutral_abscissa():
    # above g M = 1 every root of the chain grows at about ln(g M) / (2 pi tau)
    loop = vs.make_loop("acceleration", 0.05, highpass=1, alpha=30.0, delay=0.02)
    g = 1.02 / vs.stability_limits(loop).high_frequency_magnitude
    r = vs.closed_loop_poles(loop, g)
    sim = vs.simulate(loop, g, duration=10.0)
    t = sim.time * 2 * math.pi
    windows = np.array_split(np.arange(t.size), 20)[10:]
    slope = np.polyfit([t[w].mean() for w in windows],
                       [np.log(np.max(np.abs(sim.displacement[w]))) for w in windows], 1)[0]
    assert r.neutral_abscissa == pytest.approx(math.log(1.02) / (2 * math.pi * 0.02))
    assert r.neutral_abscissa <= slope <= r.poles[0].real * 1.05


def test_chunked_and_stepwise_executors_agree():
    loop = vs.make_loop("acceleration", 0.05, highpass=1, alpha=30.0, delay=0.02)
    r = realise(loop)
    sm = _stepper.delay_map(r, 0.9, 3)
    rng = np.random.default_rng(1)
    nu = rng.standard_normal(2000)
    s0 = np.zeros(sm.size)
    s0[0] = 1.0
    out = np.empty((4, 2000 // 7 + 1))
    first = _stepper.run(sm, 2000, 7, nu, 1.0, s0)
    out[:, 0] = first[:, 0]
    s = sm.M @ s0 + sm.E @ np.array([nu[0], 1.0])
    _stepper._run_sparse(sm, 2000, 7, nu, s, out)
    np.testing.assert_allclose(first, out, rtol=1e-9, atol=1e-12)


def test_noise_is_seeded_and_band_limited():
    loop = vs.make_loop("velocity", 0.05, highpass=1, alpha=10.0, delay=0.01)
    a = vs.simulate(loop, 1.0, input="noise", duration=20.0, seed=3)
    b = vs.simulate(loop, 1.0, input="noise", duration=20.0, seed=3)
    c = vs.simulate(loop, 1.0, input="noise", duration=20.0, seed=4)
    np.testing.assert_array_equal(a.displacement, b.displacement)
    assert not np.array_equal(a.displacement, c.displacement)
    assert a.band is not None and a.band > 1.0 and a.seed == 3
    # the primary force, recovered from the equation of motion, is held white noise
    zeta = loop.plant.zeta
    fp = a.acceleration + a.displacement + 2 * zeta * a.velocity + a.control_force
    hold = round(math.pi / (a.band * 2 * math.pi * a.step))
    per_sample = hold // a.stride
    assert per_sample >= 2
    runs = fp[: (fp.size // per_sample) * per_sample].reshape(-1, per_sample)
    np.testing.assert_allclose(runs, np.repeat(runs[:, :1], per_sample, axis=1), atol=1e-9)
    assert 0.8 < np.std(runs[:, 0]) < 1.2


def test_physical_impulse_in_si():
    # 1 N s on 2.9 kg with ideal velocity feedback of 20 N s/m: decay (c + g)/(2 m)
    m, k, c, g_si = 2.9, 4800.0, 36.0, 20.0
    rig = vs.make_physical_loop("velocity", m, k, c)
    sim = vs.simulate(rig, rig.gain_from_si(g_si), input="impulse", duration_s=0.5)
    t = sim.time_s
    s = (c + g_si) / (2 * m)
    wd = math.sqrt(k / m - s * s)
    x = np.exp(-s * t) * np.sin(wd * t) / (m * wd)
    si = sim.si()
    np.testing.assert_allclose(si["displacement"], x, atol=1e-10 * np.max(np.abs(x)))
    np.testing.assert_allclose(si["control_force"], g_si * si["velocity"], atol=1e-9)
    d = sim.to_dict()
    assert "time_s" in d and "time" not in d and d["gain_si"] == pytest.approx(g_si)


def test_to_dict_keys_and_plot():
    sim = vs.simulate(vs.make_loop("velocity", 0.05, highpass=1, alpha=10.0), 1.0,
                      duration=3.0)
    d = sim.to_dict()
    assert list(d)[:3] == ["gain", "input", "time"]
    for key in ("displacement", "velocity", "acceleration", "control_force"):
        assert len(d[key]) == len(d["time"])
    sim.plot()


def test_bad_input():
    loop = vs.make_loop("velocity", 0.05, highpass=1, alpha=10.0, delay=0.01)
    with pytest.raises(ParameterError) as exc:
        vs.simulate(loop, 1.0, input="kick")
    assert exc.value.name == "input"
    with pytest.raises(ParameterError) as exc:
        vs.simulate(loop, 1.0, duration=1e7)
    assert exc.value.name == "duration"
    with pytest.raises(ParameterError) as exc:
        vs.simulate(loop, 1.0, duration=-1.0)
    assert exc.value.name == "duration"


def test_work_bound_instead_of_a_hang():
    # a huge gain puts fast unstable modes in view: the run would take hours
    loop = vs.make_loop("velocity", 0.05, delay=0.01)
    with pytest.raises(ParameterError) as exc:
        vs.simulate(loop, 1e15)
    assert exc.value.name == "duration" and "too much work" in str(exc.value)
