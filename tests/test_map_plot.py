"""Plots of stability maps: the figures are built from the data they are given."""

from __future__ import annotations

import numpy as np

from vibstab import table3
from vibstab.maps.dataset import map_dataset
from vibstab.maps.plot import approximation_error, plot_approximation_error, plot_gain_map


def test_gain_map_alpha_zeta():
    ds = map_dataset("velocity", zeta=np.geomspace(1e-3, 0.3, 6), highpass=2,
                     alpha=np.geomspace(1.0, 1e3, 8))
    ax = plot_gain_map(ds)
    assert ax.get_xlabel() == "alpha" and ax.get_ylabel() == "zeta"
    assert ax.get_xscale() == "log"


def test_gain_map_zeta_tau_and_error_bands():
    ds = map_dataset("velocity", zeta=np.geomspace(1e-3, 0.3, 6),
                     tau=np.geomspace(1e-3, 0.3, 7))
    ax = plot_gain_map(ds, x="tau", y="zeta")
    assert ax.get_xlabel() == "tau"
    err = approximation_error(ds)
    z, t = 1e-3, float(ds.tau[0])
    expected = abs(table3("velocity", z, t).max_gain / float(ds.max_gain.isel(zeta=0, tau=0)) - 1)
    assert float(err.isel(zeta=0, tau=0)) == expected
    # Eq. 16 (1/(8 tau)) is within 5 % at the smallest delay and lightest damping
    assert expected < 0.05
    ax = plot_approximation_error(ds)
    assert "paper" in ax.get_title()


def test_no_approximation_for_mixed_chain():
    ds = map_dataset("velocity", zeta=[0.01, 0.1], highpass=1, alpha=[10.0, 100.0],
                     tau=[0.01, 0.1])
    assert np.all(np.isnan(approximation_error(ds).values))
