"""Compiled adaptive DOP853 method (Hairer's 8(5,3) pair, 7th-order dense output).

The step-size control is that of Hairer's DOP853 as implemented in SciPy's
``solve_ivp(method="DOP853")``: the local error is the blended 5th/3rd-order
estimate measured in the RMS norm against ``atol + rtol * max(|y|, |y_new|)``, the
step changes by ``0.9 err^(-1/8)`` clipped to [0.2, 10] (no growth right after a
rejection), and the first step is chosen by Hairer's heuristic (Solving ODEs I,
sec. II.4). Samples come from the method's 7th-order dense output, so the requested
output times never constrain the steps. Only the ``stops`` (the end of the span and
the kinks or jumps of piecewise-linear inputs) clip a step; the right-hand side is
told which interval between stops it is in, so an input that jumps at a stop is
integrated exactly on each side.

The Butcher tableau is imported at run time from
``scipy.integrate._ivp.dop853_coefficients`` (Hairer's coefficients), not copied.

A right-hand side is a numba-jitted function ``rhs(t, y, seg, data, out)`` that
writes ``dy/dt`` into ``out``; :func:`make_integrator` compiles the method around
one such function; the run loop, budget and result are those of
:mod:`flexarm.simulation._driver`. Three hooks (``_frame_step``, ``_frame_end``,
``_frame_sample``), no-ops here, let a method whose variables live in a frame that
moves with the steps (the modal integrator, :mod:`flexarm.simulation.modal`) map
the end of each step, its divergence check and the dense samples; plain DOP853 is
unchanged by them, step for step.

References
----------
E. Hairer, S. P. Norsett, G. Wanner, *Solving Ordinary Differential Equations I:
Nonstiff Problems*, 2nd ed., Springer 1993, sec. II.5 and II.6 (DOP853).
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import sys
from collections.abc import Callable, Sequence
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from flexarm._jit import njit
from flexarm._typing import FloatArray
from flexarm.simulation import _driver
from flexarm.simulation._driver import (  # compiled per rhs (compile_around)
    _advance,
    _initial_step,
    _rms,  # noqa: F401
    fill_reached,  # noqa: F401 (called by _advance)
)

__all__ = ["Dop853Integrator", "dop853_coefficients", "make_integrator"]

_MIN_FACTOR = 0.2
_N_STAGES = 12
_N_STAGES_EXTENDED = 16
_EXPONENT = -1.0 / 8.0  # error estimate of order 7


def dop853_coefficients() -> tuple[FloatArray, ...]:
    """Hairer's DOP853 tableau, read from SciPy at run time.

    Returns
    -------
    tuple of ndarray
        ``(A (16, 16), B (12,), C (16,), E3 (13,), E5 (13,), D (4, 16))``, float64,
        C-contiguous: stage matrix, weights, nodes, the two error estimators and the
        dense-output coefficients (the last four rows of ``A`` and ``C`` are the extra
        stages of the dense output).
    """
    return tuple(a.copy() for a in _tableau())


@cache
def _tableau() -> tuple[FloatArray, ...]:
    """:func:`dop853_coefficients`, read once per process and shared by every run
    (reading the file costs about 0.3 ms, a tenth of a short run; issue 11 goal 2):
    the compiled steps only read them, and nothing else may write them (a read-only
    array would be another type to the compiled code)."""
    c = _scipy_dop853_module()
    return tuple(
        np.ascontiguousarray(np.asarray(a, dtype=np.float64))
        for a in (c.A, c.B, c.C, c.E3, c.E5, c.D)
    )


def _scipy_dop853_module() -> Any:
    # The coefficient file needs only numpy; loading it by path skips the ~0.6 s
    # that importing the scipy.integrate package costs a cold `flexarm simulate`.
    name = "scipy.integrate._ivp.dop853_coefficients"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.find_spec("scipy")
    if spec is not None and spec.submodule_search_locations:
        path = Path(next(iter(spec.submodule_search_locations)))
        path = path / "integrate" / "_ivp" / "dop853_coefficients.py"
        file_spec = importlib.util.spec_from_file_location("_flexarm_dop853", path)
        if path.is_file() and file_spec is not None and file_spec.loader is not None:
            module = importlib.util.module_from_spec(file_spec)
            file_spec.loader.exec_module(module)
            return module
    return importlib.import_module(name)


# ---------------------------------------------------------------- compiled parts
def _dop853_step(
    begin, state, y, f, t_eval, out, i_stop, stops, t0, t_bound, rtol, atol, h_max,
    first_step, max_steps, y_limit, data, A, B, C, E3, E5, D, F, y_old,
):  # pragma: no cover - compiled  # fmt: skip
    """A chunk of a run, after its start if ``begin``: the method's one compiled
    entry (:class:`~flexarm.simulation._driver.Integrator`). It advances until
    samples ``< i_stop`` are filled or the run ends or fails.

    A step fills every sample it covers, also those at or past ``i_stop``; samples
    before the current time that are still empty (a new block of output times,
    :meth:`~flexarm.simulation._driver.Integrator.run`) are filled first from the
    last step's dense output.

    ``state`` (float64, 11) = [t, h_abs, i_next, seg, nfev, n_accepted, n_rejected,
    status, t_old, h_old, dense]: ``t_old``, ``h_old`` the start and size of the last
    step, ``dense`` 1 if its dense output ``F`` (7, n) about ``y_old`` (n) was
    formed; ``y``, ``f`` (n,) are the current state and derivative (updated in place);
    ``out`` (n_t, n) receives the samples; ``stops`` (n_seg,) ascending, last = t_end.
    """
    if begin:
        _dop853_start(y, f, t0, t_bound, rtol, atol, h_max, first_step, data, state)
    n = y.shape[0]
    n_t = t_eval.shape[0]
    if state[10] != 0.0:
        i_next = int(state[2])
        while i_next < n_t and t_eval[i_next] < state[0]:
            _dense_sample(
                out, i_next, t_eval[i_next], state[8], state[9], y_old, F, data
            )
            i_next += 1
        state[2] = i_next
    t, h_abs, i_next, seg, nfev, n_acc, n_rej = _driver.resume(
        state, out, t_eval, i_stop, y
    )
    status = 0
    K = np.empty((_N_STAGES_EXTENDED, n))
    y_new = np.empty(n)
    ytmp = np.empty(n)
    y_end = np.empty(n)  # y_new in the next step's frame (_frame_end)
    t_old = state[8]
    h_old = state[9]
    dense = state[10]

    h = h_abs  # the step and its end, of the trial below
    t_new = t
    while i_next < i_stop:
        status, t_stop, h_abs, min_step, _ = _driver.begin_step(
            t, h_abs, h_max, n_acc + n_rej, max_steps, stops, seg
        )
        if status != 0:
            break
        nonfinite = False
        rejected = False
        accepted = False
        while not accepted:
            status, t_new, h = _driver.trial_step(t, h_abs, t_stop, min_step, nonfinite)
            if status != 0:
                break
            h_abs = abs(h)
            # Runge-Kutta stages; K[0] = f (first same as last)
            for k in range(n):
                K[0, k] = f[k]
            _stages(K, 1, _N_STAGES, t, h, y, ytmp, seg, data, A, C)
            for k in range(n):
                acc = 0.0
                for r in range(_N_STAGES):
                    acc += B[r] * K[r, k]
                y_new[k] = y[k] + h * acc
            _rhs(t_new, y_new, seg, data, K[_N_STAGES])
            nfev += _N_STAGES
            finite = _driver.all_finite(y_new) and _driver.all_finite(K[_N_STAGES])
            # blended error estimate of DOP853
            e5 = 0.0
            e3 = 0.0
            for k in range(n):
                sc = atol + max(abs(y[k]), abs(y_new[k])) * rtol
                a5 = 0.0
                a3 = 0.0
                for r in range(_N_STAGES + 1):
                    a5 += E5[r] * K[r, k]
                    a3 += E3[r] * K[r, k]
                e5 += (a5 / sc) * (a5 / sc)
                e3 += (a3 / sc) * (a3 / sc)
            if e5 == 0.0 and e3 == 0.0:
                error_norm = 0.0
            else:
                error_norm = h_abs * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if not finite or not math.isfinite(error_norm):
                # a non-finite trial step is treated as a large error: retry smaller
                nonfinite = True
                h_abs *= _MIN_FACTOR
                rejected = True
                n_rej += 1
                continue
            nonfinite = False
            accepted = error_norm < 1.0
            h_abs *= _driver.step_factor(error_norm, _EXPONENT, rejected)
            if not accepted:
                rejected = True
                n_rej += 1
        if status != 0:
            break
        n_acc += 1
        for k in range(n):
            y_end[k] = y_new[k]
        _frame_end(h, y_end, data)
        if _driver.exceeds(y_end, y_limit):
            status = -4
            break
        # dense output for all samples strictly inside (t, t_new), past i_stop too
        dense = 0.0
        if i_next < n_t and t_eval[i_next] < t_new:
            dense = 1.0
            t_old = t
            h_old = h
            last = _N_STAGES_EXTENDED
            _stages(K, _N_STAGES + 1, last, t, h, y, ytmp, seg, data, A, C)
            nfev += _N_STAGES_EXTENDED - _N_STAGES - 1
            for k in range(n):
                dy = y_new[k] - y[k]
                F[0, k] = dy
                F[1, k] = h * K[0, k] - dy
                F[2, k] = 2.0 * dy - h * (K[_N_STAGES, k] + K[0, k])
                for p in range(4):
                    acc = 0.0
                    for r in range(_N_STAGES_EXTENDED):
                        acc += D[p, r] * K[r, k]
                    F[3 + p, k] = h * acc
                y_old[k] = y[k]
            while i_next < n_t and t_eval[i_next] < t_new:
                _dense_sample(out, i_next, t_eval[i_next], t, h, y, F, data)
                i_next += 1
        _frame_step(t_new, h, y_new, K[_N_STAGES], data)
        t = t_new
        i_next, seg, status, n_f = _advance(
            t, y, f, y_new, K[_N_STAGES], out, t_eval, i_next, stops, seg, data
        )
        nfev += n_f
        if status != 0:
            break
    _driver.store_state(
        state, t, h_abs, i_next, seg, nfev, n_acc, n_rej, status, n_t, stops[-1]
    )
    state[8] = t_old
    state[9] = h_old
    state[10] = dense


def _dense_sample(out, i, t_sample, t, h, y, F, data):  # pragma: no cover - compiled
    """``out[i] = y(t_sample)`` from the dense output ``F`` (7, n) of the step ``h``
    from ``(t, y)`` (Hairer's DOP853 continuous extension, order 7), then out of the
    step's frame (``_frame_sample``; ``data`` of the right-hand side)."""
    x = (t_sample - t) / h
    for k in range(y.shape[0]):
        v = 0.0
        for p in range(7):
            v += F[6 - p, k]
            if p % 2 == 0:
                v *= x
            else:
                v *= 1.0 - x
        out[i, k] = y[k] + v
    _frame_sample(out, i, t_sample - t, data)


def _stages(K, first, last, t, h, y, ytmp, seg, data, A, C):  # pragma: no cover
    """The stages ``first <= s < last`` of a step ``h`` from ``(t, y)`` into ``K[s]``.

    Each from those before it: ``K[s] = f(t + C[s] h, y + h sum_r A[s, r] K[r])``.
    """
    n = y.shape[0]
    for s in range(first, last):
        for k in range(n):
            acc = 0.0
            for r in range(s):
                acc += A[s, r] * K[r, k]
            ytmp[k] = y[k] + h * acc
        _rhs(t + C[s] * h, ytmp, seg, data, K[s])


def _dop853_start(y, f, t0, t_bound, rtol, atol, h_max, first_step, data, state):
    """Evaluate ``f`` at the start and choose the first step; fills ``state``."""
    seg = np.int64(0)  # typed as in a chunk: one compile of the right-hand side
    _rhs(t0, y, seg, data, f)
    if first_step > 0.0:
        h = min(first_step, h_max)
    else:
        h = _initial_step(t0, y, f, t_bound, rtol, atol, h_max, seg, data, 7)
    state[0] = t0
    state[1] = h
    state[2] = 0.0
    state[3] = 0.0
    state[4] = 2.0 if first_step <= 0.0 else 1.0
    state[5] = 0.0
    state[6] = 0.0
    state[7] = 0.0
    state[8] = 0.0
    state[9] = 0.0
    state[10] = 0.0


def _rhs(t, y, seg, data, out):  # pragma: no cover - placeholder, replaced per compile
    raise NotImplementedError


@njit(cache=True)
def _frame_step(t_new, h, y_new, f_new, data):  # pragma: no cover - compiled
    """The frame hook after an accepted step ``h`` to ``t_new`` (none: a no-op).

    A method whose variables are taken in a frame based at each step's start (a
    Lawson method, :mod:`flexarm.simulation.modal`) maps the step's end state
    ``y_new`` and derivative ``f_new`` (n,) into the next step's frame here
    (:func:`make_integrator`, ``frame``).
    """


@njit(cache=True)
def _frame_end(h, y_end, data):  # pragma: no cover - compiled
    """The frame hook of an accepted step ``h``: ``y_end``, a copy of its end state,
    mapped into the next step's frame for the divergence check (none: a no-op)."""


@njit(cache=True)
def _frame_sample(out, i, tau, data):  # pragma: no cover - compiled
    """The frame hook of the dense sample ``out[i]``, ``tau`` [s] past its step's
    start (none: a no-op; see :func:`_frame_step`)."""


class Dop853Integrator(_driver.Integrator):
    """The compiled DOP853 integrator for one right-hand side.

    Build it with :func:`make_integrator`; :meth:`run` is
    :meth:`flexarm.simulation._driver.Integrator.run`.
    """

    #: ``[t, h_abs, i_next, seg, nfev, n_accepted, n_rejected, status, t_old,
    #: h_old, dense]`` (see ``_dop853_step``).
    n_state = 11

    def _workspace(self, n: int) -> tuple[Any, ...]:
        # the coefficients, then the last step's dense output F (7, n) and its y
        return (*_tableau(), np.zeros((7, n)), np.zeros(n))


_NAMESPACE = globals()
_COMPILED_NAMES = (
    "_rms", "_initial_step", "_advance", "_stages", "_dense_sample", "_dop853_start",
    "_dop853_step",
)  # fmt: skip
_INLINE = (
    "_rms", "_initial_step", "_advance", "_stages", "_dense_sample", "_dop853_start",
)  # fmt: skip


def make_integrator(
    rhs: Callable[..., Any],
    *,
    cache: bool = False,
    depends: Sequence[str] = (),
    frame: tuple[Callable[..., Any], ...] | None = None,
) -> Dop853Integrator:
    """Compile the DOP853 integrator around a jitted right-hand side.

    Parameters
    ----------
    rhs : numba dispatcher
        ``rhs(t, y, seg, data, out)`` writing ``dy/dt`` (n,) into ``out``; a
        module-level function.
    cache : bool
        Cache the machine code on disk (numba ``cache=True``). The cache entry is
        named after ``rhs`` and a hash of its source, the integrator's modules and
        the files in ``depends``, so that editing any of them never reuses stale
        machine code (numba itself only watches the file of the cached function).
    depends : sequence of str
        Source files ``rhs`` calls into (for the cache key).
    frame : (frame_step, frame_end, frame_sample), optional
        Jitted hooks of a method whose variables live in a frame based at each
        step's start (signatures of ``_frame_step``, ``_frame_end`` and
        ``_frame_sample``; their
        module belongs in ``depends``); default none: plain DOP853.

    Returns
    -------
    Dop853Integrator
        Reused for the same ``rhs``.
    """
    namespace = _NAMESPACE
    if frame is not None:
        hooks = ("_frame_step", "_frame_end", "_frame_sample")
        namespace = {**_NAMESPACE, **dict(zip(hooks, frame, strict=True))}
    integrator: Dop853Integrator = _driver.compiled_method(
        Dop853Integrator, rhs, namespace, _COMPILED_NAMES, inline=_INLINE, cache=cache,
        depends=depends,
    )  # fmt: skip
    return integrator
