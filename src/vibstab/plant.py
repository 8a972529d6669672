"""The single-degree-of-freedom plant: mass, spring and damper.

Conventions
-----------
Frequencies are normalised to the natural frequency, ``Omega = omega / omega_n``,
and the Laplace variable to ``p = s / omega_n`` (so that ``p = j Omega`` on the
imaginary axis). The plant response is the non-dimensional mobility of the paper's
Eq. (2), ``G = c Xdot / F_p``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _validate as v
from ._types import ArrayLike, ComplexArray
from .errors import ParameterError


@dataclass(frozen=True)
class Plant:
    """A mass-spring-damper system, non-dimensional or physical.

    Parameters
    ----------
    zeta : float
        Damping ratio ``c / (2 sqrt(k m))``, in ``[1e-6, 1e3]`` (the domain of
        :data:`vibstab._validate.DOMAINS`). The Nyquist argument used by vibstab
        needs a stable open loop, so an undamped plant is rejected.
    mass_kg, stiffness_n_per_m, damping_ns_per_m : float, optional
        The physical parameters. Give all three with :meth:`physical`; ``zeta`` is
        then derived from them.

    Examples
    --------
    >>> Plant(zeta=0.05).zeta
    0.05
    >>> rig = Plant.physical(mass_kg=2.9, stiffness_n_per_m=4800.0, damping_ns_per_m=36.0)
    >>> round(rig.natural_frequency_hz, 3)
    6.475
    """

    zeta: float
    mass_kg: float | None = None
    stiffness_n_per_m: float | None = None
    damping_ns_per_m: float | None = None

    def __post_init__(self) -> None:
        zeta = v.in_domain("zeta", self.zeta)
        object.__setattr__(self, "zeta", zeta)
        given = [
            x is not None for x in (self.mass_kg, self.stiffness_n_per_m, self.damping_ns_per_m)
        ]
        if any(given) and not all(given):
            raise ParameterError(
                "mass_kg, stiffness_n_per_m, damping_ns_per_m",
                (self.mass_kg, self.stiffness_n_per_m, self.damping_ns_per_m),
                "all given or none",
            )

    @classmethod
    def physical(
        cls, mass_kg: float, stiffness_n_per_m: float, damping_ns_per_m: float
    ) -> Plant:
        """Build a plant from its mass (kg), stiffness (N/m) and damping (N s/m).

        Each input is checked against its domain (:data:`vibstab._validate.DOMAINS`)
        as given, before ``zeta = c / (2 sqrt(k m))`` is derived; a ``zeta`` outside
        its domain is reported against the three inputs.

        Parameters
        ----------
        mass_kg : float
            Mass ``m`` in kg, in [1e-9, 1e9].
        stiffness_n_per_m : float
            Stiffness ``k`` in N/m, in [1e-6, 1e12].
        damping_ns_per_m : float
            Viscous damping ``c`` in N s/m, in [1e-9, 1e9]; the derived
            ``zeta = c / (2 sqrt(k m))`` must lie in [1e-9, 1000].
        """
        m = v.in_domain("mass_kg", mass_kg)
        k = v.in_domain("stiffness_n_per_m", stiffness_n_per_m)
        c = v.in_domain("damping_ns_per_m", damping_ns_per_m)
        zeta = c / (2.0 * math.sqrt(k) * math.sqrt(m))
        v.derived("zeta", zeta, "mass_kg, stiffness_n_per_m, damping_ns_per_m",
                  (mass_kg, stiffness_n_per_m, damping_ns_per_m), "zeta = c / (2 sqrt(k m))")
        return cls(zeta=zeta, mass_kg=m, stiffness_n_per_m=k, damping_ns_per_m=c)

    @property
    def is_physical(self) -> bool:
        """Whether mass, stiffness and damping are known."""
        return self.mass_kg is not None

    def _require_physical(self) -> tuple[float, float, float]:
        if self.mass_kg is None or self.stiffness_n_per_m is None or self.damping_ns_per_m is None:
            raise ParameterError(
                "plant", self, "a physical plant (Plant.physical)",
                "this quantity needs mass, stiffness and damping",
            )
        return self.mass_kg, self.stiffness_n_per_m, self.damping_ns_per_m

    @property
    def omega_n(self) -> float:
        """Natural frequency ``sqrt(k/m)`` in rad/s (physical plants only)."""
        m, k, _ = self._require_physical()
        return math.sqrt(k / m)

    @property
    def natural_frequency_hz(self) -> float:
        """Natural frequency in Hz (physical plants only)."""
        return self.omega_n / (2.0 * math.pi)

    @property
    def c_crit(self) -> float:
        """Critical damping ``2 sqrt(k m)`` in N s/m (physical plants only)."""
        m, k, _ = self._require_physical()
        return 2.0 * math.sqrt(k * m)

    def poles(self) -> ComplexArray:
        """Poles of the plant in the normalised Laplace variable ``p = s / omega_n``.

        Computed in a form free of cancellation for both light and heavy damping.
        """
        z = self.zeta
        if z < 1.0:
            w = math.sqrt((1.0 - z) * (1.0 + z))
            return np.array([complex(-z, w), complex(-z, -w)])
        r = math.sqrt((z - 1.0) * (z + 1.0))
        big = -(z + r)
        return np.array([complex(big, 0.0), complex(1.0 / big, 0.0)])

    def _denominator(self, Omega: ArrayLike) -> ComplexArray:
        W = np.asarray(Omega, dtype=float)
        return (1.0 - W**2) + 2j * self.zeta * W

    def mobility(self, Omega: ArrayLike) -> ComplexArray:
        """Non-dimensional mobility ``c Xdot / F`` (Eq. 2).

        ``G = j 2 zeta Omega / (1 - Omega^2 + j 2 zeta Omega)``.

        Parameters
        ----------
        Omega : array_like of float
            Normalised frequencies ``omega / omega_n`` (dimensionless, >= 0); any shape.
        """
        W = np.asarray(Omega, dtype=float)
        return np.asarray(2j * self.zeta * W / self._denominator(W))

    def receptance(self, Omega: ArrayLike) -> ComplexArray:
        """Non-dimensional displacement response ``k X / F = 1 / (1 - Omega^2 + j2 zeta Omega)``.

        Parameters
        ----------
        Omega : array_like of float
            Normalised frequencies ``omega / omega_n`` (dimensionless, >= 0); any shape.
        """
        return np.asarray(1.0 / self._denominator(Omega))

    def accelerance(self, Omega: ArrayLike) -> ComplexArray:
        """Non-dimensional acceleration response ``m Xddot / F``.

        ``-Omega^2 / (1 - Omega^2 + j 2 zeta Omega)``.

        Parameters
        ----------
        Omega : array_like of float
            Normalised frequencies ``omega / omega_n`` (dimensionless, >= 0); any shape.
        """
        W = np.asarray(Omega, dtype=float)
        return np.asarray(-(W**2) / self._denominator(W))
