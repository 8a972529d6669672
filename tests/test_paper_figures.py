"""The data behind each figure against independent references (closed forms, hand-built
loops, closed-loop poles, direct quadrature)."""

import math

import numpy as np
import pytest
from scipy import integrate

import vibstab as vs
from vibstab.paper import figures as F

Z = 0.05


def _curve(fig, label_start, panel=0):
    return next(c for c in fig.panels[panel].curves if c.label.startswith(label_start))


def _mob(W, K=1.0, M=1.0, zeff=Z):
    """Eqs 3a-3c: j 2 zeta W / (K - M W^2 + j 2 zeta_eff W)."""
    return 2j * Z * W / (K - M * W**2 + 2j * zeff * W)


def test_fig2a_against_eqs_3a_3c():
    fig = F.fig2a()
    g = 10.0
    refs = {"no control": _mob, "acceleration": lambda W: _mob(W, M=1 + g),
            "velocity": lambda W: _mob(W, zeff=Z * (1 + g)),
            "displacement": lambda W: _mob(W, K=1 + g)}
    for start, ref in refs.items():
        c = _curve(fig, start)
        np.testing.assert_allclose(c.y, 20 * np.log10(np.abs(ref(c.x))), rtol=1e-10, atol=1e-10)
    # the grid resolves each peak: the maximum of each curve is the closed-form peak (0 dB)
    assert max(_curve(fig, "acceleration").y) == pytest.approx(0.0, abs=1e-3)
    assert max(_curve(fig, "displacement").y) == pytest.approx(0.0, abs=1e-3)


def _quad_ratio_db(K, M, zeff, weighting, band=(0.01, 100.0)):
    w = (lambda W: 1.0) if weighting == "uniform" else (lambda W: 1.0 / W)
    pts = sorted({1.0, math.sqrt(K / M)})

    def f(W, K=K, M=M, zeff=zeff):
        return abs(_mob(W, K, M, zeff)) ** 2 * w(W)

    num = integrate.quad(f, *band, points=pts, limit=500, epsabs=0, epsrel=1e-12)[0]
    den = integrate.quad(lambda W: abs(_mob(W)) ** 2 * w(W), *band, points=[1.0], limit=500,
                         epsabs=0, epsrel=1e-12)[0]
    return 10 * math.log10(num / den)


def test_fig2b_against_direct_quadrature():
    fig = F.fig2b(gains=np.array([0.0, 2.0, 10.0]))
    for panel, weighting in ((0, "log"), (1, "uniform")):
        vel = _curve(fig, "velocity", panel)
        acc = _curve(fig, "acceleration", panel)
        dis = _curve(fig, "displacement", panel)
        for i, g in enumerate([0.0, 2.0, 10.0]):
            assert vel.y[i] == pytest.approx(_quad_ratio_db(1, 1, Z * (1 + g), weighting), abs=1e-8)
            assert acc.y[i] == pytest.approx(_quad_ratio_db(1, 1 + g, Z, weighting), abs=1e-8)
            assert dis.y[i] == pytest.approx(_quad_ratio_db(1 + g, 1, Z, weighting), abs=1e-8)
    # log weighting: acceleration and displacement coincide (Fig. 2b's single dashed line)
    np.testing.assert_allclose(_curve(fig, "acceleration", 0).y, _curve(fig, "displacement", 0).y,
                               atol=1e-10)


def test_fig3a_loci_are_eqs_4a_4c():
    fig = F.fig3a()
    g = 2.0
    vel = _curve(fig, "velocity")
    # Eq. 4b: (2 zeta g/c) j W / D is the circle of diameter g/c through 0 and g/c
    np.testing.assert_allclose(np.hypot(vel.x - g / 2, vel.y), g / 2, rtol=1e-9)
    for start, ref in (("acceleration", lambda W: g * -(W**2) / (1 - W**2 + 2j * Z * W)),
                       ("displacement", lambda W: g / (1 - W**2 + 2j * Z * W))):
        c = _curve(fig, start)
        L = ref(c.frequency)
        np.testing.assert_allclose(c.x + 1j * c.y, L, rtol=1e-12)


def test_fig3b_acceleration_is_eq_5b():
    fig = F.fig3b()
    c = _curve(fig, "acceleration")
    W, a, g = c.frequency, 2.0, 10.0
    den = ((1 - W**2) ** 2 + (2 * Z * W) ** 2) * (1 + a**2 * W**2)
    re = -a * W**4 * (2 * Z + a * (1 - W**2)) / den
    im = a * W**3 * (2 * a * Z * W**2 + W**2 - 1) / den
    np.testing.assert_allclose(c.x, g * re, rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(c.y, g * im, rtol=1e-9, atol=1e-14)
    vel = _curve(fig, "velocity")
    W = vel.frequency
    ref = 10.0 * Z * 2j * W / (1 - W**2 + 2j * Z * W) * (2j * W / (1 + 2j * W)) ** 2  # Eq. 7
    np.testing.assert_allclose(vel.x + 1j * vel.y, ref, rtol=1e-9)


def _poly_loop(feedback, n, alpha):
    """Hand-built denominator and numerator of L0 in p for n identical high-pass filters."""
    D = np.poly1d([1.0, 2 * Z, 1.0]) * np.poly1d([1.0, 1.0 / alpha]) ** n
    base = {"acceleration": np.poly1d([1.0, 0, 0]), "velocity": np.poly1d([2.0, 0]),
            "displacement": np.poly1d([1.0])}[feedback]
    return base * np.poly1d([1.0, 0.0]) ** n, D


@pytest.mark.parametrize("letter", ["a", "b", "c"])
def test_fig4_gain_is_99_9_percent_of_the_limit(letter):
    fig = next(f for f in F.fig4() if f.id == f"fig4{letter}")
    fb = {"a": "acceleration", "b": "velocity", "c": "displacement"}[letter]
    n = {"a": 1, "b": 2, "c": 3}[letter]
    p = fig.parameters
    assert p["gain"] == pytest.approx(0.999 * p["exact max gain"], rel=1e-15)
    if fb == "acceleration":
        assert p["exact max gain"] == pytest.approx(vs.eq6a(Z, 10.0)[0], rel=1e-12)
    N, D = _poly_loop(fb, n, 10.0)
    for factor, stable in ((0.999, True), (1.001, False)):
        poles = np.roots((D + factor * p["exact max gain"] * N).coeffs)
        assert bool(np.all(poles.real < 0)) is stable
    # the realistic curve is Eq. 1 with G from Eq. 2 and the hand-built loop
    c = fig.panels[0].curves[2]
    W = c.x
    P = 1j * W
    T = 2 * Z * P / (P * P + 2 * Z * P + 1) / (1 + p["gain"] * N(P) / D(P))
    np.testing.assert_allclose(c.y, 20 * np.log10(np.abs(T)), rtol=1e-8, atol=1e-8)
    # the narrow peak is resolved at the critical frequency
    assert max(c.y) > 20.0


@pytest.mark.parametrize("fb", ["acceleration", "velocity", "displacement"])
def test_fig5_fig6_delay_limits_by_hand(fb):
    fig5 = F.fig5()
    g = next(v for k, v in fig5.parameters["gains (99.9 % of max)"].items() if k.startswith(fb))
    fig6 = next(f for f in F.fig6() if fb in f.title)
    W = fig6.parameters["critical frequency"]
    gmax = g / 0.999
    P = 1j * W
    base = {"acceleration": P * P, "velocity": 2 * P, "displacement": 1.0}[fb]
    L = gmax * base / (P * P + 2 * Z * P + 1) * np.exp(-2j * math.pi * 0.1 * W)
    assert abs(1 + L) < 1e-9
    c = _curve(fig5, fb)
    Lc = g * {"acceleration": (1j * c.frequency) ** 2, "velocity": 2j * c.frequency,
              "displacement": 1.0}[fb]
    W = c.frequency
    Lc = Lc / (1 - W**2 + 2j * Z * W) * np.exp(-2j * math.pi * 0.1 * W)
    np.testing.assert_allclose(c.x + 1j * c.y, Lc, rtol=1e-9, atol=1e-15)


def test_rig_parameters_and_fig8_crossings():
    zeta = 36.0 / (2 * math.sqrt(4800.0 * 2.9))
    fn = math.sqrt(4800.0 / 2.9) / (2 * math.pi)
    figs = F.fig8()
    assert [f.id for f in figs] == ["fig8a", "fig8b", "fig8c", "fig8d"]
    for f, (fb, cut) in zip(figs, [("acceleration", 0.2), ("velocity", 1.0), ("velocity", 10.0),
                                   ("displacement", 1.0)], strict=True):
        p = f.parameters
        assert p["zeta"] == pytest.approx(zeta, rel=1e-14)
        assert p["natural_frequency_hz"] == pytest.approx(fn, rel=1e-14)
        assert any("power amplifier" in a for a in f.assumptions)
        # hand-built chain: charge amp HP(cut), integrators HP(cut) (assumed), power amp HP(0.3)
        corners = [cut] + [cut] * {"acceleration": 0, "velocity": 1, "displacement": 2}[fb] + [0.3]
        wc = p["critical frequency (Hz)"] / fn
        P = 1j * wc
        L = {"acceleration": P * P, "velocity": 2 * P, "displacement": 1.0}[fb]
        L = L / (P * P + 2 * zeta * P + 1)
        for fc in corners:
            a = fn / fc
            L = L * (a * P / (1 + a * P))
        assert L.real == pytest.approx(-1.0 / p["exact max gain"], rel=1e-9)
        assert abs(L.imag) < 1e-9 * abs(L)
        c = f.panels[0].curves[0]
        assert c.frequency is not None and c.frequency.size == c.x.size


def test_fig9_mobility_is_dimensional_eq_1():
    for f, cut in zip(F.fig9(), (1.0, 10.0), strict=True):
        p = f.parameters
        fn = p["natural_frequency_hz"]
        ctl = f.panels[0].curves[1]
        W = ctl.x / fn
        P = 1j * W
        L = 2 * P / (P * P + 2 * p["zeta"] * P + 1)
        for fc in (cut, cut, 0.3):
            a = fn / fc
            L = L * (a * P / (1 + a * P))
        G = 2j * p["zeta"] * W / (1 - W**2 + 2j * p["zeta"] * W)
        ref = 20 * np.log10(np.abs(G / (1 + p["gain"] * L) / 36.0))
        np.testing.assert_allclose(ctl.y, ref, rtol=1e-9, atol=1e-9)
        assert p["gain (N s/m)"] == pytest.approx(p["gain"] * 2 * math.sqrt(4800 * 2.9), rel=1e-12)
    g1 = F.fig9()[0].parameters["exact max gain"]
    g10 = F.fig9()[1].parameters["exact max gain"]
    assert g1 > 2 * g10


def test_every_figure_has_id_parameters_and_repr():
    figs = F.all_figures()
    ids = [f.id for f in figs]
    assert ids == ["fig2a", "fig2b", "fig3a", "fig3b", "fig4a", "fig4b", "fig4c", "td4a", "td4b",
                   "td4c", "fig5", "fig6a", "fig6b", "fig6c", "td6a", "td6b", "td6c", "fig8a",
                   "fig8b", "fig8c", "fig8d", "fig9a", "fig9b", "sec5"]
    assert set(F.FIGURE_LOOPS) >= {"fig4a", "fig6c", "fig8d", "fig9b", "fig3b-velocity"}
    for f in figs:
        assert f.parameters and f.caption()
        for p in f.panels:
            for c in p.curves:
                assert c.x.shape == c.y.shape and np.all(np.isfinite(c.y))
                assert "points" in repr(c)


def test_draw_returns_figure_with_caption(tmp_path):
    from vibstab.paper.draw import save

    paths, png, svg = save(F.fig3a(), tmp_path)
    assert [p.name for p in paths] == ["fig3a.png", "fig3a.svg"]
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and "<svg" in svg
    assert "zeta = 0.05" in svg
