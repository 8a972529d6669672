"""Measured limits against the truth on issue 15's two refused rigs (issue 15).

Run from the repository root::

    python benchmarks/measured_intervals.py          # prints one JSON object

For each rig (``tests/test_measured_intervals.py``: an acceleration loop through a
measured 2nd-order low-pass and a measured delay, and an acceleration loop made a
velocity loop by a measured leaky integrator), each density (5 to 80 points per
decade) and noise level (rms magnitude % and phase degrees, stated as 4 x that in
the blocks), over seeds: the interpolated max gain's relative error against the
exact limit (``vibstab.stability_limits`` on the generating model), the relative
width of ``max_gain_interval``, whether it contains the truth, and the time.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import vibstab as vs
from test_measured_intervals import RIGS
from vibstab.rig import measured_limits


def main() -> dict[str, object]:
    """The figures, as one dict."""
    rows = []
    for name, make in RIGS.items():
        for per_decade in (5, 10, 20, 40, 80):
            for noise in ((0.0, 0.0), (1.0, 0.5)):
                errs, widths, inside, secs = [], [], 0, []
                seeds = range(1) if noise == (0.0, 0.0) else range(8)
                for seed in seeds:
                    meas, true, _ = make(per_decade, *noise, seed=100 * seed + per_decade)
                    g = vs.stability_limits(true).max_gain
                    t0 = time.perf_counter()
                    lim = measured_limits(meas)
                    secs.append(time.perf_counter() - t0)
                    lo, hi = lim.max_gain_interval
                    errs.append(abs(lim.max_gain / g - 1.0))
                    widths.append((hi - lo) / g)
                    inside += lo <= g <= hi
                rows.append({"rig": name, "per_decade": per_decade,
                             "noise_rms_pct_deg": list(noise), "cases": len(seeds),
                             "max_abs_error": max(errs), "max_rel_width": max(widths),
                             "contain_truth": inside, "max_seconds": max(secs)})
    return {"rows": rows, "all_contain_truth": all(r["contain_truth"] == r["cases"]
                                                   for r in rows)}


if __name__ == "__main__":
    print(json.dumps(main(), indent=1))
