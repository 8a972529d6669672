"""
Fitting a measured response
===========================

A power amplifier's measured frequency response (the synthetic example shipped with
vibstab) fitted with a band-pass model: a first-order high-pass times a first-order
low-pass, with standard errors from the Jacobian. :meth:`vibstab.rig.FitResult.plot`
draws the data against the fitted model and the residuals.
"""

import matplotlib.pyplot as plt

from vibstab.rig import data_dir, fit_response, read_response

resp = read_response(data_dir() / "power_amp.csv")
fit = fit_response(resp, "highpass+lowpass")
for p in fit.parameters:
    print(f"{p.name} = {p.value:.6g} +/- {p.stderr:.2g}")
for w in fit.warnings:
    print("warning:", w)

fit.plot()
plt.show()
