"""What a sweep computes at each point, and the one function that evaluates a chunk.

Output names (``--outputs``) and the variables each adds to the Dataset:

=====================  ==========================  ==================  ==========
output                 variable                    own dimensions      unit
=====================  ==========================  ==================  ==========
link_frequencies       link_frequencies_hz         link, link_mode     Hz
whole_arm_held         whole_arm_held_hz           arm_mode            Hz
whole_arm_free         whole_arm_free_hz           arm_mode            Hz
whole_arm_servo        whole_arm_servo_hz,         arm_mode            Hz, 1
                       whole_arm_servo_zeta
peak_tip_deflection    peak_tip_deflection_m       -                   m
final_tip_deflection   final_tip_deflection_m      -                   m
residual_vibration     residual_vibration_m        -                   m
settling_time          settling_time_s             -                   s
peak_torque            peak_torque_nm              joint               N m
move_end               move_end_s                  -                   s
=====================  ==========================  ==================  ==========

``release`` stands for the two release metrics, ``move`` for the four move metrics;
a metric may also be named by its variable (``residual_vibration_m``). With any
release metric ``release_success`` (1/0) is added, with any move metric
``move_success``.

- ``link_frequencies``: ``modal_analysis(arm)`` -> each link's
  ``LinkModes.frequencies_hz`` (MODEL.md §2), link and mode numbered from 1.
- ``whole_arm_held`` / ``whole_arm_free``: the non-zero (elastic) frequencies of
  :func:`flexarm.analysis.whole_arm.whole_arm_modes` at ``q = 0`` (MODEL.md §4–5),
  ascending: ``arm_mode`` 1 is the lowest non-zero one.
- ``whole_arm_servo``: the servo loop ``K + diag(kp)``, ``D + diag(kd)`` (with the
  model's damping) linearised at ``q = 0``; each oscillatory eigenvalue gives
  ``f = |lambda| / (2 pi)`` and ``zeta = -Re(lambda) / |lambda|`` (the design modes of
  MODEL.md §7, all of them), ascending ``f``.
- release metrics: :func:`flexarm.simulation.simulate` of the paper's scenario
  (link 1 bent to a 0.01 m tip deflection and released, MODEL.md §5) under the
  setting ``shafts`` for ``duration`` (default 2 s): ``max |y_n(l_n)|`` and
  ``y_n(l_n)`` at the end [m].
- move metrics: :func:`flexarm.control.move` (the JSON names of
  ``flexarm move --json``): a settling time that never comes is NaN (JSON null);
  a run that fails gives NaN for what it could not reach and ``move_success`` 0.

Every point is an independent computation: :func:`evaluate_chunk` is the one
place a chunk of points is evaluated (a batched simulation can replace the loop
over its points there).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from flexarm._typing import FloatArray
from flexarm.exceptions import ParameterError

if TYPE_CHECKING:
    from flexarm.description import ArmDescription
    from flexarm.dynamics.model import ArmModel
    from flexarm.sweep.settings import RunSettings

__all__ = [
    "OUTPUTS",
    "RELEASE_DURATION",
    "evaluate_chunk",
    "evaluate_point",
    "needs",
    "output_variables",
    "resolve_outputs",
]

#: Output name -> its variables: name -> (own dimensions, unit, description).
OUTPUTS: dict[str, dict[str, tuple[tuple[str, ...], str, str]]] = {
    "link_frequencies": {
        "link_frequencies_hz": (
            ("link", "link_mode"),
            "Hz",
            "natural frequencies of each link (MODEL.md §2)",
        )
    },
    "whole_arm_held": {
        "whole_arm_held_hz": (
            ("arm_mode",),
            "Hz",
            "non-zero natural frequencies of the whole arm, shafts held",
        )
    },
    "whole_arm_free": {
        "whole_arm_free_hz": (
            ("arm_mode",),
            "Hz",
            "non-zero natural frequencies of the whole arm, shafts free",
        )
    },
    "whole_arm_servo": {
        "whole_arm_servo_hz": (
            ("arm_mode",),
            "Hz",
            "|lambda|/(2 pi) of the oscillatory modes of the servo loop",
        ),
        "whole_arm_servo_zeta": (
            ("arm_mode",),
            "1",
            "-Re(lambda)/|lambda| of the oscillatory modes of the servo loop",
        ),
    },
    "peak_tip_deflection": {
        "peak_tip_deflection_m": ((), "m", "max |y_n(l_n)| of the paper's release")
    },
    "final_tip_deflection": {
        "final_tip_deflection_m": ((), "m", "y_n(l_n) at the end of the release")
    },
    "residual_vibration": {
        "residual_vibration_m": (
            (),
            "m",
            "largest tip distance from the target after the move's end",
        )
    },
    "settling_time": {
        "settling_time_s": (
            (),
            "s",
            "when the tip stays within the tolerance of the target (NaN: never)",
        )
    },
    "peak_torque": {
        "peak_torque_nm": (("joint",), "N m", "largest torque magnitude of each joint")
    },
    "move_end": {"move_end_s": ((), "s", "when the (shaped) reference ends")},
}

_MODAL = ("link_frequencies", "whole_arm_held", "whole_arm_free", "whole_arm_servo")
_RELEASE = ("peak_tip_deflection", "final_tip_deflection")
_MOVE = ("residual_vibration", "settling_time", "peak_torque", "move_end")
_GROUPS = {"release": _RELEASE, "move": _MOVE}
_SUCCESS = {
    "release_success": ((), "1", "1 if the release ran to its end, else 0"),
    "move_success": ((), "1", "1 if the move's run ran to its end, else 0"),
}

#: Simulated time of a release [s] unless the setting ``duration`` says otherwise.
RELEASE_DURATION = 2.0


def resolve_outputs(outputs: Sequence[str] | str) -> tuple[str, ...]:
    """The output names of ``outputs`` (groups expanded, variable names accepted).

    Raises
    ------
    ParameterError
        An unknown name, or none.
    """
    items = outputs.split(",") if isinstance(outputs, str) else list(outputs)
    by_variable = {var: name for name, vars_ in OUTPUTS.items() for var in vars_}
    out: list[str] = []
    for item in items:
        if not isinstance(item, str):
            raise ParameterError(f"an output name must be a string; got {item!r}")
        name = item.strip()
        if not name:
            continue
        names = _GROUPS.get(name) or (by_variable.get(name, name),)
        for n in names:
            if n not in OUTPUTS:
                known = ", ".join([*OUTPUTS, *_GROUPS])
                raise ParameterError(f"unknown output {item!r}; outputs: {known}")
            if n not in out:
                out.append(n)
    if not out:
        raise ParameterError(f"give at least one output: {', '.join(OUTPUTS)}")
    return tuple(out)  # in the order given: the first is the one --plot draws


def needs(outputs: Sequence[str], what: str) -> bool:
    """Whether ``outputs`` need ``"servo"`` gains, a ``"release"``, a ``"move"``
    or any ``"simulation"``."""
    if what == "servo":
        return "whole_arm_servo" in outputs
    if what == "release":
        return any(o in _RELEASE for o in outputs)
    if what == "move":
        return any(o in _MOVE for o in outputs)
    return needs(outputs, "release") or needs(outputs, "move")


def output_variables(
    outputs: Sequence[str],
) -> dict[str, tuple[tuple[str, ...], str, str]]:
    """Every variable of ``outputs``: name -> (own dimensions, unit, description)."""
    out: dict[str, tuple[tuple[str, ...], str, str]] = {}
    for name in outputs:
        out.update(OUTPUTS[name])
    if needs(outputs, "release"):
        out["release_success"] = _SUCCESS["release_success"]
    if needs(outputs, "move"):
        out["move_success"] = _SUCCESS["move_success"]
    return out


# ------------------------------------------------------------------ evaluation
def _padded(values: FloatArray, size: int) -> FloatArray:
    out = np.full(size, math.nan)
    out[: values.size] = values
    return out


def _servo_modes(
    model: ArmModel, s: RunSettings, size: int
) -> tuple[FloatArray, FloatArray]:
    from flexarm.analysis.linearization import linearize

    kp, kd = s.gains()
    f, zeta = linearize(model, shafts="servo", kp=kp, kd=kd).oscillatory_modes()
    return _padded(np.asarray(f, float), size), _padded(np.asarray(zeta, float), size)


def _release(model: ArmModel, s: RunSettings) -> dict[str, float]:
    from flexarm.simulation import simulate

    sol = simulate(
        model,
        RELEASE_DURATION if s.duration is None else s.duration,
        scenario="paper",
        raise_on_failure=False,
        **s.drive(),
    )
    y = np.asarray(sol.tip_deflection, dtype=float)
    return {
        "peak_tip_deflection_m": float(np.max(np.abs(y))) if y.size else math.nan,
        "final_tip_deflection_m": float(y[-1]) if y.size else math.nan,
        "release_success": 1.0 if sol.success else 0.0,
    }


def _move(model: ArmModel, s: RunSettings) -> dict[str, object]:
    from flexarm.control import move

    target, move_time = s.move_goal()
    res = move(
        model,
        target=target,
        move_time=move_time,
        shaper=s.shaper,
        shaper_modes=s.shaper_modes,
        duration=s.duration,
        tolerance=s.tolerance,
        raise_on_failure=False,
        **s.drive(),
    )
    settle = res.settling_time_s
    return {
        "residual_vibration_m": float(res.residual_vibration_m),
        "settling_time_s": math.nan if settle is None else float(settle),
        "peak_torque_nm": np.asarray(res.peak_torque_nm, dtype=float),
        "move_end_s": float(res.move_end_s),
        "move_success": 1.0 if res.solution.success else 0.0,
    }


def evaluate_point(
    arm: ArmDescription,
    settings: RunSettings,
    outputs: Sequence[str],
    sizes: dict[str, int],
) -> dict[str, FloatArray]:
    """Every output variable of one arm under ``settings``, padded to ``sizes``.

    Parameters
    ----------
    arm : ArmDescription
        The point's arm.
    settings : RunSettings
        Its run settings.
    outputs : sequence of str
        Output names (:func:`resolve_outputs`).
    sizes : dict
        Sizes of ``link``, ``link_mode``, ``arm_mode``, ``joint``; shorter results
        are NaN-padded.

    Returns
    -------
    dict
        Variable -> array of its own dimensions (:func:`output_variables`).
    """
    from flexarm.analysis.whole_arm import whole_arm_modes
    from flexarm.dynamics.assemble import assemble_model
    from flexarm.modal.analysis import modal_analysis

    modes = modal_analysis(arm)
    out: dict[str, FloatArray] = {}
    if "link_frequencies" in outputs:
        table = np.full((sizes["link"], sizes["link_mode"]), math.nan)
        for i, lm in enumerate(modes):
            f = np.asarray(lm.frequencies_hz, dtype=float)
            table[i, : f.size] = f
        out["link_frequencies_hz"] = table
    if any(o != "link_frequencies" for o in outputs):
        model = assemble_model(
            arm, modes, damping=settings.damping, kinematics=settings.kinematics
        )
        for shafts in ("held", "free"):
            if f"whole_arm_{shafts}" in outputs:
                wa = whole_arm_modes(model, shafts=shafts)
                out[f"whole_arm_{shafts}_hz"] = _padded(
                    np.asarray(wa.elastic_frequencies_hz, float), sizes["arm_mode"]
                )
        if "whole_arm_servo" in outputs:
            f, zeta = _servo_modes(model, settings, sizes["arm_mode"])
            out["whole_arm_servo_hz"], out["whole_arm_servo_zeta"] = f, zeta
        if needs(outputs, "release"):
            got = _release(model, settings)
            for name in ("peak_tip_deflection_m", "final_tip_deflection_m"):
                if name[: name.rindex("_")] in outputs:
                    out[name] = np.asarray(got[name])
            out["release_success"] = np.asarray(got["release_success"])
        if needs(outputs, "move"):
            moved = _move(model, settings)
            for name, value in moved.items():
                base = name if name == "move_success" else name[: name.rindex("_")]
                if base in outputs or name == "move_success":
                    out[name] = np.asarray(value, dtype=float)
    return out


def evaluate_chunk(spec: Any, start: int, stop: int) -> dict[str, FloatArray]:
    """Every variable of points ``start`` to ``stop - 1`` of ``spec``, stacked.

    ``spec`` is a :class:`flexarm.sweep.spec.SweepSpec` (which imports this module).

    The one function that evaluates points (local worker processes and Dask run
    it): point by point, each arm built, used and dropped, so that a chunk holds
    one arm at a time.

    Returns
    -------
    dict
        Variable -> array of shape ``(stop - start, *own dimensions)``.
    """
    if not 0 <= start < stop <= len(spec):
        raise ParameterError(f"chunk [{start}, {stop}) not in [0, {len(spec)})")
    sizes = spec.sizes
    variables = spec.variables
    out = {
        name: np.full((stop - start, *(sizes[d] for d in dims)), math.nan)
        for name, (dims, _, _) in variables.items()
    }
    for k, i in enumerate(range(start, stop)):
        got = evaluate_point(spec.arm_at(i), spec.settings(i), spec.outputs, sizes)
        for name, value in got.items():
            out[name][k] = value
    return out
