"""Limits from measured data against the analytic model sampled densely (issue 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vibstab as vs
from vibstab.errors import CannotAssessError, ModelError
from vibstab.rig import Measured, MeasuredLimits, loop_limits, measured_limits
from vibstab.rig.measured_limits import _analytic_factors, sup_magnitude


def _section5(hp_hz: tuple[float, ...] = (1.0, 0.1), lp_hz: tuple[float, ...] = ()) -> vs.Loop:
    return vs.make_physical_loop("velocity", 2.9, 4800.0, 36.0, highpass_hz=hp_hz,
                                 lowpass_hz=lp_hz)


def _sampled(block: vs.Block, fn: float, f_lo: float, f_hi: float, per_decade: int = 20
             ) -> Measured:
    f = np.geomspace(f_lo, f_hi, int(per_decade * math.log10(f_hi / f_lo)) + 1)
    return Measured(f / fn, block.response(f / fn), "sampled", fn)


@pytest.mark.parametrize(
    ("block_kind", "corner_hz", "per_decade", "rtol"),
    [
        ("lowpass", 3000.0, 20, 1e-3),
        ("highpass", 0.3, 20, 1e-3),
        ("highpass", 0.3, 80, 1e-4),
    ],
)
def test_measured_block_matches_analytic(block_kind: str, corner_hz: float, per_decade: int,
                                         rtol: float) -> None:
    base = _section5(lp_hz=(10000.0,))
    fn = base.plant.natural_frequency_hz
    block: vs.Block = (vs.LowPass.from_corner_hz(corner_hz, fn) if block_kind == "lowpass"
                       else vs.HighPass.from_corner_hz(corner_hz, fn))
    exact = vs.stability_limits(vs.Loop(base.plant, "velocity", (*base.chain, block)))
    m = _sampled(block, fn, 0.02, 2e4, per_decade)
    lim = measured_limits(vs.Loop(base.plant, "velocity", (*base.chain, m)))
    assert lim.assessable
    assert exact.max_gain is not None and lim.max_gain is not None
    assert lim.max_gain == pytest.approx(exact.max_gain, rel=rtol)
    assert lim.critical_frequency == pytest.approx(exact.critical_frequency, rel=10 * rtol)
    assert lim.max_gain_si == pytest.approx(exact.max_gain_si, rel=rtol)
    # every exact crossing inside the measured range is found, with its direction
    inside = [c for c in exact.crossings if lim.frequency_range[0] < c.frequency
              < lim.frequency_range[1]]
    assert len(lim.crossings) == len(inside)
    for a, b in zip(lim.crossings, inside, strict=True):
        assert a.direction == b.direction
        assert a.real == pytest.approx(b.real, rel=10 * rtol)


def test_measured_with_delay_in_analytic_part() -> None:
    # acceleration feedback with a delay: several crossings, exact engine vs data
    plant = vs.Plant.physical(2.9, 4800.0, 36.0)
    fn = plant.natural_frequency_hz
    lp = vs.LowPass.from_corner_hz(200.0, fn)
    chain = (vs.HighPass.from_corner_hz(0.5, fn), vs.Delay.from_seconds(2e-3, fn))
    exact = vs.stability_limits(vs.Loop(plant, "velocity", (*chain, lp)))
    m = _sampled(lp, fn, 0.01, 1e5, 50)
    lim = measured_limits(vs.Loop(plant, "velocity", (*chain, m)))
    assert lim.assessable and exact.max_gain is not None
    assert lim.max_gain == pytest.approx(exact.max_gain, rel=1e-3)
    # the delay turns the phase many times between samples: no crossing is missed
    n = len(exact.crossings)
    assert len(lim.crossings) >= n
    for a, b in zip(lim.crossings[:n], exact.crossings, strict=True):
        assert a.frequency == pytest.approx(b.frequency, rel=1e-3)
        assert a.direction == b.direction


def test_cannot_assess_when_crossing_may_lie_below_range() -> None:
    base = _section5()
    fn = base.plant.natural_frequency_hz
    hp = vs.HighPass.from_corner_hz(0.3, fn)
    m = _sampled(hp, fn, 2.0, 2e4)  # the 0.6 Hz crossing lies below the data
    lim = measured_limits(vs.Loop(base.plant, "velocity", (*base.chain, m)))
    assert not lim.assessable
    assert lim.max_gain is None and lim.max_gain_si is None
    assert "cannot assess" in lim.reason and "below" in lim.reason
    exact = vs.stability_limits(vs.Loop(base.plant, "velocity", (*base.chain, hp)))
    # the answer is a lower bound, never a guess: the true limit lies above it
    assert exact.max_gain is not None and lim.gain_checked_up_to <= exact.max_gain
    assert lim.is_stable(0.5 * lim.gain_checked_up_to) is True
    assert lim.is_stable(1.01 * lim.gain_checked_up_to) is None
    with pytest.raises(CannotAssessError):
        lim.require_assessable()


def test_gain_margin_and_stability_from_data() -> None:
    base = _section5()
    fn = base.plant.natural_frequency_hz
    m = _sampled(vs.HighPass.from_corner_hz(0.3, fn), fn, 0.01, 1e4)
    lim = measured_limits(vs.Loop(base.plant, "velocity", (*base.chain, m)))
    assert isinstance(lim, MeasuredLimits) and lim.max_gain is not None
    g = lim.max_gain / 2.0
    assert lim.gain_margin(g) == pytest.approx(2.0)
    assert lim.is_stable(0.99 * lim.max_gain) is True
    assert lim.is_stable(1.01 * lim.max_gain) is False


def test_sup_magnitude_against_dense_sampling() -> None:
    loop = _section5(lp_hz=(3000.0,))
    f = _analytic_factors(loop)
    for a, b in [(0.0, 0.05), (0.05, 2.0), (0.9, 1.1), (300.0, math.inf)]:
        top = b if math.isfinite(b) else 1e9
        bottom = a if a > 0 else 1e-9
        w = np.geomspace(bottom, top, 200001)
        dense = float(np.max(np.abs(loop.l0(w))))
        got = sup_magnitude(f, a, b)
        assert dense <= got <= dense * (1 + 1e-6)


def test_dispatch_and_refusals() -> None:
    loop = _section5()
    assert isinstance(loop_limits(loop), vs.StabilityLimits)
    with pytest.raises(ModelError, match="no measured block"):
        measured_limits(loop)
    fn = loop.plant.natural_frequency_hz
    m1 = _sampled(vs.HighPass.from_corner_hz(0.3, fn), fn, 0.01, 1.0)
    m2 = _sampled(vs.HighPass.from_corner_hz(0.3, fn), fn, 2.0, 10.0)
    with pytest.raises(ModelError, match="do not overlap"):
        measured_limits(vs.Loop(loop.plant, "velocity", (m1, m2)))
    # the core engine refuses measured loops; the rig layer dispatches
    with pytest.raises(ModelError):
        vs.stability_limits(vs.Loop(loop.plant, "velocity", (m1,)))
    assert isinstance(loop_limits(vs.Loop(loop.plant, "velocity", (m1,))), MeasuredLimits)


def test_rig_with_measured_csv_matches_analytic_rig(tmp_path: object) -> None:
    # a CSV generated from an analytic low-pass, in a rig file, gives the analytic
    # rig's limit within the interpolation error (both crossings inside the range)
    from pathlib import Path

    from vibstab.rig import load_rig, write_response

    assert isinstance(tmp_path, Path)
    f = np.geomspace(0.01, 1e4, 6 * 30 + 1)
    h = 1.0 / (1.0 + 1j * f / 40.0)
    write_response(tmp_path / "lp.csv", f, h, ["synthetic: 40 Hz low-pass"])
    head = ("[plant]\nmass_kg = 2.9\nstiffness_n_per_m = 4800\ndamping_ns_per_m = 36\n"
            "[sensor]\nquantity = 'acceleration'\n[[chain]]\ntype = 'highpass'\ncorner_hz = 1\n"
            "[[chain]]\ntype = 'integrator'\ncorner_hz = 0.1\n"
            "[[chain]]\ntype = 'lowpass'\ncorner_hz = 60\n")
    (tmp_path / "a.toml").write_text(head + "[[chain]]\ntype = 'lowpass'\ncorner_hz = 40\n")
    (tmp_path / "m.toml").write_text(head + "[[chain]]\ntype = 'measured'\nfile = 'lp.csv'\n")
    exact = vs.stability_limits(load_rig(tmp_path / "a.toml").loop())
    lim = measured_limits(load_rig(tmp_path / "m.toml").loop())
    assert lim.assessable and exact.max_gain_si is not None
    assert len(lim.crossings) == len(exact.crossings) == 2
    # linear interpolation over h = ln(10)/30 in ln f: phase and log-magnitude errors
    # up to h^2/8 * max|d2/dx2| ~ 4e-4 for a first-order shape
    assert lim.max_gain_si == pytest.approx(exact.max_gain_si, rel=1e-3)
    for a, b in zip(lim.crossings, exact.crossings, strict=True):
        assert a.gain == pytest.approx(b.gain, rel=1e-3)
