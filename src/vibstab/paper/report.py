"""Build the report: figures (PNG and SVG), ``results.json`` and ``report.html``.

:func:`build` is what ``vibstab paper`` runs. ``results.json`` has exactly three keys,
``tables``, ``audit`` and ``figures``, with the entries described in issue 3.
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
from .audit import AuditEntry, audit
from .derive import SYMPY_MISSING, all_cells, have_sympy
from .figures import FigureData, all_figures
from .tables import TableRow, all_rows


@dataclass(frozen=True)
class BuildResult:
    """What :func:`build` wrote and how long it took."""

    out_dir: Path
    files: tuple[Path, ...]
    seconds: float
    verdicts: dict[str, int]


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
    """The ``results.json`` object: ``tables``, ``audit``, ``figures``."""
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
table{border-collapse:collapse;font-size:12px;margin:1em 0}
td,th{border:1px solid #ccc;padding:2px 6px;vertical-align:top}
th{background:#f3f3f3}
.holds{background:#e6f4e6}.holds-with-conditions{background:#fff6d6}
.does-not-hold{background:#f9dcdc}
figure{margin:1.5em 0}figcaption{font-size:12px;color:#444}
img{max-width:100%}
code{font-size:12px}
"""


def _audit_html(entries: list[AuditEntry]) -> str:
    out = ["<table><tr><th>ref</th><th>claim</th><th>verdict</th><th>evidence</th></tr>"]
    for e in entries:
        cls = e.verdict.replace(" ", "-")
        out.append(f"<tr class='{cls}'><td>{html.escape(e.ref)}</td><td>{html.escape(e.claim)}"
                   f"</td><td>{html.escape(e.verdict)}</td><td>{html.escape(e.evidence)}</td></tr>")
    out.append("</table>")
    return "\n".join(out)


def _tables12_html(rows: list[TableRow]) -> str:
    t1 = {(r.feedback, r.highpass_filters, r.alpha, r.zeta): r for r in rows if r.table == "1"}
    t2 = {(r.feedback, r.highpass_filters, r.alpha, r.zeta): r for r in rows if r.table == "2"}
    out = ["<table><tr><th>feedback</th><th>filters</th><th>alpha</th><th>zeta</th>"
           "<th>source</th><th>Table 1 formula</th><th>approx</th><th>exact</th><th>error</th>"
           "<th>Table 2 formula</th><th>approx</th><th>exact</th><th>error</th></tr>"]
    for key, r1 in t1.items():
        r2 = t2[key]
        out.append(
            f"<tr><td>{r1.feedback}</td><td>{r1.highpass_filters}</td><td>{r1.alpha:g}</td>"
            f"<td>{r1.zeta:g}</td><td>{r1.source}</td><td>{html.escape(r1.formula)} "
            f"({r1.gain_unit})</td><td>{_num(r1.approx_max_gain)}</td>"
            f"<td>{_num(r1.exact_max_gain, 10)}</td><td>{_err(r1.relative_error)}</td>"
            f"<td>{html.escape(r2.formula)}</td><td>{_num(r2.approx_critical_frequency)}</td>"
            f"<td>{_num(r2.exact_critical_frequency, 10)}</td><td>{_err(r2.relative_error)}</td>"
            "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _table3_html(rows: list[TableRow]) -> str:
    out = ["<table><tr><th>feedback</th><th>tau</th><th>zeta</th><th>formula</th>"
           "<th>gain unit</th><th>approx g_max</th><th>exact g_max</th><th>error</th>"
           "<th>approx Omega_c</th><th>exact Omega_c</th><th>error</th></tr>"]
    for r in rows:
        if r.table != "3":
            continue
        out.append(
            f"<tr><td>{r.feedback}</td><td>{r.tau:g}</td><td>{r.zeta:g}</td>"
            f"<td>{html.escape(r.formula)}</td><td>{r.gain_unit}</td>"
            f"<td>{_num(r.approx_max_gain)}</td><td>{_num(r.exact_max_gain, 10)}</td>"
            f"<td>{_err(r.relative_error)}</td><td>{_num(r.approx_critical_frequency)}</td>"
            f"<td>{_num(r.exact_critical_frequency, 10)}</td>"
            f"<td>{_err(r.relative_error_critical_frequency)}</td></tr>")
    out.append("</table>")
    return "\n".join(out)


def _derived_html() -> str:
    out = ["<table><tr><th>feedback</th><th>filters</th><th>g_max</th><th>Omega_c</th>"
           "<th>sympy: exact constant</th></tr>"]
    for c in all_cells():
        if c.stable_for_all_gains:
            out.append(f"<tr><td>{c.feedback}</td><td>{c.highpass_filters}</td>"
                       "<td colspan=3>unconditionally stable</td></tr>")
            continue
        out.append(f"<tr><td>{c.feedback}</td><td>{c.highpass_filters}</td>"
                   f"<td>{html.escape(c.max_gain_formula)}</td>"
                   f"<td>{html.escape(c.critical_frequency_formula)}</td>"
                   f"<td><code>{html.escape(c.max_gain_coefficient)}</code></td></tr>")
    out.append("</table>")
    return "\n".join(out)


def report_html(rows: list[TableRow], entries: list[AuditEntry],
                figs: list[tuple[FigureData, bytes]], seconds: float) -> str:
    """The self-contained HTML report (figures embedded as base64 PNG)."""
    counts = Counter(e.verdict for e in entries)
    summary = ", ".join(f"{v}: {counts.get(v, 0)}"
                        for v in ("holds", "holds with conditions", "does not hold"))
    fig_html = []
    for f, png in figs:
        b64 = base64.b64encode(png).decode("ascii")
        fig_html.append(
            f"<figure id='{f.id}'><img alt='{html.escape(f.title)}' "
            f"src='data:image/png;base64,{b64}'><figcaption><b>{html.escape(f.title)}</b>. "
            f"{html.escape(f.caption())}</figcaption></figure>")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>vibstab: the paper reproduced and audited</title><style>{_CSS}</style></head><body>
<h1>Instabilities due to instrumentation phase-lead and phase-lag: reproduced and audited</h1>
<p>Generated by <code>vibstab paper</code> (vibstab {__version__}) in {seconds:.1f} s. Every
number below comes from the exact engine (<code>vibstab.stability_limits</code>, polynomial
roots or certified bracketing) or from <code>vibstab.response</code> (mean-square response).
Gains are normalised as in the paper's tables: g/m (acceleration), g/c_crit (velocity),
g/k (displacement); Section 2's figures use the paper's g/c = (g/c_crit)/zeta.</p>
<h2>Audit</h2><p>{len(entries)} claims. {summary}.</p>
{_audit_html(entries)}
<h2>Tables 1 and 2 (max gain and critical frequency, n identical high-pass filters)</h2>
<p>The paper's cells use its formulas; cells it leaves empty ("—") use the closed forms
derived below. Error = approx/exact - 1.</p>
{_tables12_html(rows)}
<h3>Closed forms for one to six filters (derived with sympy)</h3>
<p>Velocity and displacement: leading-order loop at Omega ~ 1/alpha (D ~ 1); acceleration:
first order in 1/alpha near resonance, then zeta -> 0 at fixed zeta alpha. See
<code>vibstab.paper.derive</code>.{'' if have_sympy() else ' <b>' + SYMPY_MISSING + '.</b>'}</p>
{_derived_html()}
<h2>Table 3 (pure delay tau, no filters)</h2>
{_table3_html(rows)}
<h2>Figures</h2>
{''.join(fig_html)}
</body></html>
"""


def build(
    out_dir: Path,
    progress: Callable[[str], None] | None = None,
    *,
    jobs: int | None = None,
    only: Sequence[str] | None = None,
) -> BuildResult:
    """Compute everything and write the report into ``out_dir`` (created if needed).

    Parameters
    ----------
    out_dir : pathlib.Path
        Output folder.
    progress : callable, optional
        Called with one line of text before each long step.
    jobs : int, optional
        Processes that draw the figures while the tables and the audit are computed;
        ``min(2, cpu_count)`` by default, 1 to draw in this process.
    only : sequence of str, optional
        Figure ids to draw (all by default); tables and audit are always complete.

    Returns
    -------
    BuildResult
    """
    from .draw import save_named

    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    out_dir.mkdir(parents=True, exist_ok=True)
    say("figure data ...")
    figs = all_figures()
    if only is not None:
        unknown = set(only) - {f.id for f in figs}
        if unknown:
            from ..errors import ParameterError

            raise ParameterError("only", sorted(unknown), "figure ids such as fig2a, fig8b")
        figs = [f for f in figs if f.id in set(only)]
    n_jobs = min(2, os.cpu_count() or 1) if jobs is None else max(1, int(jobs))
    pool: ProcessPoolExecutor | None = None
    futures: list[Future[tuple[list[str], bytes]]] = []
    if n_jobs > 1 and len(figs) > 1:
        say(f"drawing {len(figs)} figures in {n_jobs} processes ...")
        pool = ProcessPoolExecutor(max_workers=n_jobs, mp_context=get_context("spawn"))
        futures = [pool.submit(save_named, f, str(out_dir)) for f in figs]
    try:
        say("tables 1-3 (exact engine; closed forms to six filters derived with sympy) ...")
        if not have_sympy():
            say("  note: " + SYMPY_MISSING)
        rows = all_rows()
        say(f"audit of the paper's claims ({len(rows)} table rows) ...")
        entries = audit(rows)
        drawn: list[tuple[FigureData, bytes]] = []
        listed: list[tuple[FigureData, list[str]]] = []
        for i, f in enumerate(figs):
            if pool is None:
                say(f"drawing {f.id} ({i + 1}/{len(figs)})")
                names, png = save_named(f, str(out_dir))
            else:
                names, png = futures[i].result()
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
    seconds = time.perf_counter() - t0
    rep = out_dir / "report.html"
    rep.write_text(report_html(rows, entries, drawn, seconds), encoding="utf-8")
    written.extend([res, rep])
    counts: Counter[str] = Counter(e.verdict for e in entries)
    return BuildResult(out_dir, tuple(written), time.perf_counter() - t0, dict(counts))
