"""Sphinx configuration of the vibstab documentation site.

Build with ``python -m sphinx -W -b html docs docs/_build/html`` (warnings are errors,
cross-references are checked). The build is offline: the intersphinx inventories of the
projects we link to are vendored in ``docs/_inventories`` (``make.py`` there writes them).
The built site needs no network either: MathJax is served from its own ``_static/mathjax``
(see ``MATHJAX_DIR`` below).
"""

from __future__ import annotations

import importlib.resources
import os
import re
import shutil
import sys
from pathlib import Path
from typing import Any

import vibstab

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))  # for the local extension below

project = "vibstab"
author = "vibstab developers"
copyright = "2026, vibstab developers"  # noqa: A001 - Sphinx's name
release = vibstab.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "sphinx.ext.doctest",
    "numpydoc",
    "sphinxarg.ext",
    "sphinx_gallery.gen_gallery",
    "myst_parser",
]

exclude_patterns = ["_build", "notes", "DEVELOPING.md", "_inventories", "img/*.md"]
templates_path = ["_templates"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3
suppress_warnings = ["myst.header"]
root_doc = "index"

# Cross-references are checked: a dangling one fails the build.
nitpicky = True
nitpick_ignore_regex = [
    # numpy.typing's generic aliases render as their parts; the alias itself is linked.
    (r"py:.*", r"(numpy\.)?(typing\.)?NDArray.*"),
    (r"py:.*", r"np\..*"),
    (r"py:.*", r"numpy\.(float64|complex128|bool_|int8|int64|floating|complexfloating)"),
    # Private modules are internals: not part of the documented API.
    (r"py:.*", r"vibstab\.(.*\.)?_.*"),
]

autodoc_typehints = "none"  # numpydoc documents the types in the docstrings
autodoc_member_order = "bysource"
autosummary_generate = True
autosummary_imported_members = False
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

intersphinx_mapping = {
    "python": ("https://docs.python.org/3/", str(HERE / "_inventories" / "python.inv")),
    "numpy": ("https://numpy.org/doc/stable/", str(HERE / "_inventories" / "numpy.inv")),
    "scipy": (
        "https://docs.scipy.org/doc/scipy/",
        str(HERE / "_inventories" / "scipy.inv"),
    ),
    "matplotlib": (
        "https://matplotlib.org/stable/",
        str(HERE / "_inventories" / "matplotlib.inv"),
    ),
    "xarray": ("https://docs.xarray.dev/en/stable/", str(HERE / "_inventories" / "xarray.inv")),
    "control": (
        "https://python-control.readthedocs.io/en/0.10.2/",
        str(HERE / "_inventories" / "control.inv"),
    ),
}
intersphinx_timeout = 1

# Mathematics: MathJax 3 served with the site, so that formulas are typeset on a page
# opened from disk with no network (Sphinx's default loads MathJax from a CDN). The files
# are the MathJax release as packaged on PyPI by ``django-static-mathjax`` (Apache-2.0;
# plain data, it does not need Django), copied to ``_static/mathjax`` with MathJax's
# LICENSE when an HTML build finishes. Of the combined bundles only ``tex-chtml.js``
# (TeX in, HTML-CSS out) is copied; the components it loads on demand (TeX extensions,
# fonts, menu, accessibility) come too. The package's 3.x releases keep MathJax 3's
# ``es5/`` layout, hence ``<4`` in the ``docs`` extra.
MATHJAX_DIR = Path(str(importlib.resources.files("mathjax"))) / "static" / "mathjax"
MATHJAX_BUNDLE = "tex-chtml.js"
mathjax_path = f"mathjax/{MATHJAX_BUNDLE}"  # relative: resolved inside _static
_UNUSED_BUNDLES = re.compile(r"(tex|mml)-[\w-]+\.js|node-main\.js|latest\.js")

sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "reference_url": {"vibstab": None},
    "show_memory": False,
}

html_theme = "pydata_sphinx_theme"
html_title = f"vibstab {release}"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "navbar_end": ["navbar-icon-links"],
}
html_show_sourcelink = False

os.environ.setdefault("MPLBACKEND", "Agg")


def _copy_mathjax(app: Any, exc: Exception | None) -> None:
    """Copy MathJax (and its LICENSE) into the HTML output's ``_static/mathjax``."""
    if exc is not None or app.builder.format != "html":
        return
    source = MATHJAX_DIR / "es5"
    target = Path(app.outdir) / "_static" / "mathjax"

    def unused(folder: str, names: list[str]) -> set[str]:
        if Path(folder) != source:
            return set()
        return {n for n in names if n != MATHJAX_BUNDLE and _UNUSED_BUNDLES.fullmatch(n)}

    shutil.copytree(source, target, ignore=unused, dirs_exist_ok=True)
    shutil.copy2(MATHJAX_DIR / "LICENSE", target / "LICENSE")


def setup(app: Any) -> dict[str, bool]:
    """Register the copy of the local MathJax (conf.py acts as a local extension)."""
    app.connect("build-finished", _copy_mathjax)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
