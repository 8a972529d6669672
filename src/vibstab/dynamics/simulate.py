"""Time response of the closed loop: impulse, step, initial displacement, noise."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, TypeAlias

import numpy as np

from .. import _validate as v
from .._types import FloatArray
from ..errors import ParameterError
from ..loop import Loop
from . import _spectrum as sp
from ._realise import realise
from ._stepper import delay_map, rational_map, run

if TYPE_CHECKING:
    from matplotlib.figure import Figure

InputKind: TypeAlias = Literal["impulse", "step", "initial", "noise"]
INPUT_KINDS: tuple[InputKind, ...] = ("impulse", "step", "initial", "noise")
MAX_SAMPLES = 10_000_000
"""The most output samples (and the most ten-fold that many integration steps)."""

MAX_WORK = 6e9
"""Work bound of one simulation, in :func:`work_units` (about a minute on one core)."""


def work_units(steps: int, size: int) -> float:
    """Estimated work of ``steps`` steps of a ``size``-state map (about 1e-8 s each).

    Mirrors the executor's choice (:func:`vibstab.dynamics._stepper.run`): in chunks
    of precomputed powers (about ``8 size + size^2 / 64`` per step, plus the set-up)
    for long runs of maps up to 2,000 states, else step by step (Python's overhead
    and a sparse product).
    """
    if size <= 2000 and steps > 20 * size:
        return steps * (8.0 * size + size * size / 64.0) + 262.0 * size**2
    return steps * (400.0 + 10.0 * size)




@dataclass(frozen=True, eq=False)
class Simulation:
    """A simulated time response of the closed loop.

    Attributes
    ----------
    gain : float
        Normalised gain.
    input : {"impulse", "step", "initial", "noise"}
        What excites the loop: an impulse or a step of primary force on the mass, a
        release from an initial displacement (instruments at rest), or held
        band-limited white noise force.
    time : ndarray
        Time in natural periods, ``t / T_n`` (``T_n = 2 pi / omega_n``).
    displacement, velocity, acceleration, control_force : ndarray
        Non-dimensional: ``x / x_0`` with ``x_0 = F_0 / k``, its derivatives in
        ``t' = omega_n t``, and the control force over ``F_0``, where ``F_0`` is the
        force unit of the input (step and noise: the force; impulse: ``I omega_n``;
        initial: ``k`` times the displacement). For a non-dimensional loop the
        arrays are scaled by ``amplitude``; for a physical loop they are per unit
        input and :meth:`si` applies the amplitude in SI.
    amplitude : float
        Size of the input: normalised, or in SI for a physical loop (N s, N, m, or N
        rms).
    step : float
        Integration step in natural periods (the samples are every ``stride`` steps).
    stride : int
        Integration steps per output sample.
    method : str
        ``"exact discretisation"`` or ``"method of steps"``.
    band : float or None
        For noise, the nominal band ``Omega`` of the held noise (``pi / hold``).
    seed : int or None
        The noise seed.
    loop : Loop
        The loop simulated.
    """

    gain: float
    input: InputKind
    time: FloatArray
    displacement: FloatArray
    velocity: FloatArray
    acceleration: FloatArray
    control_force: FloatArray
    amplitude: float
    step: float
    stride: int
    method: str
    band: float | None
    seed: int | None
    loop: Loop = field(repr=False)

    def _scale(self) -> tuple[float, float]:
        """``(F_0 in N, x_0 in m)`` of a physical loop."""
        pl = self.loop.plant
        k = pl._require_physical()[1]
        if self.input == "impulse":
            f0 = self.amplitude * pl.omega_n
        elif self.input == "initial":
            f0 = self.amplitude * k
        else:
            f0 = self.amplitude
        return f0, f0 / k

    @property
    def time_s(self) -> FloatArray:
        """Time in seconds; needs a physical plant."""
        return np.asarray(self.time / self.loop.plant.natural_frequency_hz)

    def si(self) -> dict[str, FloatArray]:
        """Displacement (m), velocity (m/s), acceleration (m/s^2), control force (N)."""
        f0, x0 = self._scale()
        wn = self.loop.plant.omega_n
        return {
            "displacement": self.displacement * x0,
            "velocity": self.velocity * x0 * wn,
            "acceleration": self.acceleration * x0 * wn**2,
            "control_force": self.control_force * f0,
        }

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``vibstab simulate --json`` (SI arrays for a physical loop)."""
        out: dict[str, Any] = {"gain": self.gain, "input": self.input}
        if self.loop.plant.is_physical:
            out["gain_si"] = self.loop.gain_to_si(self.gain)
            out["time_s"] = _list(self.time_s)
            arrays = self.si()
        else:
            out["time"] = _list(self.time)
            arrays = {"displacement": self.displacement, "velocity": self.velocity,
                      "acceleration": self.acceleration, "control_force": self.control_force}
        for key, arr in arrays.items():
            out[key] = _list(arr)
        out["method"] = self.method
        return out

    def plot(self, fig: Figure | None = None) -> Figure:
        """Displacement, velocity, acceleration and control force against time.

        Parameters
        ----------
        fig : matplotlib.figure.Figure, optional
            The figure to fill with four panels (a new one if None).
        """
        from ._plots import time_response

        return time_response(self, fig=fig)


def _list(a: FloatArray) -> list[float | None]:
    return [float(x) if math.isfinite(x) else None for x in a.tolist()]


def view_frequency(loop: Loop, gain: float) -> float:
    """The fastest oscillation in view: max ``Im p`` of the poles with ``Re p > -1``.

    Modes that decay faster than ``exp(-2 pi)`` per natural period are out of view.
    For a loop of neutral type, the chain of roots beyond ``Im p = 2.5 pi / h`` is
    left out: it is the signature of the jumps that recur every delay, which the
    grid holds exactly. At least 1 (the plant's own frequency).
    """
    p, _, radius = sp.roots(loop, gain)
    keep = p[(p.imag > 0) & (p.real > -1.0) & (p.imag < 1e5)]
    if radius is not None:
        keep = keep[np.abs(keep) <= radius]
    r = realise(loop)
    if sp.neutral_abscissa(r, gain) is not None:
        keep = keep[keep.imag <= 2.5 * math.pi / r.h]
    return float(max(1.0, float(keep.imag.max()) if keep.size else 1.0))


def simulate(
    loop: Loop,
    gain: float,
    *,
    input: InputKind = "impulse",
    duration: float | None = None,
    duration_s: float | None = None,
    amplitude: float = 1.0,
    samples_per_period: float = 50.0,
    seed: int | None = 0,
    band: float | None = None,
) -> Simulation:
    """Simulate the closed loop at normalised gain ``gain``.

    Parameters
    ----------
    loop : Loop
        An analytic loop (rational blocks and delays).
    gain : float
        Normalised gain, finite and > 0.
    input : {"impulse", "step", "initial", "noise"}
        The excitation (see :class:`Simulation`).
    duration : float, optional
        Length in natural periods (default 50); the last sample is at or just past it.
    duration_s : float, optional
        The length in seconds instead (physical loops).
    amplitude : float
        Input size, normalised or in SI for a physical loop (N s, N, m, N rms).
    samples_per_period : float
        Samples per period of the fastest lightly damped mode (at least 50
        recommended; the default).
    seed : int or None
        Seed of the noise generator.
    band : float, optional
        For noise, its band as a normalised frequency ``Omega``; the noise is held
        over ``pi / band`` (default: five times the fastest mode in view).

    Returns
    -------
    Simulation

    Raises
    ------
    ParameterError
        If ``gain`` is not finite and > 0, ``input`` is unknown, or the run would
        need more than :data:`~vibstab.dynamics.MAX_SAMPLES` samples.

    Notes
    -----
    Normalised equations: ``x'' + 2 zeta x' + x = f_p - f_c`` in ``t' = omega_n t``,
    ``f_c(t') = g y(t' - 2 pi tau)`` with ``y`` the output of the chain (``L0 = y /
    (-f_c)`` at unit gain). Rational loops use the exact discretisation of the
    closed-loop state space, ``x[k+1] = exp(A_cl dt) x[k] + int exp(A_cl s) ds B
    f_p[k]`` (matrix exponential, Van Loan's block form). With a delay, the method
    of steps with the delay a whole number of steps: each step integrates the
    rational part exactly for a cubic Hermite dense output of the delayed signal
    (error ``O(dt^4)``), keeping jumps (neutral type: acceleration feedback without
    low-pass) on the grid.

    Examples
    --------
    Ideal velocity feedback at ``g/c_crit = 0.1``: the impulse response decays as
    ``exp(-(zeta + g) t')``.

    >>> import math, vibstab as vs
    >>> sim = vs.simulate(vs.make_loop("velocity", 0.05), 0.1, duration=2.0)
    >>> t = sim.time[-1] * 2 * math.pi
    >>> wd = math.sqrt(1 - 0.15**2)
    >>> exact = math.exp(-0.15 * t) * math.sin(wd * t) / wd
    >>> bool(abs(sim.displacement[-1] - exact) < 1e-12)
    True
    """
    g = v.positive("gain", gain)
    kind = v.choice("input", input, INPUT_KINDS)
    amp = v.positive("amplitude", amplitude)
    spp = v.positive("samples_per_period", samples_per_period)
    periods = _duration(loop, duration, duration_s)
    r = realise(loop)
    w_view = view_frequency(loop, g)
    dt_target = 1.0 / (spp * w_view)  # natural periods
    tau = loop.tau
    if tau == 0.0:
        m, stride, dt = 0, 1, dt_target
    else:
        m = max(1, math.ceil(tau / dt_target - 1e-9))
        dt = tau / m
        stride = max(1, math.floor(dt_target / dt + 1e-9))
    count = math.ceil(periods / (dt * stride) - 1e-9) + 1  # the last sample >= duration
    steps = (count - 1) * stride + 1
    if count > MAX_SAMPLES or steps > 10 * MAX_SAMPLES:
        raise ParameterError(
            "duration", periods, f"a length that needs at most {MAX_SAMPLES:.0e} samples",
            f"it needs {count:.3g} samples of {dt * stride:.3g} periods"
            + (f" and {steps:.3g} steps of the delay equation" if steps > count else ""),
        )
    size = r.order + 5 * m
    if work_units(steps, size) > MAX_WORK:
        raise ParameterError(
            "duration", periods, "a shorter run (or fewer samples_per_period)",
            f"{steps:.3g} steps of a {size}-state delay map (the delay, {tau:g} periods, "
            f"is {m} steps of {dt:.3g}) is too much work",
        )
    dtn = 2.0 * math.pi * dt  # in t'
    sm = rational_map(r, g, dtn) if m == 0 else delay_map(r, g, m)
    s0 = np.zeros(sm.size)
    nu: FloatArray | None = None
    iota = 0.0
    band_used: float | None = None
    if kind == "impulse":
        iota = 1.0
    elif kind == "initial":
        s0[0] = 1.0
    elif kind == "step":
        nu = np.ones(steps)
    else:
        band_used = 5.0 * w_view if band is None else v.positive("band", band)
        hold = max(1, round(math.pi / (band_used * dtn)))
        band_used = math.pi / (hold * dtn)
        rng = np.random.default_rng(seed)
        nu = np.repeat(rng.standard_normal(math.ceil(steps / hold)), hold)[:steps]
    out = run(sm, steps, stride, nu, iota, s0)
    if not loop.plant.is_physical:
        out = out * amp  # physical loops keep x / x_0 here; si() applies the amplitude
    return Simulation(
        gain=g, input=kind, time=np.arange(count, dtype=float) * (dt * stride),
        displacement=out[0],
        velocity=out[1], acceleration=out[2], control_force=out[3], amplitude=amp, step=dt,
        stride=stride, method="exact discretisation" if m == 0 else "method of steps",
        band=band_used, seed=seed if kind == "noise" else None, loop=loop,
    )


def _duration(loop: Loop, duration: float | None, duration_s: float | None) -> float:
    if duration is not None and duration_s is not None:
        raise ParameterError("duration, duration_s", (duration, duration_s), "one of them")
    if duration_s is not None:
        return v.positive("duration_s", duration_s) * loop.plant.natural_frequency_hz
    return 50.0 if duration is None else v.positive("duration", duration)
