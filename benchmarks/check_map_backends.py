"""Largest difference between the numba and NumPy map backends, per chain family; JSON.

    python benchmarks/check_map_backends.py [--n 3000] [--oracle K]

Every family of ``tests/test_vectorised_engine.py`` (rational: 3 feedbacks x 0-4
high-pass x 0-2 low-pass; delay: 0-3 high-pass, 0-1 low-pass), on its seeded hard
sample (zeta down to 1e-4, alpha up to 1e4, distinct alphas).

``--oracle K``: also each backend's largest error against a 40-digit mpmath solution
of ``Im L0 = 0`` (``tests/test_map_accuracy.py``) on the ``K`` configurations of each
family where ``g_max`` is most sensitive to the crossing (``|1 - w^2| / |D|^2``), and
``K`` drawn among those with that sensitivity above 30.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from vibstab.maps import ChainStructure, stability_map

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from test_map_accuracy import _loop, _reference, sensitive
from test_vectorised_engine import DELAY, RATIONAL, _sample


def main() -> None:
    n = int(sys.argv[sys.argv.index("--n") + 1]) if "--n" in sys.argv else 3000
    k = int(sys.argv[sys.argv.index("--oracle") + 1]) if "--oracle" in sys.argv else 0
    rows = []
    for delay, cases in ((False, RATIONAL), (True, DELAY)):
        for f, hp, lp in cases:
            s = ChainStructure(f, hp, lp, delay)
            args = _sample(np.random.default_rng(5), s, n if not delay else n // 5)
            a = stability_map(s, *args, backend="numpy")
            b = stability_map(s, *args, backend="numba")
            fin = np.isfinite(a.max_gain)
            same_verdicts = bool(np.array_equal(fin, np.isfinite(b.max_gain)))
            d = float(np.max(np.abs(b.max_gain[fin] / a.max_gain[fin] - 1.0), initial=0.0))
            row = {"structure": s.describe(), "configurations": int(a.max_gain.size),
                   "same_verdicts": same_verdicts, "max_rel_diff_max_gain": d,
                   "fallbacks": [a.n_fallback, b.n_fallback]}
            if k:
                zeta, alphas, betas, tau = args
                err = {"numpy": 0.0, "numba": 0.0}
                idx = sensitive(a, zeta, k)
                for i in idx:
                    ref = _reference(_loop(s, zeta[i], [x[i] for x in alphas],
                                           [x[i] for x in betas],
                                           None if tau is None else tau[i]),
                                     a.critical_frequency[i])
                    for name, r in (("numpy", a), ("numba", b)):
                        err[name] = max(err[name], abs(float(r.max_gain[i] / ref - 1)))
                row["checked_against_mpmath"] = len(idx)
                row["max_rel_err_vs_mpmath"] = err
            rows.append(row)
    worst = {k: max(r["max_rel_diff_max_gain"] for r in rows if ("delay tau" in r["structure"])
                    == (k == "delay")) for k in ("rational", "delay")}
    if k:
        worst["vs_mpmath"] = {name: max(r["max_rel_err_vs_mpmath"][name] for r in rows)
                              for name in ("numpy", "numba")}
    print(json.dumps({"command": "python benchmarks/check_map_backends.py "
                                 + " ".join(sys.argv[1:]), "worst": worst,
                      "all_same_verdicts": all(r["same_verdicts"] for r in rows),
                      "results": rows}, indent=1))


if __name__ == "__main__":
    main()
