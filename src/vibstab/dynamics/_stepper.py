"""Exact one-step maps of the closed loop and a fast executor for them.

Every simulation here is a constant linear recurrence

    S[k+1] = M S[k] + E nu[k],   out[k] = Co S[k] + Do nu[k]

on a uniform grid of step ``dt`` (normalised time ``t' = omega_n t``), with the
primary force ``nu`` constant over each step (zero-order hold) and an optional
impulse at ``t' = 0``.

* Rational loops: ``S`` is the closed-loop state, ``M = exp(A_cl dt)`` (the exact
  discretisation; Van Loan's block exponential gives ``E``).
* Loops with a delay ``h = m dt``: the method of steps. ``S`` holds the state of the
  rational part and the last ``m`` steps of the fed-back signal ``y``, each step as
  its one-sided end values and slopes (a cubic Hermite dense output) and the weight
  of an impulse at its start (acceleration feedback without low-pass passes an
  impulse of force straight to ``y``: a neutral-type loop). Over a step the delayed
  input is that cubic, integrated exactly with a block exponential. Jumps of ``y``
  and of its slope happen only at multiples of ``h``, on the grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._types import FloatArray
from ._realise import Realisation
from ._spectrum import closed_loop_matrix

_HIST = 5
"""Numbers per history step: impulse weight, y and y' at the start, y and y' at the end."""


@dataclass(frozen=True)
class StepMap:
    """``S[k+1] = M S[k] + E [nu, iota]``, ``out[k] = Co S[k] + Do [nu, iota]``.

    ``out`` rows: displacement, velocity, acceleration, control force (normalised).
    """

    M: FloatArray
    E: FloatArray
    Co: FloatArray
    Do: FloatArray
    dt: float

    @property
    def size(self) -> int:
        """State dimension."""
        return int(self.M.shape[0])


def _input_integrals(A: FloatArray, B: FloatArray, dt: float, order: int) -> tuple[
    FloatArray, FloatArray
]:
    """``exp(A dt)`` and ``G_i = int_0^dt exp(A (dt - s)) B s^i ds``, ``i = 0..order``."""
    import scipy.linalg

    n = A.shape[0]
    q = order + 1
    big = np.zeros((n + q, n + q))
    big[:n, :n] = A
    big[:n, n] = B
    for i in range(q - 1):
        big[n + i, n + i + 1] = 1.0
    ex = scipy.linalg.expm(big * dt)
    phi = ex[:n, :n]
    G = ex[:n, n:] * np.array([math.factorial(i) for i in range(q)])
    return phi, G


def rational_map(r: Realisation, gain: float, dt: float) -> StepMap:
    """The exact discretisation of the closed loop without delay."""
    Acl = closed_loop_matrix(r, gain)
    den = 1.0 + gain * r.D
    Bcl = r.B / den
    phi, G = _input_integrals(Acl, Bcl, dt, 0)
    n = r.order
    E = np.zeros((n, 2))
    E[:, 0] = G[:, 0]
    # f = (nu - g C x) / (1 + g D): the force on the mass right after t_k
    fx = -gain * r.C / den
    Co = np.zeros((4, n))
    Do = np.zeros((4, 2))
    Co[0, 0] = Co[1, 1] = 1.0
    Co[2, 0], Co[2, 1] = -1.0, -2.0 * r.zeta
    Co[2] += fx
    Do[2, 0] = 1.0 / den
    Co[3] = -fx
    Do[3, 0] = 1.0 - 1.0 / den
    # the impulse enters before the step: x+ = x + B_cl iota
    M = phi
    E[:, 1] = phi @ Bcl
    Co_imp = Co @ Bcl
    Do[:, 1] = Co_imp
    return StepMap(M=M, E=E, Co=Co, Do=Do, dt=dt)


def delay_map(r: Realisation, gain: float, m: int) -> StepMap:
    """The method-of-steps map for a loop with delay ``h = m dt``."""
    n = r.order
    dt = r.h / m
    phi, G = _input_integrals(r.A, r.B, dt, 3)
    d = n + _HIST * m
    # apply one step to every unit vector of (S, nu, iota)
    cols = d + 2
    basis = np.eye(cols)
    x = basis[:n]
    H = basis[n:d].reshape(m, _HIST, cols)
    nu, iota = basis[d], basis[d + 1]
    w_o, a, ad, b, bd = H[0]
    imp = iota - gain * w_o
    xp = x + np.outer(r.B, imp)
    c2 = (3.0 * (b - a) / dt - 2.0 * ad - bd) / dt
    c3 = (2.0 * (a - b) / dt + ad + bd) / dt**2
    q = -gain * np.stack([a, ad, c2, c3])
    q[0] += nu
    y_s = r.C @ xp + r.D * q[0]
    yd_s = r.C @ (r.A @ xp + np.outer(r.B, q[0])) + r.D * q[1]
    x_next = phi @ xp + G @ q
    powers = dt ** np.arange(4)
    f_end = powers @ q
    fd_end = q[1] + 2.0 * q[2] * dt + 3.0 * q[3] * dt**2
    y_e = r.C @ x_next + r.D * f_end
    yd_e = r.C @ (r.A @ x_next + np.outer(r.B, f_end)) + r.D * fd_end
    new = np.stack([r.D * imp, y_s, yd_s, y_e, yd_e])
    nxt = np.concatenate([x_next, H[1:].reshape(-1, cols), new])
    out = np.stack([xp[0], xp[1], -xp[0] - 2.0 * r.zeta * xp[1] + q[0], nu - q[0]])
    return StepMap(M=nxt[:, :d], E=nxt[:, d:], Co=out[:, :d], Do=out[:, d:], dt=dt)


def run(
    sm: StepMap, steps: int, every: int, nu: FloatArray | None, iota: float,
    s0: FloatArray,
) -> FloatArray:
    """Outputs at steps ``0, every, 2 every, ...`` below ``steps``: shape (4, count).

    ``nu`` is the held primary force per step (None: zero). Long runs of maps up
    to 2,000 states go in chunks with precomputed powers of ``M`` (a handful of
    matrix products per chunk); others step by step with a sparse ``M``.
    """
    count = (steps - 1) // every + 1
    out = np.empty((4, count))
    with np.errstate(over="ignore", invalid="ignore"):
        forcing0 = np.array([0.0 if nu is None else nu[0], iota])
        out[:, 0] = sm.Co @ s0 + sm.Do @ forcing0
        s = sm.M @ s0 + sm.E @ forcing0
        if steps > 1:
            # chunks cost about (4 L + 6 d) d^2 to set up: worth it for long runs
            if sm.size <= 2000 and steps > 20 * sm.size:
                _run_chunks(sm, steps, every, nu, s, out)
            else:
                _run_sparse(sm, steps, every, nu, s, out)
    return out


def _run_sparse(sm: StepMap, steps: int, every: int, nu: FloatArray | None,
                s: FloatArray, out: FloatArray) -> None:
    import scipy.sparse

    M = scipy.sparse.csr_matrix(sm.M)
    e = sm.E[:, 0]
    dn = sm.Do[:, 0]
    for k in range(1, steps):
        f = 0.0 if nu is None else float(nu[k])
        if k % every == 0:
            out[:, k // every] = sm.Co @ s + dn * f
        s = M @ s + e * f


def _run_chunks(sm: StepMap, steps: int, every: int, nu: FloatArray | None,
                s: FloatArray, out: FloatArray) -> None:
    d = sm.size
    L = every * max(1, math.ceil((256 if d <= 200 else 64) / every))
    # R[j] = Co M^j (j = 0..L-1); K[j] = M^j e (j = 0..L-1)
    R = np.empty((L, 4, d))
    K = np.empty((L, d))
    R[0] = sm.Co
    K[0] = sm.E[:, 0]
    for j in range(1, L):
        R[j] = R[j - 1] @ sm.M
        K[j] = sm.M @ K[j - 1]
    ML = np.linalg.matrix_power(sm.M, L)
    sel = np.arange(0, L, every)
    J = sel.size
    Rsel = np.ascontiguousarray(R[sel].reshape(J * 4, d))
    T = np.einsum("od,jd->jo", sm.Co, K)  # output kernel: Co M^j e
    # Toeplitz: O[j] gets T[j-1-i] nu[i] for i < j, plus Do nu[j]
    Tm = np.zeros((J, 4, L))
    for row, jj in enumerate(sel):
        j = int(jj)
        if j > 0:
            Tm[row, :, :j] = T[j - 1::-1].T
        Tm[row, :, j] += sm.Do[:, 0]
    Tflat = Tm.reshape(J * 4, L)
    Kstate = K[::-1].T  # state forcing over a chunk: sum_i M^(L-1-i) e nu[i]
    k0 = 1
    # the first chunk starts at step 1, which need not be a multiple of every:
    # run single steps until aligned
    while k0 < steps and k0 % every != 0:
        f = 0.0 if nu is None else float(nu[k0])
        s = sm.M @ s + sm.E[:, 0] * f
        k0 += 1
    while k0 < steps:
        n_here = min(L, steps - k0)
        chunk = np.zeros(L)
        if nu is not None:
            chunk[:n_here] = nu[k0:k0 + n_here]
        o = (Rsel @ s + Tflat @ chunk).reshape(J, 4)
        rows = sel < n_here
        idx = (k0 + sel[rows]) // every
        out[:, idx] = o[rows].T
        s = ML @ s + Kstate @ chunk
        k0 += L
