"""Interop with python-control and scipy.signal (issue 8 item 7)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

import vibstab as vs
from vibstab.errors import ModelError, ParameterError
from vibstab.loop import pade_delay

control = pytest.importorskip("control")

W = np.geomspace(0.01, 100.0, 41)


def _eval(tf: object, w: np.ndarray) -> np.ndarray:
    return np.asarray(tf(1j * w))  # type: ignore[operator]


def test_delay_loop_needs_a_pade_order() -> None:
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0, delay=0.1)
    with pytest.raises(ModelError, match="pade_order"):
        loop.to_control()
    with pytest.raises(ModelError, match="pade_order"):
        loop.to_lti()
    for bad in (0, 21, 2.5, True):
        with pytest.raises(ParameterError, match="pade_order"):
            loop.to_control(pade_order=bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("order", [1, 4, 8])
def test_pade_matches_python_control(order: int) -> None:
    loop = vs.make_loop("acceleration", 0.02, highpass=1, alpha=5.0, lowpass=[30.0],
                        delay=0.05)
    T = 2.0 * math.pi * loop.tau
    num, den = pade_delay(T, order)
    ref_num, ref_den = control.pade(T, order)
    np.testing.assert_allclose(num, ref_num, rtol=1e-13)
    np.testing.assert_allclose(den, ref_den, rtol=1e-13)
    rational = vs.Loop(loop.plant, loop.feedback, loop.chain[:-1]).to_control()
    ref = rational * control.tf(ref_num, ref_den)
    ours = loop.to_control(pade_order=order)
    np.testing.assert_allclose(_eval(ours, W), _eval(ref, W), rtol=1e-10)
    # and the approximant tends to the exact delayed loop at low frequency
    low = W[W * T < 0.01]
    np.testing.assert_allclose(_eval(ours, low), loop.l0(low), rtol=1e-5)


def test_to_lti_is_the_loop() -> None:
    loop = vs.make_loop("velocity", 0.05, highpass=2, alpha=10.0, lowpass=[50.0])
    _, h = loop.to_lti().freqresp(W)
    np.testing.assert_allclose(h, loop.l0(W), rtol=1e-10)
    # the delayed loop's approximant agrees with python-control's
    d = vs.make_loop("displacement", 0.1, lowpass=[5.0], delay=0.02)
    _, hd = d.to_lti(pade_order=6).freqresp(W)
    np.testing.assert_allclose(hd, _eval(d.to_control(pade_order=6), W), rtol=1e-10)
    assert isinstance(d.to_lti(pade_order=2), signal.TransferFunction)


def test_pade_limits_agree_with_the_delay_engine() -> None:
    # the Pade loop's exact rational limit converges to the delay engine's limit
    loop = vs.make_loop("velocity", 0.05, highpass=1, alpha=10.0, delay=0.05)
    exact = vs.stability_limits(loop).max_gain
    tf = loop.to_control(pade_order=10)
    gm, _, _, _, _, _ = control.stability_margins(tf)
    assert exact is not None and gm == pytest.approx(exact, rel=1e-6)


def test_measured_loop_has_no_transfer_function() -> None:
    from vibstab.rig import Measured

    m = Measured(np.geomspace(0.1, 10.0, 11), np.ones(11, complex))
    loop = vs.Loop(vs.Plant(zeta=0.05), "velocity", (m,))
    with pytest.raises(ModelError, match="measured"):
        loop.to_control()
