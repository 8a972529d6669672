"""Closed forms of Tables 1 and 2 for one to six identical high-pass filters, by sympy.

The paper gives Tables 1 and 2 for up to two (acceleration), three (velocity) and
four (displacement) filters. This module derives every cell up to six filters from
the leading-order asymptotic loop, with sympy (the ``paper`` extra, imported lazily),
so that the derivation is reproducible and the paper's cells are re-derived too.

Velocity and displacement feedback (``alpha >> 1``): the instability is at
``Omega ~ 1/alpha``, far below resonance, where ``D = 1 - Omega^2 + j 2 zeta Omega ~ 1``.
With ``x = alpha Omega`` the loop is

    ``L0 ~ K alpha^-m (j x)^m (j x / (1 + j x))^n``,  ``m = 1, K = 2`` (velocity),
    ``m = 0, K = 1`` (displacement).

``Im L0 = 0`` is a polynomial in ``x``; among its positive roots where ``Re L0 < 0``
the one with the largest ``|L0|`` sets ``g_max = -1/Re L0``. In closed form
``x_c = cot(pi/(2n))``, ``g_max/c_crit = (alpha/2) tan(pi/(2n)) / cos^n(pi/(2n))``
(velocity) and ``x_c = cot(pi/n)``, ``g_max/k = 1 / cos^n(pi/n)`` (displacement).

Acceleration feedback: the instability is just below resonance. To first order in
``1/alpha`` the filters add the phase lead ``n/(alpha Omega)``:
``L0 ~ -Omega^2 (1 + j n/(alpha Omega)) / D``. ``Im L0 = 0`` gives
``Omega_c^2 = n / (n + 2 zeta alpha)`` and, for ``zeta -> 0`` at fixed ``zeta alpha``
and ``alpha -> inf``, ``g_max/m -> 2 zeta alpha / n``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from typing import Any

from .._types import Quantity

MAX_FILTERS = 6


@dataclass(frozen=True)
class DerivedCell:
    """A derived cell of Tables 1 and 2.

    Attributes
    ----------
    feedback : str
        The fed-back quantity.
    highpass_filters : int
        Number of identical filters.
    stable_for_all_gains : bool
        Whether the leading-order loop never crosses the negative real axis.
    max_gain_formula, critical_frequency_formula : str
        The closed forms, in ``alpha`` and ``zeta`` (plain text); "" when stable.
    max_gain_coefficient : str
        sympy's exact form of the constant (velocity: ``g_max/(c_crit alpha)``,
        displacement: ``g_max/k``, acceleration: ``g_max/(m zeta alpha)``).
    """

    feedback: str
    highpass_filters: int
    stable_for_all_gains: bool
    max_gain_formula: str
    critical_frequency_formula: str
    max_gain_coefficient: str
    _gain_c: float = 0.0
    _freq_c: float = 0.0

    def max_gain(self, zeta: float, alpha: float) -> float | None:
        """The closed-form max gain at ``(zeta, alpha)``.

        Parameters
        ----------
        zeta : float
            Damping ratio (> 0); the closed forms assume ``zeta << 1``.
        alpha : float
            ``omega_n / omega_c`` of the identical filters (> 0); the closed forms
            assume ``alpha >> 1``.

        Returns
        -------
        float or None
            In ``g/m``, ``g/c_crit`` or ``g/k``; None if the cell is stable for all gains.
        """
        if self.stable_for_all_gains:
            return None
        if self.feedback == "acceleration":
            return self._gain_c * zeta * alpha
        if self.feedback == "velocity":
            return self._gain_c * alpha
        return self._gain_c

    def critical_frequency(self, zeta: float, alpha: float) -> float | None:
        """The closed-form critical frequency at ``(zeta, alpha)``.

        Parameters
        ----------
        zeta : float
            Damping ratio (> 0); the closed forms assume ``zeta << 1``.
        alpha : float
            ``omega_n / omega_c`` of the identical filters (> 0); the closed forms
            assume ``alpha >> 1``.

        Returns
        -------
        float or None
            Normalised frequency ``Omega_c``; None if the cell is stable for all gains.
        """
        if self.stable_for_all_gains:
            return None
        if self.feedback == "acceleration":
            n = self.highpass_filters
            return math.sqrt(n / (n + 2.0 * zeta * alpha))
        return self._freq_c / alpha


def trig_max_gain(feedback: Quantity, n: int) -> float | None:
    """The trigonometric closed form of the constant of ``g_max`` (None if stable).

    Velocity: ``tan(pi/2n) / (2 cos^n(pi/2n))`` (times ``alpha``); displacement:
    ``1/cos^n(pi/n)``; acceleration: ``2/n`` (times ``zeta alpha``).

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        Fed-back quantity.
    n : int
        Number of identical high-pass filters (>= 0); the loop is stable for all
        gains (None) below 1, 2 or 3 filters for acceleration, velocity or
        displacement feedback.
    """
    if feedback == "acceleration":
        return 2.0 / n if n >= 1 else None
    if feedback == "velocity":
        if n < 2:
            return None
        t = math.pi / (2 * n)
        return math.tan(t) / (2.0 * math.cos(t) ** n)
    if n < 3:
        return None
    return 1.0 / math.cos(math.pi / n) ** n


def _low_frequency_cell(feedback: Quantity, n: int) -> DerivedCell:
    import sympy as sp

    x = sp.symbols("x", positive=True)
    m, k = (1, 2) if feedback == "velocity" else (0, 1)
    # (j x)^m (j x)^n / (1 + j x)^n = (j x)^(m+n) (1 - j x)^n / (1 + x^2)^n
    top = sp.expand(k * (sp.I * x) ** (m + n) * (1 - sp.I * x) ** n)
    im = sp.expand(sp.im(top))
    re = sp.expand(sp.re(top)) / (1 + x**2) ** n
    best: tuple[Any, float] | None = None
    if im != 0:
        for r in sp.Poly(im, x).real_roots():
            if r <= 0:
                continue
            val = float(re.subs(x, r))
            if val < 0.0 and (best is None or -val > best[1]):
                best = (r, -val)
    if best is None:
        return DerivedCell(feedback, n, True, "", "", "")
    root, mag = best
    value = 1 / (-re.subs(x, root))
    exact_form = not value.has(sp.CRootOf)
    coef = sp.radsimp(sp.nsimplify(sp.expand(value))) if exact_form else value
    root_s = sp.radsimp(root) if exact_form else root
    if feedback == "velocity":
        gf = f"(alpha/2) tan(pi/{2 * n}) / cos^{n}(pi/{2 * n})"
        ff = f"cot(pi/{2 * n}) / alpha"
    else:
        gf = f"1 / cos^{n}(pi/{n})"
        ff = f"cot(pi/{n}) / alpha"
    exact = str(coef) if not coef.has(sp.CRootOf) else f"{float(coef):.15g} (root of a quartic)"
    return DerivedCell(
        feedback, n, False, f"{gf} = {float(1 / mag):.6g}" + (" alpha" if m else ""),
        f"{ff} = {float(root_s):.6g}/alpha", exact, float(1.0 / mag), float(root_s),
    )


@cache
def acceleration_general() -> tuple[Any, Any]:
    """Derive ``(Omega_c^2, g_max/(m zeta alpha))`` for ``n`` filters, ``n`` a sympy symbol.

    From the first-order loop ``L0 ~ -Omega^2 (1 + j n/(alpha Omega)) / D``: ``Im L0 = 0``
    gives ``Omega_c^2``; ``g_max = -1/Re L0`` there, taken to ``alpha -> inf`` with
    ``s = zeta alpha`` fixed, divided by ``s``.
    """
    import sympy as sp

    w2, a, z, s, n = sp.symbols("W2 alpha zeta s n", positive=True)
    w = sp.sqrt(w2)
    top = sp.expand(-w2 * (1 + sp.I * n / (a * w)) * (1 - w2 - 2 * sp.I * z * w))
    crit = sp.solve(sp.expand(sp.im(top)), w2)[0]
    den = (1 - w2) ** 2 + 4 * z**2 * w2
    gain = sp.cancel((-den / sp.expand(sp.re(top))).subs(w2, crit))
    lead = sp.limit(gain.subs(z, s / a), a, sp.oo)
    return sp.factor(crit), sp.cancel(lead / s)


def _acceleration_cell(n: int) -> DerivedCell:
    import sympy as sp

    _, coef_n = acceleration_general()
    coef = sp.nsimplify(coef_n.subs(sp.Symbol("n", positive=True), n))
    return DerivedCell(
        "acceleration", n, False, f"2 zeta alpha / {n}" if n > 1 else "2 zeta alpha",
        f"1/sqrt(1 + 2 zeta alpha/{n})" if n > 1 else "1/sqrt(1 + 2 zeta alpha)",
        str(coef), float(coef), 0.0,
    )


@cache
def derived_cell(feedback: Quantity, n: int) -> DerivedCell:
    """Derive (with sympy) the Table 1 and 2 cell for ``n`` identical high-pass filters.

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        The fed-back quantity.
    n : int
        Number of filters, 0 to ``MAX_FILTERS`` (6).

    Returns
    -------
    DerivedCell

    Notes
    -----
    See the module docstring for the leading-order loops. ``n = 0`` is the ideal loop,
    unconditionally stable (Section 2).
    """
    if not 0 <= n <= MAX_FILTERS:
        raise ValueError(f"n must be 0..{MAX_FILTERS}")
    if n == 0:
        return DerivedCell(feedback, 0, True, "", "", "")
    if not have_sympy():
        return trig_cell(feedback, n)
    if feedback == "acceleration":
        return _acceleration_cell(n)
    return _low_frequency_cell(feedback, n)


@cache
def have_sympy() -> bool:
    """Whether sympy (the ``paper`` extra) can be imported."""
    try:
        import sympy  # noqa: F401
    except ImportError:
        return False
    return True


SYMPY_MISSING = ("sympy is not installed (pip install 'vibstab[paper]'): closed forms "
                 "evaluated from their trigonometric expressions, not re-derived")


def trig_cell(feedback: Quantity, n: int) -> DerivedCell:
    """The cell from the trigonometric closed forms of the module docstring (no sympy).

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        Fed-back quantity.
    n : int
        Number of identical high-pass filters (>= 0).
    """
    coef = trig_max_gain(feedback, n)
    if coef is None:
        return DerivedCell(feedback, n, True, "", "", "")
    if feedback == "acceleration":
        return DerivedCell(feedback, n, False, f"2 zeta alpha / {n}" if n > 1 else "2 zeta alpha",
                           f"1/sqrt(1 + 2 zeta alpha/{n})" if n > 1 else "1/sqrt(1 + 2 zeta alpha)",
                           f"{coef:.15g} (not derived)", coef)
    t = math.pi / (2 * n) if feedback == "velocity" else math.pi / n
    gf = (f"(alpha/2) tan(pi/{2 * n}) / cos^{n}(pi/{2 * n})" if feedback == "velocity"
          else f"1 / cos^{n}(pi/{n})")
    x = 1.0 / math.tan(t)
    return DerivedCell(feedback, n, False, f"{gf} = {coef:.6g}" + (
        " alpha" if feedback == "velocity" else ""),
        f"cot(pi/{2 * n if feedback == 'velocity' else n}) / alpha = {x:.6g}/alpha",
        f"{coef:.15g} (not derived)", coef, x)


def all_cells() -> list[DerivedCell]:
    """Every cell, feedback by feedback, ``n = 0 .. MAX_FILTERS``."""
    fbs: tuple[Quantity, ...] = ("acceleration", "velocity", "displacement")
    return [derived_cell(fb, n) for fb in fbs for n in range(MAX_FILTERS + 1)]


@dataclass(frozen=True)
class DelaySeries:
    """Velocity feedback with a delay: ``g_max/c_crit`` and ``Omega_c`` as series in ``tau``.

    ``max_gain_terms`` are the coefficients of ``tau^-1, tau^0, tau^1`` (each a
    function of ``zeta``), ``max_gain_text`` and ``critical_frequency_text`` the
    series as sympy prints them (``"not derived"`` texts without sympy).
    """

    max_gain_text: str
    critical_frequency_text: str
    derived: bool

    @staticmethod
    def max_gain_terms(zeta: float) -> tuple[float, float, float]:
        """``(1/8, 2 zeta/pi, -2 + (4 - 32/pi^2) zeta^2)``: coefficients of tau^-1, 1, tau.

        Parameters
        ----------
        zeta : float
            Damping ratio (> 0); the series assumes ``zeta << 1``.
        """
        return 0.125, 2.0 * zeta / math.pi, -2.0 + (4.0 - 32.0 / math.pi**2) * zeta**2

    def max_gain(self, zeta: float, tau: float, order: int = 1) -> float:
        """The series truncated after ``tau^order`` (``order`` -1, 0 or 1).

        Parameters
        ----------
        zeta : float
            Damping ratio (> 0); the series assumes ``zeta << 1``.
        tau : float
            Normalised delay ``T / T_n`` (> 0); the series assumes ``tau << 1``.
        order : {-1, 0, 1}, default 1
            Highest power of ``tau`` kept: -1 is Eq. 15 (``1 / (8 tau)``).

        Returns
        -------
        float
            ``g_max / c_crit``.
        """
        c = self.max_gain_terms(zeta)
        return sum(ci * tau ** (k - 1) for k, ci in enumerate(c) if k - 1 <= order)


@cache
def velocity_delay_series() -> DelaySeries:
    """Derive the next terms of Eqs 15 and 16 (velocity feedback, pure delay), with sympy.

    Notes
    -----
    ``L0 = 2 j Omega e^{-j 2 pi tau Omega} / (1 - Omega^2 + j 2 zeta Omega)`` crosses the
    negative real axis where ``2 pi tau Omega = pi/2 + atan(2 zeta Omega/(Omega^2 - 1))``
    (``Omega > 1``). With ``Omega = (1 + c_1 tau + c_2 tau^2)/(4 tau)`` the phase
    condition is solved order by order in ``tau`` at fixed ``zeta``, and
    ``g_max/c_crit = 1/|L0| = sqrt((Omega^2 - 1)^2 + 4 zeta^2 Omega^2)/(2 Omega)``
    is expanded:

    ``Omega_c = 1/(4 tau) + 4 zeta/pi - 64 zeta^2 tau/pi^2 + O(tau^2)``,
    ``g_max/c_crit = 1/(8 tau) + 2 zeta/pi - 2 tau + (4 - 32/pi^2) zeta^2 tau + O(tau^2)``.

    The paper's ``(1 - 16 tau^2)/(8 tau) = 1/(8 tau) - 2 tau`` drops the ``2 zeta/pi``
    term, so it is closer than ``1/(8 tau)`` only where ``|2 zeta/pi| < |2 zeta/pi -
    2 tau|``, i.e. ``tau > 2 zeta/pi``. :meth:`DelaySeries.max_gain_terms` holds the
    coefficients; a test checks them against this derivation.
    """
    if not have_sympy():
        return DelaySeries("1/(8 tau) + 2 zeta/pi - 2 tau + (4 - 32/pi^2) zeta^2 tau (not derived)",
                           "1/(4 tau) + 4 zeta/pi - 64 zeta^2 tau/pi^2 (not derived)", False)
    import sympy as sp

    t, z = sp.symbols("tau zeta", positive=True)
    c1, c2 = sp.symbols("c1 c2")
    w = (1 + c1 * t + c2 * t**2) / (4 * t)
    phase = 2 * sp.pi * t * w - sp.pi / 2 - sp.atan(2 * z * w / (w**2 - 1))
    s = sp.expand(sp.series(phase, t, 0, 3).removeO())
    sol: dict[Any, Any] = {}
    for k, c in ((1, c1), (2, c2)):
        sol[c] = sp.solve(s.coeff(t, k).subs(sol), c)[0]
    w_c = w.subs(sol)
    g = sp.sqrt((w_c**2 - 1) ** 2 + 4 * z**2 * w_c**2) / (2 * w_c)
    g_series = sp.collect(sp.expand(sp.series(g, t, 0, 2).removeO()), t)
    w_series = sp.expand(sp.series(w_c, t, 0, 2).removeO())
    return DelaySeries(str(g_series), str(w_series), True)
