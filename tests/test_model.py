"""The model: plant, blocks, loops against the paper's equations (issue 2).

References: Eqs 1, 2, 3a-3c, 4a-4c, 5a, 7, 9 and 11 of the paper, typed in here;
python-control and scipy.signal for the interop.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
import scipy.signal

import vibstab as vs

W = np.concatenate([np.geomspace(1e-3, 1e3, 97), [0.0, 1.0]])
ZETAS = [1e-3, 0.05, 0.7, 1.0, 3.0]


def D(W, zeta):
    return 1.0 - W**2 + 2j * zeta * W


# --- plant -----------------------------------------------------------------------------------


def test_plant_physical_derived_quantities():
    m, k, c = 2.9, 4800.0, 36.0
    p = vs.Plant.physical(m, k, c)
    assert p.omega_n == pytest.approx(math.sqrt(k / m), rel=1e-15)
    assert p.natural_frequency_hz == pytest.approx(math.sqrt(k / m) / (2 * math.pi), rel=1e-15)
    assert p.c_crit == pytest.approx(2 * math.sqrt(k * m), rel=1e-15)
    assert p.zeta == pytest.approx(c / (2 * math.sqrt(k * m)), rel=1e-15)
    assert p.is_physical and not vs.Plant(0.1).is_physical
    with pytest.raises(vs.ParameterError, match="physical"):
        _ = vs.Plant(0.1).omega_n


@pytest.mark.parametrize("zeta", ZETAS)
def test_plant_poles_are_the_roots_of_the_characteristic_polynomial(zeta):
    got = np.sort_complex(vs.Plant(zeta).poles())
    ref = np.sort_complex(np.roots([1.0, 2.0 * zeta, 1.0]).astype(complex))
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("zeta", ZETAS)
def test_mobility_is_eq2_and_its_relatives(zeta):
    p = vs.Plant(zeta)
    np.testing.assert_allclose(p.mobility(W), 2j * zeta * W / D(W, zeta), rtol=1e-15, atol=0)
    np.testing.assert_allclose(p.receptance(W), 1.0 / D(W, zeta), rtol=1e-15, atol=0)
    np.testing.assert_allclose(p.accelerance(W), -(W**2) / D(W, zeta), rtol=1e-15, atol=0)
    # mobility = 2 zeta j Omega x receptance (c Xdot / F with c = 2 zeta sqrt(k m))
    np.testing.assert_allclose(p.mobility(W), 2j * zeta * W * p.receptance(W), rtol=1e-15)


@pytest.mark.parametrize(("bad", "why"), [(0.0, "imaginary axis"), (-0.1, "unstable")])
def test_zeta_not_positive_is_rejected_saying_why(bad, why):
    with pytest.raises(vs.ParameterError) as exc:
        vs.Plant(bad)
    msg = str(exc.value)
    assert "zeta" in msg and "> 0" in msg
    assert "Nyquist" in msg and why in msg


@pytest.mark.parametrize("bad", [math.inf, math.nan, 1e30, 1e-10])
def test_zeta_outside_its_domain_names_the_range(bad):
    with pytest.raises(vs.ParameterError, match=r"zeta must be a number in \[1e-09, 1000\]"):
        vs.Plant(bad)


def test_physical_plant_needs_all_three():
    with pytest.raises(vs.ParameterError):
        vs.Plant(0.1, mass_kg=1.0)
    with pytest.raises(vs.ParameterError, match="mass_kg"):
        vs.Plant.physical(0.0, 1.0, 1.0)


# --- ideal loops: Eqs 3a-3c and 4a-4c ------------------------------------------------------


@pytest.mark.parametrize("zeta", [0.01, 0.05, 0.5])
@pytest.mark.parametrize("g", [0.3, 10.0])
def test_closed_loop_mobility_of_ideal_loops_is_eq3(zeta, g):
    """Eqs 3a-3c with the paper's gains g/m, g/c and g/k; the engine's velocity gain is
    g/c_crit = zeta g/c."""
    plant = vs.Plant(zeta)
    eq3 = {
        "acceleration": (g, 2j * zeta * W / (1 - (1 + g) * W**2 + 2j * zeta * W)),  # 3a
        "velocity": (zeta * g, 2j * zeta * W / (1 - W**2 + 2j * zeta * W * (1 + g))),  # 3b
        "displacement": (g, 2j * zeta * W / ((1 + g) - W**2 + 2j * zeta * W)),  # 3c
    }
    for feedback, (gain, ref) in eq3.items():
        got = vs.Loop(plant, feedback).closed_loop_mobility(W, gain)
        np.testing.assert_allclose(got, ref, rtol=1e-13, atol=1e-300)


@pytest.mark.parametrize("zeta", [0.01, 0.05, 0.5])
def test_open_loop_of_ideal_loops_is_eq4(zeta):
    g = 2.0
    plant = vs.Plant(zeta)
    g_over_c = g / zeta  # Eq. 4b is written with g/c; the engine's gain is g/c_crit
    eq4 = {
        "acceleration": (g, g * (-(W**2)) / D(W, zeta)),  # 4a
        "velocity": (g, 2 * zeta * g_over_c * 1j * W / D(W, zeta)),  # 4b
        "displacement": (g, g / D(W, zeta)),  # 4c
    }
    for feedback, (gain, ref) in eq4.items():
        loop = vs.Loop(plant, feedback)
        np.testing.assert_allclose(loop.open_loop(W, gain), ref, rtol=1e-13, atol=0)
        assert loop.ideal() == loop
        assert loop.gain_unit == {"acceleration": "g/m", "velocity": "g/c_crit",
                                  "displacement": "g/k"}[feedback]


def test_eq1_closed_loop_is_g_over_1_plus_gh():
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=3.0, lowpass=(20.0,), delay=0.01)
    g = 1.7
    ref = loop.plant.mobility(W) / (1.0 + loop.open_loop(W, g))
    np.testing.assert_allclose(loop.closed_loop_mobility(W, g), ref, rtol=1e-15)


def test_open_loops_with_filters_are_eqs_5a_7_9_11():
    z, a, tau = 0.05, 2.0, 0.1
    hp = 1j * a * W / (1 + 1j * a * W)
    ref = {
        ("acceleration", 1): -(W**2) / D(W, z) * hp,  # 5a
        ("velocity", 2): 2j * W / D(W, z) * hp**2,  # 7 (g/c_crit)
        ("displacement", 3): 1 / D(W, z) * hp**3,  # 9
    }
    for (fb, n), r in ref.items():
        np.testing.assert_allclose(vs.make_loop(fb, z, highpass=n, alpha=a).l0(W), r, rtol=1e-13)
    eq11 = -(W**2) / D(W, z) * np.exp(-2j * math.pi * W * tau)
    np.testing.assert_allclose(vs.make_loop("acceleration", z, delay=tau).l0(W), eq11, rtol=1e-13)
    # Eq. 5b: real and imaginary parts as printed
    den = ((1 - W**2) ** 2 + (2 * z * W) ** 2) * (1 + a**2 * W**2)
    re = -a * W**4 * (2 * z + a * (1 - W**2)) / den
    im = a * W**3 * (2 * a * z * W**2 + W**2 - 1) / den
    np.testing.assert_allclose(vs.make_loop("acceleration", z, highpass=1, alpha=a).l0(W),
                               re + 1j * im, rtol=1e-12, atol=1e-300)


def test_leaky_integrator_turns_acceleration_into_velocity():
    """The paper's (alpha/omega_n)/(1 + j alpha Omega) = high-pass x 1/(j omega)."""
    plant = vs.Plant(0.05)
    a = 30.0
    loop = vs.Loop.from_sensor(plant, "acceleration", [vs.LeakyIntegrator(a)])
    assert loop.feedback == "velocity" and loop.sensor == "acceleration"
    integ = (a / 1.0) / (1 + 1j * a * W)  # omega_n = 1 in normalised units
    ideal_int = 1 / (1j * W[W > 0])
    np.testing.assert_allclose((integ[W > 0] / ideal_int), 1j * a * W[W > 0] /
                               (1 + 1j * a * W[W > 0]), rtol=1e-14)
    np.testing.assert_allclose(loop.l0(W), vs.make_loop("velocity", 0.05, highpass=1,
                                                        alpha=a).l0(W), rtol=1e-15)
    two = vs.Loop.from_sensor(plant, "acceleration", [vs.LeakyIntegrator(a)] * 2)
    assert two.feedback == "displacement"
    with pytest.raises(vs.ModelError):
        vs.Loop.from_sensor(plant, "velocity", [vs.LeakyIntegrator(a)] * 2)


def test_blocks_from_si():
    fn = 6.5
    assert vs.HighPass.from_corner_hz(0.65, fn).alpha == pytest.approx(10.0, rel=1e-15)
    assert vs.LowPass.from_corner_hz(650.0, fn).beta == pytest.approx(100.0, rel=1e-15)
    assert vs.Delay.from_seconds(1e-3, fn).tau == pytest.approx(6.5e-3, rel=1e-15)
    np.testing.assert_allclose(vs.Delay(0.1).response(W), np.exp(-0.2j * math.pi * W), rtol=1e-15)
    np.testing.assert_allclose(vs.LowPass(5.0).response(W), 5.0 / (1j * W + 5.0), rtol=1e-15)


# --- rational blocks --------------------------------------------------------------------------


NUM, DEN = [1.0, 3.0], [1.0, 4.0, 5.0]


def test_rational_from_lti_python_control_and_scipy():
    ref = np.polyval(NUM, 1j * W) / np.polyval(DEN, 1j * W)
    for system in (control.tf(NUM, DEN), scipy.signal.lti(NUM, DEN),
                   scipy.signal.TransferFunction(NUM, DEN)):
        block = vs.Rational.from_lti(system)
        np.testing.assert_allclose(block.response(W), ref, rtol=1e-14)
    zpk = scipy.signal.ZerosPolesGain([-3.0], [-2 + 1j, -2 - 1j], 1.0)
    np.testing.assert_allclose(vs.Rational.from_lti(zpk).response(W), ref, rtol=1e-13)


def test_rational_from_lti_in_physical_s():
    fn = 2.0
    wn = 2 * math.pi * fn
    sys_s = control.tf([1.0, 3.0 * wn], [1.0, 4.0 * wn, 5.0 * wn**2])  # H(s) = H_p(s/wn) / wn
    block = vs.Rational.from_lti(sys_s, natural_frequency_hz=fn)
    ref = sys_s(1j * wn * W[W > 0])
    np.testing.assert_allclose(block.response(W[W > 0]), ref, rtol=1e-13)
    same = vs.Rational.from_s([1.0, 3.0 * wn], [1.0, 4.0 * wn, 5.0 * wn**2], fn)
    np.testing.assert_allclose(same.response(W), block.response(W), rtol=1e-14)


def test_rational_rejects_rhp_and_marginal_poles_clearly():
    with pytest.raises(vs.ModelError, match=r"Re >= 0.*Nyquist"):
        vs.Rational([1.0], [1.0, -1.0])
    with pytest.raises(vs.ModelError, match="Re >= 0"):
        vs.Rational([1.0], [1.0, 0.0, 4.0])  # poles at +-2j
    with pytest.raises(vs.ModelError, match="improper"):
        vs.Rational([1.0, 0.0, 0.0], [1.0, 1.0])
    with pytest.raises(vs.ModelError):
        vs.Rational.from_lti(control.tf([1.0], [1.0, -2.0]))
    with pytest.raises(vs.ModelError, match="continuous"):
        vs.Rational.from_lti(control.tf([1.0], [1.0, 0.5], 0.1))
    with pytest.raises(vs.ParameterError):
        vs.Rational.from_lti("not a system")


def test_rational_block_in_a_loop_and_export():
    loop = vs.Loop(vs.Plant(0.05), "velocity", (vs.Rational(NUM, DEN), vs.HighPass(5.0)))
    ref = 2j * W / D(W, 0.05) * np.polyval(NUM, 1j * W) / np.polyval(DEN, 1j * W) * (
        5j * W / (1 + 5j * W))
    np.testing.assert_allclose(loop.l0(W), ref, rtol=1e-13)
    np.testing.assert_allclose(loop.to_control()(1j * W), ref, rtol=1e-12)
    z, p, k = loop.zpk()
    assert z.size == 3 and p.size == 5 and k == pytest.approx(2.0, rel=1e-15)
