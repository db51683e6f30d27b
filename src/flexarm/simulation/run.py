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

import errno
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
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
from flexarm.simulation.limits import check_output_size
from flexarm.simulation.method import _choose_with_basis, arm_integrator
from flexarm.simulation.solution import (
    CsvWriter,
    Solution,
    column_count,
    write_metadata,
)

# what this module defines, and the step budget of the private _setup (METHODS and
# choose_method are flexarm.simulation.method's, documented and exported there)
__all__ = [
    "DEFAULT_ATOL",
    "DEFAULT_BLOCK_SAMPLES",
    "DEFAULT_RTOL",
    "DEFAULT_SAMPLE_RATE",
    "STEP_BUDGET_BASE",
    "STEP_BUDGET_PER_SECOND",
    "StreamedRun",
    "default_max_steps",
    "simulate",
    "simulate_to_csv",
]

#: Default relative tolerance of the local error per step.
DEFAULT_RTOL = 1e-8
#: Default absolute tolerance of the local error per step.
DEFAULT_ATOL = 1e-10
#: Default output samples per second [Hz].
DEFAULT_SAMPLE_RATE = 500.0
#: Samples per block of a streamed run (:func:`simulate_to_csv`): a few MB.
DEFAULT_BLOCK_SAMPLES = 20_000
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
        Write the CSV (and its sidecar) here, also — partially — on failure. The
        samples are held in memory too; :func:`simulate_to_csv` streams a long run
        to the file instead, with flat memory and the same bytes.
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
        torque spec, ...), or more samples than memory (or ``out``'s disk) can take
        (:func:`~flexarm.simulation.limits.check_output_size`).
    SimulationError
        The integration diverged, failed or exhausted its budget, or ``out``'s disk
        filled up; ``err.partial`` is the :class:`Solution` up to that point.
    """
    plan = _plan(
        model, duration, q0=q0, qd0=qd0, torque=torque, shafts=shafts,
        theta_ref=theta_ref, kp=kp, kd=kd, feedforward=feedforward,
        state_feedback=state_feedback, sample_rate=sample_rate, t_eval=t_eval,
        scenario=scenario, progress=progress, n_chunks=n_chunks, method=method,
        max_steps=max_steps, max_wall_time=max_wall_time, in_memory=True,
    )  # fmt: skip
    _check_size(model, plan, sample_rate, t_eval, out, in_memory=True)
    T = plan.duration
    try:
        kind, basis = _resolve_method(model, plan, rtol)
        t_wall = time.perf_counter()
        res, used = _run(model, plan, kind, rtol, atol, max_step, basis=basis)
    finally:
        if plan.bar is not None:
            plan.bar.close()
    sol = _solution(model, plan, res, used, rtol, atol, time.perf_counter() - t_wall)
    if out is not None:
        try:
            sol.to_csv(out)
        except OSError as err:
            if err.errno not in _DISK_FULL:
                raise
            raise SimulationError(
                f"could not write {out}: {err.strerror or err}; the "
                f"{_rows_in(out)} samples written before are kept (the whole run is "
                "in err.partial)",
                partial=sol,
            ) from err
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


@dataclass(frozen=True, kw_only=True, eq=False)
class StreamedRun:
    """What :func:`simulate_to_csv` wrote: the outcome, not the samples.

    Attributes
    ----------
    path : Path
        The CSV file (its sidecar: :func:`~flexarm.simulation.metadata_path`).
    n_samples : int
        Rows written.
    t_end : float or None
        Time of the last row [s]; None without rows.
    status, message : int, str
        As :attr:`Solution.status`, :attr:`Solution.message`.
    method : str
        The integrator that ran (:attr:`Solution.method`).
    nfev, n_steps, n_rejected : int
        Right-hand-side evaluations, accepted and rejected steps.
    wall_time : float
        Wall-clock time of the integration and the writing [s].
    tip_max : float
        Largest ``|y_n(l_n)|`` over the rows [m] (nan without rows).
    energy_first, energy_last : float
        Total energy ``T + V`` of the first and last rows [J].
    metadata : dict
        The sidecar's content.
    """

    path: Path
    n_samples: int
    t_end: float | None
    status: int
    message: str
    method: str
    nfev: int
    n_steps: int
    n_rejected: int
    wall_time: float
    tip_max: float
    energy_first: float
    energy_last: float
    metadata: dict[str, Any] = field(repr=False)
    _summary: str = field(default="", repr=False)

    @property
    def success(self) -> bool:
        """True if the whole time span was integrated and written."""
        return self.status == 1

    def summary(self) -> str:
        """The lines :meth:`Solution.summary` prints for the same run."""
        return self._summary


class _CsvSink:
    """Writes each block of a run as CSV rows (``on_block`` of the integrator)."""

    def __init__(self, model: Any, plan: RunPlan, path: Path, rtol: float, atol: float):
        self.model, self.plan, self.rtol, self.atol = model, plan, rtol, atol
        self.writer = CsvWriter(path)
        self.n = 0
        self.t_end: float | None = None
        self.tip_max = math.nan
        self.e_first = math.nan
        self.e_last = math.nan
        self.used = ""
        self.headed = False

    def __call__(self, t: FloatArray, y: FloatArray) -> None:
        res = IntegrationResult(
            t=t, y=y, status=0, message="", t_reached=0.0, y_reached=self.plan.y0,
            nfev=0, n_accepted=0, n_rejected=0,
        )  # fmt: skip
        sol = _solution(self.model, self.plan, res, self.used, self.rtol, self.atol, 0)
        cols = sol.columns()
        if not self.headed:
            self.writer.header(list(cols))
            self.headed = True
        if not t.size:
            return
        try:
            self.writer.write(cols)
        except OSError:
            self._count(cols, t, self.writer.rows - self.n)  # the rows that made it
            raise
        self._count(cols, t, t.size)

    def _count(self, cols: dict[str, Any], t: FloatArray, k: int) -> None:
        """Account for the first ``k`` rows of a block as written."""
        if k <= 0:
            return
        e = cols["energy"][0][:k]
        tip = float(np.max(np.abs(cols["tip_deflection"][0][:k])))
        self.tip_max = tip if self.n == 0 else max(self.tip_max, tip)
        if self.n == 0:
            self.e_first = float(e[0])
        self.e_last = float(e[-1])
        self.n += k
        self.t_end = float(t[k - 1])


def simulate_to_csv(
    model: Any,
    duration: float,
    out: str | Path,
    *,
    block_samples: int = DEFAULT_BLOCK_SAMPLES,
    raise_on_failure: bool = True,
    **options: Any,
) -> StreamedRun:
    """:func:`simulate`, with the samples streamed to a CSV file in blocks.

    The memory stays flat however long the run: the output times are generated,
    integrated and written ``block_samples`` at a time (the integrator carries its
    state, step size and last dense output from block to block), so the file and
    its sidecar are byte for byte those of ``simulate(..., out=out)`` (test). There
    is no :data:`~flexarm._validate.MAX_SAMPLES` bound; a run whose CSV would not
    fit on ``out``'s disk is refused before it starts
    (:func:`~flexarm.simulation.limits.check_output_size`). A Python callable
    torque runs in SciPy in memory and is written in blocks afterwards.

    Parameters
    ----------
    model, duration
        As :func:`simulate`.
    out : str or Path
        The CSV file (and its sidecar ``.meta.json``), written as the run goes; also
        partially, on failure.
    block_samples : int
        Samples per block (>= 1).
    raise_on_failure : bool
        Raise :class:`SimulationError` on a failed run (default) instead of
        returning the :class:`StreamedRun` with ``success`` False.
    **options
        Every other keyword of :func:`simulate` (``q0``, ``shafts``, ``torque``,
        ``sample_rate``, ``rtol``, ``method``, ...).

    Returns
    -------
    StreamedRun

    Raises
    ------
    ParameterError
        Bad arguments, or more samples than the disk can take.
    SimulationError
        The run failed (``err.partial`` is the :class:`StreamedRun`), or the disk
        filled up while writing: the rows written in full are kept (the file is cut
        after the last whole row) and the sidecar says so if it fits.
    """
    if "out" in options:
        raise ParameterError("give the CSV file as `out` once (the third argument)")
    rtol = options.pop("rtol", DEFAULT_RTOL)
    atol = options.pop("atol", DEFAULT_ATOL)
    max_step = options.pop("max_step", math.inf)
    sample_rate = options.pop("sample_rate", DEFAULT_SAMPLE_RATE)
    t_eval = options.pop("t_eval", None)
    size = int(block_samples)
    if size < 1:
        raise ParameterError(f"`block_samples` must be >= 1; got {block_samples!r}")
    keys = ("torque", "theta_ref", "kp", "kd", "feedforward", "state_feedback")
    plan = _plan(
        model, duration, shafts=options.pop("shafts", "free"),
        **{k: options.pop(k, None) for k in keys},
        sample_rate=sample_rate, t_eval=t_eval,
        q0=options.pop("q0", None), qd0=options.pop("qd0", None),
        scenario=options.pop("scenario", None),
        progress=options.pop("progress", False),
        n_chunks=options.pop("n_chunks", None), method=options.pop("method", "auto"),
        max_steps=options.pop("max_steps", None),
        max_wall_time=options.pop("max_wall_time", None), in_memory=False,
    )  # fmt: skip
    if options:
        raise ParameterError(
            f"simulate_to_csv() got unexpected keyword(s): {', '.join(options)}"
        )
    path = Path(out)
    _check_size(model, plan, sample_rate, t_eval, path, in_memory=False)
    T = plan.duration
    t_wall = time.perf_counter()
    sink = _CsvSink(model, plan, path, rtol, atol)
    full: OSError | None = None
    try:
        kind, basis = _resolve_method(model, plan, rtol)
        sink.used = (
            f"{kind}-numba"
            if isinstance(plan.torque, TorqueTable)
            else (f"scipy-{'Radau' if kind == 'radau' else 'DOP853'}")
        )
        res, used = _run(
            model, plan, kind, rtol, atol, max_step, size, sink, basis=basis
        )
    except OSError as err:
        if err.errno not in _DISK_FULL:
            raise
        full = err
        res = IntegrationResult(
            t=np.zeros(0), y=np.zeros((0, plan.y0.size)), status=-6,
            message=f"the disk filled up writing {path} ({err.strerror or err})",
            t_reached=sink.t_end or 0.0, y_reached=plan.y0, nfev=0, n_accepted=0,
            n_rejected=0,
        )  # fmt: skip
        used = sink.used
    finally:
        sink.writer.close()
        if plan.bar is not None:
            plan.bar.close()
    wall = time.perf_counter() - t_wall
    head = _solution(model, plan, res, used, rtol, atol, wall)
    meta = head.metadata()
    meta["t_end"] = sink.t_end
    if full is not None:
        meta["success"] = False
    try:
        write_metadata(path, meta)
    except OSError:
        if full is None:
            raise
    extremes = None if not sink.n else (sink.tip_max, sink.e_first, sink.e_last)
    run = StreamedRun(
        path=path, n_samples=sink.n, t_end=sink.t_end, **_counters(res, used, wall),
        tip_max=sink.tip_max,
        energy_first=sink.e_first, energy_last=sink.e_last, metadata=meta,
        _summary=head.summary_of(sink.n, sink.t_end or 0.0, extremes),
    )  # fmt: skip
    if full is not None:
        last = f" up to t = {sink.t_end:.6g} s" if sink.t_end is not None else ""
        raise SimulationError(
            f"the disk filled up writing {path} ({full.strerror or full}): the "
            f"{sink.writer.rows} samples{last} written in full are kept",
            partial=run,
        ) from full
    if not run.success and raise_on_failure:
        raise SimulationError(
            f"simulation failed at t = {res.t_reached:.6g} s of {T:g} s: {res.message}"
            f"; the {sink.n} samples up to then were written to {path}",
            partial=run,
        )
    return run


#: ``errno`` values of a write to a full disk (or quota, or file-size limit).
_DISK_FULL = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)


def _rows_in(path: str | Path) -> int:
    """Data rows of a CSV file (lines after the header)."""
    lines = 0
    try:
        with open(path, "rb") as fh:
            while chunk := fh.read(1 << 20):
                lines += chunk.count(b"\n")
    except OSError:
        return 0
    return max(lines - 1, 0)


def _plan(
    model: Any,
    duration: float,
    *,
    torque: object,
    shafts: str | Sequence[bool],
    theta_ref: object,
    kp: ArrayLike | None,
    kd: ArrayLike | None,
    feedforward: object,
    state_feedback: object,
    **options: Any,
) -> RunPlan:
    """The checked :class:`RunPlan` of :func:`simulate`'s arguments (same meaning)."""
    from flexarm.dynamics.model import ArmModel

    if not isinstance(model, ArmModel):
        raise ParameterError(
            "`model` must be an ArmModel (flexarm.assemble_model); got "
            f"{type(model).__name__}"
        )
    drive = resolve_drive(model, shafts, theta_ref, kp, kd, state_feedback)
    from flexarm.modal.moment_free import check_basis_drive

    check_basis_drive(  # a drive basis fits the drive it was built for (issue 13)
        model.arm,
        model.basis,
        model.basis_shafts,
        [
            "servo" if drive.label == "servo" else "held" if h else "free"
            for h in drive.held
        ],
        time_domain=True,
    )
    if drive.label == "servo":
        if torque is not None:
            raise ParameterError(
                "with shafts='servo' the loop sets the torque: give an added torque "
                "as `feedforward`, not `torque`"
            )
        torque = feedforward
    elif feedforward is not None:
        raise ParameterError("`feedforward` is for shafts='servo' only (see `torque`)")
    return plan_run(
        model, duration, torque=torque, shafts=shafts, drive=drive, **options
    )


def _check_size(
    model: Any,
    plan: RunPlan,
    sample_rate: float,
    t_eval: ArrayLike | None,
    out: str | Path | None,
    *,
    in_memory: bool,
) -> None:
    """Refuse more samples than memory (``in_memory``) or ``out``'s disk can take."""
    width = column_count(model.n_links, model.n_q, any(plan.held))
    check_output_size(
        model.n_q, model.n_links, width, plan.duration,
        None if t_eval is not None else float(sample_rate),
        n_samples=plan.grid.size if t_eval is not None else None, out=out,
        in_memory=in_memory,
    )  # fmt: skip


def _resolve_method(model: Any, plan: RunPlan, rtol: float) -> tuple[str, Any]:
    """``plan.method``, with "auto" resolved by :func:`choose_method`, and the modal
    basis the choice built (for the run: ``_run``'s ``basis``), or None."""
    if plan.method != "auto":
        return plan.method, None
    if plan.drive.feedback is not None:
        return "radau", None  # a designed loop is as stiff as its gains make it
    try:
        r = float(rtol)
    except (TypeError, ValueError):
        r = math.nan  # the integrator reports the bad tolerance
    if not 0.0 < r < 1.0:
        return "dop853", None
    kind, basis = _choose_with_basis(
        model, plan.free, plan.y0[: model.n_q], plan.duration, r,
        plan.drive.kp, plan.drive.kd,
    )  # fmt: skip
    if kind == "modal" and plan.drive.driven:
        return "dop853", None
    return kind, basis


def _run(
    model: Any,
    plan: RunPlan,
    kind: str,
    rtol: float,
    atol: float,
    max_step: float,
    block_size: int | None = None,
    on_block: Callable[[FloatArray, FloatArray], None] | None = None,
    *,
    basis: Any = None,
) -> tuple[IntegrationResult, str]:
    """Integrate the plan with the compiled ``kind`` or, for a callable, SciPy.

    ``block_size``, ``on_block``: the samples go to ``on_block(t, y)`` a block at a
    time (:meth:`~flexarm.simulation._driver.Integrator.run`); SciPy's run hands
    them over in blocks after integrating all of them. ``basis``: the modal basis
    of the run when ``method="auto"``'s choice built it (``kind`` "modal"; the
    integrator builds it otherwise).
    """
    T = plan.duration
    max_steps, max_wall_time = plan.max_steps, plan.max_wall_time
    wall = None if math.isinf(max_wall_time) else max_wall_time
    u_in = plan.torque
    drive = plan.drive
    if isinstance(u_in, TorqueTable):
        from flexarm.simulation._arm_rhs import run_data

        stops, start, value, slope = u_in.segments(0.0, T)
        data: tuple[Any, ...] = run_data(
            model.kernel_params, plan.free, start, value, slope
        )
        if drive.driven:
            kp, kd = drive.gains()
            gain, state = drive.feedback_terms(model.n_q)
            ref = drive.kernel_reference()
            data = (*data, drive.servo, kp, kd, ref, gain, state)
        integrator = arm_integrator(kind, model.kernels, driven=drive.driven)
        extra = {} if basis is None else {"basis": basis}
        res = integrator.run(
            plan.grid, plan.y0, data=data, t_span=(0.0, T), stops=stops, rtol=rtol,
            atol=atol, max_step=max_step, n_chunks=plan.n_chunks,
            y_limit=DIVERGENCE_LIMIT, callback=plan.report, max_steps=max_steps,
            max_wall_time=wall, block_size=block_size, on_block=on_block, **extra,
        )  # fmt: skip
        return res, f"{kind}-numba"
    res = run_scipy(
        model, u_in, plan.free, plan.t_eval, plan.y0, T, rtol=rtol, atol=atol,
        max_step=max_step, method=kind, y_limit=DIVERGENCE_LIMIT, max_steps=max_steps,
        max_wall_time=max_wall_time, report=plan.report,
        drive=drive if drive.driven else None,
    )  # fmt: skip
    if on_block is not None:
        step = block_size or max(res.t.size, 1)
        for i0 in range(0, max(res.t.size, 1), step):
            on_block(res.t[i0 : i0 + step], res.y[i0 : i0 + step])
        res = replace(res, t=res.t[:0], y=res.y[:0])
    return res, f"scipy-{'Radau' if kind == 'radau' else 'DOP853'}"


def _counters(res: IntegrationResult, used: str, wall: float) -> dict[str, Any]:
    """How a run ended and what it cost, by the names of :class:`Solution` and
    :class:`StreamedRun` (``used``: the method that ran; ``wall`` [s])."""
    return {
        "method": used,
        "status": res.status,
        "message": res.message,
        "nfev": res.nfev,
        "n_steps": res.n_accepted,
        "n_rejected": res.n_rejected,
        "wall_time": wall,
    }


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
    if drive.reference is not None and t.size:
        fixed = np.flatnonzero(~plan.free[:n])
        if fixed.size:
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
        **_counters(res, used, wall),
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
