"""Fitting models to measured responses: recovery within the noise (issue 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibstab.errors import ParameterError
from vibstab.rig import FrequencyResponse, read_response
from vibstab.rig.fit import fit_response, model_response, parse_model
from vibstab.rig.rigfile import data_dir
from vibstab.rig.synthetic import DEVICES, write_examples


def _exact(model: str, p: dict[str, float], f: np.ndarray) -> np.ndarray:
    """Independent closed forms of the models (not the fit module's evaluator)."""
    s = 2j * np.pi * f
    h = np.full(f.shape, p["gain"], dtype=complex)
    for c in parse_model(model):
        if c == "highpass":
            wc = 2 * np.pi * p["highpass.corner_hz"]
            h *= s / (s + wc)
        elif c == "lowpass":
            wc = 2 * np.pi * p["lowpass.corner_hz"]
            h *= wc / (s + wc)
        elif c in ("highpass2", "lowpass2"):
            wc = 2 * np.pi * p[f"{c}.corner_hz"]
            d = p[f"{c}.damping"]
            num = s**2 if c == "highpass2" else wc**2
            h *= num / (s**2 + 2 * d * wc * s + wc**2)
        else:
            h *= np.exp(-s * p["delay.delay_s"])
    return h


CASES = [
    ("lowpass", {"gain": 2.0, "lowpass.corner_hz": 300.0}, (1.0, 1e4)),
    ("highpass", {"gain": -1.5, "highpass.corner_hz": 0.7}, (0.01, 100.0)),
    ("bandpass", {"gain": 5.0, "highpass.corner_hz": 0.3, "lowpass.corner_hz": 3000.0},
     (0.02, 2e4)),
    ("highpass2", {"gain": 1.0, "highpass2.corner_hz": 5.0, "highpass2.damping": 0.4},
     (0.1, 500.0)),
    ("lowpass2+delay", {"gain": 1.0, "lowpass2.corner_hz": 1000.0, "lowpass2.damping": 0.7,
                        "delay.delay_s": 2e-4}, (1.0, 2000.0)),
    ("delay", {"gain": 0.8, "delay.delay_s": 1e-3}, (1.0, 300.0)),
]


def _noisy(model: str, p: dict[str, float], band: tuple[float, float], sigma: float,
           seed: int) -> FrequencyResponse:
    f = np.geomspace(band[0], band[1], 121)
    rng = np.random.default_rng(seed)
    noise = sigma * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size))
    return FrequencyResponse(f, _exact(model, p, f) * (1 + noise), "synthetic")


def test_model_evaluator_matches_closed_forms() -> None:
    f = np.geomspace(0.01, 1e4, 50)
    for model, p, _ in CASES:
        np.testing.assert_allclose(model_response(model, p, f), _exact(model, p, f),
                                   rtol=1e-12)


@pytest.mark.parametrize(("model", "p", "band"), CASES)
def test_noise_free_fit_is_exact(model: str, p: dict[str, float],
                                 band: tuple[float, float]) -> None:
    fit = fit_response(_noisy(model, p, band, 0.0, 0), model)
    for name, value in p.items():
        assert fit[name].value == pytest.approx(value, rel=1e-7)
    assert fit.residual_rms < 1e-8


@pytest.mark.parametrize(("model", "p", "band"), CASES)
def test_noisy_fit_within_three_standard_errors(model: str, p: dict[str, float],
                                                band: tuple[float, float]) -> None:
    sigma = 0.01
    fit = fit_response(_noisy(model, p, band, sigma, 1234), model)
    assert fit.success
    for name, value in p.items():
        par = fit[name]
        assert abs(par.value - value) <= 3.0 * par.stderr, (name, par, value)
        assert 0 < par.stderr < 0.1 * abs(value)
    # the residual estimates the noise level
    assert fit.residual_rms == pytest.approx(sigma, rel=0.15)


def test_standard_errors_match_scatter_over_seeds() -> None:
    # the Jacobian standard error predicts the spread of the estimates over noise draws
    model, p, band = CASES[2]
    est = []
    ses = []
    for seed in range(40):
        fit = fit_response(_noisy(model, p, band, 0.02, 100 + seed), model)
        est.append([fit[n].value for n in p])
        ses.append([fit[n].stderr for n in p])
    spread = np.std(np.asarray(est), axis=0, ddof=1)
    mean_se = np.mean(np.asarray(ses), axis=0)
    np.testing.assert_allclose(spread / mean_se, 1.0, atol=0.35)
    # and the standard errors scale with the noise
    f1 = fit_response(_noisy(model, p, band, 0.01, 7), model)
    f2 = fit_response(_noisy(model, p, band, 0.04, 7), model)
    for n in p:
        assert f2[n].stderr / f1[n].stderr == pytest.approx(4.0, rel=0.1)


@pytest.mark.parametrize("device", DEVICES, ids=lambda d: d.filename)
def test_shipped_files_recover_their_generating_parameters(device: object) -> None:
    from vibstab.rig.synthetic import SyntheticDevice

    assert isinstance(device, SyntheticDevice)
    fit = fit_response(read_response(data_dir() / device.filename), device.fit_model)
    truth = {"gain": device.gain}
    for e in device.elements:
        tag = {"highpass": "highpass", "lowpass": "lowpass", "lowpass2": "lowpass2",
               "delay": "delay"}[e.type]
        if e.corner_hz is not None:
            truth[f"{tag}.corner_hz"] = e.corner_hz
        if e.damping is not None:
            truth[f"{tag}.damping"] = e.damping
        if e.seconds is not None:
            truth["delay.delay_s"] = e.seconds
    assert set(truth) == {p.name for p in fit.parameters}
    for name, value in truth.items():
        assert abs(fit[name].value - value) <= 3.0 * fit[name].stderr, (name, fit[name])
    assert fit.residual_rms == pytest.approx(device.sigma, rel=0.2)


def test_shipped_files_are_reproducible(tmp_path: object) -> None:
    from pathlib import Path

    assert isinstance(tmp_path, Path)
    for p in write_examples(tmp_path):
        new = read_response(p)
        old = read_response(data_dir() / p.name)
        assert new.comments == old.comments
        np.testing.assert_allclose(new.frequency_hz, old.frequency_hz, rtol=1e-12)
        np.testing.assert_allclose(new.values, old.values, rtol=1e-6, atol=1e-12)


def test_chain_toml_round_trip() -> None:
    import tomllib

    fit = fit_response(read_response(data_dir() / "controller.csv"), "lowpass2+delay")
    doc = tomllib.loads(fit.chain_toml())
    assert [e["type"] for e in doc["chain"]] == ["lowpass2", "delay"]
    assert doc["chain"][0]["corner_hz"] == pytest.approx(fit["lowpass2.corner_hz"].value,
                                                         rel=1e-5)
    assert doc["chain"][1]["seconds"] == pytest.approx(fit["delay.delay_s"].value, rel=1e-5)


def test_bad_models_and_too_few_points() -> None:
    with pytest.raises(ParameterError, match=r"^model must be"):
        parse_model("highpass+notch")
    with pytest.raises(ParameterError, match="at most one delay"):
        parse_model("delay+delay")
    r = FrequencyResponse(np.array([1.0, 2.0]), np.array([1.0 + 0j, 0.5]), "x")
    with pytest.raises(ParameterError, match="points"):
        fit_response(r, "bandpass+delay")


def test_repeated_components_are_numbered() -> None:
    p = {"gain": 1.0, "highpass#1.corner_hz": 0.2, "highpass#2.corner_hz": 2.0}
    f = np.geomspace(0.005, 100.0, 121)
    h = model_response("highpass+highpass", p, f)
    fit = fit_response(FrequencyResponse(f, h), "highpass+highpass")
    got = sorted([fit["highpass#1.corner_hz"].value, fit["highpass#2.corner_hz"].value])
    assert got == pytest.approx([0.2, 2.0], rel=1e-6)
    assert math.isfinite(fit.residual_rms)
