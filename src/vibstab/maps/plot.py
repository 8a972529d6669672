"""Plots of stability maps (matplotlib is imported when a function is called).

* :func:`plot_gain_map`: filled contours of ``g_max`` with a logarithmic colour scale
  over two swept parameters (alpha-zeta, zeta-tau, ...).
* :func:`plot_approximation_error`: where the paper's closed forms (Tables 1 to 3)
  hold within 1 %, 5 % and 20 % of the exact map.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._types import FloatArray

ERROR_LEVELS = (0.01, 0.05, 0.2)
BAND_COLOURS = ("#1a9850", "#91cf60", "#fee08b", "#f46d43")
"""Within 1 %, 5 %, 20 %, and beyond."""


def _swept(ds: Any) -> list[str]:
    return [d for d in ds.max_gain.dims if ds.sizes[d] > 1]


def _plane(ds: Any, x: str | None, y: str | None) -> tuple[str, str]:
    dims = _swept(ds)
    if x is None or y is None:
        if len(dims) != 2:
            raise ValueError(f"pick x and y: the map has swept dimensions {dims}")
        pref = [d for d in ("alpha", "tau", "beta", "zeta") if d in dims]
        x, y = (pref[0], pref[1]) if x is None and y is None else (x or dims[0], y or dims[1])
    return x, y


def _select(ds: Any, x: str, y: str | None = None) -> Any:
    extra = {d: 0 for d in ds.dims if d not in (x, y)}
    return ds.isel(extra) if extra else ds


def _axes(ax: Any) -> Any:
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(6.4, 4.8), layout="constrained")
    return ax


def log_ticks(lo: float, hi: float, n: int = 5) -> list[float]:
    """Colour-bar ticks from ``lo`` to ``hi`` on a log scale, both ends included.

    Decades when the range spans at least two, otherwise ``n`` log-spaced values
    rounded to three significant digits (so a narrow range still shows both ends).

    Parameters
    ----------
    lo, hi : float
        The ends of the colour range, ``0 < lo <= hi``.
    n : int, default 5
        Number of ticks when the range spans less than two decades (>= 2).

    Examples
    --------
    >>> log_ticks(1000.0, 1200.0, 3)
    [1000.0, 1100.0, 1200.0]
    >>> log_ticks(0.05, 30.0)
    [0.05, 1.0, 10.0, 30.0]
    """
    if hi / lo >= 100.0:
        first, last = math.ceil(math.log10(lo)), math.floor(math.log10(hi))
        decades = [10.0**k for k in range(first, last + 1)]
        inner = [t for t in decades if lo * 2.5 < t < hi / 2.5]  # no label crowds an end
        return [lo, *inner, hi]
    out = []
    for t in np.geomspace(lo, hi, n):
        r = float(f"{t:.3g}")
        out.append(min(max(r, lo), hi))
    out[0], out[-1] = lo, hi
    return sorted(set(out))


def _tick_label(t: float) -> str:
    return f"{t:.4g}"


def plot_gain_map(ds: Any, x: str | None = None, y: str | None = None, ax: Any = None) -> Any:
    """Filled contours of ``max_gain`` over the ``x``-``y`` plane (log axes, log colour).

    A map with one swept parameter is drawn as a curve of ``max_gain`` against it.

    Parameters
    ----------
    ds : xarray.Dataset
        A map from :func:`vibstab.maps.dataset.map_dataset` with one or two swept
        dimensions (other dimensions are taken at their first value).
    x, y : str, optional
        Dimension names; by default alpha or tau on x.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    from matplotlib.colors import LogNorm

    unit = ds.attrs.get("gain_unit", "")
    ax = _axes(ax)
    ax.set_title(str(ds.attrs.get("chain", "")), fontsize=8)
    if y is None and len(_swept(ds)) == 1:
        x = x or _swept(ds)[0]
        sub = _select(ds, x)
        g = np.asarray(sub.max_gain.values, dtype=float)
        ax.loglog(sub[x].values, np.where(np.isfinite(g), g, np.nan), color="C0")
        stable = np.asarray(sub.stable_for_all_gains.values, dtype=bool)
        if np.any(stable):
            xs = sub[x].values
            ax.fill_between(xs, 0, 1, where=stable, transform=ax.get_xaxis_transform(),
                            color="0.85", label="stable for all gains")
            ax.legend(fontsize=8)
        ax.set_xlabel(x)
        ax.set_ylabel(f"max gain ({unit})")
        return ax
    x, y = _plane(ds, x, y)
    sub = _select(ds, x, y)
    g = sub.max_gain.transpose(y, x).values
    finite = np.isfinite(g) & (g > 0)
    if np.any(finite):
        lo, hi = float(np.min(g[finite])), float(np.max(g[finite]))
        hi = max(hi, lo * 1.0001)
        levels = np.geomspace(lo, hi, 25)
        cs = ax.contourf(sub[x].values, sub[y].values, np.where(finite, g, np.nan),
                         levels=levels, norm=LogNorm(lo, hi), cmap="viridis")
        bar = ax.figure.colorbar(cs, ax=ax, label=f"max gain ({unit})")
        ticks = log_ticks(lo, hi)
        bar.set_ticks(ticks, labels=[_tick_label(t) for t in ticks])
        bar.minorticks_off()
    stable = sub.stable_for_all_gains.transpose(y, x).values.astype(bool)
    if np.any(stable):
        ax.contourf(sub[x].values, sub[y].values, stable.astype(float), levels=[0.5, 1.5],
                    colors="none", hatches=["//"])
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    return ax


def approximation_error(ds: Any) -> Any:
    """Relative error ``|g_paper / g_exact - 1|`` of the paper's closed form over the map.

    Tables 1-2 (:func:`vibstab.table1_2`) for identical high-pass filters, Table 3
    (:func:`vibstab.table3`) for a pure delay; NaN where the paper has no value.

    Parameters
    ----------
    ds : xarray.Dataset
        A map from :func:`vibstab.maps.dataset.map_dataset`; its attributes name the
        chain (``feedback``, ``highpass``, ``lowpass``, ``delay``).

    Returns
    -------
    xarray.DataArray
        ``relative_error`` (dimensionless) on the map's dimensions; NaN for chains
        the paper has no formula for (low-pass filters, filters with a delay).
    """
    import xarray as xr

    from ..approximations import table1_2, table3

    fb = ds.attrs["feedback"]
    n = int(ds.attrs["highpass"])
    delay = bool(ds.attrs["delay"])
    lowpass = int(ds.attrs["lowpass"])
    exact = ds["max_gain"]

    def grid(name: str) -> FloatArray:
        return np.asarray(xr.broadcast(ds[name], exact)[0].transpose(*exact.dims).values,
                          dtype=float)

    z = grid("zeta")
    if delay and n == 0 and lowpass == 0:
        t = grid("tau")
        approx = np.vectorize(lambda zz, tt: table3(fb, zz, tt).max_gain or math.nan,
                              otypes=[float])(z, t)
    elif not delay and n > 0 and lowpass == 0:
        a = grid("alpha")

        def cell(zz: float, aa: float) -> float:
            ap = table1_2(fb, n, zz, aa)
            return math.nan if ap is None or ap.max_gain is None else ap.max_gain

        approx = np.vectorize(cell, otypes=[float])(z, a)
    else:
        approx = np.full(exact.shape, np.nan)
    err: FloatArray = np.abs(approx / exact.values - 1.0)
    return xr.DataArray(err, dims=exact.dims, coords=exact.coords, name="relative_error")


def plot_approximation_error(
    ds: Any, x: str | None = None, y: str | None = None, ax: Any = None
) -> Any:
    """Where the paper's max-gain formula holds within 1 %, 5 % and 20 %.

    Shades the regions by the error band and draws the 1 %, 5 % and 20 % contours of
    :func:`approximation_error`; with one swept parameter, the error against it with
    the three levels as lines.

    Parameters
    ----------
    ds : xarray.Dataset
        A map from :func:`vibstab.maps.dataset.map_dataset` with one or two swept
        dimensions (other dimensions are taken at their first value).
    x, y : str, optional
        Dimension names; by default alpha or tau on x.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure by default.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    ax.set_title(f"paper's formula vs exact: {ds.attrs.get('chain', '')}", fontsize=8)
    err_all = approximation_error(ds).to_dataset()
    if y is None and len(_swept(ds)) == 1:
        x = x or _swept(ds)[0]
        e = _select(err_all, x)["relative_error"].values
        ax.loglog(ds[x].values, e, color="C0", label="|paper / exact - 1|")
        for lv, color in zip(ERROR_LEVELS, BAND_COLOURS[1:], strict=True):
            ax.axhline(lv, color=color, lw=1.0, ls="--", label=f"{100 * lv:g} %")
        ax.legend(fontsize=8)
        ax.set_xlabel(x)
        ax.set_ylabel("relative error")
        return ax
    x, y = _plane(ds, x, y)
    err = _select(err_all, x, y)["relative_error"]
    e = err.transpose(y, x).values
    xs, ys = ds[x].values, ds[y].values
    if np.any(np.isfinite(e)):
        top = max(1.0, float(np.nanmax(np.where(np.isfinite(e), e, 0.0)))) * 2.0
        bands = [0.0, *ERROR_LEVELS, top]
        cf = ax.contourf(xs, ys, np.where(np.isfinite(e), e, top), levels=bands,
                         colors=list(BAND_COLOURS))
        cs = ax.contour(xs, ys, e, levels=list(ERROR_LEVELS), colors="k", linewidths=0.8)
        ax.clabel(cs, fmt={lv: f"{100 * lv:g} %" for lv in ERROR_LEVELS}, fontsize=7)
        bar = ax.figure.colorbar(cf, ax=ax, spacing="uniform", label="|paper / exact - 1|")
        bar.set_ticks(bands, labels=["0", *(f"{100 * lv:g} %" for lv in ERROR_LEVELS),
                                     f"{100 * top:.3g} %"])
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    return ax
