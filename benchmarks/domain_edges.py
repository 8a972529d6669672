"""Evidence for the parameter domains of ``vibstab._validate.DOMAINS`` (issue 10).

Runs :func:`vibstab.stability_limits` at and past the edges of each domain and checks
the verdicts of rational loops against the closed-loop poles ``numpy.roots(D + g N)``
at gains ``(1 +- 1e-6)`` times every interval edge and at ``g = 1e-3, 1, 1e3``. Each
case has a hang detector of ``--timeout`` seconds (``signal.alarm``).

Usage: ``python benchmarks/domain_edges.py {zeta,alpha,beta,count,tau} [--timeout S]``;
prints one JSON object per case: the configuration, ``status`` (ok, WRONG, crash,
hang), the time and the max gain.
"""

from __future__ import annotations

import argparse
import json
import signal
import time
import warnings
from typing import Any

import numpy as np

import vibstab as vs
from vibstab.loop import Loop


class Hang(BaseException):
    """The case ran past the timeout."""


def _on_alarm(signum: int, frame: object) -> None:
    raise Hang


def _stable_poles(loop: Loop, g: float) -> bool:
    num, den = loop.tf()
    n = np.zeros(den.size)
    n[den.size - num.size:] = num
    r = np.roots(den + g * n)
    return bool(np.all(r.real < -1e-13 * np.abs(r)))


def _inside(lim: vs.StabilityLimits, g: float) -> bool:
    return any(lo < g and (hi is None or g < hi) for lo, hi in lim.stable_gain_intervals)


def check(build: Any, timeout: int) -> dict[str, Any]:
    """Build the loop and run the engine on it, with the pole oracle for rational loops."""
    signal.alarm(timeout)
    t0 = time.perf_counter()
    try:
        loop = build()
        lim = vs.stability_limits(loop)
    except Hang:
        return {"status": "hang"}
    except Exception as exc:  # the probe reports every failure
        signal.alarm(0)
        return {"status": "refused" if isinstance(exc, vs.VibstabError) else "crash",
                "error": f"{type(exc).__name__}: {exc}"[:160]}
    signal.alarm(0)
    out: dict[str, Any] = {"status": "ok", "seconds": round(time.perf_counter() - t0, 4),
                           "max_gain": lim.max_gain}
    bad = []
    if loop.is_rational:
        edges = [e for iv in lim.stable_gain_intervals for e in iv if e not in (None, 0.0)]
        gains = [e * f for e in edges for f in (1 - 1e-6, 1 + 1e-6)] + [1e-3, 1.0, 1e3]
        bad = [f"g={g:.6g}" for g in gains if _stable_poles(loop, g) != _inside(lim, g)]
    if bad:
        out.update(status="WRONG", disagree=bad)
    return out


FB = ("acceleration", "velocity", "displacement")


def cases(which: str) -> list[tuple[dict[str, Any], Any]]:
    """The configurations of one sweep: (description, builder)."""
    out: list[tuple[dict[str, Any], Any]] = []
    if which == "zeta":
        for fb in FB:
            for z in (1e-9, 1e-7, 1e-6, 1e-5, 1e-3, 0.1, 1, 10, 1e2, 1e3, 1e4, 1e6):
                for kw in ({}, {"alphas": [10.0, 10.0]}, {"lowpass": [5.0, 500.0]},
                           {"alphas": [100.0], "lowpass": [10.0]}):
                    out.append(({"feedback": fb, "zeta": z, **kw},
                                lambda fb=fb, z=z, kw=kw: _raw(fb, z, kw)))
    elif which in ("alpha", "beta"):
        for fb in FB:
            for x in (1e-10, 1e-8, 1e-6, 1e-4, 1e-2, 1, 1e2, 1e4, 1e6, 1e8, 1e10, 1e12):
                for z in (1e-6, 0.05, 1e3):
                    for n in (1, 3):
                        kw = ({"alphas": [x] * n, "lowpass": [5.0]} if which == "alpha"
                              else {"alphas": [10.0], "lowpass": [x] * n})
                        out.append(({"feedback": fb, "zeta": z, **kw},
                                    lambda fb=fb, z=z, kw=kw: _raw(fb, z, kw)))
    elif which == "count":
        for fb in FB:
            for n in (4, 8, 12, 16, 20, 30):
                for kw in ({"alphas": [10.0] * n}, {"lowpass": [10.0] * n},
                           {"alphas": list(np.geomspace(1, 100, n)),
                            "lowpass": list(np.geomspace(2, 200, n))}):
                    out.append(({"feedback": fb, "n": n, "blocks": sum(map(len, kw.values()))},
                                lambda fb=fb, kw=kw: _raw(fb, 0.05, kw)))
    elif which == "tau":
        for fb in FB:
            for tau in (1e-9, 1e-6, 1e-3, 0.1, 1, 10, 100, 1e3):
                for z in (1e-6, 0.05, 1e3):
                    for kw in ({}, {"alphas": [10.0, 10.0], "lowpass": [5.0, 500.0]}):
                        out.append(({"feedback": fb, "zeta": z, "tau": tau, **kw},
                                    lambda fb=fb, z=z, tau=tau, kw=kw: _raw(fb, z, kw, tau)))
    return out


def _raw(fb: str, zeta: float, kw: dict[str, Any], tau: float = 0.0) -> Loop:
    """A loop built from blocks without the domain checks, to probe past the edges."""
    plant = object.__new__(vs.Plant)
    object.__setattr__(plant, "zeta", float(zeta))
    for name in ("mass_kg", "stiffness_n_per_m", "damping_ns_per_m"):
        object.__setattr__(plant, name, None)
    blocks: list[Any] = []
    for a in kw.get("alphas", []):
        b = object.__new__(vs.HighPass)
        object.__setattr__(b, "alpha", float(a))
        blocks.append(b)
    for beta in kw.get("lowpass", []):
        b = object.__new__(vs.LowPass)
        object.__setattr__(b, "beta", float(beta))
        blocks.append(b)
    if tau:
        b = object.__new__(vs.Delay)
        object.__setattr__(b, "tau", float(tau))
        blocks.append(b)
    loop = object.__new__(Loop)
    object.__setattr__(loop, "plant", plant)
    object.__setattr__(loop, "feedback", fb)
    object.__setattr__(loop, "chain", tuple(blocks))
    return loop


def main() -> None:
    """Run one sweep and print JSON lines."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("which", choices=("zeta", "alpha", "beta", "count", "tau"))
    ap.add_argument("--timeout", type=int, default=8)
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    signal.signal(signal.SIGALRM, _on_alarm)
    for cfg, build in cases(args.which):
        cfg = {k: (v if not isinstance(v, list) else [float(x) for x in v][:3])
               for k, v in cfg.items()}
        print(json.dumps({"case": cfg, **check(build, args.timeout)}, default=float),
              flush=True)


if __name__ == "__main__":
    main()
