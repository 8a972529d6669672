"""The three slow delay loops of issue 8, timed (CPU, best of 5); prints JSON.

    python benchmarks/bench_delay_cases.py

Before the tail rule each took 6 to 16 s on one core (10,004 to 22,647 crossings).
"""

from __future__ import annotations

import json
import time

import vibstab as vs

CASES = {
    "acceleration zeta=1.964e-4 beta=3693.2 tau=0.6131":
        vs.make_loop("acceleration", 1.964e-4, lowpass=[3693.2], delay=0.6131),
    "velocity zeta=0.05 alpha=10 beta=20 tau=50":
        vs.make_loop("velocity", 0.05, highpass=1, alpha=10.0, lowpass=[20.0], delay=50.0),
    "velocity zeta=0.0022 beta=620.8,908.9 tau=1.297":
        vs.make_loop("velocity", 0.0022, lowpass=[620.8, 908.9], delay=1.297),
}


def main() -> None:
    """Time each case and print JSON."""
    out = {}
    for name, loop in CASES.items():
        best = float("inf")
        for _ in range(5):
            c0 = time.process_time()
            lim = vs.stability_limits(loop)
            best = min(best, time.process_time() - c0)
        out[name] = {"cpu_s": best, "crossings": len(lim.crossings), "max_gain": lim.max_gain,
                     "critical_frequency": lim.critical_frequency}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
