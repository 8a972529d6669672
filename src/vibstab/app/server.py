"""The Dash app and its server: loopback by default, every asset served locally.

The page loads only what this server sends (Dash's and Plotly's scripts with
``serve_locally=True``, no assets folder, no external stylesheets) and reads no files
from the server.
"""

from __future__ import annotations

import threading
import webbrowser
from typing import Any

from dash import Dash

from .callbacks import register
from .compute import DEFAULT_TIMEOUT_S, Worker
from .layout import INDEX, layout

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8050


def create_app(timeout_s: float = DEFAULT_TIMEOUT_S, worker: Worker | None = None) -> Dash:
    """The Dash app of ``vibstab app``.

    Parameters
    ----------
    timeout_s : float
        Time bound of each computation, in seconds; past it the page says "cannot
        assess in time".
    worker : Worker, optional
        The worker process to compute in (one is made with ``timeout_s`` if None). It
        is available as ``app.vibstab_worker``.
    """
    w = worker if worker is not None else Worker(timeout_s)
    app = Dash(
        __name__,
        title="vibstab app",
        update_title=None,
        serve_locally=True,
        assets_folder="no-assets",
        include_assets_files=False,
        index_string=INDEX,
    )
    app.layout = layout()
    register(app, w)
    app.vibstab_worker = w  # type: ignore[attr-defined]
    return app


def make_server(app: Dash, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT) -> Any:
    """A threaded WSGI server for ``app`` bound to ``host:port`` (port 0: a free one)."""
    import logging

    from werkzeug.serving import make_server as _make_server

    logging.getLogger("werkzeug").setLevel(logging.WARNING)  # no line per request
    return _make_server(host, port, app.server, threaded=True)


def serve(app: Dash, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT,
          open_browser: bool = False) -> None:
    """Serve ``app`` until interrupted; with ``open_browser``, open it in the browser."""
    server = make_server(app, host, port)
    shown = "127.0.0.1" if host in ("", "0.0.0.0") else host
    url = f"http://{shown}:{server.server_port}/"
    print(f"vibstab app: serving on {url} (Ctrl+C to stop)", flush=True)
    worker: Worker = app.vibstab_worker
    threading.Thread(target=worker.start, daemon=True).start()
    if open_browser:  # the socket is listening: the browser's request waits for us
        threading.Thread(target=webbrowser.open, args=(url,), daemon=True).start()
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
        worker.close()


__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "create_app", "make_server", "serve"]
