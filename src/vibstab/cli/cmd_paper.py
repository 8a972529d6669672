"""``vibstab paper``: regenerate the paper's tables and figures and audit its claims."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def register(sub: Any) -> None:
    """Add the ``paper`` subcommand."""
    p = sub.add_parser(
        "paper",
        help="reproduce and audit the paper: report.html, figures, results.json",
        description=(
            "Regenerate Tables 1-3 (with exact values, extended to six filters), Figs 2-6 and "
            "the simulated Figs 8 and 9 from the exact engine, audit every quantitative claim, "
            "and write report.html (self-contained), each figure as PNG and SVG, and "
            "results.json into DIR."
        ),
    )
    p.add_argument("--out", metavar="DIR", default="vibstab-paper",
                   help="output folder (default: ./vibstab-paper)")
    p.add_argument("--jobs", metavar="N", default=None,
                   help="processes drawing the figures (default: up to 2)")
    p.add_argument("--only", metavar="ID[,ID...]", default=None,
                   help="build only these: figure ids (fig2b), groups (fig4 = fig4a-c), "
                   "'tables', 'audit'; with figures only, tables and audit are skipped")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Build the report; returns the exit status."""
    from ..errors import ParameterError
    from ..paper.report import build, select
    from . import _args

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ParameterError("--out", args.out, "a folder (it exists and is a file)")

    def progress(msg: str) -> None:
        if not args.quiet:
            print(f"vibstab paper: {msg}", file=sys.stderr, flush=True)

    jobs = None
    if args.jobs is not None:
        n = _args.count("--jobs", args.jobs)
        if not n:
            raise ParameterError("--jobs", args.jobs, "an integer >= 1")
        jobs = n
    only = None if args.only is None else [s.strip() for s in args.only.split(",") if s.strip()]
    try:
        select(only)  # before any work
    except ParameterError as exc:
        bad = exc.value if isinstance(exc.value, list) else [exc.value]
        raise ParameterError("--only", ",".join(map(str, bad)), exc.allowed) from None
    try:
        result = build(out, progress, jobs=jobs, only=only)
    except OSError as exc:
        raise ParameterError("--out", args.out, "a writable folder", str(exc)) from None
    v = result.verdicts
    audit = (f"; audit: {v.get('holds', 0)} hold, {v.get('holds with conditions', 0)} hold with "
             f"conditions, {v.get('does not hold', 0)} do not hold") if v else ""
    print(f"wrote {len(result.files)} files to {result.out_dir} in {result.seconds:.1f} s "
          f"(report.html, results.json){audit}")
    return 0
