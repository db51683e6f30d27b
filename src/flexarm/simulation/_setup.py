"""Resolve the arguments of :func:`flexarm.simulation.run` into one checked run.

Everything ``simulate`` is given — shafts, initial state or scenario, torque, output
times, progress reporting — is checked here once and turned into a :class:`RunPlan`;
the run itself (:mod:`flexarm.simulation.run`) trusts it. The default step
budget is here too (:func:`default_max_steps`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm._validate import finite_vector, positive, sample_count
from flexarm.exceptions import ParameterError
from flexarm.simulation._base import SampleGrid, check_budget
from flexarm.simulation._drives import Drive, held_flags, resolve_drive
from flexarm.simulation._reference import reference_at_entry
from flexarm.simulation.inputs import TorqueFunction, TorqueTable, as_torque
from flexarm.simulation.method import check_method
from flexarm.simulation.progress import ProgressBar

__all__ = [
    "STEP_BUDGET_BASE",
    "STEP_BUDGET_PER_SECOND",
    "RunPlan",
    "default_max_steps",
    "held_flags",
    "plan_run",
]

#: Default step budget of :func:`~flexarm.simulation.run`: a fixed part plus a
#: part per simulated second (see :func:`default_max_steps`).
STEP_BUDGET_BASE = 20_000
#: The step budget's part per simulated second (:data:`STEP_BUDGET_BASE`).
STEP_BUDGET_PER_SECOND = 100_000


def default_max_steps(duration: float) -> int:
    """The default step budget of a run of ``duration`` seconds.

    ``STEP_BUDGET_BASE + STEP_BUDGET_PER_SECOND * duration`` steps (accepted and
    rejected): 40 000 for 0.2 s, about a million for 10 s. The paper's arm takes a few
    hundred steps per simulated second, a 5-link x 5-mode chain at most about
    60 000 (DOP853, free shafts); a run past the budget runs away or is too stiff
    for the method.
    """
    return int(STEP_BUDGET_BASE + STEP_BUDGET_PER_SECOND * float(duration))


@dataclass(frozen=True, kw_only=True, eq=False)
class RunPlan:
    """The checked inputs of one simulation.

    Attributes
    ----------
    grid : SampleGrid
        Output times [s] in [0, duration] (:attr:`t_eval` as one array).
    duration : float
        End time [s].
    held, free : tuple of bool (n,), ndarray of bool (n_q,)
        Held shafts; free coordinates (``ArmModel.free_mask``).
    y0 : ndarray, shape (2 n_q,)
        Initial state ``[q0, qd0]`` [rad, m, rad/s, m/s].
    torque : TorqueTable or TorqueFunction
        The joint torques.
    scenario : str
        Label of the initial condition.
    report : callable or None
        Progress callback (simulated time reached).
    bar : ProgressBar or None
        The progress bar to close after the run.
    n_chunks : int
        Pieces the run is integrated in.
    method : str
        ``"auto"``, ``"radau"`` or ``"dop853"`` (checked, not yet resolved).
    max_steps : int
        Step budget.
    max_wall_time : float
        Wall-clock budget [s]; inf = none.
    drive : Drive
        How the shafts are driven (:mod:`flexarm.simulation._drives`).
    """

    grid: SampleGrid
    duration: float
    held: tuple[bool, ...]
    free: np.ndarray
    y0: FloatArray
    torque: TorqueTable | TorqueFunction
    scenario: str
    report: Callable[[float], None] | None
    bar: ProgressBar | None
    n_chunks: int
    method: str
    max_steps: int
    max_wall_time: float
    drive: Drive

    @property
    def t_eval(self) -> FloatArray:
        """All output times [s], shape (n_t,)."""
        return self.grid.block(0, self.grid.size)


def _initial(name: str, value: ArrayLike | None, n_q: int) -> FloatArray:
    if value is None:
        return np.zeros(n_q)
    return finite_vector(name, value, n_q, "theta_1..theta_n, delta_1_1..")


def output_times(
    duration: object, sample_rate: object, t_eval: ArrayLike | None
) -> FloatArray:
    """Output times [s]: ``t_eval`` checked, or ``sample_rate`` samples per second."""
    grid = output_grid(duration, sample_rate, t_eval)
    return grid.block(0, grid.size)


def output_grid(
    duration: object,
    sample_rate: object,
    t_eval: ArrayLike | None,
    *,
    in_memory: bool = True,
) -> SampleGrid:
    """The output times of :func:`output_times`, as a :class:`SampleGrid`.

    ``in_memory``: the samples will be held (at most
    :data:`~flexarm._validate.MAX_SAMPLES`); a streamed run generates its times a
    block at a time and has no such bound (its disk is checked by
    :func:`flexarm.simulation.limits.check_output_size`).
    """
    T = positive("duration", duration)  # [s]
    if t_eval is not None:
        te = np.array(t_eval, dtype=float).reshape(-1)
        if te.size == 0 or not np.all(np.isfinite(te)) or np.any(np.diff(te) <= 0):
            raise ParameterError("`t_eval` must be finite and strictly increasing")
        if te[0] < 0.0 or te[-1] > T * (1 + 1e-12):
            raise ParameterError(f"`t_eval` must lie in [0, duration = {T:g}] s")
        return SampleGrid(np.minimum(te, T))
    fs = positive("sample_rate", sample_rate)  # [Hz]
    if in_memory:
        sample_count("sample_rate", T, fs)  # refused before anything is allocated
    n = math.floor(T * fs + 1e-9)
    last = n / fs  # = (np.arange(n + 1) / fs)[-1]
    return SampleGrid(
        rate=fs, n_uniform=n + 1, end=T if last < T * (1 - 1e-12) else None
    )


def _initial_state(
    model: Any,
    q0: ArrayLike | None,
    qd0: ArrayLike | None,
    scenario: str | None,
    free: np.ndarray,
) -> tuple[FloatArray, str]:
    given = q0 is not None or qd0 is not None
    if scenario is not None and not given:
        from flexarm.simulation.scenarios import SCENARIOS

        if scenario not in SCENARIOS:
            raise ParameterError(
                f"`scenario` must be one of {', '.join(SCENARIOS)} (or give q0, qd0); "
                f"got {scenario!r}"
            )
        q0, qd0 = SCENARIOS[scenario](model)
    N = model.n_q
    qv = _initial("q0", q0, N)
    qdv = _initial("qd0", qd0, N)
    if (qdv[~free] != 0.0).any():
        joints = ", ".join(str(i + 1) for i in np.nonzero(~free)[0])
        raise ParameterError(f"`qd0` must be zero on the held shafts (joint {joints})")
    if scenario is None:
        scenario = "custom" if given else "rest"
    return np.concatenate([qv, qdv]), scenario


def plan_run(
    model: Any,
    duration: object,
    *,
    q0: ArrayLike | None,
    qd0: ArrayLike | None,
    torque: object,
    shafts: str | Sequence[bool],
    sample_rate: object,
    t_eval: ArrayLike | None,
    scenario: str | None,
    progress: bool | Callable[[float], None],
    n_chunks: int | None,
    method: object,
    max_steps: object = None,
    max_wall_time: object = None,
    drive: Drive | None = None,
    in_memory: bool = True,
) -> RunPlan:
    """Check the arguments of :func:`flexarm.simulation.run` (same meaning).

    ``in_memory``: see :func:`output_grid`.

    Raises
    ------
    ParameterError
        Any argument out of range, with a one-line message naming it.
    """
    grid = output_grid(duration, sample_rate, t_eval, in_memory=in_memory)
    kind = check_method(method)
    n = model.n_links
    if drive is None:
        drive = resolve_drive(model, shafts, None, None, None)
    held = drive.held
    free = np.ascontiguousarray(model.free_mask(held))
    y0, label = _initial_state(model, q0, qd0, scenario, free)
    if drive.reference is not None and not np.all(free[:n]):
        # held shafts start on their reference
        th0, thd0, _ = reference_at_entry(0.0, drive.reference)
        fixed = np.flatnonzero(~free[:n])
        if q0 is not None and np.any(np.abs(y0[fixed] - th0[fixed]) > 1e-12):
            raise ParameterError(
                "`q0` must equal `theta_ref` at t = 0 on the held shafts (joint "
                + ", ".join(str(i + 1) for i in fixed)
                + ")"
            )
        y0[fixed] = th0[fixed]
        y0[model.n_q + fixed] = thd0[fixed]
    u_in = as_torque(torque, n)
    if isinstance(u_in, TorqueTable):
        for i in range(n):
            if not free[i] and not u_in.is_zero_on(i):
                raise ParameterError(
                    f"`torque` on joint {i + 1} has no effect: its shaft is held "
                    "(theta fixed); give it zero torque or free the shaft"
                )
    T = float(duration)  # type: ignore[arg-type]
    steps, wall = check_budget(
        default_max_steps(T) if max_steps is None else max_steps, max_wall_time
    )
    report: Callable[[float], None] | None
    if isinstance(progress, bool):
        bar = ProgressBar(0.0, T) if progress else None
        report = bar
    else:
        bar = None
        report = progress
    chunks = (100 if report is not None else 1) if n_chunks is None else int(n_chunks)
    return RunPlan(
        grid=grid,
        duration=T,
        held=held,
        free=free,
        y0=y0,
        torque=u_in,
        scenario=label,
        report=report,
        bar=bar,
        n_chunks=chunks,
        method=kind,
        max_steps=steps,
        max_wall_time=wall,
        drive=drive,
    )
