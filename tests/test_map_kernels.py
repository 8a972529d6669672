"""The compiled (numba) map kernels against the NumPy path, and backend selection.

Both paths run the same certified algorithm; the tests hold them to 1e-12 relative
on every chain family (the NumPy path is itself checked against the scalar engine,
closed forms and mpmath in ``test_vectorised_engine.py``).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import vibstab as vs
from test_vectorised_engine import DELAY, RATIONAL, _sample
from vibstab.maps import ChainStructure, MapResult, engine, stability_map

numba = pytest.importorskip("numba")

RTOL = 1e-12


def _both(s: ChainStructure, n: int, seed: int) -> tuple[MapResult, MapResult]:
    args = _sample(np.random.default_rng(seed), s, n)
    return stability_map(s, *args, backend="numpy"), stability_map(s, *args, backend="numba")


def _assert_same(a: MapResult, b: MapResult) -> None:
    np.testing.assert_array_equal(a.stable_for_all_gains, b.stable_for_all_gains)
    np.testing.assert_array_equal(np.isinf(a.max_gain), np.isinf(b.max_gain))
    np.testing.assert_allclose(b.max_gain, a.max_gain, rtol=RTOL, atol=0.0)
    np.testing.assert_allclose(b.critical_frequency, a.critical_frequency, rtol=RTOL, atol=0.0)


@pytest.mark.parametrize(("feedback", "n", "m"), RATIONAL)
def test_rational_kernel_equals_numpy(feedback, n, m):
    a, b = _both(ChainStructure(feedback, n, m), 400, seed=300 + 10 * n + m)
    _assert_same(a, b)
    assert a.n_fallback == b.n_fallback == 0


@pytest.mark.parametrize(("feedback", "n", "m"), DELAY)
def test_delay_kernel_equals_numpy(feedback, n, m):
    a, b = _both(ChainStructure(feedback, n, m, delay=True), 60, seed=400 + 10 * n + m)
    _assert_same(a, b)
    assert a.n_fallback == b.n_fallback == 0


def test_kernel_against_closed_form_eq6a():
    zeta = np.geomspace(1e-4, 0.5, 40)[:, None]
    alpha = np.geomspace(0.5, 1e4, 50)[None, :]
    r = stability_map(ChainStructure("acceleration", 1), zeta, [alpha], backend="numba")
    g = 2 * zeta * alpha * (1 + 2 * zeta / alpha + 1 / alpha**2)
    np.testing.assert_allclose(r.max_gain, g, rtol=1e-12)
    np.testing.assert_allclose(r.critical_frequency, 1 / np.sqrt(1 + 2 * zeta * alpha), rtol=1e-12)


def test_full_rational_kernel_is_the_same_answer():
    # the kernel the fast one hands its declined configurations to, run on everything
    from vibstab.maps import _kernels as kn

    for case in [("velocity", 3, 0), ("velocity", 2, 2), ("acceleration", 2, 1)]:
        s = ChainStructure(*case)
        zeta, alphas, betas, _ = _sample(np.random.default_rng(9), s, 300)
        ref = stability_map(s, zeta, alphas, betas, backend="numpy")
        levels = s.levels_rational()
        odd = s.odd_levels_rational()
        g, w, bad = np.empty(300), np.empty(300), np.zeros(300, dtype=bool)
        kn.rational_kernel(s.nz, s.k0, s.quarters_at_zero, np.array(levels),
                           np.array([int(q in odd) for q in levels]), zeta,
                           kn.as_rows(tuple(alphas), 300), kn.as_rows(tuple(betas), 300),
                           g, w, bad)
        assert not bad.any()
        np.testing.assert_allclose(g, ref.max_gain, rtol=RTOL)
        np.testing.assert_allclose(w, ref.critical_frequency, rtol=RTOL)


def test_kernel_fallback_goes_to_scalar_engine(monkeypatch):
    monkeypatch.setattr(engine, "MAX_DELAY_CROSSINGS", 0)
    r = stability_map(ChainStructure("velocity", 0, 0, True), [0.05, 0.01], (), (), [0.1, 0.2],
                      backend="numba")
    assert r.n_fallback == 2
    lim = vs.stability_limits(vs.make_loop("velocity", 0.01, delay=0.2))
    assert r.max_gain[1] == pytest.approx(lim.max_gain, rel=1e-14)


def test_backend_choice(monkeypatch):
    monkeypatch.delenv(engine.BACKEND_ENV, raising=False)
    assert engine.backend("numpy", 10**9) == "numpy"
    assert engine.backend("numba", 1) == "numba"
    assert engine.backend("auto", 10**9) == "numba"
    monkeypatch.setenv(engine.BACKEND_ENV, "numpy")
    assert engine.backend(None, 10**9) == "numpy"
    monkeypatch.setenv(engine.BACKEND_ENV, "fortran")
    with pytest.raises(vs.ParameterError, match="backend"):
        engine.backend(None)
    with pytest.raises(vs.ParameterError, match="backend"):
        stability_map(ChainStructure("velocity", 1), 0.05, [10.0], backend="gpu")  # type: ignore[arg-type]


def test_without_numba_the_numpy_path_is_used(monkeypatch):
    monkeypatch.delenv(engine.BACKEND_ENV, raising=False)
    monkeypatch.setattr(engine, "numba_available", lambda: False)
    assert engine.backend("auto", 10**9) == "numpy"
    with pytest.raises(vs.ParameterError, match=r"vibstab\[map\]"):
        engine.backend("numba")
    called = []
    monkeypatch.setattr(engine, "_numba_chunk", lambda s, p: called.append(1))
    r = stability_map(ChainStructure("velocity", 2), 0.05, [10.0, 10.0])
    assert not called and math.isfinite(r.max_gain.item())


def test_without_numba_installed_in_a_fresh_interpreter():
    # numba made unimportable: auto runs NumPy, numba is refused with the extra named
    code = (
        "import sys\nsys.modules['numba'] = None\n"
        "from vibstab.maps import ChainStructure, stability_map, engine\n"
        "import vibstab as vs\n"
        "r = stability_map(ChainStructure('velocity', 2), [0.05] * 5, [[10.0] * 5] * 2)\n"
        "print(engine.backend('auto', 10**9), engine.numba_available(), r.max_gain[0])\n"
        "try:\n    engine.backend('numba')\nexcept vs.ParameterError as e:\n    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    assert out[0].startswith("numpy False ") and "vibstab[map]" in out[1]
    lim = vs.stability_limits(vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0))
    assert float(out[0].split()[2]) == pytest.approx(lim.max_gain, rel=1e-12)


def test_map_result_equality_and_dict():
    s = ChainStructure("velocity", 2)
    zeta = np.array([[0.01], [0.05]])
    alpha = np.array([[3.0, 30.0, 300.0]])
    a = stability_map(s, zeta, [alpha, alpha], backend="numpy")
    b = stability_map(s, zeta, [alpha, alpha], backend="numpy")
    c = stability_map(s, zeta, [alpha, 2 * alpha], backend="numpy")
    assert a == b and a != c and a != "x"
    stable = stability_map(ChainStructure("velocity", 1), [0.05, 0.1], [[10.0]])
    assert stable == stable  # NaN critical frequencies compare equal
    d = json.loads(json.dumps(a.to_dict()))
    assert d["structure"] == {"feedback": "velocity", "highpass": 2, "lowpass": 0, "delay": False}
    assert d["gain_unit"] == "g/c_crit" and d["shape"] == [2, 3] and d["n_fallback"] == 0
    np.testing.assert_array_equal(np.array(d["max_gain"]), a.max_gain)
    assert stable.to_dict()["critical_frequency"] == [None, None]
    with pytest.raises(TypeError):
        hash(a)


# configurations (zeta, alphas, betas) of acceleration feedback through 2 high-pass and
# 2 low-pass filters whose crossing lies close to the resonance, where two Newton steps
# do not converge to 4 ulps: the SIMD kernel must decline them (found in the seeded
# sample of benchmarks/bench_map.py)
_HARD = [
    (0.001030132834598538, (759.0291891209354, 12.83992032851818),
     (26.469096487433607, 21.999530337476074)),
    (0.001152759950914333, (54.091372455522794, 13.826427199259438),
     (14.4725274414165, 59.12043273546857)),
    (0.0011736419856554112, (56.55056162351984, 12.828466432532979),
     (618.4122469783217, 10.553797414439694)),
]


def test_simd_kernel_declines_and_the_full_kernel_answers():
    from vibstab.maps._fast import fast_rational_kernel

    s = ChainStructure("acceleration", 2, 2)
    zeta = np.array([h[0] for h in _HARD] + [0.05])
    alphas = [np.array([h[1][k] for h in _HARD] + [10.0]) for k in range(2)]
    betas = [np.array([h[2][k] for h in _HARD] + [100.0]) for k in range(2)]
    n = zeta.size
    g, w, todo = np.empty(n), np.empty(n), np.empty(n, dtype=bool)
    kernel = fast_rational_kernel(s.nz, s.k0, 1, 3, 2, 2, (1, 0, 0), 2)
    assert kernel(zeta, tuple(alphas), tuple(betas), g, w, todo)
    assert todo[:3].all() and not todo[3]  # declined: handed to the full kernel
    r = stability_map(s, zeta, alphas, betas, backend="numba")
    assert r.n_fallback == 0
    for i in range(n):
        lim = vs.stability_limits(vs.make_loop(
            "acceleration", float(zeta[i]), alphas=[float(a[i]) for a in alphas],
            lowpass=[float(b[i]) for b in betas]))
        assert r.max_gain[i] == pytest.approx(lim.max_gain, rel=1e-12)
        assert r.critical_frequency[i] == pytest.approx(lim.critical_frequency, rel=1e-12)
    assert g[3] == pytest.approx(r.max_gain[3], rel=1e-15)


@pytest.mark.parametrize("case", [("velocity", 2, 2), ("displacement", 4, 0),
                                  ("acceleration", 1, 2), ("velocity", 0, 1)])
def test_simd_kernel_against_the_scalar_engine(case):
    # the exact scalar search (no polynomial, no closed form) on the same configurations
    s = ChainStructure(*case)
    zeta, alphas, betas, _ = _sample(np.random.default_rng(77), s, 60)
    r = stability_map(s, zeta, alphas, betas, backend="numba")
    for i in range(zeta.size):
        lim = vs.stability_limits(vs.make_loop(
            s.feedback, float(zeta[i]), alphas=[float(a[i]) for a in alphas],
            lowpass=[float(b[i]) for b in betas]))
        if lim.max_gain is None:
            assert math.isinf(r.max_gain[i])
        else:
            assert r.max_gain[i] == pytest.approx(lim.max_gain, rel=1e-11)


@pytest.mark.parametrize(("where", "value"), [(0, math.nan), (1, -1.0), (2, math.inf),
                                               (3, 0.0)])
def test_simd_kernel_names_a_bad_input(where, value):
    # the SIMD kernel checks its inputs itself; the error names the array and the value
    s = ChainStructure("velocity", 2, 1)
    arrays = [np.full(5000, 0.05), np.full(5000, 10.0), np.full(5000, 30.0),
              np.full(5000, 50.0)]
    arrays[where][4321] = value
    name = ["zeta", "alpha_1", "alpha_2", "beta_1"][where]
    with pytest.raises(vs.ParameterError, match=name):
        stability_map(s, arrays[0], arrays[1:3], arrays[3:], backend="numba")
