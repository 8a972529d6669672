"""``vibstab app``: the interactive stability explorer in the browser."""

from __future__ import annotations

import argparse
from typing import Any

from .. import _validate as v
from ..errors import ParameterError
from . import _args


def register(sub: Any) -> None:
    """Add the ``app`` subcommand."""
    p = sub.add_parser(
        "app",
        help="interactive stability explorer in the browser (needs the [app] extra)",
        description=(
            "Serve a local web page that builds a loop, moves the gain and shows the "
            "verdict, the exact limits, the margins, the Nyquist locus, the closed-loop "
            "mobility, poles and time response, with the state in the URL (the flags of "
            "vibstab limit). "
            "Binds to the loopback interface unless --host says otherwise."
        ),
    )
    p.add_argument("--host", default="127.0.0.1",
                   help="interface to bind (default 127.0.0.1, this machine only)")
    p.add_argument("--port", default="8050", help="TCP port (default 8050; 0: a free one)")
    p.add_argument("--open", action="store_true", help="open the page in the web browser")
    p.add_argument("--timeout", default="10", metavar="S",
                   help="time bound of each computation in seconds (default 10)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``vibstab app``."""
    port = _args.count("--port", args.port)
    assert port is not None
    if port > 65535:
        raise ParameterError("--port", args.port, "an integer from 0 to 65535")
    timeout = _args.number("--timeout", args.timeout, v.positive)
    assert timeout is not None
    from ..app.server import create_app, serve

    serve(create_app(timeout_s=timeout), args.host, port, open_browser=args.open)
    return 0
