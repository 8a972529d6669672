"""Benchmark of the closed-loop dynamics (vibstab.dynamics); prints JSON.

    python benchmarks/bench_dynamics.py [--repeat R]

Targets of issue 9: ``closed_loop_poles`` on a loop with a delay under 20 ms, a
1,000-period simulation with a delay under 1 s. Each timing is the median of ``R``
runs (wall time, one BLAS thread), with the min and max. ``closed_loop_poles`` is
timed with the stability limits passed in (``limits=``, as a caller who already has
them does) and with the limits computed inside (the certification's engine run).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from typing import Any  # noqa: E402

import vibstab as vs  # noqa: E402


def _time(fn: Callable[[], Any], repeat: int) -> dict[str, float]:
    fn()  # warm up (imports, caches)
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return {"median_s": statistics.median(times), "min_s": min(times), "max_s": max(times)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    r = args.repeat
    delay = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0, delay=0.05)
    lim = vs.stability_limits(delay)
    g = 0.5 * lim.max_gain
    neutral = vs.make_loop("acceleration", 0.05, highpass=2, alpha=10.0, delay=0.05)
    lim_n = vs.stability_limits(neutral)
    chain8 = vs.make_loop("velocity", 0.01, alphas=[10.0 ** (1 + 3 * i / 7) for i in range(8)])
    lim8 = vs.stability_limits(chain8)
    sim = vs.simulate(delay, 0.9 * lim.max_gain, duration=1000.0)
    sim_n = vs.simulate(neutral, 0.9 * lim_n.max_gain, duration=1000.0)
    cases: dict[str, Any] = {
        "closed_loop_poles_delay_with_limits": _time(
            lambda: vs.closed_loop_poles(delay, g, limits=lim), r),
        "closed_loop_poles_delay_including_limits": _time(
            lambda: vs.closed_loop_poles(delay, g), r),
        "closed_loop_poles_neutral_with_limits": _time(
            lambda: vs.closed_loop_poles(neutral, 0.5 * lim_n.max_gain, limits=lim_n), r),
        "closed_loop_poles_rational_8_filters_with_limits": _time(
            lambda: vs.closed_loop_poles(chain8, 0.5 * lim8.max_gain, limits=lim8), r),
        "simulate_1000_periods_delay": _time(
            lambda: vs.simulate(delay, 0.9 * lim.max_gain, duration=1000.0), r),
        "simulate_1000_periods_neutral": _time(
            lambda: vs.simulate(neutral, 0.9 * lim_n.max_gain, duration=1000.0), max(1, r // 3)),
        "root_locus_delay_120_gains": _time(lambda: vs.root_locus(delay, limits=lim),
                                            max(1, r // 3)),
        "damping_vs_gain_delay": _time(lambda: vs.damping_vs_gain(delay, limits=lim),
                                       max(1, r // 3)),
    }
    out = {
        "loop_delay": delay.describe(),
        "loop_neutral": neutral.describe(),
        "simulate_delay_samples": int(sim.time.size),
        "simulate_delay_steps": int((sim.time.size - 1) * sim.stride + 1),
        "simulate_neutral_samples": int(sim_n.time.size),
        "targets": {"closed_loop_poles_delay_s": 0.02, "simulate_1000_periods_delay_s": 1.0},
        "timings": cases,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
