"""Compiled right-hand side of the arm, ``x' = [qd, qdd(q, qd, u(t))]``, and helpers.

The functions here are plain Python; :func:`compiled` jits them around the model's
kernel entry points (``ArmModel.kernels``, :mod:`flexarm.dynamics._entry`, one set
for every kinematics: the type of ``params`` picks MODEL.md's small-slope assembler
or the consistent one at compile time) with
:func:`flexarm.simulation._jit.jit_cached`, keyed on this file and on the kernel
files so that an edited kernel is never served stale from the disk cache.
"""

from __future__ import annotations

import importlib
import types
from functools import cache
from typing import Any

import numpy as np

from flexarm._aot import Entry, nameable
from flexarm._jit import ensure_numba
from flexarm.dynamics import _entry, _kernels
from flexarm.dynamics._entry import forward_dynamics_into, model_terms
from flexarm.dynamics._kernels import _B, _applied_forces_into, _solve_rows
from flexarm.simulation import _reference
from flexarm.simulation._jit import clone, jit_cached
from flexarm.simulation._reference import reference_into

__all__ = [
    "arm_rhs",
    "compiled",
    "driven_dynamics",
    "driven_rhs",
    "energy_mass_matrix",
    "entry",
    "hold_series",
    "jit_function",
    "joint_forces",
    "kinetic_energies",
    "run_data",
]


def arm_rhs(t, y, seg, data, out):  # pragma: no cover - compiled
    """``dy/dt`` of ``y = [q, qd]`` (2 N,) into ``out``.

    ``data = (params, free, start, value, slope, u)``: the kernel parameters, the
    free mask (N,) and the piecewise-linear torque, ``u = value[seg] + (t -
    start[seg]) slope[seg]`` on the ``seg``-th interval between the integrator's
    stops, evaluated into the run's scratch ``u`` (n,) (:func:`run_data`: no
    allocation per call).
    """
    params, free, start, value, slope, u = data
    N = y.shape[0] // 2
    _torque_into(t, seg, start, value, slope, u)
    # the kernel reads the views of y and writes qdd into out's lower half: no copies
    forward_dynamics_into(y[:N], y[N:], u, free, params, out[N:])
    for k in range(N):
        out[k] = y[N + k]


def _torque_into(t, seg, start, value, slope, u):  # pragma: no cover - compiled
    """``u = value[seg] + (t - start[seg]) slope[seg]`` [N m] (n,), in place."""
    dt = t - start[seg]
    for i in range(u.shape[0]):
        u[i] = value[seg, i] + dt * slope[seg, i]


def run_data(
    params: Any,
    free: np.ndarray,
    start: np.ndarray,
    value: np.ndarray,
    slope: np.ndarray,
) -> tuple[Any, ...]:
    """``data`` of :func:`arm_rhs` for one run: ``(params, free, start, value,
    slope, u)``, the torque's pieces (:meth:`TorqueTable.segments
    <flexarm.simulation.inputs.TorqueTable.segments>`) and a fresh scratch ``u``
    (n,), so that runs in threads do not share it."""
    return (params, free, start, value, slope, np.empty(value.shape[1]))


def driven_dynamics(q, qd, u, free, qdd_held, params):  # pragma: no cover - compiled
    """``qdd`` (N,) with the held joint angles accelerated at ``qdd_held`` (n,).

    The free rows ``M_ff qdd_f = (Q u - h - D qd - K q - g)_f - M_fh qdd_h`` (MODEL.md
    §7, held shafts as constraints moving along their reference); ``q``, ``qd`` carry
    the reference on the held entries (``free[k]`` False). NaN if ``M_ff`` is not
    positive definite.
    """
    return _driven_terms(q, qd, u, free, qdd_held, params)[0]


def _driven_terms(q, qd, u, free, qdd_held, params):  # pragma: no cover - compiled
    """``(qdd, M, h, g)`` of :func:`driven_dynamics`: the model's terms come along."""
    N = q.shape[0]
    qdd = np.empty(N)
    M, h, g = _driven_terms_into(
        q, qd, u, free, qdd_held, params, np.empty((N + _B + 1, N)), qdd
    )
    return qdd, M, h, g


def _driven_terms_into(q, qd, u, free, qdd_held, params, T, qdd):  # pragma: no cover
    """:func:`_driven_terms` with a work table ``T`` (at least ``N + _B + 1`` rows,
    N; overwritten) and ``qdd`` (N,) given: returns ``(M, h, g)``, writes ``qdd``.

    The right side ``Q u - h - D qd - K q - g - M_:h qdd_h`` goes to the row ``N +
    _B`` of ``T`` and ``M`` to its first rows (``_kernels._applied_forces_into``,
    ``_kernels._solve_rows``).
    """
    N = q.shape[0]
    n = u.shape[0]
    M, h, g = model_terms(q, qd, params)
    _applied_forces_into(q, qd, u, h, g, params, T)
    br = N + _B
    for k in range(n):
        if not free[k]:
            a = qdd_held[k]
            if a != 0.0:
                for r in range(N):
                    T[br, r] -= M[r, k] * a
    for r in range(N):
        for c in range(N):
            T[r, c] = M[r, c]
    _solve_rows(T, free, qdd)
    for k in range(n):
        if not free[k]:
            qdd[k] = qdd_held[k]
    return M, h, g


def _joint_forces(q, qd, qdd, M, h, g, params):  # pragma: no cover - compiled
    """``M qdd + h + D qd + K q + g`` [N m, N], shape (N,), what ``Q u`` must equal,
    from the model's terms ``M``, ``h``, ``g`` at ``(q, qd)``."""
    N = q.shape[0]
    out = np.empty(N)
    _joint_forces_into(q, qd, qdd, M, h, g, params, np.empty((N + _B + 1, N)), out)
    return out


def _joint_forces_into(q, qd, qdd, M, h, g, params, T, out):  # pragma: no cover
    """:func:`_joint_forces` into ``out`` (N,), with a work table ``T`` (at least
    ``N + _B + 1`` rows, N; overwritten)."""
    N = q.shape[0]
    _applied_forces_into(q, qd, qdd[:0], h, g, params, T)  # -(h + D qd + K q + g)
    br = N + _B
    for a in range(N):
        acc = -T[br, a]
        for b in range(N):
            acc += M[a, b] * qdd[b]
        out[a] = acc


def joint_forces(q, qd, qdd, params):  # pragma: no cover - compiled
    """``M qdd + h + D qd + K q + g`` [N m, N], shape (N,): what ``Q u`` must equal."""
    M, h, g = model_terms(q, qd, params)
    return _joint_forces(q, qd, qdd, M, h, g, params)


def hold_series(q, qd, u, free, thdd, params):  # pragma: no cover - compiled
    """``(M qdd + h + D qd + K q + g)_i - u_i`` on the held joints, (n, n_t).

    ``q``, ``qd`` (N, n_t), ``u``, ``thdd`` (n, n_t): per sample, ``qdd`` from
    :func:`driven_dynamics`, with one evaluation of the model's terms for both;
    zero on free joints. The work arrays are the run's, not each sample's.
    """
    n, n_t = u.shape
    N = q.shape[0]
    out = np.zeros((n, n_t))
    qk = np.empty(N)
    qdk = np.empty(N)
    uk = np.empty(n)
    ak = np.empty(n)
    qdd = np.empty(N)
    f = np.empty(N)
    T = np.empty((N + _B + 1, N))
    for k in range(n_t):
        for r in range(N):
            qk[r] = q[r, k]
            qdk[r] = qd[r, k]
        for i in range(n):
            uk[i] = u[i, k]
            ak[i] = thdd[i, k]
        M, h, g = _driven_terms_into(qk, qdk, uk, free, ak, params, T, qdd)
        _joint_forces_into(qk, qdk, qdd, M, h, g, params, T, f)
        for i in range(n):
            if not free[i]:
                out[i, k] = f[i] - uk[i]
    return out


def driven_rhs(t, y, seg, data, out):  # pragma: no cover - compiled
    """``dy/dt`` of ``y = [q, qd]`` (2 N,) with held and servoed shafts.

    ``data = (params, free, start, value, slope, u, servo, kp, kd, ref, gain,
    state)``: as for :func:`arm_rhs` (the piecewise-linear torque is the
    feed-forward), then
    the servoed joints (n,) bool, the gains kp [N m/rad] and kd [N m s/rad] (n,), the
    reference (:class:`~flexarm.simulation._reference.ReferenceData`) and a state
    feedback ``gain`` (n, 2 N), ``state`` (2 N,) (zeros without one). Held joints
    (``free[i]`` False) follow the reference exactly; a servoed joint gets
    ``u_i += kp_i (theta_ref_i - theta_i) + kd_i (theta_ref_i_dot - theta_i_dot)``;
    every free joint ``u_i -= sum_j gain_ij (y_j - state_j)``.
    """
    params, free, start, value, slope, u, servo, kp, kd, ref, gain, state = data
    N = y.shape[0] // 2
    n = servo.shape[0]
    q = y[:N].copy()
    qd = y[N:].copy()
    th = np.empty(n)
    thd = np.empty(n)
    thdd = np.empty(n)
    reference_into(t, ref, th, thd, thdd)
    _torque_into(t, seg, start, value, slope, u)
    for i in range(n):
        if not free[i]:
            q[i] = th[i]
            qd[i] = thd[i]
            continue
        if servo[i]:
            u[i] += kp[i] * (th[i] - q[i]) + kd[i] * (thd[i] - qd[i])
        fb = 0.0
        for j in range(2 * N):
            fb += gain[i, j] * (y[j] - state[j])
        u[i] -= fb
    qdd = driven_dynamics(q, qd, u, free, thdd, params)
    for k in range(N):
        out[k] = qd[k]
        out[N + k] = qdd[k]


def kinetic_energies(q, qd, params):  # pragma: no cover - compiled
    """``T_k = 1/2 qd_k^T M(q_k) qd_k`` [J] for columns of ``q``, ``qd`` (N, n_t).

    ``M`` from ``model_terms`` (inlined here, :func:`compiled`), the assembler's
    variant the right-hand sides use: a run compiles one variant of the model
    kernel, not also the mass-matrix-only one (the first run's compile time, issue
    11 goal 5; the same ``M``).
    """
    N, n_t = q.shape
    T = np.empty(n_t)
    qk = np.empty(N)
    qdk = np.empty(N)
    for k in range(n_t):
        # the columns copied by loops: np.ascontiguousarray of a strided view would
        # compile two more numba functions on a first run (0.7 s)
        for r in range(N):
            qk[r] = q[r, k]
            qdk[r] = qd[r, k]
        M, _h, _g = model_terms(qk, qdk, params)
        acc = 0.0
        for a in range(N):
            for b in range(N):
                acc += qd[a, k] * M[a, b] * qd[b, k]
        T[k] = 0.5 * acc
    return T


def energy_mass_matrix(
    q: np.ndarray,
    params: Any,
    kernels: types.ModuleType = _entry,
    rows: np.ndarray | None = None,
) -> np.ndarray:
    """``M(q)`` [kg m^2, ...], shape (N, N), from the run's kinetic-energy kernel.

    ``rows`` (k,), indices of coordinates: only the block ``M[rows][:, rows]`` (k,
    k), the same entries at the cost of its ``k (k + 1) / 2`` energies (the free
    block, which is all ``choose_method`` and the modal basis read).

    By polarisation of ``T(qd) = 1/2 qd^T M(q) qd`` (:func:`kinetic_energies`,
    MODEL.md §4): ``M_aa = 2 T(e_a)``, ``M_ab = T(e_a + e_b) - T(e_a) - T(e_b)``,
    all in one call. A run's output (the energy column) loads that kernel anyway, so
    what the run needs of ``M`` before it starts (``choose_method``, the modal
    integrator's basis) loads, or compiles, no mass-matrix kernel of its own
    (start-up, issue 11 goal 5); the entries agree with ``ArmModel.mass_matrix`` to
    rounding (a few 1e-16 of the diagonal).
    """
    q = np.asarray(q, dtype=float)
    N = q.size
    block = tuple(range(N)) if rows is None else tuple(np.asarray(rows).tolist())
    k = len(block)
    a, b, qd = _polarisation(N, block)
    cols = np.empty(qd.shape)
    cols[:] = q[:, None]
    T = entry(kernels, "kinetic_energies")(cols, qd, params)
    M = np.diag(2.0 * T[:k])
    M[a, b] = M[b, a] = T[k:] - T[a] - T[b]
    return M


@cache
def _polarisation(
    N: int, rows: tuple[int, ...]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(a, b, qd)`` of :func:`energy_mass_matrix` for the block ``rows`` (k of
    the N coordinates): the pairs ``a < b`` of the block and the rates (N, k + k (k
    - 1) / 2), ``e_a`` then ``e_a + e_b``; shared, not to be written (a read-only
    array would be another type to the compiled kernel)."""
    k = len(rows)
    a, b = np.triu_indices(k, 1)
    eye = np.eye(N)[:, list(rows)]
    return a, b, np.ascontiguousarray(np.hstack([eye, eye[:, a] + eye[:, b]]))


@cache
def compiled(kernels: types.ModuleType = _entry) -> dict[str, Any]:
    """The jitted, disk-cached ``arm_rhs`` and ``kinetic_energies`` of ``kernels``.

    ``kernels`` is a module with ``forward_dynamics_into(q, qd, u, free, params,
    out)`` and ``model_terms(q, qd, params)``
    (``ArmModel.kernels``; its ``SOURCES``, if any, are the files they depend on).
    Also ``driven_rhs`` (held shafts along a reference, servo loops),
    ``driven_dynamics``, ``joint_forces`` and ``hold_series``. Every kinematics
    shares one build (``ArmModel.kernels`` is the same module), compiled once per
    parameter type.
    """
    files = (
        *getattr(kernels, "SOURCES", (str(kernels.__file__),)),
        str(_kernels.__file__),
        str(_reference.__file__),
        __file__,
    )
    deps = tuple(dict.fromkeys(files))
    glb = dict(globals())
    glb["forward_dynamics_into"] = kernels.forward_dynamics_into
    # the model's terms inlined (numba IR) into the energies and the held shafts'
    # terms: a run compiles no model_terms entry of its own, only links the
    # assembler (the first run's compile time, issue 11 goal 5; the same M, h, g)
    glb["model_terms"] = _inlined(kernels.model_terms)
    tag = kernels.__name__.rsplit(".", 1)[-1].lstrip("_")  # "entry"
    # compiled into their callers; the torque inlined (arm_rhs is hot)
    glb["_torque_into"] = _inlined(clone(_torque_into, glb, tag))
    # the helpers inlined into the entries below: each separately compiled one
    # that reaches the assembler would link and re-optimise it (issue 11 goal 5)
    for helper in (
        _driven_terms_into, _joint_forces_into, _driven_terms, _joint_forces,
    ):  # fmt: skip
        glb[helper.__name__] = _inlined(clone(helper, glb, tag))
    dyn = jit_cached(clone(driven_dynamics, glb, tag), depends=deps)
    glb["driven_dynamics"] = dyn
    forces = jit_cached(clone(joint_forces, glb, tag), depends=deps)
    glb["joint_forces"] = forces
    # the kernel inlined into the free shafts' right-hand side: one library fewer
    # that links (and re-optimises) the assembler (issue 11 goal 5); its work table
    # lives in arm_rhs's frame (_kernels._work_table)
    free_glb = {**glb, "forward_dynamics_into": _inlined(kernels.forward_dynamics_into)}
    # and the driven dynamics into the driven right-hand side (the same reason)
    driven_glb = {**glb, "driven_dynamics": _inlined(clone(driven_dynamics, glb, tag))}
    return {
        "arm_rhs": jit_cached(clone(arm_rhs, free_glb, tag), depends=deps),
        "driven_rhs": jit_cached(clone(driven_rhs, driven_glb, tag), depends=deps),
        "driven_dynamics": dyn,
        "joint_forces": forces,
        "hold_series": jit_cached(clone(hold_series, glb, tag), depends=deps),
        "kinetic_energies": jit_cached(clone(kinetic_energies, glb, tag), depends=deps),
        "depends": deps,
    }


def _inlined(func: Any) -> Any:
    """``func`` (a Python function or a numba entry point's) inlined at numba IR
    level into its jitted callers, never compiled on its own."""
    numba = ensure_numba()
    return numba.njit(nogil=True, inline="always")(getattr(func, "py_func", func))


@cache
def entry(kernels: types.ModuleType, name: str) -> Any:
    """``compiled(kernels)[name]`` as called from Python: an
    :class:`~flexarm._aot.Entry`, built ahead of time when there is a build, for a
    kernel module importable by its name (else the JIT's dispatcher)."""
    if not nameable(kernels):
        return compiled(kernels)[name]
    return Entry((__name__, "jit_function", kernels.__name__, name))


def jit_function(kernels: str, name: str) -> Any:
    """The numba dispatcher ``compiled(kernels)[name]`` of the kernel module named
    ``kernels`` (the JIT path of :func:`entry`)."""
    return compiled(importlib.import_module(kernels))[name]
