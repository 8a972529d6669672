"""Blocks of an instrument chain, in the normalised Laplace variable ``p = s / omega_n``.

Each analytic block is a real-coefficient rational function times a pure delay,
stored as zeros, poles, a gain constant and a normalised delay, so that the
stability engine can evaluate phase and magnitude factor by factor without
cancellation.

============================  ===============================  =======================
block                         response at ``p = j Omega``      parameter
============================  ===============================  =======================
:class:`HighPass`             ``j alpha Omega/(1+j alpha Omega)``  ``alpha = omega_n/omega_c``
:class:`LowPass`              ``beta/(j Omega + beta)``        ``beta = omega_lp/omega_n``
:class:`LeakyIntegrator`      high-pass part of the paper's    ``alpha = omega_n/omega_c``
                              ``(alpha/omega_n)/(1+j alpha Omega)``
:class:`Delay`                ``exp(-j 2 pi tau Omega)``       ``tau = T/T_n``
:class:`Rational`             ``num(p)/den(p)``                coefficients in ``p``
============================  ===============================  =======================
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _validate as v
from ._types import ArrayLike, ComplexArray, FloatArray
from .errors import ModelError, ParameterError

_EMPTY = np.zeros(0, dtype=complex)


class Block:
    """Base class of the blocks of an instrument chain.

    Analytic blocks (``is_analytic = True``) expose :meth:`zeros`, :meth:`poles`,
    :meth:`gain_constant` (``k``) and :meth:`delay_tau` (``tau``); the response is
    ``k prod(p - z) / prod(p - p_i) exp(-2 pi tau p)``.
    """

    is_analytic: bool = True
    integrates: int = 0
    """How many times the block integrates the signal (1 for a leaky integrator)."""

    def zeros(self) -> ComplexArray:
        """Zeros in ``p``."""
        return _EMPTY

    def poles(self) -> ComplexArray:
        """Poles in ``p``."""
        return _EMPTY

    def gain_constant(self) -> float:
        """Gain constant ``k`` of the zero-pole-gain form."""
        return 1.0

    def delay_tau(self) -> float:
        """Normalised pure delay ``T / T_n`` of the block."""
        return 0.0

    def response(self, Omega: ArrayLike) -> ComplexArray:
        """Frequency response at normalised frequencies ``Omega``.

        Parameters
        ----------
        Omega : array_like of float
            Normalised frequencies ``omega / omega_n`` (dimensionless, >= 0); any shape.

        Returns
        -------
        numpy.ndarray of complex
            The block's response ``B(j Omega)``, with the shape of ``Omega``.
        """
        W = np.asarray(Omega, dtype=float)
        p = 1j * W
        out = np.full(W.shape, self.gain_constant(), dtype=complex)
        for z in self.zeros():
            out = out * (p - z)
        for q in self.poles():
            out = out / (p - q)
        tau = self.delay_tau()
        if tau:
            out = out * np.exp(-2j * math.pi * tau * W)
        return out

    def label(self) -> str:
        """A short description for tables and figures."""
        return type(self).__name__


def hz_to_ratio(name: str, corner_hz: float, natural_frequency_hz: float, key: str) -> float:
    """``f_c / f_n``, with the corner checked so that ``key`` (alpha or beta) is in its domain.

    The message names the corner as given, with the range of corners in Hz that the
    plant's natural frequency allows.

    Parameters
    ----------
    name : str
        The corner's name in messages (a keyword, a flag or a rig-file key).
    corner_hz : float
        The corner frequency in Hz.
    natural_frequency_hz : float
        The plant's natural frequency ``f_n`` in Hz, > 0.
    key : {"alpha", "beta"}
        The normalised parameter the corner sets: ``alpha = f_n / f_c`` (high-pass,
        integrator) or ``beta = f_c / f_n`` (low-pass).

    Returns
    -------
    float
        ``f_c / f_n``.
    """
    f = v.in_domain("corner_hz", corner_hz, name)
    fn = v.positive("natural_frequency_hz", natural_frequency_hz)
    ratio = f / fn
    d = v.DOMAINS[key]
    value = 1.0 / ratio if key == "alpha" else ratio
    if not (math.isfinite(value) and d.contains(value)):
        lo, hi = (fn / d.high, fn / d.low) if key == "alpha" else (fn * d.low, fn * d.high)
        raise ParameterError(
            name, corner_hz, f"a corner in [{lo:.6g}, {hi:.6g}] Hz",
            f"with f_n = {fn:.6g} Hz it gives {key} = {value:.6g}, outside "
            f"[{d.low:g}, {d.high:g}]",
        )
    return ratio


@dataclass(frozen=True)
class HighPass(Block):
    """First-order high-pass filter ``j alpha Omega / (1 + j alpha Omega)``.

    Parameters
    ----------
    alpha : float
        ``omega_n / omega_c``, the natural frequency over the -3 dB corner, in
        ``[1e-6, 1e8]`` (:data:`vibstab._validate.DOMAINS`).
    """

    alpha: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "alpha", v.in_domain("alpha", self.alpha))

    @classmethod
    def from_corner_hz(
        cls, corner_hz: float, natural_frequency_hz: float, *, name: str = "corner_hz"
    ) -> HighPass:
        """Build from a corner frequency in Hz and the plant's natural frequency in Hz.

        Parameters
        ----------
        corner_hz : float
            Corner frequency ``f_c`` of the high-pass in Hz, in [1e-9, 1e12]; the
            ratio ``alpha = f_n / f_c`` must lie in alpha's domain [1e-6, 1e8].
        natural_frequency_hz : float
            Natural frequency ``f_n`` of the plant in Hz (> 0).
        name : str, default "corner_hz"
            Name of the corner in error messages (e.g. the rig-file key).
        """
        return cls(alpha=1.0 / hz_to_ratio(name, corner_hz, natural_frequency_hz, "alpha"))

    def zeros(self) -> ComplexArray:  # noqa: D102
        return np.zeros(1, dtype=complex)

    def poles(self) -> ComplexArray:  # noqa: D102
        return np.array([complex(-1.0 / self.alpha, 0.0)])

    def label(self) -> str:  # noqa: D102
        return f"high-pass (alpha={self.alpha:g})"


@dataclass(frozen=True)
class LeakyIntegrator(HighPass):
    """Leaky integrator ``(alpha/omega_n) / (1 + j alpha Omega)``.

    It is an ideal integrator ``1/(j omega)`` in series with a first-order
    high-pass of corner ``omega_n / alpha``. The ideal integration is carried by
    the loop's feedback quantity (acceleration becomes velocity); this block
    contributes the high-pass part to the loop shape.
    """

    integrates: int = field(default=1, init=False, repr=False)

    def label(self) -> str:  # noqa: D102
        return f"leaky integrator (alpha={self.alpha:g})"


@dataclass(frozen=True)
class LowPass(Block):
    """First-order low-pass filter ``beta / (j Omega + beta)``.

    Parameters
    ----------
    beta : float
        ``omega_lp / omega_n``, the corner over the natural frequency, in
        ``[1e-6, 1e8]`` (:data:`vibstab._validate.DOMAINS`).
    """

    beta: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "beta", v.in_domain("beta", self.beta))

    @classmethod
    def from_corner_hz(
        cls, corner_hz: float, natural_frequency_hz: float, *, name: str = "corner_hz"
    ) -> LowPass:
        """Build from a corner frequency in Hz and the plant's natural frequency in Hz.

        Parameters
        ----------
        corner_hz : float
            Corner frequency ``f_lp`` of the low-pass in Hz, in [1e-9, 1e12]; the
            ratio ``beta = f_lp / f_n`` must lie in beta's domain [1e-6, 1e8].
        natural_frequency_hz : float
            Natural frequency ``f_n`` of the plant in Hz (> 0).
        name : str, default "corner_hz"
            Name of the corner in error messages (e.g. the rig-file key).
        """
        return cls(beta=hz_to_ratio(name, corner_hz, natural_frequency_hz, "beta"))

    def poles(self) -> ComplexArray:  # noqa: D102
        return np.array([complex(-self.beta, 0.0)])

    def gain_constant(self) -> float:  # noqa: D102
        return self.beta

    def label(self) -> str:  # noqa: D102
        return f"low-pass (beta={self.beta:g})"


@dataclass(frozen=True)
class Delay(Block):
    """Pure time delay ``exp(-j 2 pi tau Omega)``.

    Parameters
    ----------
    tau : float
        ``T / T_n``: the delay over the natural period, 0 or in ``[1e-9, 100]``
        (:data:`vibstab._validate.DOMAINS`).
    """

    tau: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "tau", v.in_domain("tau", self.tau))

    def delay_tau(self) -> float:  # noqa: D102
        return self.tau

    @classmethod
    def from_seconds(cls, seconds: float, natural_frequency_hz: float) -> Delay:
        """Build from a delay in seconds and the plant's natural frequency in Hz.

        The delay is checked as given, then ``tau = T f_n`` against its domain.

        Parameters
        ----------
        seconds : float
            The pure delay ``T`` in seconds: 0, or in [1e-15, 1e6] with
            ``tau = T f_n`` in [1e-9, 100].
        natural_frequency_hz : float
            Natural frequency ``f_n`` of the plant in Hz (> 0).
        """
        t = v.in_domain("delay_s", seconds)
        fn = v.positive("natural_frequency_hz", natural_frequency_hz)
        d = v.DOMAINS["tau"]
        if not d.contains(t * fn):
            raise ParameterError(
                "delay_s", seconds,
                f"0 or a delay in [{d.low / fn:.6g}, {d.high / fn:.6g}] s",
                f"with f_n = {fn:.6g} Hz it gives tau = T f_n = {t * fn:.6g}, outside "
                f"[{d.low:g}, {d.high:g}]",
            )
        return cls(tau=t * fn)

    def label(self) -> str:  # noqa: D102
        return f"delay (tau={self.tau:g})"


def _trim(coeffs: ArrayLike, name: str) -> FloatArray:
    c = np.atleast_1d(np.asarray(coeffs, dtype=float)).ravel()
    if c.size == 0 or not np.all(np.isfinite(c)):
        raise ParameterError(name, coeffs, "a non-empty sequence of finite numbers")
    nz = np.flatnonzero(c)
    if nz.size == 0:
        raise ParameterError(name, coeffs, "a polynomial that is not identically zero")
    return np.asarray(c[nz[0]:], dtype=float)


@dataclass(frozen=True, eq=False)
class Rational(Block):
    """General proper rational block ``num(p) / den(p)`` in the normalised variable ``p``.

    Parameters
    ----------
    num, den : array_like
        Polynomial coefficients, highest power first, in ``p = s / omega_n``. Use
        :meth:`from_s` for coefficients in the physical ``s`` (rad/s).

    Raises
    ------
    ModelError
        If the block is improper or has poles with ``Re p >= 0``: the Nyquist
        argument used here needs a stable open loop.
    """

    num: FloatArray
    den: FloatArray
    _zeros: ComplexArray = field(init=False, repr=False)
    _poles: ComplexArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        num = _trim(self.num, "num")
        den = _trim(self.den, "den")
        if num.size > den.size:
            raise ModelError(
                f"rational block is improper (numerator degree {num.size - 1} > "
                f"denominator degree {den.size - 1}); the loop must be proper"
            )
        poles = np.roots(den).astype(complex)
        if not np.all(np.isfinite(poles)):
            raise ParameterError("den", self.den, "coefficients whose roots are finite")
        if np.any(poles.real >= 0.0):
            bad = ", ".join(f"{q:.6g}" for q in poles[poles.real >= 0.0])
            raise ModelError(
                f"rational block has poles with Re >= 0 ({bad}); the Nyquist argument "
                "needs a stable open loop, so unstable or marginal blocks are rejected"
            )
        object.__setattr__(self, "num", num)
        object.__setattr__(self, "den", den)
        object.__setattr__(self, "_zeros", np.roots(num).astype(complex))
        object.__setattr__(self, "_poles", poles)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Rational):
            return NotImplemented
        return bool(
            self.num.shape == other.num.shape
            and self.den.shape == other.den.shape
            and np.array_equal(self.num, other.num)
            and np.array_equal(self.den, other.den)
        )

    def __hash__(self) -> int:
        return hash((tuple(self.num), tuple(self.den)))

    @classmethod
    def from_s(
        cls, num: ArrayLike, den: ArrayLike, natural_frequency_hz: float
    ) -> Rational:
        """Build from coefficients in the physical Laplace variable ``s`` (rad/s).

        Parameters
        ----------
        num, den : array_like of float
            Numerator and denominator coefficients in ``s``, highest power first
            (as ``numpy.polyval``); leading zeros are trimmed, ``den`` must not
            be all zero. The result is rescaled to ``p = s / omega_n`` and made monic.
        natural_frequency_hz : float
            Natural frequency ``f_n`` of the plant in Hz (> 0); ``omega_n = 2 pi f_n``.
        """
        wn = 2.0 * math.pi * v.positive("natural_frequency_hz", natural_frequency_hz)
        n = _trim(num, "num")
        d = _trim(den, "den")
        # s = wn p: coefficient of p^k is a_k wn^k
        with np.errstate(over="ignore", invalid="ignore"):
            n_p = n * wn ** np.arange(n.size - 1, -1, -1)
            d_p = d * wn ** np.arange(d.size - 1, -1, -1)
            scale = d_p[0]
            num_p, den_p = n_p / scale, d_p / scale
        if not (np.all(np.isfinite(num_p)) and np.all(np.isfinite(den_p))):
            raise ParameterError(
                "num, den", (tuple(n), tuple(d)),
                "coefficients that stay finite once scaled to p = s / omega_n",
            )
        return cls(num=num_p, den=den_p)

    @classmethod
    def from_lti(cls, system: Any, natural_frequency_hz: float | None = None) -> Rational:
        """Build from a python-control ``TransferFunction`` or a scipy.signal ``lti``.

        Parameters
        ----------
        system : control.TransferFunction or scipy.signal.lti
            A continuous-time SISO system.
        natural_frequency_hz : float, optional
            If given, the system's variable is the physical ``s`` (rad/s) and is
            rescaled to ``p = s / omega_n``; otherwise it is taken as ``p`` already.
        """
        num, den = _lti_coefficients(system)
        if natural_frequency_hz is None:
            return cls(num=num, den=den)
        return cls.from_s(num, den, natural_frequency_hz)

    def zeros(self) -> ComplexArray:  # noqa: D102
        return self._zeros

    def poles(self) -> ComplexArray:  # noqa: D102
        return self._poles

    def gain_constant(self) -> float:  # noqa: D102
        return float(self.num[0] / self.den[0])

    def response(self, Omega: ArrayLike) -> ComplexArray:  # noqa: D102
        p = 1j * np.asarray(Omega, dtype=float)
        return np.asarray(np.polyval(self.num, p) / np.polyval(self.den, p))

    def label(self) -> str:  # noqa: D102
        return f"rational (order {self.den.size - 1})"


def _lti_coefficients(system: Any) -> tuple[FloatArray, FloatArray]:
    """Numerator and denominator of a SISO continuous-time LTI object."""
    try:
        import control
    except ImportError:  # pragma: no cover - optional dependency
        control = None
    if control is not None and isinstance(system, control.LTI):
        if not system.isctime():
            raise ModelError("only continuous-time systems are supported")
        if system.ninputs != 1 or system.noutputs != 1:
            raise ModelError("only single-input single-output systems are supported")
        num, den = control.tfdata(system)
        return np.asarray(num[0][0], dtype=float), np.asarray(den[0][0], dtype=float)
    from scipy import signal

    if isinstance(system, signal.dlti):
        raise ModelError("only continuous-time systems are supported")
    if isinstance(system, signal.lti):
        tf = system.to_tf()
        num = np.atleast_2d(tf.num)
        if num.shape[0] != 1:
            raise ModelError("only single-input single-output systems are supported")
        return np.asarray(num[0], dtype=float), np.asarray(tf.den, dtype=float)
    raise ParameterError(
        "system", system, "a python-control TransferFunction or a scipy.signal lti"
    )
