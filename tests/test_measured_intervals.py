"""Measured loops an engineer can use (issue 15): bounds beyond the data, intervals.

The data come from ``tests/_frgen.py`` (written apart from vibstab); the truth from
the analytic path (``vibstab.stability_limits`` on the generating model) and from
python-control's FRD margins on the closed forms sampled densely.
"""

from __future__ import annotations

import itertools
import json
import math
import warnings
from collections.abc import Callable

import numpy as np
import pytest

import _frgen as g
import vibstab as vs
from vibstab.blocks import Delay, HighPass, Rational
from vibstab.rig import Measured, measured_limits
from vibstab.rig.measured_bounds import digits_for, format_interval, sup_power
from vibstab.rig.measured_limits import _analytic_factors

P = vs.Plant.physical(2.9, 4800.0, 36.0)
FN = P.natural_frequency_hz
NOISE_BOUND = 4.0
"""Stated noise = 4 x the generator's rms (a bound the samples keep)."""


def _lp2(fc: float, d: float) -> Rational:
    wc = 2 * math.pi * fc
    return Rational.from_s((wc * wc,), (1.0, 2 * d * wc, wc * wc), FN)


def _block(h: g.Response, per_decade: float, mag: float, ph: float, seed: int,
           lo: float = 0.01, hi: float = 2e4) -> Measured:
    f, v = g.sample(h, lo, hi, per_decade, magnitude_pct=mag, phase_deg=ph, seed=seed)
    return Measured.from_response(f, v, natural_frequency_hz=FN, normalise=False,
                                  noise_magnitude_pct=NOISE_BOUND * mag,
                                  noise_phase_deg=NOISE_BOUND * ph)


def acceleration_rig(per_decade: float = 80, mag: float = 0.0, ph: float = 0.0,
                     seed: int = 0) -> tuple[vs.Loop, vs.Loop, g.Response]:
    """Issue 15's first refused rig: measured 2nd-order low-pass and measured delay."""
    meas = vs.Loop(P, "acceleration", (
        HighPass.from_corner_hz(1.0, FN),
        _block(g.lowpass2(1000.0, 0.7), per_decade, mag, ph, seed),
        _block(g.delay(2e-4), per_decade, mag, ph, seed + 1)))
    true = vs.Loop(P, "acceleration", (HighPass.from_corner_hz(1.0, FN), _lp2(1000.0, 0.7),
                                       Delay.from_seconds(2e-4, FN)))
    h = g.product(g.SECTION5.sensed("acceleration"), g.highpass(1.0), g.lowpass2(1000.0, 0.7),
                  g.delay(2e-4))
    return meas, true, h


def integrator_rig(per_decade: float = 80, mag: float = 0.0, ph: float = 0.0,
                   seed: int = 0) -> tuple[vs.Loop, vs.Loop, g.Response]:
    """Issue 15's second: velocity feedback by a measured leaky integrator (0.1 Hz)."""
    wi = 2 * math.pi * 0.1
    integ = g.product(g.leaky_integrator(0.1), gain=wi)
    meas = vs.Loop(P, "acceleration", (HighPass.from_corner_hz(1.0, FN),
                                       _block(integ, per_decade, mag, ph, seed)))
    true = vs.Loop(P, "acceleration", (HighPass.from_corner_hz(1.0, FN),
                                       Rational.from_s((1.0,), (1.0 / wi, 1.0), FN)))
    h = g.product(g.SECTION5.sensed("acceleration"), g.highpass(1.0), integ)
    return meas, true, h


RIGS: dict[str, Callable[..., tuple[vs.Loop, vs.Loop, g.Response]]] = {
    "acceleration+lowpass2+delay": acceleration_rig, "measured-integrator": integrator_rig}


def _control_max_gain_si(h: g.Response) -> tuple[float, float]:
    """python-control's gain margin (SI gain, as ``h`` has unit SI gain) and its Hz."""
    control = pytest.importorskip("control")
    f = g.log_grid(0.01, 2e4, 400)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gm, _, _, wpc, _, _ = control.stability_margins(control.frd(h(f), 2 * np.pi * f))
    return float(gm), float(wpc) / (2 * math.pi)


@pytest.mark.parametrize("name", list(RIGS))
def test_refused_rigs_are_assessed_by_default(name: str) -> None:
    meas, true, h = RIGS[name]()
    truth = vs.stability_limits(true)
    g_si = true.gain_to_si(truth.max_gain)
    # two independent truths agree
    gm, w_hz = _control_max_gain_si(h)
    assert gm == pytest.approx(g_si, rel=1e-6)
    assert w_hz == pytest.approx(true.frequency_to_hz(truth.critical_frequency), rel=1e-6)
    lim = measured_limits(meas)
    assert lim.assessable and lim.outside == "end"
    lo, hi = lim.max_gain_si_interval
    assert lo <= g_si <= hi and (hi - lo) < 2e-3 * g_si
    f_lo, f_hi = lim.critical_frequency_hz_interval
    assert f_lo <= w_hz <= f_hi
    assert "value at the upper end" in lim.assumption
    # the bound of vibstab <= 0.4 (the peak, both sides) refused it
    old = measured_limits(meas, outside="peak")
    assert not old.assessable and old.max_gain_si_interval is None
    # strict: nothing stated, nothing proved
    assert not measured_limits(meas, strict=True).assessable


def test_strict_mode_proves_from_stated_bounds() -> None:
    meas, true, _ = acceleration_rig()
    chain = list(meas.chain)
    lp, dl = chain[1], chain[2]
    assert isinstance(lp, Measured) and isinstance(dl, Measured)
    stated = [Measured(lp.Omega, lp.values, "lp", FN, max_magnitude_below=1.1,
                       max_magnitude_above=0.01),
              Measured(dl.Omega, dl.values, "delay", FN, max_magnitude_outside=1.0)]
    lim = measured_limits(vs.Loop(P, "acceleration", (chain[0], *stated)), strict=True)
    assert lim.assessable and lim.strict
    assert "(stated)" in lim.assumption and "strict" in lim.assumption
    lo, hi = lim.max_gain_si_interval
    assert lo <= true.gain_to_si(vs.stability_limits(true).max_gain) <= hi
    # the stated bound above sets the gain checked: 2.9 kg / 0.01 / sup|A| ~ 290 kg
    assert lim.gain_checked_up_to == pytest.approx(1.0 / lim.bound_above)
    assert 200 < meas.gain_to_si(lim.gain_checked_up_to) < 300


def _contains_truth(name: str, per_decade: int, noise: tuple[float, float],
                    seed: int) -> None:
    meas, true, _ = RIGS[name](per_decade, *noise, seed=seed)
    truth = vs.stability_limits(true)
    lim = measured_limits(meas)
    assert lim.assessable
    lo, hi = lim.max_gain_interval
    assert lo <= truth.max_gain <= hi, (lim.max_gain, truth.max_gain)
    w_lo, w_hi = lim.critical_frequency_interval
    assert w_lo <= truth.critical_frequency <= w_hi
    assert lo <= lim.max_gain <= hi


@pytest.mark.parametrize("name", list(RIGS))
@pytest.mark.parametrize(("per_decade", "noise"), [(5, (0.0, 0.0)), (20, (0.0, 0.0)),
                                                   (80, (0.0, 0.0)), (10, (2.0, 1.0)),
                                                   (40, (0.5, 0.3))])
def test_intervals_contain_the_truth(name: str, per_decade: int,
                                     noise: tuple[float, float]) -> None:
    _contains_truth(name, per_decade, noise, 100 + per_decade)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(RIGS))
@pytest.mark.parametrize("per_decade", g.DENSITIES)
@pytest.mark.parametrize("noise", [(0.0, 0.0), (0.5, 0.3), (2.0, 1.0)])
@pytest.mark.parametrize("seed", range(4))
def test_intervals_contain_the_truth_over_seeds(name: str, per_decade: int,
                                                noise: tuple[float, float], seed: int) -> None:
    _contains_truth(name, per_decade, noise, 1000 * seed + per_decade)


def test_noise_free_widths_shrink_with_density() -> None:
    widths = []
    for n in g.DENSITIES:
        meas, true, _ = acceleration_rig(n)
        lo, hi = measured_limits(meas).max_gain_interval
        widths.append((hi - lo) / vs.stability_limits(true).max_gain)
    assert all(a > b for a, b in itertools.pairwise(widths))
    # at 20 points per decade the interval is within 0.2 % of the truth
    assert widths[2] < 2e-3


def test_stated_noise_widens_the_interval() -> None:
    quiet = measured_limits(acceleration_rig(20)[0])
    noisy = measured_limits(acceleration_rig(20, 1.0, 0.5, seed=3)[0])
    wq = quiet.max_gain_interval[1] - quiet.max_gain_interval[0]
    wn = noisy.max_gain_interval[1] - noisy.max_gain_interval[0]
    assert wn > 10 * wq
    assert "4 %, 2 deg" in noisy.assumption


def test_trend_mode_follows_the_last_decade() -> None:
    meas, _, _ = acceleration_rig(20)
    end = measured_limits(meas)
    trend = measured_limits(meas, outside="trend")
    assert trend.assessable and trend.bound_above <= end.bound_above
    assert "dB/decade" in trend.assumption
    assert trend.max_gain == pytest.approx(end.max_gain, rel=1e-12)
    # a block still rising at the top of its data: the trend says it keeps rising
    rising = vs.Loop(P, "acceleration", (HighPass.from_corner_hz(1.0, FN),
                                         _block(g.highpass(1e3), 20, 0.0, 0.0, 0, hi=100.0),
                                         Delay.from_seconds(2e-4, FN)))
    assert not measured_limits(rising, outside="trend").assessable
    assert measured_limits(rising, outside="trend").bound_above == math.inf


def test_json_keeps_old_fields_and_adds_intervals() -> None:
    lim = measured_limits(acceleration_rig(20)[0])
    d = json.loads(json.dumps(lim.to_dict(), allow_nan=False))
    for key in ("assessable", "max_gain", "critical_frequency", "gain_checked_up_to",
                "bound_below", "bound_above", "reason", "max_gain_si",
                "critical_frequency_hz", "max_gain_si_interval",
                "critical_frequency_hz_interval", "max_gain_interval",
                "critical_frequency_interval", "outside", "strict", "assumption", "warnings"):
        assert key in d, key
    assert d["max_gain_si_interval"][0] <= d["max_gain_si"] <= d["max_gain_si_interval"][1]


def test_aliased_phase_is_warned() -> None:
    # a 2 ms delay at 5 points per decade to 20 kHz: steps of many turns between samples
    meas = vs.Loop(P, "acceleration", (HighPass.from_corner_hz(1.0, FN),
                                       _block(g.delay(2e-3), 5, 0.0, 0.0, 0, hi=2e3)))
    lim = measured_limits(meas)
    assert any("may be aliased" in w for w in lim.warnings)


def test_sup_power_against_dense_evaluation() -> None:
    f = _analytic_factors(vs.Loop(P, "acceleration", (HighPass.from_corner_hz(1.0, FN),)))
    for slope in (-2.0, -1.0, 0.0):
        w = np.geomspace(50.0, 1e7, 200001)
        dense = float(np.max(np.exp(f.logmag(w)) * (w / 50.0) ** slope))
        got = sup_power(f, 50.0, math.inf, slope, 50.0)
        assert dense <= got <= dense * (1 + 1e-6)
    w = np.geomspace(1e-8, 0.01, 100001)
    assert sup_power(f, 0.0, 0.01, 0.0, 0.01) == pytest.approx(
        float(np.max(np.exp(f.logmag(w)))), rel=1e-6)
    # a rising law above the range with a flat A is unbounded
    assert sup_power(f, 50.0, math.inf, 0.5, 50.0) == math.inf


def test_printed_digits_follow_the_width() -> None:
    assert digits_for(4.6171, 4.6164, 4.6178) == 4
    assert format_interval(4.6171, 4.6164, 4.6178, "kg") == "4.617 kg (4.616 to 4.618)"
    assert format_interval(4.78, 4.08, 5.41, "kg") == "4.8 kg (4.1 to 5.4)"
    assert format_interval(1.0, 0.5, math.inf) == "1 (0.5 to unbounded)"


@pytest.mark.parametrize("outside", ["end", "trend"])
@pytest.mark.parametrize("side", ["below", "above"])
def test_side_bounds_against_brute_force(outside: str, side: str) -> None:
    # two blocks measured over different ranges: between the common edge and a block's
    # own edge its data count, beyond it its assumed bound
    from vibstab.rig.measured_bounds import block_side_bound
    from vibstab.rig.measured_limits import split_chain

    lp = _block(g.lowpass2(1000.0, 0.7), 20, 0.0, 0.0, 0)
    dl = _block(g.delay(2e-4), 20, 0.0, 0.0, 0, lo=0.1, hi=1e4)
    loop = vs.Loop(P, "acceleration", (HighPass.from_corner_hz(1.0, FN), lp, dl))
    lim = measured_limits(loop, outside=outside)
    analytic, measured = split_chain(loop)
    f = _analytic_factors(vs.Loop(P, "acceleration", analytic))
    lo, hi = lim.frequency_range
    w = np.geomspace(hi, 1e9, 100001) if side == "above" else np.geomspace(1e-9, lo, 100001)
    env = np.ones_like(w)
    for m in measured:
        edge = m.omega_max if side == "above" else m.omega_min
        known = (w <= edge) if side == "above" else (w >= edge)
        bound = block_side_bound(m, side, outside, False)
        assert bound is not None
        value, slope, _ = bound
        env *= np.where(known, np.exp(np.interp(np.log(w), m._log_w, m._log_mag)),
                        value * (w / edge) ** slope)
    brute = float(np.max(np.exp(f.logmag(w)) * env))
    got = lim.bound_above if side == "above" else lim.bound_below
    assert got >= brute * (1 - 1e-9)
    assert got <= 5 * brute
