"""The Section 5 rig: one canonical model, each value given by the paper or assumed.

The paper's experiment (Section 5, Figs 7-9) states the plant and the charge
amplifier's cut-off frequencies but not the other corners of its loop. This module is
the one place where the rig is defined; the figures (:mod:`vibstab.paper.figures`,
Figs 8 and 9), the audit (:mod:`vibstab.paper.audit.section5`), the README and the
shipped rig files ``vibstab/data/section5_rig.toml`` and ``section5_rig_10hz.toml``
use it (the rig files differ only where they say so: a measured power amplifier).

Every value is a :class:`Value` with ``source`` ``"paper"`` or ``"assumed"`` and the
reason. :func:`sensitivity` computes how the max gains that Figs 8 and 9 rest on depend
on the two assumed corners.

Examples
--------
>>> from vibstab.paper import section5 as s5
>>> loop = s5.rig_loop("velocity", 1.0)
>>> [type(b).__name__ for b in loop.chain]
['HighPass', 'LeakyIntegrator', 'HighPass']
>>> from vibstab import stability_limits
>>> round(stability_limits(loop).max_gain_si)  # N s/m, Fig. 9a
1067
>>> s5.POWER_AMP_HIGHPASS_HZ.source
'assumed'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .._types import QUANTITIES, Quantity
from ..blocks import Block, HighPass, LeakyIntegrator
from ..limits import stability_limits
from ..loop import Loop
from ..plant import Plant

Source = Literal["paper", "assumed"]


@dataclass(frozen=True)
class Value:
    """One value of the rig model: ``value`` in ``unit``, its ``source`` and ``why``."""

    name: str
    value: float
    unit: str
    source: Source
    why: str

    def to_dict(self) -> dict[str, object]:
        """JSON-ready: ``name``, ``value``, ``unit``, ``source``, ``why``."""
        return {"name": self.name, "value": self.value, "unit": self.unit,
                "source": self.source, "why": self.why}


MASS_KG = Value("mass", 2.9, "kg", "paper",
                "Section 5: a 2.9 kg aluminium plate, rigid up to 1 kHz")
MOUNTS = Value("passive mounts", 2.0, "", "paper", "Section 5: two mounts beneath the plate")
MOUNT_STIFFNESS_N_PER_M = Value("stiffness of each mount", 2400.0, "N/m", "paper",
                                "Section 5: 2.4 kN/m each")
MOUNT_DAMPING_NS_PER_M = Value("damping of each mount", 18.0, "N s/m", "paper",
                               "Section 5: 18 N s/m each")
CUTOFFS_HZ: dict[str, Value] = {
    "fig8a": Value("charge amplifier cut-off, Fig. 8a", 0.2, "Hz", "paper", "Fig. 8 caption"),
    "fig8b": Value("charge amplifier cut-off, Fig. 8b", 1.0, "Hz", "paper", "Fig. 8 caption"),
    "fig8c": Value("charge amplifier cut-off, Fig. 8c", 10.0, "Hz", "paper", "Fig. 8 caption"),
    "fig8d": Value("charge amplifier cut-off, Fig. 8d", 1.0, "Hz", "paper", "Fig. 8 caption"),
    "fig9a": Value("charge amplifier cut-off, Fig. 9a", 1.0, "Hz", "paper", "Fig. 9 caption"),
    "fig9b": Value("charge amplifier cut-off, Fig. 9b", 10.0, "Hz", "paper", "Fig. 9 caption"),
}
"""The charge amplifier's cut-off (a first-order high-pass) of each simulated figure."""
INTEGRATOR_CORNER = Value(
    "leaky integrator corner (velocity: one, displacement: two)", 1.0, "x cut-off", "assumed",
    "the paper does not give it. A charge amplifier that integrates has one lower-frequency "
    "limit for its output, so the integrator's corner moves with the cut-off; this makes the "
    "velocity loop the two-filter case of Table 1 that the paper compares Figs 8b/c with "
    "(g_max/c_crit ~ alpha). sensitivity() shows fixed corners of 0.1 and 1 Hz too")
POWER_AMP_HIGHPASS_HZ = Value(
    "power amplifier high-pass corner", 0.3, "Hz", "assumed",
    "the paper fits first-order models to the power amplifiers but gives no corner. "
    "An AC-coupled amplifier is a first-order high-pass; 0.3 Hz is the corner of the model "
    "behind the shipped response power_amp.csv, so `vibstab analyse`'s example and the "
    "figures describe one rig. sensitivity() covers no high-pass and 0.1 to 2 Hz")
FIG8_GAIN = Value("gain of the Fig. 8 loci", 1.0, "normalised", "assumed",
                  "the paper does not say which gain Fig. 8 shows; at unit normalised gain "
                  "the locus crosses the negative real axis at -1/g_max")
FIG9_FRACTION = Value("gain of Fig. 9, fraction of the max gain", 0.999, "", "assumed",
                      "Section 5: 'the gain just before the system becomes unstable'")

MODEL: tuple[Value, ...] = (
    MASS_KG, MOUNTS, MOUNT_STIFFNESS_N_PER_M, MOUNT_DAMPING_NS_PER_M, *CUTOFFS_HZ.values(),
    INTEGRATOR_CORNER, POWER_AMP_HIGHPASS_HZ, FIG8_GAIN, FIG9_FRACTION,
)
"""Every value of the model, in the order a reader meets them."""


def plant() -> Plant:
    """The rig's plant: 2.9 kg on two mounts of 2.4 kN/m and 18 N s/m each (paper)."""
    n = MOUNTS.value
    return Plant.physical(MASS_KG.value, n * MOUNT_STIFFNESS_N_PER_M.value,
                          n * MOUNT_DAMPING_NS_PER_M.value)


def rig_loop(
    feedback: Quantity, cutoff_hz: float, *,
    power_amp_hz: float | None = POWER_AMP_HIGHPASS_HZ.value,
    integrator_hz: float | None = None,
) -> Loop:
    """The rig's loop from the accelerometer to the shakers.

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        Fed-back quantity: 0, 1 or 2 leaky integrators after the charge amplifier.
    cutoff_hz : float
        Charge amplifier cut-off (a first-order high-pass), Hz.
    power_amp_hz : float or None
        Power amplifier high-pass corner, Hz (assumed 0.3 Hz); None for none.
    integrator_hz : float or None
        Corner of each leaky integrator, Hz; None (the canonical assumption) for the
        charge amplifier's cut-off.

    Returns
    -------
    Loop
        Accelerometer, charge amplifier high-pass, the integrators, the power amplifier.
    """
    pl = plant()
    fn = pl.natural_frequency_hz
    corner = cutoff_hz if integrator_hz is None else integrator_hz
    chain: list[Block] = [HighPass.from_corner_hz(cutoff_hz, fn)]
    chain.extend(LeakyIntegrator(fn / corner) for _ in range(QUANTITIES.index(feedback)))
    if power_amp_hz is not None:
        chain.append(HighPass.from_corner_hz(power_amp_hz, fn))
    return Loop.from_sensor(pl, "acceleration", chain)


def loop_parameters(feedback: Quantity, cutoff_hz: float) -> dict[str, float]:
    """The canonical loop's values, naming only the blocks it contains (SI).

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        Fed-back quantity: 0, 1 or 2 leaky integrators after the charge amplifier.
    cutoff_hz : float
        Charge amplifier cut-off in Hz (0.2, 1 or 10 in Figs 8 and 9).
    """
    pl = plant()
    out = {"mass_kg": MASS_KG.value, "stiffness_n_per_m": pl.stiffness_n_per_m or 0.0,
           "damping_ns_per_m": pl.damping_ns_per_m or 0.0, "zeta": pl.zeta,
           "natural_frequency_hz": pl.natural_frequency_hz, "charge_amp_cutoff_hz": cutoff_hz}
    if feedback != "acceleration":
        out["integrator_corner_hz"] = cutoff_hz * INTEGRATOR_CORNER.value
    out["power_amp_highpass_hz"] = POWER_AMP_HIGHPASS_HZ.value
    return out


def assumptions(feedback: Quantity) -> tuple[str, ...]:
    """The assumed values that the loop of ``feedback`` contains, one line each.

    Parameters
    ----------
    feedback : {"acceleration", "velocity", "displacement"}
        Fed-back quantity: 0, 1 or 2 leaky integrators after the charge amplifier.
    """
    out = [f"power amplifier: first-order high-pass at {POWER_AMP_HIGHPASS_HZ.value:g} Hz"]
    if feedback != "acceleration":
        n = QUANTITIES.index(feedback)
        out.append(f"{n} leaky integrator(s), corner equal to the charge amplifier's cut-off")
    return tuple(out)


POWER_AMP_CORNERS_HZ: tuple[float | None, ...] = (None, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0)
"""Power-amplifier corners of :func:`sensitivity` (None: no high-pass)."""
INTEGRATOR_CHOICES: tuple[float | None, ...] = (None, 0.1, 1.0)
"""Integrator corners of :func:`sensitivity` (None: the cut-off, the canonical choice)."""
FIGURE_CASES: tuple[tuple[str, Quantity, float], ...] = (
    ("fig8a", "acceleration", 0.2), ("fig8b, fig9a", "velocity", 1.0),
    ("fig8c, fig9b", "velocity", 10.0), ("fig8d", "displacement", 1.0),
)
"""The figure, feedback and cut-off of each loop of Figs 8 and 9."""


@dataclass(frozen=True)
class SensitivityRow:
    """The max gain of one loop of Figs 8-9 at one pair of assumed corners."""

    figures: str
    feedback: Quantity
    cutoff_hz: float
    power_amp_hz: float | None
    integrator_hz: float | None
    """None: equal to the cut-off (canonical); for acceleration feedback always None."""
    max_gain: float | None
    max_gain_si: float | None
    si_unit: str
    gain_unit: str
    critical_frequency_hz: float | None

    def to_dict(self) -> dict[str, object]:
        """JSON-ready fields."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def sensitivity(
    power_amp_corners: tuple[float | None, ...] = POWER_AMP_CORNERS_HZ,
    integrator_choices: tuple[float | None, ...] = INTEGRATOR_CHOICES,
) -> list[SensitivityRow]:
    """Max gain of each loop of Figs 8 and 9 against the two assumed corners.

    The integrator choice does not apply to acceleration feedback (no integrator): its
    rows have ``integrator_hz = None`` once per power-amplifier corner.

    Parameters
    ----------
    power_amp_corners : tuple of float or None
        Power-amplifier high-pass corners in Hz (None: no high-pass); by default
        ``POWER_AMP_CORNERS_HZ``, none and 0.1 to 2 Hz.
    integrator_choices : tuple of float or None
        Leaky-integrator corners in Hz (None: the charge amplifier's cut-off, the
        canonical choice); by default ``INTEGRATOR_CHOICES``, the cut-off, 0.1 Hz
        and 1 Hz.

    Returns
    -------
    list of SensitivityRow
        Ordered by figure, power-amplifier corner, integrator choice.
    """
    rows = []
    for figs, fb, cut in FIGURE_CASES:
        for pa in power_amp_corners:
            for integ in (None,) if fb == "acceleration" else integrator_choices:
                loop = rig_loop(fb, cut, power_amp_hz=pa, integrator_hz=integ)
                lim = stability_limits(loop)
                rows.append(SensitivityRow(
                    figs, fb, cut, pa, integ, lim.max_gain, lim.max_gain_si, loop.si_unit or "",
                    loop.gain_unit, lim.critical_frequency_hz))
    return rows


__all__ = [
    "CUTOFFS_HZ", "FIG8_GAIN", "FIG9_FRACTION", "FIGURE_CASES", "INTEGRATOR_CORNER", "MODEL",
    "POWER_AMP_HIGHPASS_HZ", "SensitivityRow", "Value", "assumptions", "loop_parameters",
    "plant", "rig_loop", "sensitivity",
]
