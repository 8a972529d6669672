"""Measured-response CSV files: formats, comments and row-numbered errors (issue 5)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vibstab.rig import FrequencyResponse, Measured, ResponseFileError, read_response
from vibstab.rig.csvfile import write_response
from vibstab.rig.rigfile import data_dir


def _write(tmp_path: Path, text: str, name: str = "power_amp.csv") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


GOOD_POLAR = """# synthetic: test
# second comment
frequency_hz,magnitude_db,phase_deg,coherence
1.0,0.0,0.0,1
10.0,-20.0,-90.0,1
100.0,-40.0,-180.0,0.9
"""


def test_polar_and_comments(tmp_path: Path) -> None:
    r = read_response(_write(tmp_path, GOOD_POLAR))
    np.testing.assert_allclose(r.frequency_hz, [1.0, 10.0, 100.0])
    np.testing.assert_allclose(r.values, [1.0, -0.1j, -0.01], atol=1e-15)
    assert r.comments == ("synthetic: test", "second comment")
    assert r.is_synthetic
    np.testing.assert_allclose(r.phase_deg, [0.0, -90.0, -180.0], atol=1e-12)


def test_complex_columns_any_order_and_case(tmp_path: Path) -> None:
    r = read_response(_write(tmp_path, "Imag, Frequency_Hz ,REAL\n2,1,1\n-1,2,0.5\n"))
    np.testing.assert_allclose(r.values, [1 + 2j, 0.5 - 1j])
    assert not r.is_synthetic


def test_round_trip_both_forms(tmp_path: Path) -> None:
    f = np.geomspace(0.1, 1e3, 33)
    h = 3.0 / (1 + 1j * f / 20.0) * np.exp(-2j * np.pi * f * 1e-3)
    for form in ("polar", "complex"):
        p = write_response(tmp_path / f"{form}.csv", f, h, ["synthetic"], form=form)
        r = read_response(p)
        np.testing.assert_allclose(r.values, h, rtol=2e-6)


# (file text, expected row, expected words): the row is the line number in the file
ERRORS = [
    ("frequency_hz,real,imag\n1,1,0\n2,abc,0\n", 3, "real is not a number ('abc')"),
    ("# c\nfrequency_hz,real,imag\n1,1,0\n2,nan,0\n", 4, "real is nan"),
    ("frequency_hz,magnitude_db,phase_deg\n1,0,0\n2,0,inf\n", 3, "phase_deg is inf"),
    ("frequency_hz,real,imag\n1,1,0\n2,1,0\n3,1,0\n4,1,0\n5,1,0\n12.5,1,0\n12.0,1,0\n", 8,
     "frequency_hz is not increasing (12 after 12.5)"),
    ("frequency_hz,real,imag\n1,1,0\n1,1,0\n", 3, "not increasing"),
    ("frequency_hz,real,imag\n-1,1,0\n2,1,0\n", 2, "frequency_hz must be > 0"),
    ("frequency_hz,real,imag\n1,1,0\n2,1\n", 3, "2 field(s), the header has 3"),
    ("frequency_hz,real\n1,1\n2,1\n", 1, "missing imag"),
    ("freq,real,imag\n1,1,0\n", 1, "missing column frequency_hz"),
    ("frequency_hz,real,imag,magnitude_db,phase_deg\n1,1,0,0,0\n", 1, "both of the column pairs"),
    ("frequency_hz,real,imag\n1,0,0\n2,1,0\n", 2, "the response is zero"),
]


@pytest.mark.parametrize(("text", "row", "words"), ERRORS)
def test_row_numbered_errors(tmp_path: Path, text: str, row: int, words: str) -> None:
    with pytest.raises(ResponseFileError) as info:
        read_response(_write(tmp_path, text))
    assert info.value.row == row
    msg = str(info.value)
    assert msg.startswith(f"power_amp.csv, row {row}: ")
    assert words in msg


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n# another\n"])
def test_empty_file(tmp_path: Path, text: str) -> None:
    with pytest.raises(ResponseFileError, match=r"power_amp.csv: the file is empty"):
        read_response(_write(tmp_path, text))


def test_header_only_and_single_row(tmp_path: Path) -> None:
    with pytest.raises(ResponseFileError, match="0 data row"):
        read_response(_write(tmp_path, "frequency_hz,real,imag\n"))
    with pytest.raises(ResponseFileError, match="1 data row"):
        read_response(_write(tmp_path, "frequency_hz,real,imag\n1,1,0\n"))


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ResponseFileError, match=r"response file '.*nothere\.csv' not found"):
        read_response(tmp_path / "nothere.csv")


def test_shipped_files_are_labelled_synthetic() -> None:
    files = sorted(data_dir().glob("*.csv"))
    assert len(files) >= 4
    for p in files:
        r = read_response(p)
        assert r.is_synthetic, p.name
        assert r.comments[0].startswith("synthetic:")


def test_measured_block_interpolation() -> None:
    # log-log magnitude and log-frequency phase interpolation is exact for a pure power law
    # with linear-in-log phase; between samples of a first-order low-pass it is close
    W = np.geomspace(0.01, 100.0, 81)  # 20 per decade
    h = 1.0 / (1.0 + 1j * W)
    m = Measured(W, h)
    Wq = np.geomspace(0.011, 90.0, 997)
    exact = 1.0 / (1.0 + 1j * Wq)
    got = m.response(Wq)
    assert np.max(np.abs(got / exact - 1.0)) < 2e-3
    np.testing.assert_allclose(m.response(W), h, rtol=1e-12)
    assert np.all(np.isnan(m.response([0.005, 200.0])))
    assert not m.is_analytic


def test_measured_block_from_response_normalises() -> None:
    f = np.array([1.0, 10.0, 100.0])
    r = FrequencyResponse(f, np.array([5.0, 10.0, 4.0 + 0j]), "x.csv")
    m = Measured.from_response(r, natural_frequency_hz=10.0)
    np.testing.assert_allclose(m.Omega, [0.1, 1.0, 10.0])
    assert m.max_magnitude == pytest.approx(1.0)
    raw = Measured.from_response(r, 10.0, normalise=False)
    assert raw.max_magnitude == pytest.approx(10.0)
    assert "1 to 100 Hz" in m.label()
