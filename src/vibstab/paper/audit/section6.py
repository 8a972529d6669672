"""Section 6 (Discussion) and the Conclusions of the paper."""

from __future__ import annotations

import math

from ..._types import QUANTITIES, Quantity
from ...limits import stability_limits
from ...loop import make_loop, make_physical_loop
from .. import figures as F
from ._common import COND, AuditEntry, lim, pct


def _section6() -> list[AuditEntry]:
    out = []
    z, a, t = 0.05, 100.0, 0.01
    lims = {}
    for fb in QUANTITIES:
        n = {"acceleration": 2, "velocity": 3, "displacement": 4}[fb]
        lims[(fb, "lead")] = lim(make_loop(fb, z, highpass=n, alpha=a))[0]
        lims[(fb, "lag")] = lim(make_loop(fb, z, delay=t))[0]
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
    return out


def _damping() -> list[AuditEntry]:
    out = []
    sens = []
    pairs: tuple[tuple[Quantity, str], ...] = (("acceleration", "lead"), ("displacement", "lag"))
    for fb, kind in pairs:
        vals = []
        for zz in (0.01, 0.05):
            loop = (make_loop(fb, zz, highpass=1, alpha=100.0) if kind == "lead"
                    else make_loop(fb, zz, delay=0.01))
            vals.append(lim(loop)[0])
        sens.append(f"{fb} ({'one filter, alpha = 100' if kind == 'lead' else 'tau = 0.01'}): "
                    f"g_max = {vals[0]:.4g} at zeta = 0.01, {vals[1]:.4g} at zeta = 0.05 "
                    f"(x {vals[1] / vals[0]:.3g})")
    other = []
    pairs = (("acceleration", "lag"), ("displacement", "lead"))
    for fb, kind in pairs:
        vals = []
        for zz in (0.01, 0.05):
            loop = (make_loop(fb, zz, delay=0.01) if kind == "lag"
                    else make_loop(fb, zz, highpass=3, alpha=100.0))
            vals.append(lim(loop)[0])
        other.append(f"{fb} {kind}: {vals[0]:.4g} vs {vals[1]:.4g} "
                     f"({pct(vals[1] / vals[0] - 1)})")
    out.append(AuditEntry(
        "Section 6", "Acceleration feedback is very sensitive to phase-lead and displacement "
        "feedback to time delays; in both cases high damping in the isolator is desirable.", COND,
        "; ".join(sens) + ". Both limits are proportional to zeta (x 5 for zeta x 5). The "
        "other two limits hardly depend on zeta (zeta x 5: " + "; ".join(other)
        + "). Conditions: each statement for its own regime only."))
    return out


def _conclusions() -> list[AuditEntry]:
    out = []
    acc_a = [lim(make_loop("acceleration", 0.05, highpass=1, alpha=aa))[0] for aa in (10., 100.)]
    vel_a = [lim(make_loop("velocity", 0.05, highpass=2, alpha=aa))[0] for aa in (10., 100.)]
    acc_t = [lim(make_loop("acceleration", 0.05, delay=tt))[0] for tt in (0.001, 0.01)]
    out.append(AuditEntry(
        "Conclusions", "For acceleration and velocity feedback control it is desirable to have a "
        "high plant natural frequency compared to the corner frequency of the high-pass filter "
        "(the abstract says so for velocity feedback only).", COND,
        f"zeta = 0.05: acceleration, one filter: g_max/m = {acc_a[0]:.4g} at alpha = 10, "
        f"{acc_a[1]:.4g} at alpha = 100; velocity, two filters: {vel_a[0]:.4g}, {vel_a[1]:.4g}. "
        f"Both limits grow in proportion to alpha (alpha x 10: x {acc_a[1] / acc_a[0]:.3g} and "
        f"x {vel_a[1] / vel_a[0]:.3g}), so the conclusion is right for both and the "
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


def claims() -> list[AuditEntry]:
    """The Section 6 and Conclusions entries."""
    return [*_section6(), *_damping(), *_conclusions()]
