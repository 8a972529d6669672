"""What gain a rig can run, with what margin, what it buys, and what would buy more.

:func:`analyse` takes a :class:`~vibstab.rig.Rig` and returns a frozen
:class:`RigAnalysis`: the limits in SI units (exact for analytic chains, from the
data for measured ones), the gain recommended for a required gain margin, the
attenuation it gives over a stated band, the three strategies with the same
instruments and the integrators adjusted, and the corner change that raises the
limit most.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Literal, TypeAlias

import numpy as np

from .._results import SKIP, DictResult
from .._types import QUANTITIES, SI_UNITS, FloatArray, Quantity
from ..errors import ModelError, ParameterError
from ..limits import StabilityLimits
from ..loop import Loop
from ..margins import margins
from .measured_limits import MeasuredLimits, loop_limits
from .rigfile import ChainElement, Rig

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .compare import OpenLoopComparison

AttenuationMethod: TypeAlias = Literal[
    "vibstab.response.mean_square", "trapezoid on the measured range"]
DEFAULT_GAIN_MARGIN_DB = 6.0
DEFAULT_INTEGRATOR_HZ = 0.1
"""Corner of an integrator added by a strategy when the rig has none to copy."""
MIN_USEFUL_CHANGE_PERCENT = 0.1
"""A corner change must raise the max gain by more than this to be recommended."""
SENSITIVITY_STEP = 1.01
"""Relative step of the central difference of ``d ln g_max / d ln f``."""


@dataclass(frozen=True)
class Attenuation(DictResult):
    """What a gain buys over a band, against the uncontrolled rig.

    Attributes
    ----------
    resonance_peak_db : float
        ``20 log10(max |G| / max |T|)`` over the band: the reduction of the peak
        mobility (positive is a reduction); ``"resonance_peak"`` in :meth:`to_dict`.
    mean_square_db : float
        ``10 log10(int |G|^2 df / int |T|^2 df)``: the reduction of the band
        mean-square velocity under a white-noise force (positive is a reduction);
        ``"mean_square"`` in :meth:`to_dict`.
    band_hz : (float, float)
        The band.
    method : str
        ``"vibstab.response.mean_square"`` (adaptive quadrature) or
        ``"trapezoid on the measured range"`` (a loop with measured blocks).
    """

    resonance_peak_db: float = field(metadata={"json_name": "resonance_peak"})
    mean_square_db: float = field(metadata={"json_name": "mean_square"})
    band_hz: tuple[float, float]
    method: AttenuationMethod


@dataclass(frozen=True)
class Strategy(DictResult):
    """One feedback strategy: the rig's instruments with ``integrators`` integrators."""

    integrators: int
    feedback: Quantity
    si_unit: str
    max_gain_si: float | None
    critical_frequency_hz: float | None
    recommended_gain_si: float | None
    attenuation: Attenuation | None = field(metadata={"json_name": "attenuation_db"})
    note: str


@dataclass(frozen=True)
class CornerChange(DictResult):
    """The max gain after scaling one chain element's corner (or delay) by ``factor``."""

    element: int
    label: str
    parameter: str
    old_value: float
    new_value: float
    factor: float
    max_gain_si: float | None
    change_percent: float | None
    elasticity: float | None
    """``d ln g_max / d ln(parameter)`` at the rig's value."""


@dataclass(frozen=True)
class RigAnalysis(DictResult):
    """The analysis of a rig (see :func:`analyse`).

    :meth:`to_dict` (the JSON of ``vibstab analyse --json``) writes the rig's
    description first, then the fields from ``assessable`` on, with the limits'
    method, gain unit, normalised max gain and stable intervals in SI units beside
    them, the best strategy by its fed-back quantity, the best change without its old
    value, factor and elasticity, and for measured blocks the measured range.
    """

    rig: Rig = field(metadata=SKIP)
    loop: Loop = field(metadata=SKIP)
    limits: StabilityLimits | MeasuredLimits = field(metadata=SKIP)
    assessable: bool
    reason: str
    si_unit: str
    max_gain_si: float | None
    critical_frequency_hz: float | None
    gain_margin_db: float
    recommended_gain: float | None
    recommended_gain_si: float | None
    achieved_gain_margin_db: float | None
    phase_margin_deg: float | None
    damping_ratio: float | None
    mode_frequency_hz: float | None
    settling_time_s: float | None
    attenuation: Attenuation | None = field(metadata={"json_name": "attenuation_db"})
    strategies: tuple[Strategy, ...]
    best_strategy: Strategy | None = field(metadata=SKIP)
    corner_changes: tuple[CornerChange, ...]
    best_change: CornerChange | None = field(metadata=SKIP)

    def __repr__(self) -> str:
        return (f"RigAnalysis(rig={self.rig.name!r}, max_gain_si={self.max_gain_si!r}, "
                f"si_unit={self.si_unit!r}, recommended_gain_si={self.recommended_gain_si!r})")

    def _json_extra(self) -> Iterable[tuple[str, Any, str | None]]:
        rig, loop, lim = self.rig, self.loop, self.limits
        out: list[tuple[str, Any, str | None]] = []
        after = ""
        for key, value in (
            ("rig", rig.name), ("source", rig.source), ("mass_kg", rig.mass_kg),
            ("stiffness_n_per_m", rig.stiffness_n_per_m),
            ("damping_ns_per_m", rig.damping_ns_per_m),
            ("natural_frequency_hz", rig.natural_frequency_hz), ("zeta", loop.plant.zeta),
            ("sensor", rig.sensor), ("feedback", loop.feedback),
            ("chain", [e.label() for e in rig.chain]),
        ):
            out.append((key, value, after))
            after = key
        intervals_si = [[loop.gain_to_si(lo), None if hi is None else loop.gain_to_si(hi)]
                        for lo, hi in lim.stable_gain_intervals]
        out += [
            ("method", lim.method, "reason"),
            ("gain_unit", loop.gain_unit, "si_unit"),
            ("max_gain", lim.max_gain, "gain_unit"),
            ("stable_gain_intervals_si", intervals_si, "attenuation_db"),
            ("best_strategy", None if self.best_strategy is None
             else self.best_strategy.feedback, "strategies"),
        ]
        best = None
        if self.best_change is not None:
            best = {k: v for k, v in self.best_change.to_dict().items()
                    if k not in ("old_value", "factor", "elasticity")}
        out.append(("best_change", best, None))
        if isinstance(lim, MeasuredLimits):
            out.append(("measured_range_hz", lim.frequency_range_hz, None))
            out.append(("gain_checked_up_to_si", loop.gain_to_si(lim.gain_checked_up_to),
                        None))
            out += [("max_gain_si_interval", lim.max_gain_si_interval, None),
                    ("critical_frequency_hz_interval", lim.critical_frequency_hz_interval,
                     None),
                    ("outside", lim.outside, None), ("assumption", lim.assumption, None),
                    ("warnings", list(lim.warnings), None)]
        return out

    def plot(self, comparison: OpenLoopComparison | None = None) -> dict[str, Figure]:
        """The analysis's figures: Nyquist, mobility and Bode (and the measured overlay).

        Parameters
        ----------
        comparison : OpenLoopComparison, optional
            A measured open loop to overlay on the model's Nyquist plot.

        Returns
        -------
        dict of str to matplotlib.figure.Figure
            See :func:`vibstab.rig.plots.figures`; needs matplotlib. The keys are the
            names of the files that ``vibstab analyse --out`` writes, without ``.png``.
        """
        from .plots import figures

        return figures(self, comparison)


def _fin(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def default_band_hz(rig: Rig, limits: StabilityLimits | MeasuredLimits) -> tuple[float, float]:
    """``[0.01 f_n, 100 f_n]`` (the paper's Fig. 2b), inside any measured range."""
    fn = rig.natural_frequency_hz
    lo, hi = 0.01 * fn, 100.0 * fn
    if isinstance(limits, MeasuredLimits):
        a, b = limits.frequency_range
        lo, hi = max(lo, a * fn), min(hi, b * fn)
    return lo, hi


def _mean_square_measured(loop: Loop, gain: float, band: tuple[float, float]) -> float:
    """``int |T|^2 dOmega / int |G|^2 dOmega`` by the trapezoid rule on a dense log grid."""
    from scipy.integrate import trapezoid

    W = _grid(loop, band)
    t = np.abs(loop.closed_loop_mobility(W, gain)) ** 2
    g = np.abs(loop.plant.mobility(W)) ** 2
    return float(trapezoid(t, W) / trapezoid(g, W))


def _grid(loop: Loop, band: tuple[float, float], n: int = 4000) -> FloatArray:
    zeta = loop.plant.zeta
    pts = [np.geomspace(band[0], band[1], n)]
    if zeta < 1.0:
        pts.append(1.0 + zeta * np.tan(np.linspace(-1.5, 1.5, 201)))
    W = np.unique(np.concatenate(pts))
    return np.asarray(W[(band[0] <= W) & (band[1] >= W)])


def attenuation(loop: Loop, gain: float, band_hz: tuple[float, float]) -> Attenuation:
    """Peak and mean-square reduction at normalised ``gain`` over ``band_hz``.

    Parameters
    ----------
    loop : Loop
        The loop, physical plant (analytic or with measured blocks).
    gain : float
        Normalised gain.
    band_hz : (float, float)
        The band in Hz.

    Returns
    -------
    Attenuation

    Notes
    -----
    ``T = G / (1 + g L0)`` is the closed-loop mobility (Eq. 1). For analytic loops the
    mean square is :func:`vibstab.response.mean_square` (uniform weighting: white-noise
    force); with measured blocks, the trapezoid rule on 4000 log-spaced points plus
    a cluster at the plant resonance, inside the measured range.
    """
    fn = loop.plant.natural_frequency_hz
    band = (band_hz[0] / fn, band_hz[1] / fn)
    W = _grid(loop, band)
    peak_g = float(np.max(np.abs(loop.plant.mobility(W))))
    peak_t = float(np.max(np.abs(loop.closed_loop_mobility(W, gain))))
    method: AttenuationMethod
    if loop.is_analytic:
        from ..response import mean_square

        ratio = mean_square(loop, gain, band).ratio
        method = "vibstab.response.mean_square"
    else:
        ratio = _mean_square_measured(loop, gain, band)
        method = "trapezoid on the measured range"
    return Attenuation(band_hz=(float(band_hz[0]), float(band_hz[1])),
                       resonance_peak_db=20.0 * math.log10(peak_g / peak_t),
                       mean_square_db=-10.0 * math.log10(ratio), method=method)


def _recommended(lim: StabilityLimits | MeasuredLimits, gm_db: float) -> float | None:
    if lim.max_gain is None or not math.isfinite(lim.max_gain):
        return None
    return float(lim.max_gain / 10.0 ** (gm_db / 20.0))


def _strategy_chain(rig: Rig, n: int) -> tuple[ChainElement, ...]:
    """The rig's chain with its integrators replaced by ``n`` integrators."""
    integ = [e for e in rig.chain if e.type == "integrator"]
    proto = integ[0] if integ else ChainElement("integrator", "integrator",
                                                 corner_hz=DEFAULT_INTEGRATOR_HZ)
    pos = next((i for i, e in enumerate(rig.chain) if e.type == "integrator"), len(rig.chain))
    rest = [e for e in rig.chain if e.type != "integrator"]
    pos = sum(1 for e in rig.chain[:pos] if e.type != "integrator")
    added = [integ[k] if k < len(integ) else proto for k in range(n)]
    return tuple(rest[:pos] + added + rest[pos:])


def _strategies(rig: Rig, gm_db: float, band_hz: tuple[float, float],
                opts: dict[str, Any] | None = None) -> tuple[Strategy, ...]:
    out = []
    start = QUANTITIES.index(rig.sensor)
    for n in range(len(QUANTITIES) - start):
        r = rig.with_chain(_strategy_chain(rig, n))
        loop = r.loop()
        lim = loop_limits(loop, **(opts or {}))
        g = _recommended(lim, gm_db)
        added = n - rig.integrators
        extra = (f"; {added} integrator(s) added at {DEFAULT_INTEGRATOR_HZ:g} Hz"
                 if added > 0 and rig.integrators == 0 else "")
        if lim.max_gain is not None:
            att = attenuation(loop, g, band_hz) if g is not None else None
            note = "" if g is not None else "stable up to the checked gain only"
        elif isinstance(lim, MeasuredLimits):
            att, note = None, "cannot assess from the measured data"
        else:
            att, note = None, "stable for every gain: the instrumentation does not limit it"
        out.append(Strategy(
            integrators=n, feedback=loop.feedback, si_unit=SI_UNITS[loop.feedback],
            max_gain_si=_fin(lim.max_gain_si),
            critical_frequency_hz=_fin(lim.critical_frequency_hz),
            recommended_gain_si=None if g is None else loop.gain_to_si(g), attenuation=att,
            note=(note + extra).lstrip("; ")))
    return tuple(out)


def _max_gain_with(rig: Rig, i: int, key: str, value: float,
                   opts: dict[str, Any] | None = None) -> float | None:
    e = rig.chain[i]
    chain = list(rig.chain)
    chain[i] = replace(e, corner_hz=value) if key == "corner_hz" else replace(e, seconds=value)
    loop = rig.with_chain(tuple(chain)).loop()
    try:
        lim = loop_limits(loop, **(opts or {}))
    except ModelError:
        return None
    return _fin(lim.max_gain_si)


def _corner_changes(rig: Rig, g0_si: float | None,
                    opts: dict[str, Any] | None = None) -> tuple[CornerChange, ...]:
    out = []
    for i, e in enumerate(rig.chain):
        key = "corner_hz" if e.corner_hz is not None else ("seconds" if e.seconds else None)
        if key is None:
            continue
        x0 = float(getattr(e, key))
        el: float | None = None
        up = _max_gain_with(rig, i, key, x0 * SENSITIVITY_STEP, opts)
        dn = _max_gain_with(rig, i, key, x0 / SENSITIVITY_STEP, opts)
        if up and dn:
            el = math.log(up / dn) / (2.0 * math.log(SENSITIVITY_STEP))
        for factor in (0.5, 2.0):
            g = _max_gain_with(rig, i, key, x0 * factor, opts)
            pct = None if g is None or g0_si is None else 100.0 * (g / g0_si - 1.0)
            out.append(CornerChange(
                element=i + 1, label=e.name or e.type, parameter=key, old_value=x0,
                new_value=x0 * factor, factor=factor, max_gain_si=g, change_percent=pct,
                elasticity=el))
    return tuple(out)


def analyse(
    rig: Rig,
    gain_margin_db: float | None = None,
    band_hz: tuple[float, float] | None = None,
    *,
    outside: Literal["end", "trend", "peak"] = "end",
    strict: bool = False,
) -> RigAnalysis:
    """Analyse a rig: limits, recommended gain, attenuation, strategies, corner changes.

    Parameters
    ----------
    rig : Rig
        The rig (see :func:`~vibstab.rig.load_rig`).
    gain_margin_db : float, optional
        Required gain margin; the rig file's ``[analysis]`` value, else 6 dB.
    band_hz : (float, float), optional
        Band of the attenuation figures; the rig file's, else ``[0.01 f_n, 100 f_n]``
        (the paper's Fig. 2b), inside the measured range if the chain has measured
        blocks.
    outside, strict : optional
        The assumption beyond a measured block's range, and whether to use stated
        bounds only (see :func:`~vibstab.rig.measured_limits`).

    Returns
    -------
    RigAnalysis

    Notes
    -----
    The recommended gain is ``g_max / 10^(GM/20)``: the stable interval starts at 0,
    so its gain margin (``vibstab.margins`` for analytic loops) is GM. The attenuation
    compares the closed-loop mobility ``T = G/(1 + g L0)`` at that gain with the plant
    ``G``. The best strategy is the one whose recommended gain gives the largest band
    mean-square reduction. Corner changes halve and double each corner (and delay)
    and report the new max gain; the elasticity ``d ln g_max / d ln f`` is a central
    difference with a 1 % step.
    """
    gm = gain_margin_db if gain_margin_db is not None else rig.gain_margin_db
    gm = DEFAULT_GAIN_MARGIN_DB if gm is None else float(gm)
    if not (math.isfinite(gm) and gm >= 0.0):
        raise ParameterError("gain_margin_db", gain_margin_db, "a finite number >= 0")
    loop = rig.loop()
    opts: dict[str, Any] = {"outside": outside, "strict": strict}
    lim = loop_limits(loop, **opts)
    band = band_hz if band_hz is not None else rig.band_hz
    band = band if band is not None else default_band_hz(rig, lim)
    if not (0.0 < band[0] < band[1]):
        raise ParameterError("band_hz", band, "two frequencies 0 < low < high")
    if isinstance(lim, MeasuredLimits):
        a, b = (w * rig.natural_frequency_hz for w in lim.frequency_range)
        if band[0] < a * (1 - 1e-9) or band[1] > b * (1 + 1e-9):
            raise ParameterError("band_hz (--band-hz or [analysis] band_hz)", list(band),
                                 f"inside the measured range [{a:.4g}, {b:.4g}] Hz")
        assessable, reason = lim.assessable, lim.reason
    else:
        assessable = True
        reason = ("stable for every gain" if lim.max_gain is None else
                  f"exact ({lim.method}, relative error {lim.accuracy:.1e})")
    g_rec = _recommended(lim, gm)
    gm_got: float | None = None
    pm: float | None = None
    zeta_cl: float | None = None
    f_mode: float | None = None
    settle: float | None = None
    att: Attenuation | None = None
    if g_rec is not None:
        if isinstance(lim, MeasuredLimits):
            from .measured_margins import measured_margins

            factor = lim.gain_margin(g_rec)
            gm_got = None if not factor else 20.0 * math.log10(factor)
            pm = measured_margins(loop, g_rec, limits=lim).phase_margin_deg
        else:
            m = margins(loop, g_rec, lim)
            gm_got, pm = m.gain_margin_db, m.phase_margin_deg
            from ..dynamics import plant_mode  # what the gain buys in damping (issue 9)
            from ..errors import VibstabError

            try:
                mode = plant_mode(loop, g_rec)
            except VibstabError:  # the mode cannot be followed (a very long delay)
                pass
            else:
                zeta_cl = mode.damping_ratio
                f_mode = mode.frequency * loop.plant.natural_frequency_hz
                settle = _fin(mode.settling_time / loop.plant.natural_frequency_hz)
        att = attenuation(loop, g_rec, band)
    strategies = _strategies(rig, gm, band, opts)
    ranked = [s for s in strategies
              if s.attenuation is not None and s.attenuation.mean_square_db > 0.0]
    best = max(ranked, key=lambda s: s.attenuation.mean_square_db  # type: ignore[union-attr]
               ) if ranked else None
    g0_si = _fin(lim.max_gain_si)
    changes = _corner_changes(rig, g0_si, opts) if g0_si is not None else ()
    gains = [c for c in changes if c.change_percent is not None
             and c.change_percent > MIN_USEFUL_CHANGE_PERCENT]
    best_change = max(gains, key=lambda c: c.change_percent or 0.0) if gains else None
    return RigAnalysis(
        rig=rig, loop=loop, limits=lim, assessable=assessable, reason=reason,
        si_unit=loop.si_unit, max_gain_si=g0_si,
        critical_frequency_hz=_fin(lim.critical_frequency_hz), gain_margin_db=gm,
        recommended_gain=g_rec,
        recommended_gain_si=None if g_rec is None else loop.gain_to_si(g_rec),
        achieved_gain_margin_db=_fin(gm_got), phase_margin_deg=pm, damping_ratio=zeta_cl,
        mode_frequency_hz=f_mode, settling_time_s=settle, attenuation=att,
        strategies=strategies, best_strategy=best, corner_changes=changes,
        best_change=best_change,
    )


def _f(x: float | None, fmt: str = ".4g", unit: str = "") -> str:
    if x is None:
        return "n/a"
    return f"{x:{fmt}}" + (f" {unit}" if unit else "")


def _measured_rows(lim: MeasuredLimits, unit: str) -> list[str]:
    """The intervals of a measured limit (digits as the width allows) and its assumption."""
    from .measured_bounds import format_interval

    rows = []
    g_iv, w_iv = lim.max_gain_si_interval, lim.critical_frequency_hz_interval
    if g_iv is not None and lim.max_gain_si is not None:
        rows.append(f"  true max gain in    {format_interval(lim.max_gain_si, *g_iv, unit)}")
    if w_iv is not None and lim.critical_frequency_hz is not None:
        rows.append("  critical in         "
                    + format_interval(lim.critical_frequency_hz, *w_iv, "Hz"))
    import textwrap

    pad = " " * 22
    for head, text in [("  assuming", lim.assumption), *(("  warning", w) for w in lim.warnings)]:
        if text:
            rows += textwrap.wrap(text, 88, initial_indent=f"{head:<22}",
                                  subsequent_indent=pad)
    return rows


def to_text(a: RigAnalysis) -> str:
    """A readable report of the analysis."""
    u = a.si_unit
    rows = [a.rig.describe(), ""]
    if not a.assessable:
        rows.append(f"max gain              {a.reason}")
    elif a.max_gain_si is None:
        rows.append("max gain              none: stable for every gain")
    else:
        rows += [
            f"max gain              {_f(a.max_gain_si, '.6g', u)}  "
            f"({a.loop.gain_unit} = {_f(a.limits.max_gain, '.6g')}; {a.limits.method})",
            f"critical frequency    {_f(a.critical_frequency_hz, '.5g', 'Hz')}",
        ]
    if isinstance(a.limits, MeasuredLimits):
        rows += _measured_rows(a.limits, u)
    if a.recommended_gain_si is not None:
        rows.append(f"recommended gain      {_f(a.recommended_gain_si, '.5g', u)} for a "
                    f"{a.gain_margin_db:g} dB gain margin"
                    + (f" (phase margin {a.phase_margin_deg:.1f} deg)"
                       if a.phase_margin_deg is not None else ""))
        if a.damping_ratio is not None:
            rows.append(f"  closed-loop damping {a.damping_ratio:.4g} (the plant mode, now at "
                        f"{_f(a.mode_frequency_hz, '.4g', 'Hz')}; open loop "
                        f"{a.loop.plant.zeta:.4g}), 2 % settling in "
                        f"{_f(a.settling_time_s, '.4g', 's')}")
        elif not a.loop.is_analytic:
            rows.append("  closed-loop damping needs a model of the measured block(s) "
                        "(fit one with vibstab fit)")
    if a.attenuation is not None:
        at = a.attenuation
        rows.append(f"what it buys          resonance peak {-at.resonance_peak_db:+.2f} dB, "
                    f"mean square {-at.mean_square_db:+.2f} dB over {at.band_hz[0]:.4g} to "
                    f"{at.band_hz[1]:.4g} Hz")
    rows.append("")
    rows.append("strategies (same instruments, integrators adjusted):")
    partial = any(s.attenuation is None and s.max_gain_si is None and "cannot" in s.note
                  for s in a.strategies)
    for s in a.strategies:
        best = ("  <- best" + (" of those assessed" if partial else "")
                if a.best_strategy is s else "")
        if s.attenuation is not None:
            rows.append(f"  {s.integrators} integrator(s), {s.feedback:<12} max "
                        f"{_f(s.max_gain_si, '.4g', s.si_unit):<14} at "
                        f"{_f(s.critical_frequency_hz, '.4g', 'Hz'):<10}: mean square "
                        f"{-s.attenuation.mean_square_db:+.2f} dB, peak "
                        f"{-s.attenuation.resonance_peak_db:+.2f} dB{best}"
                        + (f" ({s.note})" if s.note else ""))
        else:
            rows.append(f"  {s.integrators} integrator(s), {s.feedback:<12} {s.note}")
    if a.corner_changes:
        rows.append("")
        rows.append("corner changes (max gain after the change):")
        for c in a.corner_changes:
            unit = "Hz" if c.parameter == "corner_hz" else "s"
            el = "" if c.elasticity is None else f"  (d ln g/d ln f = {c.elasticity:+.3f})"
            rows.append(f"  {c.element}. {c.label:<28} {c.old_value:g} -> {c.new_value:g} "
                        f"{unit}: {_f(c.max_gain_si, '.4g', u)} "
                        f"({_f(c.change_percent, '+.1f')} %){el if c.factor == 0.5 else ''}")
    if a.best_change is None and a.corner_changes:
        rows.append(f"best change           none: no change above raises the max gain by more "
                    f"than {MIN_USEFUL_CHANGE_PERCENT:g} %")
    if a.best_change is not None:
        c = a.best_change
        rows.append(f"best change           {c.label}: {c.old_value:g} -> {c.new_value:g} "
                    f"{'Hz' if c.parameter == 'corner_hz' else 's'} raises the max gain by "
                    f"{_f(c.change_percent, '.1f')} % to {_f(c.max_gain_si, '.4g', u)}")
    return "\n".join(rows)


__all__ = ["Attenuation", "CornerChange", "RigAnalysis", "Strategy", "analyse",
           "attenuation", "default_band_hz", "to_text"]
