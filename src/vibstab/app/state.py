"""The app's state: a form of raw field values, parsed from and written to a URL query.

The query uses the command line's flag names (``vibstab limit``), with ``_`` for
``-``: ``feedback``, ``zeta``, ``highpass``, ``alpha``, ``lowpass``, ``delay`` in the
non-dimensional form; ``mass``, ``stiffness``, ``damping``, ``highpass_hz``,
``lowpass_hz``, ``delay_s`` in the physical form; ``gain``, ``gain_si`` and
``gain_fraction`` (a fraction of the exact max gain) for the gain. A chain that these
flags cannot describe (leaky integrators, second-order blocks, another order) is written
as ``chain=KIND:VALUE[:DAMPING],...`` with the kinds of :data:`KINDS`; its values are
ratios (``alpha``, ``beta``, ``tau``) in the non-dimensional form and corners in Hz or
delays in s in the physical form.

A :class:`Form` holds what the user typed, valid or not, so that a bad query is shown
as typed beside an inline message. :func:`validate` turns a form into a
:class:`vibstab.Loop` built by the library, or into messages keyed by field.

This module imports neither Dash nor Plotly.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Literal
from urllib.parse import parse_qsl, urlencode

import numpy as np

from .. import _validate as v
from .._types import QUANTITIES, Quantity
from ..blocks import Block, Delay, HighPass, LeakyIntegrator, LowPass, Rational
from ..errors import VibstabError
from ..loop import Loop
from ..plant import Plant
from ..rig.rigfile import ChainElement

MAX_BLOCKS = 12
"""The most blocks a loop may have in the app."""
MAX_QUERY = 4000
"""The longest query string read (characters)."""
Mode = Literal["normalised", "physical"]
GainKind = Literal["gain_fraction", "gain", "gain_si"]
KINDS: dict[str, str] = {
    "highpass": "high-pass",
    "lowpass": "low-pass",
    "integrator": "leaky integrator",
    "delay": "delay",
    "highpass2": "second-order high-pass",
    "lowpass2": "second-order low-pass",
}
"""Block kinds and their labels (the rig file's chain types)."""
SECOND_ORDER = ("highpass2", "lowpass2")
_NORMALISED_KEYS = ("zeta", "highpass", "alpha", "lowpass", "delay")
_PHYSICAL_KEYS = ("mass", "stiffness", "damping", "highpass_hz", "lowpass_hz", "delay_s")
KEYS = ("feedback", *_NORMALISED_KEYS, *_PHYSICAL_KEYS, "chain", "gain_fraction", "gain",
        "gain_si")
"""Every query key read, in the order they are written."""
DEFAULT_FRACTION = "0.5"


def value_name(kind: str, mode: Mode) -> str:
    """The name of a block's main value: ``alpha``, ``beta``, ``tau``, ``corner_hz``, ``seconds``.

    Examples
    --------
    >>> value_name("lowpass", "normalised"), value_name("delay", "physical")
    ('beta', 'seconds')
    """
    if mode == "physical":
        return "seconds" if kind == "delay" else "corner_hz"
    return {"lowpass": "beta", "lowpass2": "beta", "delay": "tau"}.get(kind, "alpha")


@dataclass(frozen=True)
class BlockForm:
    """One block as typed: its kind, main value and (second order) damping."""

    kind: str
    value: str
    damping: str = ""


@dataclass(frozen=True)
class Form:
    """Every field of the page as typed (strings), valid or not.

    ``gain_kind`` says which of the gain fields sets the gain; ``gain_value`` is its
    text.
    """

    feedback: str = "velocity"
    mode: Mode = "normalised"
    zeta: str = "0.05"
    mass: str = ""
    stiffness: str = ""
    damping: str = ""
    blocks: tuple[BlockForm, ...] = ()
    gain_kind: GainKind = "gain_fraction"
    gain_value: str = DEFAULT_FRACTION


@dataclass(frozen=True)
class Valid:
    """A validated form: the loop and how its gain is set."""

    loop: Loop
    gain_kind: GainKind
    gain_value: float


@dataclass
class _Errors:
    messages: dict[str, str] = field(default_factory=dict)

    def add(self, key: str, message: str) -> None:
        self.messages.setdefault(key, message)


def _clean(text: str) -> str:
    """A value as written inside a list: separators would split it, so they are replaced."""
    return text.strip().replace(",", ";").replace(":", ";")


def _split(text: str) -> list[str]:
    return [p.strip() for p in text.split(",")]


def form_from_query(query: str | Mapping[str, str]) -> tuple[Form, dict[str, str]]:
    """Read a URL query into a form, with messages for what cannot be placed in a field.

    Parameters
    ----------
    query : str or mapping
        The query string (with or without the leading ``?``) or its key-value pairs.

    Returns
    -------
    form : Form
        The fields, as written in the query (defaults for the missing ones).
    errors : dict
        Messages keyed by field (``"query"``, ``"blocks"``, ``"gain"``, ...) for the
        parts of the query that no field can show: unknown keys, a bad ``highpass``
        count, flags of both forms, too many blocks. The values of the fields are
        checked by :func:`validate`.

    Examples
    --------
    >>> form, errors = form_from_query("feedback=velocity&zeta=0.05&highpass=2&alpha=10")
    >>> [b.value for b in form.blocks], errors
    (['10', '10'], {})
    >>> form_from_query("zeta=0.05&colour=red")[1]
    {'query': "unknown parameter 'colour'"}
    """
    err = _Errors()
    if isinstance(query, str):
        text = query[1:] if query.startswith("?") else query
        if len(text) > MAX_QUERY:
            err.add("query", f"the query is longer than {MAX_QUERY} characters: ignored")
            text = ""
        pairs = parse_qsl(text, keep_blank_values=True)
    else:
        pairs = list(query.items())
    q: dict[str, str] = {}
    for key, value in pairs:
        k = key.replace("-", "_")
        if k not in KEYS:
            err.add("query", f"unknown parameter {key!r}")
            continue
        q[k] = value.strip()
    physical = any(k in q for k in _PHYSICAL_KEYS)
    mode: Mode = "physical" if physical else "normalised"
    form = Form(mode=mode, zeta="" if physical else q.get("zeta", Form.zeta))
    if "feedback" in q:
        form = replace(form, feedback=q["feedback"])
    if physical:
        extra = [k for k in _NORMALISED_KEYS if k in q]
        if extra:
            err.add("blocks", f"{'/'.join(extra)} must be absent in the physical form "
                              "(use highpass_hz, lowpass_hz, delay_s)")
        form = replace(form, mass=q.get("mass", ""), stiffness=q.get("stiffness", ""),
                       damping=q.get("damping", ""))
    blocks = _blocks_from_query(q, mode, err)
    if len(blocks) > MAX_BLOCKS:
        err.add("blocks", f"at most {MAX_BLOCKS} blocks (got {len(blocks)}): the first "
                          f"{MAX_BLOCKS} are kept")
        blocks = blocks[:MAX_BLOCKS]
    form = replace(form, blocks=tuple(blocks))
    given = [k for k in ("gain_fraction", "gain", "gain_si") if k in q]
    if len(given) > 1:
        err.add("gain", f"give one of gain_fraction, gain, gain_si (got {', '.join(given)})")
    if given:
        kind: GainKind = given[0]
        if kind == "gain_si" and not physical:
            err.add("gain", "gain_si needs the physical form (mass, stiffness, damping)")
        else:
            form = replace(form, gain_kind=kind, gain_value=q[kind])
    return form, err.messages


def _blocks_from_query(q: dict[str, str], mode: Mode, err: _Errors) -> list[BlockForm]:
    flags = ("highpass", "alpha", "lowpass", "delay") if mode == "normalised" else (
        "highpass_hz", "lowpass_hz", "delay_s")
    if "chain" in q:
        if any(k in q for k in flags):
            err.add("blocks", f"chain and {'/'.join(k for k in flags if k in q)} both given: "
                              "chain is used")
        return _chain_from_text(q["chain"], err)
    out: list[BlockForm] = []
    hp_key, lp_key, delay_key = ("alpha", "lowpass", "delay") if mode == "normalised" else (
        "highpass_hz", "lowpass_hz", "delay_s")
    alphas = _split(q[hp_key]) if q.get(hp_key) else []
    if mode == "normalised" and "highpass" in q:
        try:
            n = int(q["highpass"])
            if n < 0:
                raise ValueError
        except ValueError:
            err.add("blocks", f"highpass must be an integer >= 0 (got {q['highpass']!r})")
            alphas = []
        else:
            if n > MAX_BLOCKS:
                err.add("blocks", f"at most {MAX_BLOCKS} blocks (got highpass={n})")
                n = MAX_BLOCKS
            if n > 0 and len(alphas) != 1:
                err.add("blocks", f"alpha must be one number > 0 with highpass={n} "
                                  f"(got {q.get('alpha', '')!r})")
                alphas = alphas[:1] or [""]
            alphas = alphas * n
    out.extend(BlockForm("highpass", a) for a in alphas[: MAX_BLOCKS + 1])
    if q.get(lp_key):
        out.extend(BlockForm("lowpass", b) for b in _split(q[lp_key])[: MAX_BLOCKS + 1])
    if q.get(delay_key):
        out.append(BlockForm("delay", q[delay_key]))
    return out


def _chain_from_text(text: str, err: _Errors) -> list[BlockForm]:
    out: list[BlockForm] = []
    if not text:
        return out
    for i, token in enumerate(_split(text)[: MAX_BLOCKS + 1], start=1):
        parts = [p.strip() for p in token.split(":")]
        kind = parts[0]
        if kind not in KINDS or len(parts) != (3 if kind in SECOND_ORDER else 2):
            err.add("blocks", f"chain entry {i} must be KIND:VALUE or KIND:VALUE:DAMPING "
                              f"with KIND one of {', '.join(KINDS)} (got {token!r})")
            continue
        out.append(BlockForm(kind, parts[1], parts[2] if kind in SECOND_ORDER else ""))
    return out


def _flag_form(blocks: tuple[BlockForm, ...]) -> bool:
    """Whether the chain is high-pass filters, then low-pass filters, then at most one delay.

    Empty values need the ``chain`` form too (``alpha=`` would mean no filter).
    """
    order = {"highpass": 0, "lowpass": 1, "delay": 2}
    ranks = [order.get(b.kind, -1) for b in blocks]
    return (-1 not in ranks and ranks == sorted(ranks) and ranks.count(2) <= 1
            and all(_clean(b.value) for b in blocks))


def form_to_query(form: Form) -> str:
    """Write a form as a URL query (without ``?``), in the command line's flag names.

    Examples
    --------
    >>> form, _ = form_from_query("zeta=0.05&highpass=2&alpha=10&gain_fraction=0.5")
    >>> form_to_query(form)
    'feedback=velocity&zeta=0.05&highpass=2&alpha=10&gain_fraction=0.5'
    """
    q: dict[str, str] = {"feedback": form.feedback}
    physical = form.mode == "physical"
    if physical:
        q.update(mass=form.mass, stiffness=form.stiffness, damping=form.damping)
    else:
        q["zeta"] = form.zeta
    blocks = form.blocks
    if _flag_form(blocks):
        hp = [_clean(b.value) for b in blocks if b.kind == "highpass"]
        lp = [_clean(b.value) for b in blocks if b.kind == "lowpass"]
        delay = [_clean(b.value) for b in blocks if b.kind == "delay"]
        if physical:
            q.update({k: ",".join(x) for k, x in
                      (("highpass_hz", hp), ("lowpass_hz", lp), ("delay_s", delay)) if x})
        else:
            if len(hp) > 1 and len(set(hp)) == 1:
                q.update(highpass=str(len(hp)), alpha=hp[0])
            elif hp:
                q["alpha"] = ",".join(hp)
            q.update({k: ",".join(x) for k, x in (("lowpass", lp), ("delay", delay)) if x})
    else:
        q["chain"] = ",".join(
            ":".join([b.kind, _clean(b.value)] + ([_clean(b.damping)] if b.kind in SECOND_ORDER
                                                  else []))
            for b in blocks)
    q[form.gain_kind] = form.gain_value
    return urlencode(q, safe=",:")


def _number(err: _Errors, key: str, name: str, text: str, check: str) -> float | None:
    try:
        return v.positive(name, text) if check == "positive" else v.nonnegative(name, text)
    except VibstabError as exc:
        err.add(key, str(exc))
        return None


def validate(form: Form) -> tuple[Valid | None, dict[str, str]]:
    """Check every field of ``form`` and build its loop with the library.

    Returns the validated loop and gain, or None, and messages keyed by field:
    ``"feedback"``, ``"zeta"``, ``"mass"``, ``"stiffness"``, ``"damping"``,
    ``"block-I"`` (I from 0), ``"blocks"`` (the chain as a whole) and ``"gain"``.

    Examples
    --------
    >>> valid, errors = validate(Form(zeta="-1", blocks=(BlockForm("highpass", "abc"),)))
    >>> valid is None, sorted(errors)
    (True, ['block-0', 'zeta'])
    >>> errors["block-0"]
    "alpha must be a number (got 'abc')"
    """
    err = _Errors()
    feedback: Quantity | None = None
    try:
        feedback = v.choice("feedback", form.feedback, QUANTITIES)
    except VibstabError as exc:
        err.add("feedback", str(exc))
    if len(form.blocks) > MAX_BLOCKS:
        err.add("blocks", f"at most {MAX_BLOCKS} blocks (got {len(form.blocks)})")
    plant: Plant | None = None
    if form.mode == "physical":
        m = _number(err, "mass", "mass", form.mass, "positive")
        k = _number(err, "stiffness", "stiffness", form.stiffness, "positive")
        c = _number(err, "damping", "damping", form.damping, "positive")
        if m is not None and k is not None and c is not None:
            try:
                plant = Plant.physical(m, k, c)
            except VibstabError as exc:
                err.add("damping", str(exc))
    else:
        z = _number(err, "zeta", "zeta", form.zeta, "positive")
        if z is not None:
            try:
                plant = Plant(z)
            except VibstabError as exc:
                err.add("zeta", str(exc))
    blocks = [_block(err, i, b, form.mode, plant) for i, b in enumerate(form.blocks)]
    gain = _gain(err, form)
    if err.messages or plant is None or feedback is None or gain is None:
        return None, err.messages
    chain = [b for b in blocks if b is not None]
    try:
        loop = Loop(plant, feedback, tuple(chain))
    except VibstabError as exc:
        err.add("blocks", str(exc))
        return None, err.messages
    return Valid(loop, form.gain_kind, gain), err.messages


def _gain(err: _Errors, form: Form) -> float | None:
    if form.gain_kind == "gain_si" and form.mode != "physical":
        err.add("gain", "gain_si needs the physical form (mass, stiffness, damping)")
        return None
    return _number(err, "gain", form.gain_kind, form.gain_value, "positive")


def _block(err: _Errors, i: int, b: BlockForm, mode: Mode, plant: Plant | None) -> Block | None:
    key = f"block-{i}"
    if b.kind not in KINDS:
        err.add(key, f"kind must be one of {', '.join(KINDS)} (got {b.kind!r})")
        return None
    name = value_name(b.kind, mode)
    x = _number(err, key, name, b.value, "nonnegative" if b.kind == "delay" else "positive")
    d = _number(err, key, "damping", b.damping, "positive") if b.kind in SECOND_ORDER else 1.0
    if x is None or d is None or plant is None:
        return None
    try:
        if mode == "physical":
            fn = plant.natural_frequency_hz
            if b.kind == "delay":
                return ChainElement("delay", seconds=x).block(fn)
            second = d if b.kind in SECOND_ORDER else None
            return ChainElement(b.kind, corner_hz=x, damping=second).block(fn)
        return _normalised_block(b.kind, x, d)
    except VibstabError as exc:
        err.add(key, str(exc))
        return None


def _normalised_block(kind: str, x: float, d: float) -> Block:
    if kind == "highpass":
        return HighPass(x)
    if kind == "integrator":
        return LeakyIntegrator(x)
    if kind == "lowpass":
        return LowPass(x)
    if kind == "delay":
        return Delay(x)
    wc = 1.0 / x if kind == "highpass2" else x
    num = (1.0, 0.0, 0.0) if kind == "highpass2" else (wc * wc,)
    return Rational(np.array(num), np.array([1.0, 2.0 * d * wc, wc * wc]))


def _g(x: float) -> str:
    """A number as short as it can be written and read back to 12 digits."""
    return f"{x:.12g}"


def form_from_loop(loop: Loop, gain_kind: GainKind = "gain_fraction",
                   gain_value: float = 0.5) -> Form:
    """The form of a loop made of the app's block kinds (a preset, or after a mode switch).

    Physical plants give the physical form (corners in Hz, delays in s). Rational
    blocks of the second-order shape that :func:`validate` builds are recognised;
    other rational blocks cannot be shown and raise ``ValueError``.

    Examples
    --------
    >>> from vibstab import make_loop
    >>> form = form_from_loop(make_loop("velocity", 0.05, highpass=2, alpha=10.0))
    >>> form_to_query(form)
    'feedback=velocity&zeta=0.05&highpass=2&alpha=10&gain_fraction=0.5'
    """
    pl = loop.plant
    physical = pl.is_physical
    fn = pl.natural_frequency_hz if physical else 1.0
    blocks: list[BlockForm] = []
    for b in loop.chain:
        blocks.append(_block_form(b, fn, physical))
    if physical:
        m, k, c = pl.mass_kg, pl.stiffness_n_per_m, pl.damping_ns_per_m
        assert m is not None and k is not None and c is not None
        return Form(loop.feedback, "physical", "", _g(m), _g(k), _g(c), tuple(blocks),
                    gain_kind, _g(gain_value))
    return Form(loop.feedback, "normalised", _g(pl.zeta), blocks=tuple(blocks),
                gain_kind=gain_kind, gain_value=_g(gain_value))


def _block_form(b: Block, fn: float, physical: bool) -> BlockForm:
    if isinstance(b, LeakyIntegrator | HighPass):
        kind = "integrator" if isinstance(b, LeakyIntegrator) else "highpass"
        return BlockForm(kind, _g(fn / b.alpha if physical else b.alpha))
    if isinstance(b, LowPass):
        return BlockForm("lowpass", _g(b.beta * fn if physical else b.beta))
    if isinstance(b, Delay):
        return BlockForm("delay", _g(b.tau / fn if physical else b.tau))
    if isinstance(b, Rational) and b.den.size == 3 and b.num.size in (1, 3):
        _, d1, d2 = (float(x) for x in b.den / b.den[0])
        wc = math.sqrt(d2)
        damping = d1 / (2.0 * wc)
        if b.num.size == 3 and b.num[1] == 0.0 and b.num[2] == 0.0:
            return BlockForm("highpass2", _g(fn * wc if physical else 1.0 / wc), _g(damping))
        if b.num.size == 1:
            return BlockForm("lowpass2", _g(fn * wc if physical else wc), _g(damping))
    raise ValueError(f"the app cannot show the block {b.label()}")


__all__ = [
    "KEYS",
    "KINDS",
    "MAX_BLOCKS",
    "BlockForm",
    "Form",
    "Valid",
    "form_from_loop",
    "form_from_query",
    "form_to_query",
    "validate",
    "value_name",
]
