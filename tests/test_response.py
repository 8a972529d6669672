"""Mean-square response and H2 norm against closed forms and mpmath."""

import math

import mpmath
import numpy as np
import pytest

import vibstab as vs
from vibstab.errors import ModelError, ParameterError
from vibstab.response import closed_loop_tf, h2_mean_square, mean_square, mean_square_ratio

ZETA = 0.05
INF_BAND = (1e-12, math.inf)


def _km(feedback, g):
    """Effective (K, M, zeta_eff) of the ideal loops (Eqs 3a-3c), gains in the paper's units."""
    if feedback == "acceleration":
        return 1.0 + g, 1.0, ZETA
    if feedback == "displacement":
        return 1.0, 1.0 + g, ZETA
    return 1.0, 1.0, ZETA * (1.0 + g / ZETA)


def _log_closed_form(K, M, zeta_eff):
    """int_0^inf |j2z W / (K - M W^2 + j 2 z_eff W)|^2 dW / W, derived in the module notes.

    With u = W^2 the integral is 2 zeta^2 int du / (M^2 u^2 + (4 z_eff^2 - 2KM) u + K^2)
    = zeta^2 / (z_eff r) (pi/2 + atan((KM - 2 z_eff^2) / (2 z_eff r))), r = sqrt(KM - z_eff^2):
    it depends on K M only, so acceleration and displacement feedback agree.
    """
    r = math.sqrt(K * M - zeta_eff**2)
    at = math.atan((K * M - 2 * zeta_eff**2) / (2 * zeta_eff * r))
    return ZETA**2 / (zeta_eff * r) * (math.pi / 2 + at)


def test_plant_h2_is_pi_zeta():
    # int_0^inf |2 zeta W|^2 / ((1-W^2)^2 + 4 zeta^2 W^2) dW = pi zeta (b1^2/(2 a1 a2) * pi)
    for z in (0.001, 0.05, 0.7, 3.0):
        r = h2_mean_square(vs.make_loop("velocity", z), 0.0)
        assert r.controlled == pytest.approx(math.pi * z, rel=1e-10)
        assert r.ratio == pytest.approx(1.0, rel=1e-10)


@pytest.mark.parametrize("feedback", ["acceleration", "velocity", "displacement"])
@pytest.mark.parametrize("g", [0.3, 10.0])
def test_white_noise_ideal_closed_forms(feedback, g):
    # pi zeta / M for the mobility j2zW/(K - M W^2 + j2 z_eff W) scaled: ratio 1/M, 1/(1+g/c), 1
    ref = {"acceleration": 1 / (1 + g), "velocity": 1 / (1 + g / ZETA), "displacement": 1.0}
    loop = vs.make_loop(feedback, ZETA)
    assert h2_mean_square(loop, g).ratio == pytest.approx(ref[feedback], rel=1e-10)
    assert mean_square(loop, g, INF_BAND).ratio == pytest.approx(ref[feedback], rel=1e-9)


@pytest.mark.parametrize("feedback", ["acceleration", "velocity", "displacement"])
def test_log_weighted_infinite_band_closed_form(feedback):
    g = 10.0 if feedback != "velocity" else 0.5
    K, M, ze = _km(feedback, g)
    ref = _log_closed_form(K, M, ze) / _log_closed_form(1.0, 1.0, ZETA)
    r = mean_square(vs.make_loop(feedback, ZETA), g, INF_BAND, weighting="log")
    assert r.ratio == pytest.approx(ref, rel=1e-9)


def test_finite_band_against_mpmath():
    loop = vs.make_loop("displacement", ZETA, highpass=3, alpha=10.0)
    g = 0.999 * vs.stability_limits(loop).max_gain
    W0 = vs.stability_limits(loop).critical_frequency

    def t2(w):
        p = 1j * w
        hp = (10 * p / (1 + 10 * p)) ** 3
        D = 1 + 2 * ZETA * p + p * p
        return abs(2 * ZETA * p / D / (1 + g * hp / D)) ** 2

    def g2(w):
        return abs(2 * ZETA * 1j * w / (1 - w * w + 2j * ZETA * w)) ** 2

    mpmath.mp.dps = 30
    # the closed-loop peak at W0 has a half-width of about 1e-5: break the interval there
    near = [W0 + s * d for d in (1e-6, 1e-5, 1e-4, 1e-3, 1e-2) for s in (-1, 1)]
    pts = sorted([0.01, W0, 0.9, 1.0, 1.1, 3.0, 100.0, *near])
    ref = mpmath.quad(t2, pts) / mpmath.quad(g2, [0.01, 0.9, 1.0, 1.1, 100.0])
    r = mean_square(loop, g, (0.01, 100.0))
    assert r.ratio == pytest.approx(float(ref), rel=1e-8)
    assert r.accuracy < 1e-8


def test_acceleration_equals_displacement_only_with_log_weighting():
    # |T_acc(W)| = |T_disp(1/W)| and dW/W is invariant under W -> 1/W on [0.01, 100]
    acc, disp = vs.make_loop("acceleration", ZETA), vs.make_loop("displacement", ZETA)
    a = mean_square(acc, 10.0, (0.01, 100.0), weighting="log").ratio
    d = mean_square(disp, 10.0, (0.01, 100.0), weighting="log").ratio
    assert a == pytest.approx(d, rel=1e-12)
    a = mean_square(acc, 10.0, (0.01, 100.0)).ratio
    d = mean_square(disp, 10.0, (0.01, 100.0)).ratio
    assert d / a > 10.0


@pytest.mark.parametrize(
    ("feedback", "n"), [("acceleration", 1), ("velocity", 2), ("displacement", 3)]
)
@pytest.mark.parametrize("alpha", [10.0, 1000.0])
def test_quadrature_converges_to_h2(feedback, n, alpha):
    loop = vs.make_loop(feedback, ZETA, highpass=n, alpha=alpha)
    g = 0.999 * vs.stability_limits(loop).max_gain
    q = mean_square(loop, g, (1e-9, math.inf))
    h = h2_mean_square(loop, g)
    assert q.ratio == pytest.approx(h.ratio, rel=1e-8)
    assert q.closed_loop_stable and h.closed_loop_stable


def test_h2_none_when_unstable_and_errors():
    loop = vs.make_loop("velocity", ZETA, highpass=2, alpha=10.0)
    g = 1.01 * vs.stability_limits(loop).max_gain
    assert h2_mean_square(loop, g) is None
    assert mean_square(loop, g).closed_loop_stable is False
    delayed = vs.make_loop("velocity", ZETA, delay=0.1)
    with pytest.raises(ModelError):
        h2_mean_square(delayed, 0.5)
    with pytest.raises(ParameterError):
        mean_square(delayed, 0.5, (0.01, math.inf))
    with pytest.raises(ParameterError):
        mean_square(loop, 1.0, weighting="white")
    with pytest.raises(ParameterError):
        mean_square(loop, 1.0, (1.0, 0.5))


def test_delay_loop_stable_flag_and_mpmath():
    loop = vs.make_loop("acceleration", ZETA, delay=0.1)
    lim = vs.stability_limits(loop)
    g = 0.9 * lim.max_gain
    r = mean_square(loop, g, (0.01, 20.0))
    assert r.closed_loop_stable is True

    def t2(w):
        p = 1j * w
        D = 1 + 2 * ZETA * p + p * p
        L = -(w**2) / D * mpmath.exp(-2j * mpmath.pi * 0.1 * w)
        return abs(2 * ZETA * p / D / (1 + g * L)) ** 2

    mpmath.mp.dps = 20
    pts = [0.01, 0.5, 1.0, 1.5] + [float(k) for k in range(2, 21)]
    ctl = mpmath.quad(t2, pts)
    assert r.controlled == pytest.approx(float(ctl), rel=1e-8)


def test_closed_loop_tf_and_ratio_array():
    loop = vs.make_loop("acceleration", ZETA)
    num, den = closed_loop_tf(loop, 2.0)
    np.testing.assert_allclose(num, [2 * ZETA, 0.0])
    np.testing.assert_allclose(den, [3.0, 2 * ZETA, 1.0])
    out = mean_square_ratio(loop, [0.0, 1.0], INF_BAND)
    np.testing.assert_allclose(out, [1.0, 0.5], rtol=1e-9)
