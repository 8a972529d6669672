"""Closed-loop dynamics: poles (delays exact), root locus, time response, damping.

This layer builds on the model (:mod:`vibstab.loop`) and the stability engine
(:mod:`vibstab.limits`, for the certification of the pole count). It never imports
matplotlib at module level: the ``.plot()`` methods import the private ``_plots`` module lazily.
"""

from __future__ import annotations

from .damping import DampingCurve, PlantMode, damping_vs_gain, plant_mode
from .locus import RootLocus, root_locus
from .poles import ClosedLoopPoles, closed_loop_poles, encirclement_count
from .simulate import INPUT_KINDS, MAX_SAMPLES, InputKind, Simulation, simulate

__all__ = [
    "INPUT_KINDS",
    "MAX_SAMPLES",
    "ClosedLoopPoles",
    "DampingCurve",
    "InputKind",
    "PlantMode",
    "RootLocus",
    "Simulation",
    "closed_loop_poles",
    "damping_vs_gain",
    "encirclement_count",
    "plant_mode",
    "root_locus",
    "simulate",
]
