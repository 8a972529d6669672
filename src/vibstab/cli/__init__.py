"""The ``vibstab`` command line.

Each subcommand lives in a module ``cmd_<name>.py`` of this package that defines
``register(subparsers)``; the module adds its parser and sets ``func`` to a
function taking the parsed arguments and returning the exit status.

Every failure that bad input causes is one line on stderr and exit status 2:

* errors of the library (:class:`~vibstab.errors.VibstabError`);
* unknown options, named with the closest known one;
* files named on the command line that cannot be read or written (:class:`OSError`),
  in one style: ``error: file 'x.csv' not found``;
* a missing optional dependency (:class:`ModuleNotFoundError` of a package that an
  extra of vibstab provides): ``error: needs the [map] extra ...: pip install
  "vibstab[map]"``.

A closed output pipe (``vibstab limit ... | head -1``) ends the command quietly
with status 0, as Unix tools do.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import os
import pkgutil
import re
import sys
from collections.abc import Sequence
from functools import cache
from typing import NoReturn

from ..errors import MissingParameterError, ParameterError, VibstabError

EXIT_USAGE = 2

_MODULE_ALIASES = {"distributed": "dask"}
"""Import names whose distribution is named differently (import name -> requirement)."""
_INTERNAL_EXTRAS = ("test", "docs")


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit status 2.

    A leaf parser (a subcommand) names an unknown option before it complains
    about missing required ones, with the closest known option as a hint.
    """

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")

    def parse_known_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None
    ) -> tuple[argparse.Namespace, list[str]]:
        if self._subparsers is None and args is not None:
            bad = self._unknown_option(list(args))
            if bad is not None:
                known = [s for s in self._option_string_actions if s.startswith("--")]
                close = difflib.get_close_matches(bad, known, n=1, cutoff=0.6)
                hint = f" (did you mean {close[0]}?)" if close else ""
                self.error(f"unrecognized argument {bad}{hint}")
        return super().parse_known_args(args, namespace)

    def _unknown_option(self, args: list[str]) -> str | None:
        """The first ``--option`` in ``args`` that is neither known nor a unique prefix."""
        known = [s for s in self._option_string_actions if s.startswith("--")]
        for tok in args:
            if tok == "--":
                return None
            if not tok.startswith("--") or len(tok) == 2:
                continue
            flag = tok.split("=", 1)[0]
            if flag in self._option_string_actions:
                continue
            if self.allow_abbrev and sum(k.startswith(flag) for k in known) == 1:
                continue
            return flag
        return None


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


@cache
def _extra_of_module() -> dict[str, str]:
    """Top-level import name -> the user-facing extra of vibstab that provides it.

    Read from the installed package's ``Requires-Dist`` metadata, so that a new
    extra in ``pyproject.toml`` needs no change here.
    """
    from importlib import metadata

    try:
        reqs = list(metadata.metadata("vibstab").get_all("Requires-Dist") or [])
    except metadata.PackageNotFoundError:  # pragma: no cover - running from a source tree
        reqs = []
    reqs += _source_tree_requirements()
    found: list[tuple[str, str]] = []
    for req in reqs:
        m = re.match(r"\s*([A-Za-z0-9_.\-]+)[^;]*;\s*extra\s*==\s*['\"]([^'\"]+)", req)
        if m is None:
            continue
        dist, extra = m.group(1).lower().replace("-", "_"), m.group(2)
        names = [dist, dist.removeprefix("python_")]
        found += [(name, extra) for name in names]
    out: dict[str, str] = {}
    for name, extra in found:  # a user-facing extra first, test/docs only as a fallback
        if extra not in _INTERNAL_EXTRAS:
            out.setdefault(name, extra)
    for name, extra in found:
        out.setdefault(name, extra)
    return out


def _source_tree_requirements() -> list[str]:
    """The extras of ``pyproject.toml`` as ``Requires-Dist`` lines, in a source tree.

    An editable install's metadata lags behind an extra added since it was installed.
    """
    import tomllib
    from pathlib import Path

    path = Path(__file__).resolve().parents[3] / "pyproject.toml"
    try:
        project = tomllib.loads(path.read_text(encoding="utf-8")).get("project", {})
    except (OSError, ValueError):
        return []
    if project.get("name") != "vibstab":
        return []
    extras = project.get("optional-dependencies", {})
    return [f'{req}; extra == "{extra}"' for extra, reqs in extras.items() for req in reqs
            if isinstance(req, str) and not req.startswith("vibstab")]


def missing_extra_message(exc: ModuleNotFoundError) -> str | None:
    """The one-line message for a missing optional dependency, or None if it is not one.

    Examples
    --------
    >>> missing_extra_message(ModuleNotFoundError("No module named 'xarray'", name="xarray"))
    'needs the [map] extra (xarray is not installed): pip install "vibstab[map]"'
    >>> missing_extra_message(ModuleNotFoundError("No module named 'nope'", name="nope")) is None
    True
    """
    top = (exc.name or "").split(".")[0]
    if not top:
        return None
    key = _MODULE_ALIASES.get(top.lower(), top.lower()).replace("-", "_")
    extra = _extra_of_module().get(key)
    if extra is None:
        return None
    return f'needs the [{extra}] extra ({top} is not installed): pip install "vibstab[{extra}]"'


def _os_message(exc: OSError) -> str:
    """One style for files named on the command line: what the user typed, then why."""
    name = getattr(exc, "filename", None)
    if name is None:
        return str(exc.strerror or exc)
    if isinstance(exc, FileNotFoundError):
        return f"file '{name}' not found"
    if isinstance(exc, IsADirectoryError):
        return f"file '{name}' is a folder"
    return f"file '{name}': {exc.strerror or exc}"


def _quiet_stdout() -> None:
    """Point stdout at /dev/null so that the interpreter's final flush cannot fail.

    This is the recipe of the Python documentation for ``BrokenPipeError``
    (the ``signal`` module, "Note on SIGPIPE").
    """
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # captured or replaced stdout
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(attach_negative_values(sys.argv[1:] if argv is None else argv))
    prefix = f"vibstab {args.command}: error:"
    try:
        status: int = args.func(args)
        sys.stdout.flush()
    except BrokenPipeError:
        _quiet_stdout()
        return 0
    except VibstabError as exc:
        if isinstance(exc, ParameterError):
            exc = as_flag(parser, args.command, exc)
        print(f"{prefix} {_one_line(str(exc))}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:  # a file or folder named on the command line
        print(f"{prefix} {_one_line(_os_message(exc))}", file=sys.stderr)
        return EXIT_USAGE
    except ModuleNotFoundError as exc:
        message = missing_extra_message(exc)
        if message is None:
            raise
        print(f"{prefix} vibstab {args.command} {message}", file=sys.stderr)
        return EXIT_USAGE
    return status


_NEGATIVE_VALUE = re.compile(r"-(\d|\.\d|inf|nan)", re.IGNORECASE)


def attach_negative_values(argv: Sequence[str]) -> list[str]:
    """``--flag -1:10:5`` as ``--flag=-1:10:5``, so that the value reaches its check.

    argparse reads a token starting with ``-`` as an option unless it is a plain
    negative number, so a negative range such as ``--alpha -1:1000:30`` would be
    reported as "expected one argument" instead of by the range check that says what
    is allowed. No option of vibstab starts with a digit, so nothing else changes.

    Parameters
    ----------
    argv : sequence of str
        The command line, without the program name.

    Returns
    -------
    list of str
        The same tokens, a negative value joined to the flag before it.

    Examples
    --------
    >>> attach_negative_values(["map", "--alpha", "-1:1000:30", "--zeta", "0.1"])
    ['map', '--alpha=-1:1000:30', '--zeta', '0.1']
    """
    out: list[str] = []
    for token in argv:
        if (out and out[-1].startswith("--") and "=" not in out[-1]
                and _NEGATIVE_VALUE.match(token)):
            out[-1] = f"{out[-1]}={token}"
        else:
            out.append(token)
    return out


def as_flag(
    parser: argparse.ArgumentParser, command: str, exc: ParameterError
) -> ParameterError:
    """``exc`` renamed after the command-line flag of its parameter, where it has one.

    The library names parameters as the Python API spells them (``gain_margin_db``);
    the command line speaks of its flags (``--gain-margin-db``). A name that is already
    a flag, or that no flag of ``command`` sets, is kept as it is.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The top-level parser, as :func:`build_parser` makes it.
    command : str
        The subcommand that raised.
    exc : vibstab.errors.ParameterError
        The error raised by the library.

    Returns
    -------
    vibstab.errors.ParameterError
        The same error, its name replaced by the flag when one sets that parameter.
    """
    if exc.name.startswith("-"):
        return exc
    sub = next(
        (a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None
    )
    command_parser = sub.choices.get(command) if sub is not None else None
    if command_parser is None:
        return exc
    for action in command_parser._actions:
        if action.dest == exc.name and action.option_strings:
            flag = max(action.option_strings, key=len)
            if isinstance(exc, MissingParameterError):
                return MissingParameterError(flag, exc.reason)
            if type(exc) is not ParameterError:  # another subclass words its own message
                return exc
            return ParameterError(flag, exc.value, exc.allowed, exc.reason)
    return exc


def _one_line(text: str) -> str:
    """``text`` on one line (a TOML decoder's message may hold a newline)."""
    return " ".join(text.split())


def run() -> NoReturn:  # pragma: no cover - console-script entry point
    """Entry point of the console script."""
    sys.exit(main())


__all__ = ["build_parser", "main", "missing_extra_message", "run"]
