"""Grids of configurations as :class:`xarray.Dataset`, computed with NumPy or Dask.

Dimensions are named after the swept parameters (``alpha``, ``zeta``, ``tau``,
``beta``); a parameter given as one value is kept as a scalar coordinate. Every
high-pass filter shares ``alpha`` and every low-pass filter shares ``beta``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import __version__
from .._types import FloatArray, Quantity
from ..errors import MissingParameterError, ParameterError
from ._chain import ChainStructure
from .engine import DEFAULT_CHUNK, Backend, stability_map

DIM_ORDER = ("zeta", "alpha", "beta", "tau")
MAX_AXIS = 10**7
"""Most values of one swept parameter (the axis itself is held in memory)."""
VARIABLE_ATTRS: dict[str, dict[str, str]] = {
    "max_gain": {
        "long_name": "maximum stable normalised feedback gain",
        "comment": "inf where the closed loop is stable for all gains",
    },
    "critical_frequency": {
        "units": "Omega = omega/omega_n",
        "long_name": "normalised frequency of the instability at max_gain",
        "comment": "NaN where stable for all gains; inf where max_gain = 1/lim|L0| "
        "(acceleration feedback with a delay and no low-pass)",
    },
    "stable_for_all_gains": {"long_name": "closed loop stable for every gain > 0"},
}
"""Attributes of the data variables (``max_gain`` also gets ``units``)."""


def global_attrs(structure: ChainStructure, size: int, n_fallback: int) -> dict[str, Any]:
    """The attributes of a map file: the chain, its units, counts and the source.

    Parameters
    ----------
    structure : ChainStructure
        The chain the map sweeps (feedback, filter counts, delay).
    size : int
        Number of configurations in the map (the product of the axis lengths).
    n_fallback : int
        Number of configurations the vectorised engine handed to the scalar engine;
        -1 when unknown (a map computed on a dask cluster).
    """
    return {
        "feedback": structure.feedback,
        "gain_unit": structure.gain_unit,
        "chain": structure.describe(),
        "highpass": structure.highpass,
        "lowpass": structure.lowpass,
        "delay": int(structure.delay),
        "configurations": size,
        "scalar_fallbacks": n_fallback,
        "source": f"vibstab {__version__} exact vectorised engine (vibstab.maps)",
    }


def parse_spec(name: str, text: str, key: str | None = None) -> FloatArray:
    """Parse ``VALUE`` or ``START:STOP:NUM`` (``NUM`` values, logarithmically spaced).

    With ``key``, every value must also lie in ``vibstab._validate.DOMAINS[key]``.

    Parameters
    ----------
    name : str
        Name of the parameter in error messages (e.g. ``"--alpha"``).
    text : str
        ``VALUE`` (one number > 0) or ``START:STOP:NUM`` (positive finite ``START``
        and ``STOP``, integer ``NUM`` from 1 to 1e7).
    key : str, optional
        A key of the domain table (``"zeta"``, ``"alpha"``, ``"beta"``, ``"tau"``)
        whose range every value must lie in.

    Returns
    -------
    numpy.ndarray of float
        The values, ``NUM`` of them spaced as :func:`numpy.geomspace`.

    Raises
    ------
    ParameterError
        If the text is not one of those forms with finite positive numbers.

    Examples
    --------
    >>> parse_spec("--alpha", "1:100:3").tolist()
    [1.0, 10.0, 100.0]
    """
    allowed = (f"a number > 0 or START:STOP:NUM (positive START, STOP; integer NUM from 1 "
               f"to {MAX_AXIS:.0e})")
    parts = str(text).split(":")
    try:
        if len(parts) == 1:
            values = np.array([float(parts[0])])
        elif len(parts) == 3:
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
            if not 1 <= num <= MAX_AXIS or not (math.isfinite(start) and math.isfinite(stop)):
                raise ValueError
            if start <= 0.0 or stop <= 0.0:
                raise ValueError
            values = np.geomspace(start, stop, num)
        else:
            raise ValueError
    except (ValueError, OverflowError, MemoryError):
        raise ParameterError(name, text, allowed) from None
    if not np.all(np.isfinite(values) & (values > 0.0)):
        raise ParameterError(name, text, allowed)
    if key is not None:
        from .._validate import in_domain

        for x in (values[0], values[-1]):  # geomspace is monotone: the ends decide
            in_domain(key, float(x), name)
    return np.asarray(values, dtype=float)


def map_inputs(
    structure: ChainStructure,
    zeta: FloatArray,
    alpha: FloatArray | None,
    beta: FloatArray | None,
    tau: FloatArray | None,
) -> dict[str, FloatArray]:
    """The swept parameters of a map, as 1-D float arrays, checked against the chain.

    Parameters
    ----------
    structure : ChainStructure
        The chain the map is of.
    zeta : array_like of float
        Damping ratios.
    alpha, beta, tau : array_like of float or None
        Values of the high-pass ratio, the low-pass ratio and the normalised delay; each
        must be given exactly when the chain has that kind of block.

    Returns
    -------
    dict of str to numpy.ndarray
        ``zeta`` and whichever of ``alpha``, ``beta``, ``tau`` the chain needs.

    Raises
    ------
    vibstab.errors.ParameterError
        A value the chain needs is missing, or one it has no block for is given.
    """
    params: dict[str, FloatArray] = {"zeta": np.atleast_1d(np.asarray(zeta, dtype=float))}
    for name, value, needed in (
        ("alpha", alpha, structure.highpass > 0),
        ("beta", beta, structure.lowpass > 0),
        ("tau", tau, structure.delay),
    ):
        if needed and value is None:
            raise MissingParameterError(name, "the chain needs it")
        if not needed and value is not None:
            raise ParameterError(name, value, "absent: the chain has no such block")
        if value is not None:
            params[name] = np.atleast_1d(np.asarray(value, dtype=float))
    return params


def _compute(
    structure: ChainStructure, chunk: int, names: tuple[str, ...], backend: Backend | None
) -> Callable[..., Any]:
    """A NumPy function of broadcast parameter blocks, for ``xarray.apply_ufunc``."""

    def run(*blocks: FloatArray) -> tuple[FloatArray, FloatArray, np.ndarray]:
        values = dict(zip(names, blocks, strict=True))
        r = stability_map(
            structure,
            values["zeta"],
            [values["alpha"]] * structure.highpass if structure.highpass else [],
            [values["beta"]] * structure.lowpass if structure.lowpass else [],
            values.get("tau"),
            chunk=chunk,
            backend=backend,
        )
        return r.max_gain, r.critical_frequency, r.stable_for_all_gains

    return run


def map_dataset(
    feedback: Quantity,
    *,
    zeta: FloatArray,
    highpass: int = 0,
    alpha: FloatArray | None = None,
    lowpass: int = 0,
    beta: FloatArray | None = None,
    tau: FloatArray | None = None,
    chunk: int = DEFAULT_CHUNK,
    dask_client: Any | None = None,
    progress: Callable[[int], None] | None = None,
    backend: Backend | None = None,
) -> Any:
    """The exact stability limits over the grid of the given parameter values.

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        The fed-back quantity.
    zeta, alpha, beta, tau : array_like
        Values of each parameter (1-D); arrays of more than one value become
        dimensions. ``alpha`` is shared by the ``highpass`` filters, ``beta`` by
        the ``lowpass`` filters; ``tau`` adds a delay.
    highpass, lowpass : int
        Numbers of high-pass and low-pass filters.
    chunk : int
        Configurations per chunk (NumPy) or per Dask block.
    dask_client : distributed.Client, optional
        Compute on this client's cluster (``xarray.apply_ufunc`` with
        ``dask="parallelized"``); the NumPy engine runs in each block.
    progress : callable, optional
        NumPy path only: called with the number of configurations done per chunk.
    backend : {"auto", "numba", "numpy"}, optional
        See :func:`vibstab.maps.engine.backend`.

    Returns
    -------
    xarray.Dataset
        ``max_gain`` (normalised gain, ``inf`` where stable for all gains),
        ``critical_frequency`` (``Omega``; NaN where stable for all gains, ``inf``
        where the limit is ``lim |L0| = 1``), ``stable_for_all_gains``; attributes
        ``feedback``, ``gain_unit``, ``chain`` and the structure.

    Examples
    --------
    >>> ds = map_dataset("velocity", zeta=[0.05], highpass=2, alpha=[10.0, 100.0])
    >>> ds.max_gain.dims, ds.max_gain.shape
    (('alpha',), (2,))
    """
    import xarray as xr

    structure = ChainStructure(feedback, highpass, lowpass, tau is not None)
    params = map_inputs(structure, np.asarray(zeta), alpha, beta, tau)
    names = tuple(n for n in DIM_ORDER if n in params)
    coords: dict[str, Any] = {}
    arrays = []
    for n in names:
        v = params[n]
        if v.size > 1:
            coords[n] = (n, v)
            arrays.append(xr.DataArray(v, dims=(n,), coords={n: v}))
        else:
            coords[n] = float(v[0])
            arrays.append(xr.DataArray(float(v[0])))
    grid = xr.broadcast(*arrays)
    dims = grid[0].dims
    size = int(np.prod([grid[0].sizes[d] for d in dims])) if dims else 1
    fn = _compute(structure, chunk, names, backend)
    if dask_client is None:
        # 1-D axes shaped for NumPy broadcasting: the engine gathers each chunk from them
        data = []
        for n in names:
            v = params[n]
            shape = [1] * len(dims)
            if v.size > 1:
                shape[dims.index(n)] = v.size
                data.append(v.reshape(shape))
            else:
                data.append(np.full(shape, v[0]) if dims else np.asarray(v[0]))
        r = stability_map(
            structure,
            data[0],
            [data[names.index("alpha")]] * highpass if highpass else [],
            [data[names.index("beta")]] * lowpass if lowpass else [],
            data[names.index("tau")] if "tau" in names else None,
            chunk=chunk,
            progress=progress,
            backend=backend,
        )
        gmax, crit, stable = r.max_gain, r.critical_frequency, r.stable_for_all_gains
        out = [xr.DataArray(x, dims=dims) for x in (gmax, crit, stable)]
        n_fallback = r.n_fallback
    else:
        per_dim = max(1, round(chunk ** (1.0 / max(len(dims), 1))))
        chunks = {d: min(per_dim, grid[0].sizes[d]) for d in dims}
        dgrid = [g.chunk(chunks) if dims else g for g in grid]
        res = xr.apply_ufunc(
            fn,
            *dgrid,
            dask="parallelized",
            output_core_dims=[[], [], []],
            output_dtypes=[float, float, bool],
        )
        persisted = dask_client.persist(list(res))
        if progress is not None:
            from distributed import as_completed, futures_of

            blocks = futures_of(persisted[0])  # type: ignore[no-untyped-call]
            done = 0
            for k, _ in enumerate(as_completed(blocks), start=1):  # type: ignore[no-untyped-call]
                step = size * k // len(blocks) - done
                done += step
                progress(step)
        out = list(dask_client.compute(persisted, sync=True))
        n_fallback = -1
    ds = xr.Dataset(
        {
            "max_gain": out[0],
            "critical_frequency": out[1],
            "stable_for_all_gains": out[2],
        },
        coords=coords,
    )
    ds["max_gain"].attrs["units"] = structure.gain_unit
    for name, attrs in VARIABLE_ATTRS.items():
        ds[name].attrs.update(attrs)
    ds.attrs.update(global_attrs(structure, size, n_fallback))
    return ds


def local_client(n_workers: int | None = None, threads_per_worker: int = 1) -> Any:
    """A ``distributed.Client`` on a new local cluster (close both when done).

    Parameters
    ----------
    n_workers : int, optional
        Number of worker processes; by default dask's choice (one per core).
    threads_per_worker : int, default 1
        Threads in each worker; 1 suits the engine, which holds the GIL.
    """
    from distributed import Client, LocalCluster

    cluster = LocalCluster(  # type: ignore[no-untyped-call]
        n_workers=n_workers, threads_per_worker=threads_per_worker
    )
    return Client(cluster)  # type: ignore[no-untyped-call]


def netcdf_engine() -> str:
    """``"h5netcdf"`` (NetCDF4) when h5py is importable, else ``"scipy"`` (NetCDF3)."""
    try:
        import h5py  # type: ignore[import-not-found,unused-ignore]  # noqa: F401
    except ImportError:
        return "scipy"
    return "h5netcdf"


def write_netcdf(ds: Any, path: str) -> str:
    """Write ``ds`` to NetCDF at ``path``; returns the engine used.

    Booleans are stored as ``int8`` with ``flag_values``/``flag_meanings`` (NetCDF has
    no boolean type); xarray reads them back as 0/1.

    Parameters
    ----------
    ds : xarray.Dataset
        A map from :func:`map_dataset`; it is copied, not modified.
    path : str
        File to write (overwritten if it exists).

    Returns
    -------
    str
        The engine used: ``"h5netcdf"`` (NetCDF4) when h5py is importable, else
        ``"scipy"`` (NetCDF3).
    """
    engine = netcdf_engine()
    out = ds.copy()
    stable = out["stable_for_all_gains"]
    out["stable_for_all_gains"] = stable.astype(np.int8)
    out["stable_for_all_gains"].attrs.update(
        stable.attrs, flag_values=np.array([0, 1], dtype=np.int8), flag_meanings="false true"
    )
    out.to_netcdf(path, engine=engine)
    return engine
