"""The result of a run of the compiled integrators, its status and its checked inputs.

Shared by the run loop (:mod:`flexarm.simulation._driver`), the methods and the
SciPy fallback (:mod:`flexarm.simulation._scipy`): the integer status codes and
their messages, :class:`IntegrationResult`, and the one check of the arguments
of a run (:func:`prepare_run`, :func:`check_budget`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.exceptions import ParameterError

__all__ = [
    "STATUS_MESSAGES",
    "IntegrationResult",
    "RunSetup",
    "SampleGrid",
    "budget_message",
    "check_budget",
    "finish_run",
    "prepare_run",
]

#: Meaning of the integer status of a run.
STATUS_MESSAGES = {
    0: "running",
    1: "the end of the time span was reached",
    -1: "the step size fell below the round-off limit (the solution diverges or is "
    "not smooth)",
    -2: "the state or its derivative became non-finite (the solution diverged)",
    -3: "the maximum number of steps was exceeded",
    -4: "a state component exceeded the divergence limit (the solution diverged)",
    -5: "the wall-clock time budget was exhausted",
    -6: "the output could not be written (the disk is full)",
}


@dataclass(frozen=True, kw_only=True, eq=False)
class IntegrationResult:
    """Outcome of :meth:`Integrator.run`.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        The output times that were reached [s] (all requested ones on success).
    y : ndarray, shape (n_t, n)
        The state at those times, by time then component.
    status : int
        1 = success; negative = failure, see :data:`STATUS_MESSAGES`.
    message : str
        Human-readable status.
    t_reached : float
        The time up to which the integration advanced [s].
    y_reached : ndarray, shape (n,)
        The state at ``t_reached``.
    nfev : int
        Right-hand-side evaluations.
    n_accepted, n_rejected : int
        Accepted and rejected steps.
    """

    t: FloatArray
    y: FloatArray
    status: int
    message: str
    t_reached: float
    y_reached: FloatArray
    nfev: int
    n_accepted: int
    n_rejected: int

    @property
    def success(self) -> bool:
        """True if the whole span was integrated."""
        return self.status == 1


def _check_tolerances(rtol: float, atol: float) -> tuple[float, float]:
    try:
        r = float(rtol)
        a = float(atol)
    except (TypeError, ValueError) as err:
        raise ParameterError("`rtol` and `atol` must be numbers") from err
    if not (1e-15 <= r < 1.0):
        raise ParameterError(f"`rtol` must be in [1e-15, 1); got {r:g}")
    if not (0.0 < a < math.inf):
        raise ParameterError(f"`atol` must be positive and finite (> 0); got {a:g}")
    return r, a


def check_budget(max_steps: object, max_wall_time: object) -> tuple[int, float]:
    """Checked step budget (int >= 1) and wall-clock budget [s] (> 0, inf = none).

    Raises
    ------
    ParameterError
        A budget that is not a positive number (``max_steps`` a positive integer).
    """
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer):
        raise ParameterError(
            f"`max_steps` must be a positive integer; got {max_steps!r}"
        )
    if max_steps < 1:
        raise ParameterError(f"`max_steps` must be >= 1; got {max_steps}")
    if max_wall_time is None:
        return int(max_steps), math.inf
    try:
        wall = float(max_wall_time)  # type: ignore[arg-type]
    except (TypeError, ValueError) as err:
        raise ParameterError(
            f"`max_wall_time` must be a number of seconds; got {max_wall_time!r}"
        ) from err
    if not wall > 0.0:
        raise ParameterError(f"`max_wall_time` must be > 0 s; got {wall:g}")
    return int(max_steps), wall


class SampleGrid:
    """Output times, generated a block at a time (long runs never hold them all).

    Either explicit times (``times``) or the uniform grid ``t_i = i / rate``,
    ``i = 0 .. n_uniform - 1``, followed by ``end`` when it is given (a duration that
    is not a whole number of sample periods). :meth:`block` gives the same values as
    slicing the whole array (``np.arange(n) / rate`` divides each integer alike).

    Parameters
    ----------
    times : array_like, shape (n_t,), optional
        Explicit output times [s].
    rate : float
        Samples per second [Hz] of the uniform grid (without ``times``).
    n_uniform : int
        Number of uniform samples.
    end : float, optional
        A last sample [s] after the uniform ones.
    """

    def __init__(
        self,
        times: ArrayLike | None = None,
        *,
        rate: float = 0.0,
        n_uniform: int = 0,
        end: float | None = None,
    ) -> None:
        self._times = (
            None
            if times is None
            else np.ascontiguousarray(np.asarray(times, dtype=np.float64).ravel())
        )
        self.rate = float(rate)
        self.n_uniform = int(n_uniform)
        self.end = end
        self.size = (
            self._times.size
            if self._times is not None
            else self.n_uniform + (end is not None)
        )

    def block(self, i0: int, i1: int) -> FloatArray:
        """The times of samples ``i0 <= i < i1`` [s], a new float64 array."""
        i1 = min(i1, self.size)
        if self._times is not None:
            return self._times[i0:i1].copy()
        te = np.arange(i0, min(i1, self.n_uniform)) / self.rate
        if self.end is not None and i1 > self.n_uniform:
            te = np.append(te, self.end)
        return np.ascontiguousarray(te, dtype=np.float64)

    def first(self) -> float:
        """The first sample time [s]."""
        return self._time(0)

    def last(self) -> float:
        """The last sample time [s]."""
        return self._time(self.size - 1)

    def _time(self, i: int) -> float:
        """Sample ``i``'s time [s], the value :meth:`block` gives (no array: a run
        probes its first and last times)."""
        if self._times is not None:
            return float(self._times[i])
        if i >= self.n_uniform and self.end is not None:
            return float(self.end)
        return i / self.rate  # float division, as np.arange(n) / rate


class RunSetup(NamedTuple):
    """Checked arguments of a run (see :func:`prepare_run`)."""

    t_eval: FloatArray
    y: FloatArray
    t0: float
    t1: float
    stops: FloatArray
    rtol: float
    atol: float
    h_max: float
    first_step: float


def prepare_run(
    t_eval: ArrayLike,
    y0: ArrayLike,
    t_span: tuple[float, float] | None,
    stops: ArrayLike,
    rtol: float,
    atol: float,
    max_step: float,
    first_step: float | None,
) -> RunSetup:
    """Check and convert the arguments shared by the compiled integrators.

    ``stops`` of the result ends with ``t1``; ``first_step`` is 0 for "choose".

    Raises
    ------
    ParameterError
        Any argument out of range, with a one-line message.
    """
    rtol, atol = _check_tolerances(rtol, atol)
    te = np.ascontiguousarray(np.asarray(t_eval, dtype=np.float64).ravel())
    y = np.array(y0, dtype=np.float64).ravel()
    if te.size == 0:
        raise ParameterError("`t_eval` must hold at least one time")
    if not (np.isfinite(te).all() and (te[1:] >= te[:-1]).all()):
        raise ParameterError("`t_eval` must be finite and non-decreasing")
    if not np.isfinite(y).all():
        raise ParameterError("`y0` must be finite")
    t0, t1 = (float(te[0]), float(te[-1])) if t_span is None else map(float, t_span)
    if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
        raise ParameterError(
            f"`t_span` must be finite with end > start; got ({t0:g}, {t1:g})"
        )
    if te[0] < t0 or te[-1] > t1:
        raise ParameterError("`t_eval` must lie inside `t_span`")
    st = np.asarray(stops, dtype=np.float64).ravel()
    if st.size and (np.any(np.diff(st) <= 0) or st[0] <= t0 or st[-1] >= t1):
        raise ParameterError(
            "`stops` must be strictly increasing and strictly inside `t_span`"
        )
    stops_all = np.concatenate((st, (t1,)))
    h_max = float(max_step)
    if not h_max > 0.0:
        raise ParameterError(f"`max_step` must be > 0; got {h_max:g}")
    fs = 0.0 if first_step is None else float(first_step)
    if first_step is not None and not fs > 0.0:
        raise ParameterError(f"`first_step` must be > 0; got {fs:g}")
    return RunSetup(te, y, t0, t1, stops_all, rtol, atol, h_max, fs)


def budget_message(status: int, t: float, max_steps: int, max_wall_time: float) -> str:
    """The message of a run stopped by its budget (status -3 or -5) at time ``t``."""
    if status == -3:
        return (
            f"the step budget of {max_steps} steps was exhausted at t = {t:.6g} s "
            "(the solution runs away or is too stiff for the method)"
        )
    return (
        f"the wall-clock budget of {max_wall_time:g} s was exhausted at t = {t:.6g} s"
    )


def finish_run(
    state: FloatArray,
    te: FloatArray,
    out: FloatArray,
    y: FloatArray,
    *,
    max_steps: int | None = None,
    max_wall_time: float = math.inf,
) -> IntegrationResult:
    """The :class:`IntegrationResult` of a compiled run from its state vector.

    ``state[:8]`` = [t, h, i_next, seg, nfev, n_accepted, n_rejected, status];
    ``max_steps`` and ``max_wall_time`` name the budget in the message of a run
    that exhausted it.
    """
    status = int(state[7])
    if status == 0 and int(state[2]) >= te.size:
        status = 1
    n_filled = int(state[2])
    message = STATUS_MESSAGES[status]
    if status == -5 or (status == -3 and max_steps is not None):
        message = budget_message(status, float(state[0]), max_steps or 0, max_wall_time)
    return IntegrationResult(
        t=te[:n_filled].copy(),
        y=out[:n_filled],
        status=status,
        message=message,
        t_reached=float(state[0]),
        y_reached=y.copy(),
        nfev=int(state[4]),
        n_accepted=int(state[5]),
        n_rejected=int(state[6]),
    )
