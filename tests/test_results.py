"""Results that serialise and draw themselves; compute modules never import plotting (#8)."""

import json
import math
import pkgutil
import subprocess
import sys

import matplotlib.pyplot as plt
import numpy as np
import pytest

import vibstab as vs
from vibstab import plot
from vibstab.cli import main

LIMIT_CASES = [
    ["--feedback", "velocity", "--zeta", "0.05", "--highpass", "2", "--alpha", "10"],
    ["--feedback", "acceleration", "--zeta", "0.05", "--highpass", "1", "--alpha", "10",
     "--gain", "0.5"],
    ["--feedback", "acceleration", "--zeta", "0.05", "--delay", "0.1", "--gain", "0.5"],
    ["--feedback", "displacement", "--zeta", "0.05", "--gain", "100"],
    ["--feedback", "velocity", "--zeta", "0.05", "--lowpass", "2,3"],
    ["--feedback", "velocity", "--mass", "1", "--stiffness", "1000", "--damping", "2",
     "--highpass-hz", "0.5", "--lowpass-hz", "300", "--gain-si", "3"],
]


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _cli(args, capsys):
    assert main(["limit", *args, "--json"]) == 0
    return capsys.readouterr().out


@pytest.mark.parametrize("args", LIMIT_CASES)
def test_cli_prints_to_dict_byte_for_byte(args, capsys):
    from vibstab.cli import cmd_limit

    out = _cli(args, capsys)
    parser = __import__("argparse").ArgumentParser()
    cmd_limit.register(parser.add_subparsers())
    ns = parser.parse_args(["limit", *args])
    loop = cmd_limit.loop_from_args(ns)
    lim = vs.stability_limits(loop)
    d = lim.to_dict()
    if ns.gain is not None or ns.gain_si is not None:
        g = float(ns.gain) if ns.gain is not None else loop.gain_from_si(float(ns.gain_si))
        d["margins"] = vs.margins(loop, g, lim).to_dict()
        from vibstab.cli.cmd_poles import damping_dict

        d["damping"] = damping_dict(vs.plant_mode(loop, g), loop)  # issue 9
    assert json.dumps(d, indent=2) + "\n" == out
    assert json.loads(json.dumps(d, allow_nan=False)) == json.loads(out)


def test_limits_to_dict_conversions():
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0)
    lim = vs.stability_limits(loop)
    d = lim.to_dict()
    # the fields, in order, then what the loop adds
    assert list(d)[:4] == ["feedback", "gain_unit", "zeta", "chain"]
    assert "loop" not in d
    assert d["low_frequency_limit"] == lim.low_frequency_limit.real
    assert d["crossings"] == [{"frequency": c.frequency, "real": c.real,
                               "direction": c.direction} for c in lim.crossings]
    assert d["max_gain_g_per_c"] == pytest.approx(lim.max_gain / 0.05, rel=1e-15)
    assert d["approximation"]["source"] == lim.approximation.source
    assert "exact" not in d["approximation"]
    # velocity + one high-pass: stable for all gains, unbounded interval -> null
    ok = vs.stability_limits(vs.make_loop("velocity", 0.05, highpass=1, alpha=10.0)).to_dict()
    assert ok["max_gain"] is None and ok["stable_gain_intervals"][-1][1] is None
    json.dumps(ok, allow_nan=False)


def test_margins_to_dict_infinite_is_null():
    # ideal displacement feedback: stable for all gains, gain margin unbounded
    m = vs.margins(vs.make_loop("displacement", 0.05), 100.0)
    d = m.to_dict()
    assert list(d) == ["gain", "stable", "gain_margin", "gain_margin_db", "lower_gain_margin",
                       "phase_margin_deg", "crossover_frequency", "delay_margin"]
    assert d["gain_margin"] is None and d["stable"] is True
    json.dumps(d, allow_nan=False)


def _rhp_poles(loop, g):
    num, den = loop.tf()
    n = max(num.size, den.size)
    poly = np.pad(den, (n - den.size, 0)) + g * np.pad(num, (n - num.size, 0))
    return int(np.sum(np.roots(np.trim_zeros(poly, "f")).real > 0.0))


@pytest.mark.parametrize("loop", [
    vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0),
    vs.make_loop("acceleration", 0.02, highpass=1, alpha=5.0, lowpass=[20.0]),
    vs.make_loop("displacement", 0.05, highpass=3, alpha=10.0),
    vs.make_loop("velocity", 0.01, lowpass=[2.0, 3.0, 4.0]),
])
def test_encirclements_equal_unstable_closed_loop_poles(loop):
    lim = vs.stability_limits(loop)
    marks = [c.gain for c in lim.crossings]
    gains = sorted({*np.geomspace(1e-3, 1e4, 15), *(0.99 * g for g in marks),
                    *(1.01 * g for g in marks)})
    for g in gains:
        r = vs.nyquist_response(loop, float(g), Omega=np.geomspace(0.01, 100.0, 50),
                                limits=lim)
        assert r.encirclements == _rhp_poles(loop, g), g  # Z = N + P, P = 0
        assert r.stable == (r.encirclements == 0)


def _pade_delay(tau, n):
    """[n/n] Pade approximant of ``exp(-2 pi tau p)`` (closed-form coefficients)."""
    x = 2.0 * math.pi * tau
    c = [math.factorial(2 * n - k) * math.factorial(n)
         / (math.factorial(2 * n) * math.factorial(k) * math.factorial(n - k)) * x**k
         for k in range(n + 1)]
    num = np.array([(-1) ** k * c[k] for k in range(n, -1, -1)])
    den = np.array(c[::-1])
    return num, den


def test_encirclements_of_delay_loop_match_pade():
    from vibstab.blocks import Rational

    loop = vs.make_loop("velocity", 0.05, delay=0.1, lowpass=[20.0])
    base = vs.make_loop("velocity", 0.05, lowpass=[20.0])
    approx = vs.Loop(base.plant, base.feedback, (*base.chain, Rational(*_pade_delay(0.1, 12))))
    lim = vs.stability_limits(loop)
    # gains below the third crossing (Omega = 21): the [12/12] phase error there < 1e-9
    counts = []
    for g in (0.5 * lim.max_gain, 1.05 * lim.max_gain, 8.0):
        r = vs.nyquist_response(loop, g, Omega=[1.0], limits=lim)
        counts.append(r.encirclements)
        assert r.encirclements == _rhp_poles(approx, g), g
    assert counts == [0, 2, 4]


@pytest.mark.parametrize("g", [2.0, 8.0, 20.0, 50.0])
def test_delay_encirclements_match_sampled_argument_principle(g):
    # independent of the engine: the winding of 1 + g L0 about 0, unwrapped on a grid
    # far finer than the delay's phase rate, out to where |g L0| < 0.1 for good
    loop = vs.make_loop("velocity", 0.05, delay=0.1, lowpass=[20.0])
    lim = vs.stability_limits(loop)
    w_end = 4.0 * 20.0 * g  # |L0| < 2/W beyond the resonance: |g L0| < 0.1 there
    W = np.linspace(0.0, w_end, int(w_end * 400) + 1)
    turn = np.unwrap(np.angle(1.0 + g * loop.l0(W)))
    ccw = 2.0 * (turn[-1] - turn[0]) / (2.0 * math.pi)  # the mirrored half doubles it
    assert abs(ccw - round(ccw)) < 0.1
    assert lim.encirclements(g) == -round(ccw)


def test_nyquist_response_data():
    zeta = 0.05
    loop = vs.make_loop("velocity", zeta)
    W = np.geomspace(0.01, 100.0, 31)
    r = vs.nyquist_response(loop, 2.0, Omega=W)
    ref = 2j * W / (1.0 - W**2 + 2j * zeta * W)  # ideal velocity feedback, Eq. 3b
    np.testing.assert_allclose(r.response, ref, rtol=1e-14)
    np.testing.assert_allclose(r.open_loop, 2.0 * ref, rtol=1e-14)
    assert r.critical_point == -0.5 and r.encirclements == 0 and r.stable
    d = json.loads(json.dumps(r.to_dict(), allow_nan=False))
    assert d["frequencies"] == W.tolist()
    assert d["response"][3] == [r.response[3].real, r.response[3].imag]
    with pytest.raises(vs.ParameterError):
        vs.nyquist_response(loop, -1.0)


def test_limits_plot_marks_crossing_at_minus_one():
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0)
    lim = vs.stability_limits(loop)
    ax = lim.plot()
    r = vs.nyquist_response(loop, lim.max_gain, limits=lim)
    assert r.encirclements is None and r.stable is False  # -1 on the locus
    x, y = ax.lines[0].get_data()
    np.testing.assert_array_equal(x, r.open_loop.real)
    np.testing.assert_array_equal(y, r.open_loop.imag)
    # lines: locus, -1, crossings, two axis lines
    assert len(ax.lines) == 5
    cx, cy = ax.lines[2].get_data()
    assert list(cy) == [0.0] and cx[0] == pytest.approx(-1.0, rel=1e-12)


def test_plot_from_loop_goes_through_nyquist_response():
    loop = vs.make_loop("acceleration", 0.05, highpass=1, alpha=2.0)
    W = np.geomspace(0.01, 100, 50)
    a = plot.nyquist(loop, 10.0, Omega=W)
    b = vs.nyquist_response(loop, 10.0, Omega=W).plot()
    for la, lb in zip(a.lines, b.lines, strict=True):
        np.testing.assert_array_equal(la.get_xydata(), lb.get_xydata())
    with pytest.raises(ValueError, match="gain"):
        plot.nyquist(vs.nyquist_response(loop, 10.0, Omega=W), 2.0)


def test_margins_plot_points():
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0)
    m = vs.margins(loop, 1.0)
    ax = m.plot()
    assert len(ax.lines) == 7  # locus, -1, two axis lines, unit circle, GM, PM
    gm = next(ln for ln in ax.lines if ln.get_label().startswith("gain margin"))
    np.testing.assert_allclose(gm.get_xydata(), [[-1.0 / m.gain_margin, 0.0]])
    pm = next(ln for ln in ax.lines if ln.get_label().startswith("phase margin"))
    # the marker is g L0 at the crossover, evaluated independently here
    point = m.gain * complex(loop.l0(m.crossover_frequency))
    np.testing.assert_allclose(pm.get_xydata(), [[point.real, point.imag]], atol=1e-9)


def test_mean_square_to_dict():
    from vibstab.response import h2_mean_square, mean_square

    loop = vs.make_loop("velocity", 0.05)
    d = h2_mean_square(loop, 0.5).to_dict()
    assert d["band"] == [0.0, None] and d["method"] == "lyapunov"
    # white noise on an ideal velocity loop: 1/(1 + g/c), g/c = (g/c_crit)/zeta
    assert d["ratio"] == pytest.approx(1.0 / (1.0 + 0.5 / 0.05), rel=1e-10)
    q = mean_square(loop, 0.5).to_dict()
    assert list(q)[:4] == ["gain", "gain_unit", "band", "weighting"]
    json.dumps(q, allow_nan=False)


def test_bode_of_response():
    loop = vs.make_loop("displacement", 0.05, highpass=3, alpha=10.0)
    W = np.geomspace(0.01, 10, 40)
    a_mag, _ = plot.bode(vs.nyquist_response(loop, 2.0, Omega=W))
    np.testing.assert_allclose(a_mag.lines[0].get_ydata(),
                               20 * np.log10(np.abs(2.0 * loop.l0(W))))


PRESENTATION_NAMES = {"plot", "plots", "_plots", "draw"}
"""Modules that draw, by name (matplotlib imported inside their functions)."""
FRONT_ENDS = ("vibstab.app", "vibstab.cli")
"""Packages above the library (the web app, the command line)."""


def _modules():
    return [m.name for m in pkgutil.walk_packages(vs.__path__, "vibstab.")]


def _is_presentation(name):
    front = any(name == p or name.startswith(p + ".") for p in FRONT_ENDS)
    return front or name.rsplit(".", 1)[-1] in PRESENTATION_NAMES


def test_compute_modules_never_import_plotting():
    mods = [m for m in _modules() if not _is_presentation(m)]
    bad = sorted(m for m in _modules() if _is_presentation(m))
    assert "vibstab.nyquist" in mods and "vibstab.grids" in mods and "vibstab.plot" in bad
    code = (
        "import importlib, sys\n"
        f"bad = set({bad!r})\n"
        "for n in sys.argv[1:]: importlib.import_module(n)\n"
        "hit = sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib' or m in bad)\n"
        "print(hit)\n"
    )
    r = subprocess.run([sys.executable, "-c", code, *mods], capture_output=True, text=True,
                       check=True)
    assert r.stdout.strip() == "[]"


def test_measured_limits_plot_on_measured_range():
    from vibstab.rig.analysis import analyse
    from vibstab.rig.rigfile import load_rig

    lim = analyse(load_rig(None)).limits
    ax = lim.plot()
    x, y = ax.lines[0].get_data()
    W = np.asarray(ax.lines[0].get_xdata())
    assert W.size > 100
    r = vs.nyquist_response(lim.loop, lim.max_gain, limits=lim)
    lo, hi = lim.frequency_range
    assert r.frequencies[0] == pytest.approx(lo) and r.frequencies[-1] == pytest.approx(hi)
    np.testing.assert_array_equal(x, r.open_loop.real)
    np.testing.assert_array_equal(y, r.open_loop.imag)
    assert r.stable is False and r.encirclements is None  # at the max gain: marginal
    for f, n in ((0.5, 0), (1.01, 2)):
        assert vs.nyquist_response(lim.loop, f * lim.max_gain, [1.0],
                                   limits=lim).encirclements == n


def test_analysis_and_fit_figures():
    from vibstab.rig.analysis import analyse
    from vibstab.rig.csvfile import read_response
    from vibstab.rig.fit import fit_response
    from vibstab.rig.rigfile import data_dir, load_rig

    a = analyse(load_rig(data_dir() / "section5_rig_10hz.toml"))
    figs = a.plot()
    assert list(figs) == ["nyquist", "mobility", "bode"]
    from vibstab.grids import frequency_grid

    g = a.recommended_gain
    lo, hi = a.limits.frequency_range
    W = frequency_grid(a.loop, [g], lo=lo, hi=hi)
    x, y = figs["nyquist"].axes[0].lines[0].get_data()
    L = g * a.loop.l0(W)
    np.testing.assert_allclose(x, L.real, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(y, L.imag, rtol=1e-13, atol=1e-15)
    # the mobility panel: one curve per gain (none, recommended, 99.9 % of max)
    assert len(figs["mobility"].axes[0].lines) == 3
    fit = fit_response(read_response(data_dir() / "controller.csv"), "lowpass2+delay")
    fig = fit.plot()
    np.testing.assert_array_equal(fig.axes[0].lines[0].get_xdata(), fit.frequency_hz)
