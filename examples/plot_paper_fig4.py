"""
A paper figure reproduced: Fig. 4b
==================================

Velocity feedback through two high-pass filters (corner ten times below resonance,
``alpha = 10``) is stable only below a finite gain. Driven at 99.9 % of that exact
limit, the closed-loop mobility grows a sharp peak at the critical frequency, well below
the plant's resonance: the instability the paper's Fig. 4b shows.
"""

import matplotlib.pyplot as plt

import vibstab as vs
from vibstab import plot as vplot

loop = vs.make_loop("velocity", zeta=0.05, highpass=2, alpha=10.0)
lim = vs.stability_limits(loop)
print(f"exact max gain g/c_crit = {lim.max_gain:.10g} at Omega = {lim.critical_frequency:.6g}")
ap = lim.approximation
print(f"paper (Tables 1 and 2): {ap.max_gain:g} at {ap.critical_frequency:g}")

fractions = (0.0, 0.1, 0.5, 0.999)
gains = [f * lim.max_gain for f in fractions]
fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
# vibstab.plot.mobility draws on the adaptive grid of vibstab.grids.frequency_grid,
# which resolves the sharp closed-loop peak at 99.9 % of the limit.
labels = ["uncontrolled plant"] + [
    f"{f:g} x max gain (g/c_crit = {g:.3g})"
    for f, g in zip(fractions[1:], gains[1:], strict=True)
]
vplot.mobility(loop, gains, ax=ax, labels=labels)
ax.axvline(lim.critical_frequency, color="0.6", lw=0.8)
ax.set_xlim(0.01, 10.0)
ax.legend(fontsize=8)
ax.set_title("Velocity feedback, two high-pass filters, alpha = 10")
plt.show()
