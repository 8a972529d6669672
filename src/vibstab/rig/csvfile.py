"""Measured frequency responses in CSV files.

A response file has optional leading comment lines starting with ``#``, then a
header row, then one row per frequency::

    # synthetic: power amplifier, gain 10, high-pass 0.3 Hz, low-pass 3 kHz, ...
    frequency_hz,magnitude_db,phase_deg
    0.02,-3.1,85.2
    ...

The columns are ``frequency_hz`` and either ``real, imag`` or
``magnitude_db, phase_deg``; other columns (a coherence, say) are ignored. Every
error names the file and the row: the 1-based line number, as an editor or a
spreadsheet shows it.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._types import ArrayLike, ComplexArray, FloatArray
from .._validate import DOMAINS
from .errors import ResponseFileError, file_problem

_DOMAIN_F = DOMAINS["frequency_hz"]
_DOMAIN_DB = DOMAINS["magnitude_db"]
_DOMAIN_MAG = DOMAINS["magnitude"]
COMPLEX_COLUMNS = ("real", "imag")
POLAR_COLUMNS = ("magnitude_db", "phase_deg")


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """A frequency response sampled at increasing frequencies (SI: Hz).

    Attributes
    ----------
    frequency_hz : numpy.ndarray
        Frequencies in Hz, strictly increasing, > 0.
    values : numpy.ndarray
        Complex response at each frequency.
    source : str
        Where it came from (a file name).
    comments : tuple of str
        The leading ``#`` comment lines, without the ``#``.
    """

    frequency_hz: FloatArray
    values: ComplexArray
    source: str = "<memory>"
    comments: tuple[str, ...] = field(default=())

    @property
    def magnitude_db(self) -> FloatArray:
        """``20 log10 |H|``."""
        return np.asarray(20.0 * np.log10(np.abs(self.values)))

    @property
    def phase_deg(self) -> FloatArray:
        """Phase in degrees, unwrapped along the frequencies."""
        return np.asarray(np.degrees(np.unwrap(np.angle(self.values))))

    @property
    def is_synthetic(self) -> bool:
        """Whether a header comment labels the data synthetic."""
        return any("synthetic" in c.lower() for c in self.comments)

    def __repr__(self) -> str:
        f = self.frequency_hz
        return (f"FrequencyResponse(source={self.source!r}, n={f.size}, "
                f"frequency_hz=[{f[0]:g} .. {f[-1]:g}])")


def _number(src: Path, row: int, column: str, text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise ResponseFileError(
            src, f"{column} is not a number ({text.strip()!r})", row=row, column=column
        ) from None
    if not math.isfinite(x):
        raise ResponseFileError(src, f"{column} is {text.strip()} (NaN and infinities are "
                                "not allowed)", row=row, column=column)
    return x


def read_response(path: str | Path) -> FrequencyResponse:
    """Read a measured frequency response from a CSV file.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    FrequencyResponse

    Raises
    ------
    ResponseFileError
        If the file cannot be read, is empty, lacks a column, or a row holds a value
        that is not a finite number, a frequency that does not increase, or a value
        outside its domain (:data:`vibstab._validate.DOMAINS`: ``frequency_hz``,
        ``magnitude_db`` and ``magnitude`` for ``|real + j imag|``). The message names
        the file and the row.

    Notes
    -----
    From magnitude and phase, ``H = 10^(magnitude_db/20) exp(j pi phase_deg/180)``.
    """
    src = Path(path)
    try:
        text = src.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ResponseFileError(src, file_problem("response file", path, exc),
                                whole=True) from None
    lines = text.splitlines()
    comments: list[str] = []
    i = 0
    while i < len(lines) and (not lines[i].strip() or lines[i].lstrip().startswith("#")):
        if lines[i].lstrip().startswith("#"):
            comments.append(lines[i].lstrip()[1:].strip())
        i += 1
    if i == len(lines):
        raise ResponseFileError(src, "the file is empty (no header row and no data)")
    header_row = i + 1
    header = [h.strip().lower() for h in next(csv.reader([lines[i]]))]
    if "frequency_hz" not in header:
        hint = ""
        if ";" in lines[i] or "\t" in lines[i]:
            sep = "semicolons" if ";" in lines[i] else "tabs"
            hint = (f"; the header is delimited by {sep}: vibstab reads comma-separated "
                    "values with a decimal point (save the file as CSV with commas)")
        found = ", ".join(header) if len(header) < 8 else ", ".join(header[:8]) + ", ..."
        raise ResponseFileError(src, f"missing column frequency_hz (found: {found[:200]}); "
                                "the columns are frequency_hz and either real, imag or "
                                "magnitude_db, phase_deg" + hint, row=header_row)
    has_c = all(c in header for c in COMPLEX_COLUMNS)
    has_p = all(c in header for c in POLAR_COLUMNS)
    if has_c == has_p:
        what = "both" if has_c else "neither"
        missing = [c for c in (*COMPLEX_COLUMNS, *POLAR_COLUMNS) if c not in header]
        raise ResponseFileError(
            src, f"{what} of the column pairs (real, imag) and (magnitude_db, phase_deg)"
            + (f": missing {', '.join(missing)}" if missing else "")
            + "; give exactly one pair", row=header_row)
    cols = ("frequency_hz", *(COMPLEX_COLUMNS if has_c else POLAR_COLUMNS))
    idx = [header.index(c) for c in cols]
    freqs: list[float] = []
    a: list[float] = []
    b: list[float] = []
    for j in range(i + 1, len(lines)):
        row = j + 1
        line = lines[j]
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        fields = next(csv.reader([line]))
        if len(fields) < len(header):
            raise ResponseFileError(src, f"{len(fields)} field(s), the header has {len(header)}",
                                    row=row)
        f, x, y = (_number(src, row, c, fields[k]) for c, k in zip(cols, idx, strict=True))
        if f <= 0.0:
            raise ResponseFileError(src, f"frequency_hz must be > 0 (got {f:g})", row=row,
                                    column="frequency_hz")
        if has_c and x == 0.0 and y == 0.0:
            raise ResponseFileError(src, "the response is zero (real = imag = 0)", row=row)
        if not _DOMAIN_F.contains(f):
            raise ResponseFileError(src, f"frequency_hz must be {_DOMAIN_F.allowed()} Hz "
                                    f"(got {f:g})", row=row, column="frequency_hz")
        if has_p and not _DOMAIN_DB.contains(x):
            raise ResponseFileError(src, f"magnitude_db must be {_DOMAIN_DB.allowed()} dB "
                                    f"(got {x:g})", row=row, column="magnitude_db")
        if has_c and not _DOMAIN_MAG.contains(math.hypot(x, y)):
            raise ResponseFileError(src, f"|real + j imag| must be {_DOMAIN_MAG.allowed()} "
                                    f"(got {math.hypot(x, y):g})", row=row)
        if freqs and f <= freqs[-1]:
            raise ResponseFileError(src, f"frequency_hz is not increasing ({f:g} after "
                                    f"{freqs[-1]:g})", row=row, column="frequency_hz")
        freqs.append(f)
        a.append(x)
        b.append(y)
    if len(freqs) < 2:
        raise ResponseFileError(src, f"{len(freqs)} data row(s); at least 2 are needed")
    fa = np.asarray(freqs)
    if has_c:
        values = np.asarray(a) + 1j * np.asarray(b)
    else:
        values = 10.0 ** (np.asarray(a) / 20.0) * np.exp(1j * np.radians(np.asarray(b)))
    return FrequencyResponse(fa, np.asarray(values, dtype=complex), src.name, tuple(comments))


def write_response(
    path: str | Path,
    frequency_hz: ArrayLike,
    values: ArrayLike,
    comments: Sequence[str] = (),
    *,
    form: str = "polar",
) -> Path:
    """Write a frequency response as CSV (the format :func:`read_response` reads).

    Parameters
    ----------
    path : str or Path
        Where to write.
    frequency_hz, values : array_like
        Increasing frequencies (Hz) and the complex response.
    comments : sequence of str
        Header comment lines (each written after ``#`` and a space).
    form : {"polar", "complex"}
        Columns ``magnitude_db, phase_deg`` (unwrapped) or ``real, imag``.

    Returns
    -------
    Path
        The file written.
    """
    f = np.asarray(frequency_hz, dtype=float)
    h = np.asarray(values, dtype=complex)
    out = [f"# {c}" for c in comments]
    if form == "polar":
        out.append("frequency_hz,magnitude_db,phase_deg")
        mag = 20.0 * np.log10(np.abs(h))
        ph = np.degrees(np.unwrap(np.angle(h)))
        out.extend(f"{a:.8g},{m:.6f},{p:.5f}" for a, m, p in zip(f, mag, ph, strict=True))
    elif form == "complex":
        out.append("frequency_hz,real,imag")
        out.extend(f"{a:.8g},{z.real:.8e},{z.imag:.8e}" for a, z in zip(f, h, strict=True))
    else:
        from ..errors import ParameterError

        raise ParameterError("form", form, "one of polar, complex")
    p = Path(path)
    p.write_text("\n".join(out) + "\n", encoding="utf-8")
    return p


__all__ = ["FrequencyResponse", "read_response", "write_response"]
