"""Rig files: parsing, validation messages, SI against the non-dimensional engine (issue 5)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import vibstab as vs
from vibstab.errors import ParameterError
from vibstab.rig import ResponseFileError, RigFileError
from vibstab.rig.rigfile import default_rig_path, load_rig

ANALYTIC = """
name = "paper rig, analytic"
[plant]
mass_kg = 2.9
[[plant.mounts]]
count = 2
stiffness_n_per_m = 2400
damping_ns_per_m = 18
[sensor]
quantity = "acceleration"
[[chain]]
type = "highpass"
corner_hz = 1.0
[[chain]]
type = "integrator"
corner_hz = 0.1
[[chain]]
type = "lowpass"
corner_hz = 5000
[[chain]]
type = "delay"
seconds = 5e-5
"""


def _rig(tmp_path: Path, text: str, name: str = "rig.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_si_agrees_with_physical_and_nondimensional_engines(tmp_path: Path) -> None:
    rig = load_rig(_rig(tmp_path, ANALYTIC))
    assert rig.stiffness_n_per_m == 4800.0 and rig.damping_ns_per_m == 36.0
    loop = rig.loop()
    assert loop.feedback == "velocity" and loop.sensor == "acceleration"
    lim = vs.stability_limits(loop)
    # the same rig through make_physical_loop (SI) ...
    phys = vs.make_physical_loop("velocity", 2.9, 4800.0, 36.0, highpass_hz=(1.0, 0.1),
                                 lowpass_hz=(5000.0,), delay_s=5e-5)
    ref = vs.stability_limits(phys)
    assert lim.max_gain_si == pytest.approx(ref.max_gain_si, rel=1e-12)
    assert lim.critical_frequency_hz == pytest.approx(ref.critical_frequency_hz, rel=1e-12)
    # ... and through the non-dimensional make_loop after converting by hand
    wn = math.sqrt(4800.0 / 2.9)
    fn = wn / (2 * math.pi)
    zeta = 36.0 / (2 * math.sqrt(4800.0 * 2.9))
    nd = vs.make_loop("velocity", zeta, alphas=[fn / 1.0, fn / 0.1], lowpass=[5000.0 / fn],
                      delay=5e-5 * fn)
    ndl = vs.stability_limits(nd)
    c_crit = 2 * math.sqrt(4800.0 * 2.9)
    assert ndl.max_gain is not None and lim.max_gain_si is not None
    assert lim.max_gain_si == pytest.approx(ndl.max_gain * c_crit, rel=1e-10)
    assert lim.critical_frequency_hz == pytest.approx(ndl.critical_frequency * fn, rel=1e-10)


def test_direct_stiffness_and_second_order_and_rational(tmp_path: Path) -> None:
    text = """
[plant]
mass_kg = 1.0
stiffness_n_per_m = 39.4784176
damping_ns_per_m = 0.2
[sensor]
quantity = "velocity"
[[chain]]
type = "highpass2"
corner_hz = 0.1
damping = 0.7
[[chain]]
type = "rational"
num = [1.0]
den = [0.001, 1.0]
"""
    rig = load_rig(_rig(tmp_path, text))
    loop = rig.loop()
    assert rig.natural_frequency_hz == pytest.approx(1.0, rel=1e-8)
    assert loop.feedback == "velocity"
    # the rational block 1/(1 + 0.001 s) is a 159.15 Hz low-pass
    w = 2 * math.pi * 159.15494309189535 / (2 * math.pi * rig.natural_frequency_hz)
    h = loop.chain[1].response(w)
    assert abs(h) == pytest.approx(2**-0.5, rel=1e-6)
    wc = 0.1 / rig.natural_frequency_hz
    assert abs(loop.chain[0].response(wc)) == pytest.approx(1 / (2 * 0.7), rel=1e-9)


BAD = [
    ("[plant]\nmass_kg = -1\nstiffness_n_per_m = 1\ndamping_ns_per_m = 1\n"
     "[sensor]\nquantity = 'velocity'\n", "[plant] mass_kg must be a number in [1e-09, 1e+09]"),
    ("[plant]\nmass_kg = 1\n[sensor]\nquantity = 'velocity'\n",
     "stiffness_n_per_m, damping_ns_per_m"),
    ("[plant]\nmass_kg = 1\nstiffness_n_per_m = 1\ndamping_ns_per_m = 1\n"
     "[sensor]\nquantity = 'jerk'\n",
     "[sensor] quantity must be one of acceleration, velocity, displacement"),
    ("[plant]\nmass_kg = 1\nstiffness_n_per_m = 1\ndamping_ns_per_m = 1\n"
     "[sensor]\nquantity = 'velocity'\n[[chain]]\ntype = 'lowpass'\ncorner_hz = 0\n",
     "[[chain]] no. 1 (type = lowpass) corner_hz must be a number in [1e-09, 1e+12] (got 0)"),
    ("[plant]\nmass_kg = 1\nstiffness_n_per_m = 1\ndamping_ns_per_m = 1\n"
     "[sensor]\nquantity = 'velocity'\n[[chain]]\ntype = 'lowpass'\ncorner = 5\n",
     "key 'corner'"),
    ("[plant]\nmass_kg = 1\nstiffness_n_per_m = 1\ndamping_ns_per_m = 1\n"
     "[sensor]\nquantity = 'velocity'\n[[chain]]\ntype = 'notch'\n",
     "[[chain]] no. 1 type must be one of highpass"),
    ("[plant]\nmass_kg = 1\nstiffness_n_per_m = 1\ndamping_ns_per_m = 1\n"
     "[sensor]\nquantity = 'velocity'\n[[chain]]\ntype = 'delay'\nseconds = -1\n",
     "seconds must be 0 or a number in [1e-15, 1e+06]"),
    ("[plant]\nmass_kg = 1\nstiffness_n_per_m = 1\ndamping_ns_per_m = 1\n"
     "[sensor]\nquantity = 'displacement'\n[[chain]]\ntype = 'integrator'\ncorner_hz = 1\n",
     "integrators must be at most 0 with a displacement sensor"),
    ("[plant]\nmass_kg = 1\n[[plant.mounts]]\ncount = 0\nstiffness_n_per_m = 1\n"
     "damping_ns_per_m = 1\n[sensor]\nquantity = 'velocity'\n",
     "[[plant.mounts]] no. 1 count must be an integer in [1, 1000]"),
    ("[plant]\nmass_kg = 1\nstiffness_n_per_m = 1\ndamping_ns_per_m = 1\n"
     "[sensor]\nquantity = 'velocity'\n[analysis]\nband_hz = [10, 1]\n",
     "[analysis] band_hz must be [low, high]"),
    ("[plant]\nmass_kg = 1\nstiffness_n_per_m = 1\ndamping_ns_per_m = 1\n",
     "top level.sensor must be given"),
]


@pytest.mark.parametrize(("text", "words"), BAD)
def test_validation_names_file_key_and_range(tmp_path: Path, text: str, words: str) -> None:
    with pytest.raises(ParameterError) as info:
        load_rig(_rig(tmp_path, text, "my_rig.toml"))
    msg = str(info.value)
    assert msg.startswith("my_rig.toml: ")
    assert words in msg


def test_unreadable_and_invalid_toml(tmp_path: Path) -> None:
    with pytest.raises(RigFileError, match=r"rig file '.*missing\.toml' not found"):
        load_rig(tmp_path / "missing.toml")
    with pytest.raises(RigFileError, match=r"bad\.toml: not valid TOML"):
        load_rig(_rig(tmp_path, "[plant\nmass_kg = 1", "bad.toml"))


def test_measured_file_resolves_against_rig_folder(tmp_path: Path) -> None:
    sub = tmp_path / "rigs"
    sub.mkdir()
    (sub / "amp.csv").write_text("frequency_hz,real,imag\n0.01,1,0\n1e5,1,0\n")
    text = ANALYTIC + '[[chain]]\ntype = "measured"\nfile = "amp.csv"\n'
    rig = load_rig(_rig(sub, text))
    assert rig.has_measured
    assert rig.chain[-1].file == sub / "amp.csv"
    (sub / "bad.csv").write_text("frequency_hz,real,imag\n1,1,0\n0.5,1,0\n")
    with pytest.raises(ResponseFileError, match=r"bad.csv, row 3: frequency_hz is not increasing"):
        load_rig(_rig(sub, ANALYTIC + '[[chain]]\ntype = "measured"\nfile = "bad.csv"\n'))


def test_default_rig_is_the_section5_rig() -> None:
    rig = load_rig()
    assert Path(rig.source or "") == default_rig_path()
    assert rig.mass_kg == 2.9
    assert rig.stiffness_n_per_m == 4800.0 and rig.damping_ns_per_m == 36.0
    assert rig.sensor == "acceleration" and rig.feedback == "velocity"
    assert rig.has_measured
    assert rig.gain_margin_db == 6.0
    assert "power_amp.csv" in rig.describe()


def test_invalid_block_names_file_and_element(tmp_path: Path) -> None:
    text = ANALYTIC + '[[chain]]\ntype = "rational"\nnum = [1.0]\nden = [1.0, -1.0]\n'
    words = r"rig\.toml: \[\[chain\]\] no\. 5 \(type = rational\)"
    with pytest.raises(ParameterError, match=words):
        load_rig(_rig(tmp_path, text))


def test_measured_bound_outside_the_range(tmp_path: Path) -> None:
    # a flat amplifier measured 0.01 Hz to 100 kHz: assessable with the default bound,
    # "cannot assess" when the user says it may have 1e4 times more gain out of band
    (tmp_path / "amp.csv").write_text("frequency_hz,real,imag\n0.01,1,0\n1e5,1,0\n")
    base = ANALYTIC + '[[chain]]\ntype = "measured"\nfile = "amp.csv"\n'
    from vibstab.rig import measured_limits

    lim = measured_limits(load_rig(_rig(tmp_path, base)).loop())
    assert lim.assessable
    loud = load_rig(_rig(tmp_path, base + "max_magnitude_outside = 1e4\n", "loud.toml"))
    lim2 = measured_limits(loud.loop())
    assert not lim2.assessable
    assert lim2.gain_checked_up_to == pytest.approx(lim.gain_checked_up_to / 1e4)
    with pytest.raises(ParameterError, match="max_magnitude_outside must be"):
        load_rig(_rig(tmp_path, base + "max_magnitude_outside = -1\n", "bad.toml"))
