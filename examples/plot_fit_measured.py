"""
Fitting a measured response
===========================

A power amplifier's measured frequency response (the synthetic example shipped with
vibstab) fitted with a band-pass model: a first-order high-pass times a first-order
low-pass, with standard errors from the Jacobian.
"""

import matplotlib.pyplot as plt
import numpy as np

from vibstab.rig import data_dir, fit_response, model_response, read_response

resp = read_response(data_dir() / "power_amp.csv")
fit = fit_response(resp, "highpass+lowpass")
for p in fit.parameters:
    print(f"{p.name} = {p.value:.6g} +/- {p.stderr:.2g}")

f = resp.frequency_hz
model = model_response(fit.model, {p.name: p.value for p in fit.parameters}, f)
fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(6.4, 5.0), layout="constrained")
ax1.loglog(f, np.abs(resp.values), ".", ms=3, label="measured")
ax1.loglog(f, np.abs(model), "-", label="fitted model")
ax1.set_ylabel("magnitude")
ax1.legend(fontsize=8)
ax2.semilogx(f, np.degrees(np.angle(resp.values)), ".", ms=3)
ax2.semilogx(f, np.degrees(np.angle(model)), "-")
ax2.set_ylabel("phase (deg)")
ax2.set_xlabel("frequency (Hz)")
plt.show()
