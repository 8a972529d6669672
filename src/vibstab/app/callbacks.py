"""The page's callbacks: load (URL, preset, block edits), compute, exports.

* :func:`register` wires them to a Dash app.
* ``load``: the URL query (first load, back and forward), a preset, or an edit of the
  chain (add, remove, move a block, switch the form) fills the fields; messages about
  the query that no field can show go to the ``load`` store.
* ``compute``: every field change validates the form (:func:`~vibstab.app.state.validate`,
  inline messages), runs :func:`~vibstab.app.compute.analyse` in the worker with its
  deadline, and renders the results, the plots and the URL query (written into the
  address bar without a reload).
* exports: rig TOML, results JSON, and client-side PNG/SVG of each plot.

Every callback catches what goes wrong and shows it on the page; the server keeps
serving.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from typing import Any

from dash import ALL, MATCH, Dash, Input, Output, State, ctx, html, no_update
from dash.exceptions import PreventUpdate

from ..errors import VibstabError
from ..plant import Plant
from . import figures as fg
from .compute import (
    Analysis,
    CannotAssessInTime,
    ComputationError,
    Dynamics,
    Worker,
    analyse,
    dynamics,
)
from .export import results_dict, rig_toml
from .layout import PLOTS, SLIDER_MAX, SLIDER_MIN, block_label, block_rows
from .presets import preset
from .state import (
    KINDS,
    MAX_BLOCKS,
    SECOND_ORDER,
    BlockForm,
    Form,
    GainKind,
    Mode,
    form_from_loop,
    form_from_query,
    form_to_query,
    validate,
)

FIELDS = ("query", "feedback", "zeta", "mass", "stiffness", "damping", "blocks", "gain")
"""Fields with an inline message beside them (``FIELD-error``)."""
_NEW_BLOCK = {"normalised": "10", "physical": "1"}


def _blocks(kinds: list[Any], values: list[Any], dampings: list[Any]) -> tuple[BlockForm, ...]:
    return tuple(BlockForm(str(k or ""), str(v or ""), str(d or "") if k in SECOND_ORDER else "")
                 for k, v, d in zip(kinds, values, dampings, strict=False))


def _fields(form: Form) -> list[Any]:
    return [form.feedback, form.mode, form.zeta, form.mass, form.stiffness, form.damping]


def convert(form: Form, mode: Mode) -> Form:
    """The same loop in the other form, if the form is valid (else only the mode changes).

    A non-dimensional loop becomes a physical one around a plant of 1 kg and 1 Hz
    (as the rig export writes it), so corners are ``1/alpha`` and ``beta`` Hz.
    """
    if form.mode == mode:
        return form
    valid, _ = validate(form)
    if valid is None:
        return Form(form.feedback, mode, form.zeta, form.mass, form.stiffness, form.damping,
                    form.blocks, "gain_fraction", form.gain_value
                    if form.gain_kind == "gain_fraction" else "0.5")
    loop = valid.loop
    zeta = loop.plant.zeta
    if mode == "physical":
        k = 4.0 * math.pi**2
        plant = Plant.physical(1.0, k, 2.0 * zeta * math.sqrt(k))
    else:
        plant = Plant(zeta)
    kind: GainKind = "gain_fraction" if form.gain_kind == "gain_fraction" else "gain"
    gain = valid.gain_value
    if form.gain_kind == "gain_si":
        gain = loop.gain_from_si(gain)
    return form_from_loop(loop.with_plant(plant), kind, gain)


def register(app: Dash, worker: Worker) -> None:
    """Add the page's callbacks to ``app``; computations run in ``worker``."""
    _register_load(app)
    _register_compute(app, worker)
    _register_dynamics(app, worker)
    _register_exports(app, worker)
    _register_client(app)


def _register_load(app: Dash) -> None:
    @app.callback(
        Output("feedback", "value"), Output("mode", "value"), Output("zeta", "value"),
        Output("mass", "value"), Output("stiffness", "value"), Output("damping", "value"),
        Output("blocks", "children"), Output("add-block", "disabled"), Output("load", "data"),
        Output("preset", "value"),
        Input("url", "search"), Input("preset", "value"), Input("add-block", "n_clicks"),
        Input({"type": "block-up", "index": ALL}, "n_clicks"),
        Input({"type": "block-down", "index": ALL}, "n_clicks"),
        Input({"type": "block-remove", "index": ALL}, "n_clicks"),
        Input("mode", "value"),
        State("feedback", "value"), State("zeta", "value"), State("mass", "value"),
        State("stiffness", "value"), State("damping", "value"),
        State({"type": "block-kind", "index": ALL}, "value"),
        State({"type": "block-value", "index": ALL}, "value"),
        State({"type": "block-damping", "index": ALL}, "value"),
        State("gain-slider", "value"), State("load", "data"),
    )
    def load(search: str | None, preset_id: str | None, _add: Any, _up: Any, _down: Any,
             _remove: Any, mode: str, feedback: Any, zeta: Any, mass: Any, stiffness: Any,
             damping: Any, kinds: list[Any], values: list[Any], dampings: list[Any],
             slider: Any, last: Any) -> tuple[Any, ...]:
        trig = ctx.triggered_id
        n = int((last or {}).get("n", 0)) + 1
        errors: dict[str, str] = {}
        if trig == "preset":
            if not preset_id:
                raise PreventUpdate
            form = preset(str(preset_id)).form()
        elif trig is None or trig == "url":
            form, errors = form_from_query(search or "")
        else:
            old_mode: Mode = "physical" if mode == "normalised" else "normalised"
            if trig != "mode":
                old_mode = "physical" if mode == "physical" else "normalised"
            fraction = f"{10.0 ** float(slider):.6g}" if slider is not None else "0.5"
            current = Form(str(feedback or ""), old_mode, str(zeta or ""), str(mass or ""),
                           str(stiffness or ""), str(damping or ""),
                           _blocks(kinds, values, dampings), "gain_fraction", fraction)
            edited = _edit(current, trig, mode)
            if edited is None:
                raise PreventUpdate
            form = edited
            if trig != "mode":
                return (*[no_update] * 6, block_rows(form.blocks, form.mode),
                        len(form.blocks) >= MAX_BLOCKS, no_update, no_update)
        data = {"errors": errors, "gain_kind": form.gain_kind, "gain_value": form.gain_value,
                "n": n}
        return (*_fields(form), block_rows(form.blocks, form.mode),
                len(form.blocks) >= MAX_BLOCKS, data, None)


def _edit(form: Form, trig: Any, mode: str) -> Form | None:
    """The form after an edit of the chain or a switch of form; None if nothing to do."""
    if trig == "mode":
        return convert(form, "physical" if mode == "physical" else "normalised")
    if ctx.triggered and not ctx.triggered[0].get("value"):
        return None  # a button was just created, not clicked
    blocks = list(form.blocks)
    if trig == "add-block":
        if len(blocks) >= MAX_BLOCKS:
            return None
        blocks.append(BlockForm("highpass", _NEW_BLOCK[form.mode]))
    elif isinstance(trig, dict):
        i = int(trig["index"])
        if not 0 <= i < len(blocks):
            return None
        if trig["type"] == "block-remove":
            del blocks[i]
        elif trig["type"] == "block-up" and i > 0:
            blocks[i - 1], blocks[i] = blocks[i], blocks[i - 1]
        elif trig["type"] == "block-down" and i < len(blocks) - 1:
            blocks[i + 1], blocks[i] = blocks[i], blocks[i + 1]
        else:
            return None
    else:
        return None
    return Form(form.feedback, form.mode, form.zeta, form.mass, form.stiffness, form.damping,
                tuple(blocks), form.gain_kind, form.gain_value)


def _gain_choice(physical: bool, slider: Any, gain_text: Any, load: Any,
                 source: Any) -> tuple[GainKind, str, dict[str, str]]:
    """Which field sets the gain now, its text, and the load's messages if it triggered."""
    props = ctx.triggered_prop_ids
    if "load.data" in props and load:
        return load["gain_kind"], str(load["gain_value"]), dict(load.get("errors") or {})
    if "gain-slider.value" in props and slider is not None:
        return "gain_fraction", f"{10.0 ** float(slider):.6g}", {}
    if "gain.value" in props:
        return ("gain_si" if physical else "gain"), str(gain_text or "").strip(), {}
    if source:
        return source["kind"], str(source["value"]), {}
    return "gain_fraction", "0.5", {}


def _fmt(x: float | None, digits: int = 10) -> str:
    if x is None:
        return "none"
    if math.isinf(x):
        return "infinity"
    return f"{x:.{digits}g}"


def _rel(exact: float | None, approx: float | None) -> str:
    if exact is None or approx is None or exact == 0.0 or not math.isfinite(exact):
        return ""
    return f" ({100.0 * (approx - exact) / exact:+.3g} % from the exact value)"


def _verdict(a: Analysis) -> tuple[str, str]:
    lim, loop = a.limits, a.loop
    g = f"{loop.gain_unit} = {a.gain:.6g}"
    if a.margins.stable:
        return f"stable at {g}", "verdict stable"
    n = a.nyquist.encirclements
    poles = f": {n} closed-loop poles in the right half-plane" if n else ""
    if lim.stable_for_all_gains:
        return f"stable at {g}", "verdict stable"
    return f"UNSTABLE at {g}{poles}", "verdict unstable"


def _row(name: str, value: str) -> html.Tr:
    return html.Tr([html.Td(name), html.Td(value)])


def _results_table(a: Analysis) -> html.Div:
    lim, loop, m = a.limits, a.loop, a.margins
    approx = lim.approximation
    a_gain = getattr(approx, "max_gain", None)
    a_freq = getattr(approx, "critical_frequency", None)
    rows = [
        _row("loop", loop.describe()),
        _row("critical frequency", f"{_fmt(lim.critical_frequency)} (Omega)"),
    ]
    if loop.plant.is_physical:
        rows += [_row("max gain (SI)", f"{_fmt(lim.max_gain_si)} {loop.si_unit}"),
                 _row("critical frequency (Hz)", _fmt(lim.critical_frequency_hz)),
                 _row("natural frequency", f"{loop.plant.natural_frequency_hz:.6g} Hz, "
                                           f"zeta = {loop.plant.zeta:.6g}")]
    if approx is not None:
        if getattr(approx, "stable_for_all_gains", False):
            text = "stable for all gains"
        else:
            text = (f"max gain {_fmt(a_gain, 6)}{_rel(lim.max_gain, a_gain)}, critical "
                    f"frequency {_fmt(a_freq, 6)}{_rel(lim.critical_frequency, a_freq)}")
        rows.append(_row("paper's approximation",
                         f"{text}; {getattr(approx, 'source', '')} "
                         f"({getattr(approx, 'assumptions', '')})"))
    else:
        rows.append(_row("paper's approximation", "none for this chain"))
    ivs = ", ".join(f"({lo:.6g}, {_fmt(hi, 6)})" for lo, hi in lim.stable_gain_intervals)
    rows.append(_row("stable gain intervals", ivs or "none"))
    if lim.gain_checked_up_to is not None:
        rows.append(_row("checked up to", f"gain {lim.gain_checked_up_to:.6g} (the locus "
                                           "beyond was not enumerated)"))
    gm = "unbounded" if m.gain_margin is None else (
        f"{m.gain_margin:.6g} ({_fmt(m.gain_margin_db, 4)} dB)")
    si = f" = {loop.gain_to_si(a.gain):.6g} {loop.si_unit}" if loop.plant.is_physical else ""
    rows += [
        _row("gain", f"{loop.gain_unit} = {a.gain:.6g}{si} ({a.gain_fraction:.4g} of "
                     f"{'the max gain' if lim.max_gain is not None else 'gain 1'})"),
        _row("gain margin", gm),
    ]
    if m.lower_gain_margin is not None:
        rows.append(_row("lower gain margin", f"{m.lower_gain_margin:.6g}"))
    rows += [
        _row("phase margin", f"{_fmt(m.phase_margin_deg, 5)} deg at Omega "
                             f"{_fmt(m.crossover_frequency, 6)}"),
        _row("delay margin", f"{_fmt(m.delay_margin, 6)} (tau)"),
        _row("method", f"{lim.method}, estimated relative error {lim.accuracy:.1e}"),
    ]
    return html.Div([html.Table(html.Tbody(rows), className="res"),
                     html.Div(f"computed in {1e3 * a.seconds:.0f} ms", className="note",
                              id="compute-time")])


def _poles_text(d: Dynamics) -> str:
    p = d.poles
    if p is None:
        return ""
    if not p.poles:
        return "closed-loop poles: none found"
    top = p.poles[0]
    pair = f" ± {abs(top.imag):.6g} j" if top.imag != 0.0 else ""
    cert = "certified by the encirclement count" if p.certified else f"not certified: {p.note}"
    return (f"closed-loop poles at {d.loop.gain_unit} = {d.gain:.6g}: rightmost p = "
            f"{top.real:.6g}{pair} (damping ratio {p.damping_ratios[0]:.4g}); "
            f"{p.unstable_count} in the right half-plane; {cert} ({p.method})")


def _register_compute(app: Dash, worker: Worker) -> None:
    outputs = [Output(f"{f}-error", "children") for f in FIELDS] + [
        Output({"type": "block-error", "index": ALL}, "children"),
        Output("verdict", "children"), Output("verdict", "className"),
        Output("max-gain", "children"), Output("max-gain-unit", "children"),
        Output("results", "children"), Output("nyquist", "figure"),
        Output("mobility", "figure"), Output("query", "data"),
        Output("gain-slider", "value"), Output("gain", "value"), Output("gain-source", "data"),
        Output("gain-label", "children"), Output("gain-fraction", "children"),
        Output("normalised-fields", "style"), Output("physical-fields", "style"),
        Output("nyquist-key", "data"), Output("dynamics-request", "data"),
    ]

    @app.callback(
        *outputs,
        Input("feedback", "value"), Input("zeta", "value"), Input("mass", "value"),
        Input("stiffness", "value"), Input("damping", "value"),
        Input({"type": "block-kind", "index": ALL}, "value"),
        Input({"type": "block-value", "index": ALL}, "value"),
        Input({"type": "block-damping", "index": ALL}, "value"),
        Input("gain-slider", "value"), Input("gain", "value"), Input("load", "data"),
        State("mode", "value"), State("gain-source", "data"), State("nyquist-key", "data"),
    )
    def compute(feedback: Any, zeta: Any, mass: Any, stiffness: Any, damping: Any,
                kinds: list[Any], values: list[Any], dampings: list[Any], slider: Any,
                gain_text: Any, load: Any, mode: Any, source: Any,
                drawn: Any) -> tuple[Any, ...]:
        physical = mode == "physical"
        kind, gain_value, errors = _gain_choice(physical, slider, gain_text, load, source)
        form = Form(str(feedback or ""), "physical" if physical else "normalised",
                    str(zeta or ""), str(mass or ""), str(stiffness or ""),
                    str(damping or ""), _blocks(kinds, values, dampings), kind, gain_value)
        try:
            valid, messages = validate(form)
        except Exception as exc:  # a message beside the chain, never an error page
            valid, messages = None, {"blocks": f"cannot read the loop: {exc}"}
        for key, text in messages.items():
            errors.setdefault(key, text)
        field_errors = [errors.pop(f, "") for f in FIELDS]
        block_errors = [errors.pop(f"block-{i}", "") for i in range(len(kinds))]
        if errors:  # any other message goes with those about the query as a whole
            i = FIELDS.index("query")
            field_errors[i] = "; ".join(x for x in (field_errors[i], *errors.values()) if x)
        label = "gain (SI)" if physical else "gain"
        styles = ({"display": "none"}, {}) if physical else ({}, {"display": "none"})
        source_out = {"kind": kind, "value": gain_value}
        query = form_to_query(form)
        if valid is None:
            msg = "fix the fields marked in red"
            empty = fg.empty_figure(msg)
            return (*field_errors, block_errors, msg, "verdict unknown", "", "", "",
                    empty, empty, query, no_update, no_update, source_out, label, "",
                    *styles, None, None)
        try:
            a: Analysis = worker.run(analyse, valid.loop, valid.gain_kind, valid.gain_value)
        except CannotAssessInTime as exc:
            return _cannot(field_errors, block_errors, "cannot assess in time", str(exc),
                           query, source_out, label, styles)
        except (ComputationError, VibstabError) as exc:
            return _cannot(field_errors, block_errors, "cannot assess", str(exc), query,
                           source_out, label, styles)
        except Exception as exc:  # the page says what went wrong; the server keeps serving
            return _cannot(field_errors, block_errors, "cannot assess", f"internal error: {exc}",
                           query, source_out, label, styles)
        verdict, cls = _verdict(a)
        lim = a.limits
        max_gain = "unbounded" if lim.max_gain is None else _fmt(lim.max_gain)
        props = ctx.triggered_prop_ids
        frac = a.gain_fraction
        slider_out: Any = no_update if "gain-slider.value" in props else (
            min(SLIDER_MAX, max(SLIDER_MIN, math.log10(frac))))
        shown = a.loop.gain_to_si(a.gain) if physical else a.gain
        gain_out: Any = no_update if "gain.value" in props else f"{shown:.6g}"
        frac_text = (f"{frac:.4g} x the max gain" if lim.max_gain is not None
                     else f"{frac:.4g} (no max gain: the slider sets the gain itself)")
        # the locus is the loop's alone: when only the gain moved, only -1/g moves
        key = form_to_query(replace(form, gain_kind="gain_fraction", gain_value=""))
        gain_only = props.keys() <= {"gain-slider.value", "gain.value"}
        nyquist = fg.nyquist_patch(a) if gain_only and drawn == key else fg.nyquist_figure(a)
        request = {"query": query, "gain": a.gain, "key": key}
        return (*field_errors, block_errors, verdict, cls, max_gain,
                f" {lim.gain_unit}", _results_table(a), nyquist,
                fg.mobility_figure(a), query, slider_out, gain_out, source_out, label,
                frac_text, *styles, key, request)


def _register_dynamics(app: Dash, worker: Worker) -> None:
    """Poles and time response: after the main results, so that those show first."""

    @app.callback(
        Output("poles", "figure"), Output("time", "figure"), Output("poles-summary", "children"),
        Output("dynamics-note", "children"), Output("poles-key", "data"),
        Input("dynamics-request", "data"), State("poles-key", "data"),
    )
    def dynamics_panels(request: Any, drawn: Any) -> tuple[Any, ...]:
        if not request:
            empty = fg.empty_figure("no loop to show")
            return empty, empty, "", "", None
        try:
            form, _ = form_from_query(str(request["query"]))
            valid, _ = validate(form)
            if valid is None:
                raise PreventUpdate
            d: Dynamics = worker.run(dynamics, valid.loop, float(request["gain"]))
        except PreventUpdate:
            raise
        except Exception as exc:  # shown on the page; the server keeps serving
            verdict = "cannot assess in time" if isinstance(exc, CannotAssessInTime) else (
                "cannot assess")
            empty = fg.empty_figure(verdict)
            return empty, empty, "", f"{verdict}: {exc}", None
        key = request["key"]
        poles = (fg.poles_patch(d) if drawn == key and d.locus is not None
                 else fg.poles_figure(d))
        return (poles, fg.time_figure(d), _poles_text(d),
                f"{d.note} (computed in {1e3 * d.seconds:.0f} ms)" if d.note
                else f"computed in {1e3 * d.seconds:.0f} ms", key if d.locus else None)


def _cannot(field_errors: list[str], block_errors: list[str], verdict: str, why: str,
            query: str, source: dict[str, str], label: str,
            styles: tuple[dict[str, str], dict[str, str]]) -> tuple[Any, ...]:
    empty = fg.empty_figure(verdict)
    return (*field_errors, block_errors, verdict, "verdict unknown", "?", "",
            html.Div(why, className="note"), empty, empty, query, no_update, no_update,
            source, label, "", *styles, None, None)


def _register_exports(app: Dash, worker: Worker) -> None:
    @app.callback(
        Output("download", "data"), Output("export-error", "children"),
        Input("export-toml", "n_clicks"), Input("export-json", "n_clicks"),
        State("query", "data"), prevent_initial_call=True,
    )
    def export(_toml: Any, _json: Any, query: Any) -> tuple[Any, str]:
        form, _ = form_from_query(str(query or ""))
        valid, errors = validate(form)
        if valid is None:
            return no_update, "nothing to export: " + "; ".join(errors.values())
        try:
            if ctx.triggered_id == "export-toml":
                return _send(rig_toml(valid.loop), "vibstab-rig.toml"), ""
            a = worker.run(analyse, valid.loop, valid.gain_kind, valid.gain_value)
            text = json.dumps(results_dict(a, str(query)), indent=2, allow_nan=False)
            return _send(text, "vibstab-results.json"), ""
        except (CannotAssessInTime, ComputationError, VibstabError, ValueError) as exc:
            return no_update, f"cannot export: {exc}"


def _send(text: str, filename: str) -> dict[str, Any]:
    """The data of ``dcc.Download`` for a text file (as ``dcc.send_string`` makes it)."""
    return {"content": text, "filename": filename, "type": None, "base64": False}


_SAVE_JS = """
function(n) {
    if (!n) { return window.dash_clientside.no_update; }
    var gd = document.querySelector('#%s .js-plotly-plot');
    if (gd && window.Plotly) {
        window.Plotly.downloadImage(gd, {format: '%s', filename: 'vibstab-%s',
                                         width: gd.offsetWidth, height: gd.offsetHeight});
    }
    return n;
}
"""

_URL_JS = """
function(q) {
    if (q === null || q === undefined) { return window.dash_clientside.no_update; }
    var target = '?' + q;
    if (window.location.search !== target) {
        window.history.replaceState(null, '', window.location.pathname + target);
    }
    return q;
}
"""

_LABELS_JS = """
function(kind, mode) {
    var names = %s;
    var label = names[mode === 'physical' ? 'physical' : 'normalised'][kind] || '';
    var second = kind === 'highpass2' || kind === 'lowpass2';
    return [label, second ? {} : {display: 'none'}];
}
"""


def _register_client(app: Dash) -> None:
    """Client-side callbacks: the address bar, plot downloads, block labels."""
    client: Any = app.clientside_callback
    client(_URL_JS, Output("url-written", "data"), Input("query", "data"))
    for p in PLOTS:
        for f in ("png", "svg"):
            client(_SAVE_JS % (p, f, p), Output(f"saved-{p}-{f}", "data"),
                                    Input(f"save-{p}-{f}", "n_clicks"),
                                    prevent_initial_call=True)
    names = {m: {k: block_label(k, m) for k in KINDS} for m in ("normalised", "physical")}
    client(
        _LABELS_JS % json.dumps(names),
        Output({"type": "block-label", "index": MATCH}, "children"),
        Output({"type": "block-damping-box", "index": MATCH}, "style"),
        Input({"type": "block-kind", "index": MATCH}, "value"), State("mode", "value"),
        prevent_initial_call=True,
    )


__all__ = ["FIELDS", "convert", "register"]
