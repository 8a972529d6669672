"""The vectorised engine against the scalar exact engine and closed forms.

These are the NumPy path's checks (``test_map_kernels.py`` holds the compiled kernels to
it): every map here runs on NumPy, whatever other tests have imported.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

import vibstab as vs
from vibstab.maps import ChainStructure, stability_map
from vibstab.maps._chain import Params, logmag, phase_offset
from vibstab.maps._solve import u_polynomial
from vibstab.maps.engine import BACKEND_ENV


@pytest.fixture(autouse=True)
def _numpy_backend(monkeypatch):
    # "auto" would pick numba once any test has imported it
    monkeypatch.setenv(BACKEND_ENV, "numpy")

QUANTITIES = ("acceleration", "velocity", "displacement")
RATIONAL = [(f, n, m) for f in QUANTITIES for n in range(5) for m in range(3)]
DELAY = [(f, n, m) for f in QUANTITIES for n in (0, 1, 2, 3) for m in (0, 1) if n + m < 4]


def _sample(rng, s: ChainStructure, n: int):
    """Hard cases included: zeta down to 1e-4, alpha up to 1e4 and distinct per filter."""
    zeta = 10 ** rng.uniform(-4, -0.2, n)
    zeta[:2] = (1e-4, 0.6)
    alphas = [10 ** rng.uniform(-0.5, 4, n) for _ in range(s.highpass)]
    if s.highpass:
        alphas[0][:2] = (1e4, 1e4)
    betas = [10 ** rng.uniform(0, 3, n) for _ in range(s.lowpass)]
    tau = 10 ** rng.uniform(-3, math.log10(0.3), n) if s.delay else None
    if tau is not None:
        tau[:2] = (1e-3, 0.3)
    return zeta, alphas, betas, tau


def _scalar(s, zeta, alphas, betas, tau, i):
    loop = vs.make_loop(
        s.feedback,
        float(zeta[i]),
        alphas=[float(a[i]) for a in alphas],
        lowpass=[float(b[i]) for b in betas],
        delay=float(tau[i]) if tau is not None else 0.0,
    )
    return vs.stability_limits(loop)


def _compare(s: ChainStructure, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    zeta, alphas, betas, tau = _sample(rng, s, n)
    r = stability_map(s, zeta, alphas, betas, tau)
    for i in range(n):
        lim = _scalar(s, zeta, alphas, betas, tau, i)
        assert lim.gain_checked_up_to is None
        assert bool(r.stable_for_all_gains[i]) == lim.stable_for_all_gains
        if lim.max_gain is None:
            assert r.max_gain[i] == math.inf and math.isnan(r.critical_frequency[i])
            continue
        assert r.max_gain[i] == pytest.approx(lim.max_gain, rel=1e-10, abs=0.0)
        if math.isinf(lim.critical_frequency):
            assert r.critical_frequency[i] == math.inf
        else:
            assert r.critical_frequency[i] == pytest.approx(lim.critical_frequency, rel=1e-10)


@pytest.mark.parametrize(("feedback", "n", "m"), RATIONAL)
def test_rational_equals_scalar_engine(feedback, n, m):
    s = ChainStructure(feedback, n, m)
    _compare(s, 12, seed=100 + 10 * n + m)


@pytest.mark.parametrize(("feedback", "n", "m"), DELAY)
def test_delay_equals_scalar_engine(feedback, n, m):
    s = ChainStructure(feedback, n, m, delay=True)
    _compare(s, 6, seed=200 + 10 * n + m)


def test_no_fallback_on_hard_sample():
    rng = np.random.default_rng(7)
    for f, n, m in [("acceleration", 2, 0), ("velocity", 3, 1), ("displacement", 4, 0)]:
        for delay in (False, True):
            s = ChainStructure(f, n, m, delay)
            r = stability_map(s, *_sample(rng, s, 2000))
            assert r.n_fallback == 0


def test_eq6a_closed_form():
    # Eq. (6a) is exact: g/m = 2 zeta alpha (1 + 2 zeta/alpha + 1/alpha^2)
    zeta = np.geomspace(1e-4, 0.5, 30)[:, None]
    alpha = np.geomspace(0.5, 1e4, 40)[None, :]
    r = stability_map(ChainStructure("acceleration", 1), zeta, [alpha])
    g = 2 * zeta * alpha * (1 + 2 * zeta / alpha + 1 / alpha**2)
    np.testing.assert_allclose(r.max_gain, g, rtol=1e-11)
    np.testing.assert_allclose(r.critical_frequency, 1 / np.sqrt(1 + 2 * zeta * alpha), rtol=1e-11)


def test_against_mpmath_delay_velocity():
    # independent: the crossing of phase = -pi solved in 50-digit arithmetic
    zeta, tau = 1e-4, 0.3
    r = stability_map(ChainStructure("velocity", 0, 0, True), zeta, (), (), tau)
    mpmath.mp.dps = 50
    z, t = mpmath.mpf(zeta), mpmath.mpf(tau)

    def ph(w):
        return mpmath.pi / 2 - mpmath.atan2(2 * z * w, 1 - w**2) - 2 * mpmath.pi * t * w

    w = mpmath.findroot(lambda w: ph(w) + mpmath.pi, r.critical_frequency.item())
    mag = 2 * w / mpmath.sqrt((1 - w**2) ** 2 + (2 * z * w) ** 2)
    assert r.max_gain.item() == pytest.approx(float(1 / mag), rel=1e-13)


def test_structural_facts():
    # the crossing polynomial's degree equals the number of real-axis crossings
    rng = np.random.default_rng(3)
    for f in QUANTITIES:
        for n in range(5):
            for m in range(3):
                s = ChainStructure(f, n, m)
                p = Params(rng.uniform(0.01, 0.5, 4), tuple(rng.uniform(1, 9, (n, 4))),
                           tuple(rng.uniform(1, 9, (m, 4))), np.zeros(4))
                assert len(u_polynomial(s, p)) - 1 == len(s.levels_rational())
    # Table 1: unconditionally stable cells
    assert ChainStructure("velocity", 1).odd_levels_rational() == ()
    assert ChainStructure("displacement", 2).odd_levels_rational() == ()
    assert ChainStructure("displacement", 3).odd_levels_rational() != ()


def test_phase_and_magnitude_match_loop():
    s = ChainStructure("velocity", 2, 1, True)
    p = Params(np.array([0.05]), (np.array([10.0]), np.array([3.0])), (np.array([40.0]),),
               np.array([0.01]))
    loop = vs.make_loop("velocity", 0.05, alphas=[10.0, 3.0], lowpass=[40.0], delay=0.01)
    w = np.geomspace(1e-3, 1e3, 50)
    l0 = loop.l0(w)
    np.testing.assert_allclose(np.exp(logmag(s, p, w)), np.abs(l0), rtol=1e-13)
    for level in (0.0, -np.pi, 3 * np.pi):  # phi(w) - level, for any multiple of pi
        np.testing.assert_allclose(np.exp(1j * (phase_offset(s, p, w, level) + level)),
                                   l0 / np.abs(l0), atol=1e-12)


def test_broadcasting_chunking_and_scalars():
    s = ChainStructure("velocity", 2)
    zeta = np.geomspace(1e-3, 0.1, 5)[:, None]
    alpha = np.geomspace(1, 1e3, 7)[None, :]
    big = stability_map(s, zeta, [alpha, alpha])
    small = stability_map(s, zeta, [alpha, alpha], chunk=3)
    assert big.max_gain.shape == (5, 7)
    np.testing.assert_array_equal(big.max_gain, small.max_gain)
    one = stability_map(s, 0.05, [10.0, 10.0])
    assert one.max_gain.shape == ()
    assert "fallback=0" in repr(one)


def test_stable_and_neutral_conventions():
    r = stability_map(ChainStructure("velocity", 1), 0.05, [10.0])
    assert r.max_gain.item() == math.inf and bool(r.stable_for_all_gains)
    # acceleration + delay, no low-pass: |L0| -> 1, g/m >= 1 unstable (neutral type)
    r = stability_map(ChainStructure("acceleration", 1, 0, True), 0.6, [0.3], (), 0.01)
    lim = vs.stability_limits(vs.make_loop("acceleration", 0.6, alphas=[0.3], delay=0.01))
    assert r.max_gain.item() == pytest.approx(lim.max_gain, rel=1e-12)
    assert r.critical_frequency.item() == lim.critical_frequency == math.inf


def test_scalar_fallback_is_counted(monkeypatch):
    from vibstab.maps import engine

    monkeypatch.setattr(engine, "MAX_DELAY_CROSSINGS", 0)
    r = stability_map(ChainStructure("velocity", 0, 0, True), [0.05, 0.01], (), (), [0.1, 0.2])
    assert r.n_fallback == 2
    lim = vs.stability_limits(vs.make_loop("velocity", 0.01, delay=0.2))
    assert r.max_gain[1] == pytest.approx(lim.max_gain, rel=1e-14)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"zeta": -1.0}, "zeta"),
        ({"zeta": 0.1, "alphas": [np.nan]}, "alpha_1"),
        ({"zeta": 0.1, "alphas": []}, "alphas"),
    ],
)
def test_bad_input(kwargs, name):
    kwargs.setdefault("alphas", [1.0])
    with pytest.raises(vs.ParameterError, match=name):
        stability_map(ChainStructure("velocity", 1), **kwargs)
    with pytest.raises(vs.ParameterError):
        ChainStructure("jerk")  # type: ignore[arg-type]


def test_bad_closed_form_estimate_is_recovered(monkeypatch):
    # a closed-form root that fails certification is re-solved by bracketing on the phase
    from vibstab.maps import engine

    s = ChainStructure("velocity", 2, 2)
    zeta, alphas, betas, _ = _sample(np.random.default_rng(11), s, 5)
    good = stability_map(s, zeta, alphas, betas)
    monkeypatch.setattr(engine, "rational_roots",
                        lambda s, p, c=None: [np.full(p.zeta.size, 1e3)] * len(s.levels_rational()))
    again = stability_map(s, zeta, alphas, betas)
    assert again.n_fallback == 0
    np.testing.assert_allclose(again.max_gain, good.max_gain, rtol=1e-12)
