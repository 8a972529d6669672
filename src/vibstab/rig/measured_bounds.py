"""What a measured loop's answer rests on: out-of-range bounds and error bars.

A measured block is known at its samples only. Two things are therefore assumed,
and every answer states them:

**Beyond the measured range** (``side_bounds``), a bound of each block's
magnitude on each side, from one of

* ``"end"`` (the default): beyond each end, the block's magnitude does not exceed
  its value at that end (times the stated noise). A device whose response rolls
  off inside the data -- an anti-alias filter at -52 dB at the top of the sweep, an
  integrator -- keeps rolling off; one that is flat at the end stays flat.
* ``"trend"``: beyond each end, the magnitude follows the power law fitted (least
  squares in log-log) over the last decade of the data, its exponent widened by
  0.05 outward.
* ``"peak"``: the block's largest measured magnitude on both sides (the bound of
  vibstab <= 0.4; rarely assesses a rig whose roll-off is measured).
* ``strict=True``: only bounds stated with the block
  (``Measured.max_magnitude_below``, ``_above``, ``_outside``);
  a side with no stated bound is unbounded, and the answer is proved from stated
  bounds only.

**Between samples** (``sample_errors``), the true response differs from the
interpolation (straight lines in ``ln |H|`` and phase against ``ln f``) by at most

    ``e_k = SAFETY * h_k^2 / 8 * c_k + noise``

on the segment ``k`` of width ``h_k`` (in ``ln f``): the interpolation error [1]_ of a
function whose second derivative is at most ``SAFETY = 2`` times ``c_k``, the
largest second divided difference of the samples over the segment and its two
neighbours; ``noise`` is the block's stated sample error (magnitude %, phase
degrees, as bounds). The assumption is that the response curves between samples
no more than twice as fast as the samples show: no resonance narrower than the
sample spacing.

From these, ``limit_intervals`` encloses the max gain and the critical
frequency and ``margin_intervals`` the phase and delay margins.

References
----------
.. [1] G. Dahlquist, A. Bjorck, *Numerical Methods in Scientific Computing*, vol. 1,
   SIAM, 2008, sec. 4.2 (the error ``h^2/8 max|f''|`` of linear interpolation).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._factors import Factors
from .._terms import Terms
from .._types import FloatArray
from .measured import Measured

Outside = Literal["end", "trend", "peak"]
OUTSIDE_MODES: tuple[str, ...] = ("end", "trend", "peak")
"""The assumptions beyond the measured range (see the module docstring)."""
SAFETY = 2.0
"""Factor on the curvature seen in the samples that bounds the curvature between them."""
TREND_DECADES = 1.0
"""The trend is fitted over this many decades at each end."""
TREND_WIDEN = 0.05
"""The trend's exponent is widened outward by this much (conservative rounding)."""
REFINE = 8
"""Points per search-grid interval on which the error sets are scanned."""


@dataclass(frozen=True)
class SideBound:
    """``prod |M_i(w)| <= value * (w / edge)^slope`` beyond one end of the range.

    Attributes
    ----------
    value : float
        The bound at ``edge`` (``inf``: unbounded).
    slope : float
        Exponent in ``w`` (0: flat).
    edge : float
        Normalised frequency the power law is referred to.
    text : str
        The assumption, in words.
    """

    value: float
    slope: float
    edge: float
    text: str


def _noise_factor(m: Measured) -> float:
    return 1.0 / (1.0 - m.noise_magnitude_pct / 100.0)


def _trend(m: Measured, side: str) -> float:
    """Log-log slope fitted over the last decade at ``side``, widened outward."""
    x, y = m._log_w, m._log_mag
    span = TREND_DECADES * math.log(10.0)
    sel = x <= x[0] + span if side == "below" else x >= x[-1] - span
    if np.count_nonzero(sel) < 2:
        sel = np.zeros(x.size, bool)
        sel[:2] = side == "below"
        sel[-2:] = side != "below"
    slope = float(np.polyfit(x[sel], y[sel], 1)[0])
    return slope - TREND_WIDEN if side == "below" else slope + TREND_WIDEN


def block_side_bound(m: Measured, side: str, outside: str, strict: bool
                     ) -> tuple[float, float, str] | None:
    """``(value at the block's edge, slope, words)`` for one block, or None (unbounded)."""
    stated = m.max_magnitude_below if side == "below" else m.max_magnitude_above
    if stated is None:
        stated = m.max_magnitude_outside
    if stated is not None:
        return float(stated), 0.0, f"|{m.name}| <= {stated:.3g} (stated)"
    if strict:
        return None
    nf = _noise_factor(m)
    if outside == "peak":
        return m.max_magnitude * nf, 0.0, f"|{m.name}| <= its peak {m.max_magnitude:.3g}"
    end = float(np.exp(m._log_mag[0 if side == "below" else -1])) * nf
    if outside == "end":
        return end, 0.0, f"|{m.name}| <= {end:.3g}, its value at the {side_end(side)} end"
    s = _trend(m, side)
    return end, s, (f"|{m.name}| follows its last-decade trend ({20 * s:+.1f} dB/decade "
                    f"from {end:.3g})")


def side_end(side: str) -> str:
    """``"lower"`` or ``"upper"``."""
    return "lower" if side == "below" else "upper"


def side_bounds(measured: Sequence[Measured], lo: float, hi: float, outside: str,
                strict: bool) -> dict[str, SideBound]:
    """The bound of ``prod |M_i|`` below ``lo`` and above ``hi`` (the common range).

    Between the common edge and a block's own edge the block is known by its data;
    there its bound is the largest of its samples beyond the common edge and its
    own edge bound. Per-block power laws are referred to the outermost edge
    (conservatively: a rising law is scaled up to it).
    """
    out: dict[str, SideBound] = {}
    for side in ("below", "above"):
        value, slope, texts = 1.0, 0.0, []
        edges = [m.omega_min if side == "below" else m.omega_max for m in measured]
        ref = min(edges) if side == "below" else max(edges)
        for m, e in zip(measured, edges, strict=True):
            b = block_side_bound(m, side, outside, strict)
            if b is None:
                value = math.inf
                texts.append(f"no bound stated for {m.name} {side} its range (strict)")
                continue
            v, s, words = b
            edge_w = lo if side == "below" else hi
            beyond = m._log_mag[m.Omega < lo] if side == "below" else m._log_mag[m.Omega > hi]
            # its data beyond the common edge, and its interpolated value at the edge
            at_edge = float(m.logmag(np.array([edge_w]))[0])
            v = max(v, float(np.exp(max([at_edge, *beyond.tolist()]))) * _noise_factor(m))
            ratio = ref / e
            value *= v * max(1.0, ratio**s)
            slope += s
            texts.append(words)
        out[side] = SideBound(value, slope, ref, "; ".join(texts))
    return out


def _order(p: np.polynomial.Polynomial, at_zero: bool) -> int:
    c = np.asarray(p.coef)
    nz = np.flatnonzero(c != 0.0)
    return int(nz[0] if at_zero else nz[-1])


def sup_power(f: Factors, a: float, b: float, slope: float, edge: float) -> float:
    """``sup |A(j w)| (w/edge)^slope`` over ``a <= w <= b`` (``a`` may be 0, ``b`` inf).

    Notes
    -----
    ``|A|^2 w^(2 s) = N w^(2 s) / D``; its derivative vanishes where
    ``w (N' D - N D') + 2 s N D = 0``, a polynomial. The sup is at an end (or its
    limit, from the orders of ``N`` and ``D`` at 0 and infinity) or at a real root.
    """
    num, den = f.squared_magnitude()  # |A(j w)|^2; the delay does not count
    P = np.polynomial.Polynomial
    crit = (P([0.0, 1.0]) * (num.deriv() * den - num * den.deriv())
            + 2.0 * slope * num * den).trim()
    cand: list[float] = []
    if crit.degree() >= 1:
        for r in np.asarray(crit.roots(), dtype=complex):
            x = float(r.real)
            if abs(r.imag) <= 1e-6 * max(abs(r), 1e-300) and a <= x <= b and x > 0.0:
                cand.append(x)
    scales = f.scales()
    lo_end = a if a > 0.0 else 1e-6 * min(b, float(np.min(scales, initial=1.0)))
    hi_end = b if math.isfinite(b) else 1e6 * max(a, 1.0, float(np.max(scales, initial=1.0)))
    cand.extend(np.geomspace(lo_end, hi_end, 64).tolist())
    w = np.asarray(cand)
    vals = [float(np.max(np.exp(f.logmag(w)) * (w / edge) ** slope))]
    if a == 0.0:
        e0 = 0.5 * (_order(num, True) - _order(den, True)) + slope
        vals.append(math.inf if e0 < 0 else 0.0 if e0 > 0 else
                    abs(f.value_at_zero()) * edge**-slope)
    if math.isinf(b):
        ei = 0.5 * (_order(num, False) - _order(den, False)) + slope
        if ei > 0:
            vals.append(math.inf)
        elif ei == 0:
            vals.append(float(np.exp(f.logmag(np.array([1e12 * hi_end])))[0]
                              * (1e12 * hi_end / edge) ** slope))
    return max(vals) * (1.0 + 1e-9)


def side_magnitude(f: Factors, bound: SideBound, a: float, b: float) -> float:
    """Bound of ``|L0|`` on ``[a, b]`` outside the range: ``sup |A| * (bound on M)``."""
    if not math.isfinite(bound.value):
        return math.inf
    e, s = bound.edge, bound.slope
    if a < e < b:   # data of some blocks between the common edge and ``e``: flat there
        if math.isinf(b):
            flat = sup_power(f, a, e, 0.0, e) * max(1.0, (a / e) ** s)
            return float(max(flat, sup_power(f, e, b, s, e)) * bound.value)
        flat = sup_power(f, e, b, 0.0, e) * max(1.0, (b / e) ** s)
        return float(max(flat, sup_power(f, a, e, s, e)) * bound.value)
    return sup_power(f, a, b, s, e) * bound.value


# --- between samples ----------------------------------------------------------------


def _curvature(x: FloatArray, y: FloatArray, step: int) -> FloatArray:
    """Largest ``|y''|`` seen over each segment and its neighbours (divided differences).

    The second divided difference is taken over samples ``step`` apart (``step > 1``
    for noisy dense data, where neighbouring differences would measure the noise).
    """
    n = x.size
    c = np.zeros(n - 1)
    if n < 3:
        return c
    m = max(1, min(step, (n - 1) // 2))
    j = np.arange(m, n - m)
    s1 = (y[j] - y[j - m]) / (x[j] - x[j - m])
    s2 = (y[j + m] - y[j]) / (x[j + m] - x[j])
    d2 = np.abs(2.0 * (s2 - s1) / (x[j + m] - x[j - m]))
    at = np.zeros(n)
    at[j] = d2
    at[:m] = d2[0]
    at[n - m:] = d2[-1]
    # each segment: the samples at its ends and one beyond each, over the stencil's reach
    for k in range(n - 1):
        a, b = max(k - m, 0), min(k + 1 + m, n - 1)
        c[k] = float(np.max(at[a : b + 1]))
    return c


def _segment_errors(x: FloatArray, y: FloatArray, noise: float) -> FloatArray:
    """``SAFETY`` times the curvature bound of each segment (see the module docstring)."""
    h = np.diff(x)
    step = 1
    if noise > 0.0 and h.size:
        step = max(1, round(0.05 * math.log(10.0) / float(np.median(h))))
    return np.asarray(SAFETY * _curvature(x, y, step))


@dataclass(frozen=True)
class SampleErrors:
    """Error bounds of one block's interpolated phase and log-magnitude.

    On the segment ``[x_k, x_k+1]`` (``x = ln w``) the bound is
    ``(x - x_k)(x_k+1 - x) / 2 * M_k + noise``: the error of linear interpolation of a
    function with ``|y''| <= M_k`` (``M_k`` from ``_curvature`` times ``SAFETY``),
    zero at the samples but for the noise.
    """

    log_w: FloatArray
    phase_curv: FloatArray
    logmag_curv: FloatArray
    phase_noise: float
    logmag_noise: float

    @classmethod
    def of(cls, m: Measured) -> SampleErrors:
        """The bounds of block ``m``: sampling and its stated noise."""
        e_ph = math.radians(m.noise_phase_deg)
        e_mag = -math.log(1.0 - m.noise_magnitude_pct / 100.0)
        return cls(m._log_w, _segment_errors(m._log_w, m._phase, e_ph),
                   _segment_errors(m._log_w, m._log_mag, e_mag), e_ph, e_mag)

    def at(self, w: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The bounds at ``w`` (phase, log-magnitude)."""
        x = np.log(w)
        lw = self.log_w
        k = np.clip(np.searchsorted(lw, x, side="right") - 1, 0, lw.size - 2)
        q = np.clip((x - lw[k]) * (lw[k + 1] - x), 0.0, None) / 2.0
        return (q * self.phase_curv[k] + self.phase_noise,
                q * self.logmag_curv[k] + self.logmag_noise)


def sample_errors(measured: Sequence[Measured]) -> list[SampleErrors]:
    """:class:`SampleErrors` of each block."""
    return [SampleErrors.of(m) for m in measured]


@dataclass(frozen=True)
class Envelope:
    """The interpolated loop and its error bounds on a fine grid of the measured range."""

    w: FloatArray
    phase: FloatArray
    logmag: FloatArray
    d_phase: FloatArray
    d_logmag: FloatArray
    terms: Terms
    errors: tuple[SampleErrors, ...]

    @classmethod
    def build(cls, terms: Terms, errors: Sequence[SampleErrors], grid: FloatArray
              ) -> Envelope:
        """Evaluate on ``grid`` refined by ``REFINE`` points per interval."""
        t = np.linspace(0.0, 1.0, REFINE + 1)[:-1]
        lg = np.log(grid)
        fine = np.exp(np.concatenate([(lg[:-1, None] + np.diff(lg)[:, None] * t).ravel(),
                                      lg[-1:]]))
        dp = np.zeros(fine.size)
        dm = np.zeros(fine.size)
        for e in errors:
            a, b = e.at(fine)
            dp += a
            dm += b
        return cls(fine, terms.phase(fine), terms.logmag(fine), dp, dm, terms, tuple(errors))

    def at(self, w: float) -> tuple[float, float, float, float]:
        """``(phase, logmag, d_phase, d_logmag)`` at one frequency."""
        x = np.array([w])
        dp = dm = 0.0
        for e in self.errors:
            a, b = e.at(x)
            dp += float(a[0])
            dm += float(b[0])
        return float(self.terms.phase(x)[0]), float(self.terms.logmag(x)[0]), dp, dm

    def edge(self, inside: float, outside: float, ok: Callable[[float], bool]) -> float:
        """The boundary of ``ok`` between two frequencies (bisection in ``ln w``)."""
        a, b = inside, outside
        for _ in range(40):
            mid = math.sqrt(a * b)
            if ok(mid):
                a = mid
            else:
                b = mid
            if abs(math.log(b / a)) < 1e-12:
                break
        return b

    def component(self, ok: np.ndarray, w0: float) -> tuple[int, int] | None:
        """Index range of the run of ``ok`` around ``w0`` (one point beyond each end)."""
        i = int(np.clip(np.searchsorted(self.w, w0), 0, self.w.size - 1))
        if not ok[i]:
            if i > 0 and ok[i - 1]:
                i -= 1
            else:
                return None
        lo = hi = i
        while lo > 0 and ok[lo - 1]:
            lo -= 1
        while hi < self.w.size - 1 and ok[hi + 1]:
            hi += 1
        return max(lo - 1, 0), min(hi + 1, self.w.size - 1)


def _level(phase: float) -> float:
    """The odd multiple of pi nearest to ``phase``."""
    return (2.0 * round((phase / math.pi - 1.0) / 2.0) + 1.0) * math.pi


def _level_distance(phase: FloatArray) -> FloatArray:
    return np.asarray(np.abs(phase - (2.0 * np.round((phase / math.pi - 1.0) / 2.0) + 1.0)
                             * math.pi))


@dataclass(frozen=True)
class CrossingSet:
    """Where a crossing of the true locus may be, and at what gain it acts."""

    frequency: tuple[float, float]
    gain: tuple[float, float]
    direction: int


def crossing_sets(env: Envelope, crossings: Sequence[tuple[float, int]]
                  ) -> tuple[list[CrossingSet], list[CrossingSet]]:
    """Sets of the found crossings, and of near misses (possible extra pairs).

    A crossing's set is the run of frequencies around it where the phase is within
    its error of the level; its gains are ``1/(|L0| e^(+-d))`` over the set. A near
    miss is a run where the phase comes within its error of an odd multiple of pi
    without an interpolated crossing: the true locus may cross there twice.
    """
    near = _level_distance(env.phase) <= env.d_phase
    used = np.zeros(env.w.size, bool)
    sets = []
    for w0, d in crossings:
        lev = _level(float(env.terms.phase(np.array([w0]))[0]))
        ok = np.abs(env.phase - lev) <= env.d_phase
        rng = env.component(ok, w0)
        if rng is None:
            i = int(np.clip(np.searchsorted(env.w, w0), 1, env.w.size - 1))
            rng = (i - 1, i)
        a, b = rng
        used[a : b + 1] = True

        def inside(w: float, lev: float = lev) -> bool:
            ph, _, dp, _ = env.at(w)
            return abs(ph - lev) <= dp

        w_a = env.w[a] if ok[a] else env.edge(float(env.w[a + 1]) if ok[a + 1] else w0,
                                             float(env.w[a]), inside)
        w_b = env.w[b] if ok[b] else env.edge(float(env.w[b - 1]) if ok[b - 1] else w0,
                                             float(env.w[b]), inside)
        sets.append(_set(env, a, b, d, (float(w_a), float(w_b))))
    misses = []
    free = near & ~used
    i = 0
    while i < env.w.size:
        if free[i]:
            j = i
            while j + 1 < env.w.size and free[j + 1]:
                j += 1
            misses.append(_set(env, max(i - 1, 0), min(j + 1, env.w.size - 1), 0))
            i = j + 1
        else:
            i += 1
    return sets, misses


def _set(env: Envelope, a: int, b: int, d: int,
         edges: tuple[float, float] | None = None) -> CrossingSet:
    """The set spanning fine-grid points ``a..b`` (or the refined ``edges`` inside)."""
    w1, w2 = (float(env.w[a]), float(env.w[b])) if edges is None else edges
    sel = (env.w >= w1) & (env.w <= w2)
    lm = list(env.logmag[sel] + env.d_logmag[sel])
    ln = list(env.logmag[sel] - env.d_logmag[sel])
    for w in (w1, w2):
        _, m, _, dm = env.at(w)
        lm.append(m + dm)
        ln.append(m - dm)
    return CrossingSet((w1, w2), (float(np.exp(-max(lm))), float(np.exp(-min(ln)))), d)


def _onset(events: list[tuple[float, int]]) -> float | None:
    """First gain at which the clockwise count ``-sum(2 d)`` is positive."""
    count = 0
    items = sorted(events)
    i = 0
    while i < len(items):
        g = items[i][0]
        while i < len(items) and items[i][0] <= g:
            count -= 2 * items[i][1]
            i += 1
        if count > 0:
            return g
    return None


@dataclass(frozen=True)
class _Group:
    """Overlapping crossing sets: where the true locus crosses ``net`` times net."""

    frequency: tuple[float, float]
    gain: tuple[float, float]
    net: int
    extra: bool          # more crossings than the net may hide in it


def _groups(sets: Sequence[CrossingSet], misses: Sequence[CrossingSet]) -> list[_Group]:
    """Merge sets (and near misses) whose frequency ranges overlap."""
    out: list[_Group] = []
    for s in sorted([*sets, *misses], key=lambda s: s.frequency[0]):
        miss = s.direction == 0
        if out and s.frequency[0] <= out[-1].frequency[1]:
            g = out[-1]
            out[-1] = _Group((g.frequency[0], max(g.frequency[1], s.frequency[1])),
                             (min(g.gain[0], s.gain[0]), max(g.gain[1], s.gain[1])),
                             g.net + s.direction, True)
        else:
            out.append(_Group(s.frequency, s.gain, s.direction, miss))
    return out


def limit_intervals(
    sets: Sequence[CrossingSet], misses: Sequence[CrossingSet], cap: float
) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """Enclosures ``(max gain, critical frequency)`` of the true limit, or None.

    Overlapping sets are merged into groups: at the ends of a group the phase is
    provably on the same side of the level as the interpolated one, so the true
    crossings in it have the same net direction as the interpolated ones. The
    clockwise count is largest when a destabilising group (net ``d = -1``: phase
    decreasing) acts at its lowest gain, a stabilising one at its highest, and a
    group that may hide extra crossings (several sets, or a near miss) adds a
    destabilising-stabilising pair over its gain range: that onset is a lower bound
    of the true max gain. Net crossings at the opposite ends, without pairs, give
    the upper bound. The critical frequency lies in the union of the groups that
    may destabilise (net ``<= 0``) with gains meeting that interval. None when the
    lower bound is not below ``cap`` (nothing proven).
    """
    low: list[tuple[float, int]] = []
    high: list[tuple[float, int]] = []
    groups = _groups(sets, misses)
    for gr in groups:
        g1, g2 = gr.gain
        d = 1 if gr.net > 0 else -1
        for _ in range(abs(gr.net)):
            low.append((g1 if d < 0 else g2, d))
            high.append((g2 if d < 0 else g1, d))
        if gr.extra:
            low += [(g1, -1), (g2, 1)]
    g_lo = _onset([e for e in low if e[0] < cap])
    if g_lo is None:
        return None
    g_hi = _onset([e for e in high if e[0] < cap])
    top = math.inf if g_hi is None else g_hi
    cands = [gr for gr in groups if (gr.net < 0 or gr.extra)
             and gr.gain[0] <= top and gr.gain[1] >= g_lo]
    w_lo = min(gr.frequency[0] for gr in cands)
    w_hi = max(gr.frequency[1] for gr in cands)
    return (g_lo, top), (w_lo, w_hi)


def phase_step_warnings(measured: Sequence[Measured]) -> list[str]:
    """Blocks whose unwrapped phase steps by more than 90 degrees between samples."""
    out = []
    for m in measured:
        step = np.abs(np.diff(m._phase))
        big = np.flatnonzero(step > 0.5 * math.pi)
        if big.size:
            fn = m.natural_frequency_hz
            at = (f"{m.Omega[big[0]] * fn:.4g} Hz" if fn is not None
                  else f"Omega = {m.Omega[big[0]]:.4g}")
            out.append(f"{m.name}: the phase steps by up to {math.degrees(step.max()):.0f} "
                       f"degrees between samples from {at} up; a delay there may be aliased "
                       "(measure more densely); the answer assumes it is not")
    return out


@dataclass(frozen=True)
class Assessment:
    """What :func:`assess` finds: side bounds, the cap, intervals and words."""

    bound_below: float
    bound_above: float
    cap: float
    max_gain_interval: tuple[float, float] | None
    critical_frequency_interval: tuple[float, float] | None
    assumption: str
    warnings: tuple[str, ...]
    envelope: Envelope | None


def search_grid(terms: Terms, lo: float, hi: float, points_per_decade: int) -> FloatArray:
    """The crossing search's initial grid: log grid, samples, analytic roots' parts."""
    n = max(2, int(points_per_decade * math.log10(hi / lo)) + 1)
    parts = [np.geomspace(lo, hi, n), np.abs(terms.roots.imag)]
    parts += [np.exp(s.log_w) for s in terms.sampled]
    grid = np.unique(np.concatenate(parts))
    return np.asarray(grid[(grid >= lo) & (grid <= hi)])


def assess(
    f: Factors, terms: Terms, measured: Sequence[Measured], lo: float, hi: float,
    found: Sequence[tuple[float, int]], *, outside: str = "end", strict: bool = False,
    outside_magnitude: float | None = None, points_per_decade: int = 20,
    max_gain: float | None = None,
) -> Assessment:
    """Bounds beyond the range, the cap ``1/max(B)``, and the limit's enclosures.

    ``outside_magnitude`` (a stated bound of ``prod |M_i|`` on both sides) overrides
    the blocks' bounds. ``max_gain`` is the interpolated max gain, if any: the
    intervals are computed for it.
    """
    if outside not in OUTSIDE_MODES:
        from ..errors import ParameterError

        raise ParameterError("outside", outside, "one of " + ", ".join(OUTSIDE_MODES))
    if outside_magnitude is not None:
        sb = {s: SideBound(float(outside_magnitude), 0.0, lo if s == "below" else hi,
                           f"prod |M| <= {outside_magnitude:.3g} (stated)")
              for s in ("below", "above")}
    else:
        sb = side_bounds(measured, lo, hi, outside, strict)
    b_low = side_magnitude(f, sb["below"], 0.0, lo)
    b_high = side_magnitude(f, sb["above"], hi, math.inf)
    bound = max(b_low, b_high)
    cap = math.inf if bound == 0.0 else 0.0 if math.isinf(bound) else 1.0 / bound
    how = ("strict: stated bounds only" if strict and outside_magnitude is None
           else f"outside = {outside!r}")
    words = (f"beyond the data ({how}): below, {sb['below'].text}; above, "
             f"{sb['above'].text}. Between samples: curvature <= {SAFETY:g} x the "
             "samples'; sample errors ")
    errors = sample_errors(measured)
    noisy = [m for m in measured if m.noise_magnitude_pct or m.noise_phase_deg]
    words += ("as stated: " + ", ".join(f"{m.name} {m.noise_magnitude_pct:g} %, "
                                        f"{m.noise_phase_deg:g} deg" for m in noisy)
              if noisy else "none stated (0)")
    env = None
    g_iv = w_iv = None
    if max_gain is not None:
        env = Envelope.build(terms, errors, search_grid(terms, lo, hi, points_per_decade))
        sets, misses = crossing_sets(env, found)
        res = limit_intervals(sets, misses, cap)
        if res is not None:
            (g1, g2), w_iv = res
            g_iv = (min(g1, max_gain), max(g2, max_gain))
    return Assessment(b_low, b_high, cap, g_iv, w_iv, words,
                      tuple(phase_step_warnings(measured)), env)


def digits_for(value: float, lo: float, hi: float) -> int:
    """Significant digits of ``value``: the last one at the place of the interval's width.

    At least 2 and at most 6 (the interval's ends are printed with as many).
    """
    width = hi - lo
    if not (math.isfinite(width) and width > 0.0 and value != 0.0):
        return 4 if not math.isfinite(width) else 6
    n = math.floor(math.log10(abs(value))) - math.floor(math.log10(width)) + 1
    return int(min(max(n, 2), 6))


def format_interval(value: float, lo: float, hi: float, unit: str = "") -> str:
    """``"4.617 kg (4.616 to 4.618)"``: the last digit at the place of the interval's width.

    Fixed-point for ``1e-3 <= |value| < 1e6`` (at least two significant digits),
    else :func:`digits_for` significant digits.
    """
    u = f" {unit}" if unit else ""
    width = hi - lo
    if math.isfinite(width) and width > 0.0 and 1e-3 <= abs(value) < 1e6:
        dec = max(0, -math.floor(math.log10(width)), 1 - math.floor(math.log10(abs(value))))
        fmt = f".{dec}f"
    else:
        fmt = f".{digits_for(value, lo, hi)}g"
    top = f"{hi:{fmt}}" if math.isfinite(hi) else "unbounded"
    return f"{value:{fmt}}{u} ({lo:{fmt}} to {top})"


__all__ = [
    "OUTSIDE_MODES",
    "SAFETY",
    "Assessment",
    "CrossingSet",
    "Envelope",
    "SampleErrors",
    "SideBound",
    "assess",
    "crossing_sets",
    "digits_for",
    "format_interval",
    "limit_intervals",
    "phase_step_warnings",
    "sample_errors",
    "search_grid",
    "side_bounds",
    "side_magnitude",
    "sup_power",
]
