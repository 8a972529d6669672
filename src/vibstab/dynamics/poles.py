"""Closed-loop poles, with the delay treated exactly and the count certified."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _validate as v
from ..limits import StabilityLimits, stability_limits
from ..loop import Loop
from . import _spectrum as sp
from ._realise import realise

if TYPE_CHECKING:
    from matplotlib.axes import Axes

_AXIS = 1e-9
"""Roots with ``|Re p| <= _AXIS (1 + |p|)`` are taken to lie on the imaginary axis."""


def _num(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


@dataclass(frozen=True)
class ClosedLoopPoles:
    """The closed-loop poles of a loop at one gain.

    Attributes
    ----------
    gain : float
        The normalised gain (``g/m``, ``g/c_crit`` or ``g/k``).
    poles : tuple of complex
        Poles in the normalised variable ``p = s / omega_n``, rightmost first, one
        entry per conjugate pair (``imag >= 0``). All of them for a rational loop;
        for a loop with a delay the rightmost ones (every root with
        ``|p| <= radius``), each a Newton-converged root of the exact
        characteristic function.
    stable : bool
        Whether every pole has ``Re p < 0`` (and, for a loop of neutral type, the
        accumulation abscissa is negative too).
    certified : bool
        Whether the number of poles found with ``Re p > 0`` (pairs counted twice)
        equals the number of unstable closed-loop poles from the encirclements of
        the stability engine (:func:`vibstab.stability_limits`).
    method : str
        ``"eigenvalues"`` (rational loops) or ``"pseudospectral collocation + Newton"``.
    unstable_count : int
        Poles found with ``Re p > 0``, pairs counted twice.
    encirclement_count : float or None
        Unstable closed-loop poles by the Nyquist criterion (``inf`` above the
        neutral-type limit); None if the engine could not decide at this gain.
    neutral_abscissa : float or None
        For acceleration feedback with a delay and no low-pass (``|L0| -> M > 0``),
        the line ``Re p = ln(g M) / (2 pi tau)`` along which infinitely many roots
        accumulate; the spectral abscissa is at least this. None otherwise.
    radius : float or None
        For a loop with a delay, the modulus up to which the roots were resolved.
    note : str
        Why the result is not certified, or what the neutral abscissa means.
    loop : Loop
        The loop (for the SI views and :meth:`plot`).
    """

    gain: float
    poles: tuple[complex, ...]
    stable: bool
    certified: bool
    method: str
    unstable_count: int
    encirclement_count: float | None
    neutral_abscissa: float | None
    radius: float | None
    note: str
    loop: Loop = field(repr=False, compare=False)

    @property
    def damping_ratios(self) -> tuple[float, ...]:
        """``-Re p / |p|`` of each pole (1 for a real negative pole)."""
        return tuple(-p.real / abs(p) if p != 0 else 1.0 for p in self.poles)

    @property
    def frequencies(self) -> tuple[float, ...]:
        """Natural frequency ``|p|`` of each pole (normalised, ``omega / omega_n``)."""
        return tuple(abs(p) for p in self.poles)

    @property
    def spectral_abscissa(self) -> float:
        """The growth rate of the closed loop: max ``Re p`` (with the neutral abscissa)."""
        a = max((p.real for p in self.poles), default=-math.inf)
        if self.neutral_abscissa is not None:
            a = max(a, self.neutral_abscissa)
        return a

    @property
    def poles_per_s(self) -> tuple[complex, ...]:
        """Poles in the physical Laplace variable ``s`` (1/s); needs a physical plant."""
        wn = self.loop.plant.omega_n
        return tuple(p * wn for p in self.poles)

    @property
    def frequencies_hz(self) -> tuple[float, ...]:
        """Natural frequencies in Hz; needs a physical plant."""
        fn = self.loop.plant.natural_frequency_hz
        return tuple(abs(p) * fn for p in self.poles)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``vibstab poles --json``."""
        physical = self.loop.plant.is_physical
        rows = []
        for p, z in zip(self.poles, self.damping_ratios, strict=True):
            row: dict[str, Any] = {"real": p.real, "imag": p.imag, "damping_ratio": z,
                                   "frequency": abs(p)}
            if physical:
                row["real_per_s"] = p.real * self.loop.plant.omega_n
                row["frequency_hz"] = abs(p) * self.loop.plant.natural_frequency_hz
            rows.append(row)
        out: dict[str, Any] = {
            "gain": self.gain,
            "stable": self.stable,
            "certified": self.certified,
            "method": self.method,
            "poles": rows,
            "unstable_count": self.unstable_count,
            "encirclement_count": (
                None if self.encirclement_count is None or math.isinf(self.encirclement_count)
                else int(self.encirclement_count)
            ),
            "infinitely_many_unstable": bool(
                self.encirclement_count is not None and math.isinf(self.encirclement_count)),
            "neutral_abscissa": _num(self.neutral_abscissa),
            "note": self.note,
        }
        if physical:
            out["gain_si"] = self.loop.gain_to_si(self.gain)
        return out

    def plot(self, ax: Axes | None = None) -> Axes:
        """Pole map in the ``p`` plane (both members of each pair).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw (a new figure if None).
        """
        from ._plots import pole_map

        return pole_map(self, ax=ax)


def encirclement_count(lim: StabilityLimits, gain: float) -> tuple[float, float] | None:
    """Unstable closed-loop poles at ``gain`` from the engine's crossings.

    By the Nyquist criterion with a stable open loop, the number of closed-loop
    poles with ``Re p > 0`` is the number of clockwise encirclements of ``-1/g`` by
    ``L0``: :meth:`vibstab.StabilityLimits.encirclements`, evaluated just below and
    just above ``gain`` (relative offsets of 1e-9), so that a gain on a crossing
    gives both sides.

    Parameters
    ----------
    lim : StabilityLimits
        The loop's limits (with their ``loop``).
    gain : float
        The normalised gain.

    Returns
    -------
    tuple of float or None
        ``(Z just below gain, Z just above gain)`` (they differ when ``gain`` is a
        crossing gain; ``inf`` above the neutral-type limit ``1/M``, ``M`` the
        high-frequency limit of ``|L0|``), or None when the engine did not
        enumerate the crossings up to ``gain``.
    """
    loop = lim.loop
    if loop is None:
        return None
    if lim.gain_checked_up_to is not None and gain >= lim.gain_checked_up_to:
        return None
    m_inf = lim.high_frequency_magnitude
    neutral_limit = 1.0 / m_inf if loop.tau > 0.0 and m_inf > 0.0 else math.inf

    def count(g: float) -> float | None:
        if g >= neutral_limit:
            return math.inf
        n = lim.encirclements(g)
        return None if n is None else float(n)

    below, above = count(gain * (1.0 - 1e-9)), count(gain * (1.0 + 1e-9))
    if below is None or above is None:
        return None
    return below, above


def closed_loop_poles(
    loop: Loop, gain: float, *, limits: StabilityLimits | None = None
) -> ClosedLoopPoles:
    r"""The closed-loop poles of ``loop`` at normalised gain ``gain``, certified.

    Parameters
    ----------
    loop : Loop
        An analytic loop (rational blocks and delays).
    gain : float
        Normalised gain, finite and > 0.
    limits : StabilityLimits, optional
        The loop's stability limits, if already computed (used for the
        certification; computed otherwise).

    Returns
    -------
    ClosedLoopPoles

    Raises
    ------
    ParameterError
        If ``gain`` is not a finite number > 0.

    Notes
    -----
    The closed-loop poles are the roots of the characteristic function

    .. math:: F(p) = D(p) + g N(p) e^{-2 \pi \tau p}, \qquad L_0 = N / D.

    *Rational loops* (``tau = 0``): the eigenvalues of the closed-loop matrix
    ``A - g B C / (1 + g D)`` of a realisation made of first- and second-order
    sections (one per pole group of each block), balanced, then polished by
    Newton's method on ``F`` evaluated factor by factor. On chains of many filters
    with widely spread corners this is more accurate than the roots of the
    coefficients of ``D + g N`` (whose companion matrix loses the small roots).

    *Loops with a delay*: ``F`` has infinitely many roots. The rightmost ones are
    the eigenvalues of the pseudospectral (Chebyshev) collocation of the
    infinitesimal generator of the delay equation (Breda, Maset and Vermiglio
    2005; the method of DDE-BIFTOOL and TDS-STABIL), each refined by Newton on the
    exact ``F``. For acceleration feedback without a low-pass, ``|L0| -> M > 0``
    and the equation is of neutral type: infinitely many roots tend to the line
    ``Re p = ln(g M) / (2 pi tau)`` (from ``e^{-2 pi tau p} -> -1/(g L0(inf))``),
    reported as ``ClosedLoopPoles.neutral_abscissa``.

    *Certification*: the number of roots found with ``Re p > 0`` must equal the
    number of unstable closed-loop poles given by the Nyquist criterion from the
    engine's crossings (:func:`~vibstab.dynamics.encirclement_count`). Above the neutral limit
    ``g M >= 1`` that number is infinite, and the result is certified when the
    neutral abscissa is positive.

    References
    ----------
    D. Breda, S. Maset and R. Vermiglio, "Pseudospectral differencing methods for
    characteristic roots of delay differential equations", SIAM J. Sci. Comput.
    27(2):482-495, 2005. doi:10.1137/030601600

    Examples
    --------
    At the max gain, the critical pair sits on the imaginary axis:

    >>> import vibstab as vs
    >>> loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0, delay=0.05)
    >>> lim = vs.stability_limits(loop)
    >>> r = vs.closed_loop_poles(loop, lim.max_gain, limits=lim)
    >>> abs(r.poles[0].real) < 1e-9, round(r.poles[0].imag, 8), r.certified
    (True, 5.18646549, True)
    >>> vs.closed_loop_poles(loop, 0.5 * lim.max_gain, limits=lim).stable
    True
    """
    g = v.positive("gain", gain)
    r = realise(loop)
    all_roots, method, radius = sp.roots(loop, g)
    pairs = sp.one_per_pair(all_roots)
    tol = _AXIS * (1.0 + np.abs(pairs))
    mult = np.where(pairs.imag > 0.0, 2, 1)
    n_strict = int(np.sum(mult[pairs.real > tol]))
    n_axis = int(np.sum(mult[np.abs(pairs.real) <= tol]))
    c_n = sp.neutral_abscissa(r, g)
    lim = stability_limits(loop) if limits is None else limits
    count = encirclement_count(lim, g)
    note = ""
    if count is None:
        certified = False
        note = "the stability engine did not enumerate the crossings up to this gain"
        expected: float | None = None
    else:
        lo, hi = sorted(count)
        expected = count[0] if count[0] == count[1] else hi
        if math.isinf(hi):
            certified = c_n is not None and c_n > 0.0
            note = ("neutral type above g M = 1: infinitely many poles with Re p > 0, "
                    "accumulating at Re p = neutral_abscissa")
        else:
            certified = n_strict <= hi and lo <= n_strict + n_axis
            if not certified:
                note = (f"{n_strict} poles found with Re p > 0, the encirclements give "
                        f"{int(hi)}: some were missed")
    if c_n is not None and not note:
        note = (f"neutral type: infinitely many poles accumulate at Re p = {c_n:.6g} "
                "(the neutral abscissa)")
    stable = bool(n_strict == 0 and n_axis == 0 and (c_n is None or c_n < 0.0))
    return ClosedLoopPoles(
        gain=g,
        poles=tuple(complex(p) for p in pairs),
        stable=stable,
        certified=bool(certified),
        method=method,
        unstable_count=n_strict,
        encirclement_count=expected,
        neutral_abscissa=c_n,
        radius=radius,
        note=note,
        loop=loop,
    )

