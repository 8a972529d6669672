"""Type aliases shared across vibstab."""

from __future__ import annotations

from typing import Literal, TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

Quantity: TypeAlias = Literal["acceleration", "velocity", "displacement"]
"""A kinematic quantity: what a sensor measures or what is fed back."""

Method: TypeAlias = Literal["auto", "polynomial-roots", "bracketing"]
"""How :func:`vibstab.stability_limits` finds the crossings (``"auto"``: polynomial roots
for rational loops, bracketing with a delay)."""

FloatArray: TypeAlias = NDArray[np.float64]
ComplexArray: TypeAlias = NDArray[np.complex128]

QUANTITIES: tuple[Quantity, ...] = ("acceleration", "velocity", "displacement")
"""The quantities in order of integration: each integrator moves one step right."""

GAIN_UNITS: dict[Quantity, str] = {
    "acceleration": "g/m",
    "velocity": "g/c_crit",
    "displacement": "g/k",
}
"""The normalised gain of each feedback quantity, as in the paper's tables."""

SI_UNITS: dict[Quantity, str] = {
    "acceleration": "kg",
    "velocity": "N s/m",
    "displacement": "N/m",
}
"""The SI unit of the physical feedback gain of each quantity."""

__all__ = [
    "GAIN_UNITS",
    "QUANTITIES",
    "SI_UNITS",
    "ArrayLike",
    "ComplexArray",
    "FloatArray",
    "Method",
    "Quantity",
]
