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
from typing import TYPE_CHECKING, Any

import numpy as np

from .._results import SKIP, DictResult
from .._types import ArrayLike, ComplexArray, FloatArray
from ..errors import ParameterError
from .csvfile import FrequencyResponse

if TYPE_CHECKING:
    from matplotlib.figure import Figure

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

    Parameters
    ----------
    model : str
        Components joined by ``+``, each one of ``highpass``, ``lowpass``,
        ``highpass2``, ``lowpass2``, ``delay`` (at most one) or the alias
        ``bandpass`` (``highpass+lowpass``); case and spaces are ignored.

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
            raise ParameterError("model", model, "components joined by '+', each one of "
                                 + ", ".join([*COMPONENTS, *ALIASES]))
    if parts.count("delay") > 1:
        raise ParameterError("model", model, "at most one delay")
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
class FitResult(DictResult):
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
    warnings : tuple of str
        Every reason not to trust the fit (ill-determined parameters, a poor or
        systematic residual, phase steps above pi between samples); empty if none.
    starts : int
        How many starting points were tried (the lowest residual is kept).
    """

    model: str
    parameters: tuple[FitParameter, ...] = field(metadata=SKIP)  # by name, in _json_extra
    residual_rms: float
    dof: int
    n_points: int
    covariance: FloatArray = field(repr=False, metadata=SKIP)
    source: str = field(default="", metadata=SKIP)  # written after the model
    success: bool = True
    frequency_hz: FloatArray = field(
        default_factory=lambda: np.zeros(0), repr=False, metadata=SKIP)
    data: ComplexArray = field(
        default_factory=lambda: np.zeros(0, complex), repr=False, metadata=SKIP)
    warnings: tuple[str, ...] = ()
    starts: int = 1

    def values(self) -> dict[str, float]:
        """Parameter values by name."""
        return {p.name: p.value for p in self.parameters}

    def __getitem__(self, name: str) -> FitParameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(name)

    def response(self, frequency_hz: ArrayLike) -> ComplexArray:
        """The fitted model at frequencies in Hz.

        Parameters
        ----------
        frequency_hz : array_like of float
            Frequencies in Hz (> 0); any shape, not limited to the fitted band.
        """
        return model_response(self.model, self.values(), frequency_hz)

    def residuals(self) -> ComplexArray:
        """Relative complex residual ``H_model / H_data - 1`` at the data frequencies."""
        return np.asarray(self.response(self.frequency_hz) / self.data - 1.0)

    def plot(self) -> Figure:
        """Data against fit and the residuals (:func:`vibstab.rig.plots.fit_figure`)."""
        from .plots import fit_figure

        return fit_figure(self)

    def chain_toml(self) -> str:
        """The fitted shape as rig-file ``[[chain]]`` entries (the gain is left out)."""
        v = self.values()
        out = [f"# fitted to {self.source or 'data'} with --model {self.model}; "
               f"gain {v['gain']:.6g} belongs to the feedback gain"]
        out.extend(f"# WARNING: {w}" for w in self.warnings)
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

    def _json_extra(self) -> list[tuple[str, Any, str | None]]:
        """The source after the model, then the parameters by name (value, stderr, unit)."""
        by_name = {p.name: {"value": p.value, "stderr": p.stderr, "unit": p.unit}
                   for p in self.parameters}
        return [("source", self.source, "model"), ("parameters", by_name, "source")]


MAX_ABS_DB = 300.0
"""Largest ``|20 log10 |H||`` accepted: beyond it the data are a unit or file error."""
ILL_DETERMINED = "ill-determined"
SYSTEMATIC_RATIO = 2.0
"""Residual rms over the point-to-point scatter of the residuals above which a misfit is
called systematic (white residuals give 1, with a spread of about ``1/sqrt(N)``)."""
CORRELATED = 0.999
"""Correlation of two estimates beyond which only their combination is determined."""
LARGE_RESIDUAL = 0.1
"""Relative rms residual (about 0.9 dB and 6 degrees) above which a fit is called poor."""


def _check_data(f: FloatArray, h: ComplexArray, source: str) -> None:
    """Refuse data no model can be fitted to: non-finite, zero or absurd magnitudes."""
    if not (np.all(np.isfinite(f)) and f[0] > 0.0 and np.all(np.diff(f) > 0.0)):
        raise ParameterError("frequency_hz", source, "strictly increasing finite numbers > 0")
    if not np.all(np.isfinite(h)):
        raise ParameterError("response", source, "finite complex values")
    mag = np.abs(h)
    if np.any(mag == 0.0) or not np.all(np.isfinite(mag)):
        raise ParameterError("response", source, "nonzero finite magnitudes")
    db = 20.0 * np.log10(mag)
    lo, hi = float(np.min(db)), float(np.max(db))
    if hi > MAX_ABS_DB or lo < -MAX_ABS_DB:
        raise ParameterError(
            "response magnitude", f"{lo:.4g} to {hi:.4g} dB",
            f"within +/-{MAX_ABS_DB:g} dB",
            f"{source}: a device response this large or small is a unit or file error "
            "(check the magnitude_db column, or rescale the data)")


def _initial(parts: tuple[str, ...], f: FloatArray, h: ComplexArray) -> list[float]:
    """Initial internal parameters (gain left for the linear step; delays 0)."""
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
    """Internal parameters: log corners, log dampings, delay times 2 pi f_max.

    The data are divided by their geometric-mean magnitude ``scale`` (the gain is
    multiplied back), so the weights ``1/|H|`` stay well scaled at any level.
    """

    def __init__(self, parts: tuple[str, ...], f: FloatArray, h: ComplexArray) -> None:
        self.parts = parts
        self.names = _names(parts)
        self.f = f
        self.scale = float(np.exp(np.mean(np.log(np.abs(h)))))
        self.h = h / self.scale
        self.w = 1.0 / np.abs(self.h)
        self.t_scale = 1.0 / (2.0 * math.pi * float(f[-1]))
        self.k_delay = next((i for i, n in enumerate(self.names) if n.endswith("delay_s")),
                            None)

    def si(self, x: FloatArray) -> FloatArray:
        out = np.empty_like(x)
        out[0] = x[0] * self.scale
        for i, n in enumerate(self.names[1:], start=1):
            out[i] = x[i] * self.t_scale if n.endswith("delay_s") else math.exp(x[i])
        return out

    def dsi(self, x: FloatArray) -> FloatArray:
        """Derivative of each SI parameter by its internal one."""
        out = np.ones_like(x)
        out[0] = self.scale
        for i, n in enumerate(self.names[1:], start=1):
            out[i] = self.t_scale if n.endswith("delay_s") else math.exp(x[i])
        return out

    def shape(self, x: FloatArray) -> ComplexArray:
        p = dict(zip(self.names, self.si(x), strict=True))
        p["gain"] = 1.0
        return model_response("+".join(self.parts), p, self.f)

    def linear_gain(self, shape: ComplexArray) -> float:
        """The real gain minimising the weighted residual for a given shape."""
        w2 = self.w**2
        den = float(np.sum(np.abs(shape) ** 2 * w2))
        return float(np.sum(np.real(np.conj(shape) * self.h) * w2) / den) if den > 0 else 1.0

    def complex_residual(self, x: FloatArray) -> ComplexArray:
        """``(H_model - H) / |H|``: the relative complex residual."""
        return np.asarray((x[0] * self.shape(x) - self.h) * self.w)

    def residual(self, x: FloatArray) -> FloatArray:
        r = self.complex_residual(x)
        return np.concatenate([r.real, r.imag])


def _progressive_delay(omega: FloatArray, phase: FloatArray) -> float:
    """Delay from a phase unwrapped with a running prediction, from the low end up.

    Each step unwraps the next sample about the phase predicted by the straight
    line fitted so far (least squares with an intercept), so a step between
    samples larger than pi is resolved wherever the line has been pinned down by
    denser samples below. Returns ``-slope`` (seconds, not clipped).
    """
    n = omega.size
    u = np.empty(n)
    u[0] = phase[0]
    s_x = s_y = s_xx = s_xy = 0.0
    slope = 0.0
    for i in range(n):
        if i > 0:
            pred = u[i - 1] + slope * (omega[i] - omega[i - 1])
            u[i] = pred + (phase[i] - pred + math.pi) % (2.0 * math.pi) - math.pi
        x, y = float(omega[i]), float(u[i])
        s_x += x
        s_y += y
        s_xx += x * x
        s_xy += x * y
        m = i + 1
        det = m * s_xx - s_x * s_x
        if m >= 2 and det > 1e-12 * m * s_xx:
            slope = (m * s_xy - s_x * s_y) / det
    return -slope


def _delay_starts(prob: _Problem, x0: FloatArray) -> list[float]:
    """Starting delays (seconds): progressive unwrap, plain unwrap and a matched scan.

    The scan maximises ``|sum Re(conj(S) H e^{j w T}) / |H|^2|`` over a grid of ``T``
    (the profile of the weighted residual over the best real gain with the initial
    shape ``S`` fixed); on a log-spaced grid its aliases are not periodic, so its
    highest peaks are candidates that no unwrapping can hide.
    """
    omega = 2.0 * math.pi * prob.f
    s0 = prob.shape(x0)
    phase = np.angle(prob.h * np.conj(s0))
    t_prog = _progressive_delay(omega, phase)
    t_plain = -float(np.polyfit(omega, np.unwrap(phase), 1)[0])
    f_max = float(prob.f[-1])
    step = 1.0 / (8.0 * f_max)
    t_hi = min(max(4.0 * t_prog, 4.0 * t_plain, 32.0 / f_max), 2500.0 / f_max)
    grid = np.arange(0.0, t_hi + step, step)
    c = np.conj(s0) * prob.h * prob.w**2
    score = np.abs(np.real(np.exp(1j * np.outer(grid, omega)) @ c))
    peaks = [i for i in range(grid.size)
             if (i == 0 or score[i] >= score[i - 1])
             and (i == grid.size - 1 or score[i] >= score[i + 1])]
    peaks.sort(key=lambda i: -score[i])
    cands = [t_prog, t_plain] + [float(grid[i]) for i in peaks[:3]]
    out: list[float] = []
    for t in cands:
        t = max(0.0, t)
        if all(abs(t - o) > 0.05 * step for o in out):
            out.append(t)
    return out


def _bounds(prob: _Problem) -> tuple[FloatArray, FloatArray]:
    n_par = len(prob.names)
    lo = np.full(n_par, -np.inf)
    hi = np.full(n_par, np.inf)
    f = prob.f
    for i, n in enumerate(prob.names[1:], start=1):
        if n.endswith("corner_hz"):
            lo[i], hi[i] = math.log(f[0] / 1e3), math.log(f[-1] * 1e3)
        elif n.endswith("damping"):
            lo[i], hi[i] = math.log(1e-3), math.log(1e2)
        else:
            lo[i] = 0.0
    return lo, hi


def _solve(prob: _Problem) -> tuple[Any, int]:
    """Least squares from each start; the lowest residual wins. Returns (result, starts)."""
    from scipy.optimize import least_squares

    lo, hi = _bounds(prob)
    x0 = np.array([1.0, *_initial(prob.parts, prob.f, prob.h)])
    starts = [x0]
    if prob.k_delay is not None:
        starts = []
        for t in _delay_starts(prob, x0):
            x = x0.copy()
            x[prob.k_delay] = t / prob.t_scale
            starts.append(x)
    best: Any = None
    # several starts: a short exploratory run from each (the work bound), then the best
    # is polished to full tolerance
    tol, nfev = (1e-6, 15 * len(lo)) if len(starts) > 1 else (1e-12, 2000)
    for x in starts:
        x = np.clip(x, lo, hi)
        x[0] = prob.linear_gain(prob.shape(x))
        res = least_squares(prob.residual, x, bounds=(lo, hi), method="trf", x_scale="jac",
                            xtol=tol, ftol=tol, gtol=tol, max_nfev=nfev)
        if best is None or res.cost < best.cost:
            best = res
    if len(starts) > 1:   # polish the best start
        best = least_squares(prob.residual, best.x, bounds=(lo, hi), method="trf",
                             x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=2000)
    return best, len(starts)


def _covariance(jac: FloatArray, s2: float) -> tuple[FloatArray, FloatArray]:
    """Covariance ``s^2 (J^T J)^-1`` and a mask of parameters the Jacobian cannot fix.

    The Jacobian's columns are scaled to unit norm; a singular value below ``1e-8``
    of the largest is a null direction, and a parameter with a weight above 1e-3 in
    one is undetermined (its standard error is infinite).
    """
    norms = np.linalg.norm(jac, axis=0)
    norms = np.where(norms > 0.0, norms, 1.0)
    js = jac / norms
    _, sv, vt = np.linalg.svd(js, full_matrices=False)
    keep = sv > 1e-8 * sv[0] if sv.size and sv[0] > 0 else np.zeros(sv.size, bool)
    inv = (vt[keep].T / sv[keep] ** 2) @ vt[keep]
    cov = s2 * inv / np.outer(norms, norms)
    null = vt[~keep]
    undetermined = (np.any(np.abs(null) > 1e-3, axis=0) if null.size
                    else np.zeros(jac.shape[1], bool))
    return np.asarray(cov), np.asarray(undetermined)


def _phase_steps(prob: _Problem, x: FloatArray) -> tuple[float, float] | None:
    """Where the fitted phase turns by more than pi between samples: (f from, max step).

    The model's phase is unwrapped on 16 log-spaced points between samples (the
    delay term exactly), so the step is that of the model, not of the noisy data.
    """
    f = prob.f
    sub = np.exp(np.linspace(0.0, 1.0, 17)[None, :] * np.log(f[1:] / f[:-1])[:, None])
    fine = np.concatenate([(f[:-1, None] * sub[:, :-1]).ravel(), f[-1:]])
    p = dict(zip(prob.names, prob.si(x), strict=True))
    p["gain"] = 1.0
    tau = 0.0
    if prob.k_delay is not None:
        tau = p[prob.names[prob.k_delay]]
        p[prob.names[prob.k_delay]] = 0.0
    ph = np.unwrap(np.angle(model_response("+".join(prob.parts), p, fine)))
    ph = ph - 2.0 * math.pi * fine * tau
    steps = np.abs(np.diff(ph[::16]))
    over = np.flatnonzero(steps > math.pi)
    if not over.size:
        return None
    return float(f[over[0]]), float(np.max(steps))


def _correlated(params: tuple[FitParameter, ...], cov: FloatArray) -> list[str]:
    """Pairs of parameters whose estimates are correlated beyond ``CORRELATED``."""
    d = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    out = []
    for i in range(len(params)):
        for j in range(i + 1, len(params)):
            if d[i] > 0.0 and d[j] > 0.0 and math.isfinite(d[i] * d[j]):
                rho = float(cov[i, j] / (d[i] * d[j]))
                if abs(rho) > CORRELATED:
                    out.append(f"{params[i].name} and {params[j].name} are {ILL_DETERMINED}: "
                               f"correlation {rho:.4f}, the data fix only a combination of "
                               "them (a simpler model may do)")
    return out


def _warnings(prob: _Problem, res: Any, params: tuple[FitParameter, ...], cov: FloatArray,
              undetermined: FloatArray, s: float, noise: float | None) -> list[str]:
    """Every reason not to trust the fit, in words."""
    out: list[str] = []
    if not res.success:
        out.append(f"the optimiser did not converge ({res.message})")
    lo, hi = _bounds(prob)
    span = np.where(np.isfinite(hi - lo), hi - lo, 1.0)
    for i, p in enumerate(params):
        at_lo = math.isfinite(lo[i]) and res.x[i] - lo[i] <= 1e-6 * span[i]
        at_hi = math.isfinite(hi[i]) and hi[i] - res.x[i] <= 1e-6 * span[i]
        if at_lo or at_hi:
            out.append(f"{p.name} = {p.value:.4g} is at its bound ("
                       f"{'lower' if at_lo else 'upper'}): the data do not determine it; "
                       "drop the component or measure where it acts")
        elif undetermined[i]:
            out.append(f"{p.name} is {ILL_DETERMINED}: the Jacobian is rank-deficient "
                       "(another parameter can trade against it), standard error infinite")
        elif p.stderr > abs(p.value):
            out.append(f"{p.name} is {ILL_DETERMINED}: standard error {p.stderr:.2g} exceeds "
                       f"its value {p.value:.4g}")
    out.extend(_correlated(params, cov))
    r = prob.complex_residual(res.x)
    # |r_i+1 - r_i|^2 of white residuals is 4 s^2 Exp(1): its median is 4 s^2 ln 2
    scatter = (math.sqrt(float(np.median(np.abs(np.diff(r)) ** 2)) / (4.0 * math.log(2.0)))
               if r.size > 2 else s)
    if s > LARGE_RESIDUAL:
        out.append(f"the residual is large (rms relative {s:.3g}, above {LARGE_RESIDUAL:g}): "
                   "the model does not describe the data, or the data hold outliers")
    if s > 1e-6 and r.size >= 8 and s > SYSTEMATIC_RATIO * scatter:
        out.append(f"the misfit is systematic: residual rms {s:.3g} is {s / scatter:.1f} times "
                   f"the point-to-point scatter of the residuals ({scatter:.2g}), which is "
                   "what noise alone would give; wrong model or a wrong minimum")
    if noise is not None:
        from scipy.stats import chi2

        dof = 2 * r.size - len(params)
        limit = math.sqrt(float(chi2.ppf(0.999, dof)) / dof) * noise
        if s > limit:
            out.append(f"the residual (rms relative {s:.3g}) is {s / noise:.1f} times the "
                       f"stated noise {noise:g}, more than noise explains (99.9 %: "
                       f"{limit:.3g})")
    steps = _phase_steps(prob, res.x)
    if steps is not None:
        out.append(f"the fitted phase turns by more than 180 degrees between samples from "
                   f"{steps[0]:.4g} Hz up (at most {math.degrees(steps[1]):.0f} degrees): "
                   "there the data alone cannot tell the phase (or a delay) from one a turn "
                   "away; the estimate rests on the denser samples below")
    return out


def fit_response(response: FrequencyResponse, model: str, *,
                 noise: float | None = None) -> FitResult:
    """Fit ``model`` to a measured response by weighted complex least squares.

    Parameters
    ----------
    response : FrequencyResponse
        The data (for example from :func:`~vibstab.rig.read_response`).
    model : str
        Components joined by ``+`` (see the module docstring).
    noise : float, optional
        The relative complex noise of the data per real component, if known
        (0.01: about 1 % in magnitude and 0.57 degrees in phase, rms); a residual
        beyond what it explains is then flagged.

    Returns
    -------
    FitResult
        With ``FitResult.warnings`` listing every reason not to trust it.

    Raises
    ------
    ParameterError
        For too few points, or degenerate data (non-finite, zero, or magnitudes
        beyond +/-300 dB).

    Notes
    -----
    Minimises ``sum |H_model(f_i) - H_i|^2 / |H_i|^2`` (relative complex error: for
    small errors the sum of squared log-magnitude and phase errors) with
    :func:`scipy.optimize.least_squares` over log corners, log dampings and the
    delay. The gain enters linearly and starts from its weighted linear
    least-squares value. A delay is started from several values, and the lowest
    residual kept: the slope of the phase unwrapped progressively from the low end
    (each sample about the line fitted below it, so steps larger than pi between
    the sparse high-frequency samples are resolved), the slope of the plainly
    unwrapped phase, and the three highest peaks of the matched scan
    ``|sum Re(conj(S) H e^{j w T})/|H|^2|`` over ``T``. Standard errors come from the
    Jacobian ``J`` at the optimum: ``cov = s^2 (J^T J)^-1``,
    ``s^2 = sum r^2 / (2 N - p)``, carried to SI units by the derivative of each
    parameter's transform; a null direction of ``J`` makes them infinite.

    Warnings are raised (in ``FitResult.warnings``, not as Python warnings)
    for: a parameter at its bound, a standard error above the value, a
    rank-deficient Jacobian or two estimates correlated beyond 0.999
    (ill-determined); a residual above 0.1 rms; a residual
    more than twice the point-to-point scatter of the residuals (white residuals
    give 1: a systematic misfit); a residual beyond the 99.9 % chi-square bound of
    a stated ``noise``; a fitted phase turning by more than pi between samples.

    References
    ----------
    .. [1] R. Pintelon, J. Schoukens, *System Identification: A Frequency Domain
       Approach*, 2nd ed., Wiley-IEEE Press, 2012, ch. 7 and 17 (weighted
       frequency-domain least squares, starting values, model validation).

    Examples
    --------
    >>> import numpy as np
    >>> from vibstab.rig import FrequencyResponse
    >>> f = np.geomspace(1.0, 1e4, 41)
    >>> h = 2.0 / (1 + 1j * f / 300.0)
    >>> fit = fit_response(FrequencyResponse(f, h), "lowpass")
    >>> round(fit["lowpass.corner_hz"].value, 6), round(fit["gain"].value, 6)
    (300.0, 2.0)
    >>> fit.warnings
    ()
    """
    parts = parse_model(model)
    f = np.asarray(response.frequency_hz, dtype=float)
    h = np.asarray(response.values, dtype=complex)
    n_par = 1 + sum(len(COMPONENTS[c]) for c in parts)
    if 2 * f.size <= n_par:
        raise ParameterError("data", f"{f.size} points", f"more than {n_par // 2} points "
                             f"for {n_par} parameters")
    if noise is not None and not (math.isfinite(noise) and noise > 0.0):
        raise ParameterError("noise", noise, "a finite number > 0")
    _check_data(f, h, response.source)
    prob = _Problem(parts, f, h)
    res, n_starts = _solve(prob)
    dof = 2 * f.size - n_par
    s2 = 2.0 * float(res.cost) / dof
    cov_x, undetermined = _covariance(np.asarray(res.jac), s2)
    d = prob.dsi(res.x)
    cov = cov_x * np.outer(d, d)
    vals = prob.si(res.x)
    se = np.where(undetermined, math.inf, np.sqrt(np.clip(np.diag(cov), 0.0, None)))
    params = tuple(
        FitParameter(n, float(vv), float(e), _UNITS[n.split(".")[-1]])
        for n, vv, e in zip(prob.names, vals, se, strict=True)
    )
    warns = _warnings(prob, res, params, cov, undetermined, math.sqrt(s2), noise)
    return FitResult(
        model=model, parameters=params, residual_rms=math.sqrt(s2), dof=dof, n_points=f.size,
        covariance=np.asarray(cov), source=response.source, success=bool(res.success),
        frequency_hz=f, data=h, warnings=tuple(warns), starts=n_starts,
    )


__all__ = ["COMPONENTS", "FitParameter", "FitResult", "fit_response", "model_response",
           "parse_model"]
