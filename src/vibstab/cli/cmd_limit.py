"""``vibstab limit``: the exact stability limits of one loop."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from .. import _validate as v
from .._types import QUANTITIES
from ..errors import MissingParameterError, ParameterError, UsageError
from ..limits import StabilityLimits, stability_limits
from ..loop import Loop, make_loop, make_physical_loop
from ..margins import Margins, margins
from . import _args


def register(sub: Any) -> None:
    """Add the ``limit`` subcommand."""
    p = sub.add_parser(
        "limit",
        help="exact max gain, critical frequency and stable gain intervals of one loop",
        description=(
            "Exact stability limits of direct feedback around an SDOF plant with real "
            "instrumentation. Non-dimensional form: --zeta with --alpha/--lowpass/--delay; "
            "physical form: --mass, --stiffness, --damping with --highpass-hz/--lowpass-hz/"
            "--delay-s."
        ),
    )
    _args.add_loop_arguments(p)
    p.add_argument("--gain", metavar="G",
                   help="also report gain, phase and delay margins at this normalised gain")
    p.add_argument("--gain-si", metavar="G_SI",
                   help="the same at a gain in SI units (kg, N s/m or N/m; physical form)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def loop_from_args(args: argparse.Namespace) -> Loop:
    """Build the loop that the arguments describe, validating every value."""
    feedback = v.choice("--feedback", args.feedback, QUANTITIES)
    physical = [args.mass, args.stiffness, args.damping]
    nondim = [args.zeta, args.alpha, args.highpass, args.lowpass, args.delay]
    if any(x is not None for x in physical):
        given = [f for f, x in zip(("--zeta", "--alpha", "--highpass", "--lowpass", "--delay"),
                                   nondim, strict=True) if x is not None]
        if given:
            raise UsageError(
                f"{', '.join(given)} must be left out with --mass, --stiffness and --damping "
                "(the physical form takes --highpass-hz, --lowpass-hz and --delay-s)")
        for name, x in zip(("--mass", "--stiffness", "--damping"), physical, strict=True):
            if x is None:
                raise MissingParameterError(
                    name, "the physical form needs --mass, --stiffness and --damping")
        si = (
            _args.domain("mass_kg")("--mass", args.mass),
            _args.domain("stiffness_n_per_m")("--stiffness", args.stiffness),
            _args.domain("damping_ns_per_m")("--damping", args.damping),
        )
        hp = _args.number_list("--highpass-hz", args.highpass_hz, _args.domain("corner_hz"))
        lp = _args.number_list("--lowpass-hz", args.lowpass_hz, _args.domain("corner_hz"))
        t = _args.number("--delay-s", args.delay_s, _args.domain("delay_s")) or 0.0
        try:
            return make_physical_loop(feedback, *si, highpass_hz=hp, lowpass_hz=lp, delay_s=t)
        except ParameterError as exc:  # a derived quantity: name the flags as typed
            raise _as_flags(exc) from None
    given_si = [f for f, x in zip(("--highpass-hz", "--lowpass-hz", "--delay-s"),
                                  (args.highpass_hz, args.lowpass_hz, args.delay_s), strict=True)
                if x is not None]
    if given_si:
        raise UsageError(f"{', '.join(given_si)} must be used with --mass, --stiffness and "
                         "--damping (the non-dimensional form takes --alpha, --lowpass and "
                         "--delay)")
    if args.zeta is None:
        raise MissingParameterError("--zeta", "give --zeta, or --mass, --stiffness and --damping")
    zeta = _args.domain("zeta")("--zeta", args.zeta)
    n = _args.count("--highpass", args.highpass, "filter_count")
    alphas = _args.number_list("--alpha", args.alpha, _args.domain("alpha"))
    if n is not None:
        if n > 0 and len(alphas) != 1:
            raise ParameterError("--alpha", args.alpha, "one number with --highpass N")
        alphas = alphas * n
    return make_loop(
        feedback,
        zeta,
        alphas=alphas,
        lowpass=_args.number_list("--lowpass", args.lowpass, _args.domain("beta")),
        delay=_args.number("--delay", args.delay, _args.domain("tau")) or 0.0,
    )


_FLAGS = {"highpass_hz": "--highpass-hz", "lowpass_hz": "--lowpass-hz", "delay_s": "--delay-s",
          "mass_kg, stiffness_n_per_m, damping_ns_per_m": "--mass, --stiffness, --damping"}


def _as_flags(exc: ParameterError) -> ParameterError:
    """``exc`` with the library's parameter name replaced by the flag the user typed."""
    base, _, index = exc.name.partition("[")
    flag = _FLAGS.get(base)
    if flag is None:
        return exc
    name = f"{flag} value {int(index.rstrip(']')) + 1}" if index else flag
    return ParameterError(name, exc.value, exc.allowed, exc.reason)


def _fmt(x: float | None, unit: str = "") -> str:
    if x is None:
        return "none"
    if math.isinf(x):
        return "infinity"
    return f"{x:.10g}{(' ' + unit) if unit else ''}"


def _rel(exact: float | None, approx: float | None) -> str:
    if exact is None or approx is None or exact == 0 or not math.isfinite(exact):
        return ""
    return f"  (paper {approx:.6g}, {100.0 * (approx - exact) / exact:+.3g} %)"


def to_text(lim: StabilityLimits, loop: Loop) -> str:
    """A short readable table of the limits."""
    approx = lim.approximation
    a_gain = getattr(approx, "max_gain", None)
    a_freq = getattr(approx, "critical_frequency", None)
    rows = [
        f"loop                  {loop.describe()}",
        f"gain unit             {lim.gain_unit}",
        f"stable for all gains  {'yes' if lim.stable_for_all_gains else 'no'}",
        f"max gain              {_fmt(lim.max_gain)}{_rel(lim.max_gain, a_gain)}",
        f"critical frequency    {_fmt(lim.critical_frequency)} (Omega)"
        f"{_rel(lim.critical_frequency, a_freq)}",
    ]
    if loop.plant.is_physical:
        rows.append(f"max gain (SI)         {_fmt(lim.max_gain_si, loop.si_unit)}")
        rows.append(f"critical frequency    {_fmt(lim.critical_frequency_hz, 'Hz')}")
    ivs = ", ".join(f"({lo:.6g}, {_fmt(hi)})" for lo, hi in lim.stable_gain_intervals) or "none"
    rows.append(f"stable gain intervals {ivs}")
    if approx is not None:
        rows.append(f"paper's formula       {getattr(approx, 'source', '')}: "
                    f"{getattr(approx, 'assumptions', '')}")
    rows.append(f"method                {lim.method}, estimated relative error {lim.accuracy:.1e}")
    if lim.crossings:
        rows.append("crossings of the negative real axis:")
        rows.append("    Omega            Re L0             direction  gain")
        for c in lim.crossings[:12]:
            rows.append(f"    {c.frequency:<16.10g} {c.real:<17.10g} {c.direction:+d}         "
                        f"{c.gain:.10g}")
        if len(lim.crossings) > 12:
            rows.append(f"    ... {len(lim.crossings) - 12} more (use --json)")
    return "\n".join(rows)


def _margins_from_args(
    args: argparse.Namespace, loop: Loop, lim: StabilityLimits
) -> Margins | None:
    if args.gain is not None and args.gain_si is not None:
        raise UsageError("--gain-si must be left out when --gain is given (give one of them)")
    if args.gain_si is not None:
        if not loop.plant.is_physical:
            raise UsageError("--gain-si must be used with --mass, --stiffness and --damping; "
                             "use --gain for a normalised gain")
        g_si = v.positive("--gain-si", args.gain_si)
        d = v.DOMAINS["gain"]
        if not d.contains(loop.gain_from_si(g_si)):
            lo, hi = loop.gain_to_si(d.low), loop.gain_to_si(d.high)
            raise ParameterError("--gain-si", args.gain_si,
                                 f"a gain in [{lo:.6g}, {hi:.6g}] {loop.si_unit}")
        return margins(loop, loop.gain_from_si(g_si), lim)
    if args.gain is not None:
        return margins(loop, _args.domain("gain")("--gain", args.gain), lim)
    return None


def margins_text(m: Margins, loop: Loop | None = None) -> str:
    """Readable lines for the margins at one gain; in SI units too for a physical ``loop``."""
    gm = "unbounded"
    if m.gain_margin is not None and m.gain_margin_db is not None:
        gm = f"{m.gain_margin:.6g} ({m.gain_margin_db:.3g} dB)"
    rows = [
        f"at gain {m.gain:.6g}:      {'stable' if m.stable else 'UNSTABLE'}",
        f"  gain margin         {gm}",
    ]
    if m.lower_gain_margin is not None:
        rows.append(f"  lower gain margin   {m.lower_gain_margin:.6g}")
    hint = ""
    if m.phase_margin_deg is not None and m.phase_margin_deg < 0 and m.stable:
        hint = " (negative: that much extra phase lead destabilises)"
    rows.append(f"  phase margin        {_fmt(m.phase_margin_deg, 'deg')} at Omega "
                f"{_fmt(m.crossover_frequency)}{hint}")
    rows.append(f"  delay margin        {_fmt(m.delay_margin)} (tau)")
    if loop is not None and loop.plant.is_physical:
        fn = loop.plant.natural_frequency_hz
        w = m.crossover_frequency
        rows.insert(1, f"  gain (SI)           {_fmt(loop.gain_to_si(m.gain), loop.si_unit)}")
        rows.append(f"  crossover (SI)      {_fmt(None if w is None else w * fn, 'Hz')}")
        rows.append(f"  delay margin (SI)   "
                    f"{_fmt(None if m.delay_margin is None else m.delay_margin / fn, 's')}")
    return "\n".join(rows)


def run(args: argparse.Namespace) -> int:
    """Run ``vibstab limit``."""
    loop = loop_from_args(args)
    lim = stability_limits(loop)
    marg = _margins_from_args(args, loop, lim)
    from .cmd_poles import damping_dict, damping_text, plant_mode_or_reason

    # what the gain buys: the plant mode's damping (issue 9)
    mode, why = plant_mode_or_reason(loop, marg.gain) if marg is not None else (None, "")
    if args.json:
        out = lim.to_dict()
        if marg is not None:
            out["margins"] = marg.to_dict()
            out["damping"] = None if mode is None else damping_dict(mode, loop)
        print(json.dumps(out, indent=2))
    else:
        print(to_text(lim, loop))
        if marg is not None:
            print(margins_text(marg, loop))
            print(damping_text(mode, loop) if mode is not None
                  else f"  closed-loop damping not assessed: {why}")
    return 0
