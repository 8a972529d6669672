"""The time domain against the frequency domain: the loops of Figs 4 and 6 (issue 9).

Not a claim of the paper in words, but what its Figs 4-6 rest on: at 99.9 % of the max
gain the loop is just stable, and it becomes unstable at the max gain. Checked with the
closed-loop poles (the delay treated exactly) and simulated impulse responses
(:mod:`vibstab.paper.timedomain`).
"""

from __future__ import annotations

from ..timedomain import FRACTIONS, LOOPS, onset
from ._common import FAILS, HOLDS, AuditEntry


def claims() -> list[AuditEntry]:
    """One entry: the onset of instability in the time domain at the engine's max gain."""
    parts = []
    ok = True
    worst = 0.0
    for fig in LOOPS:
        o = onset(fig)
        ok &= o.onset_confirmed and all(o.certified)
        worst = max(worst, o.rate_error)
        parts.append(
            f"{fig} (g_max = {o.max_gain:.5g} {o.gain_unit}, {o.duration:.4g} periods): "
            f"fitted {o.fitted_rate[0]:+.4g} / {o.fitted_rate[1]:+.4g}, poles "
            f"{o.pole_rate[0]:+.4g} / {o.pole_rate[1]:+.4g}")
    lo, hi = (f"{100 * f:g} %" for f in FRACTIONS)
    return [AuditEntry(
        "Figs 4 and 6 (time domain)", "The loops of Figs 4-6, drawn at 99.9 % of their max "
        "gains, are stable there and become unstable at the max gain.",
        HOLDS if ok else FAILS,
        f"Impulse response of primary force at {lo} and {hi} of the exact max gain: growth "
        "rate of the displacement peaks over the second half of the run (d ln x/dt per "
        "natural period) against 2 pi Re p of the rightmost closed-loop pole (certified by "
        "the encirclement count): " + "; ".join(parts) + f". Every response decays at {lo} "
        f"and grows at {hi}, so the time-domain onset lies within 0.1 % of the "
        f"frequency-domain limit; fitted and pole rates agree to {worst:.2g} (relative).")]
