"""A measured open loop against the model (the paper's Fig. 8)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._types import ComplexArray, FloatArray
from ..errors import ParameterError
from ..loop import Loop
from .csvfile import FrequencyResponse
from .measured import Measured
from .measured_limits import measured_limits


@dataclass(frozen=True, eq=False)
class OpenLoopComparison:
    """A measured open loop ``g L0`` beside the model at the same gain.

    Attributes
    ----------
    gain_si : float
        The feedback gain of the measurement (given, or fitted to the data).
    gain_fitted : bool
        Whether ``gain_si`` was fitted (weighted linear least squares).
    rms_relative_difference : float
        rms of ``|L_model / L_measured - 1|`` over the measured frequencies.
    measured_max_gain_si : float or None
        The max gain the measured locus implies, from
        :func:`~vibstab.rig.measured_limits` on the measured response (the model's
        analytic part times the measured ratio): None when a crossing outside the
        measured range could act below it (cannot assess from these data).
    model_max_gain_si : float or None
        The model's max gain, for comparison (set by the caller).
    """

    gain_si: float
    gain_fitted: bool
    rms_relative_difference: float
    measured_max_gain_si: float | None
    source: str
    frequency_hz: FloatArray = field(repr=False)
    measured: ComplexArray = field(repr=False)
    model: ComplexArray = field(repr=False)
    loop: Loop = field(repr=False)
    dense_hz: FloatArray = field(repr=False, default_factory=lambda: np.zeros(0))
    dense_model: ComplexArray = field(repr=False, default_factory=lambda: np.zeros(0, complex))


def compare_open_loop(
    loop: Loop, response: FrequencyResponse, gain_si: float | None = None
) -> OpenLoopComparison:
    """Compare a measured open loop with ``loop`` at the measurement's gain.

    Parameters
    ----------
    loop : Loop
        The model (physical plant).
    response : FrequencyResponse
        The measured open loop ``g L0`` (a CSV read by :func:`read_response`).
    gain_si : float, optional
        The gain of the measurement in SI units; fitted if not given.

    Notes
    -----
    The fitted gain minimises ``sum |g L0 - L_m|^2 / |L_m|^2``:
    ``g = sum Re(conj(L0) L_m)/|L_m|^2 / sum |L0|^2/|L_m|^2``. Frequencies where the
    model is undefined (outside a measured block's range) are left out.
    """
    fn = loop.plant.natural_frequency_hz
    f = response.frequency_hz
    lm = response.values
    l0 = loop.l0(f / fn)
    ok = np.isfinite(l0)
    if np.count_nonzero(ok) < 2:
        raise ParameterError("response", response.source,
                             "a response overlapping the model's frequency range")
    f, lm, l0 = f[ok], lm[ok], l0[ok]
    w2 = 1.0 / np.abs(lm) ** 2
    fitted = gain_si is None
    if gain_si is None:
        g = float(np.sum(np.real(np.conj(l0) * lm) * w2) / np.sum(np.abs(l0) ** 2 * w2))
    else:
        g = loop.gain_from_si(gain_si)
    model = g * l0
    rms = float(np.sqrt(np.mean(np.abs(model / lm - 1.0) ** 2)))
    measured_max = _measured_max_gain(loop, f / fn, lm / g, response.source)
    g_si = loop.gain_to_si(g)
    fd = np.geomspace(f[0], f[-1], 2000)
    if loop.plant.zeta < 1.0:
        fd = np.union1d(fd, fn * (1.0 + loop.plant.zeta * np.tan(np.linspace(-1.5, 1.5, 201))))
        fd = fd[(fd >= f[0]) & (fd <= f[-1])]
    dense = g * loop.l0(fd / fn)
    return OpenLoopComparison(
        gain_si=g_si, gain_fitted=fitted, rms_relative_difference=rms,
        measured_max_gain_si=None if measured_max is None else loop.gain_to_si(measured_max),
        source=response.source, frequency_hz=f, measured=lm, model=model, loop=loop,
        dense_hz=fd, dense_model=np.asarray(dense),
    )


def _measured_max_gain(loop: Loop, Omega: FloatArray, l0_measured: ComplexArray,
                       source: str) -> float | None:
    """Max normalised gain of the measured ``L0``, or None if the data cannot decide.

    The measured ``L0`` is written as the model's analytic part ``A`` times the
    measured ratio ``L0_measured / A`` (a :class:`~vibstab.rig.Measured` block), and
    :func:`~vibstab.rig.measured_limits` decides it: in-range crossings by the engine's
    search, and outside the range the bound ``sup |A| max |ratio|``.
    """
    analytic = tuple(b for b in loop.chain if b.is_analytic)
    a_loop = Loop(loop.plant, loop.feedback, analytic)
    ratio = l0_measured / a_loop.l0(Omega)
    keep = np.isfinite(ratio) & (ratio != 0.0)
    if np.count_nonzero(keep) < 2:
        return None
    block = Measured(Omega[keep], ratio[keep], source)
    return measured_limits(Loop(loop.plant, loop.feedback, (*analytic, block))).max_gain


__all__ = ["OpenLoopComparison", "compare_open_loop"]
