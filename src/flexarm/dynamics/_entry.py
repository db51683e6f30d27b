"""The model's numba entry points, one definition for every kinematics.

``mass_matrix``, ``bias_forces``, ``gravity_forces``, ``model_terms`` and
``forward_dynamics`` of the equations of motion (MODEL.md §4)

    M(q) qdd + h(q, qd) + D qd + K q + g(q) = Q u

take the packed parameters of the model (``ArmModel.kernel_params``). The kinematics
is data, not code: the type of ``params`` picks the assembler of ``M``, ``h`` and
``g`` when numba compiles an entry point (:func:`assemble`, an ``overload``), so each
entry point is compiled once per parameter type, with no run-time dispatch:

* :class:`~flexarm.dynamics._kernels.KernelParams`: MODEL.md §3, small slopes
  (:func:`flexarm.dynamics._kernels._assemble`);
* :class:`~flexarm.dynamics._consistent.ConsistentParams`: the second-order
  kinematics (:func:`flexarm.dynamics._consistent._assemble`).

Every entry point is ``@numba.njit(cache=True)``; the plain Python version is its
``.py_func`` (which dispatches on ``type(params)`` at run time, to the compiled
assemblers). numba's disk cache
checks only the source file of the cached function, while these link the compiled
assemblers of the kinematics modules; so the cache entries are named after a hash
of the three source files (:data:`SOURCES`), and an edited assembler is never served
stale.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numba
import numpy as np
from numba.extending import overload

from flexarm.dynamics import _consistent, _kernels
from flexarm.dynamics._consistent import joint_positions, joint_positions_series
from flexarm.dynamics._kernels import _applied_forces, _solve_free

__all__ = [
    "SOURCES",
    "assemble",
    "bias_forces",
    "forward_dynamics",
    "forward_dynamics_into",
    "gravity_forces",
    "joint_positions",
    "joint_positions_series",
    "mass_matrix",
    "model_terms",
]

#: The assembler of each kinematics, by parameter type.
_ASSEMBLERS: dict[type, Any] = {
    _kernels.KernelParams: _kernels._assemble,
    _consistent.ConsistentParams: _consistent._assemble,
}

#: Source files the compiled entry points depend on (this one, the assemblers').
SOURCES: tuple[str, ...] = (__file__, str(_kernels.__file__), str(_consistent.__file__))

_KEY = hashlib.sha256(b"".join(Path(f).read_bytes() for f in SOURCES)).hexdigest()[:10]


def _cached(func: Any) -> Any:
    """``numba.njit(cache=True)``, the cache entry named after :data:`SOURCES`."""
    func.__qualname__ = f"{func.__qualname__}_{_KEY}"
    return numba.njit(cache=True)(func)


def assemble(q, qd, p, M, h, g, want_h):
    """Fill ``M`` (N, N), ``h`` (N,) and ``g`` (N,) in place (zeroed by the caller).

    The assembler of the kinematics of ``p`` (the packed parameters); ``h`` only if
    ``want_h``. In compiled code the choice is made at compile time
    (:func:`_overload_assembler`).
    """
    _ASSEMBLERS[type(p)](q, qd, p, M, h, g, want_h)


def _overload_assembler(params_type: type, kernel: Any) -> None:
    """Compile :func:`assemble` as ``kernel`` for parameters of ``params_type``.

    The overload's implementation is the assembler's own Python function with its
    jit options (``fastmath``), so the entry point calls the physics directly, as
    a copy of the wrapper in the kinematics' module did: the same machine code. A
    trampoline calling the assembler's dispatcher instead (inlined or not) would add
    a reference take and release for each of the ~25 arrays of ``p`` per call (twice
    the ``NRT_incref``/``NRT_decref`` of the direct call).
    """
    options: Any = {"fastmath": kernel.targetoptions.get("fastmath", False)}

    @overload(assemble, jit_options=options)
    def _assemble_for(q, qd, p, M, h, g, want_h):
        if getattr(p, "instance_class", None) is params_type:
            return kernel.py_func
        return None


for _type, _kernel in _ASSEMBLERS.items():
    _overload_assembler(_type, _kernel)


def _cached_inline(func: Any) -> Any:
    """:func:`_cached`, and inlined (numba IR) into its jitted callers.

    Each call of a separately compiled function passing the packed parameters
    takes and releases a reference on each of their ~20 arrays; inlined, the
    caller's unpacking serves.
    """
    func.__qualname__ = f"{func.__qualname__}_{_KEY}"
    return numba.njit(cache=True, inline="always")(func)


@_cached
def mass_matrix(q, params):
    """Mass matrix ``M(q)`` [kg, kg m, kg m^2], shape (N, N), of (21).

    Parameters
    ----------
    q : ndarray, shape (N,)
        Generalised coordinates [rad, m].
    params : KernelParams or ConsistentParams
        Packed model parameters (``ArmModel.kernel_params``).
    """
    N = q.shape[0]
    M = np.zeros((N, N))
    h = np.zeros(N)
    g = np.zeros(N)
    assemble(q, np.zeros(N), params, M, h, g, False)
    return M


@_cached
def bias_forces(q, qd, params):
    """Coriolis and centrifugal vector ``h(q, qd)`` [N m, N], shape (N,).

    ``h = dM/dt qd - 1/2 d(qd^T M qd)/dq`` (MODEL.md §4).
    """
    N = q.shape[0]
    M = np.zeros((N, N))
    h = np.zeros(N)
    g = np.zeros(N)
    assemble(q, qd, params, M, h, g, True)
    return h


@_cached
def gravity_forces(q, params):
    """Gravity vector ``g(q) = dV_g/dq`` [N m, N], shape (N,); zero without gravity."""
    N = q.shape[0]
    M = np.zeros((N, N))
    h = np.zeros(N)
    g = np.zeros(N)
    assemble(q, np.zeros(N), params, M, h, g, False)
    return g


@_cached
def model_terms(q, qd, params):
    """``(M, h, g)`` in one pass; shapes (N, N), (N,), (N,)."""
    N = q.shape[0]
    M = np.zeros((N, N))
    h = np.zeros(N)
    g = np.zeros(N)
    assemble(q, qd, params, M, h, g, True)
    return M, h, g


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
    params : KernelParams or ConsistentParams
        Packed model parameters.

    Returns
    -------
    ndarray, shape (N,)
        ``qdd``; all NaN if ``M_ff`` is not positive definite.
    """
    N = q.shape[0]
    M = np.zeros((N, N))
    h = np.zeros(N)
    g = np.zeros(N)
    assemble(q, qd, params, M, h, g, True)
    return _solve_free(M, _applied_forces(q, qd, u, h, g, params), free)


@_cached_inline
def forward_dynamics_into(q, qd, u, free, params, out):
    """:func:`forward_dynamics` written into ``out`` (N,), with one allocation.

    The same equations, ``M_ff qdd_f = (Q u - h - D qd - K q - g)_f``, ``qdd = 0``
    on held coordinates (``free[k]`` False), all NaN if ``M_ff`` is not positive
    definite; but ``M``, ``h``, ``g`` and the right side share one workspace, the
    free rows and columns are gathered in place into the leading block of ``M`` and
    factorised there (Cholesky), and ``q``, ``qd``, ``out`` may be views (slices of
    the integrator's state): no copies, no index arrays. The lean kernel of the
    modal integrator (:mod:`flexarm.simulation.modal`).

    Parameters
    ----------
    q, qd : ndarray, shape (N,)
        Coordinates [rad, m] and rates [rad/s, m/s].
    u : ndarray, shape (n,)
        Joint torques [N m].
    free : ndarray of bool, shape (N,)
        Which coordinates are free.
    params : KernelParams or ConsistentParams
        Packed model parameters.
    out : ndarray, shape (N,)
        Receives ``qdd`` [rad/s^2, m/s^2].
    """
    N = q.shape[0]
    ws = np.zeros(N * N + 3 * N)
    M = ws[: N * N].reshape((N, N))
    h = ws[N * N : N * N + N]
    g = ws[N * N + N : N * N + 2 * N]
    b = ws[N * N + 2 * N :]
    assemble(q, qd, params, M, h, g, True)
    n_u = u.shape[0]
    nf = 0
    for k in range(N):
        if free[k]:
            r = -h[k] - g[k] - params.damping_diag[k] * qd[k]
            r -= params.stiffness_diag[k] * q[k]
            if k < n_u:
                r += u[k]
            b[nf] = r
            nf += 1
    # gather M_ff into the leading nf x nf block, row-major: entry (s, t) goes to
    # s nf + t <= r N + c, its source, and sources are read in increasing order, so
    # no source is overwritten before it is read
    flat = ws[: N * N]
    s = 0
    for r in range(N):
        if free[r]:
            t = 0
            for c in range(N):
                if free[c]:
                    flat[s * nf + t] = flat[r * N + c]
                    t += 1
            s += 1
    A = ws[: nf * nf].reshape((nf, nf))
    ok = True
    for j in range(nf):  # Cholesky, lower triangle, in place
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        if not d > 0.0:
            ok = False
            break
        d = np.sqrt(d)
        A[j, j] = d
        for i in range(j + 1, nf):
            v = A[i, j]
            for k in range(j):
                v -= A[i, k] * A[j, k]
            A[i, j] = v / d
    if not ok:
        for k in range(N):
            out[k] = np.nan
        return
    for i in range(nf):
        v = b[i]
        for k in range(i):
            v -= A[i, k] * b[k]
        b[i] = v / A[i, i]
    for i in range(nf - 1, -1, -1):
        v = b[i]
        for k in range(i + 1, nf):
            v -= A[k, i] * b[k]
        b[i] = v / A[i, i]
    s = 0
    for k in range(N):
        if free[k]:
            out[k] = b[s]
            s += 1
        else:
            out[k] = 0.0
