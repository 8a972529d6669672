"""Reproduction and audit of the paper: figures, tables, claims (``vibstab paper``).

Computation (:mod:`.figures`, :mod:`.tables`, :mod:`.derive`, :mod:`.audit`) is kept
apart from drawing (:mod:`.draw`) and from writing the report (:mod:`.report`).
"""

from __future__ import annotations

__all__: list[str] = []
