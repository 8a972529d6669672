"""
The Section 5 rig analysed in SI units
======================================

The paper's rig: a 2.9 kg mass on two mounts, an accelerometer with a charge amplifier,
a leaky integrator turning acceleration into velocity and a power amplifier. The rig
file shipped with vibstab describes it; :func:`vibstab.rig.analyse` gives the max gain in
N s/m, a gain with a 6 dB margin, and what that gain buys. Its ``plot()`` draws the
figures ``vibstab analyse --out`` writes: the Nyquist locus, the closed-loop mobility at
the recommended gain and the open loop's Bode plot.
"""

import matplotlib.pyplot as plt

from vibstab.rig import analyse, load_rig

rig = load_rig()  # the shipped Section 5 rig file
a = analyse(rig)
print(f"max gain {a.max_gain_si:.5g} {a.si_unit} at {a.critical_frequency_hz:.4g} Hz")
print(f"recommended {a.recommended_gain_si:.5g} {a.si_unit} for a {a.gain_margin_db:g} dB margin")

figures = a.plot()  # {"nyquist": Figure, "mobility": Figure, "bode": Figure}
print("figures:", ", ".join(figures))
plt.show()
