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
    whole : bool, optional
        If true, ``message`` is the whole message (it names the file itself, as
        the user typed it: ``rig file 'x.toml' not found``).
    """

    def __init__(self, source: str | Path, message: str, *, whole: bool = False) -> None:
        self.source = str(source)
        super().__init__(message if whole else f"{Path(source).name}: {message}")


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
    whole : bool, optional
        If true, ``message`` is the whole message (it names the file itself, as
        the user typed it: ``response file 'x.csv' not found``).

    Examples
    --------
    >>> str(ResponseFileError("power_amp.csv", "frequency_hz is not increasing", row=7))
    'power_amp.csv, row 7: frequency_hz is not increasing'
    """

    def __init__(
        self, source: str | Path, message: str, row: int | None = None, column: str | None = None,
        *, whole: bool = False,
    ) -> None:
        self.source = str(source)
        self.row = row
        self.column = column
        where = Path(source).name if row is None else f"{Path(source).name}, row {row}"
        super().__init__(message if whole else f"{where}: {message}")


def file_problem(kind: str, path: str | Path, exc: Exception) -> str:
    """One message style for a file that cannot be read, naming it as the user typed it.

    Examples
    --------
    >>> file_problem("rig file", "x.toml", FileNotFoundError(2, "No such file or directory"))
    "rig file 'x.toml' not found"
    """
    if isinstance(exc, FileNotFoundError):
        return f"{kind} '{path}' not found"
    if isinstance(exc, IsADirectoryError):
        return f"{kind} '{path}' is a folder, not a file"
    if isinstance(exc, UnicodeDecodeError):
        return f"{kind} '{path}' is not UTF-8 text"
    return f"{kind} '{path}' cannot be read ({getattr(exc, 'strerror', None) or exc})"


__all__ = ["ResponseFileError", "RigFileError", "file_problem"]
