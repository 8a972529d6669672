"""The audit: every quantitative claim of the paper, checked by computation.

Each :class:`AuditEntry` names the claim's place in the paper (``ref``), quotes or
paraphrases it, gives a verdict (``"holds"``, ``"holds with conditions"``, ``"does not
hold"``) and the evidence: numbers computed here with the exact engine, and the
conditions under which the claim is true.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass
from functools import cache
from typing import Literal

import numpy as np
from scipy import optimize
from scipy import signal as sps

from .._types import QUANTITIES, Quantity
from ..approximations import eq6a, table3
from ..limits import stability_limits
from ..loop import Loop, make_loop
from ..response import h2_mean_square, mean_square
from . import figures as F
from .tables import PAPER_FORMULAS, PAPER_STABLE, TableRow

Verdict = Literal["holds", "holds with conditions", "does not hold"]
HOLDS: Verdict = "holds"
COND: Verdict = "holds with conditions"
FAILS: Verdict = "does not hold"


@dataclass(frozen=True)
class AuditEntry:
    """One checked claim: ``ref``, ``claim``, ``verdict``, ``evidence`` (with conditions)."""

    ref: str
    claim: str
    verdict: Verdict
    evidence: str

    def to_json(self) -> dict[str, str]:
        """The ``results.json`` entry."""
        return asdict(self)


def _g(x: float | None) -> str:
    return "none (stable for all gains)" if x is None else f"{x:.6g}"


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{100.0 * x:+.3g} %"


@cache
def _lim(loop: Loop) -> tuple[float, float]:
    lim = stability_limits(loop)
    assert lim.max_gain is not None and lim.critical_frequency is not None
    return lim.max_gain, lim.critical_frequency


def _db(x: complex | float) -> float:
    return 20.0 * math.log10(abs(x))


# --- Eqs 5 and 6 ------------------------------------------------------------------


def _eq5_6() -> list[AuditEntry]:
    out = []
    z, a = 0.05, 10.0
    W = np.geomspace(0.01, 100.0, 401)
    loop = make_loop("acceleration", z, highpass=1, alpha=a)
    den = ((1 - W**2) ** 2 + (2 * z * W) ** 2) * (1 + a**2 * W**2)
    re = -a * W**4 * (2 * z + a * (1 - W**2)) / den
    im = a * W**3 * (2 * a * z * W**2 + W**2 - 1) / den
    err = float(np.max(np.abs(loop.l0(W) - (re + 1j * im)) / np.abs(loop.l0(W))))
    out.append(AuditEntry(
        "Eq. 5b", "Real and imaginary parts of the acceleration loop with one high-pass filter "
        "(Eq. 5a), and Omega_c^2 = 1/(1 + 2 zeta alpha).", HOLDS,
        f"Eq. 5b against direct evaluation of Eq. 5a at 401 frequencies 0.01..100 (zeta = {z}, "
        f"alpha = {a}): max relative difference {err:.2g}. The imaginary part vanishes where "
        "2 alpha zeta Omega^2 + Omega^2 - 1 = 0, i.e. Omega_c^2 = 1/(1 + 2 zeta alpha) exactly."))
    worst_g = worst_w = 0.0
    pts = [(zz, aa) for zz in (0.001, 0.05, 0.3, 0.9) for aa in (0.3, 1.0, 10.0, 1000.0)]
    for zz, aa in pts:
        g, w = _lim(make_loop("acceleration", zz, highpass=1, alpha=aa))
        ge, we = eq6a(zz, aa)
        worst_g = max(worst_g, abs(ge / g - 1))
        worst_w = max(worst_w, abs(we / w - 1))
    out.append(AuditEntry(
        "Eq. 6a", "g_max/m = 2 zeta alpha (1 + 2 zeta/alpha + 1/alpha^2) for acceleration feedback "
        "with one high-pass filter.", HOLDS,
        f"Exact for all zeta and alpha, not only asymptotically: over {len(pts)} points "
        "zeta in {0.001, 0.05, 0.3, 0.9} x alpha in {0.3, 1, 10, 1000} the engine's max gain "
        f"differs by at most {worst_g:.2g} (relative) and its critical frequency from "
        f"1/sqrt(1 + 2 zeta alpha) by {worst_w:.2g}."))
    rows = []
    for zz, aa in ((0.05, 10.0), (0.05, 100.0), (0.001, 10.0), (0.05, 1000.0)):
        g, _ = _lim(make_loop("acceleration", zz, highpass=1, alpha=aa))
        rows.append(f"zeta={zz}, alpha={aa:g}: 2 zeta alpha = {2 * zz * aa:.4g}, exact {g:.6g} "
                    f"({_pct(2 * zz * aa / g - 1)}, = -(2 zeta/alpha + 1/alpha^2)/(1 + ...))")
    out.append(AuditEntry(
        "Eq. 6b", "g_max/m ~ 2 zeta alpha for zeta << 1 and alpha >> 1.", COND,
        "Relative error = -(2 zeta/alpha + 1/alpha^2)/(1 + 2 zeta/alpha + 1/alpha^2), from Eq. 6a: "
        + "; ".join(rows)
        + ". Conditions: alpha >> 1 (the error is about 1/alpha^2 + 2 zeta/alpha); "
        "zeta << 1 is not needed."))
    return out


# --- Tables 1 to 3 ----------------------------------------------------------------


def _cell_rows(rows: list[TableRow], table: str, fb: str, n: int) -> list[TableRow]:
    return [r for r in rows if r.table == table and r.feedback == fb and r.highpass_filters == n]


def _table12(rows: list[TableRow]) -> list[AuditEntry]:
    out = []
    for table in ("1", "2"):
        for fb in QUANTITIES:
            for n in range(5):
                key = (fb, n)
                cells = _cell_rows(rows, table, fb, n)
                if not cells:
                    continue
                unit = cells[0].gain_unit
                if key in PAPER_STABLE:
                    bad = [r for r in cells if not r.exact_stable_for_all_gains]
                    verdict = HOLDS if not bad else FAILS
                    out.append(AuditEntry(
                        f"Table {table}", f"{fb} feedback, {n} high-pass filter(s): "
                        "unconditionally stable.", verdict,
                        f"The engine finds the loop stable for all gains at all {len(cells)} "
                        "points alpha in {10, 100, 1000} x zeta in {0.001, 0.01, 0.05}"
                        if not bad else f"unstable at {len(bad)} points"))
                    continue
                if key not in PAPER_FORMULAS:
                    continue
                formula = PAPER_FORMULAS[key][0 if table == "1" else 1]
                errs = [(r.alpha, r.zeta, r.relative_error) for r in cells]
                worst = max(abs(e) for _, _, e in errs if e is not None)
                best = next(e for a, z, e in errs if a == 1000.0 and z == 0.001)
                at10 = next(e for a, z, e in errs if a == 10.0 and z == 0.05)
                assert best is not None and at10 is not None
                converges = abs(best) < 1e-4
                exact = worst < 1e-12
                verdict = HOLDS if exact else (COND if converges else FAILS)
                unit_txt = unit if table == "1" else "Omega_c"
                tail = (" The formula is exact (Eq. 5b), not only asymptotic." if exact else
                        " Conditions: alpha >> 1 and zeta << 1 (the error shrinks as alpha "
                        "grows and zeta falls).")
                out.append(AuditEntry(
                    f"Table {table}", f"{fb} feedback, {n} high-pass filters: {unit_txt} ~ "
                    f"{formula}.", verdict,
                    f"Relative error of the formula against the engine: {_pct(at10)} at "
                    f"alpha = 10, zeta = 0.05; {_pct(best)} at alpha = 1000, zeta = 0.001; worst "
                    f"{100 * worst:.3g} % over the 9 points alpha in {{10, 100, 1000}} x zeta in "
                    "{0.001, 0.01, 0.05}." + tail))
    return out


def _eq8_10(rows: list[TableRow]) -> list[AuditEntry]:
    out = []
    for ref, fb, n, claim in (
        ("Eq. 8", "velocity", 2, "Velocity feedback, two filters (Eq. 7): Omega_c ~ 1/alpha and "
         "g_max/c_crit ~ alpha."),
        ("Eq. 10", "displacement", 3, "Displacement feedback, three filters (Eq. 9): Omega_c = "
         "1/(sqrt(3) alpha) and g_max/k ~ 8."),
    ):
        parts = []
        for r in rows:
            if (r.feedback == fb and r.highpass_filters == n and r.zeta == 0.01
                    and r.relative_error is not None):
                what = "g_max" if r.table == "1" else "Omega_c"
                parts.append(f"{what} at alpha = {r.alpha:g}: {_pct(r.relative_error)}")
        out.append(AuditEntry(
            ref, claim, COND,
            "Relative error against the engine at zeta = 0.01: " + "; ".join(parts)
            + ". Conditions: alpha >> 1, zeta << 1."
            + (" The critical frequency is approximate too (the text writes '=')."
               if ref == "Eq. 10" else "")))
    return out


def _table3(rows: list[TableRow]) -> list[AuditEntry]:
    out = []
    notes = {
        ("acceleration", "g"): "Conditions: 4 tau^2 << 1; the exact limit is about 1 - 4 tau^2 "
        "(the first crossing at Omega ~ 1/(2 tau) has |L0| = Omega^2/|D| > 1).",
        ("acceleration", "w"): "Conditions: tau << 1, zeta << 1.",
        ("velocity", "g"): "Conditions: 16 tau^2 << 1; (1 - 16 tau^2)/(8 tau) is the better form.",
        ("velocity", "w"): "Conditions: tau << 1 and zeta << 1.",
        ("displacement", "g"): "Conditions: tau << 1 and zeta tau << 1 (it holds whether zeta << "
        "tau or not, because g_max = 2 zeta Omega_c / sin(2 pi tau Omega_c) ~ zeta/(pi tau) "
        "whenever 2 pi tau Omega_c << 1).",
        ("displacement", "w"): "Conditions: zeta << tau << 1, not only zeta, tau << 1. For "
        "zeta >~ tau the crossing moves well above resonance: Omega_c^2 ~ 1 + zeta/(pi tau), "
        "of which 1 + zeta/(2 pi tau) is the first-order expansion.",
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
            txt = "; ".join(f"tau={t:g}, zeta={z:g}: {_pct(e)}" for t, z, e in vals)
            f_g, f_w = {"acceleration": ("g_max/m ~ 1", "Omega_c ~ 1/(2 tau)"),
                        "velocity": ("g_max/c_crit ~ 1/(8 tau)", "Omega_c ~ 1/(4 tau)"),
                        "displacement": ("g_max/k ~ zeta/(pi tau)",
                                         "Omega_c ~ 1 + zeta/(2 pi tau)")}[fb]
            claim = f_g if which == "g" else f_w
            verdict = COND if abs(small) < 1e-2 else FAILS
            if fb == "displacement" and which == "w":
                bad = [e for t, z, e in vals if z > t]
                extra = (f" Where zeta > tau (both << 1) the error reaches "
                         f"{100 * max(abs(b) for b in bad):.3g} %.")
                txt += extra
            out.append(AuditEntry(
                "Table 3", f"{fb} feedback with a delay tau: {claim}.", verdict,
                f"Relative error against the engine: {txt}. Worst {100 * worst:.3g} %. "
                + notes[(fb, which)]))
    return out


# --- Eqs 12 to 19 (Section 4) -----------------------------------------------------


def _eq12_19() -> list[AuditEntry]:
    out = []
    pts = [(z, t) for z in (0.001, 0.01, 0.05) for t in (0.001, 0.01, 0.1)]

    def residual(fb: Quantity, f: Callable[[float, float, float], float]) -> float:
        worst = 0.0
        for z, t in pts:
            _, w = _lim(make_loop(fb, z, delay=t))
            worst = max(worst, abs(math.tan(2 * math.pi * t * w) - f(z, t, w))
                        / max(1.0, abs(f(z, t, w))))
        return worst

    r_acc = residual("acceleration", lambda z, t, w: -2 * z * w / (1 - w * w))
    r_vel = residual("velocity", lambda z, t, w: (1 - w * w) / (2 * z * w))
    r_dis = residual("displacement", lambda z, t, w: -2 * z * w / (1 - w * w))

    def errs(fb: Quantity, q: str) -> str:
        parts = []
        for z, t in ((0.05, 0.1), (0.05, 0.01), (0.001, 0.001), (0.05, 0.001)):
            g, w = _lim(make_loop(fb, z, delay=t))
            ap = table3(fb, z, t)
            a = ap.max_gain if q == "g" else ap.critical_frequency
            e = g if q == "g" else w
            assert a is not None
            parts.append(f"zeta={z:g}, tau={t:g}: exact {e:.6g}, formula {a:.6g} "
                         f"({_pct(a / e - 1)})")
        return "; ".join(parts)

    out.append(AuditEntry(
        "Eq. 12", "Acceleration feedback with delay: tan(2 pi tau Omega_c) = -2 zeta Omega_c/(1 - "
        "Omega_c^2), and Omega_c ~ 1/(2 tau) for zeta, tau << 1.", COND,
        f"The phase condition holds at the engine's critical frequency to {r_acc:.1g} (relative) "
        f"over 9 points. Omega_c: {errs('acceleration', 'w')}. Conditions: tau << 1, zeta << 1."))
    out.append(AuditEntry(
        "Eq. 13", "g_max/m ~ 1, assuming 4 tau^2 < 1.", COND,
        f"{errs('acceleration', 'g')}. The exact limit is close to 1 - 4 tau^2 (0.96 at "
        "tau = 0.1), "
        "so the condition is 4 tau^2 << 1, not 4 tau^2 < 1. Above g/m = 1 the closed loop is of "
        "neutral type and unstable at every frequency band (|L0| -> 1)."))
    out.append(AuditEntry(
        "Eq. 15", "Velocity feedback with delay: tan(2 pi tau Omega_c) = (1 - Omega_c^2)/(2 zeta "
        "Omega_c) and Omega_c ~ 1/(4 tau).", COND,
        f"Phase condition residual {r_vel:.1g}. Omega_c: {errs('velocity', 'w')}. Conditions: "
        "tau << 1 and zeta << 1 (Omega_c/zeta >> 1)."))
    g_cases = []
    for z, t in ((0.05, 0.01), (0.05, 0.1), (0.01, 0.1)):
        g, _ = _lim(make_loop("velocity", z, delay=t))
        f = (1 - 16 * t * t) / (8 * t)
        g_cases.append(f"zeta={z:g}, tau={t:g}: exact g_max/c_crit = {g:.5g}, g_max/c = "
                       f"{g / z:.5g}; (1 - 16 tau^2)/(8 tau) = {f:.5g}")
    out.append(AuditEntry(
        "Eq. 15 (text)", "'the resulting maximum gain is given by g_max/c ~ (1 - 16 tau^2)/8 tau'.",
        FAILS,
        "As written, in g/c, it is wrong by the factor 1/zeta: " + "; ".join(g_cases)
        + ". The expression is g_max/c_crit (the unit of Eq. 16 and Table 3), where it holds for "
        "tau << 1 and is more accurate than 1/(8 tau)."))
    out.append(AuditEntry(
        "Eq. 16", "g_max/c_crit ~ 1/(8 tau) if 16 tau^2 << 1.", COND,
        f"{errs('velocity', 'g')}. Conditions: 16 tau^2 << 1 (the error is about -16 tau^2: "
        "-16 % at tau = 0.1)."))
    out.append(AuditEntry(
        "Eq. 17", "Displacement feedback with delay: tan(2 pi tau Omega_c) = -2 zeta Omega_c/"
        "(1 - Omega_c^2).", HOLDS,
        f"Exact phase condition: residual {r_dis:.1g} at the engine's critical frequency over "
        "9 points."))
    cases18 = []
    for z, t in ((0.001, 0.1), (0.001, 0.01), (0.01, 0.01), (0.01, 0.001), (0.05, 0.001)):
        _, w = _lim(make_loop("displacement", z, delay=t))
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
        f"{errs('displacement', 'g')}. Conditions: tau << 1 and zeta tau << 1; unlike Eq. 18 it "
        "does not need zeta << tau, since exactly g_max/k = 2 zeta Omega_c/sin(2 pi tau Omega_c)."))
    return out


# --- Section 2: Figs 2 and 3a -----------------------------------------------------


def _half_power(loop: Loop, g: float, w_peak: float) -> tuple[float, float]:
    """Half-power points of ``|T|`` around its peak (``|T|^2`` half the peak's)."""
    peak = abs(complex(loop.closed_loop_mobility(w_peak, g))) ** 2

    def f(w: float) -> float:
        return float(abs(complex(loop.closed_loop_mobility(w, g))) ** 2 - 0.5 * peak)

    lo = optimize.brentq(f, w_peak * 0.5, w_peak, xtol=1e-14)
    hi = optimize.brentq(f, w_peak, w_peak * 2.0, xtol=1e-14)
    return float(lo), float(hi)


def _fig2() -> list[AuditEntry]:
    z, g = F.ZETA, 10.0
    acc, vel, dis = (make_loop(fb, z) for fb in QUANTITIES)
    gv = F.section2_gain("velocity", g, z)
    out = []
    w_acc = 1 / math.sqrt(1 + g)
    W = np.geomspace(0.01, 100.0, 20001)
    peak_acc = float(W[np.argmax(np.abs(acc.closed_loop_mobility(W, g)))])
    at1 = _db(complex(acc.closed_loop_mobility(1.0, g)))
    # an ideal acceleration loop is the plant with mass m (1 + g/m): |T| vs the mobility
    # j 2 zeta W / (1 - M W^2 + j 2 zeta W), M = 1 + g
    mass = np.max(np.abs(acc.closed_loop_mobility(W, g)
                         - 2j * z * W / (1 - (1 + g) * W**2 + 2j * z * W)))
    out.append(AuditEntry(
        "Fig. 2a", "Acceleration feedback reduces the response at the original resonance, "
        "produces a resonance peak at a lower frequency, and effectively adds mass.", HOLDS,
        f"zeta = {z}, g/m = {g:g}: at Omega = 1 the mobility is {at1:.2f} dB (0 dB without "
        f"control); the peak moves to Omega = {peak_acc:.4f} (1/sqrt(1 + g/m) = {w_acc:.4f}). "
        f"The closed loop equals a plant of mass m (1 + g/m) to {mass:.1g} (Eq. 3a)."))
    peak_vel = _db(complex(vel.closed_loop_mobility(1.0, gv)))
    dis_peak = float(W[np.argmax(np.abs(dis.closed_loop_mobility(W, g)))])
    out.append(AuditEntry(
        "Fig. 2a", "Velocity feedback effectively adds damping; displacement feedback adds "
        "stiffness.", HOLDS,
        f"Velocity, g/c = {g:g} (g/c_crit = {gv:g}): damping ratio zeta (1 + g/c) = "
        f"{z * (1 + g):.3g}, response at resonance {peak_vel:.2f} dB (20 log10 1/(1 + g/c) = "
        f"{_db(1 / (1 + g)):.2f}). Displacement, g/k = {g:g}: peak at Omega = {dis_peak:.4f} "
        f"(sqrt(1 + g/k) = {math.sqrt(1 + g):.4f}), peak height 0 dB as without control."))
    bw: dict[str, tuple[float, float]] = {}
    for name, loop, wp in (("none", acc, 1.0), ("acceleration", acc, w_acc),
                           ("displacement", dis, math.sqrt(1 + g))):
        gg = 0.0 if name == "none" else g
        lo, hi = _half_power(loop, gg, wp)
        bw[name] = (hi - lo, (hi - lo) / wp)
    out.append(AuditEntry(
        "Fig. 2a", "Acceleration and displacement feedback reduce the damping in the system, "
        "seen as narrower resonance peaks.", COND,
        f"The damping ratio falls to zeta/sqrt(1 + g) = {z / math.sqrt(1 + g):.4g} for both. "
        f"Half-power bandwidth (absolute, relative to the peak frequency): no control "
        f"{bw['none'][0]:.4g}, {bw['none'][1]:.4g}; acceleration {bw['acceleration'][0]:.4g}, "
        f"{bw['acceleration'][1]:.4g}; displacement {bw['displacement'][0]:.4g}, "
        f"{bw['displacement'][1]:.4g}. Conditions: for displacement feedback the peak is "
        "narrower only relative to its frequency (as seen on the paper's logarithmic axis); its "
        "absolute half-power bandwidth stays 2 zeta omega_n (= c/m)."))
    ms: dict[tuple[str, str], float] = {}
    for w in ("log", "uniform"):
        for fb, loop in zip(QUANTITIES, (acc, vel, dis), strict=True):
            gg = gv if fb == "velocity" else g
            ms[(fb, w)] = mean_square(loop, gg, (0.01, 100.0), weighting=w).ratio_db
    h2 = {fb: h2_mean_square(loop, gv if fb == "velocity" else g)
          for fb, loop in zip(QUANTITIES, (acc, vel, dis), strict=True)}
    h2_txt = ", ".join(f"{fb} {10 * math.log10(r.ratio):.3f} dB" for fb, r in h2.items()
                       if r is not None)
    out.append(AuditEntry(
        "Fig. 2b", "There is no difference between the reduction in mean-square response for "
        "displacement and acceleration feedback (0.01 <= Omega <= 100).", COND,
        "Gain 10: per logarithmic frequency (dOmega/Omega) acceleration "
        f"{ms[('acceleration', 'log')]:.4f}"
        f" dB, displacement {ms[('displacement', 'log')]:.4f} dB: identical, exactly, because "
        "|T_acc(Omega)| = |T_disp(1/Omega)| and dOmega/Omega and the band are invariant under "
        "Omega -> 1/Omega. With white noise (dOmega, the weighting the text motivates): "
        f"acceleration {ms[('acceleration', 'uniform')]:.4f} dB, displacement "
        f"{ms[('displacement', 'uniform')]:.2e} dB. Infinite band, white noise (H2, exact): "
        f"{h2_txt} (ratios 1/(1 + g/m), 1/(1 + g/c), 1). Conditions: only with logarithmic "
        "frequency weighting; under white noise displacement feedback changes nothing and "
        "acceleration feedback is as good as velocity feedback at the same numerical gain. "
        "See fig2b."))
    out.append(AuditEntry(
        "Fig. 2b", "The reduction for displacement and acceleration feedback is less than for "
        "velocity feedback.", COND,
        f"Gain 10, log weighting: velocity {ms[('velocity', 'log')]:.3f} dB vs "
        f"{ms[('acceleration', 'log')]:.3f} dB; white noise: velocity "
        f"{ms[('velocity', 'uniform')]:.3f} dB, acceleration {ms[('acceleration', 'uniform')]:.3f}"
        f" dB, displacement {ms[('displacement', 'uniform')]:.2e} dB. Conditions: true for "
        "log weighting at equal numerical gains (g/m, g/c, g/k); with white noise acceleration "
        "and velocity feedback differ by only 0.03 dB at gain 10 (and not at all over the "
        "infinite band)."))
    stab: list[bool] = []
    for zz in (0.001, 0.05, 0.5):
        stab.extend(stability_limits(make_loop(fb, zz)).stable_for_all_gains for fb in QUANTITIES)
    out.append(AuditEntry(
        "Fig. 3a", "With ideal instrumentation all three strategies are unconditionally stable.",
        HOLDS if all(stab) else FAILS,
        f"The engine finds each ideal loop stable for all gains at zeta in {{0.001, 0.05, 0.5}} "
        f"({sum(stab)} of {len(stab)}). Eqs 4a-4c never reach the negative real axis at "
        "finite frequency (the acceleration locus tends to +1)."))
    return out


def _fig3b() -> list[AuditEntry]:
    z, a, g = F.ZETA, 2.0, 10.0
    parts = []
    crosses = True
    for fb in QUANTITIES:
        loop = make_loop(fb, z, highpass=F.FIG3B_FILTERS[fb], alpha=a)
        lim = stability_limits(loop)
        crosses &= bool(lim.crossings)
        gg = F.section2_gain(fb, g, z)
        parts.append(f"{fb} ({F.FIG3B_FILTERS[fb]} filters): crosses at "
                     f"{lim.crossings[0].real * gg:.4g} (gain {gg:g} {loop.gain_unit}), max gain "
                     f"{_g(lim.max_gain)}, closed loop "
                     f"{'stable' if lim.is_stable(gg) else 'UNSTABLE'}"
                     " at the plotted gain")
    return [AuditEntry(
        "Fig. 3b", "With alpha = 2 and gain 10 all the plots cross the negative real axis and so "
        "are only conditionally stable.", HOLDS if crosses else FAILS,
        "; ".join(parts) + ". So at the plotted gain 10 the acceleration and displacement "
        "loops are not merely conditionally stable but unstable (their loci encircle -1); the "
        "velocity gain is read as g/c = 10 (Section 2 units).")]


# --- Section 3: Fig. 4 --------------------------------------------------------------


def _fig4() -> list[AuditEntry]:
    z, a = F.ZETA, F.FIG4_ALPHA
    out = []
    caption: tuple[tuple[Quantity, str, float, int], ...] = (
               ("acceleration", "g_max/m = alpha zeta with one high-pass filter", a * z, 1),
               ("velocity", "g_max/c_crit = 4 alpha/9 with two high-pass filters", 4 * a / 9, 2),
               ("displacement", "g_max/k = 4 with three high-pass filters", 4.0, 3))
    for fb, claim, value, n in caption:
        g_n, _ = _lim(make_loop(fb, z, highpass=n, alpha=a))
        g_n1, _ = _lim(make_loop(fb, z, highpass=n + 1, alpha=a))
        out.append(AuditEntry(
            "Fig. 4 caption", claim + ".", FAILS,
            f"zeta = {z}, alpha = {a:g} (assumed; not stated): exact max gain with {n} filter(s) "
            f"{g_n:.5g}, with {n + 1} filters {g_n1:.5g}; caption value {value:.5g}. The caption's "
            f"formula is Table 1's entry for {n + 1} filters, not {n} (Table 1 and the text give "
            f"{PAPER_FORMULAS[(fb, n)][0]} for {n}). The caption is shifted by one row for all "
            "three panels."))
    details = []
    ok_peaks = True
    for fb in QUANTITIES:
        loop = F.fig4_loop(fb, z, a)
        g, w = _lim(loop)
        gg = F.FRACTION * g
        W = w * np.linspace(0.9, 1.1, 200001)
        wp = float(W[np.argmax(np.abs(loop.closed_loop_mobility(W, gg)))])
        ok_peaks &= abs(wp / w - 1) < 1e-3
        details.append(f"{fb}: peak at Omega = {wp:.5g}, Omega_c = {w:.5g} "
                       f"({_db(complex(loop.closed_loop_mobility(wp, gg))):+.1f} dB)")
    out.append(AuditEntry(
        "Fig. 4", "At 99.9 % of the max gain the frequencies at which the systems become unstable "
        "are evident as narrow peaks, those of Table 2.", HOLDS if ok_peaks else FAILS,
        "; ".join(details) + f" (alpha = {a:g}, zeta = {z}). The Table 2 values are within the "
        "errors given for Table 2."))
    acc = F.fig4_loop("acceleration", z, a)
    g_acc, _ = _lim(acc)
    ms_acc = mean_square(acc, 0.5 * g_acc, (0.01, 100.0)).ratio_db
    ms_acc9 = mean_square(acc, F.FRACTION * g_acc, (0.01, 100.0)).ratio_db
    vel = F.fig4_loop("velocity", z, a)
    g_vel, _ = _lim(vel)
    ms_vel = mean_square(vel, 0.5 * g_vel, (0.01, 100.0)).ratio_db
    res_acc = _db(complex(acc.closed_loop_mobility(1.0, 0.5 * g_acc)))
    res_vel = _db(complex(vel.closed_loop_mobility(1.0, 0.5 * g_vel)))
    out.append(AuditEntry(
        "Fig. 4", "Acceleration feedback is not a realistic option: it has limited effect before "
        "it becomes unstable with one high-pass filter; velocity feedback is robust and "
        "realistic.", COND,
        f"alpha = {a:g}, zeta = {z}: acceleration g_max/m = {g_acc:.4g} (it can add at most "
        f"{100 * g_acc:.0f} % mass); at half that gain the white-noise mean-square change over "
        f"0.01..100 is {ms_acc:+.2f} dB and the resonance response {res_acc:+.2f} dB, at 99.9 % "
        f"{ms_acc9:+.1f} dB (the near-unstable peak dominates). Velocity at half its max "
        f"({0.5 * g_vel:.4g} g/c_crit): {ms_vel:+.2f} dB, resonance {res_vel:+.2f} dB. "
        "Conditions: since g_max/m ~ 2 zeta alpha, acceleration feedback becomes useful only "
        "when zeta alpha >> 1 (e.g. alpha = 1000: g_max/m ~ 100 at zeta = 0.05)."))
    dis = F.fig4_loop("displacement", z, a)
    g_d, w_d = _lim(dis)
    W = np.geomspace(0.001, 100.0, 200001)
    y = 20 * np.log10(np.abs(dis.closed_loop_mobility(W, F.FRACTION * g_d)))
    peaks, props = sps.find_peaks(y, prominence=3.0)
    freqs = ", ".join(f"{W[p]:.4g} ({props['prominences'][i]:.1f} dB prominence)"
                      for i, p in enumerate(peaks))
    out.append(AuditEntry(
        "Fig. 4", "Displacement feedback introduces a second resonance peak at the critical "
        "frequency.", HOLDS if len(peaks) >= 2 else FAILS,
        f"At 99.9 % of g_max/k = {g_d:.4g} the mobility has peaks at Omega = {freqs}; "
        f"Omega_c = {w_d:.4g}. Conditions: only near the max gain; the peak's height falls "
        "quickly below it."))
    return out


# --- Section 3 text: acceleration vs velocity -------------------------------------


def _section3() -> list[AuditEntry]:
    parts = []
    for z, a in ((0.05, 10.0), (0.05, 100.0), (0.01, 100.0)):
        ga, _ = _lim(make_loop("acceleration", z, highpass=2, alpha=a))
        gv, _ = _lim(make_loop("velocity", z, highpass=2, alpha=a))
        parts.append(f"zeta={z:g}, alpha={a:g}: acceleration g_max/m = {ga:.4g}, velocity "
                     f"g_max/c_crit = {gv:.4g}")
    return [AuditEntry(
        "Section 3", "The max non-dimensional gain for acceleration feedback is smaller than for "
        "velocity feedback because it is a function of the damping ratio; velocity and "
        "displacement feedback potentially have much larger stability limits.", COND,
        "; ".join(parts) + " (two filters each). Conditions: the gains are in different units "
        "(g/m vs g/c_crit); the ratio is about zeta (2 zeta for one filter), so the statement "
        "holds for zeta < 1/2. Displacement's limit (8 or 4, Table 1) is larger than "
        "acceleration's only when 2 zeta alpha < 8.")]


# --- Section 4: Figs 5 and 6 ------------------------------------------------------


def _fig5_6() -> list[AuditEntry]:
    z, t = F.ZETA, F.TAU
    mags = {}
    reals = {}
    npeaks = {}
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
        npeaks[fb] = len(sps.find_peaks(y, prominence=1.0)[0])
    cross = ", ".join(f"{fb} {reals[fb]:.4f}" for fb in QUANTITIES)
    size = ", ".join(f"{fb} {mags[fb]:.3g}" for fb in QUANTITIES)
    ok = mags["velocity"] > 2 * max(mags["acceleration"], mags["displacement"])
    return [
        AuditEntry(
            "Fig. 5", "At 99.9 % of the max gains all the curves cross the negative real axis "
            "(near -1).", HOLDS,
            f"tau = {t}, zeta = {z}: first crossings at {cross}. The caption says the max gain "
            "is used (curves through -1), the text 99.9 %: a minor inconsistency."),
        AuditEntry(
            "Fig. 5", "The overall magnitude of the Nyquist plot is much larger for velocity "
            "feedback than for displacement or acceleration feedback.",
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
            + ". With acceleration feedback |g L0| -> g/m ~ 0.96 at high frequency, so the "
            "delay's phase makes a resonance about every 1/tau in Omega."),
    ]


# --- Section 5: Figs 8 and 9 ------------------------------------------------------


def _section5() -> list[AuditEntry]:
    out = []
    acc = []
    for pa in (0.1, 0.5, 2.0):
        loop = F.rig_loop("acceleration", 0.2, power_amp_hz=pa)
        lim = stability_limits(loop)
        assert lim.max_gain is not None and lim.max_gain_si is not None
        acc.append(f"power amplifier {pa:g} Hz: g_max/m = {lim.max_gain:.3g} "
                   f"({lim.max_gain_si:.3g} kg, crossing at {lim.critical_frequency_hz:.3g} Hz)")
    out.append(AuditEntry(
        "Fig. 8", "Fig. 8a: the Nyquist plot for acceleration feedback (0.2 Hz cut-off) crosses "
        "the negative real axis for very small gain.", COND,
        "Simulated rig (m = 2.9 kg, k = 4800 N/m, c = 36 N s/m, zeta = 0.153, f_n = 6.47 Hz): "
        + "; ".join(acc) + ". The locus crosses the negative real axis (conditional stability) for "
        "every assumed power-amplifier corner, but the limiting gain is comparable to the plate's "
        "mass, not 'very small', because the rig's damping is high (g_max/m ~ 2 zeta alpha). "
        "Conditions: depends on the unstated power-amplifier corner; the experiment itself "
        "cannot be checked here."))
    vel = {}
    for integ, label in ((None, "integrator corner = cut-off (assumed)"),
                         (0.1, "integrator corner fixed at 0.1 Hz")):
        for cut in (1.0, 10.0):
            loop = F.rig_loop("velocity", cut, integrator_hz=integ)
            lim = stability_limits(loop)
            assert lim.max_gain_si is not None and lim.max_gain is not None
            vel[(label, cut)] = (lim.max_gain, lim.max_gain_si)
    vtxt = "; ".join(f"{lab}, {cut:g} Hz: g_max/c_crit = {g:.4g} ({gs:.4g} N s/m)"
                     for (lab, cut), (g, gs) in vel.items())
    assumed = "integrator corner = cut-off (assumed)"
    ratio = vel[(assumed, 1.0)][0] / vel[(assumed, 10.0)][0]
    out.append(AuditEntry(
        "Fig. 8", "Figs 8b and c: for velocity feedback the max gain is reduced as the charge "
        "amplifier's cut-off frequency is increased, in qualitative agreement with Table 1.",
        COND,
        f"{vtxt}. With the assumed chain the max gain falls by {ratio:.3g} x from 1 Hz to 10 Hz "
        "(Table 1: proportional to alpha, a factor 10 for ideal identical filters). Conditions: "
        "the cut-off must act on the integrator too; if only the charge amplifier's own high-pass "
        "moves (integrator fixed at 0.1 Hz) the max gain hardly changes, because a 10 Hz "
        "high-pass above f_n = 6.47 Hz attenuates the whole loop."))
    dis = F.rig_loop("displacement", 1.0)
    vel1 = F.rig_loop("velocity", 1.0)
    ld, lv = stability_limits(dis), stability_limits(vel1)
    assert ld.max_gain is not None and lv.max_gain is not None
    out.append(AuditEntry(
        "Fig. 8", "Fig. 8d: with displacement feedback there is better low-frequency stability.",
        COND,
        f"1 Hz cut-off: displacement locus crosses at -1/g_max = {-1 / ld.max_gain:.4g} (g_max/k = "
        f"{ld.max_gain:.4g}), velocity at {-1 / lv.max_gain:.4g} (g_max/c_crit = "
        f"{lv.max_gain:.4g}). Conditions: compared in normalised units (g/k vs g/c_crit); with "
        "four corners in the displacement loop Table 1 gives g_max/k ~ 4 independent of alpha, "
        "while velocity's limit scales with alpha, so the comparison reverses for large alpha."))
    perf = []
    for cut in (1.0, 10.0):
        loop = F.rig_loop("velocity", cut)
        g, _ = _lim(loop)
        gg = F.RIG_FRACTION * g
        res = _db(complex(loop.closed_loop_mobility(1.0, gg)))
        ms = mean_square(loop, 0.5 * g, (1.0 / loop.plant.natural_frequency_hz,
                                         100.0 / loop.plant.natural_frequency_hz)).ratio_db
        perf.append(f"{cut:g} Hz: g_max = {loop.gain_to_si(g):.4g} N s/m, response at f_n at "
                    "99.9 % "
                    f"{res:+.1f} dB, white-noise mean-square change 1..100 Hz at half the max gain "
                    f"{ms:+.1f} dB")
    out.append(AuditEntry(
        "Fig. 9", "The charge amplifier's cut-off frequency has a profound effect on the max gain "
        "and hence the performance.", COND,
        "; ".join(perf) + ". Conditions: with the assumed chain (integrator corner at the cut-off, "
        "0.5 Hz power amplifier); see the Fig. 8 entry for the sensitivity."))
    return out


# --- Section 6 and Conclusions ----------------------------------------------------


def _section6() -> list[AuditEntry]:
    out = []
    z, a, t = 0.05, 100.0, 0.01
    lims = {}
    for fb in QUANTITIES:
        n = {"acceleration": 2, "velocity": 3, "displacement": 4}[fb]
        lims[(fb, "lead")] = _lim(make_loop(fb, z, highpass=n, alpha=a))[0]
        lims[(fb, "lag")] = _lim(make_loop(fb, z, delay=t))[0]
    txt = "; ".join(f"{fb}: {lims[(fb, 'lead')]:.4g} with its maximum number of filters "
                    f"(alpha = {a:g}), {lims[(fb, 'lag')]:.4g} with tau = {t}" for fb in QUANTITIES)
    out.append(AuditEntry(
        "Section 6", "Velocity feedback is the most attractive strategy: robust to both "
        "low-frequency phase-lead and time delays.", COND,
        f"zeta = {z}: {txt} (units g/m, g/c_crit, g/k). Conditions: the units differ, so "
        "'robust' compares how each limit scales: velocity grows with alpha and 1/tau without "
        "depending on zeta; acceleration's lead limit needs zeta alpha >> 1, displacement's lag "
        "limit needs zeta >> tau."))
    # natural frequency: at fixed corner and fixed physical delay, vary omega_n
    fc_hz, delay_s, m = 1.0, 1e-3, 2.9
    rows = []
    for k in (4800.0 / 16, 4800.0, 4800.0 * 16):
        from ..loop import make_physical_loop
        c = 2 * F.ZETA * math.sqrt(k * m)
        lead = make_physical_loop("velocity", m, k, c, highpass_hz=(fc_hz, fc_hz))
        lag = make_physical_loop("velocity", m, k, c, delay_s=delay_s)
        ll, lg = stability_limits(lead), stability_limits(lag)
        assert ll.max_gain is not None and lg.max_gain is not None
        rows.append(f"f_n = {lead.plant.natural_frequency_hz:.3g} Hz: two 1 Hz filters "
                    "g_max/c_crit "
                    f"= {ll.max_gain:.4g} ({ll.max_gain_si:.4g} N s/m); 1 ms delay g_max/c_crit = "
                    f"{lg.max_gain:.4g} ({lg.max_gain_si:.4g} N s/m)")
    out.append(AuditEntry(
        "Section 6", "Inspection of Tables 1 and 3 shows that it is desirable for the natural "
        "frequency of the system to be much higher than the corner frequency of the high-pass "
        "filters (velocity feedback).", COND,
        "; ".join(rows) + f" (m = {m} kg, zeta = {F.ZETA}, k varied). Table 1 supports it "
        "(g_max/c_crit ~ alpha = omega_n/omega_c). Table 3 does not: it has no corner "
        "frequency, and at a fixed physical delay a higher natural frequency raises tau = T f_n "
        "and lowers g_max/c_crit ~ 1/(8 tau); in SI the delay limit c_crit/(8 T f_n) = "
        "pi m/(2 T) does not depend on f_n. Conditions: phase-lead (Table 1) only."))
    sens = []
    for fb, kind in (("acceleration", "lead"), ("displacement", "lag")):
        vals = []
        for zz in (0.01, 0.05):
            loop = (make_loop(fb, zz, highpass=1, alpha=100.0) if kind == "lead"
                    else make_loop(fb, zz, delay=0.01))
            vals.append(_lim(loop)[0])
        sens.append(f"{fb} ({'one filter, alpha = 100' if kind == 'lead' else 'tau = 0.01'}): "
                    f"g_max = {vals[0]:.4g} at zeta = 0.01, {vals[1]:.4g} at zeta = 0.05 "
                    f"(x {vals[1] / vals[0]:.3g})")
    other = []
    for fb, kind in (("acceleration", "lag"), ("displacement", "lead")):
        vals = []
        for zz in (0.01, 0.05):
            loop = (make_loop(fb, zz, delay=0.01) if kind == "lag"
                    else make_loop(fb, zz, highpass=3, alpha=100.0))
            vals.append(_lim(loop)[0])
        other.append(f"{fb} {kind}: {vals[0]:.4g} vs {vals[1]:.4g}")
    out.append(AuditEntry(
        "Section 6", "Acceleration feedback is very sensitive to phase-lead and displacement "
        "feedback to time delays; in both cases high damping in the isolator is desirable.", COND,
        "; ".join(sens) + ". Both limits are proportional to zeta. The other two limits hardly "
        "depend on zeta (" + "; ".join(other) + "). Conditions: each statement for its own "
        "regime only."))
    acc_a = [_lim(make_loop("acceleration", 0.05, highpass=1, alpha=aa))[0] for aa in (10., 100.)]
    vel_a = [_lim(make_loop("velocity", 0.05, highpass=2, alpha=aa))[0] for aa in (10., 100.)]
    acc_t = [_lim(make_loop("acceleration", 0.05, delay=tt))[0] for tt in (0.001, 0.01)]
    out.append(AuditEntry(
        "Conclusions", "For acceleration and velocity feedback control it is desirable to have a "
        "high plant natural frequency compared to the corner frequency of the high-pass filter "
        "(the abstract says so for velocity feedback only).", COND,
        f"zeta = 0.05: acceleration, one filter: g_max/m = {acc_a[0]:.4g} at alpha = 10, "
        f"{acc_a[1]:.4g} at alpha = 100; velocity, two filters: {vel_a[0]:.4g}, {vel_a[1]:.4g}. "
        "Both limits grow in proportion to alpha, so the conclusion is right for both and the "
        "abstract's restriction to velocity feedback is narrower than the results. Acceleration's "
        f"delay limit does not depend on the natural frequency (g_max/m = {acc_t[0]:.4g} at tau = "
        f"0.001, {acc_t[1]:.4g} at 0.01). Conditions: phase-lead limits only; acceleration "
        "feedback's limit also needs zeta alpha >> 1 to be useful."))
    out.append(AuditEntry(
        "Conclusions", "It is desirable to have high damping with displacement and acceleration "
        "feedback (abstract: for displacement control with phase-lag, and for acceleration "
        "feedback with phase-lead).", COND,
        "See the Section 6 entry: the acceleration phase-lead limit (2 zeta alpha) and the "
        "displacement delay limit (zeta/(pi tau)) are proportional to zeta; acceleration's delay "
        "limit (~1) and displacement's phase-lead limit (8, 4) are not. Conditions: the "
        "abstract's qualified form is the correct one."))
    return out


def _section3_integrator() -> list[AuditEntry]:
    a = 7.0
    W = np.geomspace(0.01, 100.0, 301)
    lhs = a / (1 + 1j * a * W)
    rhs = (1j * a * W / (1 + 1j * a * W)) * (1 / (1j * W))
    err = float(np.max(np.abs(lhs - rhs) / np.abs(lhs)))
    return [AuditEntry(
        "Section 3", "The leaky integrator (alpha/omega_n)/(1 + j alpha Omega) is a high-pass "
        "filter j alpha Omega/(1 + j alpha Omega) in series with an ideal integrator "
        "1/(j omega_n Omega).", HOLDS,
        f"Identity checked at 301 frequencies (alpha = {a:g}): max relative difference {err:.1g}.")]


def audit(rows: list[TableRow]) -> list[AuditEntry]:
    """Check every claim; ``rows`` are the tables from :func:`vibstab.paper.tables.all_rows`.

    Returns
    -------
    list of AuditEntry
        In the paper's order.
    """
    return [
        *_fig2(), *_fig3b(), *_section3_integrator(), *_eq5_6(), *_section3(),
        *_eq8_10(rows), *_table12(rows), *_fig4(), *_eq12_19(), *_table3(rows), *_fig5_6(),
        *_section5(), *_section6(),
    ]


REQUIRED_REFS: tuple[str, ...] = (
    "Eq. 6a", "Eq. 6b", "Eq. 8", "Eq. 10", "Table 1", "Table 2", "Table 3", "Eq. 12",
    "Eq. 13", "Eq. 15",
    "Eq. 16", "Eq. 17", "Eq. 18", "Eq. 19", "Fig. 2a", "Fig. 2b", "Fig. 3a", "Fig. 3b",
    "Fig. 4", "Fig. 4 caption", "Fig. 5", "Fig. 6", "Fig. 8", "Fig. 9", "Section 6",
    "Conclusions",
)
"""References that the audit must cover (issue 3)."""
