"""Measured blocks from python-control FRD data and from arrays (issue 8 item 7)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import _frgen as g
from vibstab.errors import ParameterError
from vibstab.rig import FrequencyResponse, Measured

control = pytest.importorskip("control")


def test_from_frd_matches_the_arrays_and_the_transfer_function() -> None:
    fn = g.SECTION5.natural_frequency_hz
    w = np.geomspace(2 * math.pi * 0.1, 2 * math.pi * 2e4, 161)
    sys = control.tf([1.0], [1.0 / (2 * math.pi * 1000.0) ** 2, 1.4 / (2 * math.pi * 1000.0),
                             1.0])
    frd = control.frd(sys, w)
    m = Measured.from_frd(frd, fn, normalise=False)
    np.testing.assert_allclose(m.Omega * fn, w / (2 * math.pi), rtol=1e-14)
    # at the samples the block is the data
    f_hz = w / (2 * math.pi)
    np.testing.assert_allclose(m.response(m.Omega), g.lowpass2(1000.0, 0.7)(f_hz), rtol=1e-12)
    same = Measured.from_response(f_hz, g.lowpass2(1000.0, 0.7)(f_hz), natural_frequency_hz=fn,
                                  normalise=False)
    np.testing.assert_allclose(same.values, m.values, rtol=1e-12)
    # unsorted FRD frequencies are sorted
    rev = control.frd(np.asarray(sys(1j * w[::-1])).ravel(), w[::-1])
    np.testing.assert_allclose(Measured.from_frd(rev, fn, normalise=False).values, m.values,
                               rtol=1e-12)


def test_from_response_both_forms_and_normalising() -> None:
    f = np.geomspace(1.0, 1e3, 31)
    h = 5.0 * g.lowpass(100.0)(f)
    a = Measured.from_response(FrequencyResponse(f, h, "amp.csv"), 10.0)
    b = Measured.from_response(f, h, natural_frequency_hz=10.0, name="amp.csv")
    np.testing.assert_allclose(a.values, b.values, rtol=1e-15)
    assert a.name == b.name == "amp.csv"
    assert a.max_magnitude == pytest.approx(1.0)
    raw = Measured.from_response(f, h, natural_frequency_hz=10.0, normalise=False,
                                 noise_magnitude_pct=1.0, noise_phase_deg=0.5)
    assert raw.max_magnitude == pytest.approx(abs(h[0]))
    assert (raw.noise_magnitude_pct, raw.noise_phase_deg) == (1.0, 0.5)


def test_from_response_and_frd_errors() -> None:
    f = np.geomspace(1.0, 1e3, 5)
    with pytest.raises(ParameterError, match="natural_frequency_hz"):
        Measured.from_response(f, np.ones(5, complex))
    with pytest.raises(ParameterError, match="response"):
        Measured.from_response(f, natural_frequency_hz=1.0)
    with pytest.raises(ParameterError, match="noise_phase_deg"):
        Measured.from_response(f, np.ones(5, complex), natural_frequency_hz=1.0,
                               noise_phase_deg=-1.0)
    with pytest.raises(ParameterError, match="not a keyword"):
        Measured.from_response(f, np.ones(5, complex), natural_frequency_hz=1.0, nois=1.0)
    mimo = control.frd(np.ones((2, 1, 5), complex), 2 * math.pi * f)
    with pytest.raises(ParameterError, match="SISO"):
        Measured.from_frd(mimo, 1.0)
    with pytest.raises(ParameterError, match="FrequencyResponseData"):
        Measured.from_frd(object(), 1.0)
