"""Shared pieces of the audit: the entry type, verdicts and formatting helpers."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from functools import cache
from typing import Literal

from ...limits import stability_limits
from ...loop import Loop

Verdict = Literal["holds", "holds with conditions", "does not hold"]
HOLDS: Verdict = "holds"
COND: Verdict = "holds with conditions"
FAILS: Verdict = "does not hold"


@dataclass(frozen=True)
class AuditEntry:
    """One checked claim: ``ref``, ``claim``, ``verdict``, ``evidence`` (with conditions)."""

    ref: str
    claim: str
    verdict: Verdict
    evidence: str

    def to_json(self) -> dict[str, str]:
        """The ``results.json`` entry."""
        return asdict(self)


def g_text(x: float | None) -> str:
    """A max gain, or "none (stable for all gains)"."""
    return "none (stable for all gains)" if x is None else f"{x:.6g}"


def pct(x: float | None) -> str:
    """A relative error as a signed percentage."""
    return "n/a" if x is None else f"{100.0 * x:+.3g} %"


@cache
def lim(loop: Loop) -> tuple[float, float]:
    """Max gain and critical frequency of ``loop`` (cached)."""
    lim = stability_limits(loop)
    assert lim.max_gain is not None and lim.critical_frequency is not None
    return lim.max_gain, lim.critical_frequency


def db(x: complex | float) -> float:
    """``20 log10 |x|``."""
    return 20.0 * math.log10(abs(x))

