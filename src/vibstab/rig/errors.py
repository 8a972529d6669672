"""Errors of the rig layer: bad rig files and bad measured-response files."""

from __future__ import annotations

from pathlib import Path

from ..errors import VibstabError


class RigFileError(VibstabError):
    """A rig file (TOML) cannot be read or is malformed.

    Parameters
    ----------
    source : str or Path
        The file.
    message : str
        What is wrong.
    """

    def __init__(self, source: str | Path, message: str) -> None:
        self.source = str(source)
        super().__init__(f"{Path(source).name}: {message}")


class ResponseFileError(VibstabError):
    """A measured frequency-response file (CSV) cannot be read or is malformed.

    Parameters
    ----------
    source : str or Path
        The file.
    message : str
        What is wrong.
    row : int, optional
        The offending row: the 1-based line number in the file, as an editor or a
        spreadsheet shows it (comment and header lines count).
    column : str, optional
        The offending column.

    Examples
    --------
    >>> str(ResponseFileError("power_amp.csv", "frequency_hz is not increasing", row=7))
    'power_amp.csv, row 7: frequency_hz is not increasing'
    """

    def __init__(
        self, source: str | Path, message: str, row: int | None = None, column: str | None = None
    ) -> None:
        self.source = str(source)
        self.row = row
        self.column = column
        where = Path(source).name if row is None else f"{Path(source).name}, row {row}"
        super().__init__(f"{where}: {message}")


__all__ = ["ResponseFileError", "RigFileError"]
