"""Rig files: a test rig in SI units, in TOML.

.. code-block:: toml

    name = "Section 5 rig"
    [plant]
    mass_kg = 2.9
    [[plant.mounts]]            # or stiffness_n_per_m / damping_ns_per_m under [plant]
    count = 2
    stiffness_n_per_m = 2400
    damping_ns_per_m = 18

    [sensor]
    quantity = "acceleration"   # acceleration | velocity | displacement

    [[chain]]                   # in signal order, sensor to actuator
    type = "highpass"           # first order, corner_hz
    corner_hz = 1.0
    [[chain]]
    type = "integrator"         # leaky: ideal integrator times a high-pass at corner_hz
    corner_hz = 0.1
    [[chain]]
    type = "measured"           # a measured response (CSV), path relative to this file
    file = "power_amp.csv"

    [analysis]                  # optional defaults of `vibstab analyse`
    gain_margin_db = 6
    band_hz = [0.1, 500]

Chain types and their keys (every entry may also have ``name``):

===============  ==============================================================
``highpass``     ``corner_hz``: ``s/(s + w_c)``
``integrator``   ``corner_hz``: ``1/(s + w_c)`` as a high-pass at ``corner_hz``
                 plus one integration of the fed-back quantity
``lowpass``      ``corner_hz``: ``w_c/(s + w_c)``
``highpass2``    ``corner_hz``, ``damping``: ``s^2/(s^2 + 2 d w_c s + w_c^2)``
``lowpass2``     ``corner_hz``, ``damping``: ``w_c^2/(s^2 + 2 d w_c s + w_c^2)``
``delay``        ``seconds``: ``exp(-s T)``
``rational``     ``num``, ``den``: coefficients in ``s`` (rad/s), highest power first
``measured``     ``file`` (CSV), ``normalise`` (default true: divide by the largest
                 measured magnitude, so the gain is in the feedback gain),
                 ``max_magnitude_outside`` (a stated bound of the block's magnitude
                 outside the measured range, after normalising), or
                 ``max_magnitude_below`` / ``_above`` for one side (default: beyond
                 each end, the magnitude at that end; see
                 :mod:`vibstab.rig.measured_bounds`), ``noise = {magnitude_pct,
                 phase_deg}`` (the largest error of a sample, for the intervals)
===============  ==============================================================
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from .. import _validate as v
from .._types import QUANTITIES, Quantity
from ..blocks import Block, Delay, HighPass, LeakyIntegrator, LowPass, Rational, hz_to_ratio
from ..errors import MissingParameterError, ParameterError, UsageError, VibstabError
from ..loop import Loop
from ..plant import Plant
from .csvfile import FrequencyResponse, read_response
from .errors import ResponseFileError, RigFileError, file_problem
from .measured import Measured

CHAIN_KEYS: dict[str, tuple[str, ...]] = {
    "highpass": ("corner_hz",),
    "integrator": ("corner_hz",),
    "lowpass": ("corner_hz",),
    "highpass2": ("corner_hz", "damping"),
    "lowpass2": ("corner_hz", "damping"),
    "delay": ("seconds",),
    "rational": ("num", "den"),
    "measured": ("file",),
}
"""Required keys of each chain type."""
_OPTIONAL = {"measured": ("normalise", "max_magnitude_outside", "max_magnitude_below",
                          "max_magnitude_above", "noise")}
DEFAULT_RIG = "section5_rig.toml"


def data_dir() -> Path:
    """The folder of the shipped example files."""
    return Path(__file__).resolve().parent.parent / "data"


def default_rig_path() -> Path:
    """The shipped Section 5 rig file."""
    return data_dir() / DEFAULT_RIG


@dataclass(frozen=True)
class Mount:
    """``count`` identical mounts in parallel."""

    count: int
    stiffness_n_per_m: float
    damping_ns_per_m: float
    name: str = ""


@dataclass(frozen=True)
class ChainElement:
    """One device of the instrument chain, in SI units.

    Attributes
    ----------
    type : str
        One of ``highpass``, ``integrator``, ``lowpass``, ``highpass2``,
        ``lowpass2``, ``delay``, ``rational``, ``measured`` (the keys of ``CHAIN_KEYS``).
    name : str
        A label ("charge amplifier").
    corner_hz, damping, seconds : float or None
        Parameters of the analytic types.
    num, den : tuple of float or None
        Coefficients in ``s`` of a ``rational`` block.
    file : Path or None
        The CSV of a ``measured`` block, and its contents in ``response``.
    normalise : bool
        Whether a measured block is divided by its largest magnitude.
    """

    type: str
    name: str = ""
    corner_hz: float | None = None
    damping: float | None = None
    seconds: float | None = None
    num: tuple[float, ...] | None = None
    den: tuple[float, ...] | None = None
    file: Path | None = None
    response: FrequencyResponse | None = field(default=None, repr=False, compare=False)
    normalise: bool = True
    max_magnitude_outside: float | None = None
    max_magnitude_below: float | None = None
    max_magnitude_above: float | None = None
    noise_magnitude_pct: float = 0.0
    noise_phase_deg: float = 0.0

    def block(self, natural_frequency_hz: float, where: str = "corner_hz") -> Block:
        """The normalised block for a plant of natural frequency ``natural_frequency_hz``.

        ``where`` names the element's corner in error messages (a rig-file key): a
        corner whose ratio to the natural frequency is outside the ``alpha`` or
        ``beta`` domain is refused with the range of corners in Hz.

        Parameters
        ----------
        natural_frequency_hz : float
            Natural frequency ``f_n`` of the plant in Hz (> 0); corners and delays
            are normalised by it (``alpha = f_n / f_c``, ``beta = f_c / f_n``,
            ``tau = T f_n``).
        where : str, default "corner_hz"
            Name of the element's corner in error messages (the rig file's reader
            passes the element's position and key).
        """
        fn = natural_frequency_hz
        t = self.type
        if t in ("highpass", "integrator", "lowpass"):
            assert self.corner_hz is not None
            if t == "highpass":
                return HighPass.from_corner_hz(self.corner_hz, fn, name=where)
            if t == "integrator":
                return LeakyIntegrator.from_corner_hz(self.corner_hz, fn, name=where)
            return LowPass.from_corner_hz(self.corner_hz, fn, name=where)
        if t in ("highpass2", "lowpass2"):
            assert self.corner_hz is not None and self.damping is not None
            hz_to_ratio(where, self.corner_hz, fn, "alpha" if t == "highpass2" else "beta")
            wc = 2.0 * math.pi * self.corner_hz
            den = (1.0, 2.0 * self.damping * wc, wc * wc)
            num = (1.0, 0.0, 0.0) if t == "highpass2" else (wc * wc,)
            return Rational.from_s(num, den, fn)
        if t == "delay":
            assert self.seconds is not None
            return Delay.from_seconds(self.seconds, fn)
        if t == "rational":
            assert self.num is not None and self.den is not None
            return Rational.from_s(self.num, self.den, fn)
        assert self.response is not None
        return Measured.from_response(self.response, fn, normalise=self.normalise,
                                      max_magnitude_outside=self.max_magnitude_outside,
                                      max_magnitude_below=self.max_magnitude_below,
                                      max_magnitude_above=self.max_magnitude_above,
                                      noise_magnitude_pct=self.noise_magnitude_pct,
                                      noise_phase_deg=self.noise_phase_deg)

    def label(self) -> str:
        """Name and parameters in SI units."""
        bits = []
        if self.corner_hz is not None:
            bits.append(f"{self.corner_hz:g} Hz")
        if self.damping is not None:
            bits.append(f"damping {self.damping:g}")
        if self.seconds is not None:
            bits.append(f"{self.seconds:g} s")
        if self.file is not None:
            bits.append(self.file.name)
        if self.num is not None:
            bits.append(f"order {len(self.den or ()) - 1}")
        head = f"{self.name} ({self.type})" if self.name else self.type
        return head + (": " + ", ".join(bits) if bits else "")


@dataclass(frozen=True)
class Rig:
    """A test rig: plant, sensor and instrument chain in SI units.

    Attributes
    ----------
    name : str
        A title.
    mass_kg, stiffness_n_per_m, damping_ns_per_m : float
        The plant (mounts summed in parallel).
    sensor : {"acceleration", "velocity", "displacement"}
        What the transducer measures.
    chain : tuple of ChainElement
        The instruments in signal order.
    mounts : tuple of Mount
        The mounts as written in the file (empty if given directly).
    gain_margin_db : float or None
        Required gain margin from ``[analysis]``.
    band_hz : (float, float) or None
        Band of the attenuation figures from ``[analysis]``.
    source : str or None
        The file it was read from.
    """

    name: str
    mass_kg: float
    stiffness_n_per_m: float
    damping_ns_per_m: float
    sensor: Quantity
    chain: tuple[ChainElement, ...] = ()
    mounts: tuple[Mount, ...] = ()
    gain_margin_db: float | None = None
    band_hz: tuple[float, float] | None = None
    source: str | None = None
    description: str = ""

    def plant(self) -> Plant:
        """The physical plant."""
        return Plant.physical(self.mass_kg, self.stiffness_n_per_m, self.damping_ns_per_m)

    @property
    def natural_frequency_hz(self) -> float:
        """Natural frequency ``sqrt(k/m) / (2 pi)`` in Hz."""
        return math.sqrt(self.stiffness_n_per_m / self.mass_kg) / (2.0 * math.pi)

    @property
    def integrators(self) -> int:
        """Number of integrators in the chain."""
        return sum(1 for e in self.chain if e.type == "integrator")

    @property
    def feedback(self) -> Quantity:
        """The fed-back quantity: the sensor's, one step per integrator."""
        i = QUANTITIES.index(self.sensor) + self.integrators
        if i >= len(QUANTITIES):
            raise ParameterError("integrators", self.integrators,
                                 f"at most {len(QUANTITIES) - 1 - QUANTITIES.index(self.sensor)} "
                                 f"with a {self.sensor} sensor")
        return QUANTITIES[i]

    @property
    def has_measured(self) -> bool:
        """Whether a chain element is a measured response."""
        return any(e.type == "measured" for e in self.chain)

    def loop(self) -> Loop:
        """The normalised loop (:meth:`vibstab.Loop.from_sensor`)."""
        self.feedback  # noqa: B018 - validates the number of integrators
        plant = self.plant()
        fn = plant.natural_frequency_hz
        return Loop.from_sensor(plant, self.sensor, [e.block(fn) for e in self.chain])

    def with_chain(self, chain: tuple[ChainElement, ...]) -> Rig:
        """The same rig with another chain.

        Parameters
        ----------
        chain : sequence of ChainElement
            The new instrument chain, sensor first; plant and sensor are kept.
        """
        return replace(self, chain=tuple(chain))

    def describe(self) -> str:
        """A few lines describing the rig."""
        rows = [
            f"rig                   {self.name}",
            f"plant                 {self.mass_kg:g} kg, {self.stiffness_n_per_m:g} N/m, "
            f"{self.damping_ns_per_m:g} N s/m (f_n = {self.natural_frequency_hz:.4g} Hz, "
            f"zeta = {self.plant().zeta:.4g})",
            f"sensor                {self.sensor}",
        ]
        rows += [f"chain {i + 1:<16d}{e.label()}" for i, e in enumerate(self.chain)]
        rows.append(f"feedback              {self.feedback}")
        return "\n".join(rows)


class _Reader:
    """Validation with messages naming the file and the key."""

    def __init__(self, source: Path) -> None:
        self.source = source
        self.fname = source.name

    def err(self, key: str, value: object, allowed: str) -> ParameterError:
        return ParameterError(f"{self.fname}: {key}", value, allowed)

    def keys(self, where: str, table: object, allowed: tuple[str, ...],
             required: tuple[str, ...] = ()) -> dict[str, Any]:
        if not isinstance(table, dict):
            raise self.err(where, table, "a table")
        for k in table:
            if k not in allowed:
                raise self.err(f"{where} key {k!r}", table[k], "a known key: one of "
                               + ", ".join(allowed))
        for k in required:
            if k not in table:
                raise MissingParameterError(f"{self.fname}: {where}.{k}", "it is required")
        return table

    def domain(self, domain: str, key: str, value: object) -> float:
        """``value`` checked against ``DOMAINS[domain]``; the message names file and key."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.err(key, value, "a number")
        try:
            return v.in_domain(domain, value)
        except VibstabError:
            raise self.err(key, value, v.DOMAINS[domain].allowed()) from None

    def coefficients(self, key: str, value: object) -> tuple[float, ...]:
        ok = isinstance(value, list) and value and all(
            isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
            for x in value)
        if not ok:
            raise self.err(key, value, "a non-empty list of finite numbers")
        assert isinstance(value, list)
        return tuple(float(x) for x in value)


def parse_rig(data: dict[str, Any], source: str | Path = "<rig>",
              base_dir: str | Path | None = None) -> Rig:
    """Build a :class:`Rig` from the parsed TOML ``data``.

    Parameters
    ----------
    data : dict
        The TOML document as :func:`tomllib.loads` returns it.
    source : str or Path
        The file name, for error messages.
    base_dir : str or Path, optional
        Folder that relative ``file`` paths resolve against (the rig file's folder).

    Raises
    ------
    ParameterError
        A key is unknown, missing or outside its range; the message names the file,
        the key and the allowed range.
    ResponseFileError
        A measured-response file is bad.
    """
    src = Path(source)
    base = Path(base_dir) if base_dir is not None else src.parent
    r = _Reader(src)
    top = r.keys("top level", data, ("name", "description", "plant", "sensor", "chain",
                                     "analysis"), ("plant", "sensor"))
    plant = r.keys("[plant]", top["plant"], ("mass_kg", "mounts", "stiffness_n_per_m",
                                             "damping_ns_per_m"), ("mass_kg",))
    mass = r.domain("mass_kg", "[plant] mass_kg", plant["mass_kg"])
    mounts: list[Mount] = []
    direct = [k in plant for k in ("stiffness_n_per_m", "damping_ns_per_m")]
    if "mounts" in plant:
        if any(direct):
            raise UsageError(f"{r.fname}: [plant] stiffness_n_per_m and damping_ns_per_m must "
                             "be left out when [[plant.mounts]] is given (give one or the "
                             "other)")
        if not isinstance(plant["mounts"], list) or not plant["mounts"]:
            raise r.err("[[plant.mounts]]", plant["mounts"], "a non-empty array of tables")
        for i, mt in enumerate(plant["mounts"], start=1):
            where = f"[[plant.mounts]] no. {i}"
            t = r.keys(where, mt, ("count", "stiffness_n_per_m", "damping_ns_per_m", "name"),
                       ("stiffness_n_per_m", "damping_ns_per_m"))
            count = t.get("count", 1)
            if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= 1000:
                raise r.err(f"{where} count", count, "an integer in [1, 1000]")
            mounts.append(Mount(count, r.domain("stiffness_n_per_m", f"{where} stiffness_n_per_m",
                                                t["stiffness_n_per_m"]),
                                r.domain("damping_ns_per_m", f"{where} damping_ns_per_m",
                                         t["damping_ns_per_m"]),
                                str(t.get("name", ""))))
        k = sum(m.count * m.stiffness_n_per_m for m in mounts)
        c = sum(m.count * m.damping_ns_per_m for m in mounts)
    elif all(direct):
        k = r.domain("stiffness_n_per_m", "[plant] stiffness_n_per_m",
                     plant["stiffness_n_per_m"])
        c = r.domain("damping_ns_per_m", "[plant] damping_ns_per_m", plant["damping_ns_per_m"])
    else:
        raise MissingParameterError(f"{r.fname}: [plant] stiffness_n_per_m, damping_ns_per_m",
                                    "both, or [[plant.mounts]] instead")
    try:
        Plant.physical(mass, k, c)
    except ParameterError as exc:
        raise r.err("[plant]", (mass, k, c), f"a plant in the domains ({exc})") from None
    sensor_t = r.keys("[sensor]", top["sensor"], ("quantity", "name"), ("quantity",))
    q = sensor_t["quantity"]
    if not isinstance(q, str) or q not in QUANTITIES:
        raise r.err("[sensor] quantity", q, "one of " + ", ".join(QUANTITIES))
    chain_raw = top.get("chain", [])
    if not isinstance(chain_raw, list):
        raise r.err("[[chain]]", chain_raw, "an array of tables ([[chain]] entries)")
    chain = tuple(_element(r, i, e, base) for i, e in enumerate(chain_raw, start=1))
    gm: float | None = None
    band: tuple[float, float] | None = None
    if "analysis" in top:
        an = r.keys("[analysis]", top["analysis"], ("gain_margin_db", "band_hz"))
        if "gain_margin_db" in an:
            gm = r.domain("gain_margin_db", "[analysis] gain_margin_db", an["gain_margin_db"])
        if "band_hz" in an:
            b = an["band_hz"]
            if not (isinstance(b, list) and len(b) == 2):
                raise r.err("[analysis] band_hz", b, "two frequencies [low, high] in Hz")
            lo = r.domain("frequency_hz", "[analysis] band_hz[0]", b[0])
            hi = r.domain("frequency_hz", "[analysis] band_hz[1]", b[1])
            if not lo < hi:
                raise r.err("[analysis] band_hz", b, "[low, high] with 0 < low < high")
            band = (lo, hi)
    rig = Rig(
        name=str(top.get("name", src.stem)), mass_kg=mass, stiffness_n_per_m=k,
        damping_ns_per_m=c, sensor=q, chain=chain, mounts=tuple(mounts),
        gain_margin_db=gm, band_hz=band, source=str(src),
        description=str(top.get("description", "")),
    )
    n_max = len(QUANTITIES) - 1 - QUANTITIES.index(q)
    if rig.integrators > n_max:
        raise r.err("[[chain]] integrators", rig.integrators,
                    f"at most {n_max} with a {q} sensor (displacement is the last quantity)")
    fn = rig.natural_frequency_hz
    for i, e in enumerate(chain, start=1):
        where = f"{r.fname}: [[chain]] no. {i} (type = {e.type})"
        try:
            e.block(fn, where=f"{where} corner_hz")
        except ParameterError:
            raise
        except VibstabError as exc:
            raise r.err(f"[[chain]] no. {i} (type = {e.type})", e.label(),
                        f"a valid block ({exc})") from None
    return rig


def _element(r: _Reader, i: int, e: object, base: Path) -> ChainElement:
    where = f"[[chain]] no. {i}"
    if not isinstance(e, dict):
        raise r.err(where, e, "a table")
    t = e.get("type")
    if not isinstance(t, str) or t not in CHAIN_KEYS:
        raise r.err(f"{where} type", t, "one of " + ", ".join(CHAIN_KEYS))
    req = CHAIN_KEYS[t]
    r.keys(f"{where} (type = {t})", e, ("type", "name", *req, *_OPTIONAL.get(t, ())), req)
    name = str(e.get("name", ""))
    w = f"{where} (type = {t})"
    if t in ("highpass", "integrator", "lowpass"):
        return ChainElement(t, name, corner_hz=r.domain("corner_hz", f"{w} corner_hz",
                                                        e["corner_hz"]))
    if t in ("highpass2", "lowpass2"):
        return ChainElement(t, name,
                            corner_hz=r.domain("corner_hz", f"{w} corner_hz", e["corner_hz"]),
                            damping=r.domain("damping_2nd", f"{w} damping", e["damping"]))
    if t == "delay":
        return ChainElement(t, name, seconds=r.domain("delay_s", f"{w} seconds", e["seconds"]))
    if t == "rational":
        num = r.coefficients(f"{w} num", e["num"])
        den = r.coefficients(f"{w} den", e["den"])
        if len(num) > len(den):
            raise r.err(f"{w} num", list(num), "of degree <= that of den (a proper block)")
        if len(den) > 21:
            raise r.err(f"{w} den", list(den), "a polynomial of degree <= 20")
        return ChainElement(t, name, num=num, den=den)
    f = e["file"]
    if not isinstance(f, str) or not f:
        raise r.err(f"{w} file", f, "a CSV file name (relative to the rig file's folder)")
    norm = e.get("normalise", True)
    if not isinstance(norm, bool):
        raise r.err(f"{w} normalise", norm, "true or false")
    bound = e.get("max_magnitude_outside")
    if bound is not None:
        bound = r.domain("magnitude", f"{w} max_magnitude_outside", bound)
    sides = {k: r.domain("magnitude", f"{w} {k}", e[k]) if k in e else None
             for k in ("max_magnitude_below", "max_magnitude_above")}
    noise = _noise(r, w, e.get("noise", {}))
    path = Path(f) if Path(f).is_absolute() else base / f
    try:
        response = read_response(path)
    except ResponseFileError as exc:
        if not _is_file(path):
            raise ResponseFileError(path, f"{r.fname}: {w} file: response file '{f}' not found "
                                    f"(looked in {path.parent})", whole=True) from None
        raise exc from None
    return ChainElement(t, name or Path(f).stem, file=path, response=response,
                        normalise=norm, max_magnitude_outside=bound,
                        max_magnitude_below=sides["max_magnitude_below"],
                        max_magnitude_above=sides["max_magnitude_above"],
                        noise_magnitude_pct=noise["noise_magnitude_pct"],
                        noise_phase_deg=noise["noise_phase_deg"])


def _noise(r: _Reader, w: str, table: object) -> dict[str, float]:
    """A measured block's ``noise = {magnitude_pct = ..., phase_deg = ...}``."""
    r.keys(f"{w} noise", table, ("magnitude_pct", "phase_deg"))
    assert isinstance(table, dict)
    out = {}
    for key, top in (("magnitude_pct", 100.0), ("phase_deg", 90.0)):
        x = table.get(key, 0.0)
        if isinstance(x, bool) or not isinstance(x, int | float) or not 0.0 <= x < top:
            raise r.err(f"{w} noise.{key}", x, f"a number in [0, {top:g})")
        out[f"noise_{key}"] = float(x)
    return out


def _is_file(path: Path) -> bool:
    try:
        return path.is_file()
    except (OSError, ValueError):  # a name with a NUL byte, say
        return False


def load_rig(path: str | Path | None = None) -> Rig:
    """Read a rig file; with no path, the shipped Section 5 rig.

    Parameters
    ----------
    path : str or Path, optional
        The TOML file.

    Returns
    -------
    Rig

    Raises
    ------
    RigFileError
        The file cannot be read or is not valid TOML.
    ParameterError
        A key is unknown, missing or out of range (the message names file and key).

    Examples
    --------
    >>> rig = load_rig()
    >>> rig.feedback, round(rig.natural_frequency_hz, 3)
    ('velocity', 6.475)
    """
    p = Path(path) if path is not None else default_rig_path()
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise RigFileError(p, file_problem("rig file", p, exc), whole=True) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RigFileError(p, f"not valid TOML: {exc}") from None
    return parse_rig(data, p, p.parent)


__all__ = ["CHAIN_KEYS", "ChainElement", "Mount", "Rig", "data_dir", "default_rig_path",
           "load_rig", "parse_rig"]
