"""Presets: the loops of the paper's figures, from :mod:`vibstab.paper.figures`.

Figs 3b, 4a-c, 5 and 6a-c and the Section 5 rig (Figs 8a-d, 9a-b). The loops are the
paper package's own (``fig4_loop``, ``delay_loop``, ``rig_loop``), so a preset shows
what the report computes. This module imports neither Dash nor Plotly.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass

from .._types import Quantity
from ..loop import Loop
from ..paper import figures as pf
from .state import Form, GainKind, form_from_loop, form_to_query


@dataclass(frozen=True)
class Preset:
    """A loop of the paper at the gain its figure uses."""

    id: str
    label: str
    build: Callable[[], Loop]
    gain_kind: GainKind
    gain_value: float

    def loop(self) -> Loop:
        """The figure's loop."""
        return self.build()

    def form(self) -> Form:
        """The page's fields for this preset."""
        return form_from_loop(self.loop(), self.gain_kind, self.gain_value)

    def query(self) -> str:
        """The URL query of this preset."""
        return form_to_query(self.form())


def _fig3b_default(name: str) -> float:
    """A parameter of Fig. 3b as :func:`vibstab.paper.figures.fig3b` draws it."""
    value = inspect.signature(pf.fig3b).parameters[name].default
    return float(value)


def _fig3b(fb: Quantity) -> Preset:
    n = pf.FIG3B_FILTERS[fb]
    gain = pf.section2_gain(fb, _fig3b_default("gain"))
    return Preset(f"fig3b-{fb}", f"Fig. 3b: {fb} feedback, {n} high-pass, alpha = "
                  f"{_fig3b_default('alpha'):g}, gain {gain:g}",
                  lambda: pf.fig4_loop(fb, alpha=_fig3b_default("alpha")), "gain", gain)


def _fig4(letter: str, fb: Quantity) -> Preset:
    n = pf.FIG3B_FILTERS[fb]
    return Preset(f"fig4{letter}", f"Fig. 4{letter}: {fb} feedback, {n} high-pass, "
                  f"alpha = {pf.FIG4_ALPHA:g}, {100 * pf.FRACTION:g} % of max gain",
                  lambda: pf.fig4_loop(fb), "gain_fraction", pf.FRACTION)


def _fig6(letter: str, fb: Quantity) -> Preset:
    return Preset(f"fig6{letter}", f"Figs 5 and 6{letter}: {fb} feedback, delay tau = "
                  f"{pf.TAU:g}, {100 * pf.FRACTION:g} % of max gain",
                  lambda: pf.delay_loop(fb), "gain_fraction", pf.FRACTION)


def _rig(fig: str, fb: Quantity, cutoff: float, kind: GainKind, value: float, what: str
         ) -> Preset:
    return Preset(fig, f"Section 5 rig, Fig. {fig[3:]}: {fb} feedback, {cutoff:g} Hz cut-off, "
                  f"{what}", lambda: pf.rig_loop(fb, cutoff), kind, value)


def _presets() -> tuple[Preset, ...]:
    out: list[Preset] = []
    fbs: tuple[Quantity, ...] = ("acceleration", "velocity", "displacement")
    out += [_fig3b(fb) for fb in fbs]
    out += [_fig4(letter, fb) for letter, fb in zip("abc", fbs, strict=True)]
    out += [_fig6(letter, fb) for letter, fb in zip("abc", fbs, strict=True)]
    # Fig. 8 draws L0, unit normalised gain; Fig. 9 is at 99.9 % of the max gain
    out += [_rig(f"fig8{letter}", fb, cutoff, "gain", 1.0, "unit normalised gain")
            for letter, fb, cutoff in pf.FIG8]
    out += [_rig(f"fig9{letter}", "velocity", cutoff, "gain_fraction", pf.FRACTION,
                 f"{100 * pf.FRACTION:g} % of max gain")
            for letter, (_, fb, cutoff) in zip("ab", [c for c in pf.FIG8 if c[1] == "velocity"],
                                              strict=True)]
    return tuple(out)


PRESETS: tuple[Preset, ...] = _presets()
"""Every preset, in the paper's order."""


def preset(preset_id: str) -> Preset:
    """The preset of id ``preset_id`` (``"fig4b"``, ``"fig3b-velocity"``, ``"fig9a"``, ...).

    Examples
    --------
    >>> preset("fig4b").query()
    'feedback=velocity&zeta=0.05&highpass=2&alpha=10&gain_fraction=0.999'
    """
    for p in PRESETS:
        if p.id == preset_id:
            return p
    raise KeyError(preset_id)


__all__ = ["PRESETS", "Preset", "preset"]
