"""Tables 1 to 3 of the paper: the exact limits converge to the closed forms (issue 2).

Reference: the paper's formulas, typed in here from the text (not from
``vibstab.approximations``, which is checked against them too). Table 1/2 hold for
``alpha >> 1, zeta << 1``; Table 3 for ``tau << 1, zeta << 1``. Where a cell needs
more than the stated assumptions, the test says so and checks the true behaviour:

* Eq. (18), ``Omega_c ~ 1 + zeta/(2 pi tau)`` (displacement, delay), needs
  ``zeta << tau`` as well. For ``zeta, tau -> 0`` at a fixed ratio the exact critical
  frequency tends to ``sqrt(1 + zeta/(pi tau))`` (from ``tan(2 pi tau Omega) =
  2 zeta Omega/(Omega^2 - 1)`` with ``tan x ~ x``), of which Eq. (18) is the first-order
  expansion in ``zeta/tau``. At the issue's point ``zeta = tau = 1e-4`` Eq. (18) is
  off by 0.95 %. Eq. (19), ``g_max/k ~ zeta/(pi tau)``, needs no extra condition: the
  exact gain is ``zeta/(pi tau) * x / sin x`` with ``x = 2 pi tau Omega_c -> 0``.
* The empty cells ("—": acceleration with 3 and 4 filters, velocity with 4) are
  filled by the paper's own procedure: ``n`` filters give
  acceleration ``g/m ~ 2 zeta alpha / n``, ``Omega_c ~ 1/sqrt(1 + 2 zeta alpha / n)``;
  velocity ``Omega_c ~ cot(pi/2n)/alpha``, ``g/c_crit ~ alpha tan(pi/2n) / (2 cos^n(pi/2n))``;
  displacement ``Omega_c ~ cot(pi/n)/alpha``, ``g/k ~ 1/cos^n(pi/n)``. They reproduce
  every filled cell, and they are checked here for the empty ones.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import vibstab as vs

S3 = math.sqrt(3.0)
TABLE_1_2 = {
    # (feedback, n): (g_max(zeta, alpha), Omega_c(zeta, alpha)) as printed in Tables 1, 2
    ("acceleration", 1): (lambda z, a: 2 * z * a, lambda z, a: 1 / math.sqrt(1 + 2 * z * a)),
    ("acceleration", 2): (lambda z, a: z * a, lambda z, a: 1 / math.sqrt(1 + z * a)),
    ("velocity", 2): (lambda z, a: a, lambda z, a: 1 / a),
    ("velocity", 3): (lambda z, a: 4 * a / 9, lambda z, a: S3 / a),
    ("displacement", 3): (lambda z, a: 8.0, lambda z, a: 1 / (S3 * a)),
    ("displacement", 4): (lambda z, a: 4.0, lambda z, a: 1 / a),
}
UNCONDITIONAL = [
    ("acceleration", 0),
    ("velocity", 0),
    ("velocity", 1),
    ("displacement", 0),
    ("displacement", 1),
    ("displacement", 2),
]
EMPTY = [("acceleration", 3), ("acceleration", 4), ("velocity", 4)]
# alpha -> infinity, zeta -> 0 along three paths: zeta alpha = 0.01, 1 and 100
PATHS = {
    "za=1": [(1e2, 1e-2), (1e3, 1e-3), (1e4, 1e-4), (1e5, 1e-5)],
    "za=0.01": [(1e2, 1e-4), (1e3, 1e-5), (1e4, 1e-6), (1e5, 1e-7)],
    "za=100": [(1e4, 1e-2), (1e5, 1e-3), (1e6, 1e-4), (1e7, 1e-5)],
}


def _rel(x: float, ref: float) -> float:
    return abs(x / ref - 1.0)


def generalised(feedback: str, n: int, zeta: float, alpha: float) -> tuple[float, float]:
    """The paper's procedure for ``n`` identical filters (see the module docstring)."""
    if feedback == "acceleration":
        return 2 * zeta * alpha / n, 1 / math.sqrt(1 + 2 * zeta * alpha / n)
    if feedback == "velocity":
        t = math.pi / (2 * n)
        return alpha * math.tan(t) / (2 * math.cos(t) ** n), 1 / (math.tan(t) * alpha)
    t = math.pi / n
    return 1 / math.cos(t) ** n, 1 / (math.tan(t) * alpha)


@pytest.mark.parametrize("cell", list(TABLE_1_2), ids=lambda c: f"{c[0]}-{c[1]}")
def test_table_1_2_cell_within_0p1_percent(cell):
    feedback, n = cell
    g_ref, w_ref = TABLE_1_2[cell]
    z, a = 1e-4, 1e4
    lim = vs.stability_limits(vs.make_loop(feedback, z, highpass=n, alpha=a))
    assert _rel(lim.max_gain, g_ref(z, a)) < 1e-3
    assert _rel(lim.critical_frequency, w_ref(z, a)) < 1e-3
    assert lim.stable_gain_intervals == ((0.0, lim.max_gain),)
    approx = vs.table1_2(feedback, n, z, a)  # lim.approximation is the exact Eq. 6a for n = 1
    assert approx.max_gain == pytest.approx(g_ref(z, a), rel=1e-14)
    assert approx.critical_frequency == pytest.approx(w_ref(z, a), rel=1e-14)


@pytest.mark.parametrize("path", list(PATHS))
@pytest.mark.parametrize("cell", list(TABLE_1_2), ids=lambda c: f"{c[0]}-{c[1]}")
def test_table_1_2_cell_converges(cell, path):
    feedback, n = cell
    g_ref, w_ref = TABLE_1_2[cell]
    errors = []
    for a, z in PATHS[path]:
        lim = vs.stability_limits(vs.make_loop(feedback, z, highpass=n, alpha=a))
        errors.append(
            max(_rel(lim.max_gain, g_ref(z, a)), _rel(lim.critical_frequency, w_ref(z, a)))
        )
    assert all(e2 < e1 for e1, e2 in itertools.pairwise(errors)), errors
    assert errors[-1] < 1e-4
    # the error falls at least as fast as 1/alpha + zeta (a tenfold step each time)
    assert errors[-1] < 2e-2 * errors[0]


@pytest.mark.parametrize("cell", UNCONDITIONAL, ids=lambda c: f"{c[0]}-{c[1]}")
@pytest.mark.parametrize(("alpha", "zeta"), [(2.0, 0.05), (1e4, 1e-4), (1.1, 0.7)])
def test_unconditionally_stable_cells(cell, alpha, zeta):
    feedback, n = cell
    loop = vs.make_loop(feedback, zeta, highpass=n, alpha=alpha)
    lim = vs.stability_limits(loop)
    assert lim.stable_for_all_gains
    assert lim.max_gain is None and lim.stable_gain_intervals == ((0.0, None),)
    assert lim.approximation.stable_for_all_gains
    # independent: the closed-loop characteristic polynomial is Hurwitz at every gain
    num, den = loop.tf()
    for g in np.geomspace(1e-3, 1e6, 19):
        assert np.max(np.roots(np.polyadd(den, g * num)).real) < 0.0


@pytest.mark.parametrize("cell", EMPTY, ids=lambda c: f"{c[0]}-{c[1]}")
def test_empty_cells_follow_the_papers_procedure(cell):
    feedback, n = cell
    assert vs.table1_2(feedback, n, 1e-3, 1e3) is None
    for a, z in PATHS["za=1"][2:] + PATHS["za=100"][2:]:
        lim = vs.stability_limits(vs.make_loop(feedback, z, highpass=n, alpha=a))
        g, w = generalised(feedback, n, z, a)
        assert _rel(lim.max_gain, g) < 1e-3
        assert _rel(lim.critical_frequency, w) < 1e-3


@pytest.mark.parametrize("cell", list(TABLE_1_2), ids=lambda c: f"{c[0]}-{c[1]}")
def test_generalised_procedure_reproduces_the_filled_cells(cell):
    g_ref, w_ref = TABLE_1_2[cell]
    for z, a in [(1e-3, 1e3), (0.3, 7.0)]:
        g, w = generalised(*cell, z, a)
        assert g == pytest.approx(g_ref(z, a), rel=1e-14)
        assert w == pytest.approx(w_ref(z, a), rel=1e-14)


def test_figure_4_captions_disagree_with_table_1():
    """Fig. 4's caption says ``g_max/m = alpha zeta`` for one filter and ``4 alpha/9`` for
    two; the exact limits follow Table 1 (``2 zeta alpha`` and ``alpha``): caption typos."""
    z, a = 1e-4, 1e4
    acc = vs.stability_limits(vs.make_loop("acceleration", z, highpass=1, alpha=a)).max_gain
    vel = vs.stability_limits(vs.make_loop("velocity", z, highpass=2, alpha=a)).max_gain
    assert _rel(acc, 2 * z * a) < 1e-6 and _rel(acc, z * a) > 0.9
    assert _rel(vel, a) < 1e-6 and _rel(vel, 4 * a / 9) > 1.0


# --- Table 3: a pure delay ------------------------------------------------------------------

TABLE_3 = {
    "acceleration": (lambda z, t: 1.0, lambda z, t: 1 / (2 * t)),  # Eqs 12, 13
    "velocity": (lambda z, t: 1 / (8 * t), lambda z, t: 1 / (4 * t)),  # Eqs 15, 16
    "displacement": (lambda z, t: z / (math.pi * t), lambda z, t: 1 + z / (2 * math.pi * t)),
}
DELAY_PATH = [(1e-2, 1e-2), (1e-3, 1e-3), (1e-4, 1e-4), (1e-5, 1e-5)]  # (zeta, tau)
# Eq. 18 needs zeta << tau: along this path zeta/tau -> 0
DELAY_PATH_18 = [(1e-3, 1e-2), (1e-5, 1e-3), (1e-7, 1e-4), (1e-9, 1e-5)]


def _delay_limits(feedback: str, zeta: float, tau: float) -> vs.StabilityLimits:
    lim = vs.stability_limits(vs.make_loop(feedback, zeta, delay=tau))
    assert lim.method == "bracketing" and lim.gain_checked_up_to is None
    return lim


@pytest.mark.parametrize("feedback", ["acceleration", "velocity"])
def test_table_3_converges(feedback):
    g_ref, w_ref = TABLE_3[feedback]
    errors = []
    for z, t in DELAY_PATH:
        lim = _delay_limits(feedback, z, t)
        errors.append(
            max(_rel(lim.max_gain, g_ref(z, t)), _rel(lim.critical_frequency, w_ref(z, t)))
        )
        assert lim.approximation.max_gain == pytest.approx(g_ref(z, t), rel=1e-14)
    assert all(e2 < e1 for e1, e2 in itertools.pairwise(errors)), errors
    assert errors[2] < 1e-3  # the point zeta = tau = 1e-4
    assert errors[-1] < 1e-5


def test_table_3_intermediate_forms():
    """Before the last step of Eqs 13 and 16 the paper has ``1 - 4 tau^2`` and
    ``(1 - 16 tau^2)/(8 tau)``; they are the exact limits to O(zeta).
    (The text labels the second ``g_max/c``; with the open loop of Eq. 14 it is
    ``g_max/c_crit``, as Table 3 prints it.)"""
    z, t = 1e-7, 0.05
    acc = _delay_limits("acceleration", z, t).max_gain
    vel = _delay_limits("velocity", z, t).max_gain
    assert _rel(acc, 1 - 4 * t**2) < 1e-5
    assert _rel(vel, (1 - 16 * t**2) / (8 * t)) < 1e-5
    assert _rel(vel, 1 / (8 * t)) > 0.03


def test_eq19_gain_converges_at_any_ratio():
    g_ref, _ = TABLE_3["displacement"]
    for ratio in (1e-2, 1.0, 1e2):
        errors = []
        for t in (1e-3, 1e-4, 1e-5):
            lim = _delay_limits("displacement", ratio * t, t)
            errors.append(_rel(lim.max_gain, g_ref(ratio * t, t)))
        assert errors[1] < 1e-3 and errors[-1] < errors[0], (ratio, errors)


def test_eq18_converges_only_when_zeta_much_less_than_tau():
    _, w_ref = TABLE_3["displacement"]
    errors = [_rel(_delay_limits("displacement", z, t).critical_frequency, w_ref(z, t))
              for z, t in DELAY_PATH_18]
    assert all(e2 < e1 for e1, e2 in itertools.pairwise(errors)), errors
    assert errors[2] < 1e-3
    # finding: at the point zeta = tau = 1e-4 (within the paper's stated
    # assumptions) Eq. 18 is 0.95 % off, and the error does not shrink along zeta = tau
    lim = _delay_limits("displacement", 1e-4, 1e-4)
    off = _rel(lim.critical_frequency, w_ref(1e-4, 1e-4))
    assert 9e-3 < off < 1e-2
    off5 = _rel(_delay_limits("displacement", 1e-5, 1e-5).critical_frequency, w_ref(1e-5, 1e-5))
    assert off5 > 9e-3


@pytest.mark.parametrize("ratio", [1e-2, 1.0, 1e2])
def test_true_critical_frequency_with_delay_displacement(ratio):
    """The uniform limit ``Omega_c -> sqrt(1 + zeta/(pi tau))`` for zeta, tau -> 0."""
    errors = []
    for t in (1e-3, 1e-4, 1e-5):
        z = ratio * t
        lim = _delay_limits("displacement", z, t)
        errors.append(_rel(lim.critical_frequency, math.sqrt(1 + z / (math.pi * t))))
    assert errors[1] < 1e-3 and errors[-1] < errors[0], errors


def test_eq18_assumption_is_reported():
    approx = vs.stability_limits(vs.make_loop("displacement", 1e-4, delay=1e-4)).approximation
    assert "zeta << tau" in approx.assumptions
