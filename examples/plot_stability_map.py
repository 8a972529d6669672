"""
A stability map with the approximation's error
==============================================

The exact max gain of velocity feedback through two high-pass filters over a grid of
damping ratios and corner ratios, computed by the vectorised engine, and where the
paper's Table 1 entry holds within 1 %, 5 % and 20 %.
"""

import matplotlib.pyplot as plt
import numpy as np

from vibstab.maps.dataset import map_dataset
from vibstab.maps.plot import plot_approximation_error, plot_gain_map

ds = map_dataset(
    "velocity",
    highpass=2,
    zeta=np.geomspace(1e-3, 0.3, 60),
    alpha=np.geomspace(1.0, 1e3, 80),
)
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
plot_gain_map(ds, ax=ax1)
plot_approximation_error(ds, ax=ax2)
plt.show()
