"""The loops of Figs 4 and 6 in the time domain (issue 9 item 6): simulated growth rates
against closed-loop poles computed here from hand-built polynomials."""

import math

import numpy as np
import pytest

import vibstab as vs
from vibstab.paper import timedomain as T

Z = 0.05


def test_fig4a_onset_against_hand_built_poles():
    o = T.onset("fig4a")
    assert o.onset_confirmed and all(o.certified)
    # Eq. 5a: L0 = -p^2 (a p/(1 + a p)) / (p^2 + 2 zeta p + 1) as N/D, a = 10; s = p
    a = 10.0
    N = np.poly1d([a, 0.0, 0.0, 0.0])
    D = np.poly1d([1.0, 2 * Z, 1.0]) * np.poly1d([a, 1.0])
    g = vs.eq6a(Z, a)[0]  # exact (Eq. 6a)
    assert o.max_gain == pytest.approx(g, rel=1e-12)
    for k, f in enumerate(T.FRACTIONS):
        rightmost = max(np.roots((D + f * g * N).coeffs), key=lambda p: p.real)
        assert o.pole_rate[k] == pytest.approx(2 * math.pi * rightmost.real, rel=1e-6)
        # the simulated peaks grow (decay) at the pole's rate: an independent check of both
        assert o.fitted_rate[k] == pytest.approx(o.pole_rate[k], rel=1e-3)


def test_td_figure_and_audit_entry():
    from vibstab.paper.audit import timedomain as A

    f = T.td_figure("fig4a")
    assert f.id == "td4a" and [p.kind for p in f.panels] == ["semilogy", "linear"]
    env = f.panels[0].curves
    assert env[0].y[-1] < env[0].y[len(env[0].y) // 2]  # 99.9 %: decays
    assert env[1].y[-1] > env[1].y[len(env[1].y) // 2]  # 100.1 %: grows
    # the locus's critical pair sits on the imaginary axis at Omega_c
    crit = f.panels[1].curves[1]
    wc = vs.stability_limits(T.FIGURE_LOOPS["fig4a"]).critical_frequency
    assert abs(crit.x[0]) < 1e-8 and crit.y[0] == pytest.approx(wc, rel=1e-8)
    [entry] = A.claims()
    assert entry.verdict == "holds" and "fig6c" in entry.evidence
