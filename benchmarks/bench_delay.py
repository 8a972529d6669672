"""Benchmark of the exact engine on loops with a delay (the tail rule); prints JSON.

    python benchmarks/bench_delay.py [--n 1000] [--seed 8]

Times ``vibstab.stability_limits`` on ``n`` seeded random delay loops (one core):
feedback uniform over acceleration / velocity / displacement, ``zeta`` log-uniform on
[1e-4, 0.5], 0 to 3 high-pass filters with ``alpha`` log-uniform on [0.1, 100], 0 to 2
low-pass filters with ``beta`` log-uniform on [1, 1e4], ``tau`` log-uniform on
[1e-3, 100]. Reports the median, 99th percentile and worst time, the number over
0.2 s and over 1 s, the largest crossing count, the loops refused (cannot assess) and
the slowest configuration. Each loop's time is the CPU time of this process
(``time.process_time``), best of ``--repeat`` runs (default 3), so that the load of a
shared machine does not pass for the engine's cost; the wall-clock median and worst are
given beside it. Goal (issue 8): worst < 0.2 s.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import vibstab as vs  # noqa: E402
from vibstab.errors import CannotAssessError  # noqa: E402

FEEDBACKS = ("acceleration", "velocity", "displacement")


def random_loops(n: int, seed: int) -> list[dict[str, object]]:
    """``n`` seeded random delay-loop configurations (keyword arguments of make_loop)."""
    rng = np.random.default_rng(seed)
    out: list[dict[str, object]] = []
    for _ in range(n):
        out.append({
            "feedback": FEEDBACKS[int(rng.integers(0, 3))],
            "zeta": float(10 ** rng.uniform(-4.0, np.log10(0.5))),
            "alphas": [float(10 ** rng.uniform(-1.0, 2.0)) for _ in range(rng.integers(0, 4))],
            "lowpass": [float(10 ** rng.uniform(0.0, 4.0)) for _ in range(rng.integers(0, 3))],
            "delay": float(10 ** rng.uniform(-3.0, 2.0)),
        })
    return out


def main() -> None:
    """Run the benchmark and print its JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    times: list[float] = []
    walls: list[float] = []
    counts: list[int] = []
    refused = 0
    worst: tuple[float, dict[str, object]] = (0.0, {})
    vs.stability_limits(vs.make_loop("velocity", 0.05, delay=0.1))  # warm up imports
    for cfg in random_loops(args.n, args.seed):
        loop = vs.make_loop(cfg["feedback"], cfg["zeta"], alphas=cfg["alphas"],  # type: ignore[arg-type]
                            lowpass=cfg["lowpass"], delay=cfg["delay"])  # type: ignore[arg-type]
        dt = wall = float("inf")
        for _ in range(max(1, args.repeat)):
            t0, c0 = time.perf_counter(), time.process_time()
            try:
                n = len(vs.stability_limits(loop).crossings)
            except CannotAssessError:
                n = -1
            dt = min(dt, time.process_time() - c0)
            wall = min(wall, time.perf_counter() - t0)
        walls.append(wall)
        if n < 0:
            refused += 1
        else:
            counts.append(n)
        times.append(dt)
        if dt > worst[0]:
            worst = (dt, cfg)
    t = np.asarray(times)
    print(json.dumps({
        "benchmark": "stability_limits on random delay loops",
        "n": args.n,
        "seed": args.seed,
        "repeat": args.repeat,
        "median_s": float(np.median(t)),
        "p99_s": float(np.percentile(t, 99)),
        "worst_s": float(t.max()),
        "wall_median_s": float(np.median(walls)),
        "wall_worst_s": float(np.max(walls)),
        "over_0.2_s": int(np.count_nonzero(t > 0.2)),
        "over_1_s": int(np.count_nonzero(t > 1.0)),
        "max_crossings": max(counts) if counts else 0,
        "cannot_assess": refused,
        "slowest": worst[1],
        "python": platform.python_version(),
        "machine": platform.machine(),
    }, indent=1))


if __name__ == "__main__":
    main()
