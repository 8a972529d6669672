"""The vectorised exact engine: stability limits of a fixed chain over parameter arrays.

It gives the answers of :func:`vibstab.stability_limits` (to about 1e-12
relative) for millions of configurations of one :class:`~vibstab.maps.ChainStructure`, chunk by
chunk, so that memory is bounded by the chunk size. Configurations that the fast
path cannot certify are handed to the scalar engine and counted.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from .._results import SKIP, DictResult
from .._types import FloatArray
from ..errors import ParameterError
from ._chain import (
    ROOT_RADIUS,
    ChainStructure,
    Params,
    dlogmag,
    logmag,
    monotone_from,
    phase_offset,
    sq_magnitude,
)
from ._solve import (
    bracketed_newton,
    certify_roots,
    crossing_polynomials,
    rational_roots,
)

_HALF_PI = 0.5 * math.pi
_TWO_PI = 2.0 * math.pi
DEFAULT_CHUNK = 16384
#: Chunk of the compiled kernels when ``chunk`` is left at its default (they need no
#: working memory beyond the outputs; larger chunks only save Python overhead).
NUMBA_CHUNK = 1 << 18
MAX_DELAY_CROSSINGS = 4000
"""Crossings followed per configuration with a delay before giving it to the scalar engine."""
Backend = Literal["auto", "numba", "numpy"]
BACKEND_ENV = "VIBSTAB_MAP_BACKEND"
"""Environment variable choosing the default backend (``auto``, ``numba`` or ``numpy``)."""
NUMBA_MIN_CONFIGS = {False: 10_000_000, True: 2_000_000}
"""``auto`` imports numba for maps of at least this many configurations (rational, delay).

Importing numba (0.2-0.4 s CPU) and its first call of a cached kernel (0.5-0.8 s: numba
sets up its compiler once per process) cost about 1 s; the kernels save about 90 ns
per rational and 500 ns per delay configuration against NumPy, so they repay it from
about 1e7 rational or 2e6 delay configurations (``docs/notes/issue-13.md``). Once
numba is imported, ``auto`` always uses it.
"""


def numba_available() -> bool:
    """Whether numba can be imported (the ``[map]`` extra installs it)."""
    if "numba" in sys.modules:
        return sys.modules["numba"] is not None  # None: import blocked
    import importlib.util

    try:
        return importlib.util.find_spec("numba") is not None
    except (ImportError, ValueError):
        return False


def backend(choice: str | None = None, size: int = 0, delay: bool = False) -> str:
    """The backend that computes a map: ``"numba"`` or ``"numpy"``.

    Parameters
    ----------
    choice : {"auto", "numba", "numpy"}, optional
        Default: the environment variable ``VIBSTAB_MAP_BACKEND``, else ``"auto"``.
        ``"auto"`` picks numba when it is installed and either already imported or
        the map has at least ``NUMBA_MIN_CONFIGS`` configurations.
    size : int
        Number of configurations of the map.
    delay : bool
        Whether the chain has a delay.

    Raises
    ------
    ParameterError
        For an unknown choice, or ``"numba"`` when numba is not installed.

    Examples
    --------
    >>> backend("numpy")
    'numpy'
    """
    if choice is None:
        choice = os.environ.get(BACKEND_ENV, "auto") or "auto"
    if choice not in ("auto", "numba", "numpy"):
        raise ParameterError("backend", choice, "'auto', 'numba' or 'numpy'")
    if choice == "numpy":
        return "numpy"
    if choice == "numba":
        if not numba_available():
            raise ParameterError("backend", choice, "'numpy' or 'auto' (numba is not "
                                 "installed: pip install 'vibstab[map]')")
        return "numba"
    if not numba_available():
        return "numpy"
    if sys.modules.get("numba") is not None or size >= NUMBA_MIN_CONFIGS[delay]:
        return "numba"
    return "numpy"


@dataclass(frozen=True, eq=False)
class MapResult(DictResult):
    """Stability limits of one chain structure over broadcast parameter arrays.

    Two results are equal when they have the same structure and the same arrays
    (NaN equal to NaN).

    Attributes
    ----------
    structure : ChainStructure
        The chain.
    max_gain : ndarray
        Max normalised gain (``structure.gain_unit``); ``inf`` where the loop is
        stable for all gains.
    critical_frequency : ndarray
        ``Omega`` where the loop goes unstable at ``max_gain``; NaN where stable for
        all gains, ``inf`` where the limit is set by ``lim |L0| = 1`` at high
        frequency (acceleration feedback with a delay and no low-pass).
    stable_for_all_gains : ndarray of bool
        Whether every gain > 0 is stable.
    fallback : ndarray of bool
        Where the scalar engine gave the answer (the fast path could not certify it).

    Examples
    --------
    >>> r = stability_map(ChainStructure("velocity", 1), 0.05, [[10.0, 20.0]])
    >>> r == r, r.to_dict()["max_gain"], r.to_dict()["n_fallback"]
    (True, [None, None], 0)
    """

    structure: ChainStructure
    max_gain: FloatArray
    critical_frequency: FloatArray
    stable_for_all_gains: np.ndarray
    fallback: np.ndarray = field(repr=False, metadata=SKIP)

    __hash__ = None  # type: ignore[assignment]

    @property
    def n_fallback(self) -> int:
        """Number of configurations computed by the scalar engine."""
        return int(np.count_nonzero(self.fallback))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, MapResult):
            return NotImplemented
        return self.structure == other.structure and all(
            np.shape(a) == np.shape(b) and np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
            for a, b in (
                (self.max_gain, other.max_gain),
                (self.critical_frequency, other.critical_frequency),
                (self.stable_for_all_gains, other.stable_for_all_gains),
                (self.fallback, other.fallback),
            )
        )

    def _json_extra(self) -> Iterable[tuple[str, Any, str | None]]:
        return (("gain_unit", self.structure.gain_unit, "structure"),
                ("shape", list(self.max_gain.shape), "gain_unit"),
                ("n_fallback", self.n_fallback, None))

    def __repr__(self) -> str:
        return (f"MapResult({self.structure.describe()}; shape={self.max_gain.shape}, "
                f"fallback={self.n_fallback})")


def _check(name: str, x: FloatArray, *, allow_zero: bool = False) -> None:
    if x.size == 0:
        return
    lo, hi = float(np.min(x)), float(np.max(x))  # two passes, no temporaries; NaN propagates
    if (lo >= 0.0 if allow_zero else lo > 0.0) and hi < math.inf:
        return
    bad = ~np.isfinite(x) | ((x < 0.0) if allow_zero else (x <= 0.0))
    if np.any(bad):
        allowed = "finite numbers >= 0" if allow_zero else "finite numbers > 0"
        raise ParameterError(name, x[bad].ravel()[0], allowed)


def stability_map(
    structure: ChainStructure,
    zeta: ArrayLike,
    alphas: Sequence[ArrayLike] = (),
    betas: Sequence[ArrayLike] = (),
    tau: ArrayLike | None = None,
    *,
    chunk: int | None = None,
    progress: Callable[[int], None] | None = None,
    backend: Backend | None = None,
) -> MapResult:
    """Exact stability limits of ``structure`` over broadcast parameter arrays.

    Parameters
    ----------
    structure : ChainStructure
        Feedback quantity, numbers of high- and low-pass filters, delay or not.
    zeta : array_like
        Damping ratios, > 0.
    alphas : sequence of array_like
        One array per high-pass filter: ``alpha = omega_n / omega_c`` (> 0).
    betas : sequence of array_like
        One array per low-pass filter: ``beta = omega_lp / omega_n`` (> 0).
    tau : array_like, optional
        Normalised delays ``T / T_n`` (> 0); required iff ``structure.delay``.
    chunk : int, optional
        Configurations computed at once; bounds the working memory. Default:
        ``DEFAULT_CHUNK`` (16384) on NumPy, ``NUMBA_CHUNK`` (2^18) with the compiled
        kernels, which need no working memory beyond the outputs.
    progress : callable, optional
        Called with the number of configurations finished after each chunk.
    backend : {"auto", "numba", "numpy"}, optional
        Compiled kernels or NumPy (see :func:`~vibstab.maps.engine.backend`); both give
        the same numbers: on a hard sample (``zeta`` down to 1e-4, ``alpha`` up to 1e4)
        to 1e-14 relative for rational chains and 2e-15 with a delay, and both are
        within 6e-15 of mpmath where ``g_max`` is most sensitive to the crossing
        (``docs/guide/maps.md``).

    Returns
    -------
    MapResult
        Arrays of the broadcast shape.

    Notes
    -----
    The phase ``phi`` of ``L0`` is strictly decreasing (every factor lags more with
    frequency), so each odd multiple ``(2k+1) pi`` in its range is crossed once,
    clockwise, and the winding number about ``-1/g`` first becomes nonzero at
    ``g_max = 1 / max_k |L0(j w_k)|`` (and never returns to zero).

    * Rational chains: the crossings are the roots in ``u = w^2`` of a polynomial
      whose degree equals the number of levels; degrees 1 to 3 in closed form, then
      refined and certified on the polynomial by a sign change
      (:func:`~vibstab.maps._solve.certify_roots`; bracketed Newton on the phase
      where that fails). Higher degrees: safeguarded Newton on the phase.
    * Delay: the ``k``-th level is bracketed by
      ``(B pi/2 - L_k)/(2 pi tau) <= w_k <= (A pi/2 - L_k)/(2 pi tau)`` (and
      ``w_k > w_{k-1}``); crossings are followed until one lies beyond the
      frequency from which ``|L0|`` is proved monotone
      (:func:`~vibstab.maps._chain.monotone_from`).

    Every root is certified by its phase offset (< 1e-12 rad); anything else is
    computed by :func:`vibstab.stability_limits`.

    Examples
    --------
    >>> import numpy as np
    >>> from vibstab import eq6a
    >>> r = stability_map(ChainStructure("acceleration", highpass=1), 0.05, [np.array([10.0])])
    >>> bool(abs(r.max_gain[0] / eq6a(0.05, 10.0)[0] - 1) < 1e-13)
    True
    """
    if len(alphas) != structure.highpass:
        raise ParameterError("alphas", len(alphas), f"{structure.highpass} array(s)")
    if len(betas) != structure.lowpass:
        raise ParameterError("betas", len(betas), f"{structure.lowpass} array(s)")
    if structure.delay != (tau is not None):
        raise ParameterError("tau", tau, "given iff the structure has a delay")
    if chunk is not None and (isinstance(chunk, bool) or not isinstance(chunk, int)
                              or chunk < 1):
        raise ParameterError("chunk", chunk, "an integer >= 1")
    arrays = [np.asarray(zeta, dtype=float)]
    arrays += [np.asarray(a, dtype=float) for a in alphas]
    arrays += [np.asarray(b, dtype=float) for b in betas]
    arrays.append(np.asarray(0.0 if tau is None else tau, dtype=float))
    out_shape = np.broadcast_shapes(*(x.shape for x in arrays))
    # inputs that already have the broadcast shape are used as they are; the others are
    # broadcast views, gathered (copied) chunk by chunk: a view of one must not reach a
    # compiled kernel (NumPy warns that such views will stop being writeable)
    own = [x.shape == out_shape for x in arrays]
    arrays = [np.atleast_1d(x) for x in np.broadcast_arrays(*arrays)]
    names = ["zeta"] + [f"alpha_{i + 1}" for i in range(len(alphas))]
    names += [f"beta_{j + 1}" for j in range(len(betas))] + ["tau"]
    shape = arrays[0].shape
    size = int(np.prod(shape))
    compiled = _backend(backend, size, structure.delay) == "numba"
    checked = [(name, x) for name, x in zip(names, arrays, strict=True)
               if name != "tau" or structure.delay]
    if not (compiled and _fused_check(structure)):
        for name, x in checked:
            _check(name, x)
    chunk_fn = _numba_chunk if compiled else _numpy_chunk
    if chunk is None:  # the kernels need no working memory: fewer, larger chunks
        chunk = NUMBA_CHUNK if compiled else DEFAULT_CHUNK
    gmax = np.empty(size)
    crit = np.empty(size)
    # zeroed (untouched pages from the system): the chunks write only what is True
    stable = np.zeros(size, dtype=bool)
    fb = np.zeros(size, dtype=bool)
    na = structure.highpass
    nb = structure.lowpass
    for start in range(0, size, chunk):
        sl = slice(start, min(start + chunk, size))
        flat = [_gather(x, sl, shape, o) for x, o in zip(arrays[:-1], own, strict=False)]
        flat.append(_gather(arrays[-1], sl, shape, own[-1]) if structure.delay else flat[0])
        p = Params(flat[0], tuple(flat[1 : 1 + na]), tuple(flat[1 + na : 1 + na + nb]), flat[-1])
        g, w, st, bad = gmax[sl], crit[sl], stable[sl], fb[sl]
        n_bad = chunk_fn(structure, p, g, w, st, bad)  # in place, into the views
        if n_bad < 0:
            for name, x in checked:  # the kernel found a bad input: name it
                _check(name, x)
        if n_bad:
            _scalar_fill(structure, p.take(np.flatnonzero(bad)), g, w, st, bad)
        if progress is not None:
            progress(sl.stop - sl.start)
    return MapResult(structure, gmax.reshape(out_shape), crit.reshape(out_shape),
                     stable.reshape(out_shape), fb.reshape(out_shape))


def _gather(x: FloatArray, sl: slice, shape: tuple[int, ...], own: bool) -> FloatArray:
    """The chunk ``sl`` of the flattened ``x``; a view if ``x`` is an input (``own``) in C order.

    Broadcast inputs are gathered by index into new arrays, so that a grid of 1-D axes
    is never expanded to its full size.
    """
    if own and x.flags.c_contiguous:
        return x.reshape(-1)[sl]
    if not any(x.strides):  # one value broadcast everywhere
        return np.full(sl.stop - sl.start, x.flat[0])
    at = np.unravel_index(np.arange(sl.start, sl.stop), shape)
    return np.ascontiguousarray(x[at])


_backend = backend


def _fused_check(s: ChainStructure) -> bool:
    """Whether the compiled kernel of ``s`` checks its inputs itself (the SIMD one)."""
    from ._fast import kernel_for

    return kernel_for(s) is not None


def _numba_chunk(
    s: ChainStructure, p: Params, gmax: FloatArray, crit: FloatArray, stable: np.ndarray,
    bad: np.ndarray,
) -> int:
    """The compiled kernels (:mod:`~vibstab.maps._fast`, :mod:`~vibstab.maps._kernels`).

    Writes the max gain, critical frequency, stable-for-all and needs-fallback flags
    of one chunk into the given (contiguous) views; ``stable`` and ``bad`` arrive
    False. Returns the number of configurations left for the scalar engine (``bad``),
    or -1 if the kernel found an input not finite and > 0 (where
    :func:`_fused_check`; the caller checks the inputs first otherwise).
    """
    from . import _kernels as kn

    n = p.zeta.size
    zeta = np.ascontiguousarray(p.zeta)
    if s.delay:
        kn.delay_kernel(s.nz, s.k0, s.quarters_at_zero, s.quarters_at_infinity,
                        s.first_odd_level(), s.magnitude_at_infinity, MAX_DELAY_CROSSINGS,
                        zeta, kn.as_rows(p.alphas, n), kn.as_rows(p.betas, n),
                        np.ascontiguousarray(p.tau), gmax, crit, bad)
        return int(np.count_nonzero(bad))
    odd = s.odd_levels_rational()
    if not odd:
        gmax[:], crit[:], stable[:] = np.inf, np.nan, True
        return 0
    levels = s.levels_rational()
    mask = [int(q in odd) for q in levels]
    idx: np.ndarray | None = None
    from ._fast import kernel_for

    kernel = kernel_for(s)  # closed forms (<= 3 levels): SIMD, the full kernel where declined
    if kernel is not None:
        alphas = tuple(np.ascontiguousarray(a) for a in p.alphas) or (zeta,)
        betas = tuple(np.ascontiguousarray(b) for b in p.betas) or (zeta,)
        declined = int(kernel(zeta, alphas, betas, gmax, crit, bad))  # bad: declined by it
        if declined <= 0:
            return declined  # all answered, or -1: a bad input
        idx = np.flatnonzero(bad)
    q = p if idx is None else p.take(idx)
    m = q.zeta.size
    g, w, b = np.empty(m), np.empty(m), np.zeros(m, dtype=np.bool_)
    kn.rational_kernel(s.nz, s.k0, s.quarters_at_zero, np.array(levels, dtype=np.int64),
                       np.array(mask, dtype=np.int64), np.ascontiguousarray(q.zeta),
                       kn.as_rows(q.alphas, m), kn.as_rows(q.betas, m), g, w, b)
    if idx is None:
        gmax[:], crit[:], bad[:] = g, w, b
    else:
        gmax[idx], crit[idx], bad[idx] = g, w, b
    return int(np.count_nonzero(b))


def _numpy_chunk(
    s: ChainStructure, p: Params, gmax: FloatArray, crit: FloatArray, stable: np.ndarray,
    bad: np.ndarray,
) -> int:
    """:func:`_chunk` written into the given views (inputs checked by the caller).

    Returns the number of configurations left for the scalar engine.
    """
    gmax[:], crit[:], stable[:], bad[:] = _chunk(s, p)
    return int(np.count_nonzero(bad))


def _chunk(s: ChainStructure, p: Params) -> tuple[FloatArray, FloatArray, np.ndarray, np.ndarray]:
    """Max gain, critical frequency, stable-for-all, needs-fallback of one chunk."""
    if s.delay:
        return _delay_chunk(s, p)
    return _rational_chunk(s, p)


def _corrected_logmag(
    s: ChainStructure, p: Params, w: FloatArray, g: FloatArray, d: FloatArray
) -> FloatArray:
    """``log|L0|`` carried from ``w`` to the exact crossing ``w - g/d`` (first order)."""
    return np.asarray(logmag(s, p, w) - dlogmag(s, p, w) * (g / d))


def _rational_chunk(
    s: ChainStructure, p: Params
) -> tuple[FloatArray, FloatArray, np.ndarray, np.ndarray]:
    n = p.zeta.size
    levels = s.levels_rational()
    odd = s.odd_levels_rational()
    if not odd:
        return np.full(n, np.inf), np.full(n, np.nan), np.ones(n, bool), np.zeros(n, bool)
    best = np.full(n, -np.inf)
    crit = np.full(n, np.nan)
    bad = np.zeros(n, dtype=bool)
    coeffs, q_part, r_part = crossing_polynomials(s, p)
    est = rational_roots(s, p, coeffs)
    roots: dict[int, tuple[FloatArray, np.ndarray]] = {}
    if est is not None:  # certified on the polynomial, as in the compiled kernel
        for i, q in enumerate(levels):
            if q in odd:
                roots[i] = certify_roots(coeffs, est[i], i, 3 + s.highpass + s.lowpass)
        if len(levels) == 3 and levels[0] in odd:  # a cubic: brackets of roots 0, 2 disjoint
            (u0, ok0), (u2, ok2) = roots[0], roots[2]
            apart = u0 * (1.0 + ROOT_RADIUS) < u2 * (1.0 - ROOT_RADIUS)
            roots[0], roots[2] = (u0, ok0 & apart), (u2, ok2 & apart)
    prev = np.zeros(n)
    for i, q in enumerate(levels):
        if q not in odd:
            continue
        if est is not None:
            u, ok = roots[i]
            sq, u = sq_magnitude(s, p, u, coeffs, q_part, r_part)
            with np.errstate(invalid="ignore", divide="ignore"):
                logm = 0.5 * np.log(sq)
                w = np.sqrt(u)
            retry = np.flatnonzero(~ok)
            if retry.size:  # closed form too inaccurate here: bracket on the phase instead
                sub = p.take(retry)
                wr, gr, dr, cr = _generic_level(s, sub, q, np.zeros(retry.size))
                w[retry] = wr
                logm[retry] = _corrected_logmag(s, sub, wr, gr, dr)
                ok = ok.copy()
                ok[retry] = cr > 0
        else:
            w, g, d, cert = _generic_level(s, p, q, prev)
            prev = np.where(cert > 0, w, prev)
            logm = _corrected_logmag(s, p, w, g, d)
            ok = cert > 0
        bad |= ~ok
        better = ok & (logm > best)
        best = np.where(better, logm, best)
        crit = np.where(better, w, crit)
    return np.exp(-best), crit, np.zeros(n, dtype=bool), bad


def _generic_level(
    s: ChainStructure, p: Params, quarters: int, prev: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """One crossing of a rational chain without closed form: bracket, then Newton."""
    level = quarters * _HALF_PI
    scales = [np.ones_like(p.zeta)] + [1.0 / a for a in p.alphas] + list(p.betas)
    lo = np.minimum.reduce(scales) * 1e-3
    hi = np.maximum.reduce(scales) * 1e3
    lo = np.maximum(lo, prev)
    for _ in range(60):
        low = phase_offset(s, p, lo, level) <= 0.0
        high = phase_offset(s, p, hi, level) >= 0.0
        if not (np.any(low) or np.any(high)):
            break
        lo = np.where(low, lo / 16.0, lo)
        hi = np.where(high, hi * 16.0, hi)
    lv = np.full(p.zeta.size, level)
    return bracketed_newton(s, p, lv, lo, hi, np.sqrt(lo * hi))


def _delay_chunk(
    s: ChainStructure, p: Params
) -> tuple[FloatArray, FloatArray, np.ndarray, np.ndarray]:
    n = p.zeta.size
    m_inf = s.magnitude_at_infinity
    best = np.full(n, math.log(m_inf) if m_inf > 0.0 else -np.inf)
    crit = np.full(n, np.inf if m_inf > 0.0 else np.nan)
    w_mono, mono_ok = monotone_from(s, p)
    bad = ~(mono_ok > 0)
    prev = np.zeros(n)
    step = np.zeros(n)  # 2 pi / |phi'| at the previous crossing: the next one's first guess
    lg = np.zeros(n)
    for a in p.alphas:
        lg -= np.log(a)
    for b in p.betas:
        lg += np.log(b)
    corners = np.exp(lg / (1 + s.highpass + s.lowpass))
    # the rational part's crossings (closed form, degree <= 3) guess the delayed ones:
    # the delay only adds lag, so the delayed crossing of a level lies below it
    u_rat = rational_roots(s, p) or []
    idx = np.flatnonzero(~bad)
    q = s.first_odd_level()
    a_rad = s.quarters_at_zero * _HALF_PI
    b_rad = s.quarters_at_infinity * _HALF_PI
    for _ in range(MAX_DELAY_CROSSINGS):
        if idx.size == 0:
            break
        sub = p.take(idx)
        level = q * _HALF_PI
        rate = _TWO_PI * sub.tau
        lo = np.maximum(prev[idx], (b_rad - level) / rate)
        hi = np.maximum((a_rad - level) / rate, lo)
        lv = np.full(idx.size, level)
        # no lower bound yet: the geometric mean of the corners 1, 1/a_i, b_j
        first = np.where(lo > 0.0, lo, np.minimum(0.5 * hi, corners[idx]))
        on = prev[idx] + step[idx]
        r = (s.quarters_at_zero - 1 - q) // 2  # the rational root of this level, if any
        if 0 <= r < len(u_rat):
            with np.errstate(invalid="ignore"):
                w_rat = np.sqrt(u_rat[r][idx])
            usable = (w_rat > lo) & (w_rat < hi)
            first = np.where(usable, w_rat, first)
            on = np.where(usable & (w_rat < on), w_rat, on)
        guess = np.where(step[idx] > 0.0, on, first)
        w, g, d, cert = bracketed_newton(s, sub, lv, lo, hi, guess)
        step[idx] = 2.0 * math.pi / np.abs(d)
        logm = _corrected_logmag(s, sub, w, g, d)
        ok = cert > 0
        better = ok & (logm > best[idx])
        best[idx] = np.where(better, logm, best[idx])
        crit[idx] = np.where(better, w, crit[idx])
        bad[idx[~ok]] = True
        prev[idx] = w
        keep = ok & (w < w_mono[idx])
        idx = idx[keep]
        q -= 4
    bad[idx] = True
    return np.exp(-best), crit, np.zeros(n, dtype=bool), bad


def _scalar_fill(
    s: ChainStructure,
    p: Params,
    g: FloatArray,
    w: FloatArray,
    st: np.ndarray,
    bad: np.ndarray,
) -> None:
    """Compute the flagged configurations with :func:`vibstab.stability_limits`."""
    from ..limits import stability_limits
    from ..loop import make_loop

    where = np.flatnonzero(bad)
    for k, i in enumerate(where):
        loop = make_loop(
            s.feedback,
            float(p.zeta[k]),
            alphas=[float(a[k]) for a in p.alphas],
            lowpass=[float(b[k]) for b in p.betas],
            delay=float(p.tau[k]) if s.delay else 0.0,
        )
        lim = stability_limits(loop)
        g[i] = math.inf if lim.max_gain is None else lim.max_gain
        w[i] = math.nan if lim.critical_frequency is None else lim.critical_frequency
        st[i] = lim.stable_for_all_gains
