"""``to_dict`` for the result dataclasses, derived from their fields.

A result class inherits :class:`DictResult`; its :meth:`~DictResult.to_dict` walks
:func:`dataclasses.fields` in declaration order (so the order of the fields is the
order of the JSON keys) and converts each value with :func:`~vibstab._results.json_value`. A field
can say, in its ``metadata``, how it is written:

* ``metadata=SKIP`` (``{"json": False}``): left out (a back-reference such as the
  ``loop``, or arrays that are not part of the JSON contract);
* ``metadata=REAL`` (``{"json": "real"}``): a complex number written as its real part;
* ``metadata={"json_name": "key"}``: written under another key.

A class adds values that are not fields (views computed from the loop, say) by
overriding :meth:`~DictResult._json_extra`, which returns ``(key, value, after)``
triples: ``after`` is the key the entry follows, ``""`` for the start, or None for
the end (entries are placed one after the other, so each may follow the previous).

The conversions of :func:`~vibstab._results.json_value`, the only ones applied:

==========================  ==============================================
value                       JSON
==========================  ==============================================
None, bool, int, str        as is
finite float                as is (NumPy scalars become Python numbers)
``inf``, ``-inf``, ``nan``  ``null`` (strict JSON has no infinities)
complex                     ``[real, imag]``
tuple, list, 1-D ndarray    list, element by element
mapping                     dict, value by value
a ``DictResult``            its ``to_dict()``
==========================  ==============================================

No module here imports matplotlib: this is the compute layer.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

SKIP: Mapping[str, Any] = {"json": False}
"""Field metadata: leave the field out of :meth:`DictResult.to_dict`."""
REAL: Mapping[str, Any] = {"json": "real"}
"""Field metadata: write a complex field as its real part."""

__all__ = ["REAL", "SKIP", "DictResult", "json_value"]


def json_value(x: Any) -> Any:
    """``x`` converted to a JSON-ready value (see the module's table).

    Examples
    --------
    >>> json_value((1.0, float("inf"), 2 + 0.5j))
    [1.0, None, [2.0, 0.5]]
    """
    if x is None or isinstance(x, bool | str):
        return x
    if isinstance(x, DictResult):
        return x.to_dict()
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, int):
        return x
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, complex):
        return [json_value(x.real), json_value(x.imag)]
    if isinstance(x, Mapping):
        return {str(k): json_value(v) for k, v in x.items()}
    if isinstance(x, np.ndarray):
        return [json_value(v) for v in x.tolist()]
    if isinstance(x, Iterable):
        return [json_value(v) for v in x]
    raise TypeError(f"no JSON conversion for {type(x).__name__}")


class DictResult:
    """Mixin for frozen result dataclasses: :meth:`to_dict` from the fields."""

    def to_dict(self) -> dict[str, Any]:
        """The result as a JSON-ready dict (``json.dumps(result.to_dict())`` works).

        Keys are the dataclass fields in declaration order, with the conversions of
        ``json_value``; see ``vibstab._results`` for the field metadata.
        """
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            mode = f.metadata.get("json", True)
            if mode is False:
                continue
            value = getattr(self, f.name)
            if mode == "real" and value is not None:
                value = complex(value).real
            out[f.metadata.get("json_name", f.name)] = json_value(value)
        for key, value, after in self._json_extra():
            out = _insert(out, key, json_value(value), after)
        return out

    def _json_extra(self) -> Iterable[tuple[str, Any, str | None]]:
        """Entries that are not fields: ``(key, value, key it follows, "" or None)``."""
        return ()


def _insert(d: dict[str, Any], key: str, value: Any, after: str | None) -> dict[str, Any]:
    if after is None:
        d[key] = value
        return d
    out: dict[str, Any] = {key: value} if after == "" else {}
    for k, v in d.items():
        out[k] = v
        if k == after:
            out[key] = value
    if key not in out:
        raise KeyError(f"{after!r} is not a key of the result")
    return out
