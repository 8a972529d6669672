"""``vibstab poles`` and ``vibstab simulate`` (issue 9, item 5)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import vibstab as vs
from vibstab.cli import main

LOOP = ["--feedback", "velocity", "--zeta", "0.05", "--highpass", "2", "--alpha", "10",
        "--delay", "0.05"]
RIG = ["--feedback", "velocity", "--mass", "2.9", "--stiffness", "4800", "--damping", "36",
       "--highpass-hz", "1,0.1", "--delay-s", "5e-4"]


def test_poles_json_matches_the_api(capsys):
    assert main(["poles", *LOOP, "--gain-fraction", "1.001", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0, delay=0.05)
    lim = vs.stability_limits(loop)
    ref = vs.closed_loop_poles(loop, 1.001 * lim.max_gain, limits=lim)
    assert d["gain"] == pytest.approx(1.001 * lim.max_gain, rel=1e-15)
    assert d["stable"] is False and d["certified"] is True
    assert d["method"] == ref.method
    assert [(p["real"], p["imag"]) for p in d["poles"]] == [(p.real, p.imag) for p in ref.poles]
    assert set(d["poles"][0]) == {"real", "imag", "damping_ratio", "frequency"}


def test_poles_physical_form(capsys):
    assert main(["poles", *RIG, "--gain-si", "50", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["gain_si"] == pytest.approx(50.0)
    assert {"real_per_s", "frequency_hz"} <= set(d["poles"][0])
    assert main(["poles", *RIG, "--gain-si", "50"]) == 0
    assert "f (Hz)" in capsys.readouterr().out


def test_simulate_json_and_files(capsys, tmp_path):
    assert main(["simulate", *LOOP, "--gain", "1", "--duration", "3", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert list(d)[:3] == ["gain", "input", "time"]
    assert d["time"][-1] == pytest.approx(3.0)
    # at least 50 samples per natural period
    assert d["time"][1] - d["time"][0] <= 1 / 50
    for name in ("sim.csv", "sim.png", "sim.nc"):
        assert main(["simulate", *LOOP, "--gain", "1", "--duration", "3", "--input",
                     "step", "--out", str(tmp_path / name)]) == 0
        assert (tmp_path / name).stat().st_size > 0
    data = np.loadtxt(tmp_path / "sim.csv", delimiter=",", skiprows=1)
    assert data.shape[1] == 5 and data[-1, 0] == pytest.approx(3.0)
    capsys.readouterr()
    assert main(["simulate", *RIG, "--gain-si", "30", "--duration", "0.2", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    t = d["time_s"]
    assert 0.2 <= t[-1] < 0.2 + (t[1] - t[0])


@pytest.mark.parametrize(("argv", "flag"), [
    (["poles", *LOOP, "--gain", "-1"], "--gain"),
    (["poles", *LOOP, "--gain", "nan"], "--gain"),
    (["poles", *LOOP], "--gain"),
    (["simulate", *LOOP, "--gain", "1", "--input", "kick"], "--input"),
    (["simulate", *LOOP, "--gain", "1", "--duration", "1e7"], "--duration"),
    (["simulate", *LOOP, "--gain", "1", "--out", "x.txt"], "--out"),
    (["poles", "--feedback", "velocity", "--zeta", "0.05", "--gain-fraction", "0.5"],
     "--gain-fraction"),
])
def test_bad_input_one_line_exit_2(capsys, argv, flag):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and flag in err and "Traceback" not in err


def test_limit_gain_reports_the_damping(capsys):
    # ideal velocity feedback: the damping ratio is zeta + g, beside the margins
    assert main(["limit", "--feedback", "velocity", "--zeta", "0.05", "--gain", "0.2",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["damping"]["damping_ratio"] == pytest.approx(0.25, rel=1e-12)
    assert d["damping"]["open_loop_damping_ratio"] == 0.05
    assert d["margins"]["gain"] == 0.2
    assert main(["limit", *RIG, "--gain-si", "50"]) == 0
    out = capsys.readouterr().out
    assert "closed-loop damping" in out and out.rstrip().endswith(" s")
