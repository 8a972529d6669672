"""Peak memory of ``vibstab map`` on a map larger than memory; prints JSON.

    python benchmarks/bench_map_memory.py [--size 1e8] [--paths numpy,numba,dask]

Runs ``vibstab map --feedback velocity --highpass 2`` over a square zeta x alpha grid
of ``--size`` configurations, streamed to a NetCDF file in a temporary folder, once
per path (``--backend numpy``, ``--backend numba``, ``--dask local`` with two worker
processes), and samples every 0.2 s the resident memory (RSS) of the command and of
all its child processes (the Dask scheduler and workers). Reports the peak of the
command alone and of the whole process tree, the wall and CPU time, and the file
size. The progress bar is on (it is part of what is measured) but its output is
discarded.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time

import psutil


def _tree_rss(proc: psutil.Process) -> tuple[int, int]:
    """``(rss of proc, rss of proc and all its descendants)`` in bytes."""
    try:
        own = proc.memory_info().rss
        total = own
        for child in proc.children(recursive=True):
            with contextlib.suppress(psutil.NoSuchProcess):
                total += child.memory_info().rss
        return own, total
    except psutil.NoSuchProcess:
        return 0, 0


def run_path(path: str, size: float, folder: str) -> dict:
    n = round(math.sqrt(size))
    out = os.path.join(folder, f"map_{path}.nc")
    cmd = [os.path.join(os.path.dirname(sys.executable), "vibstab"), "map",
           "--feedback", "velocity", "--highpass", "2", "--alpha", f"1:1000:{n}",
           "--zeta", f"1e-3:0.3:{n}", "--out", out]
    if path == "dask":
        cmd += ["--dask", "local"]
    else:
        cmd += ["--backend", path]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    ps = psutil.Process(proc.pid)
    peak_own = peak_tree = 0
    cpu = 0.0
    while proc.poll() is None:
        own, tree = _tree_rss(ps)
        peak_own, peak_tree = max(peak_own, own), max(peak_tree, tree)
        try:
            times = [ps.cpu_times()] + [c.cpu_times() for c in ps.children(recursive=True)]
            cpu = max(cpu, sum(t.user + t.system for t in times))
        except psutil.NoSuchProcess:
            pass
        time.sleep(0.2)
    wall = time.perf_counter() - t0
    stdout = proc.stdout.read() if proc.stdout else ""
    result = {
        "path": path,
        "command": " ".join(os.path.basename(c) if i == 0 else c for i, c in enumerate(cmd)),
        "exit_status": proc.returncode,
        "configurations": n * n,
        "peak_rss_command_MiB": round(peak_own / 2**20, 1),
        "peak_rss_process_tree_MiB": round(peak_tree / 2**20, 1),
        "under_1_GiB": peak_tree < 2**30,
        "wall_s": round(wall, 2),
        "cpu_s_sampled": round(cpu, 2),
        "file_MiB": round(os.path.getsize(out) / 2**20, 1) if os.path.exists(out) else None,
        "stdout": stdout.strip(),
    }
    if os.path.exists(out):
        os.remove(out)
    return result


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=float, default=1e8)
    ap.add_argument("--paths", default="numpy,numba,dask")
    ap.add_argument("--dir", default=None, help="folder for the NetCDF files (default: temp)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(dir=args.dir) as folder:
        rows = [run_path(p, args.size, folder) for p in args.paths.split(",")]
    print(json.dumps({
        "command": "python benchmarks/bench_map_memory.py " + " ".join(sys.argv[1:]),
        "machine": {"python": platform.python_version(), "cpu_count": os.cpu_count(),
                    "memory_GiB": round(psutil.virtual_memory().total / 2**30, 1),
                    "load_average_at_end": os.getloadavg()},
        "results": rows,
    }, indent=2))


if __name__ == "__main__":
    main()
