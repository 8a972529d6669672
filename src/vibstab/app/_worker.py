"""The worker process of :class:`vibstab.app.compute.Worker`.

Started as ``python -m vibstab.app._worker FD`` with ``FD`` one end of a socket pair;
it receives ``(function, arguments)`` pickles, runs them, and sends back
``("ok", result)`` or ``("error", message)``. It ends when the other end closes. A
separate interpreter (not :mod:`multiprocessing`'s spawn) so that it never re-imports
the caller's main script.
"""

from __future__ import annotations

import sys
from multiprocessing.connection import Connection
from typing import Any


def serve(fd: int) -> None:
    """Serve the requests arriving on the connection of file descriptor ``fd``."""
    from . import compute  # noqa: F401 - the library is imported before "ready"

    conn = Connection(fd)
    conn.send(("ready", None))
    while True:
        try:
            fn, args = conn.recv()
        except (EOFError, OSError):
            return
        try:
            out: tuple[str, Any] = ("ok", fn(*args))
        except Exception as exc:  # every failure goes back as a message
            out = ("error", f"{exc}")
        try:
            conn.send(out)
        except (EOFError, OSError):
            return


if __name__ == "__main__":  # pragma: no cover - runs in the worker process
    serve(int(sys.argv[1]))
