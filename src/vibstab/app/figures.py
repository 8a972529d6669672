"""Plotly figures of the page, built from an :class:`~vibstab.app.compute.Analysis`.

Each builder only draws the library's arrays: the Nyquist locus of ``L0`` with the
point ``-1/g`` and the engine's crossings of the negative real axis (a full view and
a zoom near ``-1/g``), the closed-loop mobility against the uncontrolled plant, the
closed-loop poles on the root locus, and the impulse response.

The figures are plain Plotly JSON (dicts), their arrays as base64 typed arrays of
float32 (Plotly.js reads them directly): a slider move then sends about a fifth of
the bytes of decimal lists, and no time goes into validating ``go.Figure`` objects.
Float32 keeps 7 significant digits, more than a plot resolves; the numbers shown as
text come from the library's float64 results.
"""

from __future__ import annotations

import base64
from typing import Any

import numpy as np
from dash import Patch

from .._types import ArrayLike
from .compute import Analysis, Dynamics

Figure = dict[str, Any]
_BLUE, _RED, _GREEN, _GREY = "#1f77b4", "#d62728", "#2ca02c", "#7f7f7f"
_LAYOUT: dict[str, Any] = {
    "template": {"layout": {"plot_bgcolor": "white", "paper_bgcolor": "white",
                            "font": {"family": "system-ui, sans-serif", "size": 12}}},
    "margin": {"l": 60, "r": 20, "t": 40, "b": 50},
    "height": 380,
    "legend": {"orientation": "h", "y": -0.22},
    "hovermode": "closest",
}
_AXIS: dict[str, Any] = {"gridcolor": "#e5e5e5", "zerolinecolor": "#999", "linecolor": "#999",
                         "showline": True, "mirror": True}


def typed(x: ArrayLike) -> dict[str, str]:
    """An array as a Plotly.js typed array (float32, base64); non-finite values are NaN."""
    a = np.asarray(x, dtype=float)
    a = np.where(np.isfinite(a), a, np.nan).astype("<f4")
    return {"dtype": "f4", "bdata": base64.b64encode(a.tobytes()).decode("ascii")}


def config(name: str) -> dict[str, Any]:
    """The ``dcc.Graph`` config: the modebar's camera button saves a PNG named ``name``."""
    return {"displaylogo": False,
            "toImageButtonOptions": {"format": "png", "filename": name, "scale": 2}}


def _line(x: ArrayLike, y: ArrayLike, name: str, **kw: Any) -> dict[str, Any]:
    return {"type": "scatter", "mode": "lines", "x": typed(x), "y": typed(y), "name": name,
            **kw}


def nyquist_figure(a: Analysis) -> Figure:
    """The locus of ``L0(j Omega)``, ``-1/g`` and the crossings; right: zoom near ``-1/g``.

    The closed loop is stable iff the locus does not encircle ``-1/g`` (it has ``N``
    unstable poles, ``N`` the clockwise encirclements).
    """
    r = a.nyquist
    W, L, point = r.frequencies, r.response, r.critical_point
    hover = "Omega = %{customdata:.6g}<br>Re %{x:.6g}<br>Im %{y:.6g}<extra></extra>"
    data: list[dict[str, Any]] = []
    omega = typed(W)  # one array, shared by both views
    for axes, show in ((("x", "y"), True), (("x2", "y2"), False)):
        ax = {"xaxis": axes[0], "yaxis": axes[1], "showlegend": show}
        data.append(_line(L.real, L.imag, "L0(j Omega), Omega > 0", customdata=omega,
                          hovertemplate=hover, line={"color": _BLUE}, legendgroup="p", **ax))
        data.append(_line(L.real, -L.imag, "Omega < 0", hoverinfo="skip", legendgroup="n",
                          line={"color": _BLUE, "dash": "dot", "width": 1}, **ax))
        if r.crossings:
            data.append({
                "type": "scatter", "mode": "markers", "name": "crossings (exact)",
                "x": [c.real for c in r.crossings], "y": [0.0] * len(r.crossings),
                "customdata": [c.frequency for c in r.crossings], "legendgroup": "c",
                "marker": {"color": _GREEN, "size": 7},
                "hovertemplate": "crossing at Omega = %{customdata:.8g}<br>"
                                 "Re L0 = %{x:.8g}<extra></extra>", **ax})
        data.append({"type": "scatter", "mode": "markers", "name": f"-1/g = {point:.6g}",
                     "x": [point], "y": [0.0], "legendgroup": "g",
                     "marker": {"color": _RED, "size": 11, "symbol": "x"},
                     "hovertemplate": "-1/g = %{x:.8g}<extra></extra>", **ax})
    half = _zoom(a)
    layout = {
        **_LAYOUT,
        "xaxis": {**_AXIS, "domain": [0.0, 0.53], "title": {"text": "Re"}},
        "yaxis": {**_AXIS, "title": {"text": "Im"}},
        "xaxis2": {**_AXIS, "domain": [0.62, 1.0], "anchor": "y2", "title": {"text": "Re"},
                   "range": [point - half, point + half]},
        "yaxis2": {**_AXIS, "anchor": "x2", "range": [-half, half], "scaleanchor": "x2"},
        "annotations": [
            _title("Nyquist locus of L0 (unit gain)", 0.265),
            _title("near -1/g", 0.81),
        ],
    }
    return {"data": data, "layout": layout}


def _zoom(a: Analysis) -> float:
    """Half-width of the zoom: it shows -1/g and the nearest crossing (the gain margin's)."""
    point = a.nyquist.critical_point
    near = [abs(c.real - point) for c in a.nyquist.crossings]
    if not near:
        return 0.5 * abs(point)
    return max(0.25 * abs(point), min(1.3 * min(near), 2.0 * abs(point)))


def nyquist_patch(a: Analysis) -> Patch:
    """The change of :func:`nyquist_figure` when only the gain changed: ``-1/g`` and the zoom.

    The locus is drawn on a grid of the loop alone, so it stays as it is.
    """
    point = a.nyquist.critical_point
    per_axes = 4 if a.nyquist.crossings else 3
    half = _zoom(a)
    patch = Patch()
    for i in (per_axes - 1, 2 * per_axes - 1):
        patch["data"][i]["x"] = [point]
        patch["data"][i]["name"] = f"-1/g = {point:.6g}"
    patch["layout"]["xaxis2"]["range"] = [point - half, point + half]
    patch["layout"]["yaxis2"]["range"] = [-half, half]
    return patch


def _title(text: str, x: float) -> dict[str, Any]:
    return {"text": text, "x": x, "y": 1.0, "xref": "paper", "yref": "paper",
            "xanchor": "center", "yanchor": "bottom", "showarrow": False,
            "font": {"size": 14}}


def _db(x: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return np.asarray(20.0 * np.log10(np.abs(x)))


def mobility_figure(a: Analysis) -> Figure:
    """Closed-loop mobility ``|c Xdot / F|`` in dB at the gain, and the plant's."""
    loop = a.loop
    physical = loop.plant.is_physical
    x = a.frequency * loop.plant.natural_frequency_hz if physical else a.frequency
    unit = "Hz" if physical else "Omega"
    hover = f"{unit} = %{{x:.6g}}<br>%{{y:.4g}} dB<extra></extra>"
    state = "stable" if a.margins.stable else "UNSTABLE: no steady state"
    data = [
        _line(x, _db(a.plant_mobility), "no control", hovertemplate=hover,
              line={"color": _GREY, "dash": "dash"}),
        _line(x, _db(a.mobility), f"closed loop, {loop.gain_unit} = {a.gain:.6g} ({state})",
              hovertemplate=hover, line={"color": _BLUE if a.margins.stable else _RED}),
    ]
    layout = {
        **_LAYOUT,
        "title": {"text": "Closed-loop mobility", "font": {"size": 14}},
        "xaxis": {**_AXIS, "type": "log", "title": {
            "text": "frequency (Hz)" if physical else "Omega = omega / omega_n"}},
        "yaxis": {**_AXIS, "title": {"text": "mobility |c Xdot / F| (dB)"}},
    }
    return {"data": data, "layout": layout}


def _pole_view(a: Dynamics) -> float:
    """Half-size of the pole map's view: around the plant's poles and the critical pair."""
    crit = a.limits.critical_frequency
    return 2.0 * max(1.0, crit if crit is not None and np.isfinite(crit) else 1.0)


def _current_poles(a: Dynamics) -> dict[str, Any]:
    p = np.asarray(a.poles.poles if a.poles is not None else [], dtype=complex)
    both = np.concatenate([p, np.conj(p[p.imag != 0.0])])
    colours = [_RED if z.real > 0 else _BLUE for z in both]
    name = f"poles at {a.loop.gain_unit} = {a.gain:.6g}"
    return {"x": [float(z.real) for z in both], "y": [float(z.imag) for z in both],
            "name": name, "marker": {"color": colours, "size": 11, "symbol": "x"}}


def poles_figure(a: Dynamics) -> Figure:
    """Root locus (grey), the critical pair at the max gain, and the poles at the gain."""
    data: list[dict[str, Any]] = []
    rl = a.locus
    if rl is not None:
        gains = np.repeat(rl.gains[:, None], rl.poles.shape[1], axis=1).ravel()
        z = rl.poles.ravel()
        keep = np.isfinite(z)
        z, gains = z[keep], gains[keep]
        both, g2 = np.concatenate([z, np.conj(z)]), np.concatenate([gains, gains])
        data.append({"type": "scatter", "mode": "markers", "name": "root locus",
                     "x": typed(both.real), "y": typed(both.imag), "customdata": typed(g2),
                     "marker": {"color": "#9aa5b1", "size": 4},
                     "hovertemplate": f"{a.loop.gain_unit} = %{{customdata:.4g}}<br>"
                                      "p = %{x:.4g} + %{y:.4g} j<extra></extra>"})
    else:
        data.append({"type": "scatter", "x": [], "y": [], "name": "root locus"})
    crit = a.limits.critical_frequency
    pair = [] if crit is None or not np.isfinite(crit) else [crit, -crit]
    data.append({"type": "scatter", "mode": "markers", "name": "critical pair (max gain)",
                 "x": [0.0] * len(pair), "y": pair,
                 "marker": {"color": _GREEN, "size": 10, "symbol": "diamond"},
                 "hovertemplate": "p = %{y:.8g} j at the max gain<extra></extra>"})
    data.append({"type": "scatter", "mode": "markers",
                 "hovertemplate": "p = %{x:.6g} + %{y:.6g} j<extra></extra>",
                 **_current_poles(a)})
    r = _pole_view(a)
    layout = {
        **_LAYOUT,
        "title": {"text": "Closed-loop poles, root locus (p = s/omega_n)",
                  "font": {"size": 14}},
        "xaxis": {**_AXIS, "title": {"text": "Re p"}, "range": [-r, 0.4 * r]},
        "yaxis": {**_AXIS, "title": {"text": "Im p"}, "range": [-r, r]},
        "shapes": [{"type": "line", "x0": 0, "x1": 0, "y0": 0, "y1": 1, "yref": "paper",
                    "line": {"color": "#444", "width": 1}}],
    }
    return {"data": data, "layout": layout}


def poles_patch(a: Dynamics) -> Patch:
    """The change of :func:`poles_figure` when only the gain changed: the current poles."""
    patch = Patch()
    for key, value in _current_poles(a).items():
        patch["data"][2][key] = value
    return patch


def time_figure(a: Dynamics) -> Figure:
    """The impulse response of the closed loop at the gain (displacement)."""
    sim = a.simulation
    if sim is None:
        return empty_figure("no time response: " + a.note)
    stable = a.poles.stable if a.poles is not None else True
    physical = a.loop.plant.is_physical
    t = sim.time_s if physical else sim.time
    x = sim.si()["displacement"] if physical else sim.displacement
    data = [_line(t, x, f"displacement, {a.loop.gain_unit} = {a.gain:.6g} ({sim.method})",
                  line={"color": _BLUE if stable else _RED},
                  hovertemplate="%{x:.4g}: %{y:.4g}<extra></extra>")]
    layout = {
        **_LAYOUT,
        "height": 300,
        "title": {"text": "Impulse response (primary force on the mass)", "font": {"size": 14}},
        "xaxis": {**_AXIS, "title": {"text": "time (s)" if physical else "t / T_n"}},
        "yaxis": {**_AXIS, "title": {"text": "x (m per N s of impulse)" if physical
                                     else "x / x0 (x0 = I omega_n / k)"}},
    }
    return {"data": data, "layout": layout}


def empty_figure(message: str) -> Figure:
    """A blank figure that says why there is nothing to draw."""
    return {"data": [], "layout": {
        **_LAYOUT, "height": 200, "xaxis": {"visible": False}, "yaxis": {"visible": False},
        "annotations": [{"text": message, "showarrow": False, "x": 0.5, "y": 0.5,
                         "xref": "paper", "yref": "paper", "font": {"size": 14}}]}}


__all__ = ["config", "empty_figure", "mobility_figure", "nyquist_figure", "nyquist_patch",
           "poles_figure", "poles_patch", "time_figure", "typed"]
