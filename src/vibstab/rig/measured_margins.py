"""Gain, phase and delay margins of loops with measured blocks, with intervals.

The conventions are those of :func:`vibstab.margins` (and of python-control's
``stability_margins`` for the phase margin): at each gain crossover ``|g L0| = 1``
the phase margin is ``180 deg + angle L0`` wrapped to ``[-180, 180)``, the reported
one is the smallest in absolute value; the delay margin is the smallest extra lag
``(angle L0 + pi) mod 2 pi`` over ``2 pi Omega`` at a crossover (0 when unstable).

Crossovers come from the interpolated data inside the measured range. Outside it,
``|g L0| <= g B`` (the bounds of :func:`~vibstab.rig.measured_limits`): if ``g B >= 1``
on a side, a crossover there cannot be excluded and the phase and delay margins
cannot be assessed. Each margin has an interval under the same assumptions as the
max gain's (:mod:`vibstab.rig.measured_bounds`): a true crossover lies where
``|ln g + ln|L0|| <= d_mag``, and there the phase is within ``d_phase``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._brent import brentq
from .._results import SKIP, DictResult
from .._types import FloatArray
from ..loop import Loop
from . import measured_bounds as mb
from .measured import Measured
from .measured_limits import (
    POINTS_PER_DECADE,
    MeasuredLimits,
    _analytic_factors,
    measured_limits,
    measured_terms,
    split_chain,
)

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class MeasuredMargins(DictResult):
    """Margins of a loop with measured blocks at normalised gain ``gain``.

    Attributes
    ----------
    gain : float
        The normalised gain analysed.
    stable : bool or None
        Whether the closed loop is stable (None: the data cannot tell).
    gain_margin, gain_margin_db : float or None
        Factor (and dB) by which the gain can grow before instability; None when
        unbounded or not decided by the data.
    gain_margin_interval : (float, float) or None
        Its enclosure (from ``MeasuredLimits.max_gain_interval``).
    phase_margin_deg, crossover_frequency, delay_margin : float or None
        As :class:`vibstab.Margins` (normalised ``Omega`` and ``tau``); None when
        ``|g L0| = 1`` nowhere, or when the margins cannot be assessed.
    phase_margin_deg_interval, crossover_frequency_interval, delay_margin_interval
        Enclosures of the true values, or None.
    crossovers : tuple of float
        The interpolated gain crossovers inside the measured range.
    assessable : bool
        Whether every crossover is inside the measured range (phase and delay
        margins decided).
    reason : str
        Why, in words.
    """

    gain: float
    stable: bool | None
    gain_margin: float | None
    gain_margin_db: float | None
    gain_margin_interval: tuple[float, float] | None
    phase_margin_deg: float | None
    phase_margin_deg_interval: tuple[float, float] | None
    crossover_frequency: float | None
    crossover_frequency_interval: tuple[float, float] | None
    delay_margin: float | None
    delay_margin_interval: tuple[float, float] | None
    crossovers: tuple[float, ...]
    assessable: bool
    reason: str
    loop: Loop | None = field(default=None, repr=False, compare=False, metadata=SKIP)

    def _json_extra(self) -> Iterable[tuple[str, Any, str | None]]:
        """SI views for a physical plant: gain, crossover in Hz, delay margin in s."""
        loop = self.loop
        if loop is None or not loop.plant.is_physical:
            return []
        hz = loop.frequency_to_hz
        fn = loop.plant.natural_frequency_hz

        def pair(iv: tuple[float, float] | None, fun: Any) -> tuple[float, float] | None:
            return None if iv is None else (fun(iv[0]), fun(iv[1]))

        return [
            ("gain_si", loop.gain_to_si(self.gain), None),
            ("si_unit", loop.si_unit, None),
            ("crossover_frequency_hz",
             None if self.crossover_frequency is None else hz(self.crossover_frequency), None),
            ("crossover_frequency_hz_interval", pair(self.crossover_frequency_interval, hz),
             None),
            ("delay_margin_s", None if self.delay_margin is None else self.delay_margin / fn,
             None),
            ("delay_margin_s_interval",
             pair(self.delay_margin_interval, lambda t: t / fn), None),
        ]


def _split(loop: Loop) -> tuple[Any, Any, list[Measured], float, float]:
    analytic, measured = split_chain(loop)
    f = _analytic_factors(Loop(loop.plant, loop.feedback, analytic))
    lo = max(m.omega_min for m in measured)
    hi = min(m.omega_max for m in measured)
    return f, measured_terms(f, measured), measured, lo, hi


@dataclass(frozen=True)
class _Candidate:
    """A (possible) gain crossover: its frequency set and margin ranges."""

    w: float | None                      # the interpolated crossover (None: a near miss)
    freq: tuple[float, float]
    pm: tuple[float, float]              # radians
    pm_nominal: float | None
    lag: tuple[float, float]             # delay-margin range (normalised tau)


def _wrap_pm(phase: FloatArray) -> FloatArray:
    return np.asarray(np.mod(phase + 2.0 * math.pi, _TWO_PI) - math.pi)


def _candidate(env: mb.Envelope, u: FloatArray, a: int, b: int, g: float,
               w0: float | None) -> _Candidate:
    """Margin ranges over the run ``a..b`` of the fine grid (edges refined at a crossover)."""
    ln_g = math.log(g)

    def inside(w: float) -> bool:
        _, lm, _, dm = env.at(w)
        return abs(ln_g + lm) <= dm

    w1, w2 = float(env.w[a]), float(env.w[b])
    if w0 is not None:
        if not inside(w1):
            w1 = env.edge(float(env.w[a + 1]) if a + 1 <= b and inside(float(env.w[a + 1]))
                          else w0, w1, inside)
        if not inside(w2):
            w2 = env.edge(float(env.w[b - 1]) if b - 1 >= a and inside(float(env.w[b - 1]))
                          else w0, w2, inside)
    sel = (env.w >= w1) & (env.w <= w2)
    ws = np.concatenate([env.w[sel], [w1, w2]])
    pts = [env.at(float(w)) for w in ws]
    ph = np.array([p[0] for p in pts])
    dp = np.array([p[2] for p in pts])
    ref = float(ph[np.argmin(np.abs(ws - (w0 if w0 is not None else ws[0])))])
    pm_ref = float(_wrap_pm(np.array([ref]))[0])
    pm = pm_ref + (ph - ref)                 # continuous about the reference
    lag = np.mod(ph + math.pi, _TWO_PI)
    wraps = (lag - dp < 0.0) | (lag + dp >= _TWO_PI)
    lag_lo = np.where(wraps, 0.0, lag - dp) / (_TWO_PI * ws)
    lag_hi = (lag + dp) / (_TWO_PI * ws)
    return _Candidate(w0, (w1, w2), (float(np.min(pm - dp)), float(np.max(pm + dp))),
                      pm_ref if w0 is not None else None,
                      (float(np.min(lag_lo)), float(np.max(lag_hi))))


def _candidates(env: mb.Envelope, terms: Any, g: float) -> list[_Candidate]:
    """Crossovers (sign changes of ``ln g + ln|L0|``, refined) and near misses."""
    u = math.log(g) + env.logmag
    near = np.abs(u) <= env.d_logmag
    used = np.zeros(u.size, bool)
    out = []
    sign = np.sign(u)
    for i in np.flatnonzero(sign[:-1] * sign[1:] < 0.0):
        a_w, b_w = float(env.w[i]), float(env.w[i + 1])
        w0 = float(brentq(lambda w: math.log(g) + float(terms.logmag(np.array([w]))[0]),
                          a_w, b_w, xtol=1e-14 * b_w, rtol=1e-14))
        ok = near.copy()
        ok[i] = ok[i + 1] = True
        rng = env.component(ok, w0) or (int(i), int(i) + 1)
        used[rng[0] : rng[1] + 1] = True
        out.append(_candidate(env, u, int(rng[0]), int(rng[1]), g, w0))
    n = int(u.size)
    k = 0
    while k < n:
        if near[k] and not used[k]:
            j = k
            while j + 1 < n and near[j + 1] and not used[j + 1]:
                j += 1
            a, b = max(k - 1, 0), min(j + 1, n - 1)
            out.append(_candidate(env, u, a, b, g, None))
            k = j + 1
        else:
            k += 1
    return out


def _phase_delay(cands: Sequence[_Candidate], stable: bool | None) -> dict[str, Any]:
    real = [c for c in cands if c.w is not None]
    out: dict[str, Any] = {k: None for k in ("pm", "pm_iv", "w", "w_iv", "dm", "dm_iv")}
    if not real:
        return out
    best = min(real, key=lambda c: abs(c.pm_nominal or 0.0))
    assert best.pm_nominal is not None and best.w is not None
    top = max(abs(best.pm[0]), abs(best.pm[1]))
    rivals = [c for c in cands if min(abs(c.pm[0]), abs(c.pm[1])) <= top
              or c.pm[0] <= 0.0 <= c.pm[1]]
    out["pm"] = math.degrees(best.pm_nominal)
    out["pm_iv"] = (math.degrees(min(c.pm[0] for c in rivals)),
                    math.degrees(max(c.pm[1] for c in rivals)))
    out["w"] = best.w
    out["w_iv"] = (min(c.freq[0] for c in rivals), max(c.freq[1] for c in rivals))
    lags = [(c, float(np.mod(c.pm_nominal + 2.0 * math.pi, _TWO_PI))) for c in real
            if c.pm_nominal is not None and c.w is not None]
    dms = [lag / (_TWO_PI * (c.w or 1.0)) for c, lag in lags]
    if stable is False:
        out["dm"], out["dm_iv"] = 0.0, (0.0, 0.0)
    else:
        out["dm"] = min(dms)
        out["dm_iv"] = (min(c.lag[0] for c in cands), min(c.lag[1] for c in real))
    return out


def measured_margins(
    loop: Loop,
    gain: float,
    *,
    limits: MeasuredLimits | None = None,
    points_per_decade: int = POINTS_PER_DECADE,
    **kw: Any,
) -> MeasuredMargins:
    """Gain, phase and delay margins of a loop with measured blocks, with intervals.

    Parameters
    ----------
    loop : Loop
        A loop whose non-analytic blocks are :class:`~vibstab.rig.Measured`.
    gain : float
        Normalised gain (``g/m``, ``g/c_crit`` or ``g/k``), > 0.
    limits : MeasuredLimits, optional
        Precomputed :func:`~vibstab.rig.measured_limits` of ``loop``.
    points_per_decade : int, optional
        As for :func:`~vibstab.rig.measured_limits`.
    **kw
        ``outside``, ``strict``, ``outside_magnitude``: passed to
        :func:`~vibstab.rig.measured_limits`.

    Returns
    -------
    MeasuredMargins

    Notes
    -----
    The gain margin is the stable interval's upper end over ``gain`` (its
    interval from the max gain's). Gain crossovers solve ``ln g + ln|L0| = 0`` on the
    interpolated data (sign changes on a fine grid, Brent's method). A true
    crossover lies in a run of frequencies where ``|ln g + ln|L0|| <= d_mag`` (the
    run around an interpolated one, or a run without one: a near miss), and there
    the phase is within ``d_phase`` of the interpolated phase; the margin intervals
    are the ranges over those runs (the phase margin's over the crossovers that may
    have the smallest absolute margin; the delay margin's lower end over every run,
    its upper end the smallest over the interpolated crossovers).

    Examples
    --------
    >>> import numpy as np
    >>> from vibstab import Loop, Plant, margins
    >>> from vibstab.blocks import Delay
    >>> from vibstab.rig import Measured
    >>> plant = Plant.physical(2.9, 4800.0, 36.0)
    >>> fn = plant.natural_frequency_hz
    >>> f = np.geomspace(0.01, 2e4, 504)
    >>> s = 2j * np.pi * f
    >>> lp = Measured.from_response(f, 1.0 / (1 + s / (2 * np.pi * 1000.0)),
    ...                             natural_frequency_hz=fn, normalise=False)
    >>> loop = Loop(plant, "velocity", (lp, Delay.from_seconds(2e-4, fn)))
    >>> m = measured_margins(loop, 5.0)
    >>> from vibstab import LowPass
    >>> exact = margins(Loop(plant, "velocity", (LowPass.from_corner_hz(1000.0, fn),
    ...                                          Delay.from_seconds(2e-4, fn))), 5.0)
    >>> lo, hi = m.phase_margin_deg_interval
    >>> bool(lo <= exact.phase_margin_deg <= hi), round(m.phase_margin_deg, 2)
    (True, 83.32)
    """
    g = float(gain)
    if not (math.isfinite(g) and g > 0.0):
        from ..errors import ParameterError

        raise ParameterError("gain", gain, "a finite number > 0")
    lim = limits if limits is not None else measured_limits(
        loop, points_per_decade=points_per_decade, **kw)
    _, terms, measured, lo, hi = _split(loop)
    stable = lim.is_stable(g)
    gm = lim.gain_margin(g)
    gm_iv = None
    if stable and lim.max_gain is not None and g < lim.max_gain and lim.max_gain_interval:
        gm_iv = (lim.max_gain_interval[0] / g, lim.max_gain_interval[1] / g)
    env = mb.Envelope.build(terms, mb.sample_errors(measured),
                            mb.search_grid(terms, lo, hi, points_per_decade))
    cands = _candidates(env, terms, g)
    res = _phase_delay(cands, stable)
    out_below, out_above = g * lim.bound_below >= 1.0, g * lim.bound_above >= 1.0
    assessable = not (out_below or out_above)
    fn = loop.plant.natural_frequency_hz if loop.plant.is_physical else None

    def where(w: float) -> str:
        return f"{w * fn:.4g} Hz" if fn is not None else f"Omega = {w:.4g}"

    if assessable:
        reason = (f"{len([c for c in cands if c.w is not None])} gain crossover(s) inside "
                  f"the measured range; beyond it |g L0| <= {g * lim.bound_below:.3g} below "
                  f"and {g * lim.bound_above:.3g} above, so no crossover there")
    else:
        side = "below" if out_below else "above"
        edge = lo if out_below else hi
        reason = (f"cannot assess the phase and delay margins: {side} the measured range "
                  f"(beyond {where(edge)}) |g L0| may reach 1; measure over a wider range")
        res = {k: None for k in res}
    gm_db = None if gm is None else (20.0 * math.log10(gm) if gm > 0 else -math.inf)
    return MeasuredMargins(
        gain=g, stable=stable, gain_margin=gm, gain_margin_db=gm_db,
        gain_margin_interval=gm_iv, phase_margin_deg=res["pm"],
        phase_margin_deg_interval=res["pm_iv"], crossover_frequency=res["w"],
        crossover_frequency_interval=res["w_iv"], delay_margin=res["dm"],
        delay_margin_interval=res["dm_iv"],
        crossovers=tuple(c.w for c in cands if c.w is not None),
        assessable=assessable, reason=reason, loop=loop,
    )


__all__ = ["MeasuredMargins", "measured_margins"]
