"""Start-up: ``import vibstab`` and the CLI import only what they use.

Each check runs a fresh interpreter (``sys.modules`` of this test process already
holds everything) and lists the heavy packages it imported. No timing is asserted;
``benchmarks/bench_map.py --startup`` measures the times.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

HEAVY = ("scipy.optimize", "scipy.linalg", "scipy.signal", "matplotlib", "xarray", "dask",
         "distributed", "sympy", "h5netcdf", "numba", "pandas", "control")
LIGHT_LIMIT = ("scipy.optimize", "matplotlib", "xarray", "dask", "sympy", "numba", "pandas")


def _imported(code: str) -> list[str]:
    probe = (f"{code}\nimport sys, json\n"
             f"print(json.dumps(sorted(m for m in {list(HEAVY)!r} if m in sys.modules)))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True).stdout
    return list(json.loads(out.strip().splitlines()[-1]))


def test_import_vibstab_is_light():
    assert _imported("import vibstab") == []


def test_help_is_light():
    code = ("import contextlib, io\nfrom vibstab.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
            "    main(['--help'])")
    assert _imported(code) == []


def test_limit_on_a_rational_loop_is_light():
    code = ("import contextlib, io\nfrom vibstab.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    main(['limit', '--feedback', 'velocity', '--zeta', '0.05', '--highpass', '2',"
            " '--alpha', '10'])")
    assert not set(_imported(code)) & set(LIGHT_LIMIT)


def test_map_of_a_small_grid_needs_no_xarray(tmp_path):
    code = ("import contextlib, io\nfrom vibstab.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    main(['map', '--feedback', 'velocity', '--zeta', '1e-3:0.1:4', '--out', "
            f"{str(tmp_path / 'm.nc')!r}, '--no-progress'])")
    got = _imported(code)
    assert "xarray" not in got and "pandas" not in got and "matplotlib" not in got


def test_brentq_is_scipys_bit_for_bit():
    from scipy.optimize import brentq as scipy_brentq

    from vibstab._brent import brentq

    rng = np.random.default_rng(5)
    n = 0
    for _ in range(400):
        c = rng.normal(size=3)
        s = rng.uniform(0.1, 10.0)

        def f(x, c=c, s=s):
            return math.atan(s * (x - c[0])) + 0.1 * c[1] * math.sin(3 * x) + 0.01 * (x - c[0]) ** 3

        a, b = c[0] - rng.uniform(0.1, 5), c[0] + rng.uniform(0.1, 5)
        if f(a) * f(b) >= 0:
            continue
        for xtol, rtol in ((2e-12, 8.881784197001252e-16), (1e-300, 1e-15), (1e-3, 1e-6)):
            assert brentq(f, a, b, xtol=xtol, rtol=rtol) == scipy_brentq(f, a, b, xtol=xtol,
                                                                        rtol=rtol)
            n += 1
    assert n > 300


def test_brentq_errors():
    from vibstab._brent import brentq

    with pytest.raises(ValueError, match="different signs"):
        brentq(lambda x: x * x + 1.0, -1.0, 1.0)
    with pytest.raises(ValueError, match="rtol"):
        brentq(lambda x: x, -1.0, 1.0, rtol=1e-17)
    with pytest.raises(RuntimeError, match="converge"):
        brentq(lambda x: x**3 - 1e-3, -1.0, 2.0, xtol=1e-300, rtol=1e-15, maxiter=3)
    assert brentq(lambda x: x, 0.0, 1.0) == 0.0
