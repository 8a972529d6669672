"""``vibstab poles``: the closed-loop poles of one loop at one gain."""

from __future__ import annotations

import argparse
import json
import math
from typing import TYPE_CHECKING, Any

from .. import _validate as v
from ..errors import ParameterError
from ..limits import StabilityLimits, stability_limits
from ..loop import Loop
from . import _args

if TYPE_CHECKING:
    from ..dynamics import PlantMode


def add_gain_arguments(p: argparse.ArgumentParser) -> None:
    """``--gain``, ``--gain-si`` and ``--gain-fraction`` (exactly one is required)."""
    p.add_argument("--gain", metavar="G", help="normalised gain (g/m, g/c_crit or g/k)")
    p.add_argument("--gain-si", metavar="G_SI",
                   help="gain in SI units (kg, N s/m or N/m; physical form)")
    p.add_argument("--gain-fraction", metavar="F", help="F times the max gain")


def gain_from_args(args: argparse.Namespace, loop: Loop, lim: StabilityLimits) -> float:
    """The normalised gain the arguments ask for."""
    given = [n for n, x in (("--gain", args.gain), ("--gain-si", args.gain_si),
                            ("--gain-fraction", args.gain_fraction)) if x is not None]
    if len(given) != 1:
        raise ParameterError("/".join(given) or "--gain", "given" if given else None,
                             "exactly one of --gain, --gain-si, --gain-fraction")
    if args.gain is not None:
        return _args.domain("gain")("--gain", args.gain)
    if args.gain_si is not None:
        if not loop.plant.is_physical:
            raise ParameterError("--gain-si", args.gain_si, "used with the physical form")
        return loop.gain_from_si(v.positive("--gain-si", args.gain_si))
    f = v.positive("--gain-fraction", args.gain_fraction)
    if lim.max_gain is None:
        raise ParameterError("--gain-fraction", args.gain_fraction,
                             "used with a loop that has a max gain",
                             "this loop is stable for all gains")
    return f * lim.max_gain


def plant_mode_or_reason(loop: Loop, gain: float) -> tuple[PlantMode | None, str]:
    """The plant mode at ``gain``, or None and why it could not be followed."""
    from ..dynamics import plant_mode
    from ..errors import VibstabError

    try:
        return plant_mode(loop, gain), ""
    except VibstabError as exc:
        return None, str(exc)


def damping_dict(mode: PlantMode, loop: Loop) -> dict[str, Any]:
    """The ``damping`` object beside the margins: the plant mode at one gain.

    ``mode.to_dict()`` with the open-loop damping ratio, and in the physical form the
    settling time in seconds and the mode's frequency in Hz.
    """
    out = mode.to_dict()
    out["open_loop_damping_ratio"] = loop.plant.zeta
    if loop.plant.is_physical:
        fn = loop.plant.natural_frequency_hz
        out["settling_time_s"] = (mode.settling_time / fn
                                  if math.isfinite(mode.settling_time) else None)
        out["frequency_hz"] = mode.frequency * fn
    return out


def damping_text(mode: PlantMode, loop: Loop) -> str:
    """One line: the plant mode's closed-loop damping ratio and settling time."""
    ts = "never (not decaying)"
    if math.isfinite(mode.settling_time):
        ts = f"{mode.settling_time:.4g} periods"
        if loop.plant.is_physical:
            ts += f", {mode.settling_time / loop.plant.natural_frequency_hz:.4g} s"
    where = f"Omega {mode.frequency:.4g}"
    if loop.plant.is_physical:
        where = f"{mode.frequency * loop.plant.natural_frequency_hz:.4g} Hz"
    return (f"  closed-loop damping {mode.damping_ratio:.4g} (the plant mode, now at {where}; "
            f"open loop {loop.plant.zeta:.4g}), 2 % settling in {ts}")


def register(sub: Any) -> None:
    """Add the ``poles`` subcommand."""
    p = sub.add_parser(
        "poles",
        help="closed-loop poles at one gain (delays exact, count certified)",
        description=(
            "Closed-loop poles in p = s/omega_n, rightmost first, one per conjugate pair, "
            "with damping ratio and natural frequency. Rational loops: eigenvalues; with a "
            "delay: pseudospectral collocation refined by Newton, the number of unstable "
            "poles certified against the Nyquist encirclements. Same loop flags as "
            "vibstab limit."
        ),
    )
    _args.add_loop_arguments(p)
    add_gain_arguments(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def to_text(d: dict[str, Any], loop: Loop) -> str:
    """A readable table of the poles."""
    physical = loop.plant.is_physical
    rows = [
        f"loop        {loop.describe()}",
        f"gain        {d['gain']:.10g} ({loop.gain_unit})"
        + (f" = {d['gain_si']:.6g} {loop.si_unit}" if physical else ""),
        f"stable      {'yes' if d['stable'] else 'no'}",
        f"certified   {'yes' if d['certified'] else 'NO'} ({d['method']})",
    ]
    if d["neutral_abscissa"] is not None:
        rows.append(f"neutral     roots accumulate at Re p = {d['neutral_abscissa']:.6g}")
    if d["note"] and not d["certified"]:
        rows.append(f"note        {d['note']}")
    head = "    Re p             Im p             damping ratio  frequency"
    rows.append(head + ("    Re s (1/s)      f (Hz)" if physical else ""))
    for r in d["poles"][:20]:
        line = (f"    {r['real']:<16.9g} {r['imag']:<16.9g} {r['damping_ratio']:<14.6g} "
                f"{r['frequency']:<.9g}")
        if physical:
            line += f"    {r['real_per_s']:<15.6g} {r['frequency_hz']:.6g}"
        rows.append(line)
    if len(d["poles"]) > 20:
        rows.append(f"    ... {len(d['poles']) - 20} more (use --json)")
    return "\n".join(rows)


def run(args: argparse.Namespace) -> int:
    """Run ``vibstab poles``."""
    from ..dynamics import closed_loop_poles
    from .cmd_limit import loop_from_args

    loop = loop_from_args(args)
    lim = stability_limits(loop)
    gain = gain_from_args(args, loop, lim)
    d = closed_loop_poles(loop, gain, limits=lim).to_dict()
    if args.json:
        print(json.dumps(d, indent=2, allow_nan=False))
    else:
        print(to_text(d, loop))
    return 0
