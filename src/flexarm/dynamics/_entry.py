"""The model's numba entry points, one definition for every kinematics.

``mass_matrix``, ``bias_forces``, ``gravity_forces``, ``model_terms``,
``forward_dynamics`` and ``forward_dynamics_into`` of the equations of motion
(MODEL.md §4)

    M(q) qdd + h(q, qd) + D qd + K q + g(q) = Q u

take the packed parameters of the model (``ArmModel.kernel_params``, a
:class:`~flexarm.dynamics._kernels.KernelParams`). The kinematics is data, not code:
two flags of the parameters, read by the one assembler
:func:`flexarm.dynamics._kernels._assemble`; so each entry point is compiled once,
for every kinematics.

Every entry point is ``@numba.njit(cache=True)``; the plain Python version is its
``.py_func`` (calling the compiled assembler). numba's disk cache checks only the
source file of the cached function, while these link the compiled kernels of
:mod:`flexarm.dynamics._kernels`; so the cache entries are named after a hash of the
source files (:data:`SOURCES`), and an edited kernel is never served stale.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np

from flexarm._aot import Entry
from flexarm._jit import njit
from flexarm.dynamics import _consistent, _kernels
from flexarm.dynamics._consistent import joint_positions, joint_positions_series
from flexarm.dynamics._kernels import (
    _G,
    _H,
    ROWS,
    STACK_TABLE,
    _assemble,
    _borrow,
    _forces_rows,
    _mirror,
    _solve_rows,
    _work_table,
)

__all__ = [
    "SOURCES",
    "bias_forces",
    "forward_dynamics",
    "forward_dynamics_into",
    "gravity_forces",
    "joint_positions",
    "joint_positions_series",
    "joint_positions_series_entry",
    "mass_matrix",
    "model_terms",
]

#: :func:`joint_positions_series` as called from Python (a solution's positions with
#: ``kinematics="consistent"``): built ahead of time when there is a build
#: (:mod:`flexarm._aot`), so that such a run's output imports no numba either.
joint_positions_series_entry = Entry(
    ("flexarm._aot", "dispatcher_of", _consistent.__name__, "joint_positions_series")
)

#: Source files the compiled entry points depend on (this one, the kernels').
SOURCES: tuple[str, ...] = (__file__, str(_kernels.__file__), str(_consistent.__file__))

_KEY = hashlib.sha256(b"".join(Path(f).read_bytes() for f in SOURCES)).hexdigest()[:10]


def _cached(func: Any) -> Any:
    """``numba.njit(cache=True)``, the cache entry named after :data:`SOURCES`."""
    func.__qualname__ = f"{func.__qualname__}_{_KEY}"
    return njit(cache=True)(func)


def _cached_inline(func: Any) -> Any:
    """:func:`_cached`, and inlined (numba IR) into its jitted callers."""
    func.__qualname__ = f"{func.__qualname__}_{_KEY}"
    return njit(cache=True, inline="always")(func)


@_cached_inline
def _terms(q, qd, params, want_h):
    """``(M, h, g)``, shapes (N, N) (symmetric), (N,), (N,); ``h`` zero unless
    ``want_h``."""
    N = q.shape[0]
    T = np.zeros((N + ROWS, N))
    every = np.ones(N, np.bool_)
    _assemble(q, qd, params.ints, params.real, T, every, want_h)
    M = T[:N]
    _mirror(M)
    return M, T[N + _H], T[N + _G]


@_cached
def mass_matrix(q, params):
    """Mass matrix ``M(q)`` [kg, kg m, kg m^2], shape (N, N), of (21).

    Parameters
    ----------
    q : ndarray, shape (N,)
        Generalised coordinates [rad, m].
    params : KernelParams
        Packed model parameters (``ArmModel.kernel_params``).
    """
    return _terms(q, np.zeros(q.shape[0]), params, False)[0]


@_cached
def bias_forces(q, qd, params):
    """Coriolis and centrifugal vector ``h(q, qd)`` [N m, N], shape (N,).

    ``h = dM/dt qd - 1/2 d(qd^T M qd)/dq`` (MODEL.md §4).
    """
    return _terms(q, qd, params, True)[1]


@_cached
def gravity_forces(q, params):
    """Gravity vector ``g(q) = dV_g/dq`` [N m, N], shape (N,); zero without gravity."""
    return _terms(q, np.zeros(q.shape[0]), params, False)[2]


@_cached
def model_terms(q, qd, params):
    """``(M, h, g)`` in one pass; shapes (N, N), (N,), (N,)."""
    return _terms(q, qd, params, True)


@_cached
def forward_dynamics(q, qd, u, free, params):
    """Accelerations ``qdd`` [rad/s^2, m/s^2], shape (N,), of the free coordinates.

    Solves ``M_ff qdd_f = (Q u - h - D qd - K q - g)_f`` by Cholesky; held coordinates
    (``free[k]`` False) get ``qdd_k = 0`` (their rows become constraints).

    Parameters
    ----------
    q, qd : ndarray, shape (N,)
        Coordinates [rad, m] and rates [rad/s, m/s].
    u : ndarray, shape (n,)
        Joint torques [N m].
    free : ndarray of bool, shape (N,)
        Which coordinates are free.
    params : KernelParams
        Packed model parameters.

    Returns
    -------
    ndarray, shape (N,)
        ``qdd``; all NaN if ``M_ff`` is not positive definite.
    """
    out = np.empty(q.shape[0])
    forward_dynamics_into(q, qd, u, free, params, out)
    return out


@_cached
def forward_dynamics_into(q, qd, u, free, params, out):
    """:func:`forward_dynamics` written into ``out`` (N,), with one allocation.

    The same equations and arguments (``out`` receives ``qdd`` [rad/s^2, m/s^2]).
    ``M``, ``h``, ``g``, the right side and the assembler's workspace are rows of
    one work table (``_kernels.ROWS``), only the free rows and columns are assembled
    (held shafts are skipped), the free block is factorised in place, and ``q``,
    ``qd``, ``out`` may be views (slices of the integrator's state): no copies, no
    index arrays, no array views. The lean kernel of the integrators; a plain call
    (MODEL.md §4 for the equations). The work table is on the stack (up to
    ``_kernels.STACK_TABLE`` entries) and the kernels get the arrays without
    reference counts (:func:`~flexarm.dynamics._kernels._borrow`: this call holds
    them): no allocation and no atomic reference-count calls in the kernels.
    """
    N = q.shape[0]
    idx = _borrow(params.ints)
    rv = _borrow(params.real)
    qb = _borrow(q)
    qdb = _borrow(qd)
    fb = _borrow(free)
    if (N + ROWS) * N <= STACK_TABLE:
        T = _work_table(N + ROWS, N)
    else:
        T = np.zeros((N + ROWS, N))
    _assemble(qb, qdb, idx, rv, T, fb, True)
    _forces_rows(qb, qdb, _borrow(u), idx, rv, T)
    _solve_rows(T, fb, _borrow(out))
