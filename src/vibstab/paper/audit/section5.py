"""Section 5 of the paper: the experimental rig (Figs 8 and 9)."""

from __future__ import annotations

from ...limits import stability_limits
from ...response import mean_square
from .. import figures as F
from ._common import COND, AuditEntry, db
from ._common import lim as cached_limits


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
        g, _ = cached_limits(loop)
        gg = F.RIG_FRACTION * g
        res = db(complex(loop.closed_loop_mobility(1.0, gg)))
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



def claims() -> list[AuditEntry]:
    """The Section 5 entries (Figs 8 and 9)."""
    return _section5()
