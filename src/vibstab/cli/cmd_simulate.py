"""``vibstab simulate``: the time response of one loop at one gain."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from .. import _validate as v
from ..errors import ParameterError
from ..limits import stability_limits
from . import _args
from .cmd_poles import add_gain_arguments, gain_from_args


def register(sub: Any) -> None:
    """Add the ``simulate`` subcommand."""
    p = sub.add_parser(
        "simulate",
        help="time response (impulse, step, initial displacement, noise) at one gain",
        description=(
            "Displacement, velocity, acceleration and control force against time: exact "
            "discretisation for rational loops, the method of steps with the delay exact "
            "otherwise. Time in natural periods (seconds in the physical form). Same loop "
            "flags as vibstab limit."
        ),
    )
    _args.add_loop_arguments(p)
    add_gain_arguments(p)
    p.add_argument("--input", default="impulse", metavar="{impulse,step,initial,noise}",
                   help="excitation (default impulse)")
    p.add_argument("--duration", metavar="D",
                   help="length in natural periods (seconds in the physical form); default "
                        "50 periods")
    p.add_argument("--amplitude", metavar="A", help="input size (SI: N s, N, m, N rms)")
    p.add_argument("--seed", metavar="N", help="noise seed (default 0)")
    p.add_argument("--samples-per-period", metavar="S",
                   help="samples per period of the fastest mode in view (default 50)")
    p.add_argument("--out", metavar="FILE", help="write FILE.csv, FILE.nc or FILE.png")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _write(sim: Any, path: str) -> None:
    out = Path(path)
    suffix = out.suffix.lower()
    if suffix not in (".csv", ".nc", ".png"):
        raise ParameterError("--out", path, "a file name ending in .csv, .nc or .png")
    d = sim.to_dict()
    tkey = "time_s" if "time_s" in d else "time"
    keys = [tkey, "displacement", "velocity", "acceleration", "control_force"]
    if suffix == ".png":
        fig = sim.plot()
        fig.savefig(out, dpi=120)
        return
    if suffix == ".csv":
        import numpy as np

        data = np.column_stack([np.asarray(d[k], dtype=float) for k in keys])
        np.savetxt(out, data, delimiter=",", header=",".join(keys), comments="")
        return
    try:
        import xarray as xr
    except ImportError:  # pragma: no cover - optional dependency
        raise ParameterError("--out", path, "a .csv or .png file",
                             "NetCDF output needs xarray: pip install vibstab[map]") from None
    ds = xr.Dataset({k: ((tkey,), d[k]) for k in keys[1:]}, coords={tkey: d[tkey]},
                    attrs={"gain": d["gain"], "input": d["input"], "method": d["method"]})
    ds.to_netcdf(out)


def run(args: argparse.Namespace) -> int:
    """Run ``vibstab simulate``."""
    from ..dynamics import simulate
    from .cmd_limit import loop_from_args

    loop = loop_from_args(args)
    kind = v.choice("--input", args.input, ("impulse", "step", "initial", "noise"))
    lim = stability_limits(loop)
    gain = gain_from_args(args, loop, lim)
    duration = _args.number("--duration", args.duration, v.positive)
    kw: dict[str, Any] = {"input": kind}
    if duration is not None:
        kw["duration_s" if loop.plant.is_physical else "duration"] = duration
    amp = _args.number("--amplitude", args.amplitude, v.positive)
    if amp is not None:
        kw["amplitude"] = amp
    spp = _args.number("--samples-per-period", args.samples_per_period, v.positive)
    if spp is not None:
        kw["samples_per_period"] = spp
    seed = _args.count("--seed", args.seed)
    if seed is not None:
        kw["seed"] = seed
    try:
        sim = simulate(loop, gain, **kw)
    except ParameterError as exc:
        if exc.name in ("duration", "duration_s"):
            given = args.duration if args.duration is not None else exc.value
            raise ParameterError("--duration", given, exc.allowed, exc.reason) from None
        raise
    if args.out is not None:
        _write(sim, args.out)
    if args.json:
        print(json.dumps(sim.to_dict(), allow_nan=False))
    elif args.out is None:
        d = sim.to_dict()
        tkey = "time_s" if "time_s" in d else "time"
        print(f"loop      {loop.describe()}")
        print(f"gain      {gain:.10g} ({loop.gain_unit}), input {kind}, {sim.method}")
        print(f"samples   {len(d[tkey])} over {d[tkey][-1]:.6g} "
              f"{'s' if tkey == 'time_s' else 'natural periods'}")
        print(f"peak |x|  {max(abs(x) for x in d['displacement'] if x is not None):.6g}")
        print("use --json or --out FILE.csv|.nc|.png for the time series")
    else:
        print(f"wrote {args.out}")
    return 0
