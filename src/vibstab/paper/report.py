"""Build the report: figures (PNG and SVG), ``results.json`` and ``report.html``.

:func:`build` is what ``vibstab paper`` runs. ``results.json`` has three keys,
``tables``, ``audit`` and ``figures`` (empty lists for what ``only`` left out); each
table row carries ``source``: ``"paper"`` for the paper's cells, ``"derived"`` for the
cells it leaves blank. ``report.html`` has a table of contents with an anchor for every
section, table and figure; long tables are collapsed behind ``<details>`` with the rows
that matter (the largest approximation errors) in view.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import time
from collections import Counter
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import ParameterError
from .audit import SECTIONS, AuditEntry, Verdict, audit, paper_section
from .derive import SYMPY_MISSING, all_cells, have_sympy
from .figures import FIGURES, FigureData, figure_groups
from .tables import TableRow, all_rows

PARTS = ("tables", "audit")
"""Ids of ``only`` that are not figures: the tables (1-3) and the audit (needs tables)."""
VERDICTS: tuple[Verdict, ...] = ("holds", "holds with conditions", "does not hold")
IN_VIEW = 8
"""Rows of a long table kept in view above its collapsed full version."""


@dataclass(frozen=True)
class BuildResult:
    """What :func:`build` wrote and how long it took."""

    out_dir: Path
    files: tuple[Path, ...]
    seconds: float
    verdicts: dict[str, int]


@dataclass(frozen=True)
class Selection:
    """What to build: figure ids (in the paper's order), and whether tables and audit."""

    figures: tuple[str, ...]
    tables: bool
    audit: bool


def valid_ids() -> tuple[str, ...]:
    """Every id ``only`` accepts: figures, groups (``fig4`` = ``fig4a-c``), tables, audit."""
    return (*FIGURES, *figure_groups(), *PARTS)


def select(only: Sequence[str] | None) -> Selection:
    """Check and expand the ids of ``only`` (None: everything).

    Parameters
    ----------
    only : sequence of str or None
        Ids from :func:`valid_ids`: figure ids (``"fig4b"``), groups (``"fig4"``),
        ``"tables"`` or ``"audit"`` (which needs the tables); must not be empty.

    Raises
    ------
    ParameterError
        Naming ``only``, the unknown ids and every valid one.
    """
    if only is None:
        return Selection(tuple(FIGURES), True, True)
    groups = figure_groups()
    unknown = [i for i in only if i not in FIGURES and i not in groups and i not in PARTS]
    if unknown or not only:
        raise ParameterError("only", unknown or list(only),
                             "ids from " + ", ".join(valid_ids()))
    wanted: set[str] = set()
    for i in only:
        wanted.update(groups.get(i, (i,)))
    figs = tuple(f for f in FIGURES if f in wanted)
    return Selection(figs, "tables" in wanted or "audit" in wanted, "audit" in wanted)


def _jsonable(x: Any) -> Any:
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    return x


def results_json(rows: list[TableRow], entries: list[AuditEntry],
                 figs: list[tuple[FigureData, list[str]]]) -> dict[str, Any]:
    """The ``results.json`` object: ``tables``, ``audit``, ``figures``.

    Parameters
    ----------
    rows : list of TableRow
        The table rows (:func:`vibstab.paper.tables.all_rows`).
    entries : list of AuditEntry
        The audit's entries.
    figs : list of (FigureData, list of str)
        Each figure built, with the names of the files written for it.

    Returns
    -------
    dict
        JSON-ready: non-finite floats become None.
    """
    return {
        "tables": [_jsonable(r.to_json()) for r in rows],
        "audit": [e.to_json() for e in entries],
        "figures": [
            {"id": f.id, "files": files,
             "parameters": _jsonable({**f.parameters, "assumed": list(f.assumptions)})}
            for f, files in figs
        ],
    }


def _num(x: float | None, digits: int = 6) -> str:
    return "—" if x is None else f"{x:.{digits}g}"


def _err(x: float | None) -> str:
    return "" if x is None else f"{100 * x:+.3g} %"


_CSS = """
body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;font-size:12px;margin:0.5em 0 1em}
td,th{border:1px solid #ccc;padding:2px 6px;vertical-align:top}
th{background:#f3f3f3}
.holds{background:#e6f4e6}.holds-with-conditions{background:#fff6d6}
.does-not-hold{background:#f9dcdc}
.figs{display:grid;grid-template-columns:1fr 1fr;gap:1em}.wide{grid-column:1 / span 2}
figure{margin:0}figcaption{font-size:13px;color:#444}
img{max-width:100%}code{font-size:12px}
details{margin:0.5em 0 1.5em}summary{cursor:pointer;color:#036}
nav li{margin:0.1em 0}nav{font-size:14px}
"""


def _table(head: Sequence[str], body: Sequence[Sequence[str]], tid: str = "") -> str:
    ident = f" id='{tid}'" if tid else ""
    rows = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in body)
    return (f"<table{ident}><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head)
            + f"</tr>{rows}</table>")


def _collapsed(head: Sequence[str], body: Sequence[Sequence[str]], key: Sequence[float],
               tid: str, what: str, groups: Sequence[object] | None = None) -> str:
    """Rows of largest ``key`` in view, the whole table behind details.

    In view: the ``IN_VIEW`` largest, or with ``groups`` the largest of each group.
    """
    if groups is None:
        order = sorted(range(len(body)), key=lambda i: -key[i])[:IN_VIEW]
    else:
        best: dict[object, int] = {}
        for i, g in enumerate(groups):
            if g not in best or key[i] > key[best[g]]:
                best[g] = i
        order = list(best.values())
    top = [body[i] for i in sorted(order)]
    return (f"<p>In view, {what}:</p>" + _table(head, top, tid)
            + f"<details><summary>all {len(body)} rows</summary>"
            + _table(head, body) + "</details>")


def _audit_html(entries: list[AuditEntry]) -> str:
    out = []
    for anchor, heading in SECTIONS:
        mine = [e for e in entries if paper_section(e.ref) == anchor]
        if not mine:
            continue
        n = Counter(e.verdict for e in mine)
        out.append(f"<h3 id='audit-{anchor}'>{html.escape(heading)}</h3><p>{len(mine)} claims: "
                   + ", ".join(f"{v} {n.get(v, 0)}" for v in VERDICTS) + "</p>"
                   "<table><tr><th>ref</th><th>claim</th><th>verdict</th><th>evidence</th></tr>")
        for e in mine:
            cls = e.verdict.replace(" ", "-")
            out.append(f"<tr class='{cls}'><td>{html.escape(e.ref)}</td><td>"
                       f"{html.escape(e.claim)}</td><td>{html.escape(e.verdict)}</td><td>"
                       f"{html.escape(e.evidence)}</td></tr>")
        out.append("</table>")
    return "\n".join(out)


def _tables12_html(rows: list[TableRow]) -> str:
    t1 = {(r.feedback, r.highpass_filters, r.alpha, r.zeta): r for r in rows if r.table == "1"}
    t2 = {(r.feedback, r.highpass_filters, r.alpha, r.zeta): r for r in rows if r.table == "2"}
    head = ("feedback", "filters", "alpha", "zeta", "source", "Table 1 formula", "approx",
            "exact", "error", "Table 2 formula", "approx", "exact", "error")
    body, key, cells, stable = [], [], [], 0
    for k, r1 in t1.items():
        r2 = t2[k]
        if r1.exact_stable_for_all_gains and r1.approx_max_gain is None:
            stable += 1
            continue
        body.append((r1.feedback, str(r1.highpass_filters), f"{r1.alpha:g}", f"{r1.zeta:g}",
                     r1.source, f"{html.escape(r1.formula)} ({r1.gain_unit})",
                     _num(r1.approx_max_gain), _num(r1.exact_max_gain, 10),
                     _err(r1.relative_error), html.escape(r2.formula),
                     _num(r2.approx_critical_frequency), _num(r2.exact_critical_frequency, 10),
                     _err(r2.relative_error)))
        key.append(max(abs(r1.relative_error or 0.0), abs(r2.relative_error or 0.0)))
        cells.append((r1.feedback, r1.highpass_filters))
    return (f"<p>{stable} rows where formula and engine agree that the loop is stable for all "
            "gains are left out (they are in results.json).</p>"
            + _collapsed(head, body, key, "tables12-table", "for each cell the parameter point "
                         "where its formulas err most (either table)", cells))


def _table3_html(rows: list[TableRow]) -> str:
    head = ("feedback", "tau", "zeta", "formula", "gain unit", "approx g_max", "exact g_max",
            "error", "approx Omega_c", "exact Omega_c", "error")
    body, key = [], []
    for r in rows:
        if r.table != "3":
            continue
        body.append((r.feedback, f"{r.tau:g}", f"{r.zeta:g}", html.escape(r.formula),
                     r.gain_unit, _num(r.approx_max_gain), _num(r.exact_max_gain, 10),
                     _err(r.relative_error), _num(r.approx_critical_frequency),
                     _num(r.exact_critical_frequency, 10),
                     _err(r.relative_error_critical_frequency)))
        key.append(max(abs(r.relative_error or 0.0),
                       abs(r.relative_error_critical_frequency or 0.0)))
    return _collapsed(head, body, key, "table3-table",
                      f"the {IN_VIEW} rows with the largest approximation error")


def _derived_html() -> str:
    head = ("feedback", "filters", "g_max", "Omega_c", "sympy: exact constant")
    body = []
    for c in all_cells():
        if c.stable_for_all_gains:
            continue
        body.append((c.feedback, str(c.highpass_filters), html.escape(c.max_gain_formula),
                     html.escape(c.critical_frequency_formula),
                     f"<code>{html.escape(c.max_gain_coefficient)}</code>"))
    return (f"<details id='derived-table'><summary>{len(body)} cells (the others are "
            "unconditionally stable)</summary>" + _table(head, body) + "</details>")


def _forms_html() -> str:
    from .audit.section4 import velocity_delay_forms

    head = ("zeta", "tau", "exact g_max/c_crit", "1/(8 tau)", "(1 - 16 tau^2)/(8 tau)",
            "1/(8 tau) + 2 zeta/pi - 2 tau", "closer of the paper's two", "tau > 2 zeta/pi")
    body = [(f"{f.zeta:g}", f"{f.tau:g}", _num(f.exact, 8), _err(f.eq16), _err(f.text15),
             _err(f.derived), "(1 - 16 tau^2)/(8 tau)" if f.text15_closer else "1/(8 tau)",
             "yes" if f.tau > 2 * f.zeta / math.pi else "no")
            for f in velocity_delay_forms()]
    return _table(head, body, "eq16-table")


def _sensitivity_html() -> str:
    from . import section5 as s5

    head = ("figures", "feedback", "cut-off (Hz)", "power amplifier", "integrator corner",
            "max gain", "max gain (SI)", "critical frequency (Hz)")
    body, key = [], []
    for r in s5.sensitivity():
        canonical = r.power_amp_hz == s5.POWER_AMP_HIGHPASS_HZ.value and r.integrator_hz is None
        mark = " (canonical)" if canonical else ""
        body.append((r.figures + mark, r.feedback, f"{r.cutoff_hz:g}",
                     "none" if r.power_amp_hz is None else f"{r.power_amp_hz:g} Hz",
                     "—" if r.feedback == "acceleration" else
                     ("= cut-off" if r.integrator_hz is None else f"{r.integrator_hz:g} Hz"),
                     f"{_num(r.max_gain, 4)} {r.gain_unit}", f"{_num(r.max_gain_si, 4)} "
                     f"{r.si_unit}", _num(r.critical_frequency_hz, 4)))
        key.append(1.0 if canonical else 0.0)
    values = "".join(f"<tr><td>{html.escape(v.name)}</td><td>{v.value:g} {v.unit}</td>"
                     f"<td>{v.source}</td><td>{html.escape(v.why)}</td></tr>" for v in s5.MODEL)
    order = sorted(range(len(body)), key=lambda i: -key[i])[:4]
    return (
        "<p>The canonical model (<code>vibstab.paper.section5</code>), used by Figs 8 and 9, "
        "the audit and the shipped rig files:</p><table id='section5-model'><tr><th>value"
        "</th><th></th><th>source</th><th>why</th></tr>" + values + "</table>"
        "<p>Max gain against the two assumed corners (figure <a href='#sec5'>sec5</a>); the "
        "canonical rows:</p>" + _table(head, [body[i] for i in sorted(order)],
                                       "section5-sensitivity")
        + f"<details><summary>all {len(body)} rows (power amplifier none, 0.1-2 Hz; "
        "integrator at the cut-off, 0.1 Hz, 1 Hz)</summary>" + _table(head, body)
        + "</details>")


def _figures_html(figs: list[tuple[FigureData, bytes]]) -> str:
    out = []
    for f, png in figs:
        b64 = base64.b64encode(png).decode("ascii")
        wide = " class='wide'" if len(f.panels) > 1 else ""
        out.append(
            f"<figure id='{f.id}'{wide}><img alt='{html.escape(f.title)}' "
            f"src='data:image/png;base64,{b64}'><figcaption><b>{html.escape(f.title)}</b> "
            f"(<code>{f.id}.png</code>, <code>{f.id}.svg</code>; parameters and assumptions "
            "below the plot and in results.json)</figcaption></figure>")
    return "<div class='figs'>" + "\n".join(out) + "</div>"


def report_html(rows: list[TableRow], entries: list[AuditEntry],
                figs: list[tuple[FigureData, bytes]], seconds: float) -> str:
    """The self-contained HTML report (figures embedded as base64 PNG).

    Parameters
    ----------
    rows : list of TableRow
        The table rows (:func:`vibstab.paper.tables.all_rows`).
    entries : list of AuditEntry
        The audit's entries.
    figs : list of (FigureData, bytes)
        Each figure with its PNG image.
    seconds : float
        Build time in seconds, shown in the footer.
    """
    counts = Counter(e.verdict for e in entries)
    summary = ", ".join(f"{v}: {counts.get(v, 0)}" for v in VERDICTS)
    sections: list[tuple[str, str, str]] = []  # (anchor, heading, body)
    if entries:
        sections.append(("audit", "Audit of the paper's claims",
                         f"<p>{len(entries)} claims. {summary}.</p>" + _audit_html(entries)))
        sections.append(("section5", "Section 5: the rig and its assumed corners",
                         _sensitivity_html()))
        sections.append(("eq16", "Eqs 15-16: three forms of the delay limit",
                         "<p>Error (form/exact - 1) of each form against the exact engine "
                         "(velocity feedback, pure delay); the derived form is "
                         "<code>vibstab.paper.derive.velocity_delay_series</code>.</p>"
                         + _forms_html()))
    if rows:
        note = "" if have_sympy() else f" <b>{SYMPY_MISSING}.</b>"
        sections.append(("tables12", "Tables 1 and 2 (n identical high-pass filters)",
                         "<p>The paper's cells use its formulas (source \"paper\"); the cells "
                         "it leaves empty use the closed forms derived below (\"derived\"). "
                         "Error = approx/exact - 1.</p>" + _tables12_html(rows)))
        sections.append(("derived", "Closed forms for one to six filters (sympy)",
                         "<p>Velocity and displacement: leading-order loop at Omega ~ 1/alpha "
                         "(D ~ 1); acceleration: first order in 1/alpha near resonance, then "
                         "zeta -> 0 at fixed zeta alpha. See <code>vibstab.paper.derive</code>."
                         f"{note}</p>" + _derived_html()))
        sections.append(("table3", "Table 3 (pure delay tau, no filters)", _table3_html(rows)))
    if figs:
        sections.append(("figures", "Figures", _figures_html(figs)))
    toc = []
    for anchor, head, body in sections:
        subs = []
        for tid, label in (*((f"audit-{a}", h) for a, h in SECTIONS),
                           ("section5-model", "model values"),
                           ("section5-sensitivity", "sensitivity table"),
                           ("eq16-table", "forms table"), ("tables12-table", "Tables 1-2"),
                           ("derived-table", "derived cells"), ("table3-table", "Table 3")):
            if f"id='{tid}'" in body:
                subs.append(f"<li><a href='#{tid}'>{label}</a></li>")
        if anchor == "figures":
            subs = [f"<li><a href='#{f.id}'>{html.escape(f.title)}</a></li>" for f, _ in figs]
        toc.append(f"<li><a href='#{anchor}'>{html.escape(head)}</a>"
                   + (f"<ul>{''.join(subs)}</ul>" if subs else "") + "</li>")
    body_html = "\n".join(f"<h2 id='{a}'>{html.escape(h)}</h2>\n{b}" for a, h, b in sections)
    if "sec5" not in {f.id for f, _ in figs}:
        body_html = body_html.replace("<a href='#sec5'>sec5</a>", "<code>sec5</code>")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>vibstab: the paper reproduced and audited</title><style>{_CSS}</style></head><body>
<h1>Instabilities due to instrumentation phase-lead and phase-lag: reproduced and audited</h1>
<p>Generated by <code>vibstab paper</code> (vibstab {__version__}) in {seconds:.1f} s. Every
number comes from the exact engine (<code>vibstab.stability_limits</code>) or from
<code>vibstab.response</code>. Gains are normalised as in the paper's tables: g/m
(acceleration), g/c_crit (velocity), g/k (displacement); Section 2's figures use the
paper's g/c = (g/c_crit)/zeta.</p>
<nav id='contents'><h2>Contents</h2><ul>{''.join(toc)}</ul></nav>
{body_html}
</body></html>
"""


def _draw(names: tuple[str, ...], out_dir: Path, n_jobs: int, say: Callable[[str], None],
          with_audit: bool) -> tuple[ProcessPoolExecutor | None,
                                     list[Future[tuple[FigureData, list[str], bytes]]],
                                     Future[list[AuditEntry]] | None]:
    """Start the drawing processes; with the audit, its time-domain part goes first."""
    from .audit.timedomain import claims
    from .draw import build_and_save

    if n_jobs > 1 and len(names) > 1:
        say(f"drawing {len(names)} figures in {n_jobs} processes ...")
        pool = ProcessPoolExecutor(max_workers=n_jobs, mp_context=get_context("spawn"))
        td = pool.submit(claims) if with_audit else None
        return pool, [pool.submit(build_and_save, n, str(out_dir)) for n in names], td
    return None, [], None


def build(
    out_dir: Path,
    progress: Callable[[str], None] | None = None,
    *,
    jobs: int | None = None,
    only: Sequence[str] | None = None,
) -> BuildResult:
    """Compute everything (or ``only`` some of it) and write the report into ``out_dir``.

    Parameters
    ----------
    out_dir : pathlib.Path
        Output folder (created if needed).
    progress : callable, optional
        Called with one line of text before each long step.
    jobs : int, optional
        Processes that draw the figures while the tables and the audit are computed;
        ``min(2, cpu_count)`` by default, 1 to draw in this process.
    only : sequence of str, optional
        Ids to build (everything by default): figure ids (``fig4b``), groups (``fig4``
        for ``fig4a-c``), ``tables``, ``audit`` (which needs the tables). Checked before
        any work (:func:`select`); tables and audit are skipped when only figures are
        asked.

    Returns
    -------
    BuildResult
    """
    from .draw import build_and_save

    sel = select(only)
    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    out_dir.mkdir(parents=True, exist_ok=True)
    n_jobs = min(2, os.cpu_count() or 1) if jobs is None else max(1, int(jobs))
    pool, futures, td = _draw(sel.figures, out_dir, n_jobs, say, sel.audit)
    try:
        rows: list[TableRow] = []
        entries: list[AuditEntry] = []
        if sel.tables:
            say("tables 1-3 (exact engine; closed forms to six filters derived with sympy) ...")
            if not have_sympy():
                say("  note: " + SYMPY_MISSING)
            rows = all_rows()
        if sel.audit:
            say(f"audit of the paper's claims ({len(rows)} table rows) ...")
            entries = audit(rows, time_domain=None if td is None else td.result())
        drawn: list[tuple[FigureData, bytes]] = []
        listed: list[tuple[FigureData, list[str]]] = []
        for i, name in enumerate(sel.figures):
            if pool is None:
                say(f"drawing {name} ({i + 1}/{len(sel.figures)})")
                f, names, png = build_and_save(name, str(out_dir))
            else:
                f, names, png = futures[i].result()
            drawn.append((f, png))
            listed.append((f, names))
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    written = [out_dir / n for _, names in listed for n in names]
    say("writing results.json and report.html")
    res = out_dir / "results.json"
    res.write_text(json.dumps(results_json(rows, entries, listed), indent=1, allow_nan=False),
                   encoding="utf-8")
    rep = out_dir / "report.html"
    rep.write_text(report_html(rows, entries, drawn, time.perf_counter() - t0), encoding="utf-8")
    written.extend([res, rep])
    counts: Counter[str] = Counter(e.verdict for e in entries)
    return BuildResult(out_dir, tuple(written), time.perf_counter() - t0, dict(counts))
