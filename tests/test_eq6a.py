"""Eq. (6a) of the paper is exact for acceleration feedback with one high-pass filter."""

import numpy as np
import pytest

import vibstab as vs

ALPHAS = np.geomspace(1.5, 1e5, 12)
ZETAS = np.geomspace(1e-5, 0.9, 10)


@pytest.mark.parametrize("method", ["polynomial-roots", "bracketing"])
def test_eq6a_grid(method):
    worst = 0.0
    for a in ALPHAS:
        for z in ZETAS:
            lim = vs.stability_limits(
                vs.make_loop("acceleration", z, highpass=1, alpha=a), method=method
            )
            g, w = vs.eq6a(z, a)
            worst = max(worst, abs(lim.max_gain / g - 1), abs(lim.critical_frequency / w - 1))
            assert lim.stable_gain_intervals == ((0.0, lim.max_gain),)
    assert worst <= 1e-12


def test_eq6a_reported_as_exact_approximation():
    lim = vs.stability_limits(vs.make_loop("acceleration", 0.05, highpass=1, alpha=10.0))
    assert lim.approximation.exact
    assert lim.approximation.max_gain == pytest.approx(lim.max_gain, rel=1e-13)
