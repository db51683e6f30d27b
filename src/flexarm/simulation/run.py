"""``simulate``: time response of an assembled arm model (MODEL.md §4–5).

Built-in (piecewise-linear) torques run in a compiled integrator around the
model's numba kernel (``model.kernels.forward_dynamics``: MODEL.md's small-slope
kinematics by default), with the torque evaluated inside the kernel: the implicit
Radau IIA method (:mod:`flexarm.simulation.radau`), for the stiffness that the high
assumed modes bring, or the explicit DOP853 (:mod:`flexarm.simulation.dop853`);
``method="auto"`` chooses (:func:`~flexarm.simulation.method.choose_method`). A
Python callable ``u(t, q, qd)`` falls back to SciPy's ``Radau`` or ``DOP853``
stepping the same jitted kernel (:mod:`flexarm.simulation._scipy`). The arguments are
checked once (:mod:`flexarm.simulation._setup`); every run has a step budget, and
optionally a wall-clock budget, so that a run-away input ends in a
:class:`~flexarm.exceptions.SimulationError` instead of running on.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.exceptions import ParameterError, SimulationError
from flexarm.simulation._base import IntegrationResult
from flexarm.simulation._drives import (
    Drive,
    applied_torques,
    hold_torques,
    reference_series,
    resolve_drive,
)
from flexarm.simulation._scipy import run_scipy
from flexarm.simulation._setup import (
    STEP_BUDGET_BASE,
    STEP_BUDGET_PER_SECOND,
    RunPlan,
    default_max_steps,
    plan_run,
)
from flexarm.simulation.inputs import TorqueTable
from flexarm.simulation.method import METHODS, arm_integrator, choose_method
from flexarm.simulation.solution import Solution

__all__ = [
    "DEFAULT_ATOL",
    "DEFAULT_RTOL",
    "DEFAULT_SAMPLE_RATE",
    "METHODS",
    "STEP_BUDGET_BASE",
    "STEP_BUDGET_PER_SECOND",
    "arm_integrator",
    "choose_method",
    "default_max_steps",
    "simulate",
]

#: Default relative and absolute tolerances of the local error per step.
DEFAULT_RTOL = 1e-8
DEFAULT_ATOL = 1e-10
#: Default output samples per second [Hz].
DEFAULT_SAMPLE_RATE = 500.0
#: A run whose coordinates or rates exceed this (SI: rad, m, rad/s, m/s) has diverged.
DIVERGENCE_LIMIT = 1e8


def simulate(
    model: Any,
    duration: float,
    *,
    q0: ArrayLike | None = None,
    qd0: ArrayLike | None = None,
    torque: object = None,
    shafts: str | Sequence[bool] = "free",
    theta_ref: object = None,
    kp: ArrayLike | None = None,
    kd: ArrayLike | None = None,
    feedforward: object = None,
    state_feedback: object = None,
    sample_rate: float = DEFAULT_SAMPLE_RATE,
    t_eval: ArrayLike | None = None,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    max_step: float = math.inf,
    method: str = "auto",
    scenario: str | None = None,
    progress: bool | Callable[[float], None] = False,
    n_chunks: int | None = None,
    raise_on_failure: bool = True,
    out: str | Path | None = None,
    max_steps: int | None = None,
    max_wall_time: float | None = None,
) -> Solution:
    """Integrate the arm's equations of motion from ``t = 0`` to ``duration``.

    ``M(q) qdd + h(q, qd) + D qd + K q + g(q) = Q u`` (MODEL.md §4), with the shafts
    driven as MODEL.md §7 says: ``free`` (``u`` given), ``held`` (constraints:
    ``theta_i = theta_ref,i(t)``, fixed at the initial angle without a reference,
    MODEL.md §5; the actuator torque is :attr:`Solution.hold_torque`) or ``servo``
    (``u = kp (theta_ref - theta) + kd (thetad_ref - thetad) + u_ff`` evaluated in
    the compiled integrator). A held or servoed joint with ``sigma = 0`` drives only
    its shaft: its link stays hinged (free, no servo torque).

    Parameters
    ----------
    model : ArmModel
        From :func:`flexarm.dynamics.assemble_model` (its damping is used).
    duration : float
        End time [s], > 0.
    q0, qd0 : array_like, shape (n_q,), optional
        Initial coordinates [rad, m] and rates [rad/s, m/s]; default zero (rest).
        Rates of held shafts must be zero.
    torque : None, str, array_like, TorqueTable or callable, optional
        Joint torques [N m] (see :func:`flexarm.simulation.inputs.as_torque`):
        ``None`` = zero; a spec such as ``"step:0.5:0.1,0"``; n constants; a
        callable ``u(t, q, qd)`` (integrated by SciPy). Must be zero on held shafts;
        not with ``shafts="servo"`` (give ``feedforward``).
    shafts : "free", "held", "servo" or sequence of n bool
        The drive: free shafts, all held, all servoed (needs ``kp``, ``kd``), or
        held per joint (True = held).
    theta_ref : ReferenceData or array_like of n angles, optional
        Reference shaft angles [rad] of held and servoed shafts
        (:func:`flexarm.control.reference_data` packs a move;
        :class:`~flexarm.simulation._reference.ReferenceData`); n numbers are fixed
        angles. Default: held shafts keep their initial angle, servo targets 0.
        Held shafts start on the reference (``q0`` must agree there).
    kp, kd : array_like of n, or float, optional
        Servo gains [N m/rad] and [N m s/rad], >= 0, one per joint; required with
        ``shafts="servo"`` and only then.
    feedforward : torque spec, optional
        Servo only: a torque [N m] added to the loop's, in any form ``torque``
        takes. Tables (specs, :class:`TorqueTable`) run compiled; a Python
        callable ``u(t, q, qd)`` makes the run use SciPy's stepper (with the loop
        evaluated in Python), like a callable torque.
    state_feedback : StateFeedback or (gain, state), optional
        Free or servo shafts: a linear state feedback ``u += -gain (x - state)`` on
        the joint torques, ``x = [q, qd]``, ``gain`` (n, 2 n_q), ``state`` (2 n_q,),
        evaluated inside the compiled integrator (an LQR law:
        :meth:`flexarm.control.LQRDesign.simulation_options`). ``method="auto"``
        takes Radau with it.
    sample_rate : float
        Output samples per second [Hz] (the integrator's steps are its own).
    t_eval : array_like, optional
        Explicit output times [s] in [0, duration], instead of ``sample_rate``.
    rtol, atol : float
        Local error tolerances of each step: ``|err_k| <= atol + rtol |y_k|`` in the
        RMS norm over the state (rad, m, rad/s, m/s).
    max_step : float
        Largest step [s].
    method : "auto", "radau", "dop853" or "modal"
        Integrator. ``"radau"``: implicit Radau IIA of order 5, L-stable, so the
        step follows the motion present rather than the highest assumed mode; much
        faster for damped stiff arms (many modes, free shafts). ``"dop853"``:
        explicit Runge-Kutta 8(5,3) (Hairer), faster for undamped or short runs.
        ``"modal"``: DOP853 on the arm's linear modes propagated exactly
        (:mod:`flexarm.simulation.modal`), for undamped arms with held shafts.
        ``"auto"`` (default) picks one from the linearised spectrum
        (:func:`choose_method`). Both control the same local error (``rtol``,
        ``atol``); ``Solution.method`` tells which ran.
    scenario : str, optional
        Named initial condition (:data:`flexarm.simulation.SCENARIOS`): ``"paper"``
        (MODEL.md §5: link 1 bent statically to a 0.01 m tip deflection, released)
        or ``"rest"``; used when ``q0`` and ``qd0`` are not given, else only the
        label of the run in reports (default ``"rest"`` or ``"custom"``).
    progress : bool or callable
        ``True``: a progress bar on stderr if it is a terminal and the run takes
        over a second; a callable gets the simulated time reached.
    n_chunks : int, optional
        Pieces the run is integrated in (progress reports); default 100 if
        ``progress`` else 1.
    raise_on_failure : bool
        Raise :class:`SimulationError` on failure (default); else return the
        partial :class:`Solution` with ``success`` False.
    out : str or Path, optional
        Write the CSV (and its sidecar) here, also — partially — on failure.
    max_steps : int, optional
        Step budget (accepted and rejected steps): the run fails with "the step
        budget of N steps was exhausted at t = ..." past it. Default
        :func:`default_max_steps` ``(duration)`` = 20 000 + 100 000 per simulated
        second.
    max_wall_time : float, optional
        Wall-clock budget [s] of the integration: the run fails once it has taken
        longer (checked about every 0.2 s). Default none.

    Returns
    -------
    Solution

    Raises
    ------
    ParameterError
        Bad arguments (lengths of ``q0``/``qd0``, a negative ``duration``, a bad
        torque spec, ...).
    SimulationError
        The integration diverged, failed or exhausted its budget; ``err.partial``
        is the :class:`Solution` up to that point.
    """
    from flexarm.dynamics.model import ArmModel

    if not isinstance(model, ArmModel):
        raise ParameterError(
            "`model` must be an ArmModel (flexarm.assemble_model); got "
            f"{type(model).__name__}"
        )
    drive = resolve_drive(model, shafts, theta_ref, kp, kd, state_feedback)
    if drive.label == "servo":
        if torque is not None:
            raise ParameterError(
                "with shafts='servo' the loop sets the torque: give an added torque "
                "as `feedforward`, not `torque`"
            )
        torque = feedforward
    elif feedforward is not None:
        raise ParameterError("`feedforward` is for shafts='servo' only (see `torque`)")
    plan = plan_run(
        model, duration, q0=q0, qd0=qd0, torque=torque, shafts=shafts,
        sample_rate=sample_rate, t_eval=t_eval, scenario=scenario, progress=progress,
        n_chunks=n_chunks, method=method, max_steps=max_steps,
        max_wall_time=max_wall_time, drive=drive,
    )  # fmt: skip
    T = plan.duration
    try:
        kind = _resolve_method(model, plan, rtol)
        t_wall = time.perf_counter()
        res, used = _run(model, plan, kind, rtol, atol, max_step)
    finally:
        if plan.bar is not None:
            plan.bar.close()
    sol = _solution(model, plan, res, used, rtol, atol, time.perf_counter() - t_wall)
    if out is not None:
        sol.to_csv(out)
    if not sol.success and raise_on_failure:
        raise SimulationError(
            f"simulation failed at t = {res.t_reached:.6g} s of {T:g} s: {res.message}"
            + (
                f"; the {sol.t.size} samples up to then were written to {out}"
                if out
                else ""
            ),
            partial=sol,
        )
    return sol


def _resolve_method(model: Any, plan: RunPlan, rtol: float) -> str:
    """``plan.method``, with "auto" resolved by :func:`choose_method`."""
    if plan.method != "auto":
        return plan.method
    if plan.drive.feedback is not None:
        return "radau"  # a designed loop is as stiff as its gains make it
    try:
        r = float(rtol)
    except (TypeError, ValueError):
        r = math.nan  # the integrator reports the bad tolerance
    if not 0.0 < r < 1.0:
        return "dop853"
    kind = choose_method(
        model, plan.free, plan.y0[: model.n_q], plan.duration, r,
        plan.drive.kp, plan.drive.kd,
    )  # fmt: skip
    return "dop853" if kind == "modal" and plan.drive.driven else kind


def _run(
    model: Any,
    plan: RunPlan,
    kind: str,
    rtol: float,
    atol: float,
    max_step: float,
) -> tuple[IntegrationResult, str]:
    """Integrate the plan with the compiled ``kind`` or, for a callable, SciPy."""
    T = plan.duration
    max_steps, max_wall_time = plan.max_steps, plan.max_wall_time
    wall = None if math.isinf(max_wall_time) else max_wall_time
    u_in = plan.torque
    drive = plan.drive
    if isinstance(u_in, TorqueTable):
        stops, start, value, slope = u_in.segments(0.0, T)
        data: tuple[Any, ...] = (model.kernel_params, plan.free, start, value, slope)
        if drive.driven:
            kp, kd = drive.gains()
            gain, state = drive.feedback_terms(model.n_q)
            ref = drive.kernel_reference()
            data = (*data, drive.servo, kp, kd, ref, gain, state)
        integrator = arm_integrator(kind, model.kernels, driven=drive.driven)
        res = integrator.run(
            plan.t_eval, plan.y0, data=data, t_span=(0.0, T), stops=stops, rtol=rtol,
            atol=atol, max_step=max_step, n_chunks=plan.n_chunks,
            y_limit=DIVERGENCE_LIMIT, callback=plan.report, max_steps=max_steps,
            max_wall_time=wall,
        )  # fmt: skip
        return res, f"{kind}-numba"
    res = run_scipy(
        model, u_in, plan.free, plan.t_eval, plan.y0, T, rtol=rtol, atol=atol,
        max_step=max_step, method=kind, y_limit=DIVERGENCE_LIMIT, max_steps=max_steps,
        max_wall_time=max_wall_time, report=plan.report,
        drive=drive if drive.driven else None,
    )  # fmt: skip
    return res, f"scipy-{'Radau' if kind == 'radau' else 'DOP853'}"


def _solution(
    model: Any,
    plan: RunPlan,
    res: IntegrationResult,
    used: str,
    rtol: float,
    atol: float,
    wall: float,
) -> Solution:
    """The :class:`Solution` of a run (complete or partial)."""
    n, N = model.n_links, model.n_q
    y = res.y.T
    t = res.t
    u_in = plan.torque
    u: FloatArray
    if isinstance(u_in, TorqueTable):
        u = u_in.evaluate(t).T if t.size else np.zeros((n, 0))
    else:
        u = (
            np.array([u_in(tk, y[:N, k], y[N:, k]) for k, tk in enumerate(t)]).T
            if t.size
            else np.zeros((n, 0))
        )
    drive = plan.drive
    q = np.ascontiguousarray(y[:N])
    qd = np.ascontiguousarray(y[N:])
    fixed = np.flatnonzero(~plan.free[:n])
    if drive.reference is not None and fixed.size and t.size:
        # the held angles are the reference (the state integrates its rate)
        th, thd, _ = reference_series(drive.reference, t)
        q[fixed], qd[fixed] = th[fixed], thd[fixed]
    u = applied_torques(drive, t, q, qd, u.reshape(n, -1))
    hold = None
    if any(plan.held):
        hold = hold_torques(model, drive, plan.free, t, q, qd, u)
    return Solution(
        t=t,
        q=q,
        qd=qd,
        u=u,
        model=model,
        held=plan.held,
        free=plan.free,
        torque=u_in.description,
        scenario=plan.scenario,
        rtol=float(rtol),
        atol=float(atol),
        method=used,
        status=res.status,
        message=res.message,
        nfev=res.nfev,
        n_steps=res.n_accepted,
        n_rejected=res.n_rejected,
        wall_time=wall,
        drive=drive.label,
        kp=drive.kp,
        kd=drive.kd,
        hold_torque=hold,
        reference=_reference_label(drive),
    )


def _reference_label(drive: Drive) -> str:
    """How ``theta_ref`` was given, for reports."""
    ref = drive.reference
    if ref is None:
        return "initial angles" if any(drive.held) else "none"
    if ref.move_time == 0.0 and np.array_equal(ref.start, ref.target):
        return "constant " + ",".join(f"{v:g}" for v in ref.target)
    return (
        f"move to {','.join(f'{v:g}' for v in ref.target)} rad in "
        f"{ref.move_time:g} s ({ref.times.size} impulse(s), ends at "
        f"{ref.breaks[-1]:g} s)"
    )
