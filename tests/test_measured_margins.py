"""Gain, phase and delay margins of measured loops (issue 15 item 3).

Truth: :func:`vibstab.margins` on the generating model and python-control's
``stability_margins`` on FRD data of the closed forms (``tests/_frgen.py``).
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

import _frgen as g
import vibstab as vs
from test_measured_intervals import RIGS
from vibstab.rig import Measured
from vibstab.rig.measured_margins import measured_margins

control = pytest.importorskip("control")


def _control_margins(values: np.ndarray, f_hz: np.ndarray) -> tuple[float, float, float]:
    """python-control: (phase margin deg with the smallest |.|, its Hz, delay margin s)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = control.stability_margins(control.frd(values, 2 * np.pi * f_hz), returnall=True)
    pm = np.asarray(r[1], dtype=float)
    wg = np.asarray(r[4], dtype=float)
    i = int(np.argmin(np.abs(pm)))
    dm = float(np.min(np.mod(np.radians(pm), 2 * np.pi) / wg))
    return float(pm[i]), float(wg[i]) / (2 * math.pi), dm


def _inside(x: float, iv: tuple[float, float] | None) -> bool:
    return iv is not None and iv[0] <= x <= iv[1]


@pytest.mark.parametrize("name", list(RIGS))
@pytest.mark.parametrize(("per_decade", "noise"), [(10, (0.0, 0.0)), (40, (0.0, 0.0)),
                                                   (20, (1.0, 0.5))])
@pytest.mark.parametrize("fraction", [0.5, 0.9])
def test_margins_contain_the_truth(name: str, per_decade: int, noise: tuple[float, float],
                                   fraction: float) -> None:
    meas, true, h = RIGS[name](per_decade, *noise, seed=7)
    gain = fraction * vs.stability_limits(true).max_gain
    exact = vs.margins(true, gain)
    m = measured_margins(meas, gain)
    assert m.assessable and m.stable
    assert _inside(exact.phase_margin_deg, m.phase_margin_deg_interval)
    assert _inside(exact.crossover_frequency, m.crossover_frequency_interval)
    assert _inside(exact.delay_margin, m.delay_margin_interval)
    assert _inside(exact.gain_margin, m.gain_margin_interval)
    # python-control on the closed forms, densely: the same truth, in SI
    f = g.log_grid(0.01, 2e4, 400)
    pm, w_hz, dm_s = _control_margins(true.gain_to_si(gain) * h(f), f)
    fn = true.plant.natural_frequency_hz
    assert pm == pytest.approx(exact.phase_margin_deg, abs=1e-4)
    assert w_hz == pytest.approx(exact.crossover_frequency * fn, rel=1e-6)
    assert dm_s == pytest.approx(exact.delay_margin / fn, rel=1e-6)
    d = m.to_dict()
    assert _inside(exact.crossover_frequency * fn, d["crossover_frequency_hz_interval"])
    assert _inside(exact.delay_margin / fn, d["delay_margin_s_interval"])


@pytest.mark.parametrize("name", list(RIGS))
def test_python_control_on_the_same_samples_agrees(name: str) -> None:
    # python-control's FRD margins of the measured samples themselves
    meas, true, _ = RIGS[name](40)
    gain = 0.7 * vs.stability_limits(true).max_gain
    blocks = [b for b in meas.chain if isinstance(b, Measured)]
    w = blocks[0].Omega
    f_hz = w * meas.plant.natural_frequency_hz
    values = gain * meas.l0(w)
    pm, w_hz, dm_s = _control_margins(values, f_hz)
    m = measured_margins(meas, gain)
    d = m.to_dict()
    # python-control interpolates the samples its own way: it agrees to its accuracy,
    # and the truth is inside the intervals
    assert pm == pytest.approx(m.phase_margin_deg, abs=0.01)
    assert w_hz == pytest.approx(d["crossover_frequency_hz"], rel=1e-4)
    assert dm_s == pytest.approx(d["delay_margin_s"], rel=1e-2)
    exact = vs.margins(true, gain)
    assert _inside(exact.phase_margin_deg, m.phase_margin_deg_interval)
    assert _inside(exact.delay_margin, m.delay_margin_interval)


def test_margins_beyond_the_range_cannot_be_assessed() -> None:
    meas, _, _ = RIGS["acceleration+lowpass2+delay"](20)
    lim = vs.rig.measured_limits(meas)
    big = 2.0 / lim.bound_above                 # |g L0| may reach 1 above the range
    m = measured_margins(meas, big, limits=lim)
    assert not m.assessable and m.phase_margin_deg is None and m.delay_margin is None
    assert "cannot assess the phase and delay margins" in m.reason
    assert m.stable is None


def test_margins_json_is_strict() -> None:
    meas, true, _ = RIGS["measured-integrator"](20)
    m = measured_margins(meas, 0.5 * vs.stability_limits(true).max_gain)
    d = json.loads(json.dumps(m.to_dict(), allow_nan=False))
    for key in ("gain", "stable", "gain_margin", "gain_margin_interval", "phase_margin_deg",
                "phase_margin_deg_interval", "delay_margin", "delay_margin_interval",
                "gain_si", "crossover_frequency_hz", "delay_margin_s",
                "delay_margin_s_interval", "assessable", "reason"):
        assert key in d
    assert d["gain_margin"] == pytest.approx(2.0, rel=1e-2)
    with pytest.raises(vs.ParameterError, match="gain"):
        measured_margins(meas, -1.0)
