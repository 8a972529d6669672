"""``vibstab analyse``: what gain a rig can run, with what margin, and what it buys."""

from __future__ import annotations

import argparse
import json
from typing import Any

from .. import _validate as v
from .._results import json_value
from ..errors import ParameterError, UsageError
from . import _args


def register(sub: Any) -> None:
    """Add the ``analyse`` subcommand."""
    p = sub.add_parser(
        "analyse",
        help="analyse a rig file in SI units: limits, recommended gain, attenuation, figures",
        description=(
            "Analyse a rig described in a TOML rig file (default: the paper's Section 5 rig, "
            "shipped with vibstab): exact max gain in SI units and critical frequency in Hz, "
            "the gain for a required gain margin and the attenuation it gives, the best of "
            "the three feedback strategies with the same instruments, and the corner change "
            "that raises the limit most."
        ),
    )
    p.add_argument("rig", nargs="?", metavar="RIG.toml", help="rig file (default: Section 5 rig)")
    p.add_argument("--gain-margin-db", metavar="DB",
                   help="required gain margin in dB (default: the rig file's, else 6)")
    p.add_argument("--band-hz", metavar="LO,HI",
                   help="band of the attenuation figures in Hz (default: the rig file's, "
                        "else 0.01 to 100 times the natural frequency)")
    p.add_argument("--out", metavar="DIR",
                   help="write nyquist.png, mobility.png and bode.png into DIR")
    p.add_argument("--measured-open-loop", metavar="FILE.csv",
                   help="a measured open loop g L0 to compare with the model (Fig. 8)")
    p.add_argument("--measured-gain-si", metavar="G",
                   help="the feedback gain of that measurement in SI units (default: fitted)")
    p.add_argument("--outside", choices=("end", "trend", "peak"), default="end",
                   help="bound of a measured block beyond its data: its value at that "
                        "end (default), its last-decade trend, or its peak")
    p.add_argument("--strict", action="store_true",
                   help="use only the bounds stated in the rig file beyond the data")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``vibstab analyse``."""
    from ..rig.analysis import analyse, to_text
    from ..rig.csvfile import read_response
    from ..rig.rigfile import load_rig

    gm = _args.number("--gain-margin-db", args.gain_margin_db, _args.domain("gain_margin_db"))
    band: tuple[float, float] | None = None
    if args.band_hz is not None:
        vals = _args.number_list("--band-hz", args.band_hz, _args.domain("frequency_hz"))
        if len(vals) != 2 or not vals[0] < vals[1]:
            raise ParameterError("--band-hz", args.band_hz, "LO,HI in Hz with 0 < LO < HI")
        band = (vals[0], vals[1])
    g_meas = _args.number("--measured-gain-si", args.measured_gain_si, v.positive)
    if g_meas is not None and args.measured_open_loop is None:
        raise UsageError("--measured-gain-si must be used with --measured-open-loop")
    rig = load_rig(args.rig)
    a = analyse(rig, gm, band, outside=args.outside, strict=args.strict)
    comparison = None
    if args.measured_open_loop is not None:
        from ..rig.compare import compare_open_loop

        comparison = compare_open_loop(a.loop, read_response(args.measured_open_loop), g_meas)
    figures: list[str] = []
    if args.out is not None:
        from ..rig.plots import analysis_figures

        try:
            figures = [str(p) for p in analysis_figures(a, args.out, comparison)]
        except OSError as exc:
            raise ParameterError("--out", args.out, "a folder that can be written",
                                 str(exc)) from None
    if args.json:
        out = a.to_dict()
        out["figures"] = figures
        if comparison is not None:
            out["open_loop_comparison"] = {
                "source": comparison.source,
                "gain_si": comparison.gain_si,
                "gain_fitted": comparison.gain_fitted,
                "rms_relative_difference": comparison.rms_relative_difference,
                "measured_max_gain_si": comparison.measured_max_gain_si,
            }
        print(json.dumps(json_value(out), indent=2, allow_nan=False))
        return 0
    print(to_text(a))
    if comparison is not None:
        c = comparison
        how = "fitted" if c.gain_fitted else "given"
        print(f"\nmeasured open loop    {c.source}: gain {c.gain_si:.4g} {a.si_unit} ({how}), "
              f"rms relative difference from the model {c.rms_relative_difference:.3g}")
        if c.measured_max_gain_si is not None:
            print(f"measured max gain     {c.measured_max_gain_si:.4g} {a.si_unit} "
                  "(from the measured locus, within its range)")
    for f in figures:
        print(f"wrote {f}")
    return 0
