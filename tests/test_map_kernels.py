"""The compiled (numba) map kernels against the NumPy path, and backend selection.

Both paths run the same certified algorithm; the tests hold them to 1e-13 relative
on every chain family (the NumPy path is itself checked against the scalar engine,
closed forms and mpmath in ``test_vectorised_engine.py``).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import vibstab as vs
from test_vectorised_engine import DELAY, RATIONAL, _sample
from vibstab.maps import ChainStructure, MapResult, engine, stability_map

numba = pytest.importorskip("numba")

RTOL = 1e-13


def _both(s: ChainStructure, n: int, seed: int) -> tuple[MapResult, MapResult]:
    args = _sample(np.random.default_rng(seed), s, n)
    return stability_map(s, *args, backend="numpy"), stability_map(s, *args, backend="numba")


def _assert_same(a: MapResult, b: MapResult) -> None:
    np.testing.assert_array_equal(a.stable_for_all_gains, b.stable_for_all_gains)
    np.testing.assert_array_equal(np.isinf(a.max_gain), np.isinf(b.max_gain))
    np.testing.assert_allclose(b.max_gain, a.max_gain, rtol=RTOL, atol=0.0)
    np.testing.assert_allclose(b.critical_frequency, a.critical_frequency, rtol=RTOL, atol=0.0)


# one chain per kind of SIMD kernel (parity and degree of the crossing polynomial, which
# levels are odd), every feedback among them, and chains with no odd level or degree > 3;
# each compiles its own kernel, so the other families run with -m slow
_KERNEL_KINDS = {
    ("acceleration", 1, 0), ("velocity", 0, 2), ("velocity", 2, 0), ("acceleration", 3, 1),
    ("velocity", 2, 2), ("displacement", 0, 1), ("displacement", 2, 1), ("velocity", 3, 0),
    ("acceleration", 4, 1), ("displacement", 4, 1), ("acceleration", 0, 0),
    ("velocity", 4, 2),
}


@pytest.mark.parametrize(("feedback", "n", "m"), [
    pytest.param(*c, marks=() if c in _KERNEL_KINDS else pytest.mark.slow) for c in RATIONAL])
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


# configurations (feedback, zeta, alphas, betas) at the edges of the parameter domains
# whose roots the SIMD kernel cannot certify in its fixed work (found by a seeded
# search over the domains): it must decline them and the full kernel answer
_HARD = [
    ("velocity", 1.6302609239690947e-05, (1.1575469234618527, 0.8725329662774339), ()),
    ("velocity", 0.0014983546219150936, (3.053002569716296, 1.1941611523434859),
     (1.9061716180791177, 0.043392491217305526)),
    ("velocity", 2.574827971562103e-08, (9.384133009071339e-05, 0.10655865808752726),
     (0.10494334002675847,)),
]


@pytest.mark.parametrize("hard", _HARD)
def test_simd_kernel_declines_and_the_full_kernel_answers(hard):
    from vibstab.maps._fast import kernel_for

    feedback, z, a, b = hard
    s = ChainStructure(feedback, len(a), len(b))
    zeta = np.array([z, 0.05])
    alphas = [np.array([x, 10.0]) for x in a]
    betas = [np.array([x, 100.0]) for x in b]
    g, w, todo = np.empty(2), np.empty(2), np.empty(2, dtype=bool)
    kernel = kernel_for(s)
    assert kernel is not None
    assert kernel(zeta, tuple(alphas), tuple(betas) or (zeta,), g, w, todo) == 1
    assert todo[0] and not todo[1]  # declined: handed to the full kernel
    r = stability_map(s, zeta, alphas, betas, backend="numba")
    ref = stability_map(s, zeta, alphas, betas, backend="numpy")
    _assert_same(ref, r)
    for i in range(2):
        lim = vs.stability_limits(vs.make_loop(
            feedback, float(zeta[i]), alphas=[float(x[i]) for x in alphas],
            lowpass=[float(x[i]) for x in betas]))
        assert r.max_gain[i] == pytest.approx(lim.max_gain, rel=1e-11)
    assert g[1] == pytest.approx(r.max_gain[1], rel=1e-15)


@pytest.mark.parametrize("case", [("velocity", 2, 2), ("displacement", 4, 0),
                                  ("acceleration", 1, 2), ("acceleration", 4, 1)])
def test_simd_kernel_against_the_scalar_engine(case):
    # the exact scalar search (no polynomial, no closed form) on the same configurations;
    # the cubic's outer roots, a quadratic, and the cubic's middle root (deflation)
    from vibstab.maps._fast import kernel_for

    s = ChainStructure(*case)
    assert kernel_for(s) is not None  # these run on the SIMD kernel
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
    with pytest.raises(vs.ParameterError) as err:
        stability_map(s, arrays[0], arrays[1:3], arrays[3:], backend="numba")
    # the value as the user would write it (no 'np.float64(...)')
    assert str(err.value) == f"{name} must be finite numbers > 0 (got {value!r})"


def test_simd_kernel_is_cached_across_processes(tmp_path):
    # one compilation per structure and install: a second interpreter loads it from
    # numba's cache (the kernel's cache key must not depend on the process)
    code = (
        "import numpy as np\n"
        "from vibstab.maps import ChainStructure\n"
        "from vibstab.maps._fast import kernel_for\n"
        "k = kernel_for(ChainStructure('acceleration', 1))\n"
        "z = np.array([0.05]); a = (np.array([10.0]),)\n"
        "k(z, a, (z,), np.empty(1), np.empty(1), np.empty(1, dtype=bool))\n"
        "print(sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values()))\n"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           check=True, env=env).stdout.split() for _ in range(2)]
    assert runs[0] == ["0", "1"]  # compiled
    assert runs[1] == ["1", "0"]  # loaded


def test_broadcast_inputs_reach_the_kernels_as_arrays_of_their_own():
    # a broadcast view passed to numba makes NumPy warn (an error under this suite's
    # filterwarnings); scalars and size-1 axes broadcast against each other must not
    s = ChainStructure("acceleration", 1)
    r = stability_map(s, 0.05, [np.array([10.0])], backend="numba")
    assert r.max_gain[0] == pytest.approx(vs.eq6a(0.05, 10.0)[0], rel=1e-14)
    zeta = np.geomspace(1e-3, 0.3, 7)[:, None]
    alpha = np.geomspace(1.0, 1e3, 5)[None, :]
    grid = stability_map(ChainStructure("velocity", 2), zeta, [alpha, alpha], backend="numba")
    ref = stability_map(ChainStructure("velocity", 2), zeta, [alpha, alpha], backend="numpy")
    _assert_same(ref, grid)


def test_simd_kernel_interleaving_changes_no_result():
    # four vectors per loop iteration change which configurations share an iteration,
    # never the operations on one: bit for bit the results of one vector (the cubic,
    # with a length that leaves a remainder after the interleaved loop)
    from numba import njit

    from vibstab.maps import _fast

    s = ChainStructure("velocity", 2, 2)
    kernel = _fast.kernel_for(s)
    assert kernel is not None and kernel.interleave == _fast.INTERLEAVE > 1
    one = _fast.interleaved(njit(nogil=True, **_fast.JIT_OPTIONS)(kernel.py_func), 1)
    zeta, alphas, betas, _ = _sample(np.random.default_rng(5), s, 1037)
    outs = []
    for k in (kernel, one):
        g, w, todo = np.empty(zeta.size), np.empty(zeta.size), np.empty(zeta.size, dtype=bool)
        k(zeta, tuple(alphas), tuple(betas), g, w, todo)
        outs.append((g, w, todo))
    for a, b in zip(*outs, strict=True):
        np.testing.assert_array_equal(a, b)


def test_simd_kernel_interleaving_is_seen_by_no_other_compilation(tmp_path):
    # the LLVM option is set only while a SIMD kernel compiles: a function compiled after
    # one (here with 3 vectors, which no default picks) has the machine code it had
    # before, the option does change that function's code while it is set, and the
    # kernel's compilation hook applies it (3 vectors against 1)
    code = (
        "import numpy as np, numba\n"
        "from vibstab.maps import ChainStructure, _fast\n"
        "def f(x, y, out):\n"
        "    for i in range(x.size):\n"
        "        out[i] = x[i] / (1.0 + y[i] * y[i])\n"
        "def asm():\n"
        "    g = numba.njit(error_model='numpy')(f)\n"
        "    g(np.ones(3), np.ones(3), np.ones(3))\n"
        "    return next(iter(g.inspect_asm().values())).count('divpd')\n"
        "before = asm()\n"
        "with _fast._interleaving(3):\n"
        "    forced = asm()\n"
        "d = _fast.kernel_for(ChainStructure('velocity', 2, 2))\n"
        "z = np.array([0.05]); a = (np.array([10.0]), np.array([10.0]))\n"
        "counts = []\n"
        "for n in (3, 1):\n"
        "    k = _fast.interleaved(numba.njit(**_fast.JIT_OPTIONS)(d.py_func), n)\n"
        "    k(z, a, (np.array([50.0]), np.array([50.0])), np.empty(1), np.empty(1),\n"
        "      np.empty(1, dtype=bool))\n"
        "    counts.append(next(iter(k.inspect_asm().values())).count('divpd'))\n"
        "print(before, forced, asm(), *counts)\n"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=env).stdout.split()
    before, forced, after, kernel_3, kernel_1 = (int(x) for x in out)
    assert after == before
    assert forced != before
    assert kernel_3 != kernel_1  # the hook applies the option to the kernel
