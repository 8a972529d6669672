"""
A paper figure reproduced: Fig. 4b
==================================

Velocity feedback through two high-pass filters (corner ten times below resonance,
``alpha = 10``) is stable only below a finite gain. Driven at 99.9 % of that exact
limit, the closed-loop mobility grows a sharp peak at the critical frequency, well below
the plant's resonance: the instability the paper's Fig. 4b shows.
"""

import matplotlib.pyplot as plt
import numpy as np

import vibstab as vs

loop = vs.make_loop("velocity", zeta=0.05, highpass=2, alpha=10.0)
lim = vs.stability_limits(loop)
print(f"exact max gain g/c_crit = {lim.max_gain:.10g} at Omega = {lim.critical_frequency:.6g}")
print(f"paper (Tables 1 and 2): {lim.approximation.max_gain:g} at {lim.approximation.critical_frequency:g}")

omega = np.geomspace(0.01, 10.0, 4000)
fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
ax.loglog(omega, np.abs(loop.plant.mobility(omega)), "k--", label="uncontrolled plant")
for fraction in (0.1, 0.5, 0.999):
    g = fraction * lim.max_gain
    ax.loglog(omega, np.abs(loop.closed_loop_mobility(omega, g)),
              label=f"{fraction:g} x max gain (g/c_crit = {g:.3g})")
ax.axvline(lim.critical_frequency, color="0.6", lw=0.8)
ax.set_xlabel(r"normalised frequency $\Omega = \omega/\omega_n$")
ax.set_ylabel(r"mobility $|v/f_p|$ (normalised)")
ax.legend(fontsize=8)
ax.set_title("Velocity feedback, two high-pass filters, alpha = 10")
plt.show()
