"""Fits that cannot silently fail (issue 15 item 4, issue 10 item 3).

The data come from ``tests/_frgen.py``, written apart from vibstab.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import _frgen as g
from vibstab.cli import main
from vibstab.errors import ParameterError
from vibstab.rig import FrequencyResponse, read_response
from vibstab.rig.csvfile import write_response
from vibstab.rig.fit import fit_response
from vibstab.rig.rigfile import data_dir


def _delay_data(model: str, seed: int, per_decade: float = 20.0,
                sigma: float = 0.01) -> FrequencyResponse:
    parts = [g.delay(5e-4)]
    if model == "lowpass2+delay":
        parts.insert(0, g.lowpass2(1000.0, 0.7))
    f = g.log_grid(1.0, 2e4, per_decade)
    return FrequencyResponse(f, g.sample_complex(g.product(*parts), f, sigma, seed), "gen")


TRUTH = {"delay": {"gain": 1.0, "delay.delay_s": 5e-4},
         "lowpass2+delay": {"gain": 1.0, "lowpass2.corner_hz": 1000.0,
                            "lowpass2.damping": 0.7, "delay.delay_s": 5e-4}}


@pytest.mark.parametrize("model", ["delay", "lowpass2+delay"])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_issue15_delay_recovered_within_three_standard_errors(model: str, seed: int) -> None:
    # 500 us at 20 points per decade over 1-20 kHz with 1 % noise: the phase turns by up
    # to 390 degrees between the top samples; the old start (plain unwrap) gave 255 us
    fit = fit_response(_delay_data(model, seed), model)
    for name, value in TRUTH[model].items():
        assert abs(fit[name].value - value) <= 3.0 * fit[name].stderr, (name, fit[name])
    assert fit.residual_rms == pytest.approx(0.01, rel=0.25)
    # and the aliasing is said, though the estimate is right
    assert any("more than 180 degrees between samples" in w for w in fit.warnings)
    assert not any("systematic" in w or "ill-determined" in w for w in fit.warnings)
    assert fit.starts >= 3


def test_dense_delay_data_give_no_warning() -> None:
    fit = fit_response(_delay_data("lowpass2+delay", 4, per_decade=200.0), "lowpass2+delay")
    assert fit.warnings == ()
    assert abs(fit["delay.delay_s"].value - 5e-4) <= 3 * fit["delay.delay_s"].stderr


def test_wrong_minimum_is_flagged() -> None:
    # a model that cannot fit the data: the residual is systematic, and said so
    f = g.log_grid(1.0, 2e4, 20)
    h = g.sample_complex(g.product(g.lowpass2(1000.0, 0.2), g.delay(5e-4)), f, 0.01, 9)
    fit = fit_response(FrequencyResponse(f, h, "gen"), "lowpass+delay")
    assert any("systematic" in w for w in fit.warnings)
    assert any("residual is large" in w for w in fit.warnings)


def test_small_systematic_misfit_is_flagged() -> None:
    # a second pole at 30 kHz left out: 6 % rms misfit against 0.2 % noise
    f = g.log_grid(1.0, 1e4, 20)
    h = g.sample_complex(g.product(g.lowpass(300.0), g.lowpass(3e4)), f, 0.002, 9)
    fit = fit_response(FrequencyResponse(f, h), "lowpass")
    assert fit.residual_rms < 0.1
    assert any("systematic" in w for w in fit.warnings)
    # the right model: no warning
    assert fit_response(FrequencyResponse(f, h), "lowpass+lowpass").warnings == ()


@pytest.mark.parametrize("db", [4000.0, -400.0])
def test_degenerate_levels_are_errors(db: float) -> None:
    f = np.geomspace(1.0, 1e3, 20)
    r = FrequencyResponse(f, np.full(f.size, 10 ** (db / 20.0), dtype=complex), "flat.csv")
    with pytest.raises(ParameterError, match=r"response magnitude must be within \+/-300 dB"):
        fit_response(r, "lowpass")


def test_large_but_sane_levels_fit_exactly() -> None:
    # the data are normalised internally: 250 dB of gain is fitted like 0 dB
    f = g.log_grid(1.0, 1e4, 20)
    h = 10 ** 12.5 * g.lowpass(300.0)(f)
    fit = fit_response(FrequencyResponse(f, h), "lowpass")
    assert fit["gain"].value == pytest.approx(10 ** 12.5, rel=1e-9)
    assert fit["lowpass.corner_hz"].value == pytest.approx(300.0, rel=1e-9)
    assert all(p.stderr > 0.0 for p in fit.parameters)


def test_overparametrised_model_is_flagged() -> None:
    # issue 10: power_amp.csv with highpass+highpass+lowpass2 gave a 2e-05 Hz corner and a
    # damping of 27 as rig-file entries without a word
    fit = fit_response(read_response(data_dir() / "power_amp.csv"),
                       "highpass+highpass+lowpass2")
    text = " ".join(fit.warnings)
    assert "highpass#2.corner_hz" in text and "bound" in text
    assert "lowpass2.corner_hz and lowpass2.damping are ill-determined" in text
    assert "# WARNING" in fit.chain_toml()


def test_outlier_in_a_short_file_is_flagged() -> None:
    f = np.array([10.0, 100.0, 1000.0, 10000.0])
    h = g.lowpass(1000.0)(f)
    h[2] *= 2.0
    fit = fit_response(FrequencyResponse(f, h), "lowpass")
    assert any("residual is large" in w for w in fit.warnings)


def test_stated_noise_flags_excess_residual() -> None:
    f = g.log_grid(1.0, 1e4, 20)
    h = g.sample_complex(g.lowpass(300.0), f, 0.03, 5)
    fit = fit_response(FrequencyResponse(f, h), "lowpass", noise=0.01)
    assert any("stated noise" in w for w in fit.warnings)
    ok = fit_response(FrequencyResponse(f, h), "lowpass", noise=0.03)
    assert ok.warnings == ()


def test_delay_at_its_bound_is_flagged() -> None:
    # a delay in data without one ends at its bound 0
    f = g.log_grid(1.0, 10.0, 20)
    h = np.full(f.size, 2.0 + 0j)
    fit = fit_response(FrequencyResponse(f, h), "delay")
    assert fit["delay.delay_s"].value < 1e-9
    assert any("delay.delay_s" in w and "bound" in w for w in fit.warnings)
    # with noise it is off the bound but its standard error exceeds it
    noisy = g.sample_complex(lambda x: np.full(x.shape, 2.0 + 0j), f, 0.01, 1)
    fit = fit_response(FrequencyResponse(f, noisy), "delay")
    assert fit["delay.delay_s"].stderr > fit["delay.delay_s"].value > 0.0
    assert any("delay.delay_s is ill-determined" in w for w in fit.warnings)


def test_rank_deficient_jacobian_gives_infinite_error() -> None:
    from vibstab.rig.fit import _covariance

    rng = np.random.default_rng(0)
    a = rng.standard_normal((30, 2))
    jac = np.column_stack([a[:, 0], a[:, 1], 2.0 * a[:, 1]])   # third = 2 x second
    _, undetermined = _covariance(jac, 1e-4)
    assert undetermined.tolist() == [False, True, True]
    full, none = _covariance(a, 1e-4)
    assert not none.any()
    np.testing.assert_allclose(full, 1e-4 * np.linalg.inv(a.T @ a), rtol=1e-10)


def test_shipped_examples_fit_without_warnings() -> None:
    for name, model in [("power_amp.csv", "highpass+lowpass"),
                        ("charge_amp.csv", "highpass+lowpass"),
                        ("controller.csv", "lowpass2+delay")]:
        fit = fit_response(read_response(data_dir() / name), model)
        assert fit.warnings == (), (name, fit.warnings)


@pytest.mark.parametrize("model", ["delay", "lowpass2+delay", "bandpass"])
def test_fit_coverage_over_seeds(model: str) -> None:
    # the standard errors are calibrated: about 95 % of estimates within 1.96 of them
    hits = total = 0
    for seed in range(60):
        if model == "bandpass":
            f = g.log_grid(0.05, 2e4, 10)
            h = g.product(g.highpass(0.3), g.lowpass(3000.0), gain=5.0)
            truth = {"gain": 5.0, "highpass.corner_hz": 0.3, "lowpass.corner_hz": 3000.0}
            r = FrequencyResponse(f, g.sample_complex(h, f, 0.02, 1000 + seed))
        else:
            r = _delay_data(model, 1000 + seed, sigma=0.02)
            truth = TRUTH[model]
        fit = fit_response(r, model)
        for name, value in truth.items():
            total += 1
            hits += abs(fit[name].value - value) <= 1.96 * fit[name].stderr
    assert 0.90 <= hits / total <= 0.99, hits / total


def test_magnitude_and_phase_noise_generator_fits() -> None:
    # noise stated as % and degrees (the rig file's form): 1 % and 0.573 deg is sigma 0.01
    f, h = g.sample(g.product(g.highpass(1.0), g.lowpass(1e4)), 0.05, 5e4, 20,
                    magnitude_pct=1.0, phase_deg=math.degrees(0.01), seed=3)
    fit = fit_response(FrequencyResponse(f, h), "bandpass", noise=0.01)
    assert fit.warnings == ()
    assert abs(fit["lowpass.corner_hz"].value - 1e4) < 3 * fit["lowpass.corner_hz"].stderr


def test_cli_prints_warnings_and_json(capsys: pytest.CaptureFixture[str],
                                      tmp_path: Path) -> None:
    r = _delay_data("delay", 1)
    path = write_response(tmp_path / "d.csv", r.frequency_hz, r.values, ["generated"],
                          form="polar")
    assert main(["fit", str(path), "--model", "delay"]) == 0
    text = capsys.readouterr().out
    assert "warning       the fitted phase turns" in text
    assert "# WARNING" in text
    assert main(["fit", str(path), "--model", "delay", "--json", "--noise", "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert isinstance(out["warnings"], list) and out["warnings"]
    assert abs(out["parameters"]["delay.delay_s"]["value"] - 5e-4) < 1e-6
    flat = tmp_path / "flat.csv"
    flat.write_text("frequency_hz,magnitude_db,phase_deg\n1,4000,0\n2,4000,0\n3,4000,0\n")
    assert main(["fit", str(flat), "--model", "lowpass"]) == 2
    err = capsys.readouterr().err
    # refused by the reader or by the fit, in one line either way
    assert "300" in err and "dB" in err and len(err.strip().splitlines()) == 1
