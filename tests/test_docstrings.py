"""Every public function, method and class documents each of its parameters.

As python-control's ``control/tests/docstrings_test.py`` does: the public API is what the
packages' ``__all__`` lists (and the public modules below), and a parameter that the
signature has and the numpydoc ``Parameters`` section lacks is a documentation bug.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Iterator
from typing import Any

import pytest

docscrape = pytest.importorskip("numpydoc.docscrape")

#: Modules whose public names (``__all__``, else the names without a leading underscore
#: defined in the module itself) make up the documented API: every module with a page
#: or a section in ``docs/api`` (``vibstab.rig.measured_bounds`` is shown there by its
#: module docstring only: its functions are the internals of the measured limits).
PUBLIC_MODULES = (
    "vibstab",
    "vibstab.rig",
    "vibstab.maps",
    "vibstab.maps.dataset",
    "vibstab.maps.plot",
    "vibstab.response",
    "vibstab.plot",
    "vibstab.paper.tables",
    "vibstab.paper.figures",
    "vibstab.paper.derive",
    "vibstab.paper.report",
    "vibstab.paper.section5",
    "vibstab.paper.timedomain",
    "vibstab.paper.audit",
    "vibstab.paper.draw",
    "vibstab.dynamics",
    "vibstab.grids",
    "vibstab.nyquist",
    "vibstab.loop",
    "vibstab.maps.engine",
    "vibstab.rig.plots",
)


def _public(module: Any) -> Iterator[tuple[str, Any]]:
    names = getattr(module, "__all__", None)
    if names is None:
        names = [
            n for n, v in vars(module).items()
            if not n.startswith("_") and getattr(v, "__module__", None) == module.__name__
        ]
    for name in names:
        obj = getattr(module, name)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            yield f"{module.__name__}.{name}", obj


def _modules() -> list[Any]:
    return [importlib.import_module(m) for m in PUBLIC_MODULES]


def _callables() -> list[tuple[str, Any, Any]]:
    """(qualified name, function whose signature is checked, object holding the docstring)."""
    seen: set[int] = set()
    out: list[tuple[str, Any, Any]] = []
    for module in _modules():
        for qualname, obj in _public(module):
            if id(obj) in seen:
                continue
            seen.add(id(obj))
            if inspect.isfunction(obj):
                out.append((qualname, obj, obj))
                continue
            if issubclass(obj, BaseException):
                continue
            init = obj.__dict__.get("__init__")
            is_dataclass = "__dataclass_fields__" in vars(obj)
            if init is not None and inspect.isfunction(init) and not is_dataclass:
                out.append((qualname, init, obj))
            for name, member in vars(obj).items():
                if name.startswith("_"):
                    continue
                wrapped = isinstance(member, classmethod | staticmethod)
                func = member.__func__ if wrapped else member
                if inspect.isfunction(func):
                    out.append((f"{qualname}.{name}", func, func))
    return out


CALLABLES = _callables()


def _documented(doc_holder: Any) -> set[str]:
    text = inspect.getdoc(doc_holder) or ""
    doc = docscrape.NumpyDocString(text)
    names: set[str] = set()
    for section in ("Parameters", "Other Parameters", "Attributes"):
        for param in doc[section]:
            for name in param.name.split(","):
                names.add(name.strip().lstrip("*"))
    return names


def _parameters(func: Any) -> list[str]:
    out = []
    for p in inspect.signature(func).parameters.values():
        if p.name in ("self", "cls"):
            continue
        out.append(p.name)
    return out


def test_the_public_api_is_found() -> None:
    names = {q for q, _, _ in CALLABLES}
    assert "vibstab.stability_limits" in names
    assert "vibstab.rig.fit_response" in names
    assert len(names) > 50


@pytest.mark.parametrize(("qualname", "func", "holder"), CALLABLES, ids=[c[0] for c in CALLABLES])
def test_every_parameter_is_documented(qualname: str, func: Any, holder: Any) -> None:
    params = _parameters(func)
    if not params:
        return
    assert inspect.getdoc(holder), f"{qualname} has parameters but no docstring"
    missing = [p for p in params if p not in _documented(holder)]
    assert not missing, f"{qualname}: parameters not in the docstring: {missing}"
