"""A long property run (issue 10): stability verdicts against independent oracles.

Over 10,000 seeded configurations (7,000 rational, 3,000 with a delay) the verdict
that :func:`vibstab.stability_limits` implies at a gain (stable iff the gain lies in a
stable interval) is checked at gains just below and just above every interval edge
and at random gains:

* rational loops: the closed-loop poles, ``numpy.roots(D + g N)`` with ``L0 = N / D``
  from :meth:`vibstab.Loop.tf`; the edge itself is located by bisection on the sign of
  the largest real part, and its relative distance from vibstab's edge is recorded;
* delayed loops: the argument principle, the winding of ``1 + g L0(j Omega)`` counted
  by dense, adaptively refined sampling of ``N(j Omega) / D(j Omega) exp(-j 2 pi tau
  Omega)`` (evaluated with ``numpy.polyval``, not with vibstab's factors) up to a
  frequency past which ``|g L0| < 1e-3``.

Run with ``python -m pytest -m slow tests/test_property_run.py -s``; it prints the
count, the worst discrepancy and the run time.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import pytest

import vibstab as vs

N_RATIONAL = 7000
N_DELAYED = 3000
EDGE_REL = 1e-6  # rational: relative offset of the gains either side of an edge
EDGE_REL_DELAY = 1e-5  # delayed: the sampled oracle resolves the edge less finely
FEEDBACK = ("acceleration", "velocity", "displacement")


@dataclass
class Tally:
    """Figures of the run."""

    configs: int = 0
    verdicts: int = 0
    mismatches: list[str] = field(default_factory=list)
    worst_edge_rel: float = 0.0
    skipped: int = 0


def _config(rng: np.random.Generator, delayed: bool) -> vs.Loop:
    fb = FEEDBACK[int(rng.integers(3))]
    zeta = float(10 ** rng.uniform(-3, 0.3))
    alphas = [float(10 ** rng.uniform(-0.5, 2.5)) for _ in range(int(rng.integers(0, 4)))]
    n_lp = int(rng.integers(1 if (delayed and fb == "acceleration") else 0, 4))
    betas = [float(10 ** rng.uniform(-0.5, 2.5)) for _ in range(n_lp)]
    tau = float(10 ** rng.uniform(-3, -0.3)) if delayed else 0.0
    return vs.make_loop(fb, zeta, alphas=alphas, lowpass=betas, delay=tau)


def _inside(lim: vs.StabilityLimits, g: float) -> bool:
    return any(lo < g and (hi is None or g < hi) for lo, hi in lim.stable_gain_intervals)


def _near_edge(lim: vs.StabilityLimits, g: float, rel: float) -> bool:
    edges = [e for iv in lim.stable_gain_intervals for e in iv if e not in (None, 0.0)]
    return any(abs(g - e) <= rel * e for e in edges)


# ---------------------------------------------------------------- rational oracle


def _char(loop: vs.Loop) -> tuple[np.ndarray, np.ndarray]:
    num, den = loop.tf()
    n = np.zeros(den.size)
    n[den.size - num.size:] = num
    return den, n


def _max_re(den: np.ndarray, num: np.ndarray, g: float) -> float:
    return float(np.max(np.roots(den + g * num).real))


def _poles_stable(den: np.ndarray, num: np.ndarray, g: float) -> bool:
    return _max_re(den, num, g) < 0.0


def _oracle_edge(den: np.ndarray, num: np.ndarray, e: float) -> float | None:
    """The gain near ``e`` where the largest real part of the poles changes sign."""
    lo, hi = e * (1 - 1e-3), e * (1 + 1e-3)
    s_lo, s_hi = _max_re(den, num, lo) < 0, _max_re(den, num, hi) < 0
    if s_lo == s_hi:
        return None
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if (_max_re(den, num, mid) < 0) == s_lo:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-14 * e:
            break
    return 0.5 * (lo + hi)


def _check_rational(loop: vs.Loop, rng: np.random.Generator, t: Tally) -> None:
    lim = vs.stability_limits(loop)
    den, num = _char(loop)
    edges = [e for iv in lim.stable_gain_intervals for e in iv if e not in (None, 0.0)]
    gains = [e * (1 - EDGE_REL) for e in edges] + [e * (1 + EDGE_REL) for e in edges]
    for e in edges:
        got = _oracle_edge(den, num, e)
        if got is None:
            t.mismatches.append(f"no pole crossing near edge {e:.6g}: {loop.describe()}")
        else:
            t.worst_edge_rel = max(t.worst_edge_rel, abs(got - e) / e)
    scale = lim.max_gain or 1.0
    gains += [scale * float(10 ** rng.uniform(-3, 3)) for _ in range(4)]
    for g in gains:
        if g not in gains[: 2 * len(edges)] and _near_edge(lim, g, 1e-4):
            t.skipped += 1
            continue
        t.verdicts += 1
        if _poles_stable(den, num, g) != _inside(lim, g):
            t.mismatches.append(f"g={g:.9g}: poles say {_poles_stable(den, num, g)}, "
                                f"intervals {lim.stable_gain_intervals}: {loop.describe()}")


# ---------------------------------------------------------------- delayed oracle


def _l0(loop: vs.Loop, w: np.ndarray) -> np.ndarray:
    num, den = loop.tf()
    p = 1j * w
    return np.asarray(np.polyval(num, p) / np.polyval(den, p)
                      * np.exp(-2j * math.pi * loop.tau * w))


def _winding_stable(loop: vs.Loop, g: float) -> bool | None:
    """Argument principle: stable iff ``1 + g L0`` does not wind around 0 (None: unresolved)."""
    w_top = 10.0
    while g * abs(_l0(loop, np.array([w_top]))[0]) > 1e-3 or w_top < 1e3:
        w_top *= 2.0
        if w_top > 1e7:
            return None
    # beyond w_top the magnitude keeps falling (strictly proper rational part)
    n_lin = int(min(4e5, 40 * loop.tau * w_top + 2000))
    w = np.unique(np.concatenate([np.geomspace(1e-5, w_top, 20000),
                                  np.linspace(0.0, w_top, n_lin)]))
    f = 1.0 + g * _l0(loop, w)
    for _ in range(40):
        step = np.angle(f[1:] / f[:-1])
        bad = np.flatnonzero(np.abs(step) > 0.2)
        if bad.size == 0:
            break
        mid = 0.5 * (w[bad] + w[bad + 1])
        w = np.insert(w, bad + 1, mid)
        f = np.insert(f, bad + 1, 1.0 + g * _l0(loop, mid))
    else:
        return None
    total = float(np.sum(np.angle(f[1:] / f[:-1])))
    return abs(total) < math.pi


def _check_delayed(loop: vs.Loop, rng: np.random.Generator, t: Tally) -> None:
    lim = vs.stability_limits(loop)
    edges = [e for iv in lim.stable_gain_intervals for e in iv if e not in (None, 0.0)]
    gains = [e * (1 - EDGE_REL_DELAY) for e in edges] + [e * (1 + EDGE_REL_DELAY)
                                                           for e in edges]
    scale = lim.max_gain or 1.0
    gains += [scale * float(10 ** rng.uniform(-2, 2)) for _ in range(3)]
    for i, g in enumerate(gains):
        if i >= 2 * len(edges) and _near_edge(lim, g, 1e-3):
            t.skipped += 1
            continue
        oracle = _winding_stable(loop, g)
        if oracle is None:
            t.skipped += 1
            continue
        t.verdicts += 1
        if oracle != _inside(lim, g):
            t.mismatches.append(f"g={g:.9g}: winding says {oracle}, intervals "
                                f"{lim.stable_gain_intervals}: {loop.describe()}")


@pytest.mark.slow
def test_property_run_verdicts_against_poles_and_winding(
    capsys: pytest.CaptureFixture[str],
) -> None:
    rng = np.random.default_rng(20261215)
    start = time.perf_counter()
    rational, delayed = Tally(), Tally()
    for _ in range(N_RATIONAL):
        _check_rational(_config(rng, delayed=False), rng, rational)
        rational.configs += 1
    t_rational = time.perf_counter() - start
    for _ in range(N_DELAYED):
        _check_delayed(_config(rng, delayed=True), rng, delayed)
        delayed.configs += 1
    elapsed = time.perf_counter() - start
    with capsys.disabled():
        print(f"\nrational: {rational.configs} configurations, {rational.verdicts} verdicts, "
              f"{len(rational.mismatches)} mismatches, {rational.skipped} skipped, worst "
              f"relative edge discrepancy {rational.worst_edge_rel:.3g}, {t_rational:.1f} s")
        print(f"delayed: {delayed.configs} configurations, {delayed.verdicts} verdicts, "
              f"{len(delayed.mismatches)} mismatches, {delayed.skipped} skipped, "
              f"{elapsed - t_rational:.1f} s; total {elapsed:.1f} s")
        for m in (rational.mismatches + delayed.mismatches)[:20]:
            print("  ", m)
    assert rational.configs + delayed.configs >= 10_000
    assert not rational.mismatches and not delayed.mismatches
