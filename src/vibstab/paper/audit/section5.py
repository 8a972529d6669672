"""Section 5 of the paper: the experimental rig (Figs 8 and 9).

The paper does not give the power amplifier's corner nor the integrators' corners, so
every verdict here is stated over the range of :func:`vibstab.paper.section5.sensitivity`
(power-amplifier high-pass: none, 0.1 to 2 Hz; integrator corner: the cut-off, 0.1 Hz,
1 Hz), with the canonical model of :mod:`vibstab.paper.section5` named.
"""

from __future__ import annotations

from functools import cache

from ...response import mean_square
from .. import section5 as s5
from ._common import COND, FAILS, HOLDS, AuditEntry, db
from ._common import lim as cached_limits

VERY_SMALL = 0.1
"""Reading of 'very small gain' for acceleration feedback: ``g_max/m`` below 0.1, a
control force under a tenth of the plate's inertia force."""
PROFOUND = 2.0
"""Reading of 'profound effect': the max gain changes by more than this factor."""


@cache
def _rows() -> tuple[s5.SensitivityRow, ...]:
    return tuple(s5.sensitivity())


def _pa(x: float | None) -> str:
    return "none" if x is None else f"{x:g} Hz"


def _integ(x: float | None) -> str:
    return "= cut-off" if x is None else f"{x:g} Hz"


def _pick(figures: str) -> list[s5.SensitivityRow]:
    return [r for r in _rows() if r.figures == figures]


def _canonical(rows: list[s5.SensitivityRow]) -> s5.SensitivityRow:
    return next(r for r in rows if r.integrator_hz is None
                and r.power_amp_hz == s5.POWER_AMP_HIGHPASS_HZ.value)


def _ratios() -> dict[tuple[float | None, float | None], float]:
    """``g_max(1 Hz) / g_max(10 Hz)`` of the velocity loop at each (power amp, integrator)."""
    one = {(r.power_amp_hz, r.integrator_hz): r.max_gain_si for r in _pick("fig8b, fig9a")}
    ten = {(r.power_amp_hz, r.integrator_hz): r.max_gain_si for r in _pick("fig8c, fig9b")}
    out = {}
    for key, g1 in one.items():
        g10 = ten[key]
        assert g1 is not None and g10 is not None
        out[key] = g1 / g10
    return out


def _span(values: list[float], fmt: str = ".3g") -> str:
    return f"{min(values):{fmt}} to {max(values):{fmt}}"


def _fig8a() -> list[AuditEntry]:
    rows = _pick("fig8a")
    gains = [r.max_gain for r in rows]
    finite = [g for g in gains if g is not None]
    lo = min(rows, key=lambda r: r.max_gain or float("inf"))
    can = _canonical(rows)
    assert can.max_gain is not None and can.max_gain_si is not None and lo.max_gain is not None
    pl = s5.plant()
    two_za = 2 * pl.zeta * pl.natural_frequency_hz / s5.CUTOFFS_HZ["fig8a"].value
    listing = "; ".join(f"power amplifier {_pa(r.power_amp_hz)}: {r.max_gain:.3g}" for r in rows)
    crosses = len(finite) == len(rows)
    small = lo.max_gain < VERY_SMALL
    return [
        AuditEntry(
            "Fig. 8", "Fig. 8a: the Nyquist plot for acceleration feedback (0.2 Hz cut-off) "
            "crosses the negative real axis.", HOLDS if crosses else FAILS,
            f"The simulated loop (m = 2.9 kg, zeta = {pl.zeta:.3g}, f_n = "
            f"{pl.natural_frequency_hz:.3g} Hz) crosses it, with a finite max gain, at all "
            f"{len(rows)} power-amplifier corners of the sensitivity table: g_max/m = "
            f"{listing}. The experiment itself cannot be checked here."),
        AuditEntry(
            "Fig. 8", "Fig. 8a: it does so 'for very small gain' (the loop becomes unstable at a "
            "very small gain).", HOLDS if small else FAILS,
            f"Read 'very small' as g_max/m < {VERY_SMALL:g} (a control force under a tenth of "
            f"the plate's inertia force). Over the range g_max/m is {_span(finite)}; the "
            f"smallest, {lo.max_gain:.3g} ({lo.max_gain_si:.3g} kg), with a "
            f"{_pa(lo.power_amp_hz)} power amplifier; canonical model "
            f"({_pa(can.power_amp_hz)}): {can.max_gain:.3g} ({can.max_gain_si:.3g} kg). "
            f"Without a power amplifier Table 1's 2 zeta alpha = {two_za:.3g}: the rig's high "
            f"damping (zeta = {pl.zeta:.3g}) keeps the limit near or above the plate's mass."),
    ]


def _fig8bc() -> AuditEntry:
    ratios = _ratios()
    falls = {k: r for k, r in ratios.items() if r > 1.0}
    by_integ = {i: [r for (_, ii), r in ratios.items() if ii == i] for i in s5.INTEGRATOR_CHOICES}
    fixed = [(pa, r) for (pa, i), r in ratios.items() if i == 0.1]
    rises = [pa for pa, r in fixed if r < 1.0]
    can = ratios[(s5.POWER_AMP_HIGHPASS_HZ.value, None)]
    flat = ratios[(0.5, 0.1)]
    parts = "; ".join(f"integrator {_integ(i)}: {_span(v)}" for i, v in by_integ.items())
    verdict = HOLDS if len(falls) == len(ratios) else (COND if falls else FAILS)
    return AuditEntry(
        "Fig. 8", "Figs 8b and c: for velocity feedback the max gain is reduced as the charge "
        "amplifier's cut-off frequency is increased, in qualitative agreement with Table 1.",
        verdict,
        f"Ratio g_max(1 Hz)/g_max(10 Hz) over the sensitivity table (power amplifier none, "
        f"0.1-2 Hz): {parts}. It falls (ratio > 1) at {len(falls)} of {len(ratios)} corner "
        f"pairs; canonical model {can:.3g} x (Table 1's g_max/c_crit ~ alpha: 10 x for two "
        "identical filters). Conditions: the integrator corner must move with the cut-off or "
        "sit at 1 Hz; fixed at 0.1 Hz the limit rises with the cut-off for power-amplifier "
        f"corners {', '.join(_pa(p) for p in rises)} and changes by only "
        f"{100 * abs(1 / flat - 1):.2g} % at 0.5 Hz (ratio {flat:.4g}), because a 10 Hz "
        "high-pass above f_n attenuates the whole loop.")


def _fig8d() -> AuditEntry:
    dis = {(r.power_amp_hz, r.integrator_hz): r.max_gain for r in _pick("fig8d")}
    vel = {(r.power_amp_hz, r.integrator_hz): r.max_gain for r in _pick("fig8b, fig9a")}
    better = [k for k in dis if (dis[k] or 0.0) > (vel[k] or 0.0)]
    d_can = dis[(s5.POWER_AMP_HIGHPASS_HZ.value, None)]
    v_can = vel[(s5.POWER_AMP_HIGHPASS_HZ.value, None)]
    assert d_can is not None and v_can is not None
    return AuditEntry(
        "Fig. 8", "Fig. 8d: with displacement feedback there is better low-frequency stability.",
        COND,
        f"1 Hz cut-off, canonical model: the displacement locus crosses at -1/g_max = "
        f"{-1 / d_can:.4g} (g_max/k = {d_can:.4g}), velocity at {-1 / v_can:.4g} (g_max/c_crit "
        f"= {v_can:.4g}). Displacement's normalised limit is the larger at {len(better)} of "
        f"{len(dis)} corner pairs of the sensitivity table (g_max/k "
        f"{_span([g for g in dis.values() if g])}, g_max/c_crit "
        f"{_span([g for g in vel.values() if g])}). Conditions: compared in normalised units "
        "(g/k vs g/c_crit); with four corners in the displacement loop Table 1 gives "
        "g_max/k ~ 4 independent of alpha, while velocity's limit scales with alpha.")


def _fig9() -> AuditEntry:
    ratios = _ratios()
    profound = [k for k, r in ratios.items() if r > PROFOUND or r < 1 / PROFOUND]
    perf = []
    for figs in ("fig8b, fig9a", "fig8c, fig9b"):
        cut = s5.CUTOFFS_HZ["fig9a" if figs.endswith("9a") else "fig9b"].value
        loop = s5.rig_loop("velocity", cut)
        g, _ = cached_limits(loop)
        res = db(complex(loop.closed_loop_mobility(1.0, s5.FIG9_FRACTION.value * g)))
        fn = loop.plant.natural_frequency_hz
        ms = mean_square(loop, 0.5 * g, (1.0 / fn, 100.0 / fn)).ratio_db
        perf.append(f"{cut:g} Hz: g_max = {loop.gain_to_si(g):.4g} N s/m, response at f_n at "
                    f"99.9 % {res:+.1f} dB, white-noise mean-square change 1-100 Hz at half "
                    f"the max gain {ms:+.1f} dB")
    tied = [r for (_, i), r in ratios.items() if i is None]
    fixed = [r for (_, i), r in ratios.items() if i == 0.1]
    return AuditEntry(
        "Fig. 9", "The charge amplifier's cut-off frequency has a profound effect on the max gain "
        "and hence the performance.", COND,
        "Canonical model: " + "; ".join(perf) + f". Read 'profound' as a change of the max "
        f"gain by more than {PROFOUND:g} x between 1 and 10 Hz: it is, at {len(profound)} of "
        f"{len(ratios)} corner pairs of the sensitivity table (ratio {_span(tied)} with the "
        f"integrator corner at the cut-off, {_span(fixed)} with it fixed at 0.1 Hz). "
        "Conditions: the integrator corner moves with the cut-off (see the Fig. 8 entry).")


def claims() -> list[AuditEntry]:
    """The Section 5 entries (Figs 8 and 9), stated over the assumed-corner range."""
    return [*_fig8a(), _fig8bc(), _fig8d(), _fig9()]
