"""``vibstab app`` in a real browser: Playwright driving Debian's Chromium.

A fixture serves the app on a free loopback port in a background thread and stops it.
Environment: ``VIBSTAB_CHROMIUM`` (the browser, default ``chromium`` on the PATH or
/usr/bin/chromium), ``VIBSTAB_APP_SCREENSHOT`` (where to save the screenshot, default a
temporary folder), ``VIBSTAB_APP_TIMINGS`` (a JSON file for the slider timings).
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

import vibstab as vs
from vibstab.cli import main
from vibstab.paper import figures as pf

sync_api = pytest.importorskip("playwright.sync_api")
pytest.importorskip("dash")

from vibstab.app.server import create_app, make_server  # noqa: E402

CHROMIUM = os.environ.get("VIBSTAB_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
if not os.path.exists(CHROMIUM):
    pytest.skip(f"no Chromium at {CHROMIUM} (apt-get install -y chromium)",
                allow_module_level=True)

READY = "(() => { const e = document.getElementById('verdict'); " \
        "return e !== null && e.textContent !== 'computing...'; })()"
TIMEOUT_MS = 30000


class Server:
    """The app served on a free port in a background thread."""

    def __init__(self, timeout_s: float) -> None:
        self.app = create_app(timeout_s=timeout_s)
        self.srv = make_server(self.app, "127.0.0.1", 0)
        self.url = f"http://127.0.0.1:{self.srv.server_port}/"
        self.thread = threading.Thread(target=self.srv.serve_forever, daemon=True)
        self.thread.start()

    def stop(self) -> None:
        self.srv.shutdown()
        self.srv.server_close()
        self.thread.join(10)
        self.app.vibstab_worker.close()


@pytest.fixture(scope="module")
def server() -> Iterator[Server]:
    s = Server(timeout_s=30.0)
    s.app.vibstab_worker.start()
    yield s
    s.stop()


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


@pytest.fixture
def page(browser: Any, server: Server) -> Iterator[Any]:
    """A page that records every request: none may leave the server."""
    ctx = browser.new_context(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    pg = ctx.new_page()
    pg.set_default_timeout(TIMEOUT_MS)
    requests: list[str] = []
    pg.on("request", lambda r: requests.append(r.url))
    yield pg
    ctx.close()
    foreign = [u for u in requests if not u.startswith(server.url) and not u.startswith("blob:")
               and not u.startswith("data:")]
    assert foreign == []


def open_view(page: Any, url: str) -> Any:
    response = page.goto(url)
    page.wait_for_function(READY)
    return response


def text(page: Any, selector: str) -> str:
    return str(page.inner_text(selector)).strip()


def block(kind: str, i: int) -> str:
    return f'[id=\'{{"index":{i},"type":"{kind}"}}\']'


def wait_changed(page: Any, selector: str, old: str) -> None:
    page.wait_for_function(
        "([s, old]) => { const e = document.querySelector(s); "
        "return e !== null && (e.value !== undefined ? e.value : e.textContent) !== old; }",
        arg=[selector, old])


POLES_AT = ("(g) => { const gd = document.querySelector('#poles .js-plotly-plot'); "
            "return gd && gd.data && gd.data.length > 2 && gd.data[2].name.endsWith(g); }")


def wait_poles(page: Any, gain: float) -> None:
    """Wait until the pole map shows the poles at ``gain``."""
    page.wait_for_function(POLES_AT, arg=f"= {gain:.6g}")


def max_gain(page: Any) -> float:
    return float(text(page, "#max-gain"))


def test_preset_shows_library_max_gain(page: Any, server: Server) -> None:
    open_view(page, server.url)
    for label, loop in (("Fig. 4b", pf.fig4_loop("velocity")),
                        ("Figs 5 and 6c", pf.delay_loop("displacement"))):
        old = text(page, "#max-gain")
        page.click("#preset")
        page.get_by_role("option", name=label).click()
        wait_changed(page, "#max-gain", old)
        exact = vs.stability_limits(loop).max_gain
        assert exact is not None
        assert f"{max_gain(page):.6g}" == f"{exact:.6g}"
        assert text(page, "#verdict").startswith("stable")  # 99.9 % of the max gain
        gain = pf.FRACTION * exact
        wait_poles(page, gain)
        poles = vs.closed_loop_poles(loop, gain).poles
        drawn = page.evaluate("document.querySelector('#poles .js-plotly-plot').data[2].x")
        assert len(drawn) == sum(2 if p.imag != 0 else 1 for p in poles)
        assert max(drawn) == pytest.approx(poles[0].real, rel=1e-9)
    assert "delay=0.1" in page.url and "gain_fraction=0.999" in page.url


def test_editing_a_block_updates_the_verdict(page: Any, server: Server) -> None:
    open_view(page, server.url + "?feedback=velocity&zeta=0.05&highpass=2&alpha=10&gain=8")
    assert text(page, "#verdict") == "stable at g/c_crit = 8"
    old = text(page, "#max-gain")
    page.fill(block("block-value", 0), "1")
    page.press(block("block-value", 0), "Enter")
    wait_changed(page, "#max-gain", old)
    lim = vs.stability_limits(vs.make_loop("velocity", 0.05, alphas=[1.0, 10.0]))
    assert lim.max_gain is not None and not lim.is_stable(8.0)
    assert max_gain(page) == pytest.approx(lim.max_gain, rel=1e-9)
    assert text(page, "#verdict").startswith("UNSTABLE at g/c_crit = 8")
    assert "alpha=1,10" in page.url
    # remove the first block: one high-pass filter, stable for all gains
    page.click(block("block-remove", 0))
    page.wait_for_function("document.getElementById('max-gain').textContent === 'unbounded'")
    assert text(page, "#verdict") == "stable at g/c_crit = 8"
    # add one: a new high-pass of alpha 10 (max gain of Eq. 7 again)
    page.click("#add-block")
    wait_changed(page, "#max-gain", "unbounded")
    exact = vs.stability_limits(vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0))
    assert exact.max_gain is not None
    assert max_gain(page) == pytest.approx(exact.max_gain, rel=1e-9)
    # the physical form: the same loop around a plant of 1 kg and 1 Hz, corners in Hz
    page.get_by_text("physical (SI)").click()
    page.wait_for_function("document.getElementById('mass').value === '1'")
    assert page.input_value(block("block-value", 0)) == "0.1"
    page.wait_for_function("location.search.includes('highpass_hz=0.1,0.1')")
    assert max_gain(page) == pytest.approx(exact.max_gain, rel=1e-9)


def test_url_round_trip_restores_the_view(page: Any, browser: Any, server: Server) -> None:
    open_view(page, server.url + "?feedback=displacement&zeta=0.02&highpass=3&alpha=20"
                                 "&gain_fraction=0.5")
    old = text(page, "#max-gain")
    page.fill("#zeta", "0.03")
    page.press("#zeta", "Enter")
    wait_changed(page, "#max-gain", old)
    old = page.input_value("#gain")
    page.locator("[role=slider]").press("ArrowRight")
    wait_changed(page, "#gain", old)
    page.wait_for_load_state("networkidle")
    view = {s: text(page, s) for s in ("#verdict", "#max-gain", "#results table",
                                       "#gain-fraction")}
    gain = page.input_value("#gain")
    url = page.url
    assert "zeta=0.03" in url and not url.endswith("gain_fraction=0.5")
    other = browser.new_page()
    try:
        open_view(other, url)
        assert {s: text(other, s) for s in view} == view
        assert other.input_value("#gain") == gain
        assert other.input_value("#zeta") == "0.03"
        assert other.url == url
    finally:
        other.close()


def test_bad_query_inline_errors_then_good_request(page: Any, server: Server) -> None:
    response = open_view(page, server.url + "?zeta=-1&alpha=abc")
    assert response.status == 200
    assert text(page, "#zeta-error") == "zeta must be a finite number > 0 (got '-1')"
    assert text(page, block("block-error", 0)) == "alpha must be a number (got 'abc')"
    assert text(page, "#verdict") == "fix the fields marked in red"
    assert page.input_value("#zeta") == "-1"  # shown as typed
    open_view(page, server.url + "?highpass=40&alpha=1&colour=red")
    assert "at most 12 blocks" in text(page, "#blocks-error")
    assert "unknown parameter 'colour'" in text(page, "#query-error")
    open_view(page, server.url + "?feedback=velocity&zeta=0.05&highpass=2&alpha=10")
    assert text(page, "#zeta-error") == ""
    assert max_gain(page) == pytest.approx(10.10298971, rel=1e-9)


def test_downloaded_toml_gives_the_same_max_gain(page: Any, server: Server, tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    query = ("?feedback=velocity&zeta=0.02&chain=highpass:50,integrator:200,"
             "lowpass2:30:0.7,delay:0.001&gain_fraction=0.5")
    open_view(page, server.url + query)
    shown = max_gain(page)
    with page.expect_download() as info:
        page.click("#export-toml")
    path = tmp_path / "rig.toml"
    info.value.save_as(path)
    with page.expect_download() as info:
        page.click("#export-json")
    results = tmp_path / "results.json"
    info.value.save_as(results)
    capsys.readouterr()
    assert main(["analyse", str(path), "--json"]) == 0
    analysed = json.loads(capsys.readouterr().out)
    assert f"{analysed['max_gain']:.10g}" == text(page, "#max-gain")
    assert analysed["max_gain"] == pytest.approx(shown, rel=1e-9)
    saved = json.loads(results.read_text())
    assert saved["limits"]["max_gain"] == pytest.approx(shown, rel=1e-9)
    assert saved["gain_fraction"] == pytest.approx(0.5, rel=1e-12)
    # each plot as SVG and PNG, drawn in the browser
    for fmt, magic in (("svg", b"<svg"), ("png", b"\x89PNG")):
        with page.expect_download() as info:
            page.click(f"#save-nyquist-{fmt}")
        image = tmp_path / f"nyquist.{fmt}"
        info.value.save_as(image)
        assert image.read_bytes().startswith(magic)
        assert info.value.suggested_filename == f"vibstab-nyquist.{fmt}"


PAINTED = "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"


class CpuClock:
    """Where a slider move's time goes: CPU seconds of this process (the server's
    threads) and of the worker process, and the duration of the page's main-thread tasks
    (Chrome's ``TaskDuration``: script, style, layout, paint)."""

    def __init__(self, page: Any, server: Server) -> None:
        self.cdp = page.context.new_cdp_session(page)
        self.cdp.send("Performance.enable")
        self.worker = server.app.vibstab_worker

    def _worker_seconds(self) -> float:
        proc = self.worker._proc
        try:
            fields = Path(f"/proc/{proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
        except (AttributeError, OSError):
            return 0.0
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def __call__(self) -> tuple[float, float, float]:
        metrics = {m["name"]: m["value"] for m in self.cdp.send("Performance.getMetrics")[
            "metrics"]}
        return time.process_time(), self._worker_seconds(), float(metrics["TaskDuration"])


def _slider_moves(page: Any, n: int, cpu: CpuClock) -> dict[str, list[float]]:
    """For ``n`` moves: seconds from a key press on the slider to the re-rendered results
    and Nyquist and mobility plots (``main``), and to the pole map and the time response
    too (``full``); and the parts of :class:`CpuClock`."""
    out: dict[str, list[float]] = {"main": [], "full": [], "server": [], "worker": [],
                                   "page": []}
    thumb = page.locator("[role=slider]")
    for _ in range(n):
        old_gain = page.input_value("#gain")
        old_plot = str(page.locator("#nyquist .legend").text_content())
        c0 = cpu()
        t0 = time.perf_counter()
        thumb.press("ArrowRight")
        wait_changed(page, "#gain", old_gain)
        wait_changed(page, "#nyquist .legend", old_plot)  # the plot is redrawn too
        page.evaluate(PAINTED)  # and painted
        out["main"].append(time.perf_counter() - t0)
        gain = float(page.input_value("#gain"))
        wait_poles(page, gain)
        page.evaluate(PAINTED)
        out["full"].append(time.perf_counter() - t0)
        for key, x0, x1 in zip(("server", "worker", "page"), c0, cpu(), strict=True):
            out[key].append(x1 - x0)
        assert f"= {gain:.6g}" in text(page, "#verdict")
    return out


def _summary(t: list[float]) -> dict[str, Any]:
    return {"median_ms": round(1e3 * statistics.median(t)), "max_ms": round(1e3 * max(t)),
            "all_ms": [round(1e3 * x) for x in t]}


def test_slider_timings_recorded(page: Any, server: Server, tmp_path: Path,
                                 record_property: Any) -> None:
    timings: dict[str, Any] = {"load_average_1min": round(os.getloadavg()[0], 1)}
    cpu = CpuClock(page, server)
    for name, query in (("rational (Fig. 4b)", "feedback=velocity&zeta=0.05&highpass=2"
                                               "&alpha=10&gain_fraction=0.3"),
                        ("delay (Fig. 6b)", "feedback=velocity&zeta=0.05&delay=0.1"
                                            "&gain_fraction=0.3")):
        open_view(page, server.url + "?" + query)
        page.locator("[role=slider]").press("ArrowRight")  # warm the caches of this loop
        page.wait_for_load_state("networkidle")
        t = _slider_moves(page, 6, cpu)
        timings[name] = {"results and Nyquist/mobility": _summary(t["main"]),
                         "with poles and time response": _summary(t["full"]),
                         "server CPU": _summary(t["server"]),
                         "worker CPU": _summary(t["worker"]),
                         "page main-thread tasks": _summary(t["page"])}
    record_property("slider_timings", timings)
    print("slider re-render timings:", json.dumps(timings))
    out = os.environ.get("VIBSTAB_APP_TIMINGS")
    if out:
        Path(out).write_text(json.dumps(timings, indent=2) + "\n")
    open_view(page, server.url + "?feedback=velocity&zeta=0.05&highpass=2&alpha=10"
                                 "&gain_fraction=0.9")
    exact = vs.stability_limits(pf.fig4_loop("velocity")).max_gain
    assert exact is not None
    wait_poles(page, 0.9 * exact)
    shot = Path(os.environ.get("VIBSTAB_APP_SCREENSHOT") or tmp_path / "app.png")
    page.screenshot(path=str(shot), full_page=True)
    assert shot.stat().st_size > 10000
    assert all(len(x["all_ms"]) == 6 for k, v in timings.items() if k.endswith(")")
               for x in v.values())


def test_cannot_assess_in_time(browser: Any) -> None:
    s = Server(timeout_s=1e-6)  # no computation finishes in a microsecond
    try:
        pg = browser.new_page()
        open_view(pg, s.url + "?feedback=velocity&zeta=0.05&highpass=2&alpha=10")
        assert text(pg, "#verdict") == "cannot assess in time"
        open_view(pg, s.url + "?feedback=acceleration&zeta=0.05&delay=0.1")
        assert text(pg, "#verdict") == "cannot assess in time"  # and it still serves
        pg.close()
    finally:
        s.stop()
