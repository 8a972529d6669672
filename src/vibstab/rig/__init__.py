"""Real rigs in SI units: rig files, measured responses, fitting and a design recommendation.

* :func:`load_rig` reads a TOML rig file (plant, sensor, instrument chain in SI units)
  into a :class:`Rig`; :meth:`Rig.loop` gives the core :class:`vibstab.Loop`.
* :func:`read_response` reads a measured frequency response (CSV) with row-numbered
  errors; :class:`Measured` puts it in a loop as a non-analytic block.
* :func:`measured_limits` computes limits from the data inside the measured range, with
  intervals and the assumption beyond the range stated, and answers "cannot assess" when
  a crossing may lie outside it; :func:`loop_limits` dispatches between it and the exact
  :func:`vibstab.stability_limits`; :func:`measured_margins` gives gain, phase and delay
  margins with intervals.
* :func:`fit_response` fits high-pass, low-pass, band-pass, second-order and delay
  models with standard errors.
* :func:`analyse` gives the max gain in SI units, the gain for a required margin and
  what it buys, the best strategy and the most useful corner change.

Examples
--------
>>> from vibstab.rig import analyse, load_rig
>>> a = analyse(load_rig())          # the paper's Section 5 rig, shipped with vibstab
>>> a.si_unit, round(a.gain_margin_db)
('N s/m', 6)
"""

from __future__ import annotations

from .analysis import Attenuation, CornerChange, RigAnalysis, Strategy, analyse, attenuation
from .compare import OpenLoopComparison, compare_open_loop
from .csvfile import FrequencyResponse, read_response, write_response
from .errors import ResponseFileError, RigFileError
from .fit import FitParameter, FitResult, fit_response, model_response, parse_model
from .measured import Measured
from .measured_limits import MeasuredLimits, loop_limits, measured_limits
from .measured_margins import MeasuredMargins, measured_margins
from .rigfile import ChainElement, Mount, Rig, data_dir, default_rig_path, load_rig, parse_rig

__all__ = [
    "Attenuation",
    "ChainElement",
    "CornerChange",
    "FitParameter",
    "FitResult",
    "FrequencyResponse",
    "Measured",
    "MeasuredLimits",
    "MeasuredMargins",
    "Mount",
    "OpenLoopComparison",
    "ResponseFileError",
    "Rig",
    "RigAnalysis",
    "RigFileError",
    "Strategy",
    "analyse",
    "attenuation",
    "compare_open_loop",
    "data_dir",
    "default_rig_path",
    "fit_response",
    "load_rig",
    "loop_limits",
    "measured_limits",
    "measured_margins",
    "model_response",
    "parse_model",
    "parse_rig",
    "read_response",
    "write_response",
]
