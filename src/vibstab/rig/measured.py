"""A block of the instrument chain known only by its measured frequency response."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, overload

import numpy as np

from .._types import ArrayLike, ComplexArray, FloatArray
from ..blocks import Block
from ..errors import MissingParameterError, ParameterError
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
        A stated bound of ``|H|`` on both sides outside the measured range (see
        :func:`~vibstab.rig.measured_limits` for the assumption used when none is
        stated).
    noise_magnitude_pct, noise_phase_deg : float, optional
        The largest error of a sample against the true response: magnitude in
        percent and phase in degrees (a bound, for example three standard
        deviations of the measurement noise). The intervals of
        :func:`~vibstab.rig.measured_limits` contain the truth when it holds.
    max_magnitude_below, max_magnitude_above : float, optional
        Stated bounds of ``|H|`` below and above the measured range (each overrides
        ``max_magnitude_outside`` on its side).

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
    noise_magnitude_pct: float = 0.0
    noise_phase_deg: float = 0.0
    max_magnitude_below: float | None = None
    max_magnitude_above: float | None = None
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
        for key in ("max_magnitude_outside", "max_magnitude_below", "max_magnitude_above"):
            b = getattr(self, key)
            if b is not None and not (math.isfinite(b) and b > 0.0):
                raise ParameterError(key, b, "a finite number > 0")
        for key, top in (("noise_magnitude_pct", 100.0), ("noise_phase_deg", 90.0)):
            x = getattr(self, key)
            if not (math.isfinite(x) and 0.0 <= x < top):
                raise ParameterError(key, x, f"a number in [0, {top:g})")
        object.__setattr__(self, "Omega", W)
        object.__setattr__(self, "values", H)
        object.__setattr__(self, "_log_w", np.log(W))
        object.__setattr__(self, "_log_mag", np.log(np.abs(H)))
        object.__setattr__(self, "_phase", np.unwrap(np.angle(H)))

    @overload
    @classmethod
    def from_response(
        cls, frequency_hz: FrequencyResponse, response: float | None = None,
        natural_frequency_hz: float | None = None, *, normalise: bool = True,
        name: str | None = None, **bounds: float | None,
    ) -> Measured: ...

    @overload
    @classmethod
    def from_response(
        cls, frequency_hz: ArrayLike, response: ArrayLike,
        natural_frequency_hz: float | None = None, *, normalise: bool = True,
        name: str | None = None, **bounds: float | None,
    ) -> Measured: ...

    @classmethod
    def from_response(
        cls,
        frequency_hz: FrequencyResponse | ArrayLike,
        response: ArrayLike | float | None = None,
        natural_frequency_hz: float | None = None,
        *,
        normalise: bool = True,
        name: str | None = None,
        **bounds: float | None,
    ) -> Measured:
        """Build from a response in Hz and the plant's natural frequency in Hz.

        Two forms: ``from_response(frequency_response, natural_frequency_hz)`` with a
        :class:`~vibstab.rig.FrequencyResponse` (a CSV read by
        :func:`~vibstab.rig.read_response`), or
        ``from_response(frequency_hz, response, natural_frequency_hz=...)`` with two
        arrays: frequencies in Hz and the complex response.

        Parameters
        ----------
        frequency_hz : FrequencyResponse or array_like
            The measured response, or its frequencies in Hz (increasing, > 0).
        response : array_like or float
            The complex response at ``frequency_hz`` (array form); in the first form
            the natural frequency may be given here, positionally.
        natural_frequency_hz : float
            The plant's natural frequency, > 0.
        normalise : bool, optional
            Divide by the largest measured magnitude, so that the block has unit
            passband gain and its gain is counted in the loop's feedback gain
            (as for every analytic block). If False the measured gain stays in the
            block and the feedback gain is the rest of the loop.
        name : str, optional
            A label (default: the response's source, or ``"measured"``).
        **bounds
            ``max_magnitude_outside``, ``max_magnitude_below``,
            ``max_magnitude_above`` (of the normalised magnitude),
            ``noise_magnitude_pct``, ``noise_phase_deg``: as the class takes them.

        Examples
        --------
        >>> import numpy as np
        >>> f = np.geomspace(1.0, 1e4, 81)
        >>> m = Measured.from_response(f, 2.0 / (1 + 1j * f / 300.0), natural_frequency_hz=6.5)
        >>> round(m.max_magnitude, 12), round(m.omega_max * 6.5, 9)
        (1.0, 10000.0)
        """
        if isinstance(frequency_hz, FrequencyResponse):
            fn_arg = natural_frequency_hz if natural_frequency_hz is not None else response
            f_hz, values = frequency_hz.frequency_hz, frequency_hz.values
            label = frequency_hz.source if name is None else name
        else:
            fn_arg = natural_frequency_hz
            if response is None or isinstance(response, int | float):
                raise ParameterError("response", response,
                                     "an array of complex values beside frequency_hz")
            f_hz = np.asarray(frequency_hz, dtype=float)
            values = np.asarray(response, dtype=complex)
            label = "measured" if name is None else name
        if fn_arg is None:
            raise MissingParameterError("natural_frequency_hz", "a finite number > 0")
        fn = float(fn_arg)  # type: ignore[arg-type]
        if not (math.isfinite(fn) and fn > 0.0):
            raise ParameterError("natural_frequency_hz", fn_arg, "a finite number > 0")
        f_arr = np.atleast_1d(np.asarray(f_hz, dtype=float)).ravel()
        H = np.atleast_1d(np.asarray(values, dtype=complex)).ravel()
        if normalise and H.size and np.all(np.isfinite(H)) and np.max(np.abs(H)) > 0.0:
            H = H / float(np.max(np.abs(H)))
        known = ("max_magnitude_outside", "max_magnitude_below", "max_magnitude_above",
                 "noise_magnitude_pct", "noise_phase_deg")
        for key in bounds:
            if key not in known:
                raise ParameterError(key, bounds[key], "not a keyword of Measured; one of "
                                     + ", ".join(known))
        kw = {k: v for k, v in bounds.items() if v is not None}
        return cls(f_arr / fn, H, label, fn, **kw)

    @classmethod
    def from_frd(
        cls, frd: Any, natural_frequency_hz: float, *, normalise: bool = True,
        name: str = "frd", **bounds: float | None,
    ) -> Measured:
        """Build from a python-control ``FrequencyResponseData`` (SISO).

        Parameters
        ----------
        frd : control.FrequencyResponseData
            Frequencies ``frd.omega`` in rad/s and the complex response.
        natural_frequency_hz : float
            The plant's natural frequency in Hz, > 0.
        normalise, name, **bounds
            As for :meth:`from_response`.

        Notes
        -----
        python-control's frequencies are angular (rad/s); they are divided by
        ``2 pi`` to Hz and then by the natural frequency. Frequencies are sorted;
        a response with more than one input or output is refused.

        Examples
        --------
        >>> import numpy as np
        >>> import control
        >>> w = np.geomspace(1.0, 1e4, 61)
        >>> frd = control.frd(control.tf([300.0], [1.0, 300.0]), w)
        >>> m = Measured.from_frd(frd, natural_frequency_hz=1.0)
        >>> bool(np.isclose(m.omega_min, 1 / (2 * np.pi)))
        True
        """
        if getattr(frd, "ninputs", 1) != 1 or getattr(frd, "noutputs", 1) != 1:
            raise ParameterError("frd", f"{getattr(frd, 'noutputs', '?')} x "
                                 f"{getattr(frd, 'ninputs', '?')}", "a SISO response (1 x 1)")
        omega = getattr(frd, "omega", None)
        data = getattr(frd, "frdata", None)
        if data is None:
            data = getattr(frd, "fresp", None)
        if omega is None or data is None:
            raise ParameterError("frd", type(frd).__name__,
                                 "a control.FrequencyResponseData (with omega and frdata)")
        w = np.asarray(omega, dtype=float).ravel()
        h = np.asarray(data, dtype=complex).reshape(-1)
        if w.size != h.size:
            raise ParameterError("frd", (w.size, h.size), "one response value per frequency")
        order = np.argsort(w)
        return cls.from_response(w[order] / (2.0 * math.pi), h[order], natural_frequency_hz,
                                 normalise=normalise, name=name, **bounds)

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
        """The stated bound of ``|H|`` outside the range, else the largest measured one.

        This is the bound of ``measured_limits(..., outside="peak")``; the default
        (``"end"``) bounds each side by the magnitude at that end
        (:mod:`vibstab.rig.measured_bounds`).
        """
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
        """Interpolated ``log |H|``; NaN outside the measured range.

        Parameters
        ----------
        Omega : array_like of float
            Normalised frequencies ``omega / omega_n`` (> 0); any shape. Values
            outside the measured range give NaN.
        """
        return self._interp(Omega, self._log_mag)

    def phase(self, Omega: ArrayLike) -> FloatArray:
        """Interpolated unwrapped phase (rad); NaN outside the measured range.

        Parameters
        ----------
        Omega : array_like of float
            Normalised frequencies ``omega / omega_n`` (> 0); any shape. Values
            outside the measured range give NaN.
        """
        return self._interp(Omega, self._phase)

    def _inside(self, W: FloatArray) -> FloatArray:
        tol = 1e-12
        return np.asarray((self.Omega[0] * (1 - tol) <= W) & (self.Omega[-1] * (1 + tol) >= W))

    def response(self, Omega: ArrayLike) -> ComplexArray:
        """Interpolated response at normalised frequencies; NaN outside the range.

        Parameters
        ----------
        Omega : array_like of float
            Normalised frequencies ``omega / omega_n`` (> 0); any shape. Values
            outside the measured range give NaN.
        """
        return np.asarray(np.exp(self.logmag(Omega) + 1j * self.phase(Omega)))

    def label(self) -> str:  # noqa: D102
        if self.natural_frequency_hz is not None:
            fn = self.natural_frequency_hz
            return (f"measured {self.name} ({self.omega_min * fn:g} to "
                    f"{self.omega_max * fn:g} Hz)")
        return f"measured {self.name} (Omega {self.omega_min:g} to {self.omega_max:g})"


__all__ = ["Measured"]
