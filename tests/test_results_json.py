"""``to_dict()`` writes exactly the JSON the CLI wrote before it (issue 8, item 3).

The references below are the hand-written serialisers that ``cli/cmd_limit.to_json``,
``margins_json`` and ``rig/analysis._to_dict`` were before the results serialised
themselves, copied here as the contract: the dumps must agree byte for byte (key
order included).
"""

import json
import math
from pathlib import Path

import pytest

import vibstab as vs
from vibstab.cli import main
from vibstab.rig.analysis import analyse
from vibstab.rig.measured_limits import MeasuredLimits
from vibstab.rig.rigfile import data_dir, load_rig


def _num(x):
    return None if x is None or not math.isfinite(x) else x


def ref_limits(lim, loop):
    approx = lim.approximation
    out = {
        "feedback": lim.feedback,
        "gain_unit": lim.gain_unit,
        "zeta": loop.plant.zeta,
        "chain": [b.label() for b in loop.chain],
        "stable_for_all_gains": lim.stable_for_all_gains,
        "max_gain": _num(lim.max_gain),
        "critical_frequency": _num(lim.critical_frequency),
        "stable_gain_intervals": [[lo, _num(hi)] for lo, hi in lim.stable_gain_intervals],
        "crossings": [
            {"frequency": c.frequency, "real": c.real, "direction": c.direction}
            for c in lim.crossings
        ],
        "method": lim.method,
        "accuracy": lim.accuracy,
        "gain_checked_up_to": _num(lim.gain_checked_up_to),
        "low_frequency_limit": lim.low_frequency_limit.real,
        "high_frequency_magnitude": _num(lim.high_frequency_magnitude),
        "approximation": None,
    }
    if lim.feedback == "velocity" and lim.max_gain is not None:
        out["max_gain_g_per_c"] = lim.max_gain / loop.plant.zeta
    if approx is not None:
        out["approximation"] = {
            "max_gain": approx.max_gain,
            "critical_frequency": approx.critical_frequency,
            "stable_for_all_gains": approx.stable_for_all_gains,
            "source": approx.source,
            "assumptions": approx.assumptions,
        }
    if loop.plant.is_physical:
        out["si_unit"] = loop.si_unit
        out["natural_frequency_hz"] = loop.plant.natural_frequency_hz
        out["max_gain_si"] = _num(lim.max_gain_si)
        out["critical_frequency_hz"] = _num(lim.critical_frequency_hz)
    return out


def ref_margins(m):
    return {
        "gain": m.gain,
        "stable": m.stable,
        "gain_margin": _num(m.gain_margin),
        "gain_margin_db": _num(m.gain_margin_db),
        "lower_gain_margin": _num(m.lower_gain_margin),
        "phase_margin_deg": _num(m.phase_margin_deg),
        "crossover_frequency": _num(m.crossover_frequency),
        "delay_margin": _num(m.delay_margin),
    }


def _att(a):
    if a is None:
        return None
    return {"resonance_peak": a.resonance_peak_db, "mean_square": a.mean_square_db,
            "band_hz": list(a.band_hz), "method": a.method}


def ref_analysis(a):
    lim = a.limits
    rig = a.rig
    out = {
        "rig": rig.name,
        "source": rig.source,
        "mass_kg": rig.mass_kg,
        "stiffness_n_per_m": rig.stiffness_n_per_m,
        "damping_ns_per_m": rig.damping_ns_per_m,
        "natural_frequency_hz": rig.natural_frequency_hz,
        "zeta": a.loop.plant.zeta,
        "sensor": rig.sensor,
        "feedback": a.loop.feedback,
        "chain": [e.label() for e in rig.chain],
        "assessable": a.assessable,
        "reason": a.reason,
        "method": lim.method,
        "si_unit": a.si_unit,
        "gain_unit": a.loop.gain_unit,
        "max_gain": _num(lim.max_gain),
        "max_gain_si": a.max_gain_si,
        "critical_frequency_hz": a.critical_frequency_hz,
        "gain_margin_db": a.gain_margin_db,
        "recommended_gain": a.recommended_gain,
        "recommended_gain_si": a.recommended_gain_si,
        "achieved_gain_margin_db": a.achieved_gain_margin_db,
        "phase_margin_deg": a.phase_margin_deg,
        "damping_ratio": a.damping_ratio,  # issue 9: the plant mode at the recommended gain
        "mode_frequency_hz": a.mode_frequency_hz,
        "settling_time_s": a.settling_time_s,
        "attenuation_db": _att(a.attenuation),
        "stable_gain_intervals_si": [
            [a.loop.gain_to_si(lo), None if hi is None or not math.isfinite(hi)
             else a.loop.gain_to_si(hi)] for lo, hi in lim.stable_gain_intervals],
        "strategies": [
            {"integrators": s.integrators, "feedback": s.feedback, "si_unit": s.si_unit,
             "max_gain_si": s.max_gain_si, "critical_frequency_hz": s.critical_frequency_hz,
             "recommended_gain_si": s.recommended_gain_si,
             "attenuation_db": _att(s.attenuation), "note": s.note}
            for s in a.strategies],
        "best_strategy": None if a.best_strategy is None else a.best_strategy.feedback,
        "corner_changes": [
            {"element": c.element, "label": c.label, "parameter": c.parameter,
             "old_value": c.old_value, "new_value": c.new_value, "factor": c.factor,
             "max_gain_si": c.max_gain_si, "change_percent": c.change_percent,
             "elasticity": c.elasticity} for c in a.corner_changes],
        "best_change": None,
    }
    if isinstance(lim, MeasuredLimits):
        rng = lim.frequency_range_hz
        out["measured_range_hz"] = None if rng is None else list(rng)
        out["gain_checked_up_to_si"] = _num(a.loop.gain_to_si(lim.gain_checked_up_to))
        # added by issue 15 (new keys after the old ones; none renamed)
        out["max_gain_si_interval"] = (None if lim.max_gain_si_interval is None
                                       else list(lim.max_gain_si_interval))
        out["critical_frequency_hz_interval"] = (
            None if lim.critical_frequency_hz_interval is None
            else list(lim.critical_frequency_hz_interval))
        out["outside"] = lim.outside
        out["assumption"] = lim.assumption
        out["warnings"] = list(lim.warnings)
    if a.best_change is not None:
        c = a.best_change
        out["best_change"] = {"element": c.element, "label": c.label, "parameter": c.parameter,
                              "new_value": c.new_value, "max_gain_si": c.max_gain_si,
                              "change_percent": c.change_percent}
    return out


def _finite(x):
    """As ``vibstab analyse`` writes it: every non-finite float as null."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_finite(v) for v in x]
    return x


LOOPS = [
    vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0),
    vs.make_loop("velocity", 0.05, highpass=1, alpha=10.0),  # stable for all gains
    vs.make_loop("acceleration", 0.05, highpass=1, alpha=10.0),  # Eq. 6a approximation
    vs.make_loop("acceleration", 0.05, delay=0.1),  # neutral type
    vs.make_loop("velocity", 0.05, delay=0.1, lowpass=[20.0]),
    vs.make_loop("displacement", 0.05, highpass=3, alpha=10.0),
    vs.make_physical_loop("velocity", 1.0, 1000.0, 2.0, highpass_hz=[0.5],
                          lowpass_hz=[300.0]),
    vs.make_physical_loop("acceleration", 1.0, 1000.0, 2.0, highpass_hz=[0.5],
                          delay_s=0.001),
]


@pytest.mark.parametrize("loop", LOOPS, ids=lambda lp: lp.describe())
def test_limits_and_margins_json_unchanged(loop):
    lim = vs.stability_limits(loop)
    assert json.dumps(lim.to_dict(), indent=2) == json.dumps(ref_limits(lim, loop), indent=2)
    for g in (0.5, 3.0):
        m = vs.margins(loop, g, lim)
        assert json.dumps(m.to_dict()) == json.dumps(ref_margins(m))


def test_cli_limit_json_is_to_dict(capsys):
    from vibstab.cli.cmd_poles import damping_dict

    args = ["--feedback", "velocity", "--zeta", "0.05", "--highpass", "2", "--alpha", "10",
            "--gain", "1"]
    assert main(["limit", *args, "--json"]) == 0
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0)
    lim = vs.stability_limits(loop)
    ref = ref_limits(lim, loop)
    ref["margins"] = ref_margins(vs.margins(loop, 1.0, lim))
    ref["damping"] = damping_dict(vs.plant_mode(loop, 1.0), loop)  # issue 9
    assert capsys.readouterr().out == json.dumps(ref, indent=2) + "\n"


def _analytic_rig(tmp_path: Path) -> Path:
    text = (data_dir() / "section5_rig_10hz.toml").read_text()
    start = text.index('[[chain]]\nname = "power amplifier"')
    end = text.index("[analysis]")
    path = tmp_path / "rig.toml"
    path.write_text(text[:start] + text[end:])
    return path


@pytest.mark.parametrize("which", ["default", "10hz", "analytic"])
def test_analysis_json_unchanged(which, tmp_path):
    path = {"default": None, "10hz": data_dir() / "section5_rig_10hz.toml",
            "analytic": None}[which]
    if which == "analytic":
        path = _analytic_rig(tmp_path)
    a = analyse(load_rig(path))
    if which == "analytic":
        assert a.loop.is_analytic
    got = json.dumps(a.to_dict(), indent=2, allow_nan=False)
    assert got == json.dumps(_finite(ref_analysis(a)), indent=2, allow_nan=False)


def test_measured_limits_to_dict():
    a = analyse(load_rig(None))
    lim = a.limits
    assert isinstance(lim, MeasuredLimits)
    d = json.loads(json.dumps(lim.to_dict(), allow_nan=False))
    assert d["max_gain"] == lim.max_gain and d["method"] == "measured-data"
    assert d["frequency_range_hz"] == list(lim.frequency_range_hz)
    assert d["max_gain_si"] == pytest.approx(lim.loop.gain_to_si(lim.max_gain), rel=1e-15)
    assert "loop" not in d and d["stable_for_all_gains"] is False
