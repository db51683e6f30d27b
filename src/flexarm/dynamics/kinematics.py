"""Link frames, point positions and velocities of the planar arm (MODEL.md §3).

Plain NumPy with real 2x2 matrices, written directly from (2) and independent of the
complex-number formulation of :mod:`flexarm.dynamics._kernels`:

    W_1 = R(theta_1),  W_i = W_(i-1) E_(i-1) R(theta_i),  E_k = I + y'_k(l_k) S,
    r_1 = 0,           r_(i+1) = r_i + W_i [l_i, y_i(l_i)]^T,
    p_i(x) = r_i + W_i [x, y_i(x)]^T.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.modal.link_modes import LinkModes

__all__ = [
    "S",
    "frames",
    "joint_positions",
    "point_positions",
    "point_velocities",
    "rotation",
]

#: The planar cross-product matrix ``S = [[0, -1], [1, 0]]``.
S = np.array([[0.0, -1.0], [1.0, 0.0]])


def rotation(angle: float) -> FloatArray:
    """The planar rotation ``R(angle)``, shape (2, 2)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def _split(q: FloatArray, modes: Sequence[LinkModes]) -> list[FloatArray]:
    n = len(modes)
    out = []
    k = n
    for lm in modes:
        out.append(q[k : k + lm.n_modes])
        k += lm.n_modes
    return out


def frames(
    q: ArrayLike, modes: Sequence[LinkModes], qd: ArrayLike | None = None
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Link frames and joint positions, with their time derivatives.

    Parameters
    ----------
    q : array_like, shape (n_q,)
        Generalised coordinates [rad, m].
    modes : sequence of LinkModes
        The links' assumed modes, base to tip.
    qd : array_like, shape (n_q,), optional
        Rates [rad/s, m/s]; zero if omitted.

    Returns
    -------
    W : ndarray, shape (n, 2, 2)
        ``W_i`` [-].
    r : ndarray, shape (n + 1, 2)
        ``r_1 .. r_(n+1)`` [m]; ``r_(n+1)`` is the tip.
    Wd : ndarray, shape (n, 2, 2)
        ``dW_i/dt`` [1/s].
    rd : ndarray, shape (n + 1, 2)
        ``dr_i/dt`` [m/s].
    """
    qv = np.asarray(q, dtype=float)
    qdv = np.zeros_like(qv) if qd is None else np.asarray(qd, dtype=float)
    n = len(modes)
    deltas = _split(qv, modes)
    rates = _split(qdv, modes)
    W = np.zeros((n, 2, 2))
    Wd = np.zeros((n, 2, 2))
    r = np.zeros((n + 1, 2))
    rd = np.zeros((n + 1, 2))
    prev = np.eye(2)  # W_(i-1) E_(i-1)
    prev_d = np.zeros((2, 2))
    for i, lm in enumerate(modes):
        R = rotation(qv[i])
        Rd = qdv[i] * S @ R
        W[i] = prev @ R
        Wd[i] = prev_d @ R + prev @ Rd
        L = lm.length
        y_l = lm.tip_value @ deltas[i]
        yd_l = lm.tip_value @ rates[i]
        r[i + 1] = r[i] + W[i] @ np.array([L, y_l])
        rd[i + 1] = rd[i] + Wd[i] @ np.array([L, y_l]) + W[i] @ np.array([0.0, yd_l])
        e = lm.tip_slope @ deltas[i]
        ed = lm.tip_slope @ rates[i]
        E = np.eye(2) + e * S
        prev, prev_d = W[i] @ E, Wd[i] @ E + W[i] @ (ed * S)
    return W, r, Wd, rd


def joint_positions(q: ArrayLike, modes: Sequence[LinkModes]) -> FloatArray:
    """Positions ``r_1 .. r_(n+1)`` [m], shape (n + 1, 2); the last row is the tip."""
    return frames(q, modes)[1]


def point_positions(
    link: int, x: ArrayLike, q: ArrayLike, modes: Sequence[LinkModes]
) -> FloatArray:
    """Inertial positions ``p_i(x)`` [m] of points along one link, shape (len(x), 2).

    Parameters
    ----------
    link : int
        0-based link index ``i - 1``.
    x : array_like, shape (k,)
        Abscissae along the undeformed link [m], in [0, l_i].
    q : array_like, shape (n_q,)
        Generalised coordinates [rad, m].
    modes : sequence of LinkModes
        The links' assumed modes.
    """
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    qv = np.asarray(q, dtype=float)
    W, r, _, _ = frames(qv, modes)
    delta = _split(qv, modes)[link]
    y = delta @ modes[link].shape(xs)
    local = np.stack([xs, y])  # (2, k)
    return (r[link][:, None] + W[link] @ local).T


def point_velocities(
    link: int,
    x: ArrayLike,
    q: ArrayLike,
    qd: ArrayLike,
    modes: Sequence[LinkModes],
) -> FloatArray:
    """Inertial velocities ``dp_i(x)/dt`` [m/s] along one link, shape (len(x), 2).

    Analytic: ``dp/dt = dr_i/dt + dW_i/dt [x, y]^T + W_i [0, dy/dt]^T``.
    """
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    qv = np.asarray(q, dtype=float)
    qdv = np.asarray(qd, dtype=float)
    W, _, Wd, rd = frames(qv, modes, qdv)
    phi = modes[link].shape(xs)
    y = _split(qv, modes)[link] @ phi
    yd = _split(qdv, modes)[link] @ phi
    out = (
        rd[link][:, None]
        + Wd[link] @ np.stack([xs, y])
        + W[link] @ np.stack([np.zeros_like(xs), yd])
    )
    return out.T
