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

BASE_ZEROS: dict[Quantity, int] = {"acceleration": 2, "velocity": 1, "displacement": 0}
"""Zeros at ``p = 0`` of ``L0`` from the fed-back quantity itself (Eqs. 4a-4c): ``p^2``,
``p`` or none, before any block of the chain."""

BASE_GAIN: dict[Quantity, float] = {"acceleration": 1.0, "velocity": 2.0, "displacement": 1.0}
"""Constant factor of ``L0`` from the fed-back quantity (the 2 of ``2 j Omega / D`` with
velocity feedback, the gain being normalised by ``c_crit = 2 sqrt(k m)``)."""

SI_UNITS: dict[Quantity, str] = {
    "acceleration": "kg",
    "velocity": "N s/m",
    "displacement": "N/m",
}
"""The SI unit of the physical feedback gain of each quantity."""

__all__ = [
    "BASE_GAIN",
    "BASE_ZEROS",
    "GAIN_UNITS",
    "QUANTITIES",
    "SI_UNITS",
    "ArrayLike",
    "ComplexArray",
    "FloatArray",
    "Method",
    "Quantity",
]
