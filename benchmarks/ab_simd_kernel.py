"""A/B timing of the SIMD map kernels: against an earlier revision, or by interleave; JSON.

    python benchmarks/ab_simd_kernel.py [--against REV] [--n N] [--calls K]
    python benchmarks/ab_simd_kernel.py --interleave 1 4 [--without-contract] [--n N] [--calls K]

The first form loads ``src/vibstab/maps/_fast.py`` as it was at git revision ``REV``
(default ``ef026cc``, the second session's final kernel) next to the current one. The
second times the current kernels compiled (afresh, not from numba's cache) with each
number of vectors per loop iteration (:data:`vibstab.maps._fast.INTERLEAVE`); the first
count is the baseline; ``--without-contract`` adds each count compiled without fused
multiply-adds (``fastmath`` off). Each kernel runs alone (no engine, outputs reused) on the same
``N`` configurations of each rational chain of ``benchmarks/bench_map.py``,
alternating, ``K`` calls each. The JSON has the minimum time per configuration of each,
their ratios to the baseline, the configurations each declined, and the largest relative
difference in ``g_max`` and in the critical frequency from the baseline. The first form
needs a git checkout.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np

from vibstab.maps import ChainStructure, _fast

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import bench_map  # noqa: E402


def _load_revision(rev: str, folder: Path):
    """``vibstab.maps._fast`` at ``rev``, as module ``vibstab.maps._fast_ab``."""
    source = subprocess.run(["git", "show", f"{rev}:src/vibstab/maps/_fast.py"], cwd=ROOT,
                            check=True, capture_output=True, text=True).stdout
    path = folder / "_fast_ab.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location("vibstab.maps._fast_ab", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _interleaved(s: ChainStructure, count: int, contract: bool = True) -> Any:
    """The current kernel of ``s`` compiled afresh (uncached) with ``count`` vectors."""
    from numba import njit

    kernel = _fast.kernel_for(s)
    assert kernel is not None
    options = {**_fast.JIT_OPTIONS, **({} if contract else {"fastmath": False})}
    return _fast.interleaved(njit(nogil=True, **options)(kernel.py_func), count)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", default="ef026cc")
    ap.add_argument("--interleave", type=int, nargs="+", default=None)
    ap.add_argument("--without-contract", action="store_true")
    ap.add_argument("--n", type=int, default=1 << 18)
    ap.add_argument("--calls", type=int, default=15)
    args = ap.parse_args()
    n = args.n
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        old = None if args.interleave else _load_revision(args.against, Path(tmp))
        for f, hp, lp, delay in bench_map.CASES:
            if delay:
                continue
            s = ChainStructure(f, hp, lp)
            zeta, alphas, betas, _ = bench_map.sample(np.random.default_rng(1), s, n)
            al = tuple(alphas) or (zeta,)
            be = tuple(betas) or (zeta,)
            if old is not None:
                kernels = {"old": old.kernel_for(s), "new": _fast.kernel_for(s)}
            else:
                kernels = {f"interleave_{c}": _interleaved(s, c) for c in args.interleave}
                if args.without_contract:
                    kernels.update({f"interleave_{c}_without_contract": _interleaved(s, c, False)
                                    for c in args.interleave})
            outs = {k: (np.empty(n), np.empty(n), np.empty(n, dtype=bool)) for k in kernels}
            times: dict[str, list[float]] = {k: [] for k in kernels}
            for k, kernel in kernels.items():
                kernel(zeta, al, be, *outs[k])  # compile or load, touch the outputs
            for _ in range(args.calls):
                for k, kernel in kernels.items():
                    t0 = time.perf_counter()
                    kernel(zeta, al, be, *outs[k])
                    times[k].append(time.perf_counter() - t0)
            ns = {k: min(t) / n * 1e9 for k, t in times.items()}
            base = next(iter(kernels))
            g0, w0, _ = outs[base]
            rows.append({
                "structure": s.describe(),
                "ns": ns,
                "over_baseline": {k: ns[k] / ns[base] for k in kernels},
                "declined": {k: int(outs[k][2].sum()) for k in kernels},
                "max_rel_diff_max_gain": max(float(np.max(np.abs(o[0] / g0 - 1.0)))
                                             for o in outs.values()),
                "max_rel_diff_critical_frequency": max(float(np.max(np.abs(o[1] / w0 - 1.0)))
                                                       for o in outs.values())})
    print(json.dumps({"command": "python benchmarks/ab_simd_kernel.py " + " ".join(sys.argv[1:]),
                      "configurations": n, "calls": args.calls, "results": rows}, indent=1))


if __name__ == "__main__":
    main()
