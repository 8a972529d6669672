"""Tables 1-3 and the derived closed forms against independent references."""

import math

import numpy as np
import pytest
from scipy import optimize

import vibstab as vs
from vibstab.paper import derive
from vibstab.paper.tables import TableRow, table_3, tables_1_2


@pytest.fixture(scope="module")
def rows12():
    return tables_1_2(alphas=(10.0, 1000.0), zetas=(0.001, 0.05))


def test_table1_acceleration_one_filter_is_eq_6a(rows12):
    for r in rows12:
        if r.table == "1" and r.feedback == "acceleration" and r.highpass_filters == 1:
            a, z = r.alpha, r.zeta
            ref = 2 * z * a * (1 + 2 * z / a + 1 / a**2)  # Eq. 6a
            assert r.exact_max_gain == pytest.approx(ref, rel=1e-12)
            assert r.approx_max_gain == pytest.approx(2 * z * a)


def test_table_rows_schema_and_stability(rows12):
    keys = ["table", "feedback", "highpass_filters", "zeta", "alpha", "tau", "gain_unit",
            "approx_max_gain", "exact_max_gain", "approx_critical_frequency",
            "exact_critical_frequency", "source"]
    for r in rows12:
        assert list(r.to_json()) == keys
        assert r.agrees_on_stability
    assert len(rows12) == 2 * 3 * 7 * 4


def _closed_loop_stable(feedback, n, alpha, zeta, g):
    D = np.poly1d([1.0, 2 * zeta, 1.0]) * np.poly1d([1.0, 1.0 / alpha]) ** n
    base = {"acceleration": [1.0, 0, 0], "velocity": [2.0, 0], "displacement": [1.0]}[feedback]
    N = np.poly1d(base) * np.poly1d([1.0, 0.0]) ** n
    return bool(np.all(np.roots((D + g * N).coeffs).real < 0))


def test_table1_exact_against_closed_loop_poles(rows12):
    for r in rows12:
        if r.table == "1" and r.exact_max_gain is not None and r.alpha == 10.0:
            n = r.highpass_filters
            assert _closed_loop_stable(r.feedback, n, r.alpha, r.zeta, 0.999 * r.exact_max_gain)
            assert not _closed_loop_stable(r.feedback, n, r.alpha, r.zeta, 1.001 * r.exact_max_gain)


@pytest.mark.parametrize("fb", ["velocity", "displacement"])
@pytest.mark.parametrize("n", [2, 3, 4, 5, 6])
def test_derived_matches_trig_form_and_paper(fb, n):
    cell = derive.derived_cell(fb, n)
    trig = derive.trig_max_gain(fb, n)
    if trig is None:
        assert cell.stable_for_all_gains
        return
    assert cell.max_gain(0.01, 1.0) == pytest.approx(trig, rel=1e-12)
    paper = vs.table1_2(fb, n, 0.01, 100.0)
    if paper is not None and paper.max_gain is not None:
        assert cell.max_gain(0.01, 100.0) == pytest.approx(paper.max_gain, rel=1e-12)
        assert cell.critical_frequency(0.01, 100.0) == pytest.approx(paper.critical_frequency,
                                                                     rel=1e-12)


@pytest.mark.parametrize("fb", ["acceleration", "velocity", "displacement"])
@pytest.mark.parametrize("n", [4, 5, 6])
def test_derived_converges_to_engine(fb, n):
    cell = derive.derived_cell(fb, n)
    if cell.stable_for_all_gains:
        return
    errs = []
    for alpha, zeta in ((100.0, 0.01), (1e4, 1e-4)):
        lim = vs.stability_limits(vs.make_loop(fb, zeta, highpass=n, alpha=alpha))
        errs.append(abs(cell.max_gain(zeta, alpha) / lim.max_gain - 1))
        assert cell.critical_frequency(zeta, alpha) == pytest.approx(lim.critical_frequency,
                                                                     rel=0.05)
    assert errs[1] < 1e-3 and errs[1] < errs[0]


def test_acceleration_general_derivation():
    import sympy as sp

    _crit, coef = derive.acceleration_general()
    n = sp.Symbol("n", positive=True)
    assert sp.simplify(coef - 2 / n) == 0


def _velocity_delay_by_hand(zeta, tau):
    """Solve tan(2 pi tau W) = (1 - W^2)/(2 zeta W) near 1/(4 tau), then g = 1/|L0|."""
    f = lambda W: (1 - W**2) * math.cos(2 * math.pi * tau * W) - 2 * zeta * W * math.sin(  # noqa: E731
        2 * math.pi * tau * W)
    W = optimize.brentq(f, 0.5 / (4 * tau) + 0.5, 1 / (2 * tau) - 1e-9, xtol=1e-15)
    mag = 2 * W / math.hypot(1 - W * W, 2 * zeta * W)
    return 1 / mag, W


def test_table3_velocity_by_hand():
    rows = table_3(taus=(0.01, 0.1), zetas=(0.01, 0.05))
    assert all(isinstance(r, TableRow) and r.table == "3" for r in rows)
    for r in rows:
        if r.feedback == "velocity":
            g, W = _velocity_delay_by_hand(r.zeta, r.tau)
            assert r.exact_max_gain == pytest.approx(g, rel=1e-9)
            assert r.exact_critical_frequency == pytest.approx(W, rel=1e-9)
            assert r.approx_max_gain == pytest.approx(1 / (8 * r.tau))
        if r.feedback == "displacement":
            # g = 2 zeta W / sin(2 pi tau W) at the exact crossing (Eq. 17)
            W = r.exact_critical_frequency
            assert r.exact_max_gain == pytest.approx(
                2 * r.zeta * W / math.sin(2 * math.pi * r.tau * W), rel=1e-9)


def test_without_sympy_the_trig_forms_are_used(monkeypatch):
    keys = [(fb, n) for fb in ("acceleration", "velocity", "displacement")
            for n in range(1, derive.MAX_FILTERS + 1)]
    symbolic = {k: derive.derived_cell(*k) for k in keys}  # before sympy is hidden
    monkeypatch.setattr(derive, "have_sympy", lambda: False)
    for k in keys:
        fallback = derive.derived_cell.__wrapped__(*k)  # uncached
        sym = symbolic[k]
        assert fallback.stable_for_all_gains == sym.stable_for_all_gains
        if not sym.stable_for_all_gains:
            assert "not derived" in fallback.max_gain_coefficient
            assert fallback.max_gain(0.01, 50.0) == pytest.approx(sym.max_gain(0.01, 50.0),
                                                                  rel=1e-12)
            assert fallback.critical_frequency(0.01, 50.0) == pytest.approx(
                sym.critical_frequency(0.01, 50.0), rel=1e-12)


def test_velocity_delay_series_against_sympy_and_engine():
    """The derived next terms of Eqs 15-16: coefficients equal sympy's derivation, and the
    three-term form's error against the exact engine falls as tau^2 (independent check)."""
    import sympy as sp

    import vibstab as vs
    from vibstab.paper.derive import DelaySeries, velocity_delay_series

    s = velocity_delay_series()
    assert s.derived
    z, t = sp.symbols("zeta tau", positive=True)
    expr = sp.sympify(s.max_gain_text, locals={"zeta": z, "tau": t})
    for zz, tt in ((0.037, 0.02), (0.001, 0.3)):
        assert float(expr.subs({z: zz, t: tt})) == pytest.approx(s.max_gain(zz, tt), rel=1e-14)
    assert DelaySeries.max_gain_terms(0.05)[1] == pytest.approx(0.1 / math.pi, rel=1e-15)
    errs = []
    for tt in (0.004, 0.002):
        g = vs.stability_limits(vs.make_loop("velocity", 0.05, delay=tt)).max_gain
        errs.append(abs(s.max_gain(0.05, tt, order=1) - g))
    # absolute error O(tau^2): halving tau divides it by about 4 (3 to 5 allowed)
    assert 3.0 < errs[0] / errs[1] < 5.0
