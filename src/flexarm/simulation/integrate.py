"""Compiled adaptive DOP853 integrator (Hairer's 8(5,3) pair, 7th-order dense output).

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
writes ``dy/dt`` into ``out``; ``seg`` is the index of the current interval between
stops and ``data`` any numba-compatible object. :func:`make_integrator` compiles the
integrator around one such function.

References
----------
E. Hairer, S. P. Norsett, G. Wanner, *Solving Ordinary Differential Equations I:
Nonstiff Problems*, 2nd ed., Springer 1993, sec. II.5 and II.6 (DOP853).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import inspect
import math
import sys
import types
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, NamedTuple

import numba
import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.exceptions import ParameterError

__all__ = [
    "STATUS_MESSAGES",
    "IntegrationResult",
    "Integrator",
    "RunSetup",
    "compile_around",
    "dop853_coefficients",
    "finish_run",
    "make_integrator",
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
}

# Step-size control constants of Hairer's DOP853 and SciPy's implementation of it.
_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_N_STAGES = 12
_N_STAGES_EXTENDED = 16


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


def _dop853_chunk(
    state,
    y,
    f,
    t_eval,
    out,
    i_stop,
    stops,
    rtol,
    atol,
    h_max,
    max_steps,
    y_limit,
    data,
    A,
    B,
    C,
    E3,
    E5,
    D,
):
    """Advance until samples ``< i_stop`` are filled or the run ends or fails.

    A step fills every sample it covers, also those at or past ``i_stop``.

    ``state`` (float64, 8) = [t, h_abs, i_next, seg, nfev, n_accepted, n_rejected,
    status]; ``y``, ``f`` (n,) are the current state and derivative (updated in place);
    ``out`` (n_t, n) receives the samples; ``stops`` (n_seg,) ascending, last = t_end.
    """
    n = y.shape[0]
    t = state[0]
    h_abs = state[1]
    i_next = int(state[2])
    seg = int(state[3])
    nfev = int(state[4])
    n_acc = int(state[5])
    n_rej = int(state[6])
    status = 0
    n_t = t_eval.shape[0]
    n_seg = stops.shape[0]
    K = np.empty((_N_STAGES_EXTENDED, n))
    y_new = np.empty(n)
    ytmp = np.empty(n)
    F = np.empty((7, n))
    err5 = np.empty(n)
    err3 = np.empty(n)

    # samples at the current time (the initial time or a stop)
    while i_next < i_stop and t_eval[i_next] <= t:
        out[i_next, :] = y
        i_next += 1

    while i_next < i_stop:
        if n_acc + n_rej >= max_steps:
            status = -3
            break
        t_stop = stops[seg]
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > h_max:
            h_abs = h_max
        elif h_abs < min_step:
            h_abs = min_step
        rejected = False
        accepted = False
        error_norm = 0.0
        while not accepted:
            if h_abs < min_step:
                status = -1
                break
            t_new = t + h_abs
            if t_new >= t_stop:
                t_new = t_stop
            h = t_new - t
            h_abs = abs(h)
            # Runge-Kutta stages; K[0] = f (first same as last)
            for k in range(n):
                K[0, k] = f[k]
            for s in range(1, _N_STAGES):
                for k in range(n):
                    acc = 0.0
                    for r in range(s):
                        acc += A[s, r] * K[r, k]
                    ytmp[k] = y[k] + h * acc
                _rhs(t + C[s] * h, ytmp, seg, data, K[s])
            for k in range(n):
                acc = 0.0
                for r in range(_N_STAGES):
                    acc += B[r] * K[r, k]
                y_new[k] = y[k] + h * acc
            _rhs(t_new, y_new, seg, data, K[_N_STAGES])
            nfev += _N_STAGES
            finite = True
            for k in range(n):
                if not (math.isfinite(y_new[k]) and math.isfinite(K[_N_STAGES, k])):
                    finite = False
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
                err5[k] = a5 / sc
                err3[k] = a3 / sc
                e5 += err5[k] * err5[k]
                e3 += err3[k] * err3[k]
            if e5 == 0.0 and e3 == 0.0:
                error_norm = 0.0
            else:
                error_norm = h_abs * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if not finite or not math.isfinite(error_norm):
                # a non-finite trial step is treated as a large error: retry smaller
                h_abs *= _MIN_FACTOR
                rejected = True
                n_rej += 1
                continue
            if error_norm < 1.0:
                if error_norm == 0.0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * error_norm ** (-1.0 / 8.0))
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            else:
                h_abs *= max(_MIN_FACTOR, _SAFETY * error_norm ** (-1.0 / 8.0))
                rejected = True
                n_rej += 1
        if status != 0:
            break
        n_acc += 1
        over = False
        for k in range(n):
            if abs(y_new[k]) > y_limit:
                over = True
        if over:
            status = -4
            break
        # dense output for all samples strictly inside (t, t_new), past i_stop too
        if i_next < n_t and t_eval[i_next] < t_new:
            for s in range(_N_STAGES + 1, _N_STAGES_EXTENDED):
                for k in range(n):
                    acc = 0.0
                    for r in range(s):
                        acc += A[s, r] * K[r, k]
                    ytmp[k] = y[k] + h * acc
                _rhs(t + C[s] * h, ytmp, seg, data, K[s])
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
            while i_next < n_t and t_eval[i_next] < t_new:
                x = (t_eval[i_next] - t) / h
                for k in range(n):
                    v = 0.0
                    for p in range(7):
                        v += F[6 - p, k]
                        if p % 2 == 0:
                            v *= x
                        else:
                            v *= 1.0 - x
                    out[i_next, k] = y[k] + v
                i_next += 1
        t = t_new
        for k in range(n):
            y[k] = y_new[k]
            f[k] = K[_N_STAGES, k]
        while i_next < n_t and t_eval[i_next] <= t:
            out[i_next, :] = y
            i_next += 1
        if t >= t_stop:
            if seg + 1 >= n_seg:
                status = 1
                break
            # next interval between stops: its input may differ, re-evaluate f
            seg += 1
            _rhs(t, y, seg, data, f)
            nfev += 1
    if status == 0 and i_next >= n_t and t >= stops[n_seg - 1]:
        status = 1
    state[0] = t
    state[1] = h_abs
    state[2] = i_next
    state[3] = seg
    state[4] = nfev
    state[5] = n_acc
    state[6] = n_rej
    state[7] = status


def _start(y, f, t0, t_bound, rtol, atol, h_max, first_step, data, state):
    """Evaluate ``f`` at the start and choose the first step; fills ``state``."""
    _rhs(t0, y, 0, data, f)
    if first_step > 0.0:
        h = min(first_step, h_max)
    else:
        h = _initial_step(t0, y, f, t_bound, rtol, atol, h_max, 0, data, 7)
    state[0] = t0
    state[1] = h
    state[2] = 0.0
    state[3] = 0.0
    state[4] = 2.0 if first_step <= 0.0 else 1.0
    state[5] = 0.0
    state[6] = 0.0
    state[7] = 0.0


def _rhs(t, y, seg, data, out):  # pragma: no cover - placeholder, replaced per compile
    raise NotImplementedError


def _clone(func: Callable[..., Any], glb: dict[str, Any], suffix: str) -> Any:
    """A copy of ``func`` named ``<qualname>_<suffix>`` that resolves its globals in
    ``glb`` (the module of ``glb``)."""
    clone = types.FunctionType(
        func.__code__, glb, func.__name__, func.__defaults__, func.__closure__
    )
    clone.__qualname__ = f"{func.__qualname__}_{suffix}"
    clone.__module__ = glb["__name__"]
    return clone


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
    if not np.all(np.isfinite(te)) or np.any(np.diff(te) < 0):
        raise ParameterError("`t_eval` must be finite and non-decreasing")
    if not np.all(np.isfinite(y)):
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
    stops_all = np.ascontiguousarray(np.append(st, t1))
    h_max = float(max_step)
    if not h_max > 0.0:
        raise ParameterError(f"`max_step` must be > 0; got {h_max:g}")
    fs = 0.0 if first_step is None else float(first_step)
    if first_step is not None and not fs > 0.0:
        raise ParameterError(f"`first_step` must be > 0; got {fs:g}")
    return RunSetup(te, y, t0, t1, stops_all, rtol, atol, h_max, fs)


def finish_run(
    state: FloatArray, te: FloatArray, out: FloatArray, y: FloatArray
) -> IntegrationResult:
    """The :class:`IntegrationResult` of a compiled run from its state vector.

    ``state[:8]`` = [t, h, i_next, seg, nfev, n_accepted, n_rejected, status].
    """
    status = int(state[7])
    if status == 0 and int(state[2]) >= te.size:
        status = 1
    n_filled = int(state[2])
    return IntegrationResult(
        t=te[:n_filled].copy(),
        y=out[:n_filled],
        status=status,
        message=STATUS_MESSAGES[status],
        t_reached=float(state[0]),
        y_reached=y.copy(),
        nfev=int(state[4]),
        n_accepted=int(state[5]),
        n_rejected=int(state[6]),
    )


class Integrator:
    """The compiled DOP853 integrator for one right-hand side.

    Build it with :func:`make_integrator`; ``run`` may be called many times.

    Parameters
    ----------
    start, chunk : numba dispatchers
        The compiled start and chunk routines (internal).
    """

    #: Length of the state vector the compiled routines share (see _dop853_chunk).
    n_state = 8

    def __init__(self, start: Any, chunk: Any) -> None:
        self._start = start
        self._chunk = chunk

    def _check(self, run: RunSetup) -> None:
        """Method-specific argument checks (none for DOP853)."""

    def _workspace(self, n: int) -> tuple[Any, ...]:
        """Arguments after ``data`` of the chunk routine, for a state of size n."""
        return dop853_coefficients()

    def _start_args(self, workspace: tuple[Any, ...]) -> tuple[Any, ...]:
        """Arguments after ``state`` of the start routine."""
        return ()

    def _finish(self, state: FloatArray) -> None:
        """Read method-specific counters from the state (none for DOP853)."""

    def run(
        self,
        t_eval: ArrayLike,
        y0: ArrayLike,
        *,
        data: Any = (),
        t_span: tuple[float, float] | None = None,
        stops: ArrayLike = (),
        rtol: float = 1e-8,
        atol: float = 1e-10,
        max_step: float = math.inf,
        first_step: float | None = None,
        max_steps: int = 50_000_000,
        y_limit: float = math.inf,
        n_chunks: int = 1,
        callback: Callable[[float], None] | None = None,
    ) -> IntegrationResult:
        """Integrate ``dy/dt = rhs(t, y, seg, data)`` and sample at ``t_eval``.

        Parameters
        ----------
        t_eval : array_like, shape (n_t,)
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
            Relative and absolute local-error tolerances (see module docstring).
        max_step : float
            Largest step allowed [s].
        first_step : float, optional
            First step [s]; default chosen by Hairer's heuristic.
        max_steps : int
            Give up (status -3) after this many steps.
        y_limit : float
            Stop (status -4, diverged) when a step would give any ``|y_k| > y_limit``;
            the state and samples are kept up to the step before.
        n_chunks : int
            Integrate the samples in this many pieces, calling ``callback(t)`` after
            each (progress reporting); the step sequence does not depend on it.
        callback : callable, optional
            ``callback(t_reached)``.

        Returns
        -------
        IntegrationResult
            Samples up to the point reached; check ``success``.
        """
        run = prepare_run(t_eval, y0, t_span, stops, rtol, atol, max_step, first_step)
        self._check(run)
        y = run.y
        te = run.t_eval
        n = y.size
        f = np.empty(n)
        state = np.zeros(self.n_state)
        out = np.full((te.size, n), np.nan)
        ws = self._workspace(n)
        self._start(
            y, f, run.t0, run.t1, run.rtol, run.atol, run.h_max, run.first_step, data,
            state, *self._start_args(ws),
        )  # fmt: skip
        k = max(1, min(int(n_chunks), te.size))
        bounds = np.linspace(0, te.size, k + 1).round().astype(np.int64)[1:]
        for i_stop in bounds:
            self._chunk(
                state, y, f, te, out, int(i_stop), run.stops, run.rtol, run.atol,
                run.h_max, int(max_steps), float(y_limit), data, *ws,
            )  # fmt: skip
            if callback is not None:
                callback(float(state[0]))
            if state[7] < 0:
                break
        self._finish(state)
        return finish_run(state, te, out, y)


_NAMESPACE = globals()
_COMPILED: dict[Any, Integrator] = {}


def _fingerprint(rhs: Any, depends: Sequence[str]) -> str:
    """A short hash of the code the compiled integrator depends on."""
    h = hashlib.sha256()
    for path in (__file__, *depends):
        h.update(Path(path).read_bytes())
    py = getattr(rhs, "py_func", rhs)
    try:
        h.update(inspect.getsource(py).encode())
    except (OSError, TypeError):
        h.update(py.__code__.co_code)
    return h.hexdigest()[:10]


def jit_cached(func: Callable[..., Any], *, depends: Sequence[str] = ()) -> Any:
    """``numba.njit(cache=True)`` that never reuses stale machine code.

    numba checks only the source file of the cached function itself, so a cached
    function calling a jitted function of another module keeps the old callee after
    that module is edited. Here the cache entry is named after a hash of ``func``'s
    source and of the files in ``depends``; an edit gives a new entry.

    Parameters
    ----------
    func : function
        A plain module-level Python function (numba-compatible).
    depends : sequence of str
        Source files of the jitted functions it calls.

    Returns
    -------
    numba dispatcher
    """
    return numba.njit(cache=True)(
        _clone(func, func.__globals__, _fingerprint(func, depends))
    )


def make_integrator(
    rhs: Callable[..., Any],
    *,
    cache: bool = False,
    depends: Sequence[str] = (),
) -> Integrator:
    """Compile the DOP853 integrator around a jitted right-hand side.

    Parameters
    ----------
    rhs : numba dispatcher
        ``rhs(t, y, seg, data, out)`` writing ``dy/dt`` (n,) into ``out``; a
        module-level function.
    cache : bool
        Cache the machine code on disk (numba ``cache=True``). The cache entry is
        named after ``rhs`` and a hash of its source, this module and the files in
        ``depends``, so that editing any of them never reuses stale machine code
        (numba itself only watches the file of the cached function).
    depends : sequence of str
        Source files ``rhs`` calls into (for the cache key).

    Returns
    -------
    Integrator
        Reused for the same ``rhs``.
    """
    key = (rhs, cache)
    if key not in _COMPILED:
        glb = compile_around(
            rhs,
            _NAMESPACE,
            ("_rms", "_initial_step", "_start", "_dop853_chunk"),
            inline=("_rms", "_initial_step"),
            cache=cache,
            depends=depends,
        )
        _COMPILED[key] = Integrator(glb["_start"], glb["_dop853_chunk"])
    return _COMPILED[key]


def compile_around(
    rhs: Callable[..., Any],
    namespace: dict[str, Any],
    names: Sequence[str],
    *,
    inline: Sequence[str] = (),
    cache: bool = False,
    depends: Sequence[str] = (),
) -> dict[str, Any]:
    """Jit the functions ``names`` of ``namespace`` with ``_rhs`` bound to ``rhs``.

    Each function is cloned into a copy of ``namespace`` in which ``_rhs`` and the
    other names resolve to the compiled clones; a name missing from ``namespace`` is
    taken from this module. ``inline`` names are inlined at numba level into their
    callers: every separately compiled function that calls the right-hand side links
    (and LLVM re-optimises) the whole model kernel, so fewer of them compile faster.
    With ``cache`` the clones are named after ``rhs`` and a hash of its source, of
    ``namespace``'s module, this module and ``depends`` (see :func:`make_integrator`).

    Returns
    -------
    dict
        The namespace of the compiled clones.
    """
    glb = dict(namespace)
    glb["_rhs"] = rhs
    suffix = getattr(rhs, "__name__", "rhs")
    if cache:
        files = dict.fromkeys((namespace["__file__"], *depends))
        suffix = (
            f"{suffix}_{_fingerprint(rhs, tuple(f for f in files if f != __file__))}"
        )
    for name in names:
        source = namespace.get(name) or _NAMESPACE[name]
        how: Literal["always", "never"] = "always" if name in inline else "never"
        glb[name] = numba.njit(cache=cache, inline=how)(_clone(source, glb, suffix))
    return glb
