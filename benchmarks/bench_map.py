"""Benchmark of the map engine (vibstab.maps) against python-control; prints JSON.

    python benchmarks/bench_map.py [--quick] [--repeat R] [--cases all|rational|delay]
                                   [--cli] [--startup] [--compile]

For each chain structure, ``R`` interleaved repeats of: ``stability_map`` over a
seeded random sample with the compiled kernels (``backend="numba"``) and with NumPy
(``backend="numpy"``), then python-control's ``stability_margins`` on a sub-sample
of the same configurations (rational chains; python-control has no exact delay).
Each repeat gives a ratio from times taken back to back, so the load of the
machine moves both alike; the JSON has the median ratio and its spread (min, max)
over the repeats, for CPU time of this process (``time.process_time``) and for wall
time. The worst relative difference between the two backends and against the
scalar engine (on the sub-sample) is reported too.

``--cli``: ``vibstab map`` end to end (start-up, computation, NetCDF) on the 1e6
map of issue 13, against python-control per configuration of that chain measured
in the same run. ``--startup``: ``vibstab --help`` and ``vibstab limit`` on a
rational loop against ``python -c "import numpy"``. ``--compile``: the compiled
kernels' first call (compilation into an empty cache) and cached call, in fresh
interpreters.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import resource  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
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
    ("velocity", 2, 2, False),  # the cubic: degree 3 in Omega^2
    ("acceleration", 0, 0, True),
    ("velocity", 0, 0, True),
    ("displacement", 0, 0, True),
    ("velocity", 2, 0, True),
    ("velocity", 2, 1, True),
]
CLI_MAP = ["map", "--feedback", "velocity", "--highpass", "3", "--alpha", "2:2000:1000",
           "--zeta", "0.001:0.5:1000", "--no-progress"]
LIMIT = ["limit", "--feedback", "velocity", "--zeta", "0.05", "--highpass", "2", "--alpha", "10"]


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


def timed(fn) -> tuple[float, float]:
    """``(cpu, wall)`` seconds of one call."""
    c0, w0 = time.process_time(), time.perf_counter()
    fn()
    return time.process_time() - c0, time.perf_counter() - w0


def spread(xs: list[float]) -> dict:
    return {"median": statistics.median(xs), "min": min(xs), "max": max(xs)}


def control_per_config(systems) -> tuple[float, float]:
    import control

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cpu, wall = timed(lambda: [control.stability_margins(sys_) for sys_ in systems])
    return cpu / len(systems), wall / len(systems)


def run_case(case, n_vec: int, n_ref: int, repeat: int, rng) -> dict:
    s = ChainStructure(*case)
    zeta, alphas, betas, tau = sample(rng, s, n_vec)
    args = (s, zeta, alphas, betas, tau)
    small = (s, zeta[:100], [a[:100] for a in alphas], [b[:100] for b in betas],
             None if tau is None else tau[:100])
    for b in ("numba", "numpy"):
        stability_map(*small, backend=b)  # compile / load the cache, warm up
    loops = [loop_at(s, zeta, alphas, betas, tau, i) for i in range(n_ref)]
    systems = None if s.delay else [lp.to_control() for lp in loops]
    res: dict = {}
    rows: dict[str, list[float]] = {k: [] for k in (
        "numba_cpu", "numba_wall", "numpy_cpu", "numpy_wall", "ctrl_cpu", "ctrl_wall")}
    for _ in range(repeat):
        for b in ("numba", "numpy"):
            cpu, wall = timed(lambda b=b: res.__setitem__(b, stability_map(*args, backend=b)))
            rows[f"{b}_cpu"].append(cpu / n_vec)
            rows[f"{b}_wall"].append(wall / n_vec)
        if systems is not None:
            cpu, wall = control_per_config(systems)
            rows["ctrl_cpu"].append(cpu)
            rows["ctrl_wall"].append(wall)
    fin = np.isfinite(res["numpy"].max_gain)
    backend_diff = float(np.max(np.abs(res["numba"].max_gain[fin] / res["numpy"].max_gain[fin]
                                       - 1.0), initial=0.0))
    lims = [vs.stability_limits(lp) for lp in loops[: min(n_ref, 50)]]
    worst = max((abs(res["numba"].max_gain[i] / lim.max_gain - 1.0)
                 for i, lim in enumerate(lims) if lim.max_gain is not None), default=0.0)
    out = {
        "structure": s.describe(),
        "configurations": n_vec,
        "repeats": repeat,
        "numba_ns_per_config_cpu": spread([1e9 * t for t in rows["numba_cpu"]]),
        "numba_ns_per_config_wall": spread([1e9 * t for t in rows["numba_wall"]]),
        "numpy_ns_per_config_cpu": spread([1e9 * t for t in rows["numpy_cpu"]]),
        "numpy_ns_per_config_wall": spread([1e9 * t for t in rows["numpy_wall"]]),
        "scalar_fallbacks": {"numba": res["numba"].n_fallback, "numpy": res["numpy"].n_fallback},
        "max_rel_diff_numba_vs_numpy": backend_diff,
        "max_rel_diff_vs_scalar_engine": worst,
    }
    if s.delay:
        med = statistics.median(rows["numba_cpu"])
        out["goal_1us_with_delay_met_cpu"] = bool(med <= 1e-6)
    else:
        out["python_control_us_per_config_cpu"] = spread([1e6 * t for t in rows["ctrl_cpu"]])
        for clock in ("cpu", "wall"):
            for b in ("numba", "numpy"):
                ratios = [c / m for c, m in zip(rows[f"ctrl_{clock}"], rows[f"{b}_{clock}"],
                                                strict=True)]
                out[f"ratio_vs_python_control_{b}_{clock}"] = spread(ratios)
        out["goal_30000x_met_cpu"] = bool(
            out["ratio_vs_python_control_numba_cpu"]["median"] >= 3e4)
    return out


def _child(cmd: list[str]) -> tuple[float, float, str]:
    """``(cpu, wall)`` seconds of a command run to completion, and its stdout."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - w0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall, done.stdout


def _vibstab() -> str:
    return os.path.join(os.path.dirname(sys.executable), "vibstab")


def run_cli(repeat: int, rng) -> dict:
    """``vibstab map`` on the issue's 1e6 map, end to end, vs python-control.

    Also the same map's computation and NetCDF writing alone: ``write_map`` in this
    process, once the backend is loaded (numba: its cached kernel; NumPy), each repeat.
    Every timed run writes a new file (the previous one is deleted before the clock
    starts).
    """
    from vibstab.maps.dataset import parse_spec
    from vibstab.maps.stream import write_map

    s = ChainStructure("velocity", 3)
    zeta, alphas, _, _ = sample(rng, s, 200)
    systems = [loop_at(s, zeta, alphas, [], None, i).to_control() for i in range(200)]
    grid = {"zeta": parse_spec("--zeta", CLI_MAP[CLI_MAP.index("--zeta") + 1], "zeta"),
            "alpha": parse_spec("--alpha", CLI_MAP[CLI_MAP.index("--alpha") + 1], "alpha")}
    n = grid["zeta"].size * grid["alpha"].size
    rows: dict[str, list[float]] = {k: [] for k in (
        "cli_cpu", "cli_wall", "ctrl_cpu", "ctrl_wall", "numba_cpu", "numpy_cpu")}
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "m.nc")
        _child([_vibstab(), *CLI_MAP, "--out", out])  # numba cache warm
        for b in ("numba", "numpy"):  # load the backends
            write_map(out, "velocity", highpass=3, backend=b, **grid)
        for _ in range(repeat):
            # each writes a new file: deleting the last one (freeing its pages) is untimed
            os.remove(out)
            cpu, wall, text = _child([_vibstab(), *CLI_MAP, "--out", out])
            rows["cli_cpu"].append(cpu / n)
            rows["cli_wall"].append(wall / n)
            for b in ("numba", "numpy"):
                os.remove(out)
                t0 = time.process_time()
                write_map(out, "velocity", highpass=3, backend=b, **grid)
                rows[f"{b}_cpu"].append((time.process_time() - t0) / n)
            cpu, wall = control_per_config(systems)
            rows["ctrl_cpu"].append(cpu)
            rows["ctrl_wall"].append(wall)
    res = {"command": "vibstab " + " ".join(CLI_MAP) + " --out m.nc", "last_output": text.strip(),
           "cli_s_cpu": spread([n * t for t in rows["cli_cpu"]]),
           "cli_s_wall": spread([n * t for t in rows["cli_wall"]]),
           "python_control_us_per_config_cpu": spread([1e6 * t for t in rows["ctrl_cpu"]])}
    for clock in ("cpu", "wall"):
        res[f"ratio_vs_python_control_{clock}"] = spread(
            [c / m for c, m in zip(rows[f"ctrl_{clock}"], rows[f"cli_{clock}"], strict=True)])
    for b in ("numba", "numpy"):
        res[f"write_map_in_process_{b}_s_cpu"] = spread([n * t for t in rows[f"{b}_cpu"]])
        res[f"write_map_in_process_{b}_ratio_vs_python_control_cpu"] = spread(
            [c / m for c, m in zip(rows["ctrl_cpu"], rows[f"{b}_cpu"], strict=True)])
    return res


def run_startup(repeat: int) -> dict:
    cmds = {"python -c 'import numpy'": [sys.executable, "-c", "import numpy"],
            "vibstab --help": [_vibstab(), "--help"],
            "vibstab " + " ".join(LIMIT): [_vibstab(), *LIMIT]}
    rows: dict[str, dict[str, list[float]]] = {k: {"cpu": [], "wall": []} for k in cmds}
    for _ in range(repeat):
        for k, cmd in cmds.items():
            cpu, wall, _ = _child(cmd)
            rows[k]["cpu"].append(cpu)
            rows[k]["wall"].append(wall)
    base = next(iter(cmds))
    out = {}
    for k in cmds:
        out[k] = {"s_cpu": spread(rows[k]["cpu"]), "s_wall": spread(rows[k]["wall"])}
        if k != base:
            for clock in ("cpu", "wall"):
                out[k][f"ratio_to_import_numpy_{clock}"] = spread(
                    [a / b for a, b in zip(rows[k][clock], rows[base][clock], strict=True)])
            out[k]["goal_2.5x_met_cpu"] = bool(
                out[k]["ratio_to_import_numpy_cpu"]["median"] <= 2.5)
    return out


_FIRST_CALL = """
import time
t0 = time.process_time()
import numba  # noqa: F401
t1 = time.process_time()
from vibstab.maps import ChainStructure, stability_map
s = ChainStructure({feedback!r}, {highpass}, {lowpass}, {delay})
stability_map(s, [0.05], [[10.0]] * {highpass}, [[100.0]] * {lowpass},
              [0.01] if {delay} else None, backend="numba")
t2 = time.process_time()
print(t1 - t0, t2 - t1)
"""


def run_compile(repeat: int) -> dict:
    """First call (compilation) and cached call of the kernels, in fresh interpreters.

    Each case runs twice with an empty ``NUMBA_CACHE_DIR``: the first process
    compiles and caches, the second loads the cache. CPU seconds of the process
    (``time.process_time``), split into importing numba and the first map.
    """
    out = {}
    cases = [("velocity", 3, 0, False), ("velocity", 2, 2, False), ("velocity", 2, 1, True)]
    for case in cases:
        rows: dict[str, list[float]] = {"import_numba": [], "compile": [], "cached": []}
        for _ in range(repeat):
            with tempfile.TemporaryDirectory() as cache:
                env = dict(os.environ, NUMBA_CACHE_DIR=cache)
                code = _FIRST_CALL.format(feedback=case[0], highpass=case[1], lowpass=case[2],
                                          delay=case[3])
                for key in ("compile", "cached"):
                    done = subprocess.run([sys.executable, "-c", code], capture_output=True,
                                          text=True, check=True, env=env)
                    imp, first = map(float, done.stdout.split())
                    rows[key].append(first)
                    rows["import_numba"].append(imp)
        out[ChainStructure(*case).describe()] = {f"{k}_s_cpu": spread(v) for k, v in rows.items()}
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="smaller samples")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cases", choices=("all", "rational", "delay", "none"), default="all")
    ap.add_argument("--cli", action="store_true", help="vibstab map end to end")
    ap.add_argument("--startup", action="store_true", help="start-up of the CLI")
    ap.add_argument("--compile", action="store_true",
                    help="numba's first call (compilation) and cached call")
    args = ap.parse_args()
    rng = np.random.default_rng(20261214)
    load_at_start = os.getloadavg()
    rows = []
    for case in CASES:
        delay = case[3]
        if args.cases == "none" or (args.cases == "rational" and delay) or (
                args.cases == "delay" and not delay):
            continue
        if args.quick:
            n_vec, n_ref = (20_000, 20) if delay else (200_000, 50)
        else:
            n_vec, n_ref = (200_000, 100) if delay else (1_000_000, 200)
        rows.append(run_case(case, n_vec, n_ref, args.repeat, rng))
    report: dict = {
        "command": "python benchmarks/bench_map.py " + " ".join(sys.argv[1:]),
        "machine": {"python": platform.python_version(), "numpy": np.__version__,
                    "processor": platform.processor() or platform.machine(),
                    "cpu_count": os.cpu_count(), "threads": 1,
                    "load_average_at_start": load_at_start},
        "results": rows,
    }
    try:
        import numba

        report["machine"]["numba"] = numba.__version__
    except ImportError:  # pragma: no cover
        pass
    if args.cli:
        report["cli_map_1e6"] = run_cli(args.repeat, rng)
    if args.startup:
        report["startup"] = run_startup(args.repeat)
    if args.compile:
        report["numba_first_and_cached_call"] = run_compile(args.repeat)
    report["machine"]["load_average_at_end"] = os.getloadavg()
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
