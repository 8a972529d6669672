"""``vibstab fit``: fit a first- or second-order model to a measured frequency response."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from ..errors import ParameterError


def register(sub: Any) -> None:
    """Add the ``fit`` subcommand."""
    p = sub.add_parser(
        "fit",
        help="fit high-pass/low-pass/band-pass/delay models to a measured response (CSV)",
        description=(
            "Weighted least-squares fit of a model (a gain times components joined by '+': "
            "highpass, lowpass, highpass2, lowpass2, delay, bandpass) to a frequency "
            "response in a CSV file (frequency_hz and real, imag or magnitude_db, "
            "phase_deg). Prints the parameters in SI units with standard errors, and the "
            "fitted shape as rig-file [[chain]] entries."
        ),
    )
    p.add_argument("file", metavar="FILE.csv", help="measured frequency response")
    p.add_argument("--model", default="highpass+lowpass",
                   help="components joined by '+' (default: highpass+lowpass)")
    p.add_argument("--plot", metavar="FILE.png", help="write data, fit and residuals")
    p.add_argument("--noise", type=float, metavar="PCT",
                   help="the data's relative noise in percent rms (magnitude %%; phase "
                        "0.57 PCT degrees): a residual beyond it is flagged")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``vibstab fit``."""
    from ..rig.csvfile import read_response
    from ..rig.fit import fit_response, parse_model

    parse_model(args.model)
    resp = read_response(args.file)
    if args.noise is not None and not (args.noise > 0 and args.noise < float("inf")):
        raise ParameterError("--noise", args.noise, "a finite percentage > 0")
    fit = fit_response(resp, args.model,
                       noise=None if args.noise is None else args.noise / 100.0)
    if args.plot is not None:
        from ..rig.plots import fit_figure, save_figure

        try:
            save_figure(fit_figure(fit), Path(args.plot))
        except OSError as exc:
            raise ParameterError("--plot", args.plot, "a file that can be written",
                                 str(exc)) from None
    if args.json:
        out = fit.to_dict()
        out["synthetic"] = resp.is_synthetic
        out["plot"] = args.plot
        print(json.dumps(out, indent=2, allow_nan=False))
        return 0
    print(f"data          {resp.source}: {fit.n_points} points, {resp.frequency_hz[0]:g} to "
          f"{resp.frequency_hz[-1]:g} Hz{' (synthetic)' if resp.is_synthetic else ''}")
    print(f"model         gain x {fit.model}")
    for p in fit.parameters:
        print(f"  {p}")
    print(f"residual      rms relative {fit.residual_rms:.3g} ({fit.dof} degrees of freedom)"
          + ("" if fit.success else "; the optimiser did not converge"))
    for w in fit.warnings:
        print(f"warning       {w}")
    print("\nas rig-file chain entries:")
    print(fit.chain_toml())
    if args.plot is not None:
        print(f"\nwrote {args.plot}")
    return 0
