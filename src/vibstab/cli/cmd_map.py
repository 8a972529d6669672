"""``vibstab map``: exact stability limits over a grid of configurations, to NetCDF."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from .. import _validate as v
from .._types import QUANTITIES
from ..errors import ParameterError
from . import _args


def register(sub: Any) -> None:
    """Add the ``map`` subcommand."""
    p = sub.add_parser(
        "map",
        help="exact max gain over a grid of zeta, alpha, beta, tau (NetCDF output)",
        description=(
            "Sweep the exact stability limits over a grid. SPEC is a value or "
            "START:STOP:NUM (NUM values, logarithmically spaced). All high-pass filters "
            "share --alpha, all low-pass filters share --lowpass."
        ),
    )
    p.add_argument("--feedback", required=True, metavar="{acceleration,velocity,displacement}")
    p.add_argument("--highpass", metavar="N", help="number of high-pass filters (default 1 "
                   "with --alpha, else 0)")
    p.add_argument("--alpha", metavar="SPEC", help="omega_n/omega_c of the high-pass filters")
    p.add_argument("--zeta", required=True, metavar="SPEC", help="damping ratio")
    p.add_argument("--delay", metavar="SPEC", help="normalised delay tau = T/T_n")
    p.add_argument("--lowpass", metavar="SPEC", help="beta = omega_lp/omega_n of the low-pass")
    p.add_argument("--lowpass-count", metavar="M", help="number of low-pass filters (default 1)")
    p.add_argument("--out", required=True, metavar="FILE.nc", help="NetCDF file to write")
    p.add_argument("--chunk", metavar="N", help="configurations per chunk (default 65536)")
    p.add_argument("--dask", metavar="ADDRESS|local", help="compute on a Dask cluster")
    p.add_argument("--plot", metavar="FILE.png", help="also draw the g_max map")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``vibstab map``."""
    import xarray  # noqa: F401  (imported before the clock starts)

    from ..maps.dataset import map_dataset, parse_spec, write_netcdf
    from ..maps.engine import DEFAULT_CHUNK

    feedback = v.choice("--feedback", args.feedback, QUANTITIES)
    zeta = parse_spec("--zeta", args.zeta)
    alpha = None if args.alpha is None else parse_spec("--alpha", args.alpha)
    n_hp = _args.count("--highpass", args.highpass)
    if n_hp is None:
        n_hp = 1 if alpha is not None else 0
    if n_hp > 0 and alpha is None:
        raise ParameterError("--alpha", None, "a SPEC", "--highpass N > 0 needs it")
    if n_hp == 0 and alpha is not None:
        raise ParameterError("--highpass", 0, "an integer >= 1 with --alpha")
    beta = None if args.lowpass is None else parse_spec("--lowpass", args.lowpass)
    n_lp = _args.count("--lowpass-count", args.lowpass_count)
    if n_lp is None:
        n_lp = 1 if beta is not None else 0
    if (n_lp > 0) != (beta is not None):
        raise ParameterError("--lowpass-count", n_lp, "used with --lowpass SPEC (>= 1)")
    tau = None if args.delay is None else parse_spec("--delay", args.delay)
    chunk = _args.count("--chunk", args.chunk) or DEFAULT_CHUNK
    if n_hp > 8 or n_lp > 8:
        raise ParameterError("--highpass/--lowpass-count", max(n_hp, n_lp), "at most 8")
    size = zeta.size
    for x in (alpha, beta, tau):
        size *= 1 if x is None else x.size
    print(f"vibstab map: {size} configurations", file=sys.stderr)
    start = time.perf_counter()
    client = None
    bar = None
    try:
        if args.dask is not None:
            from distributed import Client

            from ..maps.dataset import local_client

            client = (local_client() if args.dask == "local"
                      else Client(args.dask))  # type: ignore[no-untyped-call]
        if not args.no_progress:
            from tqdm import tqdm

            bar = tqdm(total=size, unit="cfg", file=sys.stderr, unit_scale=True)
        ds = map_dataset(
            feedback, zeta=zeta, highpass=n_hp, alpha=alpha, lowpass=n_lp, beta=beta, tau=tau,
            chunk=chunk, dask_client=client, progress=None if bar is None else bar.update,
        )
    finally:
        if bar is not None:
            bar.close()
        if client is not None:
            cluster = client.cluster
            client.close()
            if args.dask == "local" and cluster is not None:
                cluster.close()
    elapsed = time.perf_counter() - start
    engine = write_netcdf(ds, args.out)
    print(f"grid {dict(ds.sizes)} = {size} configurations in {elapsed:.3f} s "
          f"({1e6 * elapsed / size:.3g} us each); wrote {args.out} ({engine})")
    if args.plot:
        from ..maps.plot import plot_gain_map

        fig = plot_gain_map(ds).figure
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")
    return 0
