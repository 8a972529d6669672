"""Real rigs in SI units: rig files, measured responses, fitting, analysis."""

from __future__ import annotations

from .csvfile import FrequencyResponse, read_response, write_response
from .errors import ResponseFileError, RigFileError
from .measured import Measured
from .measured_limits import MeasuredLimits, loop_limits, measured_limits

__all__ = [
    "FrequencyResponse",
    "Measured",
    "MeasuredLimits",
    "ResponseFileError",
    "RigFileError",
    "loop_limits",
    "measured_limits",
    "read_response",
    "write_response",
]
