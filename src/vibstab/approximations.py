"""The paper's closed forms: Eq. (6a), Tables 1 to 3 (Eqs 6b, 8, 10, 12 to 19).

Each function returns the paper's expression; :func:`paper_approximation` picks the
one that matches a loop, so that it can be reported beside the exact result.
They hold for ``alpha >> 1``, ``zeta << 1`` and ``tau << 1``; Eq. (6a) is exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from . import _tolerances as tol
from . import _validate as v
from ._results import SKIP, DictResult
from ._types import Quantity
from .blocks import Delay, HighPass
from .loop import Loop


@dataclass(frozen=True)
class Approximation(DictResult):
    """A closed form from the paper for the limits of one set-up.

    Attributes
    ----------
    max_gain, critical_frequency : float or None
        The closed-form values (None when the paper says "unconditionally stable").
    stable_for_all_gains : bool
        The paper's verdict of unconditional stability.
    source : str
        Where in the paper the formula is, e.g. ``"Table 1 and Table 2"``.
    assumptions : str
        The conditions under which the paper derived it.
    exact : bool
        Whether the expression is exact rather than asymptotic (Eq. 6a); not in
        :meth:`to_dict` (the CLI's JSON contract).
    """

    max_gain: float | None
    critical_frequency: float | None
    stable_for_all_gains: bool
    source: str
    assumptions: str
    exact: bool = field(default=False, metadata=SKIP)


_LEAD = "alpha >> 1, zeta << 1 (all high-pass filters have the same corner)"
_LAG = "tau << 1, zeta << 1"


def eq6a(zeta: float, alpha: float) -> tuple[float, float]:
    """Eq. (6a): exact max gain ``g/m`` and critical frequency, acceleration + one high-pass.

    ``g_max/m = 2 zeta alpha (1 + 2 zeta/alpha + 1/alpha^2)``,
    ``Omega_c = 1/sqrt(1 + 2 zeta alpha)``.

    Parameters
    ----------
    zeta : float
        Damping ratio ``c / c_crit`` (> 0).
    alpha : float
        ``omega_n / omega_c`` of the high-pass filter (> 0); the formula is exact for
        any value, the paper's reading of it assumes ``alpha >> 1``.

    Returns
    -------
    max_gain, critical_frequency : float
        ``g_max/m`` and the normalised crossing frequency ``Omega_c``.
    """
    z = v.positive("zeta", zeta)
    a = v.positive("alpha", alpha)
    return 2.0 * z * a * (1.0 + 2.0 * z / a + 1.0 / a**2), 1.0 / math.sqrt(1.0 + 2.0 * z * a)


def eq6b(zeta: float, alpha: float) -> float:
    """Eq. (6b): ``g_max/m ~ 2 zeta alpha`` (Table 1, acceleration, one high-pass).

    Parameters
    ----------
    zeta : float
        Damping ratio ``c / c_crit`` (> 0).
    alpha : float
        ``omega_n / omega_c`` of the high-pass filter (> 0); the approximation
        assumes ``alpha >> 1`` and ``zeta << 1``.
    """
    return 2.0 * v.positive("zeta", zeta) * v.positive("alpha", alpha)


def table1_2(
    feedback: Quantity, n_highpass: int, zeta: float, alpha: float
) -> Approximation | None:
    """Tables 1 and 2: max gain and critical frequency with ``n`` identical high-pass filters.

    Returns None for the cells the paper leaves empty ("—").

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        Fed-back quantity (the table's row group).
    n_highpass : int
        Number of identical high-pass filters, 0 to 4 (0 is the ideal loop); a count
        the tables do not list gives None.
    zeta : float
        Damping ratio ``c / c_crit`` (> 0); the tables assume ``zeta << 1``.
    alpha : float
        ``omega_n / omega_c`` of the filters (> 0); the tables assume ``alpha >> 1``.

    Returns
    -------
    Approximation or None
        The cell's ``max_gain`` (in ``g/m``, ``g/c_crit`` or ``g/k``) and
        ``critical_frequency``, or ``stable_for_all_gains`` where the paper finds
        no limit.
    """
    z = v.positive("zeta", zeta)
    a = v.positive("alpha", alpha)
    src = "Table 1 and Table 2"
    cells: dict[tuple[str, int], tuple[float, float] | None] = {
        ("acceleration", 1): (2.0 * z * a, 1.0 / math.sqrt(1.0 + 2.0 * z * a)),
        ("acceleration", 2): (z * a, 1.0 / math.sqrt(1.0 + z * a)),
        ("velocity", 1): None,
        ("velocity", 2): (a, 1.0 / a),
        ("velocity", 3): (4.0 * a / 9.0, math.sqrt(3.0) / a),
        ("displacement", 1): None,
        ("displacement", 2): None,
        ("displacement", 3): (8.0, 1.0 / (math.sqrt(3.0) * a)),
        ("displacement", 4): (4.0, 1.0 / a),
    }
    key = (feedback, n_highpass)
    if n_highpass == 0:
        return ideal_approximation()
    if key not in cells:
        return None
    cell = cells[key]
    if cell is None:
        return Approximation(None, None, True, src, _LEAD)
    return Approximation(cell[0], cell[1], False, src, _LEAD)


def ideal_approximation() -> Approximation:
    """Section 2: the ideal loops are unconditionally stable (Fig. 3a)."""
    return Approximation(None, None, True, "Section 2 (Eqs 4a-4c, Fig. 3a)", "ideal instruments")


def table3(feedback: Quantity, zeta: float, tau: float) -> Approximation:
    """Table 3 (Eqs 12 to 19): limits with a pure delay ``tau`` and no filters.

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        Fed-back quantity (the table's row).
    zeta : float
        Damping ratio ``c / c_crit`` (> 0); the table assumes ``zeta << 1``.
    tau : float
        Normalised delay ``T / T_n`` (> 0); the table assumes ``tau << 1``.
    """
    z = v.positive("zeta", zeta)
    t = v.positive("tau", tau)
    if feedback == "acceleration":
        return Approximation(1.0, 1.0 / (2.0 * t), False, "Table 3 (Eqs 12, 13)",
                             _LAG + ", 4 tau^2 < 1")
    if feedback == "velocity":
        return Approximation(1.0 / (8.0 * t), 1.0 / (4.0 * t), False, "Table 3 (Eqs 15, 16)",
                             _LAG + ", 16 tau^2 << 1")
    # Eq. 18 is the first-order expansion in zeta/tau of Omega_c -> sqrt(1 + zeta/(pi tau))
    return Approximation(z / (math.pi * t), 1.0 + z / (2.0 * math.pi * t), False,
                         "Table 3 (Eqs 18, 19)", _LAG + ", zeta << tau for Omega_c (Eq. 18)")


def paper_approximation(loop: Loop) -> Approximation | None:
    """The paper's closed form for ``loop``, or None if no case of the paper matches.

    A loop matches when its chain is made only of identical high-pass filters (leaky
    integrators count by their high-pass part), or only of delays.

    Parameters
    ----------
    loop : Loop
        Any loop; one with measured blocks, mixed filters and delays, or low-pass
        filters has no closed form in the paper.
    """
    if not loop.is_analytic:
        return None
    highpass = [b for b in loop.chain if isinstance(b, HighPass)]
    delays = [b for b in loop.chain if isinstance(b, Delay)]
    if len(highpass) + len(delays) != len(loop.chain):
        return None
    zeta = loop.plant.zeta
    if delays and highpass:
        return None
    if delays:
        tau = sum(d.tau for d in delays)
        return table3(loop.feedback, zeta, tau) if tau > 0 else ideal_approximation()
    if not highpass:
        return ideal_approximation()
    alpha = highpass[0].alpha
    if any(abs(b.alpha - alpha) > tol.SAME_ROOT_RTOL * alpha for b in highpass):
        return None
    if loop.feedback == "acceleration" and len(highpass) == 1:
        g, w = eq6a(zeta, alpha)
        return Approximation(g, w, False, "Eq. 6a and Table 2",
                             "exact for one high-pass filter", exact=True)
    return table1_2(loop.feedback, len(highpass), zeta, alpha)
