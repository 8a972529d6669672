"""The audit: every quantitative claim of the paper, checked by computation.

Each :class:`AuditEntry` names the claim's place in the paper (``ref``), quotes or
paraphrases it, gives a verdict (``"holds"``, ``"holds with conditions"``, ``"does not
hold"``) and the evidence: numbers computed here with the exact engine, and the
conditions under which the claim is true. One module per section of the paper:
:mod:`.section2` (ideal loops), :mod:`.section3` (phase-lead), :mod:`.section4`
(delay), :mod:`.section5` (the rig), :mod:`.section6` (discussion, conclusions).
"""

from __future__ import annotations

from ..tables import TableRow
from . import section2, section3, section4, section5, section6, timedomain
from ._common import COND, FAILS, HOLDS, AuditEntry, Verdict

SECTIONS: tuple[tuple[str, str], ...] = (
    ("section2", "Section 2: the ideal loops"), ("section3", "Section 3: phase-lead"),
    ("section4", "Section 4: phase-lag (delay)"), ("section5", "Section 5: the experiment"),
    ("section6", "Section 6 and the Conclusions"),
)
"""The paper's sections, as anchors and headings of the report."""


def paper_section(ref: str) -> str:
    """The section anchor (``"section2"`` ... ``"section6"``) of an audit ``ref``.

    Parameters
    ----------
    ref : str
        The place of a claim in the paper, as in ``AuditEntry.ref``
        (``"Eq. 6a"``, ``"Fig. 4 caption"``, ``"Table 3"``, ``"Section 5"``).
    """
    if ref.startswith(("Fig. 2", "Fig. 3a")):
        return "section2"
    if ref.startswith(("Fig. 3b", "Fig. 4", "Table 1", "Table 2", "Section 3")) or ref in (
            "Eq. 5b", "Eq. 6a", "Eq. 6b", "Eq. 8", "Eq. 10"):
        return "section3"
    if ref.startswith(("Eq. 1", "Table 3", "Fig. 5", "Fig. 6", "Figs 4 and 6")):
        return "section4"
    if ref.startswith(("Fig. 8", "Fig. 9")):
        return "section5"
    return "section6"


def audit(rows: list[TableRow], *,
          time_domain: list[AuditEntry] | None = None) -> list[AuditEntry]:
    """Check every claim; ``rows`` are the tables from :func:`vibstab.paper.tables.all_rows`.

    Parameters
    ----------
    rows : list of TableRow
        Tables 1-3.
    time_domain : list of AuditEntry, optional
        :func:`.timedomain.claims`, if already computed (``vibstab paper`` computes it in
        a drawing process, off the critical path).

    Returns
    -------
    list of AuditEntry
        In the paper's order.
    """
    td = timedomain.claims() if time_domain is None else time_domain
    return [*section2.claims(), *section3.claims(rows), *section4.claims(rows), *td,
            *section5.claims(), *section6.claims()]


REQUIRED_REFS: tuple[str, ...] = (
    "Eq. 6a", "Eq. 6b", "Eq. 8", "Eq. 10", "Table 1", "Table 2", "Table 3", "Eq. 12",
    "Eq. 13", "Eq. 15",
    "Eq. 16", "Eq. 17", "Eq. 18", "Eq. 19", "Fig. 2a", "Fig. 2b", "Fig. 3a", "Fig. 3b",
    "Fig. 4", "Fig. 4 caption", "Fig. 5", "Fig. 6", "Fig. 8", "Fig. 9", "Section 6",
    "Conclusions", "Figs 4 and 6 (time domain)",
)
"""References that the audit must cover (issue 3)."""


__all__ = ["COND", "FAILS", "HOLDS", "REQUIRED_REFS", "SECTIONS", "AuditEntry", "Verdict",
           "audit", "paper_section"]
