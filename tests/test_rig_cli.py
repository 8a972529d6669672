"""``vibstab analyse`` and ``vibstab fit`` (issue 5)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from vibstab.cli import main
from vibstab.rig.rigfile import data_dir


def _json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict:  # type: ignore[type-arg]
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)  # type: ignore[no-any-return]


def _fails(capsys: pytest.CaptureFixture[str], argv: list[str], words: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert words in err


def test_analyse_default_rig_json(capsys: pytest.CaptureFixture[str]) -> None:
    out = _json(capsys, ["analyse", "--json"])
    for key in ("max_gain_si", "si_unit", "critical_frequency_hz", "recommended_gain_si",
                "gain_margin_db", "attenuation_db"):
        assert key in out
    assert out["si_unit"] == "N s/m" and out["feedback"] == "velocity"
    assert out["assessable"] is True
    assert out["recommended_gain_si"] == pytest.approx(out["max_gain_si"] / 10 ** (6 / 20))
    assert out["attenuation_db"]["mean_square"] > 10
    assert out["best_strategy"] == "velocity"
    assert out["best_change"]["change_percent"] > 0
    assert len(out["strategies"]) == 3


def test_analyse_text_figures_and_overlay(capsys: pytest.CaptureFixture[str],
                                          tmp_path: Path) -> None:
    argv = ["analyse", str(data_dir() / "section5_rig.toml"), "--gain-margin-db", "10",
            "--out", str(tmp_path), "--measured-open-loop",
            str(data_dir() / "section5_open_loop.csv")]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "max gain" in text and "N s/m" in text and "recommended gain" in text
    assert "measured open loop" in text
    for name in ("nyquist.png", "mobility.png", "bode.png", "nyquist_measured.png"):
        assert (tmp_path / name).stat().st_size > 1000


def test_analyse_gain_margin_and_band(capsys: pytest.CaptureFixture[str]) -> None:
    out = _json(capsys, ["analyse", "--gain-margin-db", "12", "--band-hz", "1,100", "--json"])
    assert out["recommended_gain_si"] == pytest.approx(out["max_gain_si"] / 10 ** (12 / 20))
    assert out["attenuation_db"]["band_hz"] == [1.0, 100.0]


def test_analyse_cannot_assess(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    # a measured amplifier known only above 2 Hz: the 0.6 Hz crossing may lie below it
    src = (data_dir() / "power_amp.csv").read_text().splitlines()
    head = [ln for ln in src if ln.startswith("#") or ln.startswith("frequency_hz")]
    rows = [ln for ln in src if ln[:1].isdigit() and float(ln.split(",")[0]) >= 2.0]
    (tmp_path / "power_amp.csv").write_text("\n".join(head + rows) + "\n")
    rig = (data_dir() / "section5_rig.toml").read_text().replace("band_hz = [0.1, 500]",
                                                                 "band_hz = [2, 500]")
    (tmp_path / "rig.toml").write_text(rig)
    out = _json(capsys, ["analyse", str(tmp_path / "rig.toml"), "--json"])
    assert out["assessable"] is False
    assert out["max_gain_si"] is None and out["recommended_gain_si"] is None
    assert "cannot assess" in out["reason"]
    assert main(["analyse", str(tmp_path / "rig.toml")]) == 0
    assert "cannot assess" in capsys.readouterr().out


def test_analyse_bad_inputs(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    _fails(capsys, ["analyse", str(tmp_path / "none.toml")], "none.toml' not found")
    (tmp_path / "bad.toml").write_text("[plant]\nmass_kg = 0\n[sensor]\nquantity='velocity'\n")
    _fails(capsys, ["analyse", str(tmp_path / "bad.toml")], "bad.toml: [plant] mass_kg")
    (tmp_path / "amp.csv").write_text("frequency_hz,real,imag\n1,1,0\n2,x,0\n")
    text = (data_dir() / "section5_rig.toml").read_text().replace("power_amp.csv", "amp.csv")
    (tmp_path / "r.toml").write_text(text)
    _fails(capsys, ["analyse", str(tmp_path / "r.toml")], "amp.csv, row 3: real is not a number")
    _fails(capsys, ["analyse", "--gain-margin-db", "-3"], "--gain-margin-db")
    _fails(capsys, ["analyse", "--band-hz", "5"], "--band-hz")
    _fails(capsys, ["analyse", "--measured-gain-si", "10"], "--measured-open-loop")


def test_fit_json_and_plot(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    png = tmp_path / "fit.png"
    out = _json(capsys, ["fit", str(data_dir() / "power_amp.csv"), "--model",
                         "highpass+lowpass", "--json", "--plot", str(png)])
    p = out["parameters"]
    assert p["highpass.corner_hz"]["unit"] == "Hz"
    assert abs(p["highpass.corner_hz"]["value"] - 0.3) < 3 * p["highpass.corner_hz"]["stderr"]
    assert abs(p["lowpass.corner_hz"]["value"] - 3000) < 3 * p["lowpass.corner_hz"]["stderr"]
    assert abs(p["gain"]["value"] - 5.0) < 3 * p["gain"]["stderr"]
    assert out["synthetic"] is True
    assert png.stat().st_size > 1000


def test_fit_text_with_delay(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["fit", str(data_dir() / "controller.csv"), "--model", "lowpass2+delay"]) == 0
    text = capsys.readouterr().out
    assert "delay.delay_s" in text and "[[chain]]" in text and "(synthetic)" in text


def test_fit_bad_inputs(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    _fails(capsys, ["fit", str(tmp_path / "none.csv")], "none.csv' not found")
    (tmp_path / "e.csv").write_text("# synthetic\n")
    _fails(capsys, ["fit", str(tmp_path / "e.csv")], "e.csv: the file is empty")
    (tmp_path / "d.csv").write_text("frequency_hz,real,imag\n1,1,0\n2,1,0\n1.5,1,0\n")
    _fails(capsys, ["fit", str(tmp_path / "d.csv")],
           "d.csv, row 4: frequency_hz is not increasing (1.5 after 2)")
    _fails(capsys, ["fit", str(data_dir() / "power_amp.csv"), "--model", "notch"], "--model")
