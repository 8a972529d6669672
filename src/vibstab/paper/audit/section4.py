"""Section 4 of the paper: phase-lag by a delay (Eqs 11-19, Table 3, Figs 5 and 6)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np
from scipy import signal as sps

from ..._types import QUANTITIES, Quantity
from ...approximations import table3
from ...limits import stability_limits
from ...loop import make_loop
from .. import figures as F
from ..derive import velocity_delay_series
from ..tables import TableRow
from ._common import COND, FAILS, HOLDS, AuditEntry, lim, pct

_PTS = [(z, t) for z in (0.001, 0.01, 0.05) for t in (0.001, 0.01, 0.1)]


def _residual(fb: Quantity, f: Callable[[float, float, float], float]) -> float:
    """Worst residual of a phase condition ``tan(2 pi tau Omega_c) = f`` over :data:`_PTS`."""
    worst = 0.0
    for z, t in _PTS:
        _, w = lim(make_loop(fb, z, delay=t))
        worst = max(worst, abs(math.tan(2 * math.pi * t * w) - f(z, t, w))
                    / max(1.0, abs(f(z, t, w))))
    return worst


def _errs(fb: Quantity, q: str) -> str:
    """Table 3's formula for ``q`` (``"g"`` or ``"w"``) against the engine at four points."""
    parts = []
    for z, t in ((0.05, 0.1), (0.05, 0.01), (0.001, 0.001), (0.05, 0.001)):
        g, w = lim(make_loop(fb, z, delay=t))
        ap = table3(fb, z, t)
        a = ap.max_gain if q == "g" else ap.critical_frequency
        e = g if q == "g" else w
        assert a is not None
        parts.append(f"zeta={z:g}, tau={t:g}: exact {e:.6g}, formula {a:.6g} "
                     f"({pct(a / e - 1)})")
    return "; ".join(parts)


@dataclass(frozen=True)
class DelayForm:
    """Eq. 16's forms against the exact ``g_max/c_crit`` at one ``(zeta, tau)``.

    Errors are ``form/exact - 1`` of ``1/(8 tau)`` (Eq. 16), ``(1 - 16 tau^2)/(8 tau)``
    (the text after Eq. 15) and the derived ``1/(8 tau) + 2 zeta/pi - 2 tau``.
    """

    zeta: float
    tau: float
    exact: float
    eq16: float
    text15: float
    derived: float

    @property
    def text15_closer(self) -> bool:
        """Whether ``(1 - 16 tau^2)/(8 tau)`` is closer than ``1/(8 tau)``."""
        return abs(self.text15) < abs(self.eq16)


FORM_ZETAS = (0.001, 0.01, 0.05)
FORM_TAUS = (0.001, 0.01, 0.03, 0.1)


@cache
def velocity_delay_forms() -> tuple[DelayForm, ...]:
    """:class:`DelayForm` on the grid ``FORM_ZETAS`` x ``FORM_TAUS``."""
    series = velocity_delay_series()
    out = []
    for z in FORM_ZETAS:
        for t in FORM_TAUS:
            g, _ = lim(make_loop("velocity", z, delay=t))
            out.append(DelayForm(z, t, g, 1 / (8 * t) / g - 1, (1 - 16 * t * t) / (8 * t) / g - 1,
                                 series.max_gain(z, t, order=1) / g - 1))
    return tuple(out)


def _forms_text() -> str:
    forms = velocity_delay_forms()
    closer = [f for f in forms if f.text15_closer]
    rule = [f for f in forms if f.tau > 2 * f.zeta / math.pi]
    same = {(f.zeta, f.tau) for f in closer} == {(f.zeta, f.tau) for f in rule}
    worst = max(forms, key=lambda f: abs(f.derived))
    ex = next(f for f in forms if (f.zeta, f.tau) == (0.05, 0.01))
    series = velocity_delay_series()
    return (
        f"Derived next terms (sympy, vibstab.paper.derive.velocity_delay_series): g_max/c_crit "
        f"= {series.max_gain_text} + O(tau^2), Omega_c = {series.critical_frequency_text} + "
        "O(tau^2). So (1 - 16 tau^2)/(8 tau) = 1/(8 tau) - 2 tau drops the 2 zeta/pi term and is "
        f"closer than 1/(8 tau) at {len(closer)} of {len(forms)} points zeta in "
        f"{{{', '.join(map(str, FORM_ZETAS))}}} x tau in {{{', '.join(map(str, FORM_TAUS))}}}: "
        + ("exactly" if same else "not exactly") + f" those with tau > 2 zeta/pi ({len(rule)}). "
        f"E.g. zeta = 0.05, tau = 0.01: exact {ex.exact:.6g}; 1/(8 tau) {pct(ex.eq16)}, "
        f"(1 - 16 tau^2)/(8 tau) {pct(ex.text15)}, 1/(8 tau) + 2 zeta/pi - 2 tau "
        f"{pct(ex.derived)}. The derived form errs by at most {pct(worst.derived)} on the grid "
        f"(zeta = {worst.zeta:g}, tau = {worst.tau:g}).")


def _acc_lag_text() -> str:
    """The acceleration delay limit against ``1 - 4 tau^2``, computed."""
    parts = []
    for z in (0.001, 0.05):
        g, _ = lim(make_loop("acceleration", z, delay=0.1))
        parts.append(f"zeta = {z:g}: exact {g:.4g}, 1 - 4 tau^2 = 0.96 ({pct(0.96 / g - 1)})")
    return ("At tau = 0.1 the exact limit is near 1 - 4 tau^2 (" + "; ".join(parts)
            + "): the first crossing, at Omega ~ 1/(2 tau), has |L0| = Omega^2/|D| > 1.")


def _dis_lag_text() -> str:
    _, w = lim(make_loop("displacement", 0.05, delay=0.001))
    return (f"zeta = 0.05, tau = 0.001: Omega_c = {w:.4g}, sqrt(1 + zeta/(pi tau)) = "
            f"{math.sqrt(1 + 0.05 / (math.pi * 0.001)):.4g}")


def _eq12_19() -> list[AuditEntry]:
    out = []
    r_acc = _residual("acceleration", lambda z, t, w: -2 * z * w / (1 - w * w))
    r_vel = _residual("velocity", lambda z, t, w: (1 - w * w) / (2 * z * w))
    r_dis = _residual("displacement", lambda z, t, w: -2 * z * w / (1 - w * w))

    out.append(AuditEntry(
        "Eq. 12", "Acceleration feedback with delay: tan(2 pi tau Omega_c) = -2 zeta Omega_c/(1 - "
        "Omega_c^2), and Omega_c ~ 1/(2 tau) for zeta, tau << 1.", COND,
        f"The phase condition holds at the engine's critical frequency to {r_acc:.1g} (relative) "
        f"over 9 points. Omega_c: {_errs('acceleration', 'w')}. Conditions: tau << 1, zeta << 1."))
    out.append(AuditEntry(
        "Eq. 13", "g_max/m ~ 1, assuming 4 tau^2 < 1.", COND,
        f"{_errs('acceleration', 'g')}. {_acc_lag_text()} So the condition is 4 tau^2 << 1, "
        "not 4 tau^2 < 1. Above g/m = 1 the closed loop is of "
        "neutral type and unstable at every frequency band (|L0| -> 1)."))
    out.append(AuditEntry(
        "Eq. 15", "Velocity feedback with delay: tan(2 pi tau Omega_c) = (1 - Omega_c^2)/(2 zeta "
        "Omega_c) and Omega_c ~ 1/(4 tau).", COND,
        f"Phase condition residual {r_vel:.1g}. Omega_c: {_errs('velocity', 'w')}. Conditions: "
        "tau << 1 and zeta << 1 (Omega_c/zeta >> 1)."))
    g_cases = []
    for z, t in ((0.05, 0.01), (0.05, 0.1), (0.01, 0.1)):
        g, _ = lim(make_loop("velocity", z, delay=t))
        f = (1 - 16 * t * t) / (8 * t)
        g_cases.append(f"zeta={z:g}, tau={t:g}: exact g_max/c_crit = {g:.5g}, g_max/c = "
                       f"{g / z:.5g}; (1 - 16 tau^2)/(8 tau) = {f:.5g}")
    out.append(AuditEntry(
        "Eq. 15 (text)", "'the resulting maximum gain is given by g_max/c ~ (1 - 16 tau^2)/8 tau'.",
        FAILS,
        "As written, in g/c, it is wrong by the factor 1/zeta: " + "; ".join(g_cases)
        + ". The expression is g_max/c_crit (the unit of Eq. 16 and Table 3). "
        + _forms_text()))
    out.append(AuditEntry(
        "Eq. 16", "g_max/c_crit ~ 1/(8 tau) if 16 tau^2 << 1.", COND,
        f"{_errs('velocity', 'g')}. Conditions: tau << 1 and zeta << 1 with, to first order, "
        "error (2 tau - 2 zeta/pi)/(1/(8 tau)) = 16 tau^2 - 16 zeta tau/pi; see Eq. 15 "
        "(text) for the derived next terms and where each form is closer."))
    out.append(AuditEntry(
        "Eq. 17", "Displacement feedback with delay: tan(2 pi tau Omega_c) = -2 zeta Omega_c/"
        "(1 - Omega_c^2).", HOLDS,
        f"Exact phase condition: residual {r_dis:.1g} at the engine's critical frequency over "
        "9 points."))
    cases18 = []
    for z, t in ((0.001, 0.1), (0.001, 0.01), (0.01, 0.01), (0.01, 0.001), (0.05, 0.001)):
        _, w = lim(make_loop("displacement", z, delay=t))
        e18 = 1 + z / (2 * math.pi * t)
        cases18.append(f"zeta={z:g}, tau={t:g}: exact {w:.5g}, Eq. 18 {e18:.5g},"
                       f" sqrt(1 + zeta/(pi tau)) = {math.sqrt(1 + z / (math.pi * t)):.5g}")
    out.append(AuditEntry(
        "Eq. 18", "Omega_c ~ 1 + zeta/(2 pi tau) when zeta << 1 and tau << 1.", COND,
        "; ".join(cases18) + ". Conditions: zeta << tau << 1. With zeta and tau both small but "
        "zeta >~ tau the formula fails (Omega_c^2 ~ 1 + zeta/(pi tau) holds instead); the "
        "paper's stated conditions are not sufficient."))
    out.append(AuditEntry(
        "Eq. 19", "g_max/k ~ zeta/(pi tau).", COND,
        f"{_errs('displacement', 'g')}. Conditions: tau << 1 and zeta tau << 1; unlike Eq. 18 it "
        "does not need zeta << tau, since exactly g_max/k = 2 zeta Omega_c/sin(2 pi tau Omega_c)."))
    return out



def _table3(rows: list[TableRow]) -> list[AuditEntry]:
    out = []
    notes = {
        ("acceleration", "g"): "Conditions: 4 tau^2 << 1. " + _acc_lag_text(),
        ("acceleration", "w"): "Conditions: tau << 1, zeta << 1.",
        ("velocity", "g"): "Conditions: 16 tau^2 << 1 and zeta << 1; on where (1 - 16 tau^2)/"
        "(8 tau) is closer, see Eq. 15 (text).",
        ("velocity", "w"): "Conditions: tau << 1 and zeta << 1.",
        ("displacement", "g"): "Conditions: tau << 1 and zeta tau << 1 (it holds whether zeta << "
        "tau or not, because g_max = 2 zeta Omega_c / sin(2 pi tau Omega_c) ~ zeta/(pi tau) "
        "whenever 2 pi tau Omega_c << 1).",
        ("displacement", "w"): "Conditions: zeta << tau << 1, not only zeta, tau << 1. For "
        f"zeta >~ tau the crossing moves above resonance ({_dis_lag_text()}): Omega_c^2 ~ 1 + "
        "zeta/(pi tau), of which 1 + zeta/(2 pi tau) is the first-order expansion.",
    }
    for fb in QUANTITIES:
        cells = [r for r in rows if r.table == "3" and r.feedback == fb]
        for which in ("w", "g"):
            vals: list[tuple[float, float, float]] = []
            worst = 0.0
            for r in cells:
                e = r.relative_error if which == "g" else r.relative_error_critical_frequency
                assert e is not None
                worst = max(worst, abs(e))
                assert r.tau is not None
                vals.append((r.tau, r.zeta, e))
            small = next(e for t, z, e in vals if t == 0.001 and z == 0.001)
            txt = "; ".join(f"tau={t:g}, zeta={z:g}: {pct(e)}" for t, z, e in vals)
            f_g, f_w = {"acceleration": ("g_max/m ~ 1", "Omega_c ~ 1/(2 tau)"),
                        "velocity": ("g_max/c_crit ~ 1/(8 tau)", "Omega_c ~ 1/(4 tau)"),
                        "displacement": ("g_max/k ~ zeta/(pi tau)",
                                         "Omega_c ~ 1 + zeta/(2 pi tau)")}[fb]
            claim = f_g if which == "g" else f_w
            verdict = COND if abs(small) < 1e-2 else FAILS
            if fb == "displacement" and which == "w":
                bad = [e for t, z, e in vals if z > t]
                extra = (f". Where zeta > tau (both << 1) the error reaches "
                         f"{100 * max(abs(b) for b in bad):.3g} %")
                txt += extra
            out.append(AuditEntry(
                "Table 3", f"{fb} feedback with a delay tau: {claim}.", verdict,
                f"Relative error against the engine: {txt}. Worst {100 * worst:.3g} %. "
                + notes[(fb, which)]))
    return out



def _fig5_6() -> list[AuditEntry]:
    z, t = F.ZETA, F.TAU
    mags = {}
    reals = {}
    npeaks = {}
    spacing = 0.0
    W = np.geomspace(0.01, 100.0, 100001)
    for fb in QUANTITIES:
        loop = F.delay_loop(fb, z, t)
        lim = stability_limits(loop)
        assert lim.max_gain is not None
        g = F.FRACTION * lim.max_gain
        L = loop.open_loop(W, g)
        mags[fb] = float(np.max(np.abs(L)))
        reals[fb] = lim.crossings[0].real * g
        y = 20 * np.log10(np.abs(loop.closed_loop_mobility(W, g)))
        peaks = sps.find_peaks(y, prominence=1.0)[0]
        npeaks[fb] = len(peaks)
        if fb == "acceleration":
            spacing = float(np.median(np.diff(W[peaks][W[peaks] > 2.0])))
            g_acc = g
    cross = ", ".join(f"{fb} {reals[fb]:.4f}" for fb in QUANTITIES)
    size = ", ".join(f"{fb} {mags[fb]:.3g}" for fb in QUANTITIES)
    ok = mags["velocity"] > 2 * max(mags["acceleration"], mags["displacement"])
    return [
        AuditEntry(
            "Fig. 5", "At 99.9 % of the max gains all the curves cross the negative real axis "
            "(near -1).", HOLDS,
            f"tau = {t}, zeta = {z}: first crossings at {cross}. The caption says the max gain "
            "is used (curves through -1), the text 99.9 %: the two differ by 0.1 % in gain."),
        AuditEntry(
            "Fig. 5", "The overall magnitude of the Nyquist plot is much larger for velocity "
            "feedback than for displacement or acceleration feedback (read 'much larger' as "
            "more than twice).",
            HOLDS if ok else COND,
            f"Largest |g L0| at 99.9 % of the max gain: {size}. Velocity's is "
            f"{mags['velocity'] / mags['acceleration']:.2g} x acceleration's and "
            f"{mags['velocity'] / mags['displacement']:.2g} x displacement's."),
        AuditEntry(
            "Fig. 6", "With a delay there are many additional resonance frequencies with "
            "acceleration feedback control.", HOLDS if npeaks["acceleration"] > 3 else FAILS,
            "Peaks of the closed-loop mobility (prominence > 1 dB) over 0.01 <= Omega <= 100 "
            f"at 99.9 % of the max gain, tau = {t}: "
            + ", ".join(f"{fb} {npeaks[fb]}" for fb in QUANTITIES)
            + f". With acceleration feedback |g L0| -> g/m = {g_acc:.4g} at high frequency, so "
            f"the delay's phase makes a resonance every 1/tau = {1 / t:g} in Omega (median "
            f"spacing of the acceleration peaks above Omega = 2: {spacing:.4g})."),
    ]



def claims(rows: list[TableRow]) -> list[AuditEntry]:
    """The Section 4 entries in the paper's order; ``rows`` include Table 3."""
    return [*_eq12_19(), *_table3(rows), *_fig5_6()]
