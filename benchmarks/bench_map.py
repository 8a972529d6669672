"""Benchmark of the vectorised exact engine (vibstab.maps) on one core; prints JSON.

    python benchmarks/bench_map.py [--quick]

For each chain structure: time per configuration of ``stability_map`` over a seeded
random sample, the same for the scalar engine ``vibstab.stability_limits`` and (rational
chains) python-control's ``stability_margins`` on a sub-sample of the same
configurations, their ratios, the number of scalar fallbacks and the worst relative
difference from the scalar engine on the sub-sample.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

import vibstab as vs  # noqa: E402
from vibstab.maps import ChainStructure, stability_map  # noqa: E402

CASES = [
    # feedback, highpass, lowpass, delay
    ("acceleration", 1, 0, False),
    ("velocity", 2, 0, False),
    ("velocity", 3, 0, False),
    ("displacement", 3, 0, False),
    ("displacement", 4, 0, False),
    ("velocity", 2, 1, False),
    ("acceleration", 2, 2, False),
    ("velocity", 2, 2, False),  # degree 3 in u: safeguarded Newton, no closed form
    ("acceleration", 0, 0, True),
    ("velocity", 0, 0, True),
    ("displacement", 0, 0, True),
    ("velocity", 2, 0, True),
    ("velocity", 2, 1, True),
]


def sample(rng: np.random.Generator, s: ChainStructure, n: int):
    zeta = 10 ** rng.uniform(-3, -1, n)
    alphas = [10 ** rng.uniform(0.5, 3, n) for _ in range(s.highpass)]
    betas = [10 ** rng.uniform(1, 3, n) for _ in range(s.lowpass)]
    tau = 10 ** rng.uniform(-3, math.log10(0.3), n) if s.delay else None
    return zeta, alphas, betas, tau


def loop_at(s, zeta, alphas, betas, tau, i):
    return vs.make_loop(
        s.feedback,
        float(zeta[i]),
        alphas=[float(a[i]) for a in alphas],
        lowpass=[float(b[i]) for b in betas],
        delay=float(tau[i]) if tau is not None else 0.0,
    )


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def run_case(case, n_vec: int, n_ref: int, rng) -> dict:
    import control

    s = ChainStructure(*case)
    zeta, alphas, betas, tau = sample(rng, s, n_vec)
    stability_map(s, zeta[:1000], [a[:1000] for a in alphas], [b[:1000] for b in betas],
                  None if tau is None else tau[:1000])  # warm-up
    result = {}

    def vec():
        result["r"] = stability_map(s, zeta, alphas, betas, tau)

    t_vec = best_of(vec, 3) / n_vec
    r = result["r"]
    loops = [loop_at(s, zeta, alphas, betas, tau, i) for i in range(n_ref)]
    t0 = time.perf_counter()
    lims = [vs.stability_limits(lp) for lp in loops]
    t_scalar = (time.perf_counter() - t0) / n_ref
    worst = 0.0
    for i, lim in enumerate(lims):
        if lim.max_gain is not None:
            worst = max(worst, abs(r.max_gain[i] / lim.max_gain - 1.0))
    out = {
        "structure": s.describe(),
        "configurations": n_vec,
        "vectorised_us_per_config": 1e6 * t_vec,
        "scalar_engine_us_per_config": 1e6 * t_scalar,
        "speedup_vs_scalar_engine": t_scalar / t_vec,
        "scalar_fallbacks": r.n_fallback,
        "worst_rel_diff_vs_scalar": worst,
        "target_us": 5.0 if s.delay else 0.5,
    }
    out["target_met"] = out["vectorised_us_per_config"] <= out["target_us"]
    if not s.delay:
        systems = [lp.to_control() for lp in loops]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            for sys_ in systems:
                control.stability_margins(sys_)
            t_ctrl = (time.perf_counter() - t0) / n_ref
        out["python_control_us_per_config"] = 1e6 * t_ctrl
        out["speedup_vs_python_control"] = t_ctrl / t_vec
        out["python_control_goal_10000x_met"] = out["speedup_vs_python_control"] >= 1e4
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="smaller samples")
    args = ap.parse_args()
    rng = np.random.default_rng(20261214)
    rows = []
    for case in CASES:
        delay = case[3]
        if args.quick:
            n_vec, n_ref = (20_000, 20) if delay else (100_000, 50)
        else:
            n_vec, n_ref = (200_000, 100) if delay else (1_000_000, 200)
        rows.append(run_case(case, n_vec, n_ref, rng))
    print(json.dumps({
        "command": "python benchmarks/bench_map.py" + (" --quick" if args.quick else ""),
        "machine": {"python": platform.python_version(), "numpy": np.__version__,
                    "processor": platform.processor() or platform.machine(),
                    "cpu_count": os.cpu_count(), "threads": 1},
        "results": rows,
    }, indent=2))


if __name__ == "__main__":
    main()
