"""Shaft drives of ``simulate``: free, held along a reference, servo (MODEL.md §7).

- ``free``: the joint torques ``u`` are given.
- ``held``: ``theta_i(t) = theta_ref,i(t)`` imposed; the flexible rows are integrated
  with ``theta``, ``thetad``, ``thdd`` of the reference, and the torque the actuator
  must supply, ``hold_torque_i = (M qdd + h + D qd + K q + g)_i - u_i``, is computed
  at the output samples (zero on free joints). Without a reference the held shafts
  keep their initial angle, as before drives existed (the same code path).
- ``servo``: ``u = kp (theta_ref - theta) + kd (thetad_ref - thetad) + u_ff`` on the
  free equations, evaluated inside the compiled integrator (``_arm_rhs.driven_rhs``).

With free or servo shafts a linear state feedback (:class:`StateFeedback`, an LQR
gain for one) adds ``-G (x - x_ref)`` to the torques, also inside the compiled
integrator.

A joint with ``sigma = 0`` held or servoed drives only its (massless) shaft: the link
stays hinged, its ``theta`` free, and its servo gains are zero.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from flexarm import _validate as v
from flexarm._typing import ArrayLike, FloatArray
from flexarm.exceptions import ParameterError
from flexarm.simulation._reference import (
    ReferenceData,
    constant_reference,
    reference_samples_entry,
)

__all__ = [
    "DRIVES",
    "Drive",
    "StateFeedback",
    "applied_torques",
    "as_reference",
    "held_flags",
    "hold_torques",
    "reference_series",
    "resolve_drive",
]

#: The drives of ``simulate(shafts=...)`` by name (or n bools: held per joint).
DRIVES = ("free", "held", "servo")


class StateFeedback(NamedTuple):
    """A linear state-feedback law on the joint torques: ``u += -gain (x - state)``.

    ``x = [q, qd]`` is the arm's full state. :meth:`flexarm.control.LQRDesign.\
simulation_options` builds one from an LQR design.

    Attributes
    ----------
    gain : ndarray, shape (n, 2 n_q)
        ``G`` [N m per rad, m, rad/s, m/s].
    state : ndarray, shape (2 n_q,)
        ``x_ref``, the state regulated to [rad, m, rad/s, m/s].
    """

    gain: FloatArray
    state: FloatArray


def as_state_feedback(value: object, n: int, n_q: int) -> StateFeedback:
    """``value`` (a :class:`StateFeedback` or a ``(gain, state)`` pair) checked."""
    try:
        pair: Any = value
        g_in, x_in = pair
        g: FloatArray = np.array(g_in, dtype=np.float64)
        x: FloatArray = np.array(x_in, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as err:
        raise ParameterError(
            "`state_feedback` must be a StateFeedback(gain, state) or a (gain, state) "
            f"pair; got {value!r}"
        ) from err
    if g.shape != (n, 2 * n_q) or x.shape != (2 * n_q,):
        raise ParameterError(
            f"`state_feedback` must have a gain of shape ({n}, {2 * n_q}) and a state "
            f"of {2 * n_q} values; got {g.shape} and {x.size}"
        )
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(x))):
        raise ParameterError("`state_feedback` must be finite")
    return StateFeedback(g, x)


@dataclass(frozen=True, kw_only=True, eq=False)
class Drive:
    """How the shafts of one run are driven.

    Attributes
    ----------
    label : str
        ``"free"``, ``"held"``, ``"servo"`` or ``"mixed"`` (some shafts held).
    held : tuple of bool, shape (n,)
        Shafts requested held.
    servo : ndarray of bool, shape (n,)
        Joints under the PD loop (servo, ``sigma > 0``).
    kp, kd : ndarray, shape (n,), or None
        Servo gains [N m/rad, N m s/rad] (zero at ``sigma = 0``); None unless servo.
    reference : ReferenceData or None
        ``theta_ref(t)``; None: held shafts keep their initial angle.
    feedback : StateFeedback or None
        A linear state feedback on the torques (free or servo shafts).
    """

    label: str
    held: tuple[bool, ...]
    servo: np.ndarray
    kp: FloatArray | None
    kd: FloatArray | None
    reference: ReferenceData | None
    feedback: StateFeedback | None = None

    @property
    def driven(self) -> bool:
        """True if the run needs the driven right-hand side (a reference or a
        state feedback)."""
        return self.reference is not None or self.feedback is not None

    def kernel_reference(self) -> ReferenceData:
        """The reference the driven right-hand side reads (zero angles if none)."""
        if self.reference is not None:
            return self.reference
        return constant_reference(np.zeros(len(self.held)))

    def feedback_terms(self, n_q: int) -> tuple[FloatArray, FloatArray]:
        """``(gain, state)``, zeros without a state feedback: (n, 2 n_q), (2 n_q,)."""
        if self.feedback is None:
            return np.zeros((len(self.held), 2 * n_q)), np.zeros(2 * n_q)
        return self.feedback.gain, self.feedback.state

    def gains(self) -> tuple[FloatArray, FloatArray]:
        """``(kp, kd)``, zeros when not servo, shape (n,) each."""
        n = len(self.held)
        return (
            np.zeros(n) if self.kp is None else self.kp,
            np.zeros(n) if self.kd is None else self.kd,
        )


def as_reference(theta_ref: object, n: int) -> ReferenceData:
    """``theta_ref`` as :class:`ReferenceData` for ``n`` joints.

    Accepts a ``ReferenceData`` (:func:`flexarm.control.moves.reference_data`) or
    ``n`` constant angles [rad].

    Raises
    ------
    ParameterError
        Anything else, or the wrong number of joints.
    """
    if isinstance(theta_ref, ReferenceData):
        if np.shape(theta_ref.start) != (n,) or np.shape(theta_ref.target) != (n,):
            raise ParameterError(
                f"`theta_ref` must be for {n} joints; got one for "
                f"{np.size(theta_ref.start)}"
            )
        return theta_ref
    try:
        th = np.array(theta_ref, dtype=float).reshape(-1)
    except (TypeError, ValueError) as err:
        raise ParameterError(
            "`theta_ref` must be a ReferenceData (flexarm.control.reference_data) or "
            f"{n} angles [rad]; got {theta_ref!r}"
        ) from err
    if th.size == 1 and n > 1:
        th = np.full(n, th[0])
    if th.shape != (n,) or not np.all(np.isfinite(th)):
        raise ParameterError(f"`theta_ref` must be {n} finite angles [rad]")
    return constant_reference(th)


def held_flags(shafts: object, n: int) -> tuple[bool, ...]:
    """``shafts`` ("free", "held" or n bools) as n flags, True = held."""
    if isinstance(shafts, str):
        key = shafts.strip().lower()
        if key == "free":
            return (False,) * n
        if key == "held":
            return (True,) * n
        raise ParameterError(
            f"`shafts` must be 'free', 'held', 'servo' or {n} bools; got {shafts!r}"
        )
    try:
        flags: tuple[object, ...] = tuple(shafts)  # type: ignore[arg-type]
    except TypeError as err:
        raise ParameterError(
            f"`shafts` must be 'free', 'held', 'servo' or {n} bools; got {shafts!r}"
        ) from err
    if len(flags) != n or not all(isinstance(f, bool | np.bool_) for f in flags):
        raise ParameterError(
            f"`shafts` must be 'free', 'held', 'servo' or {n} bools; got {shafts!r}"
        )
    return tuple(bool(f) for f in flags)


def resolve_drive(
    model: Any,
    shafts: str | Sequence[bool],
    theta_ref: object,
    kp: ArrayLike | None,
    kd: ArrayLike | None,
    state_feedback: object = None,
) -> Drive:
    """Check the drive arguments of ``simulate`` and resolve them into a :class:`Drive`.

    Raises
    ------
    ParameterError
        A bad ``shafts``, servo without gains, negative gains, gains without servo,
        ``theta_ref`` with free shafts or for the wrong number of joints, a state
        feedback of the wrong shape or with held shafts.
    """
    n = model.n_links
    feedback = (
        None
        if state_feedback is None
        else as_state_feedback(state_feedback, n, model.n_q)
    )
    hinged = np.asarray(model.joint_stiffness, dtype=float) == 0.0
    if isinstance(shafts, str) and shafts.strip().lower() == "servo":
        kp_v = np.where(hinged, 0.0, v.servo_gains("kp", kp, n))
        kd_v = np.where(hinged, 0.0, v.servo_gains("kd", kd, n))
        ref = as_reference(0.0 if theta_ref is None else theta_ref, n)
        return Drive(
            label="servo",
            held=(False,) * n,
            servo=~hinged,
            kp=kp_v,
            kd=kd_v,
            reference=ref,
            feedback=feedback,
        )
    if kp is not None or kd is not None:
        raise ParameterError("`kp` and `kd` are for shafts='servo' only")
    held = held_flags(shafts, n)
    if theta_ref is not None and not any(held):
        raise ParameterError(
            "`theta_ref` needs held or servo shafts (shafts='held' or 'servo'); with "
            "free shafts give a torque"
        )
    label = "free" if not any(held) else ("held" if all(held) else "mixed")
    if feedback is not None and label != "free":
        raise ParameterError(
            "`state_feedback` acts on the torques of free or servo shafts; held shafts "
            "take no torque"
        )
    return Drive(
        label=label,
        held=held,
        servo=np.zeros(n, dtype=bool),
        kp=None,
        kd=None,
        reference=None if theta_ref is None else as_reference(theta_ref, n),
        feedback=feedback,
    )


def reference_series(ref: ReferenceData, t: FloatArray) -> tuple[FloatArray, ...]:
    """``(theta, theta_dot, theta_ddot)`` of ``ref`` at times ``t``, (n, n_t) each."""
    out = reference_samples_entry(np.ascontiguousarray(t, dtype=np.float64), ref)
    return out[0], out[1], out[2]


def applied_torques(
    drive: Drive, t: FloatArray, q: FloatArray, qd: FloatArray, u_ff: FloatArray
) -> FloatArray:
    """Applied torques [N m], (n, n_t): ``u_ff``, plus ``kp (theta_ref - theta) +
    kd (..)`` on servoed joints, minus ``gain (x - state)`` of a state feedback."""
    n = len(drive.held)
    u = u_ff
    if drive.kp is not None and drive.kd is not None and drive.reference is not None:
        th, thd, _ = reference_series(drive.reference, t)
        pd = drive.kp[:, None] * (th - q[:n]) + drive.kd[:, None] * (thd - qd[:n])
        u = u + np.where(drive.servo[:, None], pd, 0.0)
    if drive.feedback is not None:
        gain, state = drive.feedback
        u = u - gain @ (np.vstack([q, qd]) - state[:, None])
    return u


def hold_torques(
    model: Any,
    drive: Drive,
    free: np.ndarray,
    t: FloatArray,
    q: FloatArray,
    qd: FloatArray,
    u: FloatArray,
) -> FloatArray:
    """Torque the actuators of held shafts supply [N m], shape (n, n_t).

    ``(M qdd + h + D qd + K q + g)_i - u_i`` at each sample, ``qdd`` from the
    constrained equations (the held angles accelerated as the reference says, zero
    without one); zero on free joints.
    """
    from flexarm.simulation._arm_rhs import entry

    n = model.n_links
    n_t = t.size
    if free[:n].all():
        return np.zeros((n, n_t))
    if drive.reference is None:
        thdd = np.zeros((n, n_t))
    else:
        thdd = np.ascontiguousarray(reference_series(drive.reference, t)[2])
    series = entry(model.kernels, "hold_series")
    return series(
        np.ascontiguousarray(q, dtype=float),
        np.ascontiguousarray(qd, dtype=float),
        np.ascontiguousarray(u, dtype=float),
        free,
        thdd,
        model.kernel_params,
    )
