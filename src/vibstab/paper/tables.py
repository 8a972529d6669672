"""Tables 1, 2 and 3 of the paper beside the exact engine, extended to six filters.

Each row is one cell of one table at one parameter point: the paper's (or, beyond
the paper's rows, the derived) closed form, its value and the exact value from
:func:`vibstab.stability_limits`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from .._types import GAIN_UNITS, QUANTITIES, Quantity
from ..approximations import table1_2, table3
from ..limits import stability_limits
from ..loop import make_loop
from .derive import MAX_FILTERS, derived_cell

ALPHAS: tuple[float, ...] = (10.0, 100.0, 1000.0)
ZETAS: tuple[float, ...] = (0.001, 0.01, 0.05)
TAUS: tuple[float, ...] = (0.001, 0.01, 0.1)

PAPER_FORMULAS: dict[tuple[str, int], tuple[str, str]] = {
    ("acceleration", 1): ("2 zeta alpha", "1/sqrt(1 + 2 zeta alpha)"),
    ("acceleration", 2): ("zeta alpha", "1/sqrt(1 + zeta alpha)"),
    ("velocity", 2): ("alpha", "1/alpha"),
    ("velocity", 3): ("4 alpha/9", "sqrt(3)/alpha"),
    ("displacement", 3): ("8", "1/(sqrt(3) alpha)"),
    ("displacement", 4): ("4", "1/alpha"),
}
"""The paper's non-trivial cells of Tables 1 and 2."""

PAPER_STABLE: set[tuple[str, int]] = {
    ("acceleration", 0), ("velocity", 0), ("displacement", 0),
    ("velocity", 1), ("displacement", 1), ("displacement", 2),
}
"""The cells the paper marks "Unconditionally stable"."""

TABLE3_FORMULAS: dict[str, tuple[str, str]] = {
    "acceleration": ("1", "1/(2 tau)"),
    "velocity": ("1/(8 tau)", "1/(4 tau)"),
    "displacement": ("zeta/(pi tau)", "1 + zeta/(2 pi tau)"),
}


@dataclass(frozen=True)
class TableRow:
    """One cell of Table 1, 2 or 3 at one parameter point.

    The first eleven attributes and ``source`` (``"paper"``, or ``"derived"`` for the
    cells the paper leaves blank) are the ``tables`` entries of ``results.json``.
    ``approx_*`` is None where the formula says "unconditionally stable"; ``exact_*``
    is None where the engine finds the loop stable for all gains. In Table 1 rows
    the critical-frequency fields are None, in Table 2 rows the max-gain fields.
    """

    table: str
    feedback: str
    highpass_filters: int
    zeta: float
    alpha: float | None
    tau: float | None
    gain_unit: str
    approx_max_gain: float | None
    exact_max_gain: float | None
    approx_critical_frequency: float | None
    exact_critical_frequency: float | None
    formula: str = ""
    source: str = "paper"
    exact_stable_for_all_gains: bool = False

    @property
    def relative_error(self) -> float | None:
        """``approx/exact - 1`` of this table's quantity (None if either is missing)."""
        a, e = ((self.approx_max_gain, self.exact_max_gain) if self.table in ("1", "3")
                else (self.approx_critical_frequency, self.exact_critical_frequency))
        if a is None or e is None or e == 0.0:
            return None
        return a / e - 1.0

    @property
    def relative_error_critical_frequency(self) -> float | None:
        """Table 3 only: ``approx/exact - 1`` of the critical frequency."""
        a, e = self.approx_critical_frequency, self.exact_critical_frequency
        if a is None or e is None:
            return None
        return a / e - 1.0

    @property
    def agrees_on_stability(self) -> bool:
        """Whether formula and engine agree that the loop is (not) unconditionally stable."""
        approx_stable = (self.approx_max_gain is None and self.approx_critical_frequency is None)
        return approx_stable == self.exact_stable_for_all_gains

    def to_json(self) -> dict[str, Any]:
        """The ``results.json`` entry: the schema's keys and ``source``."""
        d = asdict(self)
        for k in ("formula", "exact_stable_for_all_gains"):
            d.pop(k)
        return d


def _formula(feedback: Quantity, n: int, which: int) -> tuple[str, str]:
    if (feedback, n) in PAPER_STABLE:
        return "unconditionally stable", "paper"
    if (feedback, n) in PAPER_FORMULAS:
        return PAPER_FORMULAS[(feedback, n)][which], "paper"
    cell = derived_cell(feedback, n)
    if cell.stable_for_all_gains:
        return "unconditionally stable (derived)", "derived"
    text = cell.max_gain_formula if which == 0 else cell.critical_frequency_formula
    return text, "derived"


def tables_1_2(
    alphas: tuple[float, ...] = ALPHAS, zetas: tuple[float, ...] = ZETAS,
    max_filters: int = MAX_FILTERS,
) -> list[TableRow]:
    """Rows of Tables 1 (max gain) and 2 (critical frequency) for 0..``max_filters`` filters.

    The paper's cells use its formulas (:func:`vibstab.table1_2`); the cells it leaves
    empty ("—") use the closed forms derived in :mod:`vibstab.paper.derive`.

    Parameters
    ----------
    alphas : tuple of float, default (10, 100, 1000)
        Filter ratios ``alpha = omega_n / omega_c`` (each in [1e-6, 1e8]).
    zetas : tuple of float, default (0.001, 0.01, 0.05)
        Damping ratios (each in [1e-9, 1000]).
    max_filters : int, default 6
        Largest number of identical high-pass filters (0 to 20); the paper's
        tables stop at 4.

    Returns
    -------
    list of TableRow
        Two rows (Table 1, Table 2) per feedback, filter count, ``alpha`` and ``zeta``.
    """
    rows: list[TableRow] = []
    for fb in QUANTITIES:
        for n in range(max_filters + 1):
            for alpha in alphas:
                for zeta in zetas:
                    loop = make_loop(fb, zeta, highpass=n, alpha=alpha) if n else make_loop(
                        fb, zeta)
                    lim = stability_limits(loop)
                    paper = table1_2(fb, n, zeta, alpha)
                    if paper is not None:
                        g_a, w_a = paper.max_gain, paper.critical_frequency
                    else:
                        cell = derived_cell(fb, n)
                        g_a, w_a = cell.max_gain(zeta, alpha), cell.critical_frequency(zeta, alpha)
                    common = dict(feedback=fb, highpass_filters=n, zeta=zeta, alpha=alpha,
                                  tau=None, gain_unit=GAIN_UNITS[fb],
                                  exact_stable_for_all_gains=lim.stable_for_all_gains)
                    f1, src = _formula(fb, n, 0)
                    f2, _ = _formula(fb, n, 1)
                    rows.append(TableRow(
                        table="1", approx_max_gain=g_a, exact_max_gain=lim.max_gain,
                        approx_critical_frequency=None, exact_critical_frequency=None,
                        formula=f1, source=src, **common))  # type: ignore[arg-type]
                    rows.append(TableRow(
                        table="2", approx_max_gain=None, exact_max_gain=None,
                        approx_critical_frequency=w_a,
                        exact_critical_frequency=lim.critical_frequency,
                        formula=f2, source=src, **common))  # type: ignore[arg-type]
    return rows


def table_3(taus: tuple[float, ...] = TAUS, zetas: tuple[float, ...] = ZETAS) -> list[TableRow]:
    """Rows of Table 3: a pure delay ``tau`` and no filters, both quantities per row.

    Parameters
    ----------
    taus : tuple of float, default (0.001, 0.01, 0.1)
        Normalised delays ``T / T_n`` (each in [1e-9, 100]).
    zetas : tuple of float, default (0.001, 0.01, 0.05)
        Damping ratios (each in [1e-9, 1000]).
    """
    rows: list[TableRow] = []
    for fb in QUANTITIES:
        for tau in taus:
            for zeta in zetas:
                lim = stability_limits(make_loop(fb, zeta, delay=tau))
                ap = table3(fb, zeta, tau)
                g_f, w_f = TABLE3_FORMULAS[fb]
                rows.append(TableRow(
                    table="3", feedback=fb, highpass_filters=0, zeta=zeta, alpha=None, tau=tau,
                    gain_unit=GAIN_UNITS[fb], approx_max_gain=ap.max_gain,
                    exact_max_gain=lim.max_gain, approx_critical_frequency=ap.critical_frequency,
                    exact_critical_frequency=lim.critical_frequency,
                    formula=f"g_max = {g_f}; Omega_c = {w_f}", source="paper",
                    exact_stable_for_all_gains=lim.stable_for_all_gains))
    return rows


def all_rows() -> list[TableRow]:
    """Tables 1 and 2 (to six filters) and Table 3 at the default parameter points."""
    return tables_1_2() + table_3()


def worst_error(rows: list[TableRow], feedback: Quantity, n: int, table: str) -> float:
    """The largest ``|relative error|`` among the rows of one cell (nan if none).

    Parameters
    ----------
    rows : list of TableRow
        Rows from :func:`tables_1_2` and :func:`table_3`.
    feedback : {"acceleration", "velocity", "displacement"}
        The cell's feedback quantity.
    n : int
        The cell's number of high-pass filters (0 for Table 3).
    table : {"1", "2", "3"}
        The table.
    """
    errs = [abs(r.relative_error) for r in rows if r.table == table and r.feedback == feedback
            and r.highpass_filters == n and r.relative_error is not None]
    return max(errs) if errs else math.nan
