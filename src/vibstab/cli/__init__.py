"""The ``vibstab`` command line.

Each subcommand lives in a module ``cmd_<name>.py`` of this package that defines
``register(subparsers)``; the module adds its parser and sets ``func`` to a
function taking the parsed arguments and returning the exit status. Errors that
bad input causes (:class:`~vibstab.errors.VibstabError`), and errors reading or
writing the files named on the command line (:class:`OSError`), are printed as one
line on stderr with exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence
from typing import NoReturn

from ..errors import VibstabError

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every subcommand registered."""
    from .. import __version__

    parser = _Parser(
        prog="vibstab",
        description="Exact feedback-gain limits of active vibration control loops.",
    )
    parser.add_argument("--version", action="version", version=f"vibstab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("cmd_"):
            module = importlib.import_module(f"{__name__}.{info.name}")
            module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status: int = args.func(args)
    except VibstabError as exc:
        print(f"vibstab {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:  # a file or folder named on the command line
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        print(f"vibstab {args.command}: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return EXIT_USAGE
    return status


def run() -> NoReturn:  # pragma: no cover - console-script entry point
    """Entry point of the console script."""
    sys.exit(main())
