"""Section 2 of the paper: the ideal loops (Figs 2a, 2b, 3a) and Fig. 3b."""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from ..._types import QUANTITIES
from ...limits import stability_limits
from ...loop import Loop, make_loop
from ...response import h2_mean_square, mean_square
from .. import figures as F
from ._common import COND, FAILS, HOLDS, AuditEntry, db, g_text


def _half_power(loop: Loop, g: float, w_peak: float) -> tuple[float, float]:
    """Half-power points of ``|T|`` around its peak (``|T|^2`` half the peak's)."""
    peak = abs(complex(loop.closed_loop_mobility(w_peak, g))) ** 2

    def f(w: float) -> float:
        return float(abs(complex(loop.closed_loop_mobility(w, g))) ** 2 - 0.5 * peak)

    lo = optimize.brentq(f, w_peak * 0.5, w_peak, xtol=1e-14)
    hi = optimize.brentq(f, w_peak, w_peak * 2.0, xtol=1e-14)
    return float(lo), float(hi)


def _ideal() -> tuple[float, float, float, Loop, Loop, Loop]:
    """zeta, gain 10 (g/m, g/c, g/k), velocity's g/c_crit and the three ideal loops."""
    z, g = F.ZETA, 10.0
    acc, vel, dis = (make_loop(fb, z) for fb in QUANTITIES)
    return z, g, F.section2_gain("velocity", g, z), acc, vel, dis


def _fig2a() -> list[AuditEntry]:
    z, g, gv, acc, vel, dis = _ideal()
    out = []
    w_acc = 1 / math.sqrt(1 + g)
    W = np.geomspace(0.01, 100.0, 20001)
    peak_acc = float(W[np.argmax(np.abs(acc.closed_loop_mobility(W, g)))])
    at1 = db(complex(acc.closed_loop_mobility(1.0, g)))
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
    peak_vel = db(complex(vel.closed_loop_mobility(1.0, gv)))
    dis_peak = float(W[np.argmax(np.abs(dis.closed_loop_mobility(W, g)))])
    out.append(AuditEntry(
        "Fig. 2a", "Velocity feedback effectively adds damping; displacement feedback adds "
        "stiffness.", HOLDS,
        f"Velocity, g/c = {g:g} (g/c_crit = {gv:g}): damping ratio zeta (1 + g/c) = "
        f"{z * (1 + g):.3g}, response at resonance {peak_vel:.2f} dB (20 log10 1/(1 + g/c) = "
        f"{db(1 / (1 + g)):.2f}). Displacement, g/k = {g:g}: peak at Omega = {dis_peak:.4f} "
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
    return out


def _fig2b_3a() -> list[AuditEntry]:
    _, g, gv, acc, vel, dis = _ideal()
    out = []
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
        "acceleration feedback is as good as velocity feedback at the same numerical gain "
        f"(velocity {ms[('velocity', 'uniform')]:.4f} dB). See fig2b."))
    out.append(AuditEntry(
        "Fig. 2b", "The reduction for displacement and acceleration feedback is less than for "
        "velocity feedback.", COND,
        f"Gain 10, log weighting: velocity {ms[('velocity', 'log')]:.3f} dB vs "
        f"{ms[('acceleration', 'log')]:.3f} dB; white noise: velocity "
        f"{ms[('velocity', 'uniform')]:.3f} dB, acceleration {ms[('acceleration', 'uniform')]:.3f}"
        f" dB, displacement {ms[('displacement', 'uniform')]:.2e} dB. Conditions: true for "
        "log weighting at equal numerical gains (g/m, g/c, g/k); with white noise acceleration "
        "and velocity feedback differ by only "
        f"{abs(ms[('velocity', 'uniform')] - ms[('acceleration', 'uniform')]):.2g} dB at gain 10 "
        "(and not at all over the infinite band)."))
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
                     f"{g_text(lim.max_gain)}, closed loop "
                     f"{'stable' if lim.is_stable(gg) else 'UNSTABLE'}"
                     " at the plotted gain")
    return [AuditEntry(
        "Fig. 3b", "With alpha = 2 and gain 10 all the plots cross the negative real axis and so "
        "are only conditionally stable.", HOLDS if crosses else FAILS,
        "; ".join(parts) + ". So at the plotted gain 10 the acceleration and displacement "
        "loops are not merely conditionally stable but unstable (their loci encircle -1); the "
        "velocity gain is read as g/c = 10 (Section 2 units).")]



def claims() -> list[AuditEntry]:
    """The Section 2 entries (Figs 2a, 2b, 3a) and Fig. 3b, in the paper's order."""
    return [*_fig2a(), *_fig2b_3a(), *_fig3b()]
