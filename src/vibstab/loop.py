"""The feedback loop: plant, fed-back quantity and instrument chain.

The open loop is ``L(j Omega) = g L0(j Omega)`` with ``g`` the normalised gain
(``g/m``, ``g/c_crit`` or ``g/k``) and

* acceleration: ``L0 = (j Omega)^2 / D``            (Eq. 4a)
* velocity:     ``L0 = 2 j Omega / D``              (Eq. 4b with ``2 zeta g/c = 2 g/c_crit``)
* displacement: ``L0 = 1 / D``                      (Eq. 4c)

times the responses of the chain's blocks, with ``D = 1 - Omega^2 + j 2 zeta Omega``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from . import _validate as v
from ._setups import make_loop, make_physical_loop
from ._types import BASE_GAIN as _BASE_GAIN
from ._types import BASE_ZEROS as _BASE_ZEROS
from ._types import GAIN_UNITS, QUANTITIES, SI_UNITS, ArrayLike, ComplexArray, FloatArray, Quantity
from .blocks import Block
from .errors import ModelError, ParameterError
from .plant import Plant

__all__ = ["Loop", "make_loop", "make_physical_loop", "pade_delay"]


@dataclass(frozen=True)
class Loop:
    """A direct negative feedback loop around an SDOF plant.

    Parameters
    ----------
    plant : Plant
        The mass-spring-damper system.
    feedback : {"acceleration", "velocity", "displacement"}
        The quantity fed back to the actuator (after any integrators).
    chain : sequence of Block
        The instrument chain, in signal order. Its leaky integrators explain how
        the fed-back quantity was obtained from the sensor (see :attr:`sensor`).

    Examples
    --------
    Velocity feedback with two identical high-pass filters (Eq. 7):

    >>> from vibstab import HighPass, Loop, Plant
    >>> loop = Loop(Plant(zeta=0.05), "velocity", (HighPass(100.0), HighPass(100.0)))
    >>> loop.gain_unit
    'g/c_crit'
    """

    plant: Plant
    feedback: Quantity
    chain: tuple[Block, ...] = field(default=())

    def __post_init__(self) -> None:
        v.choice("feedback", self.feedback, QUANTITIES)
        if not isinstance(self.plant, Plant):
            raise ParameterError("plant", self.plant, "a vibstab.Plant")
        chain = tuple(self.chain)
        v.count_in_domain("chain_length", len(chain), "len(chain)")
        for i, b in enumerate(chain):
            if not isinstance(b, Block):
                raise ParameterError(f"chain[{i}]", b, "a vibstab Block")
        object.__setattr__(self, "chain", chain)
        if QUANTITIES.index(self.feedback) < self.integrators:
            raise ModelError(
                f"{self.integrators} integrator(s) in the chain cannot yield "
                f"{self.feedback} feedback from a physical sensor"
            )

    @classmethod
    def from_sensor(
        cls, plant: Plant, sensor: Quantity, chain: Iterable[Block] = ()
    ) -> Loop:
        """Build a loop from the sensed quantity; each integrator moves it one step.

        Acceleration plus one leaky integrator is velocity feedback; plus two,
        displacement feedback.

        Parameters
        ----------
        plant : Plant
            The mass-spring-damper the loop is closed around.
        sensor : {"acceleration", "velocity", "displacement"}
            The quantity the sensor measures.
        chain : iterable of Block, default ()
            The instrument blocks from sensor to actuator; each
            :class:`LeakyIntegrator` in it moves the fed-back quantity one step
            towards displacement.

        Raises
        ------
        ModelError
            If the integrators would integrate past displacement.
        """
        v.choice("sensor", sensor, QUANTITIES)
        blocks = tuple(chain)
        n = sum(b.integrates for b in blocks)
        i = QUANTITIES.index(sensor) + n
        if i >= len(QUANTITIES):
            raise ModelError(f"cannot integrate {sensor} {n} time(s): displacement is the last")
        return cls(plant, QUANTITIES[i], blocks)

    @property
    def integrators(self) -> int:
        """Number of integrators in the chain."""
        return sum(b.integrates for b in self.chain)

    @property
    def sensor(self) -> Quantity:
        """The quantity the sensor measures, before the chain's integrators."""
        return QUANTITIES[QUANTITIES.index(self.feedback) - self.integrators]

    @property
    def gain_unit(self) -> str:
        """The normalised gain unit: ``"g/m"``, ``"g/c_crit"`` or ``"g/k"``."""
        return GAIN_UNITS[self.feedback]

    @property
    def si_unit(self) -> str:
        """The SI unit of the physical gain: ``"kg"``, ``"N s/m"`` or ``"N/m"``."""
        return SI_UNITS[self.feedback]

    @property
    def is_analytic(self) -> bool:
        """Whether every block is analytic (rational times delay)."""
        return all(b.is_analytic for b in self.chain)

    @property
    def tau(self) -> float:
        """Total normalised delay of the chain."""
        return float(sum(b.delay_tau() for b in self.chain if b.is_analytic))

    @property
    def is_rational(self) -> bool:
        """Whether the loop is rational: analytic and free of delay."""
        return self.is_analytic and self.tau == 0.0

    def zpk(self) -> tuple[ComplexArray, ComplexArray, float]:
        """Zeros, poles and gain constant of the rational part of ``L0`` in ``p``."""
        zeros = [np.zeros(_BASE_ZEROS[self.feedback], dtype=complex)]
        poles = [self.plant.poles()]
        k = _BASE_GAIN[self.feedback]
        for b in self.chain:
            if b.is_analytic:
                zeros.append(b.zeros())
                poles.append(b.poles())
                k *= b.gain_constant()
        return np.concatenate(zeros), np.concatenate(poles), k

    def tf(self) -> tuple[FloatArray, FloatArray]:
        """Numerator and denominator of the rational part of ``L0``, highest power first."""
        z, p, k = self.zpk()
        num = np.real(np.poly(z)) * k if z.size else np.array([k])
        den = np.real(np.poly(p))
        return np.atleast_1d(num), den

    def l0(self, Omega: ArrayLike) -> ComplexArray:
        """Open-loop response at unit normalised gain, ``L0(j Omega)``.

        Parameters
        ----------
        Omega : array_like of float
            Normalised frequencies ``omega / omega_n`` (dimensionless, >= 0); any shape.
        """
        W = np.asarray(Omega, dtype=float)
        p = 1j * W
        out = _BASE_GAIN[self.feedback] * p ** _BASE_ZEROS[self.feedback] / (
            1.0 - W**2 + 2j * self.plant.zeta * W
        )
        for b in self.chain:
            out = out * b.response(W)
        return np.asarray(out, dtype=complex)

    def open_loop(self, Omega: ArrayLike, gain: float) -> ComplexArray:
        """Open-loop response ``g L0(j Omega)`` at normalised gain ``gain``.

        Parameters
        ----------
        Omega : array_like of float
            Normalised frequencies ``omega / omega_n`` (dimensionless, >= 0); any shape.
        gain : float
            Normalised feedback gain ``g`` in the loop's :attr:`gain_unit` (``g/m``,
            ``g/c_crit`` or ``g/k``); any real value, 0 is the open plant.
        """
        return np.asarray(gain * self.l0(Omega))

    def closed_loop_mobility(self, Omega: ArrayLike, gain: float) -> ComplexArray:
        """Closed-loop non-dimensional mobility ``G / (1 + g L0)`` (Eq. 1).

        Parameters
        ----------
        Omega : array_like of float
            Normalised frequencies ``omega / omega_n`` (dimensionless, >= 0); any shape.
        gain : float
            Normalised feedback gain ``g`` in the loop's :attr:`gain_unit` (``g/m``,
            ``g/c_crit`` or ``g/k``); any real value, 0 is the open plant.
        """
        W = np.asarray(Omega, dtype=float)
        return np.asarray(self.plant.mobility(W) / (1.0 + gain * self.l0(W)))

    def ideal(self) -> Loop:
        """The same plant and feedback without instrumentation (Eqs 3 and 4)."""
        return replace(self, chain=())

    def with_plant(self, plant: Plant) -> Loop:
        """The same loop around another plant.

        Parameters
        ----------
        plant : Plant
            The new plant; feedback quantity and chain are kept.
        """
        return replace(self, plant=plant)

    def gain_to_si(self, gain: float) -> float:
        """Convert a normalised gain to SI (kg, N s/m or N/m); needs a physical plant.

        Parameters
        ----------
        gain : float
            Normalised gain in :attr:`gain_unit`; it is multiplied by ``m``,
            ``c_crit = 2 sqrt(k m)`` or ``k`` for acceleration, velocity or
            displacement feedback.
        """
        return gain * self._si_scale()

    def gain_from_si(self, gain_si: float) -> float:
        """Convert an SI gain (kg, N s/m or N/m) to the normalised gain.

        Parameters
        ----------
        gain_si : float
            Gain in :attr:`si_unit` (kg, N s/m or N/m); needs a physical plant.
        """
        return gain_si / self._si_scale()

    def _si_scale(self) -> float:
        pl = self.plant
        if self.feedback == "acceleration":
            return pl._require_physical()[0]
        if self.feedback == "velocity":
            return pl.c_crit
        return pl._require_physical()[1]

    def frequency_to_hz(self, Omega: float) -> float:
        """Convert a normalised frequency to Hz; needs a physical plant.

        Parameters
        ----------
        Omega : float
            Normalised frequency ``omega / omega_n``; the result is ``Omega f_n``.
        """
        return Omega * self.plant.natural_frequency_hz

    def rational_tf(self, pade_order: int | None = None) -> tuple[FloatArray, FloatArray]:
        """Numerator and denominator of ``L0`` as a rational function of ``p``.

        A delay is included only as its Pade approximant of order ``pade_order``; a
        loop with a delay and no ``pade_order`` is refused rather than silently
        returned without its delay.

        Parameters
        ----------
        pade_order : int, optional
            Order of the Pade approximant of the delay (:func:`~vibstab.loop.pade_delay`); needed
            when the loop has one, ignored otherwise.

        Returns
        -------
        num, den : numpy.ndarray
            Coefficients in ``p``, highest power first.

        Raises
        ------
        ModelError
            If the loop has measured blocks, or a delay and no ``pade_order``.
        ParameterError
            If ``pade_order`` is not an integer from 1 to 20.
        """
        if not self.is_analytic:
            raise ModelError("a loop with measured blocks has no transfer function")
        num, den = self.tf()
        if self.tau == 0.0:
            return num, den
        if pade_order is None:
            raise ModelError(
                f"this loop has a delay (tau = {self.tau:g}), which no rational transfer "
                "function represents; pass pade_order=N for an order-N Pade approximant")
        pn, pd = pade_delay(2.0 * np.pi * self.tau, pade_order)
        num = np.asarray(np.polymul(num, pn), dtype=float)
        return num, np.asarray(np.polymul(den, pd), dtype=float)

    def to_control(self, pade_order: int | None = None) -> Any:
        """``L0`` as a python-control ``TransferFunction`` in ``p``.

        Parameters
        ----------
        pade_order : int, optional
            Needed for a loop with a delay: the order of its Pade approximant
            (:func:`~vibstab.loop.pade_delay`, the same as ``control.pade``). Without it such a loop
            raises :class:`~vibstab.errors.ModelError`.

        Notes
        -----
        Needs the optional ``control`` extra.

        Examples
        --------
        >>> from vibstab import make_loop
        >>> make_loop("velocity", 0.05, delay=0.1).to_control(pade_order=4).poles().size
        6
        """
        num, den = self.rational_tf(pade_order)
        try:
            import control
        except ImportError as exc:  # pragma: no cover - optional dependency
            msg = "to_control needs python-control: pip install vibstab[control]"
            raise ImportError(msg) from exc
        return control.tf(num, den)

    def to_lti(self, pade_order: int | None = None) -> Any:
        """``L0`` as a ``scipy.signal.TransferFunction`` (continuous time, in ``p``).

        Parameters
        ----------
        pade_order : int, optional
            Needed for a loop with a delay: the order of its Pade approximant, as for
            :meth:`to_control`.

        Examples
        --------
        >>> import numpy as np
        >>> from vibstab import make_loop
        >>> loop = make_loop("velocity", 0.05, highpass=1, alpha=10.0)
        >>> _, h = loop.to_lti().freqresp([0.5])
        >>> bool(np.isclose(h[0], loop.l0(0.5)[()]))
        True
        """
        from scipy import signal

        return signal.TransferFunction(*self.rational_tf(pade_order))

    def describe(self) -> str:
        """One line describing the loop."""
        blocks = ", ".join(b.label() for b in self.chain) or "ideal instrumentation"
        return f"{self.feedback} feedback, zeta={self.plant.zeta:g}; {blocks}"


def pade_delay(T: float, order: int) -> tuple[FloatArray, FloatArray]:
    """Order-``order`` Pade approximant of ``exp(-s T)``: numerator, denominator.

    Parameters
    ----------
    T : float
        The delay (here ``2 pi tau`` in the normalised variable ``p``), >= 0.
    order : int
        From 1 to 20.

    Returns
    -------
    num, den : numpy.ndarray
        Coefficients, highest power first, ``den[0] = 1`` (as ``control.pade``).

    Notes
    -----
    ``exp(-s T) ~ sum c_k (-s T)^k / sum c_k (s T)^k`` with
    ``c_k = (2n - k)! n! / ((2n)! k! (n - k)!)`` [1]_.

    References
    ----------
    .. [1] G. A. Baker and P. Graves-Morris, *Pade Approximants*, 2nd ed., Cambridge
       University Press, 1996, Sec. 1.2.

    Examples
    --------
    >>> num, den = pade_delay(1.0, 1)  # (1 - s/2)/(1 + s/2) = (-s + 2)/(s + 2)
    >>> num.tolist(), den.tolist()
    ([-1.0, 2.0], [1.0, 2.0])
    """
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or not 1 <= order <= 20:
        raise ParameterError("pade_order", order, "an integer from 1 to 20")
    n = int(order)
    c = [math.factorial(2 * n - k) * math.factorial(n)
         / (math.factorial(2 * n) * math.factorial(k) * math.factorial(n - k))
         for k in range(n + 1)]
    den = np.array([c[k] * T**k for k in range(n, -1, -1)])
    num = np.array([c[k] * (-T) ** k for k in range(n, -1, -1)])
    return num / den[0], den / den[0]
