"""The forward models of a fit: parameter values -> predicted data (cached per value).

* :class:`FrequencyModel` — the whole-arm natural frequencies of
  :func:`flexarm.analysis.whole_arm.whole_arm_modes` (held or free shafts,
  undamped) or of :func:`flexarm.analysis.linearization.linearize` (servo: the
  closed loop's ``|lambda| / 2 pi``), matched by mode number: mode ``k`` is the
  k-th lowest frequency once the arm's *structural* zero modes (the mechanism modes
  of free shafts, MODEL.md §5) are left out. A fitted coupling that reaches
  ``sigma = 0`` under held shafts turns its link's lowest mode into a zero one:
  that mode then predicts 0 Hz, continuously, rather than shifting the numbering.
* :class:`ResponseModel` — a simulated response (:func:`flexarm.simulation.simulate`)
  sampled at the measured times, from the paper's released static deflection
  (MODEL.md §5) or a given initial state.

Both cache the arm, its link modes and its assembled model by parameter value, so a
fit (finite differences, profiles) builds each point once.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.analysis.linearization import linearize
from flexarm.analysis.whole_arm import whole_arm_modes
from flexarm.description import ArmDescription
from flexarm.dynamics.assemble import DampingSpec, assemble_model
from flexarm.dynamics.model import ArmModel
from flexarm.exceptions import ParameterError
from flexarm.identify.measurements import FrequencyMeasurement, ResponseMeasurement
from flexarm.identify.parameters import FitParameter, apply_values
from flexarm.modal.analysis import modal_analysis
from flexarm.modal.shapes import LinkModes

__all__ = ["FrequencyModel", "ResponseModel", "not_identifiable_by_physics"]


def not_identifiable_by_physics(
    parameter: FitParameter, arm: ArmDescription, shafts: str
) -> str | None:
    """Why ``parameter`` cannot be identified under ``shafts`` at all, or None.

    MODEL.md §5: with free massless shafts (``J_r = 0``) a coupling spring carries
    no torque, so the converged frequencies and responses do not depend on
    ``sigma``; what a truncated modal model shows is a convergence artefact.
    """
    if parameter.kind != "stiffness" or shafts != "free" or parameter.key is None:
        return None
    if all(arm.joints[i].rotor_inertia == 0.0 for i in parameter.key.indices):
        return (
            "not identifiable: with free massless shafts (rotor inertia 0) the "
            "coupling spring carries no torque, so the converged frequencies and "
            "responses do not depend on sigma (MODEL.md §5); a truncated modal model "
            "shows a sigma dependence that is a convergence artefact, not data. "
            "Measure with the shafts held or servoed."
        )
    return None


class _Cache:
    """Arms, link modes and models by parameter value."""

    def __init__(
        self,
        arm: ArmDescription,
        parameters: Sequence[FitParameter],
        damping: DampingSpec,
    ) -> None:
        self.arm = arm
        self.parameters = tuple(parameters)
        self.damping = damping
        self._arms: dict[tuple[float, ...], ArmDescription] = {}
        self._modes: dict[tuple[float, ...], tuple[LinkModes, ...]] = {}
        self._models: dict[tuple[float, ...], ArmModel] = {}
        self.evaluations = 0

    def model(
        self, values: Sequence[float], damping: DampingSpec | None = None
    ) -> ArmModel:
        """The assembled model at ``values`` (the damping: the fitted or the given)."""
        key = tuple(float(v) for v in values)
        if key in self._models:
            return self._models[key]
        arm_key = tuple(
            v for v, p in zip(key, self.parameters, strict=True) if p.kind != "damping"
        )
        base = self.damping if damping is None else damping
        arm, spec = apply_values(self.arm, self.parameters, key, base)
        if arm_key not in self._modes:
            self._arms[arm_key] = arm
            self._modes[arm_key] = modal_analysis(arm)
        model = assemble_model(self._arms[arm_key], self._modes[arm_key], damping=spec)
        self._models[key] = model
        self.evaluations += 1
        return model


class FrequencyModel:
    """Predicted whole-arm frequencies [Hz] at the measured mode numbers.

    Parameters
    ----------
    arm : ArmDescription
        The arm (its mode counts are the model's).
    parameters : sequence of FitParameter
        What the values set.
    measurement : FrequencyMeasurement
        The modes to predict.
    shafts : {"held", "free", "servo"}
        The drive of the measurement.
    kp, kd : array_like, optional
        Servo gains [N m/rad, N m s/rad] (servo only).
    damping : str or tuple
        The model's damping; only the servo's closed-loop frequencies depend on it.
    reference : sequence of float
        Values at which the structural zero modes are counted (stiffnesses
        positive and finite).

    Raises
    ------
    ParameterError
        A model with fewer modes than the highest measured mode (more assumed
        modes per link: ``--modes``).
    """

    def __init__(
        self,
        arm: ArmDescription,
        parameters: Sequence[FitParameter],
        measurement: FrequencyMeasurement,
        *,
        shafts: str,
        kp: ArrayLike | None = None,
        kd: ArrayLike | None = None,
        damping: DampingSpec = "none",
        reference: Sequence[float],
    ) -> None:
        self.shafts = shafts
        self.kp, self.kd = kp, kd
        self.cache = _Cache(arm, parameters, damping if shafts == "servo" else "none")
        self.index = measurement.modes - 1
        ref = self._all(reference)
        self.n_structural = int(np.count_nonzero(ref == 0.0))
        available = ref.size - self.n_structural
        if available < int(measurement.modes.max()):
            raise ParameterError(
                f"the model has {available} non-zero whole-arm frequencies with "
                f"{arm.modes_per_link} assumed modes per link (shafts {shafts}); the "
                f"measurement goes up to mode {int(measurement.modes.max())}: keep "
                "more modes per link (`--modes K`, `modes=` in the API)"
            )

    def _all(self, values: Sequence[float]) -> FloatArray:
        model = self.cache.model(values)
        if self.shafts == "servo":
            lin = linearize(model, shafts="servo", kp=self.kp, kd=self.kd)
            return np.sort(np.asarray(lin.frequencies_hz, dtype=float))
        return np.asarray(
            whole_arm_modes(model, shafts=self.shafts).frequencies_hz, dtype=float
        )

    def frequencies(self, values: Sequence[float]) -> FloatArray:
        """Every non-structural frequency [Hz] at ``values``, ascending."""
        return self._all(values)[self.n_structural :]

    def __call__(self, values: Sequence[float]) -> FloatArray:
        """The predicted frequencies [Hz] of the measured modes, shape (m,)."""
        f = self.frequencies(values)
        if f.size <= int(self.index.max()):
            raise ParameterError(
                f"at {list(values)} the model has only {f.size} non-zero frequencies "
                "for the measured modes; keep more modes per link (`--modes K`)"
            )
        return f[self.index]


class ResponseModel:
    """A simulated signal at the measured times.

    Parameters
    ----------
    arm, parameters, shafts, kp, kd, damping
        As in :class:`FrequencyModel` (the damping is the model's unless
        ``damping:modal`` is fitted).
    measurement : ResponseMeasurement
        The times and the signal's name.
    scenario : str, optional
        ``"paper"``: the released static deflection (MODEL.md §5), rebuilt for each
        parameter value (the same 0.01 m tip deflection of link 1).
    initial : (q0, qd0), optional
        A fixed initial state [rad, m; rad/s, m/s], each of shape (n_q,).
    method : str
        Integrator (:func:`flexarm.simulation.simulate`); ``"auto"`` is resolved at
        the first run and kept, so that every run of the fit uses the same one.
    """

    def __init__(
        self,
        arm: ArmDescription,
        parameters: Sequence[FitParameter],
        measurement: ResponseMeasurement,
        *,
        shafts: str,
        kp: ArrayLike | None = None,
        kd: ArrayLike | None = None,
        damping: DampingSpec = "paper",
        scenario: str | None = "paper",
        initial: tuple[ArrayLike, ArrayLike] | None = None,
        method: str = "auto",
        rtol: float = 1e-9,
        atol: float = 1e-11,
    ) -> None:
        self.cache = _Cache(arm, parameters, damping)
        self.measurement = measurement
        self.method = method
        # every run's simulate options but the method (resolved at the first run)
        self._options: dict[str, Any] = dict(
            shafts=shafts, kp=kp, kd=kd, rtol=rtol, atol=atol
        )
        if initial is not None:
            q0, qd0 = initial
            self._options.update(q0=q0, qd0=qd0, scenario="custom")
        else:
            self._options["scenario"] = scenario
        self._runs: dict[tuple[float, ...], Any] = {}

    def solution(self, values: Sequence[float]) -> Any:
        """The :class:`~flexarm.simulation.Solution` at ``values`` (cached)."""
        from flexarm.simulation.run import simulate

        key = tuple(float(v) for v in values)
        if key in self._runs:
            return self._runs[key]
        model = self.cache.model(key)
        t = self.measurement.t
        t_end = float(t[-1]) if t[-1] > 0.0 else 1e-9
        sol = simulate(model, t_end, t_eval=t, method=self.method, **self._options)
        if self.method == "auto":
            self.method = "radau" if "radau" in sol.method else "dop853"
        self._runs[key] = sol
        return sol

    def __call__(self, values: Sequence[float]) -> FloatArray:
        """The simulated signal at the measured times, shape (m,)."""
        sol = self.solution(values)
        name = self.measurement.signal
        columns = sol.columns()
        if name not in columns:
            raise ParameterError(
                f"`signal` {name!r} is not an output of `flexarm simulate`; the "
                f"columns are {', '.join(c for c in columns if c != 't')}"
            )
        y = np.asarray(columns[name][0], dtype=float)
        if y.shape != self.measurement.t.shape or not np.all(np.isfinite(y)):
            raise ParameterError(
                f"the simulated {name!r} has no finite value at every measured time"
            )
        return y


def initial_state(
    model: ArmModel, q0: ArrayLike, qd0: ArrayLike | None
) -> tuple[FloatArray, FloatArray]:
    """``(q0, qd0)`` checked against the model's coordinates (n_q each)."""
    q = np.asarray(q0, dtype=float).reshape(-1)
    qd = (
        np.zeros(model.n_q) if qd0 is None else np.asarray(qd0, dtype=float).reshape(-1)
    )
    if q.shape != (model.n_q,) or qd.shape != (model.n_q,):
        raise ParameterError(
            f"the initial state must give `q0` (and `qd0`) with {model.n_q} entries, "
            f"the coordinates {', '.join(model.coordinate_labels)}; got "
            f"{q.size} and {qd.size}"
        )
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
        raise ParameterError("the initial state must be finite")
    return q, qd
