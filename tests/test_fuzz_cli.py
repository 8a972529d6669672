"""Fuzzing the command line and the file readers, in process (issue 10).

Seeded generators (an explicit ``numpy.random.default_rng``) produce ``vibstab limit``
argument vectors, mutated copies of the shipped rig file and mutated copies of the
shipped CSV responses. Each case runs through :func:`vibstab.cli.main` with stdout and
stderr captured and asserts the CLI contract:

* exit status 0 or 2 (argparse's own exits included), never an exception;
* on exit 2, exactly one line on stderr and no traceback;
* on exit 0 with ``--json``, strict JSON (no NaN or infinity); for ``limit``, finite
  positive gains and ordered, disjoint stable-gain intervals;
* no hang: a 30 s ``signal.alarm`` per case is a hang detector, not a timing
  assertion (the time per case is measured and reported by the slow run).

The default run is sized to stay well under a minute; ``-m slow`` runs ten times more.
Below the fuzzers, one regression test per case of issue 10, named after it.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
import traceback
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import vibstab as vs
from vibstab.cli import main
from vibstab.rig.rigfile import data_dir

HANG_S = 30
DATA = data_dir()
RIG = DATA / "section5_rig.toml"
CSVS = sorted(DATA.glob("*.csv"))


class Hang(BaseException):
    """Raised by the alarm: a case ran past the hang detector (not caught as Exception)."""


@dataclass
class Outcome:
    """What one CLI run gave."""

    argv: list[str]
    status: int
    out: str
    err: str
    seconds: float


@contextlib.contextmanager
def _alarm(seconds: int) -> Iterator[None]:
    def on_alarm(signum: int, frame: object) -> None:
        raise Hang(f"no answer after {seconds} s")

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def run_cli(argv: Sequence[str]) -> Outcome:
    """Run ``vibstab ARGV`` in process; an exception or a hang fails the test with the case."""
    out, err = io.StringIO(), io.StringIO()
    start = time.perf_counter()
    try:
        with _alarm(HANG_S), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                status = main(list(argv))
            except SystemExit as exc:  # argparse: usage errors, --help, --version
                status = exc.code if isinstance(exc.code, int) else 2
    except Hang:
        pytest.fail(f"hang (> {HANG_S} s): vibstab {' '.join(argv)}")
    except Exception:  # any escaping exception is the bug being fuzzed for
        pytest.fail(f"exception from vibstab {' '.join(argv)}:\n{traceback.format_exc()}")
    return Outcome(list(argv), status, out.getvalue(), err.getvalue(),
                   time.perf_counter() - start)


def _strict_json(text: str) -> object:
    def refuse(name: str) -> object:
        raise AssertionError(f"non-finite JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def _check_limit_json(d: dict[str, object]) -> None:
    g = d["max_gain"]
    assert g is None or (isinstance(g, float | int) and math.isfinite(g) and g > 0), g
    ivs = d["stable_gain_intervals"]
    assert isinstance(ivs, list)
    prev = -math.inf
    for lo, hi in ivs:
        assert math.isfinite(lo) and lo >= 0.0 and lo >= prev, ivs
        assert hi is None or (math.isfinite(hi) and hi > lo), ivs
        prev = math.inf if hi is None else hi
    for c in d.get("crossings", []):  # type: ignore[attr-defined]
        assert math.isfinite(c["frequency"]) and c["frequency"] > 0, c


def check_contract(o: Outcome) -> None:
    """The CLI contract of issue 10 for one outcome."""
    case = "vibstab " + " ".join(o.argv)
    assert o.status in (0, 2), f"{case}: exit {o.status}\n{o.err}"
    assert "Traceback" not in o.err, f"{case}:\n{o.err}"
    if o.status == 2:
        lines = o.err.strip().splitlines()
        assert len(lines) == 1, f"{case}: {len(lines)} lines on stderr:\n{o.err}"
        assert "error" in lines[0], f"{case}: {lines[0]}"
        return
    if "--json" in o.argv:
        d = _strict_json(o.out)
        assert isinstance(d, dict)
        if o.argv[0] == "limit":
            _check_limit_json(d)


# ---------------------------------------------------------------- generators

GOOD = {
    "--zeta": ["0.05", "0.2", "1e-3", "1", "3"],
    "--alpha": ["10", "100", "2.5", "1,30", "0.5"],
    "--highpass": ["0", "1", "2", "3"],
    "--lowpass": ["5", "50,500", "2", "1000"],
    "--delay": ["0", "0.01", "0.1", "0.3", "1e-3"],
    "--mass": ["2.9", "1", "100"],
    "--stiffness": ["4800", "1e4", "10"],
    "--damping": ["36", "1", "0.5"],
    "--highpass-hz": ["1", "0.1,1", "3"],
    "--lowpass-hz": ["2000", "100", "50,500"],
    "--delay-s": ["5e-5", "0", "1e-3"],
    "--gain": ["1", "0.5", "10", "1e-3"],
    "--gain-si": ["100", "4000", "1"],
}
BAD = ["0", "-1", "-0.05", "1e-320", "2.5e-324", "1e308", "1e50", "inf", "-inf", "nan",
       "abc", "", " ", "1,,2", "1e3000", "0x10", "1e-7", "1e-10", "1e9", "99999999999",
       "1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22", "1e4", "1e15", "--",
       "1_0", "\u00b9", "1e-300", "101", "1000", "1e-6", "1e8", "20", "21"]
FLAGS = list(GOOD)
MISSPELT = ["--feedbak", "--zetta", "--alph", "--low-pass", "--delays", "--gian", "-x", "--"]


def limit_vectors(rng: np.random.Generator, n: int) -> Iterator[list[str]]:
    """``n`` argument vectors of ``vibstab limit``, mostly near-valid with one or two faults."""
    for _ in range(n):
        physical = rng.random() < 0.35
        argv = ["limit"]
        if rng.random() > 0.05:
            argv += ["--feedback", str(rng.choice(["acceleration", "velocity", "displacement",
                                                   "force", "Velocity", ""], p=[.32, .32, .3,
                                                                               .02, .02, .02]))]
        base = (["--mass", "--stiffness", "--damping", "--highpass-hz", "--lowpass-hz",
                 "--delay-s", "--gain-si"] if physical else
                ["--zeta", "--highpass", "--alpha", "--lowpass", "--delay", "--gain"])
        chosen = [f for f in base if rng.random() < (0.9 if f in ("--zeta", "--mass",
                                                                    "--stiffness",
                                                                    "--damping") else 0.4)]
        if "--highpass" in chosen and "--alpha" not in chosen and rng.random() < 0.8:
            chosen.append("--alpha")
        if rng.random() < 0.15:
            chosen.append(str(rng.choice(FLAGS)))  # a flag of the other form, or a repeat
        faults = rng.integers(0, 3)
        bad_flags = set(rng.choice(chosen, size=min(faults, len(chosen)), replace=False)) \
            if chosen else set()
        for f in chosen:
            value = str(rng.choice(BAD if f in bad_flags else GOOD[f]))
            argv += [f, value] if rng.random() > 0.03 else [f]  # sometimes no value
        if rng.random() < 0.08:
            argv.insert(int(rng.integers(1, len(argv) + 1)), str(rng.choice(MISSPELT)))
        if rng.random() < 0.7:
            argv.append("--json")
        yield argv


RIG_VALUES = ["0", "-1", "1e30", "1e-30", "1e308", "nan", "inf", "[1]", "[]", "\"x\"",
              "true", "{a = 1}", "1e-9", "1e9", "[0.1]", "[500, 0.1]", "\"\"", "2.5e-324",
              "99999999999", "[1, 2, 3]", "1e12", "-0.0"]
RIG_TYPES = ["highpass", "lowpass", "integrator", "highpass2", "lowpass2", "delay",
             "rational", "measured", "bandpass", ""]


def mutated_rigs(rng: np.random.Generator, n: int) -> Iterator[str]:
    """``n`` mutations of the shipped rig file's text (values, keys, lines, types)."""
    lines = RIG.read_text(encoding="utf-8").splitlines()
    for _ in range(n):
        out = list(lines)
        for _ in range(int(rng.integers(1, 3))):
            k = int(rng.integers(len(out)))
            line = out[k]
            r = rng.random()
            if "=" in line and not line.lstrip().startswith("#") and r < 0.55:
                key = line.split("=", 1)[0].rstrip()
                if key.strip() == "type" and rng.random() < 0.5:
                    out[k] = f'{key} = "{rng.choice(RIG_TYPES)}"'
                else:
                    out[k] = f"{key} = {rng.choice(RIG_VALUES)}"
            elif r < 0.65:
                del out[k]
            elif r < 0.75:
                out.insert(k, out[k])
            elif r < 0.82:
                out.insert(k, str(rng.choice(["[[chain]]", "type = \"delay\"", "seconds = 1e9",
                                              "unknown_key = 1", "[analysis]", "= =",
                                              "damping = 1e-9", "corner_hz = 1e-9",
                                              "num = [1e300, 1]", "den = [1, 1e300, 1]"])))
            elif r < 0.9:
                out = out[:k]
            else:
                out[k] = line.replace("=", "", 1)
        yield "\n".join(out) + "\n"


CSV_VALUES = ["nan", "inf", "-inf", "", "abc", "0", "-1", "1e308", "4000", "-400", "1e-320",
              "1,5", "1e30", "-0", "  ", "1e-12", "1e13"]


def mutated_csvs(rng: np.random.Generator, n: int) -> Iterator[tuple[str, str]]:
    """``n`` mutations of the shipped CSV responses: ``(name, text)``."""
    texts = {p.name: p.read_text(encoding="utf-8").splitlines() for p in CSVS}
    names = sorted(texts)
    for _ in range(n):
        name = str(rng.choice(names))
        out = list(texts[name])
        header = next(i for i, x in enumerate(out) if not x.startswith("#"))
        for _ in range(int(rng.integers(1, 3))):
            if len(out) <= header + 1:
                break
            r = rng.random()
            k = int(rng.integers(header + 1, len(out)))
            if r < 0.4:
                cells = out[k].split(",")
                cells[int(rng.integers(len(cells)))] = str(rng.choice(CSV_VALUES))
                out[k] = ",".join(cells)
            elif r < 0.5:
                out[header] = str(rng.choice(["freq,mag,phase", "frequency_hz;magnitude_db;"
                                              "phase_deg", "frequency_hz,real",
                                              "frequency_hz,real,imag,magnitude_db,phase_deg",
                                              "", "FREQUENCY_HZ, Magnitude_dB, phase_deg"]))
            elif r < 0.6:
                out = [x.replace(",", ";") for x in out]
            elif r < 0.7:
                out.insert(k, out[k])  # a repeated frequency
            elif r < 0.8:
                out = out[: max(header + 1, k - int(rng.integers(0, len(out))))]
            elif r < 0.9:
                cells = out[k].split(",")
                out[k] = ",".join(cells[:-1])
            else:
                out = [*out[:header + 1], f"{10 ** rng.uniform(-2, 4):.6g},-400,0",
                       f"{10 ** rng.uniform(4.1, 5):.6g},-400,0"]
        yield name, "\n".join(out) + "\n"


def _measure(outcomes: list[Outcome]) -> str:
    t = sorted(o.seconds for o in outcomes)
    return (f"{len(t)} cases, exit 2 in {sum(o.status == 2 for o in outcomes)}, "
            f"median {t[len(t) // 2]:.3f} s, max {t[-1]:.3f} s")


# ---------------------------------------------------------------- fuzzers


def _fuzz_limit(n: int, seed: int) -> list[Outcome]:
    rng = np.random.default_rng(seed)
    outcomes = []
    for argv in limit_vectors(rng, n):
        o = run_cli(argv)
        check_contract(o)
        outcomes.append(o)
    return outcomes


def _fuzz_rigs(n: int, seed: int, tmp_path: Path) -> list[Outcome]:
    rng = np.random.default_rng(seed)
    for p in CSVS:
        shutil.copy(p, tmp_path / p.name)
    outcomes = []
    for i, text in enumerate(mutated_rigs(rng, n)):
        rig = tmp_path / f"rig{i}.toml"
        rig.write_text(text, encoding="utf-8")
        o = run_cli(["analyse", str(rig), "--json"])
        check_contract(o)
        outcomes.append(o)
    return outcomes


def _fuzz_csvs(n: int, seed: int, tmp_path: Path) -> list[Outcome]:
    rng = np.random.default_rng(seed)
    outcomes = []
    for i, (name, text) in enumerate(mutated_csvs(rng, n)):
        f = tmp_path / f"m{i}_{name}"
        f.write_text(text, encoding="utf-8")
        o = run_cli(["fit", str(f), "--json"])
        check_contract(o)
        outcomes.append(o)
    return outcomes


def test_fuzz_limit_arguments() -> None:
    outcomes = _fuzz_limit(300, seed=10)
    assert any(o.status == 0 for o in outcomes) and any(o.status == 2 for o in outcomes)


def test_fuzz_rig_files(tmp_path: Path) -> None:
    outcomes = _fuzz_rigs(10, seed=11, tmp_path=tmp_path)
    assert any(o.status == 2 for o in outcomes)


def test_fuzz_csv_responses(tmp_path: Path) -> None:
    outcomes = _fuzz_csvs(40, seed=12, tmp_path=tmp_path)
    assert any(o.status == 2 for o in outcomes)


@pytest.mark.slow
def test_fuzz_large_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Ten times the default run, other seeds; prints the time per case it measured."""
    lim = _fuzz_limit(2000, seed=110)
    rigs = _fuzz_rigs(100, seed=111, tmp_path=tmp_path)
    csvs = _fuzz_csvs(400, seed=112, tmp_path=tmp_path)
    with capsys.disabled():
        print(f"\nlimit: {_measure(lim)}\nanalyse: {_measure(rigs)}\nfit: {_measure(csvs)}")


# ---------------------------------------------------------------- issue 10, case by case


def _fails(argv: list[str], *words: str) -> str:
    o = run_cli(argv)
    check_contract(o)
    assert o.status == 2, o.out
    line = o.err.strip()
    for w in words:
        assert w in line, line
    return line


LIMIT = ["limit", "--feedback"]


def test_issue10_delay_2_5e_324_overflow() -> None:
    _fails([*LIMIT, "acceleration", "--zeta", "2", "--delay", "2.5e-324"], "--delay", "[1e-09")


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"highpass": 3, "alpha": 1e308, "lowpass": [5, 500], "delay": 0.01, "zeta": 7.0}, "alpha"),
    ({"highpass": 2, "alpha": 1e-320, "lowpass": [5, 500], "zeta": 1e-4}, "alpha"),
    ({"alphas": [1e-300], "lowpass": [5, 500], "zeta": 1e-4}, "alpha"),
    ({"delay": 1e300, "zeta": 1e-4}, "delay"),
])
def test_issue10_make_loop_extremes_are_domain_errors(kwargs: dict[str, object],
                                                      name: str) -> None:
    zeta = kwargs.pop("zeta")
    with pytest.raises(vs.ParameterError, match=rf"^{name} must be .* \[") as exc:
        vs.make_loop("velocity", zeta, **kwargs)  # type: ignore[arg-type]
    assert exc.value.name == name


@pytest.mark.parametrize(("loop", "gain"), [
    (("velocity", 1e-4, {}), 1e-320),
    (("displacement", 1e-4, {"delay": 0.1}), 1e-300),
])
def test_issue10_margins_tiny_gain_is_a_domain_error(loop: tuple, gain: float) -> None:
    fb, zeta, kw = loop
    with pytest.raises(vs.ParameterError, match=r"gain must be a number in \[1e-15, 1e\+15\]"):
        vs.margins(vs.make_loop(fb, zeta, **kw), gain)
    _fails([*LIMIT, fb, "--zeta", str(zeta), "--gain", str(gain)], "--gain")


def test_issue10_zeta_1e308_linalg_error() -> None:
    _fails([*LIMIT, "velocity", "--zeta", "1e308", "--highpass", "2", "--alpha", "10"],
           "--zeta must be a number in [1e-09, 1000]")


def test_issue10_missing_extra_names_it(monkeypatch: pytest.MonkeyPatch) -> None:
    from vibstab.cli import _extra_of_module

    for module, extra in _extra_of_module().items():  # import X -> ModuleNotFoundError
        if extra == "map":
            monkeypatch.setitem(sys.modules, module, None)
    line = _fails(["map", "--feedback", "velocity", "--zeta", "0.1", "--out", "m.nc"],
                  "[map] extra", 'pip install "vibstab[map]"')
    assert line.startswith("vibstab map: error:")


def test_issue10_missing_module_of_no_extra_is_not_disguised() -> None:
    from vibstab.cli import missing_extra_message

    assert missing_extra_message(ModuleNotFoundError("x", name="not_a_dependency")) is None


def test_issue10_highpass_count_99999999999() -> None:
    _fails([*LIMIT, "velocity", "--zeta", "0.05", "--highpass", "99999999999", "--alpha", "10"],
           "--highpass must be an integer in [0, 20]")


def _rig_with(tmp_path: Path, old: str, new: str) -> Path:
    for p in CSVS:
        shutil.copy(p, tmp_path / p.name)
    text = RIG.read_text(encoding="utf-8")
    assert old in text
    out = tmp_path / "rig.toml"
    out.write_text(text.replace(old, new, 1), encoding="utf-8")
    return out


def test_issue10_rig_type_list_unhashable(tmp_path: Path) -> None:
    rig = _rig_with(tmp_path, 'type = "highpass"', "type = [1]")
    _fails(["analyse", str(rig)], "rig.toml: [[chain]] no. 1 type must be one of", "(got [1])")


def test_issue10_rig_gain_margin_db_1e30(tmp_path: Path) -> None:
    rig = _rig_with(tmp_path, "gain_margin_db = 6", "gain_margin_db = 1e30")
    _fails(["analyse", str(rig)], "[analysis] gain_margin_db must be a number in [0, 200]")
    _fails(["analyse", "--gain-margin-db", "1e30"], "--gain-margin-db")


@pytest.mark.parametrize("db", ["4000", "-400"])
def test_issue10_csv_magnitudes_4000_and_minus_400_db(tmp_path: Path, db: str) -> None:
    f = tmp_path / "flat.csv"
    f.write_text("frequency_hz,magnitude_db,phase_deg\n"
                 + "".join(f"{x:g},{db},0\n" for x in (1, 2, 5, 10, 20)), encoding="utf-8")
    _fails(["fit", str(f)], "flat.csv, row 2: magnitude_db must be a number in [-300, 300]")


@pytest.mark.parametrize("delay", ["1e-300", "1e-200", "1e4", "1e8", "1e15", "1e308"])
def test_issue10_delay_hangs_and_absurd_delay(delay: str) -> None:
    _fails([*LIMIT, "acceleration", "--zeta", "0.05", "--delay", delay],
           "--delay must be 0 or a number in [1e-09, 100]")


@pytest.mark.parametrize(("flag", "value"), [("--alpha", "1e50"), ("--zeta", "1e30")])
def test_issue10_underflow_read_as_a_verdict(flag: str, value: str) -> None:
    argv = [*LIMIT, "velocity", "--zeta", "0.05", "--highpass", "1", "--alpha", "10"]
    argv[argv.index(flag) + 1] = value
    _fails(argv, f"{flag} must be a number in")


@pytest.mark.parametrize("flag", ["--mass", "--stiffness"])
def test_issue10_mass_1e308_names_the_input_not_zeta(flag: str) -> None:
    argv = [*LIMIT, "velocity", "--mass", "2.9", "--stiffness", "4800", "--damping", "36"]
    argv[argv.index(flag) + 1] = "1e308"
    line = _fails(argv, f"{flag} must be a number in")
    assert "zeta" not in line


def test_issue10_derived_zeta_is_reported_against_the_inputs() -> None:
    with pytest.raises(vs.ParameterError, match=r"mass_kg, stiffness_n_per_m, damping_ns_per_m"
                                                r" must be values giving zeta in"):
        vs.Plant.physical(1e9, 1e12, 1e-9)


def test_issue10_negative_zeta_one_relevant_message() -> None:
    line = _fails([*LIMIT, "velocity", "--zeta", "-0.05"], "--zeta", "unstable")
    assert "imaginary axis" not in line


def test_issue10_misspelt_flag_is_named() -> None:
    _fails([*LIMIT[:1], "--feedbak", "velocity", "--zeta", "0.05"],
           "unrecognized argument --feedbak (did you mean --feedback?)")


@pytest.mark.parametrize("argv", [
    [*LIMIT, "velocity", "--mass", "1", "--stiffness", "5", "--damping", "1", "--zeta", "0.1"],
    [*LIMIT, "velocity", "--zeta", "0.1", "--highpass-hz", "1"],
    [*LIMIT, "velocity", "--mass", "1", "--stiffness", "5"],
    [*LIMIT, "velocity"],
    [*LIMIT, "velocity", "--zeta", "0.1", "--gain", "1", "--gain-si", "1"],
    [*LIMIT, "velocity", "--zeta", "0.1", "--gain-si", "1"],
    ["analyse", "--measured-gain-si", "3"],
])
def test_issue10_no_got_given_or_got_none(argv: list[str]) -> None:
    line = _fails(argv, "must be")
    assert "(got 'given')" not in line and "(got None)" not in line
    assert "(got 'both given')" not in line


def test_issue10_broken_pipe_exits_quietly() -> None:
    """``vibstab limit ... | head -1``: the reader has gone; exit 0 and nothing on stderr."""
    read_end, write_end = os.pipe()
    os.close(read_end)  # every write now fails with EPIPE
    try:
        proc = subprocess.run(
            [sys.executable, "-c", "from vibstab.cli import run; run()", "limit",
             "--feedback", "velocity", "--zeta", "0.05", "--highpass", "2", "--alpha", "10"],
            stdout=write_end, stderr=subprocess.PIPE, timeout=120, check=False,
        )
    finally:
        os.close(write_end)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == b""


def test_issue10_broken_pipe_in_process(monkeypatch: pytest.MonkeyPatch) -> None:
    class Closed(io.StringIO):
        def write(self, s: str) -> int:
            raise BrokenPipeError(32, "Broken pipe")

    err = io.StringIO()
    monkeypatch.setattr(sys, "stdout", Closed())
    monkeypatch.setattr(sys, "stderr", err)
    assert main([*LIMIT, "velocity", "--zeta", "0.05"]) == 0
    assert err.getvalue() == ""


def test_issue10_missing_files_one_style(tmp_path: Path) -> None:
    missing = str(tmp_path / "x.toml")
    _fails(["analyse", missing], f"error: rig file '{missing}' not found")
    missing_csv = str(tmp_path / "x.csv")
    _fails(["fit", missing_csv], f"error: response file '{missing_csv}' not found")
    _fails(["analyse", "--measured-open-loop", missing_csv],
           f"error: response file '{missing_csv}' not found")


def test_issue10_semicolon_csv_gets_a_hint(tmp_path: Path) -> None:
    f = tmp_path / "semi.csv"
    f.write_text("frequency_hz;magnitude_db;phase_deg\n1;0;0\n2;0;0\n", encoding="utf-8")
    _fails(["fit", str(f)], "delimited by semicolons", "comma-separated")


def test_issue10_gain_si_margins_in_si_units() -> None:
    o = run_cli([*LIMIT, "velocity", "--mass", "2.9", "--stiffness", "4800", "--damping", "36",
                 "--highpass-hz", "1,0.1", "--gain-si", "4000"])
    assert o.status == 0, o.err
    block = o.out[o.out.index("at gain"):]
    assert "4000 N s/m" in block
    assert " Hz" in block and block.rstrip().endswith(" s")
    # the SI lines are the normalised ones scaled by the plant
    loop = vs.make_physical_loop("velocity", 2.9, 4800.0, 36.0, highpass_hz=(1.0, 0.1))
    m = vs.margins(loop, loop.gain_from_si(4000.0))
    fn = loop.plant.natural_frequency_hz
    assert m.delay_margin is not None and m.crossover_frequency is not None
    assert f"{m.delay_margin / fn:.10g} s" in block
    assert f"{m.crossover_frequency * fn:.10g} Hz" in block


def test_issue10_highpass_99999999999_hz_bounded() -> None:
    _fails([*LIMIT, "velocity", "--mass", "2.9", "--stiffness", "4800", "--damping", "36",
            "--highpass-hz", "99999999999"], "--highpass-hz value 1 must be a corner in")
    _fails([*LIMIT, "velocity", "--mass", "1e9", "--stiffness", "1e12", "--damping", "1e-9"],
           "--mass, --stiffness, --damping must be values giving zeta in")


def test_issue10_physical_loop_scalar_highpass_hz() -> None:
    one = vs.make_physical_loop("velocity", 2.9, 4800.0, 36.0, highpass_hz=1.0)
    assert one == vs.make_physical_loop("velocity", 2.9, 4800.0, 36.0, highpass_hz=(1.0,))
    with pytest.raises(vs.ParameterError, match="highpass_hz"):
        vs.make_physical_loop("velocity", 2.9, 4800.0, 36.0, highpass_hz="1.0")  # type: ignore
