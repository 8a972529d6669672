"""vibstab: exact feedback-gain limits of active vibration control loops.

A single-degree-of-freedom plant under direct acceleration, velocity or
displacement feedback, with real instrumentation (high-pass filters, leaky
integrators, low-pass filters, delays, general rational blocks), after
Brennan, Elliott et al., "Instabilities due to instrumentation phase-lead and
phase-lag in the feedback control of a simple vibrating system".
"""

from __future__ import annotations

from .approximations import (
    Approximation,
    eq6a,
    eq6b,
    paper_approximation,
    table1_2,
    table3,
)
from .blocks import Block, Delay, HighPass, LeakyIntegrator, LowPass, Rational
from .dynamics import (
    ClosedLoopPoles,
    DampingCurve,
    PlantMode,
    RootLocus,
    Simulation,
    closed_loop_poles,
    damping_vs_gain,
    plant_mode,
    root_locus,
    simulate,
)
from .errors import CannotAssessError, ModelError, ParameterError, VibstabError
from .limits import Crossing, StabilityLimits, stability_limits
from .loop import Loop, make_loop, make_physical_loop
from .margins import Margins, margins
from .nyquist import NyquistResponse, nyquist_response
from .plant import Plant

__version__ = "0.1.0"

__all__ = [
    "Approximation",
    "Block",
    "CannotAssessError",
    "ClosedLoopPoles",
    "Crossing",
    "DampingCurve",
    "Delay",
    "HighPass",
    "LeakyIntegrator",
    "Loop",
    "LowPass",
    "Margins",
    "ModelError",
    "NyquistResponse",
    "ParameterError",
    "Plant",
    "PlantMode",
    "Rational",
    "RootLocus",
    "Simulation",
    "StabilityLimits",
    "VibstabError",
    "__version__",
    "closed_loop_poles",
    "damping_vs_gain",
    "eq6a",
    "eq6b",
    "make_loop",
    "make_physical_loop",
    "margins",
    "nyquist_response",
    "paper_approximation",
    "plant_mode",
    "root_locus",
    "simulate",
    "stability_limits",
    "table1_2",
    "table3",
]
