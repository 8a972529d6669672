"""``vibstab limit``: the JSON contract, the physical form, bad input (issue 2)."""

from __future__ import annotations

import json
import math
import subprocess
import sysconfig
from pathlib import Path

import pytest

import vibstab as vs
from vibstab.cli import main

# The paper's rig (Section 5): 2.9 kg on two mounts of 2.4 kN/m and 18 N s/m each
RIG_M, RIG_K, RIG_C = 2.9, 2 * 2.4e3, 2 * 18.0
RIG_FN = math.sqrt(RIG_K / RIG_M) / (2 * math.pi)
RIG_ZETA = RIG_C / (2 * math.sqrt(RIG_K * RIG_M))
RIG_CCRIT = 2 * math.sqrt(RIG_K * RIG_M)

REQUIRED = {
    "feedback",
    "gain_unit",
    "stable_for_all_gains",
    "max_gain",
    "critical_frequency",
    "stable_gain_intervals",
    "crossings",
    "approximation",
}


def run_json(capsys, *args):
    status = main(["limit", *args, "--json"])
    out, err = capsys.readouterr()
    assert status == 0, err
    assert err == ""
    return json.loads(out)


def test_json_fields_non_dimensional(capsys):
    out = run_json(capsys, "--feedback", "velocity", "--zeta", "0.05", "--highpass", "2",
                   "--alpha", "10")
    assert set(out) >= REQUIRED
    assert out["feedback"] == "velocity" and out["gain_unit"] == "g/c_crit"
    assert out["stable_for_all_gains"] is False
    lim = vs.stability_limits(vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0))
    assert out["max_gain"] == pytest.approx(lim.max_gain, rel=1e-15)
    assert out["critical_frequency"] == pytest.approx(lim.critical_frequency, rel=1e-15)
    assert out["stable_gain_intervals"] == [[0.0, out["max_gain"]]]
    assert out["crossings"] == [
        {"frequency": c.frequency, "real": c.real, "direction": c.direction}
        for c in lim.crossings
    ]
    approx = out["approximation"]
    assert {"max_gain", "critical_frequency", "source", "assumptions"} <= set(approx)
    assert approx["max_gain"] == 10.0 and approx["critical_frequency"] == pytest.approx(0.1)
    assert "Table 1" in approx["source"]
    for key in ("max_gain_si", "si_unit", "critical_frequency_hz"):
        assert key not in out
    # velocity also reports g/c = (g/c_crit) / zeta
    assert out["max_gain_g_per_c"] == pytest.approx(out["max_gain"] / 0.05, rel=1e-15)


def test_json_unbounded_interval_is_null(capsys):
    out = run_json(capsys, "--feedback", "velocity", "--zeta", "0.05", "--highpass", "1",
                   "--alpha", "10")
    assert out["stable_for_all_gains"] is True
    assert out["max_gain"] is None and out["critical_frequency"] is None
    assert out["stable_gain_intervals"] == [[0.0, None]]
    assert out["crossings"] == []


def test_json_no_approximation_for_a_general_chain(capsys):
    out = run_json(capsys, "--feedback", "velocity", "--zeta", "0.05", "--alpha", "10,20",
                   "--lowpass", "30")
    assert out["approximation"] is None
    assert out["max_gain"] > 0


def test_json_delay_is_table_3(capsys):
    out = run_json(capsys, "--feedback", "acceleration", "--zeta", "0.05", "--delay", "0.1")
    assert out["gain_unit"] == "g/m"
    assert out["approximation"]["max_gain"] == 1.0
    assert out["max_gain"] == pytest.approx(
        vs.stability_limits(vs.make_loop("acceleration", 0.05, delay=0.1)).max_gain, rel=1e-15
    )
    assert all(set(c) == {"frequency", "real", "direction"} for c in out["crossings"])


@pytest.mark.parametrize(
    ("feedback", "unit", "si_unit", "scale"),
    [
        ("acceleration", "g/m", "kg", RIG_M),
        ("velocity", "g/c_crit", "N s/m", RIG_CCRIT),
        ("displacement", "g/k", "N/m", RIG_K),
    ],
)
def test_physical_and_non_dimensional_forms_agree_on_the_rig(capsys, feedback, unit, si_unit,
                                                             scale):
    # a 1 Hz charge amplifier, a 0.1 Hz integrator, a 2 kHz low-pass and 50 us delay
    hp_hz, lp_hz, delay_s = (1.0, 0.1, 0.5), (2000.0,), 5e-5
    phys = run_json(capsys, "--feedback", feedback, "--mass", str(RIG_M), "--stiffness",
                    str(RIG_K), "--damping", str(RIG_C), "--highpass-hz",
                    ",".join(map(str, hp_hz)), "--lowpass-hz", ",".join(map(str, lp_hz)),
                    "--delay-s", str(delay_s))
    nondim = run_json(capsys, "--feedback", feedback, "--zeta", repr(RIG_ZETA), "--alpha",
                      ",".join(repr(RIG_FN / f) for f in hp_hz), "--lowpass",
                      ",".join(repr(f / RIG_FN) for f in lp_hz), "--delay",
                      repr(delay_s * RIG_FN))
    assert phys["gain_unit"] == nondim["gain_unit"] == unit
    assert phys["si_unit"] == si_unit
    assert phys["max_gain"] == pytest.approx(nondim["max_gain"], rel=1e-12)
    assert phys["critical_frequency"] == pytest.approx(nondim["critical_frequency"], rel=1e-12)
    assert len(phys["stable_gain_intervals"]) == len(nondim["stable_gain_intervals"])
    assert len(phys["crossings"]) == len(nondim["crossings"])
    for a, b in zip(phys["crossings"], nondim["crossings"], strict=True):
        assert a["frequency"] == pytest.approx(b["frequency"], rel=1e-12)
        assert a["real"] == pytest.approx(b["real"], rel=1e-12)
    assert phys["max_gain_si"] == pytest.approx(phys["max_gain"] * scale, rel=1e-14)
    assert phys["critical_frequency_hz"] == pytest.approx(
        phys["critical_frequency"] * RIG_FN, rel=1e-14
    )
    assert "max_gain_si" not in nondim


def test_rig_numbers(capsys):
    """The rig: f_n = 6.475 Hz, zeta = 0.1526, c_crit = 235.9 N s/m (hand-computed)."""
    out = run_json(capsys, "--feedback", "velocity", "--mass", "2.9", "--stiffness", "4800",
                   "--damping", "36", "--highpass-hz", "1,0.1")
    assert out["natural_frequency_hz"] == pytest.approx(6.4750295, rel=1e-7)
    assert out["zeta"] == pytest.approx(0.15256429, rel=1e-7)
    assert out["max_gain_si"] / out["max_gain"] == pytest.approx(235.96, rel=1e-4)


def test_text_output(capsys):
    assert main(["limit", "--feedback", "velocity", "--zeta", "0.05", "--highpass", "2",
                 "--alpha", "10"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert "max gain" in out and "g/c_crit" in out and "Table 1" in out
    assert "10.10298971" in out


BAD = [
    # (arguments, parameter named in the message)
    (["--feedback", "velocity", "--zeta", "abc"], "--zeta"),
    (["--feedback", "velocity", "--zeta", "-0.1"], "--zeta"),
    (["--feedback", "velocity", "--zeta", "0"], "--zeta"),
    (["--feedback", "velocity", "--zeta", "nan"], "--zeta"),
    (["--feedback", "velocity", "--zeta", "inf"], "--zeta"),
    (["--feedback", "speed", "--zeta", "0.1"], "--feedback"),
    (["--feedback", "velocity", "--zeta", "0.1", "--highpass", "2", "--alpha", "x"], "--alpha"),
    (["--feedback", "velocity", "--zeta", "0.1", "--highpass", "2", "--alpha", "-3"], "--alpha"),
    (["--feedback", "velocity", "--zeta", "0.1", "--highpass", "2", "--alpha", "0"], "--alpha"),
    (["--feedback", "velocity", "--zeta", "0.1", "--alpha", "inf"], "--alpha"),
    (["--feedback", "velocity", "--zeta", "0.1", "--highpass", "-1", "--alpha", "3"],
     "--highpass"),
    (["--feedback", "velocity", "--zeta", "0.1", "--highpass", "two", "--alpha", "3"],
     "--highpass"),
    (["--feedback", "velocity", "--zeta", "0.1", "--lowpass", "0"], "--lowpass"),
    (["--feedback", "velocity", "--zeta", "0.1", "--lowpass", "1,,2"], "--lowpass"),
    (["--feedback", "velocity", "--zeta", "0.1", "--delay", "-1"], "--delay"),
    (["--feedback", "velocity", "--zeta", "0.1", "--delay", "nan"], "--delay"),
    (["--feedback", "velocity", "--mass", "0", "--stiffness", "1", "--damping", "1"], "--mass"),
    (["--feedback", "velocity", "--mass", "1", "--stiffness", "-5", "--damping", "1"],
     "--stiffness"),
    (["--feedback", "velocity", "--mass", "1", "--stiffness", "5", "--damping", "inf"],
     "--damping"),
    (["--feedback", "velocity", "--mass", "1", "--stiffness", "5"], "--damping"),
    (["--feedback", "velocity", "--mass", "1", "--stiffness", "5", "--damping", "1",
      "--highpass-hz", "-1"], "--highpass-hz"),
    (["--feedback", "velocity", "--mass", "1", "--stiffness", "5", "--damping", "1",
      "--delay-s", "abc"], "--delay-s"),
    # mixing the physical and the non-dimensional forms
    (["--feedback", "velocity", "--mass", "1", "--stiffness", "5", "--damping", "1",
      "--zeta", "0.1"], "--zeta"),
    (["--feedback", "velocity", "--zeta", "0.1", "--highpass-hz", "1"], "--highpass-hz"),
]


@pytest.mark.parametrize(("args", "name"), BAD, ids=[" ".join(a[2:]) for a, _ in BAD])
def test_bad_input_is_one_line_naming_the_parameter(capsys, args, name):
    status = main(["limit", *args])
    out, err = capsys.readouterr()
    assert status == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert name in lines[0]
    assert "must be" in lines[0]  # the allowed range follows
    assert "Traceback" not in err


def test_zeta_zero_says_why(capsys):
    assert main(["limit", "--feedback", "velocity", "--zeta", "0"]) == 2
    err = capsys.readouterr().err
    assert "> 0" in err and "imaginary axis" in err


def test_missing_feedback_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["limit", "--zeta", "0.1"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--feedback" in err and len(err.strip().splitlines()) == 1


def _console_script() -> str:
    scripts = Path(sysconfig.get_path("scripts"))
    exe = scripts / "vibstab"
    if not exe.exists():  # pragma: no cover - e.g. a non-installed checkout
        pytest.skip("the vibstab console script is not installed")
    return str(exe)


def test_console_script_subprocess():
    exe = _console_script()
    ok = subprocess.run(
        [exe, "limit", "--feedback", "displacement", "--zeta", "0.05", "--highpass", "3",
         "--alpha", "100", "--json"],
        capture_output=True, text=True, check=False, timeout=60,
    )
    assert ok.returncode == 0, ok.stderr
    out = json.loads(ok.stdout)
    assert out["gain_unit"] == "g/k" and out["approximation"]["max_gain"] == 8.0
    assert out["max_gain"] == pytest.approx(8.0, rel=0.02)
    bad = subprocess.run(
        [exe, "limit", "--feedback", "velocity", "--zeta", "-1"],
        capture_output=True, text=True, check=False, timeout=60,
    )
    assert bad.returncode == 2
    assert bad.stdout == "" and len(bad.stderr.strip().splitlines()) == 1
    assert "--zeta" in bad.stderr and "Traceback" not in bad.stderr
