"""A block of the instrument chain known only by its measured frequency response."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._types import ArrayLike, ComplexArray, FloatArray
from ..blocks import Block
from ..errors import ParameterError
from .csvfile import FrequencyResponse


@dataclass(frozen=True, eq=False)
class Measured(Block):
    """A measured device in the loop: a sampled frequency response, not a model.

    Parameters
    ----------
    Omega : array_like
        Normalised frequencies ``omega / omega_n`` of the samples, strictly
        increasing and > 0.
    values : array_like
        Complex response at each frequency (finite, nonzero).
    name : str, optional
        A label (the file name, say).
    natural_frequency_hz : float, optional
        The plant's natural frequency used to normalise, kept to report in Hz.
    max_magnitude_outside : float, optional
        A bound of ``|H|`` outside the measured range; by default the largest
        measured magnitude (a device with no more gain out of band than in band).

    Notes
    -----
    Between samples the magnitude is interpolated linearly in ``log |H|`` against
    ``log Omega`` (straight lines on a Bode plot) and the phase, unwrapped along
    the samples, linearly against ``log Omega``. Outside ``[Omega[0], Omega[-1]]``
    the response is unknown: :meth:`response` returns NaN there. The block is not
    analytic (``is_analytic = False``): :func:`vibstab.stability_limits` refuses
    loops that contain it; use :func:`vibstab.rig.measured_limits`.

    Examples
    --------
    >>> import numpy as np
    >>> W = np.geomspace(0.1, 10.0, 21)
    >>> m = Measured(W, 1.0 / (1.0 + 1j * W))
    >>> bool(np.isclose(abs(m.response(1.0)), 2 ** -0.5, rtol=1e-3))
    True
    """

    Omega: FloatArray
    values: ComplexArray
    name: str = "measured"
    natural_frequency_hz: float | None = None
    max_magnitude_outside: float | None = None
    _log_w: FloatArray = field(init=False, repr=False)
    _log_mag: FloatArray = field(init=False, repr=False)
    _phase: FloatArray = field(init=False, repr=False)

    is_analytic = False

    def __post_init__(self) -> None:
        W = np.atleast_1d(np.asarray(self.Omega, dtype=float)).ravel()
        H = np.atleast_1d(np.asarray(self.values, dtype=complex)).ravel()
        if W.size < 2 or W.size != H.size:
            raise ParameterError("Omega, values", (W.size, H.size),
                                 "two arrays of the same length >= 2")
        if not (np.all(np.isfinite(W)) and W[0] > 0.0 and np.all(np.diff(W) > 0.0)):
            raise ParameterError("Omega", "array", "strictly increasing finite numbers > 0")
        if not (np.all(np.isfinite(H)) and np.all(H != 0.0)):
            raise ParameterError("values", "array", "finite nonzero complex numbers")
        b = self.max_magnitude_outside
        if b is not None and not (math.isfinite(b) and b > 0.0):
            raise ParameterError("max_magnitude_outside", b, "a finite number > 0")
        object.__setattr__(self, "Omega", W)
        object.__setattr__(self, "values", H)
        object.__setattr__(self, "_log_w", np.log(W))
        object.__setattr__(self, "_log_mag", np.log(np.abs(H)))
        object.__setattr__(self, "_phase", np.unwrap(np.angle(H)))

    @classmethod
    def from_response(
        cls,
        response: FrequencyResponse,
        natural_frequency_hz: float,
        *,
        normalise: bool = True,
        max_magnitude_outside: float | None = None,
    ) -> Measured:
        """Build from a response in Hz and the plant's natural frequency in Hz.

        Parameters
        ----------
        response : FrequencyResponse
            The measured response.
        natural_frequency_hz : float
            The plant's natural frequency, > 0.
        normalise : bool, optional
            Divide by the largest measured magnitude, so that the block has unit
            passband gain and its gain is counted in the loop's feedback gain
            (as for every analytic block). If False the measured gain stays in the
            block and the feedback gain is the rest of the loop.
        max_magnitude_outside : float, optional
            Bound of the (normalised) magnitude outside the measured range.
        """
        fn = float(natural_frequency_hz)
        if not (math.isfinite(fn) and fn > 0.0):
            raise ParameterError("natural_frequency_hz", natural_frequency_hz,
                                 "a finite number > 0")
        H = response.values
        if normalise:
            H = H / float(np.max(np.abs(H)))
        return cls(response.frequency_hz / fn, H, response.source, fn, max_magnitude_outside)

    @property
    def omega_min(self) -> float:
        """Lowest measured normalised frequency."""
        return float(self.Omega[0])

    @property
    def omega_max(self) -> float:
        """Highest measured normalised frequency."""
        return float(self.Omega[-1])

    @property
    def max_magnitude(self) -> float:
        """Largest measured ``|H|``."""
        return float(np.exp(np.max(self._log_mag)))

    @property
    def bound_outside(self) -> float:
        """The bound of ``|H|`` outside the measured range used by the limits."""
        if self.max_magnitude_outside is not None:
            return float(self.max_magnitude_outside)
        return self.max_magnitude

    def _interp(self, Omega: ArrayLike, values: FloatArray) -> FloatArray:
        """Interpolate ``values`` linearly in log frequency; NaN outside the range."""
        W = np.asarray(Omega, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.log(W)
        out = np.interp(x, self._log_w, values)
        return np.asarray(np.where(self._inside(W), out, np.nan))

    def logmag(self, Omega: ArrayLike) -> FloatArray:
        """Interpolated ``log |H|``; NaN outside the measured range."""
        return self._interp(Omega, self._log_mag)

    def phase(self, Omega: ArrayLike) -> FloatArray:
        """Interpolated unwrapped phase (rad); NaN outside the measured range."""
        return self._interp(Omega, self._phase)

    def _inside(self, W: FloatArray) -> FloatArray:
        tol = 1e-12
        return np.asarray((self.Omega[0] * (1 - tol) <= W) & (self.Omega[-1] * (1 + tol) >= W))

    def response(self, Omega: ArrayLike) -> ComplexArray:
        """Interpolated response at normalised frequencies; NaN outside the range."""
        return np.asarray(np.exp(self.logmag(Omega) + 1j * self.phase(Omega)))

    def label(self) -> str:  # noqa: D102
        if self.natural_frequency_hz is not None:
            fn = self.natural_frequency_hz
            return (f"measured {self.name} ({self.omega_min * fn:g} to "
                    f"{self.omega_max * fn:g} Hz)")
        return f"measured {self.name} (Omega {self.omega_min:g} to {self.omega_max:g})"


__all__ = ["Measured"]
