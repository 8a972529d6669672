"""Largest relative error of the engine against each independent oracle (issue 2).

Run from the repository root::

    python benchmarks/agreement.py            # prints one JSON object

Oracles (see ``tests/test_oracle_*.py``, whose helpers this reuses):

* ``eq6a``: Eq. (6a), exact for acceleration feedback with one high-pass filter,
  on the 12 x 10 grid of ``tests/test_eq6a.py``, both methods;
* ``python_control``: ``control.phase_crossover_frequencies`` on 60 seeded random
  rational chains (crossing frequencies and ``Re L0`` there);
* ``pade``: max gain of the [10/10] Pade loop by bisection on the closed-loop poles,
  28 chains with delay;
* ``mpmath``: crossings solved at 40 digits (``Im L0 = 0`` by ``mp.findroot`` from the
  engine's frequency), gain ``-1/Re L0``, 23 chains including lightly damped ones;
* ``closed_loop_poles``: max gain of 30 random rational chains by bisection on the
  largest real part of the closed-loop eigenvalues.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import vibstab as vs  # noqa: E402
from test_oracle_control import SPECS as CONTROL_SPECS  # noqa: E402
from test_oracle_control import control_crossings  # noqa: E402
from test_oracle_models import (  # noqa: E402
    bisect_max_gain,
    random_specs,
    spec_state_space,
)
from test_oracle_mpmath import CASES as MP_CASES  # noqa: E402
from test_oracle_mpmath import max_crossing_errors  # noqa: E402
from test_oracle_pade import SPECS as PADE_SPECS  # noqa: E402
from test_oracle_pade import pade_max_gain  # noqa: E402


def _rel(a: float, b: float) -> float:
    return abs(a / b - 1.0)


def eq6a() -> dict[str, object]:
    worst = 0.0
    alphas, zetas = np.geomspace(1.5, 1e5, 12), np.geomspace(1e-5, 0.9, 10)
    for method in ("polynomial-roots", "bracketing"):
        for a in alphas:
            for z in zetas:
                loop = vs.make_loop("acceleration", z, highpass=1, alpha=a)
                lim = vs.stability_limits(loop, method=method)
                g, w = vs.eq6a(z, a)
                worst = max(worst, _rel(lim.max_gain, g), _rel(lim.critical_frequency, w))
    return {"cases": 2 * alphas.size * zetas.size, "max_rel_error": worst}


def python_control() -> dict[str, object]:
    ew = er = 0.0
    n = 0
    for spec in CONTROL_SPECS:
        lim = vs.stability_limits(spec.loop())
        w_ref, re_ref = control_crossings(spec)
        assert len(w_ref) == len(lim.crossings)
        for c, w, re in zip(lim.crossings, w_ref, re_ref, strict=True):
            ew = max(ew, _rel(c.frequency, w))
            er = max(er, _rel(c.real, re))
            n += 1
    return {
        "chains": len(CONTROL_SPECS),
        "crossings": n,
        "max_rel_error_frequency": ew,
        "max_rel_error_real_part": er,
    }


def pade() -> dict[str, object]:
    worst = 0.0
    for spec in PADE_SPECS:
        lim = vs.stability_limits(spec.loop())
        worst = max(worst, _rel(lim.max_gain, pade_max_gain(spec, lim.max_gain,
                                                            lim.critical_frequency)))
    return {"chains": len(PADE_SPECS), "pade_order": 10, "max_rel_error_max_gain": worst}


def mpmath_crossings() -> dict[str, object]:
    ew = eg = 0.0
    claimed = 0.0
    skipped = []
    for spec in MP_CASES:
        try:
            w, g, acc = max_crossing_errors(spec)
        except vs.ParameterError as exc:  # a case outside the input domains
            skipped.append(f"{spec}: {exc}")
            continue
        ew, eg, claimed = max(ew, w), max(eg, g), max(claimed, acc)
    return {
        "chains": len(MP_CASES) - len(skipped),
        "skipped_outside_input_domains": skipped,
        "digits": 40,
        "max_rel_error_frequency": ew,
        "max_rel_error_gain": eg,
        "largest_accuracy_claimed_by_engine": claimed,
    }


def closed_loop_poles() -> dict[str, object]:
    worst = 0.0
    specs = [s for s in random_specs(99, 40) if vs.stability_limits(s.loop()).crossings][:30]
    for spec in specs:
        lim = vs.stability_limits(spec.loop())
        g = bisect_max_gain(spec_state_space(spec), 0.99 * lim.max_gain, 1.01 * lim.max_gain)
        worst = max(worst, _rel(lim.max_gain, g))
    return {"chains": len(specs), "max_rel_error_max_gain": worst}


def main() -> None:
    t0 = time.perf_counter()
    out: dict[str, object] = {
        "command": "python benchmarks/agreement.py",
        "tests": "python -m pytest tests/test_oracle_*.py tests/test_tables.py "
        "tests/test_properties.py tests/test_cli_limit.py tests/test_model.py "
        "tests/test_margins.py tests/test_eq6a.py",
        "python": platform.python_version(),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.system()}",
        "vibstab": vs.__version__,
    }
    for name, fn in (
        ("eq6a", eq6a),
        ("python_control", python_control),
        ("pade", pade),
        ("mpmath", mpmath_crossings),
        ("closed_loop_poles", closed_loop_poles),
    ):
        t = time.perf_counter()
        res = fn()
        res["seconds"] = round(time.perf_counter() - t, 2)
        out[name] = res
    out["seconds"] = round(time.perf_counter() - t0, 2)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
