"""
The Section 5 rig analysed in SI units
======================================

The paper's rig: a 2.9 kg mass on two mounts, an accelerometer with a charge amplifier,
a leaky integrator turning acceleration into velocity and a power amplifier. The rig
file shipped with vibstab describes it; :func:`vibstab.rig.analyse` gives the max gain in
N s/m, a gain with a 6 dB margin, and what that gain buys.
"""

import matplotlib.pyplot as plt
import numpy as np

from vibstab.rig import analyse, load_rig

rig = load_rig()  # the shipped Section 5 rig file
a = analyse(rig)
print(f"max gain {a.max_gain_si:.5g} {a.si_unit} at {a.critical_frequency_hz:.4g} Hz")
print(f"recommended {a.recommended_gain_si:.5g} {a.si_unit} for a {a.gain_margin_db:g} dB margin")

loop = rig.loop()
fn = loop.plant.natural_frequency_hz
f_hz = np.geomspace(0.05, 200.0, 3000)
omega = f_hz / fn
g = loop.gain_from_si(a.recommended_gain_si)
fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
ax.loglog(f_hz, np.abs(loop.plant.mobility(omega)), "k--", label="uncontrolled")
ax.loglog(f_hz, np.abs(loop.closed_loop_mobility(omega, g)),
          label=f"controlled, {a.recommended_gain_si:.4g} {a.si_unit}")
ax.set_xlabel("frequency (Hz)")
ax.set_ylabel("mobility (normalised)")
ax.legend(fontsize=8)
ax.set_title("Section 5 rig: velocity feedback at the recommended gain")
plt.show()
