"""Rig analysis: recommended gain, attenuation, strategies, corner changes (issue 5)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import vibstab as vs
from vibstab.errors import ParameterError
from vibstab.rig import read_response
from vibstab.rig.analysis import _mean_square_measured, analyse, attenuation, to_text
from vibstab.rig.compare import compare_open_loop
from vibstab.rig.rigfile import data_dir, load_rig
from vibstab.rig.synthetic import DEVICES, OPEN_LOOP_GAIN_SI

RATIONAL = """
name = "rational rig"
[plant]
mass_kg = 2.9
stiffness_n_per_m = 4800
damping_ns_per_m = 36
[sensor]
quantity = "acceleration"
[[chain]]
name = "charge amplifier"
type = "highpass"
corner_hz = 1.0
[[chain]]
name = "integrator"
type = "integrator"
corner_hz = 0.1
[[chain]]
name = "power amplifier"
type = "lowpass"
corner_hz = 3000
"""


@pytest.fixture(scope="module")
def rational(tmp_path_factory: pytest.TempPathFactory) -> Path:
    p = tmp_path_factory.mktemp("rig") / "rational.toml"
    p.write_text(RATIONAL)
    return p


def _closed_loop_stable(loop: vs.Loop, g: float) -> bool:
    num, den = loop.tf()
    n = max(num.size, den.size)
    poly = np.pad(den, (n - den.size, 0)) + g * np.pad(num, (n - num.size, 0))
    return bool(np.all(np.roots(poly).real < 0))


def test_recommended_gain_has_the_required_margin(rational: Path) -> None:
    a = analyse(load_rig(rational), gain_margin_db=6.0)
    assert a.max_gain_si is not None and a.recommended_gain_si is not None
    assert a.recommended_gain_si == pytest.approx(a.max_gain_si / 10 ** (6 / 20), rel=1e-12)
    assert a.achieved_gain_margin_db == pytest.approx(6.0, abs=1e-9)
    # closed-loop poles (independent of the crossing analysis): the limit is where it says
    g_max = a.loop.gain_from_si(a.max_gain_si)
    assert _closed_loop_stable(a.loop, g_max * (1 - 1e-7))
    assert not _closed_loop_stable(a.loop, g_max * (1 + 1e-7))
    assert a.phase_margin_deg is not None


def test_attenuation_two_integrators_agree(rational: Path) -> None:
    a = analyse(load_rig(rational))
    assert a.attenuation is not None and a.recommended_gain is not None
    fn = a.rig.natural_frequency_hz
    band = (0.01 * fn, 100 * fn)
    assert a.attenuation.band_hz == pytest.approx(band)
    # adaptive quadrature (vibstab.response) against the trapezoid rule
    ratio = _mean_square_measured(a.loop, a.recommended_gain, (0.01, 100.0))
    assert a.attenuation.mean_square_db == pytest.approx(-10 * math.log10(ratio), abs=2e-3)
    W = np.geomspace(0.01, 100.0, 200001)
    peak = np.max(np.abs(a.loop.plant.mobility(W))) / np.max(
        np.abs(a.loop.closed_loop_mobility(W, a.recommended_gain)))
    assert a.attenuation.resonance_peak_db == pytest.approx(20 * math.log10(peak), abs=1e-3)
    assert a.attenuation.mean_square_db > 5.0


def test_ideal_velocity_feedback_attenuation_closed_form() -> None:
    # ideal velocity feedback: T = G / (1 + g/c) exactly at resonance and
    # the peak reduction is 20 log10(1 + g/c) (Eq. 3b)
    loop = vs.make_physical_loop("velocity", 2.9, 4800.0, 36.0)
    g = 3.0  # g/c_crit
    fn = loop.plant.natural_frequency_hz
    att = attenuation(loop, g, (0.01 * fn, 100 * fn))
    g_over_c = g / loop.plant.zeta
    assert att.resonance_peak_db == pytest.approx(20 * math.log10(1 + g_over_c), rel=1e-6)


def test_strategies_match_the_core_engine(rational: Path) -> None:
    a = analyse(load_rig(rational))
    by_n = {s.integrators: s for s in a.strategies}
    assert [by_n[n].feedback for n in (0, 1, 2)] == ["acceleration", "velocity", "displacement"]
    assert by_n[1].max_gain_si == pytest.approx(a.max_gain_si, rel=1e-12)
    acc = vs.stability_limits(vs.make_physical_loop(
        "acceleration", 2.9, 4800.0, 36.0, highpass_hz=(1.0,), lowpass_hz=(3000.0,)))
    assert by_n[0].max_gain_si == pytest.approx(acc.max_gain_si, rel=1e-12)
    assert by_n[0].si_unit == "kg" and by_n[2].si_unit == "N/m"
    disp = vs.stability_limits(vs.make_physical_loop(
        "displacement", 2.9, 4800.0, 36.0, highpass_hz=(1.0, 0.1, 0.1), lowpass_hz=(3000.0,)))
    assert by_n[2].max_gain_si == pytest.approx(disp.max_gain_si, rel=1e-12)
    # the paper's conclusion for this rig: velocity feedback buys the most
    assert a.best_strategy is not None and a.best_strategy.feedback == "velocity"


def test_corner_changes(rational: Path) -> None:
    rig = load_rig(rational)
    a = analyse(rig)
    assert a.max_gain_si is not None
    integ = [c for c in a.corner_changes if c.label == "integrator"]
    halved = next(c for c in integ if c.factor == 0.5)
    ref = vs.stability_limits(vs.make_physical_loop(
        "velocity", 2.9, 4800.0, 36.0, highpass_hz=(1.0, 0.05), lowpass_hz=(3000.0,)))
    assert halved.max_gain_si == pytest.approx(ref.max_gain_si, rel=1e-12)
    assert halved.change_percent == pytest.approx(100 * (ref.max_gain_si / a.max_gain_si - 1))
    # lowering a high-pass corner raises the limit: negative elasticity
    for c in a.corner_changes:
        if c.label in ("integrator", "charge amplifier"):
            assert c.elasticity is not None and c.elasticity < 0
    best = max(a.corner_changes, key=lambda c: c.change_percent or -math.inf)
    assert a.best_change == best
    assert "best change" in to_text(a)


def test_default_rig_from_measured_data_matches_its_generating_model() -> None:
    rig = load_rig()
    a = analyse(rig)
    assert a.assessable and a.limits.method == "measured-data"
    pa = DEVICES[0]
    chain = []
    for e in rig.chain:
        chain.extend(pa.elements if e.type == "measured" else (e,))
    truth = vs.stability_limits(rig.with_chain(tuple(chain)).loop())
    assert a.max_gain_si == pytest.approx(truth.max_gain_si, rel=0.03)
    assert a.critical_frequency_hz == pytest.approx(truth.critical_frequency_hz, rel=0.03)
    assert a.attenuation is not None and a.attenuation.method.startswith("trapezoid")
    assert a.attenuation.band_hz == (0.1, 500.0)
    assert a.achieved_gain_margin_db == pytest.approx(6.0, abs=1e-9)
    with pytest.raises(ParameterError, match="inside the measured range"):
        analyse(rig, band_hz=(0.001, 10.0))


def test_measured_open_loop_comparison() -> None:
    a = analyse(load_rig())
    c = compare_open_loop(a.loop, read_response(data_dir() / "section5_open_loop.csv"))
    assert c.gain_fitted
    assert c.gain_si == pytest.approx(OPEN_LOOP_GAIN_SI, rel=0.03)
    assert c.rms_relative_difference < 0.05
    assert c.measured_max_gain_si == pytest.approx(a.max_gain_si, rel=0.05)
    given = compare_open_loop(a.loop, read_response(data_dir() / "section5_open_loop.csv"),
                              OPEN_LOOP_GAIN_SI)
    assert not given.gain_fitted and given.gain_si == pytest.approx(OPEN_LOOP_GAIN_SI)
