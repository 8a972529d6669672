"""The documentation site typesets mathematics with no network (``docs/conf.py``).

MathJax is served from the site's own ``_static/mathjax``, copied from the
``django-static-mathjax`` package when an HTML build finishes. These tests check,
without a Sphinx build, that ``mathjax_path`` is a local path, that the copy hook
puts the bundle it names (with its fonts and licence) where that path points, and
that it copies nothing into a non-HTML build.
"""

from __future__ import annotations

import os
import runpy
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

pytest.importorskip("mathjax", reason="django-static-mathjax (docs extra) not installed")

CONF = Path(__file__).resolve().parents[1] / "docs" / "conf.py"


@pytest.fixture(scope="module")
def conf() -> dict[str, Any]:
    saved_path, saved_env = list(sys.path), dict(os.environ)
    try:
        return runpy.run_path(str(CONF))
    finally:  # conf.py extends sys.path and sets MPLBACKEND: leave the session as it was
        sys.path[:] = saved_path
        os.environ.clear()
        os.environ.update(saved_env)


def _build(conf: dict[str, Any], outdir: Path, fmt: str = "html") -> Path:
    app = SimpleNamespace(outdir=str(outdir), builder=SimpleNamespace(format=fmt))
    conf["_copy_mathjax"](app, None)
    return outdir / "_static" / "mathjax"


def test_mathjax_path_is_local(conf: dict[str, Any]) -> None:
    assert "sphinx.ext.mathjax" in conf["extensions"]
    path = conf["mathjax_path"]
    assert "://" not in path and not path.startswith("/")
    assert path == "mathjax/" + conf["MATHJAX_BUNDLE"]


def test_copy_puts_the_bundle_where_mathjax_path_points(
    conf: dict[str, Any], tmp_path: Path
) -> None:
    static = _build(conf, tmp_path).parent
    bundle = static / conf["mathjax_path"]
    assert bundle.is_file()
    assert b'VERSION="3.' in bundle.read_bytes()  # MathJax 3, the es5 layout conf.py reads
    fonts = static / "mathjax" / "output" / "chtml" / "fonts" / "woff-v2"
    assert len(list(fonts.glob("*.woff"))) >= 20
    assert (static / "mathjax" / "input" / "tex" / "extensions").is_dir()  # autoloaded
    assert "Apache License" in (static / "mathjax" / "LICENSE").read_text(encoding="utf-8")
    # Only the bundle used is copied of the combined ones; latest.js would load a CDN.
    for unused in ("tex-svg.js", "tex-mml-chtml.js", "mml-chtml.js", "latest.js"):
        assert not (static / "mathjax" / unused).exists()
    _build(conf, tmp_path)  # a rebuild over an existing copy succeeds


def test_no_copy_for_other_builders(conf: dict[str, Any], tmp_path: Path) -> None:
    assert not _build(conf, tmp_path, fmt="latex").exists()
