"""``vibstab app``: an interactive stability explorer in the browser (Dash and Plotly).

A thin layer over the library: every number on the page comes from its API.

* :mod:`~vibstab.app.state`: the page's fields, parsed from and written to the URL
  query (the command line's flag names), validated into a :class:`vibstab.Loop`;
* :mod:`~vibstab.app.compute`: what the page shows, computed by the library in a
  worker process with a deadline;
* :mod:`~vibstab.app.export`: the loop as a rig TOML file and the results as JSON;
* :mod:`~vibstab.app.figures`: Plotly figures built from those results;
* :mod:`~vibstab.app.presets`: the loops of the paper's figures (from
  :mod:`vibstab.paper.figures`);
* :mod:`~vibstab.app.layout`, :mod:`~vibstab.app.callbacks`,
  :mod:`~vibstab.app.server`: the Dash page, its callbacks and the server.

``state``, ``compute``, ``export`` and ``presets`` import neither Dash nor Plotly; they
need only the library. The other modules need the ``app`` extra
(``pip install "vibstab[app]"``).
"""

from __future__ import annotations

__all__: list[str] = []
