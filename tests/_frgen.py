"""A small frequency-response generator for the tests, written apart from vibstab.

Nothing here imports vibstab: the devices are closed forms in ``s = j 2 pi f`` (Hz,
SI), sampled on log grids at a chosen density, with seeded noise in magnitude
(percent, rms) and phase (degrees, rms). Tests use it to give the measured path and
the fits data that the project's own synthetic module (``vibstab.rig.synthetic``)
did not make.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

Response = Callable[[np.ndarray], np.ndarray]


def log_grid(f_lo: float, f_hi: float, per_decade: float) -> np.ndarray:
    """``per_decade`` log-spaced points per decade from ``f_lo`` to ``f_hi`` (both kept)."""
    n = max(2, round(per_decade * math.log10(f_hi / f_lo)) + 1)
    return np.exp(np.linspace(math.log(f_lo), math.log(f_hi), n))


def lowpass(corner_hz: float) -> Response:
    """``wc / (s + wc)``."""
    wc = 2 * math.pi * corner_hz
    return lambda f: wc / (2j * math.pi * f + wc)


def highpass(corner_hz: float) -> Response:
    """``s / (s + wc)``."""
    wc = 2 * math.pi * corner_hz
    return lambda f: (2j * math.pi * f) / (2j * math.pi * f + wc)


def lowpass2(corner_hz: float, damping: float) -> Response:
    """``wc^2 / (s^2 + 2 d wc s + wc^2)``."""
    wc = 2 * math.pi * corner_hz

    def h(f: np.ndarray) -> np.ndarray:
        s = 2j * math.pi * f
        return wc**2 / (s * s + 2 * damping * wc * s + wc**2)

    return h


def delay(seconds: float) -> Response:
    """``exp(-s T)``."""
    return lambda f: np.exp(-2j * math.pi * f * seconds)


def leaky_integrator(corner_hz: float) -> Response:
    """``1 / (s + wc)``: ``1/s`` above the corner, ``1/wc`` below it."""
    wc = 2 * math.pi * corner_hz
    return lambda f: 1.0 / (2j * math.pi * f + wc)


def product(*parts: Response, gain: float = 1.0) -> Response:
    """The series connection of ``parts`` times ``gain``."""

    def h(f: np.ndarray) -> np.ndarray:
        out = np.full(np.shape(f), gain, dtype=complex)
        for p in parts:
            out = out * p(f)
        return out

    return h


@dataclass(frozen=True)
class Plant:
    """``m x'' + c x' + k x = F`` with a fed-back quantity."""

    mass: float
    stiffness: float
    damping: float

    def sensed(self, quantity: str) -> Response:
        """Receptance times ``s^n``: displacement (0), velocity (1), acceleration (2)."""
        n = {"displacement": 0, "velocity": 1, "acceleration": 2}[quantity]

        def h(f: np.ndarray) -> np.ndarray:
            s = 2j * math.pi * f
            return s**n / (self.mass * s * s + self.damping * s + self.stiffness)

        return h

    @property
    def natural_frequency_hz(self) -> float:
        """``sqrt(k/m) / 2 pi``."""
        return math.sqrt(self.stiffness / self.mass) / (2 * math.pi)


SECTION5 = Plant(2.9, 4800.0, 36.0)
"""The paper's Section 5 rig: 2.9 kg on two mounts of 2.4 kN/m and 18 N s/m."""


def sample(
    h: Response,
    f_lo: float,
    f_hi: float,
    per_decade: float,
    *,
    magnitude_pct: float = 0.0,
    phase_deg: float = 0.0,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies and ``h`` with noise ``|H| (1 + e_m) exp(j (arg H + e_p))``.

    ``e_m`` and ``e_p`` are normal with the given rms (percent; degrees), from
    ``numpy.random.default_rng(seed)``.
    """
    f = log_grid(f_lo, f_hi, per_decade)
    rng = np.random.default_rng(seed)
    em = magnitude_pct / 100.0 * rng.standard_normal(f.size)
    ep = np.radians(phase_deg) * rng.standard_normal(f.size)
    return f, h(f) * (1.0 + em) * np.exp(1j * ep)


def sample_complex(
    h: Response, f: Sequence[float] | np.ndarray, sigma: float, seed: int
) -> np.ndarray:
    """``h(f) (1 + sigma (n1 + j n2))``, ``n`` standard normal from ``default_rng(seed)``."""
    f = np.asarray(f, dtype=float)
    rng = np.random.default_rng(seed)
    return h(f) * (1.0 + sigma * (rng.standard_normal(f.size)
                                  + 1j * rng.standard_normal(f.size)))


DENSITIES = (5, 10, 20, 40, 80)
"""Points per decade the tests sample at."""
