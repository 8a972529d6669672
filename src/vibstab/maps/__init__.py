"""Stability maps: the exact engine over grids of parameters (NumPy, xarray, Dask).

:func:`stability_map` evaluates the exact limits of one :class:`ChainStructure`
over broadcast NumPy arrays; :func:`~vibstab.maps.dataset.map_dataset` sweeps a grid into an
:class:`xarray.Dataset` (optionally over Dask); plots live in
:mod:`vibstab.maps.plot` (imported on demand, it needs matplotlib).
"""

from __future__ import annotations

from ._chain import ChainStructure
from .engine import MapResult, stability_map

__all__ = ["ChainStructure", "MapResult", "stability_map"]
