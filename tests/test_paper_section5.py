"""The canonical Section 5 model against hand-built loops, closed-loop poles and the
shipped rig files (issue 12)."""

import math

import numpy as np
import pytest

import vibstab as vs
from vibstab.paper import figures as F
from vibstab.paper import section5 as s5
from vibstab.rig import analyse, load_rig
from vibstab.rig.rigfile import data_dir

M, K, C = 2.9, 4800.0, 36.0
FN = math.sqrt(K / M) / (2 * math.pi)
ZETA = C / (2 * math.sqrt(K * M))


def _hand_loop(n_integrators, corners_hz):
    """L0(p) = s prod(a) p^(2 + m - n) / ((p^2 + 2 zeta p + 1) prod(1 + a p)), m corners.

    Acceleration p^2 through m first-order high-passes a p/(1 + a p), n of them the
    high-pass parts of leaky integrators whose 1/p each removes one power of p.
    """
    den = np.poly1d([1.0, 2 * ZETA, 1.0])
    for fc in corners_hz:
        den = den * np.poly1d([FN / fc, 1.0])
    gain = math.prod(FN / fc for fc in corners_hz)
    num = np.poly1d([gain] + [0.0] * (2 + len(corners_hz) - n_integrators))
    # s: the scale of vibstab's normalised gains (g/m, g/c_crit = 2 p ..., g/k)
    scale = {0: 1.0, 1: 2.0, 2: 1.0}[n_integrators]
    return scale * num, den


def test_every_value_is_marked():
    for v in s5.MODEL:
        assert v.source in ("paper", "assumed") and len(v.why) > 10
    assert s5.POWER_AMP_HIGHPASS_HZ.source == "assumed"
    assert s5.INTEGRATOR_CORNER.source == "assumed"
    assert s5.MASS_KG.source == "paper" and s5.CUTOFFS_HZ["fig9b"].value == 10.0


@pytest.mark.parametrize(("fb", "cut"), [("acceleration", 0.2), ("velocity", 1.0),
                                         ("velocity", 10.0), ("displacement", 1.0)])
def test_rig_loop_and_its_limit_by_poles(fb, cut):
    n = ("acceleration", "velocity", "displacement").index(fb)
    loop = s5.rig_loop(fb, cut)
    num, den = _hand_loop(n, [cut] * (n + 1) + [0.3])
    W = np.geomspace(0.01, 100.0, 37)
    np.testing.assert_allclose(loop.l0(W), num(1j * W) / den(1j * W), rtol=1e-11)
    g = vs.stability_limits(loop).max_gain
    for f, stable in ((0.999, True), (1.001, False)):
        poles = np.roots((den + f * g * num).coeffs)
        assert bool(np.all(poles.real < 0)) is stable


def test_sensitivity_rows_and_parameters():
    rows = s5.sensitivity(power_amp_corners=(None, 2.0), integrator_choices=(None, 0.1))
    assert len(rows) == 2 + 3 * 4
    r = next(r for r in rows if r.figures == "fig8c, fig9b" and r.power_amp_hz is None
             and r.integrator_hz == 0.1)
    num, den = _hand_loop(1, [10.0, 0.1])
    poles = np.roots((den + 1.001 * r.max_gain * num).coeffs)
    assert np.any(poles.real > 0)
    assert r.max_gain_si == pytest.approx(r.max_gain * 2 * math.sqrt(K * M), rel=1e-12)
    # figure parameter lists name only what the loop contains
    p8a = next(f for f in F.fig8() if f.id == "fig8a").parameters
    assert "integrator_corner_hz" not in p8a and p8a["power_amp_highpass_hz"] == 0.3
    assert next(f for f in F.fig8() if f.id == "fig8d").parameters["integrator_corner_hz"] == 1.0


@pytest.mark.parametrize(("name", "cut"), [("section5_rig.toml", 1.0),
                                           ("section5_rig_10hz.toml", 10.0)])
def test_shipped_rig_files_are_the_model(name, cut):
    rig = load_rig(data_dir() / name)
    assert (rig.mass_kg, rig.stiffness_n_per_m, rig.damping_ns_per_m) == (M, K, C)
    kinds = [(e.type, e.corner_hz) for e in rig.chain]
    assert kinds == [("highpass", cut), ("integrator", cut), ("measured", None)]
    model = vs.stability_limits(s5.rig_loop("velocity", cut)).max_gain_si
    # the deliberate difference: a measured (synthetic, noisy) power amplifier
    assert analyse(rig).max_gain_si == pytest.approx(model, rel=0.03)
