"""Parameter domains (issue 10): one table, enforced by every constructor, documented."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

import vibstab as vs
from vibstab._validate import DOMAINS, count_in_domain, in_domain
from vibstab.errors import ParameterError

README = Path(__file__).resolve().parent.parent / "README.md"


def test_guide_table_is_the_domain_table() -> None:
    text = (README.parent / "docs" / "guide" / "domains.md").read_text(encoding="utf-8")
    rows = dict(re.findall(r"^\| `(\w+)` \| [^|]* \| ([^|]+) \| [^|]* \|$", text, re.M))
    for key, d in DOMAINS.items():
        shown = d.allowed().replace("a number in ", "").replace("an integer in ", "integer ")
        assert rows.get(key, "").strip() == shown, key


@pytest.mark.parametrize("key", [k for k, d in DOMAINS.items() if not d.integer])
def test_edges_are_in_and_just_outside_is_out(key: str) -> None:
    d = DOMAINS[key]
    assert in_domain(key, d.low) == d.low and in_domain(key, d.high) == d.high
    for bad in (d.high * (1 + 1e-9) + 1e-300, math.nan, math.inf):
        with pytest.raises(ParameterError, match=re.escape(d.allowed())):
            in_domain(key, bad)
    with pytest.raises(ParameterError, match=rf"^{key} must be a number \(got 'x'\)"):
        in_domain(key, "x")
    below = d.low - abs(d.low) * 1e-9 if d.low != 0 else -1e-9
    if not (d.zero and below == 0.0):
        with pytest.raises(ParameterError, match=rf"^{key} must be"):
            in_domain(key, below)


def test_counts() -> None:
    assert count_in_domain("filter_count", "20") == 20
    for bad in ("21", "-1", "1.5", True, 2.0, "99999999999"):
        with pytest.raises(ParameterError, match=r"an integer in \[0, 20\]"):
            count_in_domain("filter_count", bad, "highpass")


@pytest.mark.parametrize(("build", "name"), [
    (lambda x: vs.Plant(x), "zeta"),
    (lambda x: vs.HighPass(x), "alpha"),
    (lambda x: vs.LeakyIntegrator(x), "alpha"),
    (lambda x: vs.LowPass(x), "beta"),
    (lambda x: vs.Delay(x), "tau"),
    (lambda x: vs.margins(vs.make_loop("velocity", 0.05), x), "gain"),
])
def test_every_constructor_enforces_its_domain(build, name: str) -> None:
    d = DOMAINS[name]
    build(d.low)
    build(d.high)
    for bad in (d.high * 10, d.low / 10 if d.low > 0 else -1.0):
        if d.zero and bad == 0.0:
            continue
        with pytest.raises(ParameterError) as exc:
            build(bad)
        assert exc.value.name == name and d.allowed() in str(exc.value)


def test_si_inputs_are_checked_as_given() -> None:
    fn = vs.Plant.physical(2.9, 4800.0, 36.0).natural_frequency_hz
    with pytest.raises(ParameterError, match=r"^mass_kg must be"):
        vs.Plant.physical(1e308, 4800.0, 36.0)
    # a corner that makes alpha = f_n / f_c too large is named in Hz, with the Hz range
    lo_hz = fn / DOMAINS["alpha"].high
    with pytest.raises(ParameterError, match=r"highpass_hz\[0\] must be a corner in") as exc:
        vs.make_physical_loop("velocity", 2.9, 4800.0, 36.0, highpass_hz=lo_hz / 10)
    assert f"{lo_hz:.6g}" in str(exc.value)
    vs.make_physical_loop("velocity", 2.9, 4800.0, 36.0, highpass_hz=lo_hz * 1.01)
    # a delay whose tau = T f_n is too large is named in seconds
    with pytest.raises(ParameterError, match=r"^delay_s must be 0 or a delay in"):
        vs.make_physical_loop("velocity", 2.9, 4800.0, 36.0, delay_s=1e3)


def test_counts_and_lengths_in_make_loop() -> None:
    with pytest.raises(ParameterError, match="highpass"):
        vs.make_loop("velocity", 0.05, highpass=21, alpha=10.0)
    with pytest.raises(ParameterError, match="lowpass"):
        vs.make_loop("velocity", 0.05, lowpass=[10.0] * 21)
    with pytest.raises(ParameterError, match=r"len\(chain\)"):
        vs.Loop(vs.Plant(0.05), "velocity", (vs.LowPass(10.0),) * 61)
    loop = vs.make_loop("velocity", 0.05, lowpass=10.0)  # a scalar is one filter
    assert loop == vs.make_loop("velocity", 0.05, lowpass=[10.0])
