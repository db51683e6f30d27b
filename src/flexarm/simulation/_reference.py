"""Compiled evaluation of a (shaped) move reference: no Python callback per step.

:class:`ReferenceData` packs a rest-to-rest move ``theta_ref(t)`` — shaped or not —
as plain arrays (MODEL.md §7) and :func:`reference_at` evaluates it inside numba
code, e.g. in a compiled integrator's right-hand side. Build the data with
:func:`flexarm.control.moves.reference_data` (or :func:`constant_reference` for fixed
angles); the NumPy methods of :class:`~flexarm.control.moves.MoveProfile` and
:class:`~flexarm.control.moves.ShapedMove` are the reference it is tested against.

Two kinds:

- ``KIND_PIECEWISE`` (bang-bang, shaped or not): the reference is exactly piecewise
  quadratic, with constant acceleration on each segment ``[breaks[j], breaks[j+1])``;
  ``theta0[j]``, ``theta_dot0[j]`` are its value and rate at ``breaks[j]`` and
  ``theta_ddot[j]`` its acceleration there.
- ``KIND_CYCLOIDS`` (cycloidal): the sum ``start + D sum_k A_k s((t - t_k) / T)`` of
  shifted cycloids ``s(tau) = tau - sin(2 pi tau) / (2 pi)`` on ``[0, 1]``;
  ``breaks`` then lists the times where the jerk jumps (``t_k`` and ``t_k + T``).

Before ``t = 0`` the reference is ``start`` at rest; from ``breaks[-1]`` on it is
``target`` at rest. A jump of the acceleration is right-continuous: at
``t = breaks[j]`` the segment ``j`` holds. This module depends on numpy and numba
only; it sits in the simulation stage so that ``simulate`` can drive held and
servoed shafts along it (``theta_ref``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from flexarm._aot import Entry
from flexarm._jit import njit
from flexarm._typing import FloatArray

__all__ = [
    "KIND_CYCLOIDS",
    "KIND_PIECEWISE",
    "ReferenceData",
    "constant_reference",
    "reference_at",
    "reference_at_entry",
    "reference_into",
    "reference_samples",
    "reference_samples_entry",
]

#: ``ReferenceData.kind`` of an exactly piecewise-quadratic reference (bang-bang).
KIND_PIECEWISE = 0
#: ``ReferenceData.kind`` of a sum of shifted cycloids.
KIND_CYCLOIDS = 1


class ReferenceData(NamedTuple):
    """A move reference as arrays, for :func:`reference_at`.

    ``n`` joints, ``k`` shaper impulses, ``m`` segments (``m = 0`` for cycloids).

    Attributes
    ----------
    kind : int
        ``KIND_PIECEWISE`` (0) or ``KIND_CYCLOIDS`` (1).
    start, target : ndarray, shape (n,)
        Shaft angles [rad] before ``t = 0`` and after the end.
    move_time : float
        Duration ``T`` [s] of the unshaped move.
    times, amplitudes : ndarray, shape (k,)
        Shaper impulse times [s] and amplitudes [-] (``[0]``, ``[1]`` unshaped).
    breaks : ndarray, shape (m + 1,) or (b,)
        Piecewise: the segment boundaries [s], ascending, from 0 to ``move_end``.
        Cycloids: the times [s] where the jerk jumps, ascending.
    theta0, theta_dot0, theta_ddot : ndarray, shape (m, n)
        Piecewise: angle [rad] and rate [rad/s] at the start of each segment, and
        its constant acceleration [rad/s^2]. Empty for cycloids.
    """

    kind: int
    start: FloatArray
    target: FloatArray
    move_time: float
    times: FloatArray
    amplitudes: FloatArray
    breaks: FloatArray
    theta0: FloatArray
    theta_dot0: FloatArray
    theta_ddot: FloatArray


def constant_reference(theta: FloatArray) -> ReferenceData:
    """The reference that stays at ``theta`` [rad], shape (n,), at rest for all t."""
    th = np.ascontiguousarray(theta, dtype=float).reshape(-1)
    n = th.size
    return ReferenceData(
        kind=KIND_PIECEWISE,
        start=th.copy(),
        target=th.copy(),
        move_time=0.0,
        times=np.zeros(1),
        amplitudes=np.ones(1),
        breaks=np.zeros(1),
        theta0=np.zeros((0, n)),
        theta_dot0=np.zeros((0, n)),
        theta_ddot=np.zeros((0, n)),
    )


@njit(cache=True)
def reference_into(t, data, theta, theta_dot, theta_ddot):
    """Write ``theta_ref(t)`` [rad] and its two rates into the given arrays.

    Parameters
    ----------
    t : float
        Time [s].
    data : ReferenceData
        The reference.
    theta, theta_dot, theta_ddot : ndarray, shape (n,)
        Output buffers [rad, rad/s, rad/s^2], overwritten.
    """
    n = data.start.shape[0]
    if t < 0.0:
        for i in range(n):
            theta[i] = data.start[i]
            theta_dot[i] = 0.0
            theta_ddot[i] = 0.0
        return
    if data.kind == 0:
        m = data.theta0.shape[0]
        j = np.searchsorted(data.breaks, t, side="right") - 1
        if j >= m:
            for i in range(n):
                theta[i] = data.target[i]
                theta_dot[i] = 0.0
                theta_ddot[i] = 0.0
            return
        dt = t - data.breaks[j]
        for i in range(n):
            a = data.theta_ddot[j, i]
            v0 = data.theta_dot0[j, i]
            theta[i] = data.theta0[j, i] + dt * (v0 + 0.5 * a * dt)
            theta_dot[i] = v0 + a * dt
            theta_ddot[i] = a
        return
    # sum of shifted cycloids
    T = data.move_time
    s = 0.0
    sd = 0.0
    sdd = 0.0
    for k in range(data.times.shape[0]):
        tau = (t - data.times[k]) / T
        if tau < 0.0:
            continue
        if tau >= 1.0:
            s += data.amplitudes[k]
            continue
        arg = 2.0 * math.pi * tau
        s += data.amplitudes[k] * (tau - math.sin(arg) / (2.0 * math.pi))
        sd += data.amplitudes[k] * (1.0 - math.cos(arg))
        sdd += data.amplitudes[k] * (2.0 * math.pi * math.sin(arg))
    for i in range(n):
        d = data.target[i] - data.start[i]
        theta[i] = data.start[i] + d * s
        theta_dot[i] = d * sd / T
        theta_ddot[i] = d * sdd / (T * T)


@njit(cache=True)
def reference_at(t, data):
    """``(theta, theta_dot, theta_ddot)`` of the reference at time ``t``.

    Parameters
    ----------
    t, data : float, ReferenceData
        As in :func:`reference_into`.

    Returns
    -------
    theta, theta_dot, theta_ddot : ndarray, shape (n,)
        Shaft angles [rad], rates [rad/s] and accelerations [rad/s^2].
    """
    n = data.start.shape[0]
    theta = np.empty(n)
    theta_dot = np.empty(n)
    theta_ddot = np.empty(n)
    reference_into(t, data, theta, theta_dot, theta_ddot)
    return theta, theta_dot, theta_ddot


@njit(cache=True)
def reference_samples(t, data):
    """The reference at every time of ``t``: ``out[0]`` angles [rad], ``out[1]``
    rates [rad/s], ``out[2]`` accelerations [rad/s^2]; shape (3, n, len(t)).

    Parameters
    ----------
    t : ndarray, shape (n_t,)
        Times [s].
    data : ReferenceData
        As in :func:`reference_into`.
    """
    n = data.start.shape[0]
    out = np.empty((3, n, t.shape[0]))
    theta = np.empty(n)
    theta_dot = np.empty(n)
    theta_ddot = np.empty(n)
    for k in range(t.shape[0]):
        reference_into(t[k], data, theta, theta_dot, theta_ddot)
        for i in range(n):
            out[0, i, k] = theta[i]
            out[1, i, k] = theta_dot[i]
            out[2, i, k] = theta_ddot[i]
    return out


#: :func:`reference_at` and :func:`reference_samples` as called from Python: built
#: ahead of time when there is a build (:mod:`flexarm._aot`), else the JIT's.
reference_at_entry = Entry(("flexarm._aot", "dispatcher_of", __name__, "reference_at"))
reference_samples_entry = Entry(
    ("flexarm._aot", "dispatcher_of", __name__, "reference_samples")
)
