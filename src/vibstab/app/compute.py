"""What the page shows, computed by the library, in a worker process with a deadline.

:func:`analyse` gathers, for one loop at one gain, the exact limits
(:func:`vibstab.stability_limits`), the margins (:func:`vibstab.margins`), the
Nyquist response (:func:`vibstab.nyquist_response`) and the closed-loop mobility
(:meth:`vibstab.Loop.closed_loop_mobility`) on the library's frequency grid
(:func:`vibstab.grids.frequency_grid`), the closed-loop poles, the root locus and the
impulse response (:func:`vibstab.closed_loop_poles`, :func:`vibstab.root_locus`,
:func:`vibstab.simulate`). Nothing is computed here that the library
does not compute.

:class:`Worker` runs it in a separate process and kills that process when the deadline
passes (the page then says "cannot assess in time"), so a slow computation never
holds up the server. This module imports neither Dash nor Plotly.
"""

from __future__ import annotations

import functools
import math
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any

import numpy as np

from .._types import ComplexArray, FloatArray
from ..dynamics import (
    ClosedLoopPoles,
    RootLocus,
    Simulation,
    closed_loop_poles,
    root_locus,
    simulate,
)
from ..errors import VibstabError
from ..grids import frequency_grid
from ..limits import StabilityLimits, stability_limits
from ..loop import Loop
from ..margins import Margins, margins
from ..nyquist import NyquistResponse, nyquist_response
from .state import GainKind

DEFAULT_TIMEOUT_S = 10.0
"""Default time bound of one computation, in seconds."""
STARTUP_TIMEOUT_S = 60.0
"""How long the worker process may take to start (import the library)."""
LOCUS_GAINS = 48
"""Gains of the root locus, log-spaced from 1e-3 to 3 times the max gain."""
GRID_POINTS = 300
"""Base points of the frequency grids (the library adds clusters at resonances)."""


class CannotAssessInTime(RuntimeError):
    """The computation did not finish before its deadline."""


class ComputationError(RuntimeError):
    """The library refused the loop or failed; the message says why."""


@dataclass(frozen=True)
class Analysis:
    """Everything the page shows for one loop at one gain.

    Attributes
    ----------
    loop : Loop
        The loop.
    limits : StabilityLimits
        Its exact limits.
    gain : float
        The normalised gain shown.
    reference_gain : float
        The gain that ``gain_fraction = 1`` means: the exact max gain, or 1 when the
        loop is stable for all gains.
    margins : Margins
        Margins at ``gain``.
    nyquist : NyquistResponse
        The locus of ``L0`` and the encirclements of ``-1/g``, on a grid of the loop
        alone (resolving its crossings), so that a gain change moves only ``-1/g``.
    frequency : numpy.ndarray
        Normalised frequencies ``Omega`` of the mobility: the library's grid at
        ``gain``, which also resolves the closed-loop peaks.
    mobility : numpy.ndarray
        The closed-loop mobility at ``gain`` (Eq. 1) at ``frequency``.
    plant_mobility : numpy.ndarray
        The uncontrolled plant's mobility (Eq. 2) at the same frequencies.
    seconds : float
        Time the computation took in the worker.
    """

    loop: Loop
    limits: StabilityLimits
    gain: float
    reference_gain: float
    margins: Margins
    nyquist: NyquistResponse
    frequency: FloatArray
    mobility: ComplexArray
    plant_mobility: ComplexArray
    seconds: float

    @property
    def gain_fraction(self) -> float:
        """``gain / reference_gain``."""
        return self.gain / self.reference_gain


@functools.lru_cache(maxsize=64)
def _limits(loop: Loop) -> StabilityLimits:
    return stability_limits(loop)


@functools.lru_cache(maxsize=64)
def _locus_grid(loop: Loop) -> FloatArray:
    return frequency_grid(loop, (), n=GRID_POINTS, limits=_limits(loop))


@functools.lru_cache(maxsize=64)
def _root_locus(loop: Loop) -> RootLocus:
    lim = _limits(loop)
    ref = reference_gain(lim)
    top = 3.0 if lim.max_gain is not None else 1e3
    return root_locus(loop, ref * np.geomspace(1e-3, top, LOCUS_GAINS), limits=lim)


@dataclass(frozen=True)
class Dynamics:
    """The closed-loop dynamics the page shows for one loop at one gain.

    Attributes
    ----------
    loop : Loop
        The loop.
    limits : StabilityLimits
        Its exact limits (for the critical pair).
    gain : float
        The normalised gain.
    poles : ClosedLoopPoles or None
        The closed-loop poles at ``gain`` (:func:`vibstab.closed_loop_poles`).
    locus : RootLocus or None
        The root locus over :data:`LOCUS_GAINS` gains (:func:`vibstab.root_locus`).
    simulation : Simulation or None
        The impulse response at ``gain`` (:func:`vibstab.simulate`).
    note : str
        Why a result is missing (the library's message), or "".
    seconds : float
        Time the computation took in the worker.
    """

    loop: Loop
    limits: StabilityLimits
    gain: float
    poles: ClosedLoopPoles | None
    locus: RootLocus | None
    simulation: Simulation | None
    note: str
    seconds: float


def dynamics(loop: Loop, gain: float) -> Dynamics:
    """Poles, root locus and impulse response at ``gain``; None with the reason if one fails.

    Examples
    --------
    >>> from vibstab import make_loop
    >>> d = dynamics(make_loop("velocity", 0.05, highpass=2, alpha=10.0), 5.0)
    >>> d.poles.stable, d.poles.certified, d.note
    (True, True, '')
    """
    t0 = time.perf_counter()
    lim = _limits(loop)
    notes: list[str] = []
    poles: ClosedLoopPoles | None = None
    locus: RootLocus | None = None
    sim: Simulation | None = None
    try:
        poles = closed_loop_poles(loop, gain, limits=lim)
    except VibstabError as exc:
        notes.append(f"poles: {exc}")
    try:
        locus = _root_locus(loop)
    except VibstabError as exc:
        notes.append(f"root locus: {exc}")
    try:
        sim = simulate(loop, gain)
    except VibstabError as exc:
        notes.append(f"time response: {exc}")
    return Dynamics(loop, lim, gain, poles, locus, sim, "; ".join(notes),
                    time.perf_counter() - t0)


def reference_gain(limits: StabilityLimits) -> float:
    """The gain of ``gain_fraction = 1``: the exact max gain, or 1 if there is none."""
    g = limits.max_gain
    return g if g is not None and math.isfinite(g) and g > 0.0 else 1.0


def analyse(loop: Loop, gain_kind: GainKind, gain_value: float) -> Analysis:
    """Compute what the page shows for ``loop`` at the gain the user set.

    Parameters
    ----------
    loop : Loop
        The loop.
    gain_kind : {"gain_fraction", "gain", "gain_si"}
        How ``gain_value`` sets the gain: a fraction of the exact max gain (of 1 when
        the loop is stable for all gains), a normalised gain, or a gain in SI units.
    gain_value : float
        The value, > 0.

    Examples
    --------
    >>> from vibstab import make_loop
    >>> a = analyse(make_loop("velocity", 0.05, highpass=2, alpha=10.0), "gain_fraction", 0.5)
    >>> round(a.gain / a.limits.max_gain, 12), a.margins.stable, a.nyquist.encirclements
    (0.5, True, 0)
    """
    t0 = time.perf_counter()
    lim = _limits(loop)
    ref = reference_gain(lim)
    if gain_kind == "gain_fraction":
        gain = gain_value * ref
    elif gain_kind == "gain_si":
        gain = loop.gain_from_si(gain_value)
    else:
        gain = gain_value
    W = frequency_grid(loop, (gain,), n=GRID_POINTS, limits=lim)
    return Analysis(
        loop=loop,
        limits=lim,
        gain=gain,
        reference_gain=ref,
        margins=margins(loop, gain, lim),
        nyquist=nyquist_response(loop, gain, _locus_grid(loop), limits=lim),
        frequency=W,
        mobility=loop.closed_loop_mobility(W, gain),
        plant_mobility=loop.plant.mobility(W),
        seconds=time.perf_counter() - t0,
    )


class Worker:
    """A worker process that runs one computation at a time, each with a deadline.

    Parameters
    ----------
    timeout_s : float
        Seconds a computation may take (waiting for another one included); past it
        the worker process is killed, :class:`CannotAssessInTime` is raised and the
        next call starts a fresh process (its start-up, about a second, is not
        counted).

    Examples
    --------
    >>> w = Worker(timeout_s=0.5)
    >>> w.run(time.sleep, 10)
    Traceback (most recent call last):
    ...
    vibstab.app.compute.CannotAssessInTime: cannot assess in time (0.5 s)
    >>> w.run(sum, [1, 2, 3])
    6
    >>> w.close()
    """

    def __init__(self, timeout_s: float = DEFAULT_TIMEOUT_S) -> None:
        if not (math.isfinite(timeout_s) and timeout_s > 0.0):
            raise ValueError(f"timeout_s must be a finite number > 0 (got {timeout_s!r})")
        self.timeout_s = timeout_s
        self._lock = threading.Lock()
        self._proc: subprocess.Popen[bytes] | None = None
        self._conn: Any = None

    def start(self) -> None:
        """Start the worker process now (otherwise the first call does)."""
        with self._lock:
            self._ensure()

    def _ensure(self) -> None:
        if self._proc is not None and self._proc.poll() is None:
            return
        self._kill()
        mine, theirs = socket.socketpair()
        with mine, theirs:
            fd = theirs.fileno()
            proc = subprocess.Popen(
                [sys.executable, "-m", "vibstab.app._worker", str(fd)], pass_fds=(fd,),
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
            self._proc, self._conn = proc, Connection(mine.detach())
        if not self._conn.poll(STARTUP_TIMEOUT_S) or self._conn.recv()[0] != "ready":
            self._kill()
            raise ComputationError("the worker process did not start")

    def _kill(self) -> None:
        if self._proc is not None:
            self._proc.kill()
            self._proc.wait(10.0)
        if self._conn is not None:
            self._conn.close()
        self._proc = self._conn = None

    def run(self, fn: Callable[..., Any], *args: Any) -> Any:
        """Run ``fn(*args)`` in the worker; its result, or an exception.

        Raises
        ------
        CannotAssessInTime
            The deadline passed.
        ComputationError
            ``fn`` raised; the message is its message.
        """
        deadline = time.monotonic() + self.timeout_s
        if not self._lock.acquire(timeout=self.timeout_s):
            raise CannotAssessInTime(f"cannot assess in time ({self.timeout_s:g} s): busy")
        try:
            self._ensure()
            deadline = max(deadline, time.monotonic() + 0.5 * self.timeout_s)
            self._conn.send((fn, args))
            if not self._conn.poll(max(0.0, deadline - time.monotonic())):
                self._kill()
                raise CannotAssessInTime(f"cannot assess in time ({self.timeout_s:g} s)")
            status, value = self._conn.recv()
        except (EOFError, OSError) as exc:
            self._kill()
            raise ComputationError(f"the worker process stopped ({exc})") from None
        finally:
            self._lock.release()
        if status == "error":
            raise ComputationError(value)
        return value

    def close(self) -> None:
        """Stop the worker process."""
        with self._lock:
            self._kill()


__all__ = ["DEFAULT_TIMEOUT_S", "Analysis", "CannotAssessInTime", "ComputationError", "Dynamics",
           "Worker", "analyse", "dynamics", "reference_gain"]
