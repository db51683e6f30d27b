"""The paper's release scenario: the nonlinear simulation against the FE response.

The simulation (``simulate``) of the assumed-modes model against the FE modal
superposition of the same release (MODEL.md §5): dominant frequency, amplitude, and
phase after the run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexarm._typing import FloatArray
from flexarm.description import ArmDescription
from flexarm.exceptions import ParameterError
from flexarm.fe.arm import arm_fe_model
from flexarm.fe.response import (
    SineFit,
    fe_response,
    fit_sines,
    paper_initial_displacement,
)
from flexarm.study.validation._checks import (
    check_arm,
    check_kinematics,
    check_modes,
    check_shafts,
)

__all__ = [
    "RESPONSE_OUTPUTS",
    "FEReference",
    "ResponseComparison",
    "compare_with_reference",
    "fe_reference",
    "response_comparison",
]

#: Outputs compared in the release scenario, FE name -> label.
RESPONSE_OUTPUTS = ("Tip displacement [m]", "Tip deflection [m]")

# Defaults of the comparison, shared by response_comparison and fe_reference.
_SAMPLE_RATE = 400.0  # output samples per second [Hz]
_N_ELEMENTS = 32  # FE elements per link
_N_SINES = 3  # sinusoids of the fits
_TIP_DEFLECTION = 0.01  # initial y_1(l_1) [m], the paper's


@dataclass(frozen=True, kw_only=True, eq=False)
class ResponseComparison:
    """The paper's release scenario: simulation vs FE modal superposition.

    Attributes
    ----------
    shafts : str
        ``"free"`` or ``"held"``.
    modes : int
        Assumed modes per link of the simulated model.
    tip_deflection : float
        Initial ``y_1(l_1)`` [m].
    output : str
        The compared signal (an FE output name, e.g. ``"Tip displacement [m]"``).
    kinematics : str
        Kinematics of the simulated model (``"small-slope"``, MODEL.md §3, or
        ``"consistent"``, second order in the slopes; see docs/dynamics.md).
    t : ndarray, shape (n_t,)
        Times [s].
    simulated, reference : ndarray, shape (n_t,)
        The signal from ``simulate`` and from the FE model.
    simulated_fit, reference_fit : SineFit
        Sum-of-sines fits of both signals.
    reference_dominant : float
        Dominant FE frequency of the signal [rad/s] (largest modal participation).
    basis : str
        Mode basis of the simulated model (``ArmModel.basis``).
    """

    shafts: str
    modes: int
    tip_deflection: float
    output: str
    t: FloatArray
    simulated: FloatArray
    reference: FloatArray
    simulated_fit: SineFit
    reference_fit: SineFit
    reference_dominant: float
    kinematics: str = "small-slope"
    basis: str = "paper"

    @property
    def duration(self) -> float:
        """Length of the run [s]."""
        return float(self.t[-1])

    @property
    def frequency_error(self) -> float:
        """Dominant simulated frequency over the FE one, minus 1 [-]."""
        return self.simulated_fit.dominant_frequency / self.reference_dominant - 1.0

    @property
    def amplitude_error(self) -> float:
        """Peak ``|y|`` of the simulation over that of the FE, minus 1 [-]."""
        return float(
            np.max(np.abs(self.simulated)) / np.max(np.abs(self.reference)) - 1.0
        )

    @property
    def phase_difference(self) -> float:
        """Phase of the dominant component, simulated minus FE, at the end [rad]."""
        end = self.duration
        return math.remainder(
            self.simulated_fit.phase_at(end) - self.reference_fit.phase_at(end),
            2 * math.pi,
        )

    @property
    def rms_difference(self) -> float:
        """RMS of the difference over the peak of the FE signal [-]."""
        diff = self.simulated - self.reference
        return float(np.sqrt(np.mean(diff**2)) / np.max(np.abs(self.reference)))


def _simulated_output(sol: Any, output: str) -> FloatArray:
    if output == "Tip deflection [m]":
        return np.asarray(sol.tip_deflection, dtype=float)
    if output == "Tip displacement [m]":
        # inertial, from the undeformed stretched pose, normal to it
        ref = sol.model.tip_position(np.zeros(sol.model.n_q))
        tip = np.asarray(sol.tip_position, dtype=float)
        return np.asarray(tip[1] - ref[1], dtype=float)
    if output.startswith("Relative angle beta_"):
        i = int(output.split("beta_")[1].split(" ")[0]) - 1
        return np.asarray(sol.relative_angles[i], dtype=float)
    names = [*RESPONSE_OUTPUTS, "Relative angle beta_2 [rad]"]
    raise ParameterError(f"`output` must be one of {names}; got {output!r}")


def response_comparison(
    arm: ArmDescription,
    modes: int,
    *,
    shafts: str = "held",
    duration: float = 5.0,
    sample_rate: float = _SAMPLE_RATE,
    output: str = RESPONSE_OUTPUTS[0],
    n_elements: int = _N_ELEMENTS,
    n_sines: int = _N_SINES,
    tip_deflection: float = _TIP_DEFLECTION,
    kinematics: str = "small-slope",
    basis: str = "paper",
) -> ResponseComparison:
    """Simulate the paper's release scenario and compare it with the FE response.

    Both start from link 1 bent statically by a tip force to ``y_1(l_1) = 0.01 m``
    (FE: the exact static cubic; assumed modes: ``K_1^-1 phi_1(l_1) F``), link 2
    straight with ``beta_2 = 0``, at rest, in the stretched pose, undamped.

    Parameters
    ----------
    arm : ArmDescription
        The arm.
    modes : int
        Assumed modes per link of the simulated model.
    shafts : {"held", "free"}, optional
        Shafts held by the actuators or free, for both models.
    duration : float, optional
        Length of the run [s].
    sample_rate : float, optional
        Output samples per second [Hz].
    output : str, optional
        ``"Tip displacement [m]"`` (inertial, normal to the stretched arm),
        ``"Tip deflection [m]"`` (``y_n(l_n)``) or ``"Relative angle beta_2 [rad]"``.
    n_elements : int, optional
        FE elements per link.
    n_sines : int, optional
        Sinusoids in the fits.
    tip_deflection : float, optional
        Initial ``y_1(l_1)`` [m]; the paper's 0.01 m by default. The FE response is
        linear; a smaller value shows how much of a difference is the simulation's
        nonlinearity (it shrinks as the amplitude squared).
    kinematics : str, optional
        Kinematics of the assumed-modes model: ``"small-slope"`` (MODEL.md §3) or
        ``"consistent"`` (exact frame rotation and foreshortening; it removes the
        free-shaft frequency shift that the small-slope kinematics give at 0.01 m).
    basis : str, optional
        Mode basis of the assumed-modes model (``assemble_model``'s, built for
        ``shafts``; ``"auto"`` per drive, docs/modal.md §9); default MODEL.md's.

    Returns
    -------
    ResponseComparison
    """
    arm = check_arm(arm)
    case = check_shafts(shafts)
    m = check_modes("modes", modes)
    kind = check_kinematics(kinematics)
    reference = fe_reference(
        arm,
        shafts=case,
        duration=duration,
        sample_rate=sample_rate,
        output=output,
        n_elements=n_elements,
        n_sines=n_sines,
        tip_deflection=tip_deflection,
    )
    return compare_with_reference(reference, arm, m, kinematics=kind, basis=basis)


@dataclass(frozen=True, kw_only=True, eq=False)
class FEReference:
    """The FE side of a release comparison: one signal and its fit.

    It depends on the arm, the shaft case, the times, the output, the mesh and the
    initial tip deflection, not on the assumed-modes model compared with it: one
    serves every mode count and kinematics (:func:`compare_with_reference`).

    Attributes
    ----------
    shafts : str
        ``"free"`` or ``"held"``.
    tip_deflection : float
        Initial ``y_1(l_1)`` [m].
    output : str
        The FE output name.
    t : ndarray, shape (n_t,)
        Times [s].
    signal : ndarray, shape (n_t,)
        The output of the FE model.
    fit : SineFit
        Its sum-of-sines fit (``n_sines`` sinusoids).
    dominant : float
        Dominant FE frequency of the output [rad/s] (largest modal participation).
    n_sines : int
        Sinusoids of the fits.
    """

    shafts: str
    tip_deflection: float
    output: str
    t: FloatArray
    signal: FloatArray
    fit: SineFit
    dominant: float
    n_sines: int


def fe_reference(
    arm: ArmDescription,
    *,
    shafts: str,
    duration: float,
    sample_rate: float = _SAMPLE_RATE,
    output: str = RESPONSE_OUTPUTS[0],
    n_elements: int = _N_ELEMENTS,
    n_sines: int = _N_SINES,
    tip_deflection: float = _TIP_DEFLECTION,
) -> FEReference:
    """The FE response of the release and its fit (arguments of
    :func:`response_comparison`)."""
    case = check_shafts(shafts)
    T = float(duration)
    if not 0.0 < T < math.inf:
        raise ParameterError(f"`duration` must be positive and finite [s]; got {T:g}")
    rate = float(sample_rate)
    if not 0.0 < rate < math.inf:
        raise ParameterError(f"`sample_rate` must be positive [Hz]; got {rate:g}")
    t = np.linspace(0.0, T, round(T * rate) + 1)

    fe_model = arm_fe_model(arm, shafts=case, n_elements=n_elements)
    z0 = paper_initial_displacement(fe_model, tip_deflection)
    fe = fe_response(fe_model, t, z0)
    signal = fe[output] if output in fe.outputs else None
    if signal is None:
        raise ParameterError(
            f"`output` must be one of {sorted(fe.outputs)}; got {output!r}"
        )
    return FEReference(
        shafts=case,
        tip_deflection=float(tip_deflection),
        output=output,
        t=t,
        signal=signal,
        fit=fit_sines(t, signal, n_sines),
        dominant=fe.dominant_frequency(output),
        n_sines=n_sines,
    )


def compare_with_reference(
    reference: FEReference,
    arm: ArmDescription,
    modes: int,
    *,
    kinematics: str = "small-slope",
    basis: str = "paper",
) -> ResponseComparison:
    """Simulate the release of ``arm`` with ``modes`` modes per link and compare it
    with an FE reference of the same arm (:func:`fe_reference`); ``basis`` as in
    :func:`response_comparison`."""
    from flexarm.dynamics.assemble import assemble_model
    from flexarm.simulation.run import simulate
    from flexarm.simulation.scenarios import static_tip_deflection_state

    ref = reference
    t = ref.t
    model = assemble_model(
        arm.with_modes(modes),
        damping="none",
        kinematics=kinematics,
        basis=basis,
        shafts=ref.shafts,
    )
    q0, qd0 = static_tip_deflection_state(model, link=0, deflection=ref.tip_deflection)
    sol = simulate(
        model,
        float(t[-1]),
        q0=q0,
        qd0=qd0,
        shafts=ref.shafts,
        t_eval=t,
        scenario="paper",
    )
    simulated = _simulated_output(sol, ref.output)
    return ResponseComparison(
        shafts=ref.shafts,
        modes=modes,
        tip_deflection=ref.tip_deflection,
        output=ref.output,
        t=t,
        simulated=simulated,
        reference=ref.signal,
        simulated_fit=fit_sines(t, simulated, ref.n_sines),
        reference_fit=ref.fit,
        reference_dominant=ref.dominant,
        kinematics=model.kinematics,
        basis=model.basis,
    )
