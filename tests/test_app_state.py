"""The app's state, exports, presets and worker (no browser; see test_app_browser.py)."""

from __future__ import annotations

import math
import time
import tomllib

import pytest
from hypothesis import given
from hypothesis import strategies as st

import vibstab as vs
from vibstab.app.compute import CannotAssessInTime, ComputationError, Worker, analyse, dynamics
from vibstab.app.export import results_dict, rig_toml
from vibstab.app.presets import PRESETS, preset
from vibstab.app.state import (
    KINDS,
    MAX_BLOCKS,
    SECOND_ORDER,
    BlockForm,
    Form,
    form_from_loop,
    form_from_query,
    form_to_query,
    validate,
)
from vibstab.cli import build_parser, main
from vibstab.cli.cmd_limit import loop_from_args
from vibstab.paper import figures as pf
from vibstab.rig.rigfile import parse_rig


def _valid(query: str) -> vs.Loop:
    form, errors = form_from_query(query)
    assert errors == {}
    valid, messages = validate(form)
    assert messages == {} and valid is not None
    return valid.loop


# --- the query uses the CLI's flag names: the same query as flags gives the same loop ---

CLI_QUERIES = [
    "feedback=velocity&zeta=0.05&highpass=2&alpha=10",
    "feedback=acceleration&zeta=0.01&alpha=10,20",
    "feedback=displacement&zeta=0.2&alpha=5&lowpass=40,50&delay=0.01",
    "feedback=velocity&mass=2.9&stiffness=4800&damping=36&highpass_hz=1,0.1&lowpass_hz=2000"
    "&delay_s=5e-5",
    "feedback=velocity&mass=2.9&stiffness=4800&damping=36&highpass-hz=1",
]


@pytest.mark.parametrize("query", CLI_QUERIES)
def test_query_builds_the_cli_loop(query: str) -> None:
    argv = ["limit"]
    for pair in query.split("&"):
        key, value = pair.split("=")
        argv += [f"--{key.replace('_', '-')}", value]
    args = build_parser().parse_args(argv)
    assert _valid(query) == loop_from_args(args)


def test_query_written_with_flag_names() -> None:
    loop = vs.make_loop("velocity", 0.05, alphas=[10.0, 20.0], lowpass=[40.0], delay=0.1)
    q = form_to_query(form_from_loop(loop, "gain", 2.0))
    assert q == "feedback=velocity&zeta=0.05&alpha=10,20&lowpass=40&delay=0.1&gain=2"
    phys = vs.make_physical_loop("velocity", 2.0, 800.0, 4.0, highpass_hz=[1.0], delay_s=0.001)
    q = form_to_query(form_from_loop(phys, "gain_si", 50.0))
    assert q == ("feedback=velocity&mass=2&stiffness=800&damping=4&highpass_hz=1"
                 "&delay_s=0.001&gain_si=50")
    assert _valid(q) == phys


def test_chain_form_for_other_chains() -> None:
    plant = vs.Plant(0.05)
    loop = vs.Loop.from_sensor(plant, "acceleration", [vs.LowPass(40.0), vs.HighPass(10.0),
                                                       vs.LeakyIntegrator(100.0)])
    q = form_to_query(form_from_loop(loop))
    assert "chain=lowpass:40,highpass:10,integrator:100" in q
    assert _valid(q) == loop


_number = st.floats(1e-3, 1e3).map(lambda x: f"{x:.6g}")
_text = st.one_of(_number, st.sampled_from(["abc", "-1", "", "1e400", "nan", " 2 "]))


@st.composite
def forms(draw: st.DrawFn) -> Form:
    physical = draw(st.booleans())
    kinds = draw(st.lists(st.sampled_from(sorted(KINDS)), max_size=MAX_BLOCKS))
    blocks = tuple(BlockForm(k, draw(_text).strip(), draw(_number) if k in SECOND_ORDER else "")
                   for k in kinds)
    gain_kind = draw(st.sampled_from(["gain_fraction", "gain", "gain_si"] if physical
                                     else ["gain_fraction", "gain"]))
    feedback = draw(st.sampled_from(["acceleration", "velocity", "displacement"]))
    if physical:
        return Form(feedback, "physical", "", draw(_number), draw(_number), draw(_number),
                    blocks, gain_kind, draw(_number))
    return Form(feedback, "normalised", draw(_number), blocks=blocks, gain_kind=gain_kind,
                gain_value=draw(_number))


@given(forms())
def test_query_round_trip(form: Form) -> None:
    back, errors = form_from_query(form_to_query(form))
    assert errors == {}
    assert back == form


# --- validation: messages beside the fields, never an exception ---


def test_bad_values_give_messages() -> None:
    form, errors = form_from_query("zeta=-1&alpha=abc")
    assert errors == {}
    valid, messages = validate(form)
    assert valid is None
    assert messages == {"zeta": "zeta must be a finite number > 0 (got '-1')",
                        "block-0": "alpha must be a number (got 'abc')"}


@pytest.mark.parametrize(("query", "key", "text"), [
    ("zeta=0.05&colour=red", "query", "unknown parameter 'colour'"),
    ("zeta=0.05&highpass=abc&alpha=10", "blocks", "highpass must be an integer >= 0"),
    ("zeta=0.05&highpass=1000000&alpha=10", "blocks", "at most 12 blocks"),
    ("zeta=0.05&alpha=" + ",".join(["10"] * 13), "blocks", "at most 12 blocks"),
    ("zeta=0.05&highpass=2&alpha=1,2", "blocks", "alpha must be one number"),
    ("zeta=0.05&mass=1", "blocks", "must be absent in the physical form"),
    ("zeta=0.05&gain=1&gain_fraction=0.5", "gain", "give one of"),
    ("zeta=0.05&gain_si=1", "gain", "gain_si needs the physical form"),
    ("zeta=0.05&chain=bogus:1", "blocks", "chain entry 1"),
])
def test_query_messages(query: str, key: str, text: str) -> None:
    form, errors = form_from_query(query)
    assert text in errors[key]
    assert len(form.blocks) <= MAX_BLOCKS


@pytest.mark.parametrize(("form", "key", "text"), [
    (Form(feedback="speed"), "feedback", "feedback must be one of"),
    (Form(mode="physical", mass="2", stiffness="", damping="1"), "stiffness",
     "stiffness must be a number"),
    (Form(blocks=(BlockForm("integrator", "10"),), feedback="acceleration"), "blocks",
     "integrator"),
    (Form(blocks=(BlockForm("lowpass2", "5", "-0.1"),)), "block-0", "damping must be"),
    (Form(gain_kind="gain", gain_value="0"), "gain", "gain must be a finite number > 0"),
    (Form(zeta="1e-12"), "zeta", "zeta"),  # outside the library's domain
    (Form(blocks=(BlockForm("highpass", "1e12"),)), "block-0", "alpha"),
    (Form(blocks=tuple(BlockForm("highpass", "10") for _ in range(13))), "blocks",
     "at most 12"),
])
def test_field_messages(form: Form, key: str, text: str) -> None:
    valid, messages = validate(form)
    assert valid is None
    assert text in messages[key]


def test_second_order_blocks() -> None:
    # a second-order low-pass with damping 1 is two first-order low-pass filters
    two = _valid("zeta=0.05&feedback=displacement&lowpass=3,3")
    second = _valid("zeta=0.05&feedback=displacement&chain=lowpass2:3:1")
    a = vs.stability_limits(two).max_gain
    b = vs.stability_limits(second).max_gain
    assert a is not None and b is not None
    assert b == pytest.approx(a, rel=1e-10)


# --- presets: the paper package's own loops ---


@pytest.mark.parametrize("p", PRESETS, ids=lambda p: p.id)
def test_presets_are_the_paper_loops(p) -> None:  # type: ignore[no-untyped-def]
    loop = _valid(p.query())
    a = vs.stability_limits(p.loop()).max_gain
    b = vs.stability_limits(loop).max_gain
    assert a is not None and b is not None
    assert b == pytest.approx(a, rel=1e-12)


def test_preset_loops() -> None:
    assert preset("fig4b").loop() == pf.fig4_loop("velocity")
    assert preset("fig6c").loop() == pf.delay_loop("displacement")
    assert preset("fig9a").loop() == pf.rig_loop("velocity", 1.0)
    assert len(PRESETS) == 15  # 3b x 3, 4a-c, 5/6a-c, rig 8a-d, 9a-b


# --- exports ---

EXPORTS = [
    "feedback=velocity&zeta=0.05&highpass=2&alpha=10",
    "feedback=velocity&zeta=0.02&chain=highpass:50,integrator:200,lowpass:40,delay:0.001",
    "feedback=displacement&zeta=0.1&chain=highpass2:20:0.7,lowpass2:30:0.5",
    "feedback=velocity&mass=2.9&stiffness=4800&damping=36&chain=highpass:1,integrator:0.1,"
    "lowpass:2000,delay:5e-5",
]


@pytest.mark.parametrize("query", EXPORTS)
def test_rig_toml_reads_back(query: str) -> None:
    loop = _valid(query)
    rig = parse_rig(tomllib.loads(rig_toml(loop)))
    assert rig.feedback == loop.feedback
    assert rig.plant().zeta == pytest.approx(loop.plant.zeta, rel=1e-14)
    a = vs.stability_limits(loop)
    b = vs.stability_limits(rig.loop())
    assert a.max_gain is not None and b.max_gain is not None
    assert b.max_gain == pytest.approx(a.max_gain, rel=1e-10)
    assert b.critical_frequency == pytest.approx(a.critical_frequency, rel=1e-10)


def test_results_json() -> None:
    loop = _valid(EXPORTS[0])
    a = analyse(loop, "gain_fraction", 0.25)
    d = results_dict(a, EXPORTS[0])
    lim = vs.stability_limits(loop)
    assert d["limits"]["max_gain"] == lim.max_gain
    assert d["gain"] == pytest.approx(0.25 * lim.max_gain, rel=1e-15)
    assert d["margins"]["gain_margin"] == pytest.approx(4.0, rel=1e-12)
    assert d["query"] == EXPORTS[0]


def test_analyse_gain_kinds() -> None:
    loop = _valid(EXPORTS[3])
    lim = vs.stability_limits(loop)
    assert lim.max_gain is not None
    a = analyse(loop, "gain_si", 100.0)
    assert a.gain == pytest.approx(loop.gain_from_si(100.0), rel=1e-15)
    assert a.margins == vs.margins(loop, a.gain)
    assert a.nyquist.stable == lim.is_stable(a.gain)
    free = analyse(vs.make_loop("velocity", 0.05), "gain_fraction", 3.0)
    assert free.limits.stable_for_all_gains and free.gain == 3.0  # fraction of 1


@pytest.mark.parametrize(("query", "fraction"), [
    (EXPORTS[0], 0.5), (EXPORTS[0], 1.5), ("feedback=displacement&zeta=0.05&delay=0.1", 0.9),
    ("feedback=displacement&zeta=0.05&delay=0.1", 2.0),
])
def test_analysis_dynamics(query: str, fraction: float) -> None:
    loop = _valid(query)
    a = dynamics(loop, analyse(loop, "gain_fraction", fraction).gain)
    b = analyse(loop, "gain_fraction", fraction)
    assert a.poles == vs.closed_loop_poles(loop, a.gain)
    assert a.poles is not None and a.poles.certified
    # the poles agree with the Nyquist count of the engine
    assert a.poles.stable == b.margins.stable
    assert a.poles.unstable_count == b.nyquist.encirclements
    assert a.simulation is not None
    assert a.simulation.displacement.tolist() == vs.simulate(loop, a.gain).displacement.tolist()
    assert a.locus is not None and a.locus.max_gain == b.limits.max_gain
    assert a.note == ""


# --- the mode switch keeps the loop ---


def test_convert_keeps_the_loop() -> None:
    pytest.importorskip("dash")
    from vibstab.app.callbacks import convert

    form, _ = form_from_query(EXPORTS[1] + "&gain=3")
    physical = convert(form, "physical")
    assert physical.mode == "physical" and physical.blocks[0].value == "0.02"  # 1/alpha Hz
    back = convert(physical, "normalised")
    loops = [validate(f)[0] for f in (form, physical, back)]
    gains = [vs.stability_limits(v.loop).max_gain for v in loops if v is not None]
    assert len(gains) == 3
    assert gains[1] == pytest.approx(gains[0], rel=1e-12)
    assert gains[2] == pytest.approx(gains[0], rel=1e-12)
    assert back.gain_kind == "gain" and float(back.gain_value) == pytest.approx(3.0)


# --- the worker: a deadline, and failures as messages ---


def test_worker_deadline_and_errors() -> None:
    w = Worker(timeout_s=1.0)
    try:
        t0 = time.monotonic()
        with pytest.raises(CannotAssessInTime, match="cannot assess in time"):
            w.run(time.sleep, 30.0)
        assert time.monotonic() - t0 < 20.0  # killed, not waited for
        with pytest.raises(ComputationError, match="zeta must be"):
            w.run(vs.Plant, -1.0)
        assert w.run(math.hypot, 3.0, 4.0) == 5.0  # a fresh process after the kill
    finally:
        w.close()


# --- the command ---


@pytest.mark.parametrize(("argv", "text"), [
    (["app", "--port", "abc"], "--port must be an integer"),
    (["app", "--port", "70000"], "--port must be an integer from 0 to 65535"),
    (["app", "--timeout", "-1"], "--timeout must be a finite number > 0"),
])
def test_cli_errors(argv: list[str], text: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert text in err and err.count("\n") == 1


def test_cli_binds_loopback_by_default() -> None:
    args = build_parser().parse_args(["app"])
    assert (args.host, args.port, args.open) == ("127.0.0.1", "8050", False)


def test_serve_opens_the_browser(monkeypatch: pytest.MonkeyPatch,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("dash")
    import threading
    import webbrowser

    from vibstab.app import server as sv

    opened: list[str] = []
    done = threading.Event()

    class FakeServer:
        server_port = 8123

        def serve_forever(self) -> None:
            done.wait(10)
            raise KeyboardInterrupt

        def server_close(self) -> None:
            pass

    class FakeWorker:
        closed = False

        def start(self) -> None:
            pass

        def close(self) -> None:
            FakeWorker.closed = True

    class FakeApp:
        vibstab_worker = FakeWorker()

    def fake_open(url: str) -> bool:
        opened.append(url)
        done.set()
        return True

    monkeypatch.setattr(sv, "make_server", lambda app, host, port: FakeServer())
    monkeypatch.setattr(webbrowser, "open", fake_open)
    sv.serve(FakeApp(), "127.0.0.1", 8123, open_browser=True)  # type: ignore[arg-type]
    assert opened == ["http://127.0.0.1:8123/"]
    assert FakeWorker.closed
    assert "serving on http://127.0.0.1:8123/" in capsys.readouterr().out
