"""The README points to the guide for the rest: every relative link it holds resolves."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_relative_link_of_the_readme_exists() -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    targets = re.findall(r"\]\(((?!https?://)[^)#\s]+)\)", text)
    assert len(targets) >= 10  # the guide's pages and the figures
    missing = [t for t in targets if not (ROOT / t).exists()]
    assert not missing, missing


def test_each_guide_page_is_in_the_site() -> None:
    index = (ROOT / "docs" / "index.rst").read_text(encoding="utf-8")
    for page in (ROOT / "docs" / "guide").iterdir():
        assert f"guide/{page.stem}" in index, page.name
