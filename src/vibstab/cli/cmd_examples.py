"""``vibstab examples DIR``: copy the shipped rig files and responses into a folder.

The README's commands run on these copies as written (``cd DIR`` first):
``vibstab analyse section5_rig_10hz.toml``, ``vibstab fit power_amp.csv ...``,
``vibstab analyse --measured-open-loop section5_open_loop.csv``.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path
from typing import Any

SUFFIXES = (".toml", ".csv")
"""The kinds of file copied: rig files and measured responses."""


def example_files() -> list[Path]:
    """The shipped example files (``vibstab/data``), sorted by name."""
    from ..rig.rigfile import data_dir

    return sorted(p for p in data_dir().iterdir() if p.is_file() and p.suffix in SUFFIXES)


def copy_examples(folder: Path, *, force: bool = False) -> list[Path]:
    """Copy :func:`example_files` into ``folder`` (created if needed).

    Parameters
    ----------
    folder : pathlib.Path
        Destination.
    force : bool
        Overwrite files that exist; otherwise an existing file is an error and nothing
        is copied.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    vibstab.errors.ParameterError
        If ``folder`` is a file, or a file to be written exists and ``force`` is false.
    """
    from ..errors import ParameterError

    if folder.exists() and not folder.is_dir():
        raise ParameterError("folder", str(folder), "a folder (it exists and is a file)")
    files = example_files()
    clash = [p.name for p in files if (folder / p.name).exists()]
    if clash and not force:
        raise ParameterError("folder", str(folder), "a folder without the example files",
                             f"{', '.join(clash)} exist (force to overwrite)")
    folder.mkdir(parents=True, exist_ok=True)
    return [Path(shutil.copyfile(p, folder / p.name)) for p in files]


def register(sub: Any) -> None:
    """Add the ``examples`` subcommand."""
    p = sub.add_parser(
        "examples",
        help="copy the shipped rig files and measured responses into DIR",
        description=(
            "Copy the example rig files (the paper's Section 5 rig at 1 and 10 Hz) and the "
            "synthetic measured responses shipped with vibstab into DIR, so that the "
            "README's commands run on them as written."
        ),
    )
    p.add_argument("dir", metavar="DIR", help="destination folder (created if needed)")
    p.add_argument("--force", action="store_true", help="overwrite files that exist")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Copy the files and list them; returns the exit status."""
    from ..errors import ParameterError

    try:
        written = copy_examples(Path(args.dir), force=args.force)
    except ParameterError as exc:
        reason = exc.reason.replace("(force", "(--force")
        raise ParameterError("DIR", exc.value, exc.allowed, reason) from None
    for p in written:
        print(p)
    return 0
