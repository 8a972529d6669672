"""Maps larger than memory: computed block by block and streamed to a NetCDF4 file.

:func:`write_map` writes the file that :func:`vibstab.maps.dataset.map_dataset`
followed by :func:`~vibstab.maps.dataset.write_netcdf` writes (same dimensions,
coordinates, variables and attributes; ``xarray.open_dataset`` reads both alike),
but never holds the grid: the grid is cut into blocks of at most ``block``
configurations along its leading dimensions, and each block is computed (with
NumPy or the compiled kernels, or on a Dask cluster) and written to its hyperslab
before the next. The resident memory is therefore bounded by a few blocks
(about 100 bytes per configuration of a block), whatever the size of the map.

It uses h5netcdf (the ``[map]`` extra) and imports neither xarray nor pandas.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from .._types import FloatArray, Quantity
from ._chain import ChainStructure
from .dataset import DIM_ORDER, VARIABLE_ATTRS, global_attrs, map_inputs
from .engine import Backend, stability_map

DEFAULT_BLOCK = 1 << 20
"""Configurations per block written at once (about 100 MB of working memory)."""

Block = tuple[slice, ...]


def blocks(shape: tuple[int, ...], size: int) -> Iterator[Block]:
    """Hyperslabs covering ``shape`` in C order, each of at most ``size`` elements.

    Trailing dimensions are taken whole while they fit; the next one is cut into
    ranges; leading ones are stepped one index at a time (a block always holds at
    least one run of the last dimension).

    Examples
    --------
    >>> [tuple((s.start, s.stop) for s in b) for b in blocks((3, 4), 8)]
    [((0, 2), (0, 4)), ((2, 3), (0, 4))]
    """
    nd = len(shape)
    k = nd
    trailing = 1
    while k > 0 and trailing * shape[k - 1] <= size:
        trailing *= shape[k - 1]
        k -= 1
    if k == 0:
        yield tuple(slice(0, n) for n in shape)
        return
    step = max(1, size // trailing)
    whole = tuple(slice(0, n) for n in shape[k:])
    for idx in np.ndindex(*shape[: k - 1]):
        lead = tuple(slice(i, i + 1) for i in idx)
        for s in range(0, shape[k - 1], step):
            yield (*lead, slice(s, min(s + step, shape[k - 1])), *whole)


def _block_params(
    axes: dict[str, FloatArray], dims: tuple[str, ...], names: tuple[str, ...], b: Block
) -> dict[str, FloatArray]:
    """Every parameter of block ``b`` as a flat C-ordered array."""
    shape = tuple(s.stop - s.start for s in b)
    out = {}
    for n in names:
        v = axes[n]
        if n in dims:
            d = dims.index(n)
            view = v[b[d]].reshape([-1 if i == d else 1 for i in range(len(dims))])
            out[n] = np.ascontiguousarray(np.broadcast_to(view, shape)).reshape(-1)
        else:
            out[n] = np.full(math.prod(shape), v[0])
    return out


def compute_block(
    structure: ChainStructure,
    params: dict[str, FloatArray],
    backend: Backend | None = None,
) -> tuple[FloatArray, FloatArray, np.ndarray, int]:
    """``(max_gain, critical_frequency, stable_for_all_gains, n_fallback)`` of one block."""
    r = stability_map(
        structure,
        params["zeta"],
        [params["alpha"]] * structure.highpass if structure.highpass else [],
        [params["beta"]] * structure.lowpass if structure.lowpass else [],
        params.get("tau"),
        chunk=None,  # the engine's default: cache-sized on NumPy, large when compiled
        backend=backend,
    )
    return r.max_gain, r.critical_frequency, r.stable_for_all_gains, r.n_fallback


def _remote_block(
    structure: ChainStructure,
    axes: dict[str, FloatArray],
    dims: tuple[str, ...],
    names: tuple[str, ...],
    backend: Backend | None,
    b: Block,
) -> tuple[Block, FloatArray, FloatArray, np.ndarray, int]:
    """One block on a worker: only the 1-D axes travel, the block is built there."""
    return (b, *compute_block(structure, _block_params(axes, dims, names, b), backend))


def write_map(
    path: str,
    feedback: Quantity,
    *,
    zeta: FloatArray,
    highpass: int = 0,
    alpha: FloatArray | None = None,
    lowpass: int = 0,
    beta: FloatArray | None = None,
    tau: FloatArray | None = None,
    block: int = DEFAULT_BLOCK,
    backend: Backend | None = None,
    dask_client: Any | None = None,
    progress: Callable[[int], None] | None = None,
) -> dict[str, Any]:
    """Compute the map over the grid of the given values and stream it to ``path``.

    Parameters
    ----------
    path : str
        The NetCDF4 file to write (replaced if it exists).
    feedback, zeta, highpass, alpha, lowpass, beta, tau
        As in :func:`vibstab.maps.dataset.map_dataset`.
    block : int
        Configurations per block (bounds the memory).
    backend : {"auto", "numba", "numpy"}, optional
        See :func:`vibstab.maps.engine.backend`; ``auto`` decides on the whole map.
    dask_client : distributed.Client, optional
        Compute the blocks on this client's cluster; at most two blocks per worker
        are in flight, and each is written as it arrives.
    progress : callable, optional
        Called with the number of configurations of each block written.

    Returns
    -------
    dict
        ``sizes`` (dimension sizes), ``configurations``, ``scalar_fallbacks`` and
        ``blocks``.

    Examples
    --------
    >>> import os, tempfile, xarray as xr
    >>> f = os.path.join(tempfile.mkdtemp(), "m.nc")
    >>> info = write_map(f, "velocity", zeta=[0.01, 0.1], highpass=2, alpha=[3.0, 30.0, 300.0],
    ...                  block=4)
    >>> info["sizes"], info["blocks"]
    ({'zeta': 2, 'alpha': 3}, 2)
    >>> with xr.open_dataset(f) as ds:
    ...     ds.max_gain.dims
    ('zeta', 'alpha')
    """
    import h5netcdf

    from .engine import backend as pick_backend

    structure = ChainStructure(feedback, highpass, lowpass, tau is not None)
    params = map_inputs(structure, np.asarray(zeta), alpha, beta, tau)
    names = tuple(n for n in DIM_ORDER if n in params)
    dims = tuple(n for n in names if params[n].size > 1)
    shape = tuple(params[n].size for n in dims)
    size = math.prod(shape)
    chosen = pick_backend(backend, size, structure.delay)
    fallbacks = 0
    count = 0
    with h5netcdf.File(path, "w") as f:
        f.dimensions = {d: params[d].size for d in dims}
        for n in names:
            v = f.create_variable(n, (n,) if n in dims else (), float)
            v[...] = params[n] if n in dims else params[n][0]
        scalars = " ".join(n for n in names if n not in dims)
        out = {}
        for name, dtype in (("max_gain", float), ("critical_frequency", float),
                            ("stable_for_all_gains", np.int8)):
            var = f.create_variable(name, dims, dtype)
            if name == "max_gain":
                var.attrs["units"] = structure.gain_unit
            var.attrs.update(VARIABLE_ATTRS[name])
            if dtype is np.int8:
                var.attrs["flag_values"] = np.array([0, 1], dtype=np.int8)
                var.attrs["flag_meanings"] = "false true"
            if scalars:
                var.attrs["coordinates"] = scalars
            out[name] = var

        def write(b: Block, g: FloatArray, w: FloatArray, st: np.ndarray) -> int:
            bshape = tuple(s.stop - s.start for s in b)
            out["max_gain"][b] = g.reshape(bshape)
            out["critical_frequency"][b] = w.reshape(bshape)
            out["stable_for_all_gains"][b] = st.reshape(bshape).astype(np.int8)
            if progress is not None:
                progress(g.size)
            return g.size

        if dask_client is None:
            for b in blocks(shape, block):
                g, w, st, nf = compute_block(structure, _block_params(params, dims, names, b),
                                             chosen)  # type: ignore[arg-type]
                fallbacks += nf
                write(b, g, w, st)
                count += 1
        else:
            fallbacks, count = _stream_dask(dask_client, structure, params, dims, names, shape,
                                            block, chosen, write)
        f.attrs.update(global_attrs(structure, size, fallbacks))
    return {"sizes": dict(zip(dims, shape, strict=True)), "configurations": size,
            "scalar_fallbacks": fallbacks, "blocks": count}


def _stream_dask(
    client: Any,
    structure: ChainStructure,
    params: dict[str, FloatArray],
    dims: tuple[str, ...],
    names: tuple[str, ...],
    shape: tuple[int, ...],
    block: int,
    chosen: str,
    write: Callable[[Block, FloatArray, FloatArray, np.ndarray], int],
) -> tuple[int, int]:
    """Blocks computed on the cluster, at most two per worker in flight, written on arrival."""
    from distributed import as_completed

    workers = max(1, len(client.scheduler_info().get("workers", {})))
    todo = blocks(shape, block)
    queue = as_completed()  # type: ignore[no-untyped-call]
    fallbacks = 0
    count = 0

    def submit() -> bool:
        b = next(todo, None)
        if b is None:
            return False
        fut = client.submit(_remote_block, structure, params, dims, names, chosen, b, pure=False)
        queue.add(fut)  # type: ignore[no-untyped-call]
        return True

    for _ in range(2 * workers):
        if not submit():
            break
    for fut in queue:
        b, g, w, st, nf = fut.result()
        fut.release()
        fallbacks += nf
        write(b, g, w, st)
        count += 1
        submit()
    return fallbacks, count
