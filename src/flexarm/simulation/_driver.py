"""The run loop shared by the compiled integrators, with its step and time budgets.

A method (:mod:`flexarm.simulation.dop853`, :mod:`flexarm.simulation.radau`) is a
pair of routines around one right-hand side ``rhs(t, y, seg, data, out)`` (``seg``
is the index of the current interval between stops, ``data`` any
numba-compatible object):

* ``start(y, f, t0, t1, rtol, atol, h_max, first_step, data, state, ...)``
  evaluates ``f`` at the start and chooses the first step;
* ``step(begin, state, y, f, t_eval, out, i_stop, stops, t0, t1, rtol, atol,
  h_max, first_step, max_steps, y_limit, data, *workspace)``, the method's one
  compiled entry, calls ``start`` if ``begin`` (the run's first call: one call of
  the entry less per run), then advances until the samples ``< i_stop`` are
  filled, the span ends, the run fails or ``max_steps`` steps (accepted +
  rejected) have been taken, filling ``out`` from the method's dense output (a
  chunk of the run);

``start`` inlined into ``step``: a run loads (or, the first time, compiles) one
library with one copy of the model kernel, not two (start-up, issue 11 goal 5).
The chunk is the entry's own body, not a function inlined into it: numba inlines by
copying the callee's IR, which for the chunk cost seconds of the first run's
compile.

Both keep the run in a float64 ``state`` vector whose first eight entries are
``[t, h_abs, i_next, seg, nfev, n_accepted, n_rejected, status]``; a chunk resumes
exactly where the last one stopped, so the step sequence depends neither on the
number of chunks nor on the budget checks between them. :class:`Integrator` owns
the loop: argument checks (:func:`prepare_run`), the chunks, the step and
wall-clock budgets, progress callbacks and the
:class:`~flexarm.simulation._base.IntegrationResult`.

The compiled helpers here are the parts of a chunk both methods share: the RMS norm,
Hairer's first-step heuristic, the classic step-size controller, the sample filling,
reading and writing the state vector, the bounds of a step and of a trial step, and
the move to the end of an accepted step. Those that call the right-hand side
(``_initial_step``, ``_advance``) are compiled with the method per right-hand side
(:func:`compiled_method`, :func:`~flexarm.simulation._jit.compile_around`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from flexarm._jit import njit
from flexarm._typing import ArrayLike, FloatArray
from flexarm.simulation._base import (
    IntegrationResult,
    RunSetup,
    SampleGrid,
    check_budget,
    finish_run,
    prepare_run,
)
from flexarm.simulation._jit import compile_around

__all__ = [
    "DEFAULT_MAX_STEPS",
    "Integrator",
    "all_finite",
    "begin_step",
    "compiled_method",
    "exceeds",
    "fill_reached",
    "resume",
    "step_factor",
    "store_state",
    "trial_step",
]

#: Default step budget of :meth:`Integrator.run` (accepted + rejected steps).
DEFAULT_MAX_STEPS = 50_000_000

# Step-size control constants of Hairer's DOP853 and SciPy's implementation of it.
_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
# Steps per compiled call while a wall-clock budget is watched: from the first value,
# doubled while a call lasts under half of _CHECK_EVERY seconds.
_FIRST_QUANTUM = 64
_CHECK_EVERY = 0.2  # [s]


# ---------------------------------------------------------------- compiled parts
def _rhs(t, y, seg, data, out):  # pragma: no cover - placeholder, replaced per compile
    raise NotImplementedError


def _rms(x):  # pragma: no cover - compiled
    s = 0.0
    for v in x:
        s += v * v
    return math.sqrt(s / x.shape[0])


def _initial_step(t0, y0, f0, t_bound, rtol, atol, h_max, seg, data, order):
    # Hairer's heuristic (select_initial_step of SciPy) for an error estimator of
    # the given order (7 for DOP853, 3 for Radau IIA).
    n = y0.shape[0]
    scale = atol + np.abs(y0) * rtol
    d0 = _rms(y0 / scale)
    d1 = _rms(f0 / scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, t_bound - t0)
    y1 = y0 + h0 * f0
    f1 = np.empty(n)
    _rhs(t0 + h0, y1, seg, data, f1)
    d2 = _rms((f1 - f0) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1.0))
    return min(100.0 * h0, h1, t_bound - t0, h_max)


def _advance(t, y, f, y_new, f_new, out, t_eval, i_next, stops, seg, data):
    """Move the run to the end ``t`` of an accepted step.

    Copies ``y_new``, ``f_new`` (n,) into ``y``, ``f``, fills the samples reached
    and, at the stop ``stops[seg]``, enters the next interval, whose input may
    differ: ``f`` is evaluated again there. Returns ``(i_next, seg, status, nfev)``:
    status 1 at the end of the span (else 0), ``nfev`` the evaluations made (0 or 1).
    """
    for k in range(y.shape[0]):
        y[k] = y_new[k]
        f[k] = f_new[k]
    i_next = fill_reached(out, t_eval, i_next, t_eval.shape[0], t, y)
    if t < stops[seg]:
        return i_next, seg, 0, 0
    if seg + 1 >= stops.shape[0]:
        return i_next, seg, 1, 0
    _rhs(t, y, seg + 1, data, f)
    return i_next, seg + 1, 0, 1


@njit(cache=True)
def resume(state, out, t_eval, i_stop, y):  # pragma: no cover - compiled
    """Resume a run in a chunk: read its position, fill the samples at its time.

    Returns ``(t, h_abs, i_next, seg, nfev, n_accepted, n_rejected)`` from
    ``state[:7]``, ``i_next`` past the samples ``< i_stop`` at ``t`` (the initial
    time or a stop), which take ``y``.
    """
    t = state[0]
    i_next = fill_reached(out, t_eval, int(state[2]), i_stop, t, y)
    return (
        t, state[1], i_next, int(state[3]), int(state[4]), int(state[5]),
        int(state[6]),
    )  # fmt: skip


@njit(cache=True)
def store_state(
    state, t, h_abs, i_next, seg, nfev, n_acc, n_rej, status, n_t, t_end
):  # pragma: no cover - compiled
    """Write the run's position and ``status`` into ``state[:8]`` after a chunk.

    A run that is still going (status 0) but has filled all ``n_t`` samples and
    reached ``t_end`` [s] is done: status 1.
    """
    if status == 0 and i_next >= n_t and t >= t_end:
        status = 1
    state[0] = t
    state[1] = h_abs
    state[2] = i_next
    state[3] = seg
    state[4] = nfev
    state[5] = n_acc
    state[6] = n_rej
    state[7] = status


@njit(cache=True)
def begin_step(t, h_abs, h_max, n_taken, max_steps, stops, seg):  # pragma: no cover
    """The start of a step from ``t`` [s]: the step budget, the stop ahead, the bounds.

    Returns ``(status, t_stop, h_abs, min_step, clipped)``: status -3 once
    ``n_taken >= max_steps`` steps were taken (else 0); ``t_stop = stops[seg]``, the
    stop the step may not pass; the step size clipped to ``[min_step, h_max]``, with
    ``min_step`` ten units in the last place of ``t`` (the round-off limit), and
    whether it was clipped.
    """
    t_stop = stops[seg]
    if n_taken >= max_steps:
        return -3, t_stop, h_abs, 0.0, False
    min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
    if h_abs > h_max:
        return 0, t_stop, h_max, min_step, True
    if h_abs < min_step:
        return 0, t_stop, min_step, min_step, True
    return 0, t_stop, h_abs, min_step, False


@njit(cache=True)
def trial_step(t, h_abs, t_stop, min_step, nonfinite):  # pragma: no cover - compiled
    """``(status, t_new, h)``: a trial step of ``h_abs`` from ``t``, cut at ``t_stop``.

    Status -1 (or -2 after a ``nonfinite`` trial) once ``h_abs`` has fallen below
    ``min_step`` [s], the round-off limit; else 0, ``h = t_new - t`` [s].
    """
    if h_abs < min_step:
        return -2 if nonfinite else -1, t, 0.0
    t_new = t + h_abs
    if t_new >= t_stop:
        t_new = t_stop
    return 0, t_new, t_new - t


@njit(cache=True)
def all_finite(x):  # pragma: no cover - compiled
    """True if every entry of ``x`` is finite."""
    for v in x:
        if not math.isfinite(v):
            return False
    return True


@njit(cache=True)
def step_factor(error_norm, exponent, rejected):  # pragma: no cover - compiled
    """Classic step-size controller: the factor ``0.9 err^exponent`` for the next step.

    Clipped to [0.2, 10], and to at most 1 right after a rejection (Hairer, Solving
    ODEs I, sec. II.4); ``exponent = -1 / (q + 1)`` for an error estimate of order q.
    """
    if error_norm == 0.0:
        return 1.0 if rejected else _MAX_FACTOR
    factor = _SAFETY * error_norm**exponent
    if error_norm < 1.0:
        factor = min(_MAX_FACTOR, factor)
        if rejected:
            factor = min(1.0, factor)
        return factor
    return max(_MIN_FACTOR, factor)


@njit(cache=True)
def fill_reached(out, t_eval, i_next, i_end, t, y):  # pragma: no cover - compiled
    """Copy ``y`` into the samples ``i_next.. < i_end`` with ``t_eval <= t``.

    Returns the index of the next unfilled sample.
    """
    while i_next < i_end and t_eval[i_next] <= t:
        # element by element: a row assignment compiles numba's shape-mismatch
        # message (unicode formatting, ~7 s of the first run; out has y's length)
        for k in range(out.shape[1]):
            out[i_next, k] = y[k]
        i_next += 1
    return i_next


@njit(cache=True)
def exceeds(y, limit):  # pragma: no cover - compiled
    """True if any ``|y_k| > limit``."""
    for v in y:
        if abs(v) > limit:
            return True
    return False


class Integrator:
    """A compiled integrator for one right-hand side: the shared run loop.

    A method subclasses it and supplies its workspace (:meth:`_workspace`); build
    one with :func:`flexarm.simulation.dop853.make_integrator` or
    :func:`flexarm.simulation.radau.make_radau`. ``run`` may be called many times.

    Parameters
    ----------
    step : numba dispatcher
        The compiled entry of the method (module docstring).
    """

    #: Length of the state vector the compiled routines share.
    n_state = 8

    def __init__(self, step: Any) -> None:
        self._step = step

    def _check(self, run: RunSetup) -> None:
        """Method-specific argument checks (none by default)."""

    def _workspace(self, n: int) -> tuple[Any, ...]:
        """Arguments after ``data`` of the chunk routine, for a state of size n."""
        raise NotImplementedError

    def _finish(self, state: FloatArray) -> None:
        """Read method-specific counters from the state (none by default)."""

    def run(
        self,
        t_eval: ArrayLike | SampleGrid,
        y0: ArrayLike,
        *,
        data: Any = (),
        t_span: tuple[float, float] | None = None,
        stops: ArrayLike = (),
        rtol: float = 1e-8,
        atol: float = 1e-10,
        max_step: float = math.inf,
        first_step: float | None = None,
        max_steps: int = DEFAULT_MAX_STEPS,
        max_wall_time: float | None = None,
        y_limit: float = math.inf,
        n_chunks: int = 1,
        callback: Callable[[float], None] | None = None,
        block_size: int | None = None,
        on_block: Callable[[FloatArray, FloatArray], None] | None = None,
    ) -> IntegrationResult:
        """Integrate ``dy/dt = rhs(t, y, seg, data)`` and sample at ``t_eval``.

        Parameters
        ----------
        t_eval : array_like, shape (n_t,), or SampleGrid
            Output times [s], non-decreasing, inside ``t_span``.
        y0 : array_like, shape (n,)
            Initial state.
        data : object
            Passed unchanged to the right-hand side (numba-compatible).
        t_span : (float, float), optional
            Start and end [s]; default ``(t_eval[0], t_eval[-1])``.
        stops : array_like, shape (k,)
            Interior times [s] the steps must land on (kinks and jumps of the input);
            the right-hand side sees ``seg = i`` between stop ``i - 1`` and stop ``i``.
        rtol, atol : float
            Relative and absolute local-error tolerances (see the method's module).
        max_step : float
            Largest step allowed [s].
        first_step : float, optional
            First step [s]; default chosen by Hairer's heuristic.
        max_steps : int
            Step budget: stop (status -3) after this many steps, accepted and
            rejected; default :data:`DEFAULT_MAX_STEPS`.
        max_wall_time : float, optional
            Wall-clock budget [s]: stop (status -5) once the run has taken longer
            (checked every ~0.2 s; the steps do not depend on it); default none.
        y_limit : float
            Stop (status -4, diverged) when a step would give any ``|y_k| > y_limit``;
            the state and samples are kept up to the step before.
        n_chunks : int
            Integrate the samples in this many pieces, calling ``callback(t)`` after
            each (progress reporting); the step sequence does not depend on it.
        callback : callable, optional
            ``callback(t_reached)``.
        block_size : int, optional
            With ``on_block``: the samples are produced ``block_size`` at a time
            into one buffer of that size, and handed to ``on_block(t, y)`` (times
            (k,), states (k, n), valid only during the call) as each block is
            complete; the result then holds no samples. The steps, and every
            sample, are those of a run without blocks (a step that passes the end
            of a block fills the next block from its dense output).
        on_block : callable, optional
            The consumer of the blocks (see ``block_size``).

        Returns
        -------
        IntegrationResult
            Samples up to the point reached (none with ``on_block``); check
            ``success``.

        Raises
        ------
        ParameterError
            An argument out of range.
        """
        given = t_eval if isinstance(t_eval, SampleGrid) else None
        probe: ArrayLike = (
            t_eval if given is None else np.array([given.first(), given.last()])  # type: ignore[assignment]
        )
        run = prepare_run(probe, y0, t_span, stops, rtol, atol, max_step, first_step)
        grid = SampleGrid(run.t_eval) if given is None else given
        steps, wall = check_budget(max_steps, max_wall_time)
        self._check(run)
        y = run.y
        n = y.size
        n_t = grid.size
        f = np.empty(n)
        state = np.zeros(self.n_state)
        streamed = on_block is not None
        size = n_t if not streamed or block_size is None else max(1, int(block_size))
        size = min(size, n_t)
        # a block's buffer holds one sample more: the first of the next block, so
        # that a step decides on its dense output exactly as in one block
        # (each block's rows are set to NaN before it is filled)
        buffer = np.empty((size + (size < n_t), n))
        ws = self._workspace(n)
        t_start = time.perf_counter()
        k = max(1, min(int(n_chunks), n_t))
        bounds = (
            [n_t] if k == 1 else np.linspace(0, n_t, k + 1).round().astype(np.int64)[1:]
        )
        quantum = [_FIRST_QUANTUM]
        first = True  # the run's first call starts it
        te = buffer[:0, 0]
        out = buffer[:0]
        for i0 in range(0, n_t, size):
            i1 = min(i0 + size, n_t)
            carried = int(state[2]) - out.shape[0] + 1 if i0 else 0
            if carried > 0:  # the previous block filled this block's first sample
                row = out[-1].copy()
            te = grid.block(i0, i1 + 1 if i1 < n_t else i1)
            out = buffer[: te.size]
            out[:] = np.nan
            if carried > 0:
                out[0] = row
            state[2] = max(carried, 0)
            stops_here = [int(b) - i0 for b in bounds if i0 < b < i1] + [i1 - i0]
            for i_stop in stops_here:
                self._advance_to(
                    state,
                    y,
                    f,
                    te,
                    out,
                    i_stop,
                    run,
                    steps,
                    wall,
                    y_limit,
                    data,
                    ws,
                    t_start,
                    quantum,
                    begin=first,
                )
                first = False
                if callback is not None:
                    callback(float(state[0]))
                if state[7] < 0:
                    break
            if streamed and on_block is not None:
                last = i1 == n_t or state[7] < 0
                filled = int(state[2]) if last else min(int(state[2]), i1 - i0)
                on_block(te[:filled], out[:filled])
            if state[7] < 0:
                break
        self._finish(state)
        if streamed:
            # no samples in the result: they went to on_block
            done = state.copy()
            done[2] = 0.0
            return finish_run(
                done, te[:0], out[:0], y, max_steps=steps, max_wall_time=wall
            )
        return finish_run(state, te, out, y, max_steps=steps, max_wall_time=wall)

    def _advance_to(
        self,
        state: FloatArray,
        y: FloatArray,
        f: FloatArray,
        te: FloatArray,
        out: FloatArray,
        i_stop: int,
        run: RunSetup,
        steps: int,
        wall: float,
        y_limit: float,
        data: Any,
        ws: tuple[Any, ...],
        t_start: float,
        quantum: list[int],
        *,
        begin: bool = False,
    ) -> None:
        """Call the compiled chunk until the samples ``< i_stop`` of ``out`` are filled.

        Between calls the wall-clock budget is checked (the step budget is the
        compiled routine's); ``quantum[0]``, steps per call, doubles while calls are
        short. ``begin``: the first call starts the run (its first evaluation and
        step size) before its chunk.
        """
        while True:
            taken = int(state[5] + state[6])
            cap = steps if math.isinf(wall) else min(steps, taken + quantum[0])
            t_call = time.perf_counter()
            self._step(
                begin, state, y, f, te, out, int(i_stop), run.stops, run.t0, run.t1,
                run.rtol, run.atol, run.h_max, run.first_step, cap, float(y_limit),
                data, *ws,
            )  # fmt: skip
            begin = False
            if state[7] != -3 or cap >= steps:
                return
            # paused on the wall-clock check, not on the step budget
            state[7] = 0.0
            now = time.perf_counter()
            if now - t_start > wall:
                state[7] = -5.0
                return
            if now - t_call < 0.5 * _CHECK_EVERY:
                quantum[0] *= 2


_COMPILED: dict[Any, Integrator] = {}


def compiled_method(
    cls: type[Integrator],
    rhs: Callable[..., Any],
    namespace: dict[str, Any],
    names: Sequence[str],
    *,
    inline: Sequence[str],
    cache: bool,
    depends: Sequence[str],
) -> Any:
    """The method ``cls`` compiled around ``rhs``, reused for the same ``rhs``.

    ``names`` (callees first) end with the method's compiled entry (module
    docstring); they and ``inline``, ``cache``, ``depends`` are those of
    :func:`~flexarm.simulation._jit.compile_around`.
    """
    key = (cls, rhs, cache)
    if key not in _COMPILED:
        glb = compile_around(
            rhs, namespace, names, inline=inline, cache=cache, depends=depends
        )
        _COMPILED[key] = cls(glb[names[-1]])
    return _COMPILED[key]
