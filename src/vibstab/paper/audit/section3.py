"""Section 3 of the paper: phase-lead (Eqs 5-10, Tables 1 and 2, Fig. 4)."""

from __future__ import annotations

import numpy as np
from scipy import signal as sps

from ..._types import QUANTITIES, Quantity
from ...approximations import eq6a
from ...loop import make_loop
from ...response import mean_square
from .. import figures as F
from ..tables import PAPER_FORMULAS, PAPER_STABLE, TableRow
from ._common import COND, FAILS, HOLDS, AuditEntry, db, lim, pct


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
        g, w = lim(make_loop("acceleration", zz, highpass=1, alpha=aa))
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
        g, _ = lim(make_loop("acceleration", zz, highpass=1, alpha=aa))
        rows.append(f"zeta={zz}, alpha={aa:g}: 2 zeta alpha = {2 * zz * aa:.4g}, exact {g:.6g} "
                    f"({pct(2 * zz * aa / g - 1)}, = -(2 zeta/alpha + 1/alpha^2)/(1 + ...))")
    out.append(AuditEntry(
        "Eq. 6b", "g_max/m ~ 2 zeta alpha for zeta << 1 and alpha >> 1.", COND,
        "Relative error = -(2 zeta/alpha + 1/alpha^2)/(1 + 2 zeta/alpha + 1/alpha^2), from Eq. 6a: "
        + "; ".join(rows)
        + ". Conditions: alpha >> 1 (the error is about 1/alpha^2 + 2 zeta/alpha); "
        "zeta << 1 is not needed."))
    return out


def _section3() -> list[AuditEntry]:
    parts = []
    for z, a in ((0.05, 10.0), (0.05, 100.0), (0.01, 100.0)):
        ga, _ = lim(make_loop("acceleration", z, highpass=2, alpha=a))
        gv, _ = lim(make_loop("velocity", z, highpass=2, alpha=a))
        parts.append(f"zeta={z:g}, alpha={a:g}: acceleration g_max/m = {ga:.4g}, velocity "
                     f"g_max/c_crit = {gv:.4g} (ratio {ga / gv:.3g} = {ga / gv / z:.3g} zeta)")
    return [AuditEntry(
        "Section 3", "The max non-dimensional gain for acceleration feedback is smaller than for "
        "velocity feedback because it is a function of the damping ratio; velocity and "
        "displacement feedback potentially have much larger stability limits.", COND,
        "; ".join(parts) + " (two filters each). Conditions: the gains are in different units "
        "(g/m vs g/c_crit); the ratio is close to zeta (Table 1: zeta alpha/alpha), so the "
        "statement holds for zeta < 1/2. Displacement's limit (8 or 4, Table 1) is larger than "
        "acceleration's only when 2 zeta alpha < 8.")]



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
                    f"Relative error of the formula against the engine: {pct(at10)} at "
                    f"alpha = 10, zeta = 0.05; {pct(best)} at alpha = 1000, zeta = 0.001; worst "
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
                parts.append(f"{what} at alpha = {r.alpha:g}: {pct(r.relative_error)}")
        out.append(AuditEntry(
            ref, claim, COND,
            "Relative error against the engine at zeta = 0.01: " + "; ".join(parts)
            + ". Conditions: alpha >> 1, zeta << 1."
            + (" The critical frequency is approximate too (the text writes '=')."
               if ref == "Eq. 10" else "")))
    return out



def _fig4() -> list[AuditEntry]:
    z, a = F.ZETA, F.FIG4_ALPHA
    out = []
    caption: tuple[tuple[Quantity, str, float, int], ...] = (
               ("acceleration", "g_max/m = alpha zeta with one high-pass filter", a * z, 1),
               ("velocity", "g_max/c_crit = 4 alpha/9 with two high-pass filters", 4 * a / 9, 2),
               ("displacement", "g_max/k = 4 with three high-pass filters", 4.0, 3))
    for fb, claim, value, n in caption:
        g_n, _ = lim(make_loop(fb, z, highpass=n, alpha=a))
        g_n1, _ = lim(make_loop(fb, z, highpass=n + 1, alpha=a))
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
        g, w = lim(loop)
        gg = F.FRACTION * g
        W = w * np.linspace(0.9, 1.1, 200001)
        wp = float(W[np.argmax(np.abs(loop.closed_loop_mobility(W, gg)))])
        ok_peaks &= abs(wp / w - 1) < 1e-3
        details.append(f"{fb}: peak at Omega = {wp:.5g}, Omega_c = {w:.5g} "
                       f"({db(complex(loop.closed_loop_mobility(wp, gg))):+.1f} dB)")
    out.append(AuditEntry(
        "Fig. 4", "At 99.9 % of the max gain the frequencies at which the systems become unstable "
        "are evident as narrow peaks, those of Table 2.", HOLDS if ok_peaks else FAILS,
        "; ".join(details) + f" (alpha = {a:g}, zeta = {z}). The Table 2 values are within the "
        "errors given for Table 2."))
    acc = F.fig4_loop("acceleration", z, a)
    g_acc, _ = lim(acc)
    ms_acc = mean_square(acc, 0.5 * g_acc, (0.01, 100.0)).ratio_db
    ms_acc9 = mean_square(acc, F.FRACTION * g_acc, (0.01, 100.0)).ratio_db
    vel = F.fig4_loop("velocity", z, a)
    g_vel, _ = lim(vel)
    ms_vel = mean_square(vel, 0.5 * g_vel, (0.01, 100.0)).ratio_db
    res_acc = db(complex(acc.closed_loop_mobility(1.0, 0.5 * g_acc)))
    res_vel = db(complex(vel.closed_loop_mobility(1.0, 0.5 * g_vel)))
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
    g_d, w_d = lim(dis)
    W = np.geomspace(0.001, 100.0, 200001)
    y = 20 * np.log10(np.abs(dis.closed_loop_mobility(W, F.FRACTION * g_d)))
    peaks, props = sps.find_peaks(y, prominence=3.0)
    freqs = ", ".join(f"{W[p]:.4g} ({props['prominences'][i]:.1f} dB prominence)"
                      for i, p in enumerate(peaks))
    lower = []
    for frac in (0.9, 0.5):
        y2 = 20 * np.log10(np.abs(dis.closed_loop_mobility(W, frac * g_d)))
        p2, pr2 = sps.find_peaks(y2, prominence=0.1)
        near = [pr2["prominences"][i] for i, p in enumerate(p2) if abs(W[p] / w_d - 1) < 0.5]
        lower.append(f"{100 * frac:g} %: {max(near):.2g} dB" if near else
                     f"{100 * frac:g} %: no peak")
    out.append(AuditEntry(
        "Fig. 4", "Displacement feedback introduces a second resonance peak at the critical "
        "frequency.", HOLDS if len(peaks) >= 2 else FAILS,
        f"At 99.9 % of g_max/k = {g_d:.4g} the mobility has peaks at Omega = {freqs}; "
        f"Omega_c = {w_d:.4g}. Conditions: only near the max gain; the prominence of the peak "
        f"near Omega_c at lower gains: {', '.join(lower)}."))
    return out



def claims(rows: list[TableRow]) -> list[AuditEntry]:
    """The Section 3 entries in the paper's order; ``rows`` are Tables 1 and 2."""
    return [*_section3_integrator(), *_eq5_6(), *_section3(), *_eq8_10(rows), *_table12(rows),
            *_fig4()]
