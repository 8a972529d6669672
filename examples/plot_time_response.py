"""
A time response across the limit
================================

Displacement feedback through a pure delay (``tau = T / T_n = 0.1``) is stable only
below a finite gain. Just below it (99.9 % of the exact max gain) the impulse response
decays, just above it (100.1 %) it grows, and in both cases the envelope follows
``exp(Re p t')`` (``t' = omega_n t``), where ``p`` is the rightmost closed-loop pole,
found with the delay treated exactly (pseudospectral collocation and Newton, certified
against the Nyquist count of the stability engine). So close to the limit the rates
are tiny: the envelope changes by some 40 % over 3,000 natural periods.
"""

import matplotlib.pyplot as plt
import numpy as np

import vibstab as vs

loop = vs.make_loop("displacement", zeta=0.02, delay=0.1)
lim = vs.stability_limits(loop)
print(f"exact max gain g/k = {lim.max_gain:.10g} at Omega = {lim.critical_frequency:.6g}")

fig, (ax_t, ax_env) = plt.subplots(2, 1, figsize=(6.4, 5.6), layout="constrained")
for fraction, colour in ((0.999, "C0"), (1.001, "C3")):
    g = fraction * lim.max_gain
    poles = vs.closed_loop_poles(loop, g, limits=lim)
    p = poles.poles[0]  # rightmost first
    sim = vs.simulate(loop, g, input="impulse", duration=3000.0)
    label = f"{100 * fraction:.1f} % of the max gain"
    start = sim.time <= 20.0
    ax_t.plot(sim.time[start], sim.displacement[start], color=colour, lw=0.8, label=label)
    # Envelope: the largest |x| in each natural period, against exp(Re p t'),
    # with t' = omega_n t = 2 pi t / T_n, fitted through the first periods.
    period = np.floor(sim.time).astype(int)
    peaks = np.zeros(period.max() + 1)
    np.maximum.at(peaks, period, np.abs(sim.displacement))
    t_mid = np.arange(peaks.size) + 0.5
    predicted = np.exp(2.0 * np.pi * p.real * t_mid)
    # after the well-damped modes of the start have died out; the last period is partial
    keep = (t_mid > 100.0) & (t_mid < peaks.size - 1)
    scale = np.median(peaks[keep][:50] / predicted[keep][:50])
    rate = np.polyfit(2.0 * np.pi * t_mid[keep], np.log(peaks[keep]), 1)[0]
    ax_env.semilogy(t_mid[keep], peaks[keep], color=colour, lw=1.0, label=label)
    ax_env.semilogy(t_mid[keep], scale * predicted[keep], "k--", lw=0.8)
    print(f"{fraction:.3f} x max gain: rightmost pole {p:.6g}, stable = {poles.stable}, "
          f"certified = {poles.certified}; envelope's fitted rate {rate:.6g} "
          f"against Re p = {p.real:.6g} ({sim.method})")
ax_t.set_xlabel(r"time $t / T_n$ (natural periods)")
ax_t.set_ylabel(r"displacement $x / x_0$")
ax_t.set_title("Impulse response, displacement feedback with a delay tau = 0.1", fontsize=9)
ax_t.legend(fontsize=8)
ax_env.set_xlabel(r"time $t / T_n$ (natural periods)")
ax_env.set_ylabel(r"peak $|x| / x_0$ per period")
ax_env.set_title("Envelope (solid) and exp(Re p t') of the rightmost pole (dashed)",
                 fontsize=9)
ax_env.legend(fontsize=8)
plt.show()
