"""Fitting first- and second-order models to a measured frequency response.

A model is a real gain times components, written ``"highpass+lowpass"``:

=============  ====================================  ======================
component      response (``s = j 2 pi f``)           parameters
=============  ====================================  ======================
``highpass``   ``(s/w_c) / (1 + s/w_c)``             ``corner_hz``
``lowpass``    ``1 / (1 + s/w_c)``                   ``corner_hz``
``highpass2``  ``(s/w_c)^2 / (1 + 2 d s/w_c + (s/w_c)^2)``  ``corner_hz``, ``damping``
``lowpass2``   ``1 / (1 + 2 d s/w_c + (s/w_c)^2)``   ``corner_hz``, ``damping``
``delay``      ``exp(-s T)``                         ``delay_s``
``bandpass``   ``highpass+lowpass``                  (alias)
=============  ====================================  ======================

with ``w_c = 2 pi corner_hz``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from .._types import ArrayLike, ComplexArray, FloatArray
from ..errors import ParameterError
from .csvfile import FrequencyResponse

COMPONENTS: dict[str, tuple[str, ...]] = {
    "highpass": ("corner_hz",),
    "lowpass": ("corner_hz",),
    "highpass2": ("corner_hz", "damping"),
    "lowpass2": ("corner_hz", "damping"),
    "delay": ("delay_s",),
}
"""Fit components and their SI parameters."""
ALIASES = {"bandpass": ("highpass", "lowpass")}
_UNITS = {"corner_hz": "Hz", "damping": "", "delay_s": "s", "gain": ""}


def parse_model(model: str) -> tuple[str, ...]:
    """Split ``"highpass+lowpass"`` into components, expanding aliases.

    Raises
    ------
    ParameterError
        If a component is unknown.
    """
    parts: list[str] = []
    for raw in str(model).split("+"):
        name = raw.strip().lower()
        if name in ALIASES:
            parts.extend(ALIASES[name])
        elif name in COMPONENTS:
            parts.append(name)
        else:
            raise ParameterError("--model", model, "components joined by '+', each one of "
                                 + ", ".join([*COMPONENTS, *ALIASES]))
    if parts.count("delay") > 1:
        raise ParameterError("--model", model, "at most one delay")
    return tuple(parts)


def _names(parts: tuple[str, ...]) -> list[str]:
    """Parameter names: ``gain``, then ``component.param`` (``component#2`` if repeated)."""
    out = ["gain"]
    seen: dict[str, int] = {}
    for c in parts:
        seen[c] = seen.get(c, 0) + 1
        tag = c if parts.count(c) == 1 else f"{c}#{seen[c]}"
        out.extend(f"{tag}.{p}" for p in COMPONENTS[c])
    return out


def model_response(model: str, params: dict[str, float], frequency_hz: ArrayLike) -> ComplexArray:
    """Evaluate a model at frequencies in Hz from its SI parameters.

    Parameters
    ----------
    model : str
        For example ``"highpass+lowpass"``.
    params : dict
        ``{"gain": ..., "highpass.corner_hz": ..., ...}`` as :func:`fit_response` names them.
    frequency_hz : array_like
        Frequencies.
    """
    parts = parse_model(model)
    names = _names(parts)
    f = np.asarray(frequency_hz, dtype=float)
    s = 2j * math.pi * f
    h = np.full(f.shape, params["gain"], dtype=complex)
    i = 1
    for c in parts:
        vals = [params[names[i + k]] for k in range(len(COMPONENTS[c]))]
        i += len(COMPONENTS[c])
        if c == "delay":
            h = h * np.exp(-s * vals[0])
            continue
        x = s / (2.0 * math.pi * vals[0])
        if c == "highpass":
            h = h * x / (1.0 + x)
        elif c == "lowpass":
            h = h / (1.0 + x)
        else:
            d = 1.0 + 2.0 * vals[1] * x + x * x
            h = h * (x * x / d if c == "highpass2" else 1.0 / d)
    return np.asarray(h)


@dataclass(frozen=True)
class FitParameter:
    """A fitted parameter in SI units with its standard error."""

    name: str
    value: float
    stderr: float
    unit: str

    def __str__(self) -> str:
        u = f" {self.unit}" if self.unit else ""
        return f"{self.name} = {self.value:.6g} +/- {self.stderr:.2g}{u}"


@dataclass(frozen=True, eq=False)
class FitResult:
    """A weighted least-squares fit of a model to a frequency response.

    Attributes
    ----------
    model : str
        The model, as given.
    parameters : tuple of FitParameter
        Values and standard errors, in SI units.
    residual_rms : float
        ``s``: rms of the relative complex residual per real component.
    dof : int
        Degrees of freedom ``2 N - p``.
    n_points : int
        Number of frequencies.
    covariance : numpy.ndarray
        Covariance of the SI parameters, in the order of ``parameters``.
    source : str
        The data's source.
    success : bool
        Whether the optimiser converged.
    """

    model: str
    parameters: tuple[FitParameter, ...]
    residual_rms: float
    dof: int
    n_points: int
    covariance: FloatArray = field(repr=False)
    source: str = ""
    success: bool = True
    frequency_hz: FloatArray = field(default_factory=lambda: np.zeros(0), repr=False)
    data: ComplexArray = field(default_factory=lambda: np.zeros(0, complex), repr=False)

    def values(self) -> dict[str, float]:
        """Parameter values by name."""
        return {p.name: p.value for p in self.parameters}

    def __getitem__(self, name: str) -> FitParameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(name)

    def response(self, frequency_hz: ArrayLike) -> ComplexArray:
        """The fitted model at frequencies in Hz."""
        return model_response(self.model, self.values(), frequency_hz)

    def residuals(self) -> ComplexArray:
        """Relative complex residual ``H_model / H_data - 1`` at the data frequencies."""
        return np.asarray(self.response(self.frequency_hz) / self.data - 1.0)

    def chain_toml(self) -> str:
        """The fitted shape as rig-file ``[[chain]]`` entries (the gain is left out)."""
        v = self.values()
        out = [f"# fitted to {self.source or 'data'} with --model {self.model}; "
               f"gain {v['gain']:.6g} belongs to the feedback gain"]
        for p in self.parameters[1:]:
            tag, key = p.name.split(".")
            comp = tag.split("#")[0]
            if key in ("corner_hz", "delay_s"):
                out.append("[[chain]]")
                out.append(f'type = "{comp}"')
                out.append(f"{'seconds' if key == 'delay_s' else key} = {p.value:.6g}")
            else:
                out.append(f"{key} = {p.value:.6g}")
        return "\n".join(out)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary."""
        return {
            "model": self.model,
            "source": self.source,
            "parameters": {p.name: {"value": p.value, "stderr": p.stderr, "unit": p.unit}
                           for p in self.parameters},
            "residual_rms": self.residual_rms,
            "dof": self.dof,
            "n_points": self.n_points,
            "success": self.success,
        }


def _initial(parts: tuple[str, ...], f: FloatArray, h: ComplexArray) -> list[float]:
    """Initial internal parameters (gain left for the linear step)."""
    mag = np.abs(h)
    i_max = int(np.argmax(mag))
    level = mag[i_max] / math.sqrt(2.0)
    below = np.flatnonzero(mag[: i_max + 1] < level)
    above = np.flatnonzero(mag[i_max:] < level)
    f_hp = float(f[below[-1] + 1]) if below.size else float(f[0])
    f_lp = float(f[i_max + above[0] - 1]) if above.size else float(f[-1])
    x: list[float] = []
    counts: dict[str, int] = {}
    for c in parts:
        counts[c] = counts.get(c, 0) + 1
        spread = 2.0 ** (counts[c] - 1)
        if c in ("highpass", "highpass2"):
            x.append(math.log(f_hp / spread))
        elif c in ("lowpass", "lowpass2"):
            x.append(math.log(f_lp * spread))
        if c in ("highpass2", "lowpass2"):
            x.append(math.log(0.7))
        if c == "delay":
            x.append(0.0)
    return x


class _Problem:
    """Internal parameters: log corners, log dampings, delay times 2 pi f_max."""

    def __init__(self, parts: tuple[str, ...], f: FloatArray, h: ComplexArray) -> None:
        self.parts = parts
        self.names = _names(parts)
        self.f = f
        self.h = h
        self.w = 1.0 / np.abs(h)
        self.t_scale = 1.0 / (2.0 * math.pi * float(f[-1]))

    def si(self, x: FloatArray) -> FloatArray:
        out = np.empty_like(x)
        out[0] = x[0]
        for i, n in enumerate(self.names[1:], start=1):
            out[i] = x[i] * self.t_scale if n.endswith("delay_s") else math.exp(x[i])
        return out

    def dsi(self, x: FloatArray) -> FloatArray:
        """Derivative of each SI parameter by its internal one."""
        out = np.ones_like(x)
        for i, n in enumerate(self.names[1:], start=1):
            out[i] = self.t_scale if n.endswith("delay_s") else math.exp(x[i])
        return out

    def shape(self, x: FloatArray) -> ComplexArray:
        p = dict(zip(self.names, self.si(x), strict=True))
        p["gain"] = 1.0
        return model_response("+".join(self.parts), p, self.f)

    def residual(self, x: FloatArray) -> FloatArray:
        r = (x[0] * self.shape(x) - self.h) * self.w
        return np.concatenate([r.real, r.imag])


def fit_response(response: FrequencyResponse, model: str) -> FitResult:
    """Fit ``model`` to a measured response by weighted complex least squares.

    Parameters
    ----------
    response : FrequencyResponse
        The data (for example from :func:`~vibstab.rig.read_response`).
    model : str
        Components joined by ``+`` (see the module docstring).

    Returns
    -------
    FitResult

    Notes
    -----
    Minimises ``sum |H_model(f_i) - H_i|^2 / |H_i|^2`` (relative complex error: for
    small errors the sum of squared log-magnitude and phase errors) with
    :func:`scipy.optimize.least_squares` over log corners, log dampings and the
    delay. The gain enters linearly and starts from its weighted linear
    least-squares value; a delay starts from the slope of the residual phase.
    Standard errors come from the Jacobian ``J`` at the optimum:
    ``cov = s^2 (J^T J)^-1``, ``s^2 = sum r^2 / (2 N - p)``, carried to SI units by
    the derivative of each parameter's transform.

    Examples
    --------
    >>> import numpy as np
    >>> from vibstab.rig import FrequencyResponse
    >>> f = np.geomspace(1.0, 1e4, 41)
    >>> h = 2.0 / (1 + 1j * f / 300.0)
    >>> fit = fit_response(FrequencyResponse(f, h), "lowpass")
    >>> round(fit["lowpass.corner_hz"].value, 6), round(fit["gain"].value, 6)
    (300.0, 2.0)
    """
    parts = parse_model(model)
    f = np.asarray(response.frequency_hz, dtype=float)
    h = np.asarray(response.values, dtype=complex)
    n_par = 1 + sum(len(COMPONENTS[c]) for c in parts)
    if 2 * f.size <= n_par:
        raise ParameterError("data", f"{f.size} points", f"more than {n_par // 2} points "
                             f"for {n_par} parameters")
    prob = _Problem(parts, f, h)
    x0 = np.array([1.0, *_initial(parts, f, h)])
    s0 = prob.shape(x0)
    w2 = prob.w**2
    x0[0] = float(np.sum(np.real(np.conj(s0) * h) * w2) / np.sum(np.abs(s0) ** 2 * w2))
    if "delay" in parts:
        k = next(i for i, n in enumerate(prob.names) if n.endswith("delay_s"))
        ph = np.unwrap(np.angle(h / (x0[0] * s0)))
        slope = float(np.polyfit(2.0 * math.pi * f, ph, 1)[0])
        x0[k] = max(0.0, -slope) / prob.t_scale
    lo = np.full(n_par, -np.inf)
    hi = np.full(n_par, np.inf)
    for i, n in enumerate(prob.names[1:], start=1):
        if n.endswith("corner_hz"):
            lo[i], hi[i] = math.log(f[0] / 1e3), math.log(f[-1] * 1e3)
        elif n.endswith("damping"):
            lo[i], hi[i] = math.log(1e-3), math.log(1e2)
        else:
            lo[i] = 0.0
    x0 = np.clip(x0, lo, hi)
    res = least_squares(prob.residual, x0, bounds=(lo, hi), method="trf", x_scale="jac",
                        xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=2000)
    dof = 2 * f.size - n_par
    s2 = 2.0 * float(res.cost) / dof
    jac = np.asarray(res.jac)
    cov_x = s2 * np.linalg.pinv(jac.T @ jac)
    d = prob.dsi(res.x)
    cov = cov_x * np.outer(d, d)
    vals = prob.si(res.x)
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    params = tuple(
        FitParameter(n, float(vv), float(e), _UNITS[n.split(".")[-1]])
        for n, vv, e in zip(prob.names, vals, se, strict=True)
    )
    return FitResult(
        model=model, parameters=params, residual_rms=math.sqrt(s2), dof=dof, n_points=f.size,
        covariance=np.asarray(cov), source=response.source, success=bool(res.success),
        frequency_hz=f, data=h,
    )


__all__ = ["COMPONENTS", "FitParameter", "FitResult", "fit_response", "model_response",
           "parse_model"]
