"""The page: loop builder, gain, results, plots and exports (Dash components).

Element ids the tests and the callbacks rely on: ``verdict`` (the verdict),
``max-gain`` (the exact max gain, a number or ``unbounded``), ``gain-slider``
(log10 of the gain fraction), ``gain`` (the absolute gain), ``zeta``, ``mass``,
``stiffness``, ``damping``, ``feedback``, ``mode``, the block rows (pattern ids
``{"type": "block-value", "index": i}`` ...), and ``FIELD-error`` beside each field.
"""

from __future__ import annotations

from typing import Any, cast

from dash import dcc, html

from .._types import QUANTITIES
from . import figures as fg
from .presets import PRESETS
from .state import KINDS, MAX_BLOCKS, SECOND_ORDER, BlockForm, Mode, value_name

SLIDER_MIN = -3.0
SLIDER_MAX = 1.0
"""The gain slider spans gain fractions 10^-3 to 10 (log10)."""
PLOTS = ("nyquist", "mobility", "poles", "time")

CSS = """
body { font-family: system-ui, sans-serif; margin: 0; color: #222; }
header { background: #1f3b57; color: white; padding: 10px 20px; }
header h1 { font-size: 20px; margin: 0; }
header p { margin: 4px 0 0; font-size: 13px; opacity: 0.85; }
.page { display: flex; gap: 18px; padding: 12px 20px; align-items: flex-start; }
.builder { flex: 0 0 410px; }
.results { flex: 1 1 auto; min-width: 0; }
.box { border: 1px solid #ddd; border-radius: 6px; padding: 10px 12px; margin-bottom: 12px; }
.box h2 { font-size: 15px; margin: 0 0 8px; }
.field { margin: 6px 0; display: flex; align-items: center; flex-wrap: wrap; }
.field > label { display: inline-block; width: 110px; font-size: 13px; }
.field .dash-input-container { width: 150px; }
.error { color: #b00020; font-size: 12px; min-height: 0; }
.error:empty { display: none; }
.block { display: flex; flex-wrap: wrap; gap: 4px; align-items: center; margin: 4px 0;
         padding: 4px; background: #f6f8fa; border-radius: 4px; }
.block .dash-dropdown-wrapper { width: 145px; font-size: 13px; }
.block .dash-input-container { width: 58px; }
.block label { font-size: 13px; }
.block button { padding: 0 6px; }
.block .error { flex-basis: 100%; }
.verdict { font-size: 18px; font-weight: 600; margin-bottom: 6px; }
.verdict.stable { color: #1a7f37; } .verdict.unstable { color: #b00020; }
.verdict.unknown { color: #8a6d00; }
table.res { border-collapse: collapse; font-size: 13px; }
table.res td { padding: 2px 10px 2px 0; vertical-align: top; }
table.res td:first-child { color: #555; }
.exports button { margin: 2px 4px 2px 0; }
.note { font-size: 12px; color: #555; }
.pair { display: grid; grid-template-columns: 1fr 1fr; gap: 8px; }
.pair > div { min-width: 0; }
"""

INDEX = """<!DOCTYPE html>
<html>
    <head>
        {%metas%}
        <title>{%title%}</title>
        {%css%}
        <style>""" + CSS + """</style>
    </head>
    <body>
        {%app_entry%}
        <footer>
            {%config%}
            {%scripts%}
            {%renderer%}
        </footer>
    </body>
</html>"""


def _field(label: str, id_: str, **kw: Any) -> html.Div:
    return html.Div([
        html.Label(label, htmlFor=id_),
        dcc.Input(id=id_, type="text", debounce=True, **kw),
        html.Div(id=f"{id_}-error", className="error"),
    ], className="field")


def block_label(kind: str, mode: Mode) -> str:
    """The label of a block's main value in the builder."""
    name = value_name(kind, mode)
    return {"corner_hz": "corner (Hz)", "seconds": "delay (s)"}.get(name, name)


def block_row(i: int, b: BlockForm, mode: Mode, n: int) -> html.Div:
    """One row of the chain: kind, value (and damping), move, remove, inline error."""
    second = b.kind in SECOND_ORDER
    return html.Div([
        html.Span(f"{i + 1}.", className="note"),
        dcc.Dropdown(id={"type": "block-kind", "index": i}, className="kind", clearable=False,
                     searchable=False, value=b.kind,
                     options=[{"label": v, "value": k} for k, v in KINDS.items()]),
        html.Label(block_label(b.kind, mode), id={"type": "block-label", "index": i}),
        dcc.Input(id={"type": "block-value", "index": i}, type="text", value=b.value,
                  debounce=True),
        html.Span([html.Label("damping"),
                   dcc.Input(id={"type": "block-damping", "index": i}, type="text",
                             value=b.damping or "0.7071", debounce=True)],
                  id={"type": "block-damping-box", "index": i},
                  style={} if second else {"display": "none"}),
        html.Button("↑", id={"type": "block-up", "index": i}, title="move up",
                    disabled=i == 0),
        html.Button("↓", id={"type": "block-down", "index": i}, title="move down",
                    disabled=i == n - 1),
        html.Button("✕", id={"type": "block-remove", "index": i}, title="remove"),
        html.Div(id={"type": "block-error", "index": i}, className="error"),
    ], className="block")


def block_rows(blocks: tuple[BlockForm, ...], mode: Mode) -> list[html.Div]:
    """The rows of a chain."""
    return [block_row(i, b, mode, len(blocks)) for i, b in enumerate(blocks)]


def _builder() -> html.Div:
    return html.Div([
        html.Div(id="query-error", className="error"),
        html.Div([
            html.H2("Preset"),
            dcc.Dropdown(id="preset", placeholder="load a loop of the paper's figures...",
                         options=[{"label": p.label, "value": p.id} for p in PRESETS]),
        ], className="box"),
        html.Div([
            html.H2("Loop"),
            html.Div([html.Label("feedback"),
                      dcc.RadioItems(id="feedback", inline=True, value="velocity",
                                     options=[{"label": q, "value": q} for q in QUANTITIES])],
                     className="field"),
            html.Div(id="feedback-error", className="error"),
            html.Div([html.Label("form"),
                      dcc.RadioItems(id="mode", inline=True, value="normalised", options=[
                          {"label": "non-dimensional", "value": "normalised"},
                          {"label": "physical (SI)", "value": "physical"}])],
                     className="field"),
            html.Div([_field("zeta", "zeta", value="0.05")], id="normalised-fields"),
            html.Div([_field("mass (kg)", "mass"), _field("stiffness (N/m)", "stiffness"),
                      _field("damping (N s/m)", "damping")], id="physical-fields",
                     style={"display": "none"}),
        ], className="box"),
        html.Div([
            html.H2("Instrument chain (signal order)"),
            html.Div(id="blocks"),
            html.Button("add block", id="add-block"),
            html.Span(f" at most {MAX_BLOCKS}", className="note"),
            html.Div(id="blocks-error", className="error"),
        ], className="box"),
        html.Div([
            html.H2("Gain"),
            html.Div("fraction of the exact max gain (log scale)", className="note"),
            dcc.Slider(id="gain-slider", min=SLIDER_MIN, max=SLIDER_MAX, step=0.01,
                       value=-0.30103,
                       marks={-3: "0.001", -2: "0.01", -1: "0.1", 0: "1", 1: "10"},
                       updatemode="mouseup", allow_direct_input=False),
            html.Div(id="gain-fraction", className="note"),
            html.Div([html.Label("gain", htmlFor="gain", id="gain-label"),
                      dcc.Input(id="gain", type="text", debounce=True)], className="field"),
            html.Div(id="gain-error", className="error"),
        ], className="box"),
    ], className="builder")


def _plot(name: str, title: str) -> html.Div:
    return html.Div([
        dcc.Graph(id=name, config=cast(Any, fg.config(f"vibstab-{name}")),
                  figure=fg.empty_figure("computing...")),
        html.Div([html.Span(f"{title}: ", className="note"),
                  html.Button("PNG", id=f"save-{name}-png"),
                  html.Button("SVG", id=f"save-{name}-svg")], className="exports"),
    ])


def _results() -> html.Div:
    return html.Div([
        html.Div([
            html.Div("computing...", id="verdict", className="verdict"),
            html.Div([html.Span("exact max gain: "), html.Span("", id="max-gain"),
                      html.Span("", id="max-gain-unit")]),
            html.Div(id="results"),
            html.Div(id="poles-summary", className="note"),
        ], className="box"),
        html.Div([_plot("nyquist", "Nyquist plot")], className="box"),
        html.Div([_plot("mobility", "mobility"), _plot("poles", "poles")],
                 className="box pair"),
        html.Div([_plot("time", "time response"),
                  html.Div(id="dynamics-note", className="note")], className="box"),
        html.Div([
            html.H2("Export"),
            html.Button("rig TOML (vibstab analyse)", id="export-toml"),
            html.Button("results JSON", id="export-json"),
            html.Div("Plots: the PNG and SVG buttons (or the camera in each plot's toolbar) "
                     "save the figure from the browser. The address bar holds the view: "
                     "copy it to share.", className="note"),
            html.Div(id="export-error", className="error"),
        ], className="box exports"),
    ], className="results")


def layout() -> html.Div:
    """The whole page."""
    return html.Div([
        dcc.Location(id="url", refresh=False),
        dcc.Store(id="load"),
        dcc.Store(id="gain-source"),
        dcc.Store(id="nyquist-key"),
        dcc.Store(id="dynamics-request"),
        dcc.Store(id="poles-key"),
        dcc.Store(id="query"),
        dcc.Store(id="url-written"),
        *[dcc.Store(id=f"saved-{p}-{f}") for p in PLOTS for f in ("png", "svg")],
        dcc.Download(id="download"),
        html.Header([html.H1("vibstab: feedback stability explorer"),
                     html.P("Exact stability limits of an SDOF plant under direct feedback "
                            "with real instrumentation. Every number comes from the vibstab "
                            "library.")]),
        html.Div([_builder(), _results()], className="page"),
    ])


__all__ = ["INDEX", "PLOTS", "SLIDER_MAX", "SLIDER_MIN", "block_label", "block_row",
           "block_rows", "layout"]
