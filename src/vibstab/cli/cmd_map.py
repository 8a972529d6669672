"""``vibstab map``: exact stability limits over a grid of configurations, to NetCDF.

The map is computed block by block and streamed to the file
(:func:`vibstab.maps.stream.write_map`), so its size is bounded by the disk, not
the memory. Everything the user typed (specs, counts, output and plot paths, the
plot's dimensions) is checked before the computation starts.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Any

from .. import _validate as v
from .._types import QUANTITIES
from ..errors import MissingParameterError, ParameterError
from . import _args

NETCDF_SUFFIXES = (".nc", ".nc4")
PLOT_SUFFIXES = (".png", ".pdf", ".svg")
PLOT_MAX_POINTS = 1000
"""A plot samples at most this many values of each dimension (every k-th)."""


def register(sub: Any) -> None:
    """Add the ``map`` subcommand."""
    p = sub.add_parser(
        "map",
        help="exact max gain over a grid of zeta, alpha, beta, tau (NetCDF output)",
        description=(
            "Sweep the exact stability limits over a grid, streamed block by block to "
            "a NetCDF4 file. SPEC is a value or START:STOP:NUM (NUM values, "
            "logarithmically spaced). All high-pass filters share --alpha, all "
            "low-pass filters share --lowpass. Needs the [map] extra."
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
    p.add_argument("--out", required=True, metavar="FILE.nc", help="NetCDF4 file to write")
    p.add_argument("--chunk", metavar="N", help="configurations per block computed and "
                   "written at once (default 1048576; bounds the memory)")
    p.add_argument("--backend", choices=("auto", "numba", "numpy"), default=None,
                   help="compiled kernels or NumPy (default: $VIBSTAB_MAP_BACKEND, else auto)")
    p.add_argument("--dask", metavar="ADDRESS|local", help="compute on a Dask cluster")
    p.add_argument("--plot", metavar="FILE.png", help="also draw the g_max map (1 or 2 swept "
                   "parameters)")
    p.add_argument("--error-plot", metavar="FILE.png", help="also draw where the paper's "
                   "formula (Tables 1-3) holds within 1, 5 and 20 %%")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _check_path(flag: str, path: str, suffixes: tuple[str, ...]) -> None:
    """Refuse an output path with the wrong suffix or in a missing/read-only folder."""
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in suffixes:
        raise ParameterError(flag, path, "a file name ending in " + " or ".join(suffixes))
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ParameterError(flag, path, "a file in an existing folder",
                             f"no folder {os.path.dirname(path) or '.'}")
    if not os.access(folder, os.W_OK):
        raise ParameterError(flag, path, "a file in a folder you can write to")
    if os.path.isdir(path):
        raise ParameterError(flag, path, "a file name, not a folder")


def _swept(**specs: Any) -> list[str]:
    return [k for k, x in specs.items() if x is not None and x.size > 1]


def run(args: argparse.Namespace) -> int:
    """Run ``vibstab map``."""
    from ..maps.dataset import parse_spec

    feedback = v.choice("--feedback", args.feedback, QUANTITIES)
    zeta = parse_spec("--zeta", args.zeta, "zeta")
    alpha = None if args.alpha is None else parse_spec("--alpha", args.alpha, "alpha")
    n_hp = _args.count("--highpass", args.highpass)
    if n_hp is None:
        n_hp = 1 if alpha is not None else 0
    if n_hp > 0 and alpha is None:
        raise MissingParameterError("--alpha", "a SPEC: --highpass N > 0 needs it")
    if n_hp == 0 and alpha is not None:
        raise ParameterError("--highpass", 0, "an integer >= 1 with --alpha")
    beta = None if args.lowpass is None else parse_spec("--lowpass", args.lowpass, "beta")
    n_lp = _args.count("--lowpass-count", args.lowpass_count)
    if n_lp is None:
        n_lp = 1 if beta is not None else 0
    if (n_lp > 0) != (beta is not None):
        raise ParameterError("--lowpass-count", n_lp, "used with --lowpass SPEC (>= 1)")
    tau = None if args.delay is None else parse_spec("--delay", args.delay, "tau")
    if n_hp > 8 or n_lp > 8:
        raise ParameterError("--highpass/--lowpass-count", max(n_hp, n_lp), "at most 8")
    block = _args.count("--chunk", args.chunk)
    if block == 0:
        raise ParameterError("--chunk", args.chunk, "an integer >= 1")
    _check_path("--out", args.out, NETCDF_SUFFIXES)
    swept = _swept(zeta=zeta, alpha=alpha, beta=beta, tau=tau)
    for flag, path in (("--plot", args.plot), ("--error-plot", args.error_plot)):
        if path is None:
            continue
        _check_path(flag, path, PLOT_SUFFIXES)
        if not 1 <= len(swept) <= 2:
            raise ParameterError(flag, path, "used with 1 or 2 swept parameters",
                                 f"this map sweeps {len(swept)}: {', '.join(swept) or 'none'}")
    if args.error_plot is not None and not _has_paper_formula(n_hp, n_lp, tau is not None):
        raise ParameterError("--error-plot", args.error_plot, "used with a chain the paper's "
                             "tables cover", "high-pass filters only (Tables 1-2) or a delay "
                             "only (Table 3)")
    import h5netcdf  # noqa: F401  (the [map] extra: fail before any work if absent)

    from ..maps.stream import DEFAULT_BLOCK, write_map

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
        info = write_map(
            args.out, feedback, zeta=zeta, highpass=n_hp, alpha=alpha, lowpass=n_lp, beta=beta,
            tau=tau, block=block or DEFAULT_BLOCK, backend=args.backend, dask_client=client,
            progress=None if bar is None else bar.update,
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
    print(f"grid {info['sizes']} = {size} configurations in {elapsed:.3f} s "
          f"({1e6 * elapsed / size:.3g} us each); wrote {args.out} (h5netcdf)")
    if args.plot or args.error_plot:
        _plots(args.out, args.plot, args.error_plot)
    return 0


def _has_paper_formula(n_hp: int, n_lp: int, delay: bool) -> bool:
    """Whether Tables 1-2 (high-pass only) or Table 3 (delay only) give this chain a formula."""
    if n_lp:
        return False
    return (n_hp == 0) if delay else (n_hp > 0)


def _plots(path: str, plot: str | None, error_plot: str | None) -> None:
    """Draw the requested figures from the file just written (sampled if very large)."""
    import xarray as xr

    from ..maps.plot import plot_approximation_error, plot_gain_map

    with xr.open_dataset(path) as ds:
        step = {d: -(-n // PLOT_MAX_POINTS) for d, n in ds.sizes.items() if n > PLOT_MAX_POINTS}
        sub = ds.isel({d: slice(None, None, k) for d, k in step.items()}).load()
    sub["stable_for_all_gains"] = sub["stable_for_all_gains"].astype(bool)
    for out, draw in ((plot, plot_gain_map), (error_plot, plot_approximation_error)):
        if out is None:
            continue
        fig = draw(sub).figure
        fig.savefig(out, dpi=200, bbox_inches="tight")
        print(f"wrote {out}")
