import numpy as np
import pytest

import vibstab as vs
from vibstab import plot


def test_grid_resolves_narrow_closed_loop_peak():
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0)
    g = 0.999 * vs.stability_limits(loop).max_gain
    W = plot.frequency_grid(loop, [g])
    assert np.all(np.diff(W) > 0)
    peak = np.max(np.abs(loop.closed_loop_mobility(W, g)))
    # exact peak: evaluate on a very fine local grid around the critical frequency
    wc = vs.stability_limits(loop).critical_frequency
    fine = np.linspace(0.9 * wc, 1.1 * wc, 400001)
    ref = np.max(np.abs(loop.closed_loop_mobility(fine, g)))
    assert peak == pytest.approx(ref, rel=1e-3)


def test_grid_has_delay_crossings():
    loop = vs.make_loop("velocity", 0.05, delay=0.1)
    lim = vs.stability_limits(loop)
    W = plot.frequency_grid(loop, [lim.max_gain])
    assert np.min(np.abs(W - lim.critical_frequency)) == 0.0


def test_nyquist_data_is_open_loop():
    loop = vs.make_loop("acceleration", 0.05, highpass=1, alpha=2.0)
    W = np.geomspace(0.01, 100, 50)
    ax = plot.nyquist(loop, 10.0, Omega=W)
    x, y = ax.lines[0].get_data()
    L = 10.0 * loop.l0(W)
    np.testing.assert_allclose(x, L.real)
    np.testing.assert_allclose(y, L.imag)


def test_mobility_curves_in_db():
    loop = vs.make_loop("velocity", 0.05).ideal()
    W = np.geomspace(0.01, 100, 30)
    ax = plot.mobility(loop, [0.0, 10.0], Omega=W)
    assert len(ax.lines) == 2
    zeta = 0.05
    # Eq. 3b with g/c = (g/c_crit)/zeta
    ref = 2j * zeta * W / (1 - W**2 + 2j * zeta * W * (1 + 10.0 / zeta))
    np.testing.assert_allclose(ax.lines[1].get_ydata(), 20 * np.log10(np.abs(ref)), rtol=1e-12)
    assert ax.get_xscale() == "log"


def test_mobility_labels_length_checked():
    loop = vs.make_loop("velocity", 0.05)
    with pytest.raises(ValueError):
        plot.mobility(loop, [0.0, 1.0], labels=["a"])


def test_bode_returns_two_axes():
    loop = vs.make_loop("displacement", 0.05, highpass=3, alpha=10.0)
    a_mag, a_ph = plot.bode(loop, 2.0, Omega=np.geomspace(0.01, 10, 40))
    W = np.geomspace(0.01, 10, 40)
    np.testing.assert_allclose(a_mag.lines[0].get_ydata(),
                               20 * np.log10(np.abs(2.0 * loop.l0(W))))
    ph = a_ph.lines[0].get_ydata()
    np.testing.assert_allclose(np.exp(1j * np.radians(ph)), np.exp(1j * np.angle(loop.l0(W))),
                               atol=1e-12)


def test_plot_into_given_axes():
    import matplotlib.pyplot as plt

    _fig, ax = plt.subplots()
    loop = vs.make_loop("displacement", 0.05)
    assert plot.nyquist(loop, 1.0, ax=ax) is ax
    assert plot.mobility(loop, 1.0, ax=ax) is ax
