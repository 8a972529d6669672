"""Exports of the page: the loop as a rig TOML file, the results as JSON.

The rig file is the format of :mod:`vibstab.rig.rigfile`, so that ``vibstab analyse``
reads it back. A non-dimensional loop is written around a plant of 1 kg with a natural
frequency of 1 Hz (stiffness ``4 pi^2`` N/m, damping ``4 pi zeta`` N s/m), so that its
corners in Hz are ``1/alpha`` and ``beta`` and its delay in seconds is ``tau``; the
normalised max gain is unchanged. This module imports neither Dash nor Plotly.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..blocks import Block, Delay, HighPass, LeakyIntegrator, LowPass, Rational
from ..loop import Loop
from .compute import Analysis

_UNIT_PLANT = (1.0, 4.0 * math.pi**2)
"""Mass (kg) and stiffness (N/m) of the plant a non-dimensional loop is written with."""


def _toml_float(x: float) -> str:
    if not math.isfinite(x):
        raise ValueError(f"a rig file holds finite numbers only (got {x!r})")
    return repr(float(x))


def _chain_entry(b: Block, fn: float) -> dict[str, Any]:
    if isinstance(b, LeakyIntegrator):
        return {"type": "integrator", "corner_hz": fn / b.alpha}
    if isinstance(b, HighPass):
        return {"type": "highpass", "corner_hz": fn / b.alpha}
    if isinstance(b, LowPass):
        return {"type": "lowpass", "corner_hz": b.beta * fn}
    if isinstance(b, Delay):
        return {"type": "delay", "seconds": b.tau / fn}
    if isinstance(b, Rational):
        wn = 2.0 * math.pi * fn
        # p = s / wn: the coefficient of s^k is a_k / wn^k
        num = b.num / wn ** np.arange(b.num.size - 1, -1, -1)
        den = b.den / wn ** np.arange(b.den.size - 1, -1, -1)
        scale = den[0]
        return {"type": "rational", "num": [float(x) for x in num / scale],
                "den": [float(x) for x in den / scale]}
    raise ValueError(f"a rig file cannot hold the block {b.label()}")


def rig_toml(loop: Loop, name: str = "vibstab app") -> str:
    """The loop as a rig file (TOML) that :func:`vibstab.rig.rigfile.load_rig` reads.

    Parameters
    ----------
    loop : Loop
        An analytic loop (high-pass, low-pass, leaky integrator, delay, rational blocks).
    name : str
        The rig's name.

    Examples
    --------
    >>> import tomllib
    >>> from vibstab import make_loop, stability_limits
    >>> from vibstab.rig.rigfile import parse_rig
    >>> loop = make_loop("velocity", 0.05, highpass=2, alpha=10.0)
    >>> rig = parse_rig(tomllib.loads(rig_toml(loop)))
    >>> rig.feedback, [e.corner_hz for e in rig.chain]
    ('velocity', [0.1, 0.1])
    >>> a = stability_limits(loop).max_gain
    >>> b = stability_limits(rig.loop()).max_gain
    >>> abs(a - b) / a < 1e-12
    True
    """
    pl = loop.plant
    if pl.is_physical:
        m, k, c = pl.mass_kg, pl.stiffness_n_per_m, pl.damping_ns_per_m
        assert m is not None and k is not None and c is not None
        fn = pl.natural_frequency_hz
        note = "# the app's physical loop"
    else:
        m, k = _UNIT_PLANT
        c = 2.0 * pl.zeta * math.sqrt(k * m)
        fn = 1.0
        note = (f"# the app's non-dimensional loop (zeta = {pl.zeta:.12g}) around a plant of "
                "1 kg and 1 Hz:\n# corners in Hz are 1/alpha and beta, delays in s are tau")
    rows = [
        "# Written by `vibstab app`; read it with `vibstab analyse FILE`.",
        note,
        f"# {loop.describe()}",
        f"name = {_quote(name)}",
        "",
        "[plant]",
        f"mass_kg = {_toml_float(m)}",
        f"stiffness_n_per_m = {_toml_float(k)}",
        f"damping_ns_per_m = {_toml_float(c)}",
        "",
        "[sensor]",
        f'quantity = "{loop.sensor}"',
    ]
    for b in loop.chain:
        rows += ["", "[[chain]]", f"name = {_quote(b.label())}"]
        for key, value in _chain_entry(b, fn).items():
            if isinstance(value, str):
                rows.append(f'{key} = "{value}"')
            elif isinstance(value, list):
                rows.append(f"{key} = [{', '.join(_toml_float(x) for x in value)}]")
            else:
                rows.append(f"{key} = {_toml_float(value)}")
    return "\n".join(rows) + "\n"


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _num(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def results_dict(a: Analysis, query: str) -> dict[str, Any]:
    """The results of the page as one JSON-ready object.

    ``limits`` and ``margins`` are the results' ``to_dict()`` (the objects of
    ``vibstab limit --json``); ``query`` is the page's URL query, which restores the
    view.

    Examples
    --------
    >>> import json
    >>> from vibstab import make_loop
    >>> from vibstab.app.compute import analyse
    >>> a = analyse(make_loop("velocity", 0.05, highpass=2, alpha=10.0), "gain_fraction", 0.5)
    >>> d = json.loads(json.dumps(results_dict(a, "zeta=0.05"), allow_nan=False))
    >>> round(d["limits"]["max_gain"], 6), d["margins"]["stable"]
    (10.10299, True)
    """
    lim = a.limits
    out: dict[str, Any] = {
        "query": query,
        "loop": a.loop.describe(),
        "gain": a.gain,
        "gain_fraction": a.gain_fraction,
        "gain_unit": a.loop.gain_unit,
        "limits": lim.to_dict(),
        "margins": a.margins.to_dict(),
    }
    if a.loop.plant.is_physical:
        out["gain_si"] = a.loop.gain_to_si(a.gain)
        out["si_unit"] = a.loop.si_unit
    clean: dict[str, Any] = _finite(out)
    return clean


def _finite(x: Any) -> Any:
    if isinstance(x, float):
        return _num(x)
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_finite(v) for v in x]
    return x


__all__ = ["results_dict", "rig_toml"]
