"""Reproduction and audit of the paper: figures, tables, claims (``vibstab paper``).

Computation (:mod:`.figures`, :mod:`.tables`, :mod:`.derive`, :mod:`.section5` - the
one model of the Section 5 rig - and the :mod:`.audit` package, one module per section
of the paper) is kept apart from drawing (:mod:`.draw`, the only module here that
imports matplotlib) and from writing the report (:mod:`.report`).
"""

from __future__ import annotations

__all__: list[str] = []
