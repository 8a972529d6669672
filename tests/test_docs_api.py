"""Every public name is in the API reference (``docs/api/*.rst``).

The reference pages list names by hand (one page per layer), so a name added to an
``__all__`` and not to a page would silently be missing from the documentation site.
A name counts as listed when it appears as a whole word in an ``autosummary`` entry or
a directive of some page (``stability_limits``, ``rig.RigFileError``,
``vibstab.rig.Rig``), in the module the page sets for it.
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

API = Path(__file__).resolve().parents[1] / "docs" / "api"
PACKAGES = ("vibstab", "vibstab.rig", "vibstab.maps", "vibstab.dynamics")

pytestmark = pytest.mark.skipif(not API.is_dir(), reason="no docs/api in this tree")


def _documented() -> set[str]:
    """Fully qualified names the pages list (autosummary entries, auto* directives)."""
    names: set[str] = set()
    for page in sorted(API.glob("*.rst")):
        module = "vibstab"
        in_summary = False
        for line in page.read_text(encoding="utf-8").splitlines():
            m = re.match(r"\.\. (?:py:)?(?:current)?module:: (\S+)", line)
            if m:
                module = m.group(1)
                in_summary = False
                continue
            m = re.match(r"\.\. auto(?:function|class|data|module|attribute):: (\S+)", line)
            if m:
                names.add(_qualify(m.group(1), module))
                continue
            if line.startswith(".. autosummary::"):
                in_summary = True
                continue
            if in_summary:
                entry = line.strip()
                if line and not line.startswith(" "):
                    in_summary = False
                elif entry and not entry.startswith(":"):
                    names.add(_qualify(entry, module))
    return names


def _qualify(name: str, module: str) -> str:
    if name.startswith("vibstab."):
        return name
    return f"{module}.{name}"


def _public(package: str) -> list[str]:
    mod = importlib.import_module(package)
    return [n for n in mod.__all__ if not n.startswith("_")]


def _resolves(qualname: str, target: object) -> bool:
    """Whether ``qualname`` imports to ``target`` (``vibstab.margins`` is the function)."""
    modname, _, attr = qualname.rpartition(".")
    try:
        obj = getattr(importlib.import_module(modname), attr)
    except (ImportError, AttributeError):
        return False
    return obj is target


DOCUMENTED = _documented()


def test_the_pages_are_parsed() -> None:
    assert "vibstab.stability_limits" in DOCUMENTED
    assert "vibstab.rig.RigFileError" in DOCUMENTED
    assert "vibstab.maps.dataset.map_dataset" in DOCUMENTED


@pytest.mark.parametrize("package", PACKAGES)
def test_every_public_name_is_in_the_reference(package: str) -> None:
    mod = importlib.import_module(package)
    missing = []
    for name in _public(package):
        target = getattr(mod, name)
        if f"{package}.{name}" in DOCUMENTED:
            continue
        # Re-exported names may be documented under another public path (the
        # closed-loop dynamics are listed as vibstab.simulate, not vibstab.dynamics.simulate).
        if any(_resolves(q, target) for q in DOCUMENTED if q.endswith(f".{name}")):
            continue
        missing.append(name)
    assert not missing, f"{package}: add to a docs/api/*.rst page: {missing}"
