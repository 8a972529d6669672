"""Slider re-render cost of ``vibstab app`` in Chromium, with the page's work broken down.

Serves the app on a free port, opens a loop, presses the slider's arrow key ``--moves``
times, and prints JSON: for each loop the wall time from the key press to the repainted
results and plots (median, max), and from a Chrome trace of the renderer's main thread
the time in its tasks (``RunTask``, wall and thread CPU time) and the CPU time of what
ran inside them (script, style, layout, paint, garbage collection). On a loaded machine
the wall time grows by the time the renderer waits for a core; the CPU time does not.
The server's share is printed by ``tests/test_app_browser.py -k timings -s``.

    python benchmarks/bench_app.py [--moves 6] [--chromium /usr/bin/chromium]
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import shutil
import statistics
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from playwright.sync_api import sync_playwright

from vibstab.app.server import create_app, make_server

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
LOOPS = {
    "rational (Fig. 4b)": "feedback=velocity&zeta=0.05&highpass=2&alpha=10&gain_fraction=0.3",
    "delay (Fig. 6b)": "feedback=velocity&zeta=0.05&delay=0.1&gain_fraction=0.3",
}
READY = ("(() => { const e = document.getElementById('verdict'); "
         "return e !== null && e.textContent !== 'computing...'; })()")
POLES_AT = ("(g) => { const gd = document.querySelector('#poles .js-plotly-plot'); "
            "return gd && gd.data && gd.data.length > 2 && gd.data[2].name.endsWith(g); }")
PAINTED = "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"
INNER = {"script": ("FunctionCall", "TimerFire", "EvaluateScript", "EventDispatch"),
         "style and layout": ("UpdateLayoutTree", "Layout"),
         "paint": ("Paint", "PrePaint", "Layerize", "Commit"),
         "garbage collection": ("MinorGC", "MajorGC")}


def _moves(page: Any, n: int) -> list[float]:
    out = []
    thumb = page.locator("[role=slider]")
    for _ in range(n):
        old = page.input_value("#gain")
        t0 = time.perf_counter()
        thumb.press("ArrowRight")
        page.wait_for_function("(old) => document.getElementById('gain').value !== old",
                               arg=old)
        gain = float(page.input_value("#gain"))
        page.wait_for_function(POLES_AT, arg=f"= {gain:.6g}")
        page.evaluate(PAINTED)
        out.append(time.perf_counter() - t0)
    return out


def _breakdown(trace: Path, moves: int) -> dict[str, float]:
    data = json.loads(trace.read_text())
    events = data["traceEvents"] if isinstance(data, dict) else data
    main = {(e["pid"], e["tid"]) for e in events
            if e.get("name") == "thread_name" and e["args"].get("name") == "CrRendererMain"}
    wall: collections.Counter[str] = collections.Counter()
    cpu: collections.Counter[str] = collections.Counter()
    for e in events:
        if (e.get("pid"), e.get("tid")) in main and e.get("ph") == "X" and "dur" in e:
            wall[e["name"]] += e["dur"] / 1000.0
            cpu[e["name"]] += e.get("tdur", 0) / 1000.0
    out = {"main-thread tasks (wall)": wall["RunTask"] / moves,
           "main-thread tasks (CPU)": cpu["RunTask"] / moves}
    for key, names in INNER.items():
        out[f"{key} (CPU)"] = sum(cpu[n] for n in names) / moves
    return {k: round(v, 1) for k, v in out.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--moves", type=int, default=6)
    ap.add_argument("--chromium", default=os.environ.get("VIBSTAB_CHROMIUM")
                    or shutil.which("chromium") or "/usr/bin/chromium")
    opts = ap.parse_args()
    app = create_app(timeout_s=30.0)
    srv = make_server(app, "127.0.0.1", 0)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    app.vibstab_worker.start()
    base = f"http://127.0.0.1:{srv.server_port}/"
    report: dict[str, Any] = {"load_average_1min": round(os.getloadavg()[0], 1),
                              "cpus": os.cpu_count(), "moves": opts.moves}
    try:
        with sync_playwright() as p, tempfile.TemporaryDirectory() as tmp:
            browser = p.chromium.launch(executable_path=opts.chromium, args=ARGS)
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            for name, query in LOOPS.items():
                page.goto(f"{base}?{query}")
                page.wait_for_function(READY)
                _moves(page, 1)  # warm the worker's caches for this loop
                trace = Path(tmp) / "trace.json"
                browser.start_tracing(page=page, path=str(trace),
                                      categories=["devtools.timeline",
                                                  "disabled-by-default-devtools.timeline"])
                wall = _moves(page, opts.moves)
                browser.stop_tracing()
                report[name] = {
                    "wall_ms": {"median": round(1e3 * statistics.median(wall)),
                                "max": round(1e3 * max(wall)),
                                "all": [round(1e3 * x) for x in wall]},
                    "renderer_ms_per_move": _breakdown(trace, opts.moves),
                }
            browser.close()
    finally:
        srv.shutdown()
        app.vibstab_worker.close()
    report["load_average_1min_after"] = round(os.getloadavg()[0], 1)
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
