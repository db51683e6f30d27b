"""Link frames, point positions and velocities of the planar arm (MODEL.md §3).

Plain NumPy with real 2x2 matrices, written directly from (2) and independent of the
complex-number formulation of :mod:`flexarm.dynamics._kernels`:

    W_1 = R(theta_1),  W_i = W_(i-1) E_(i-1) R(theta_i),  E_k = I + y'_k(l_k) S,
    r_1 = 0,           r_(i+1) = r_i + W_i [l_i, y_i(l_i)]^T,
    p_i(x) = r_i + W_i [x, y_i(x)]^T.

Every function also takes the two second-order corrections of the option
``kinematics`` of :func:`flexarm.dynamics.assemble_model` (both off by default:
MODEL.md §3 exactly): ``rotation`` makes ``E_k = R(y'_k(l_k))``, and
``foreshortening`` replaces ``x`` by ``x - s_i(x)`` in ``p_i(x)`` and ``r_(i+1)``,
``s_i(x) = 1/2 delta_i^T G_i(x) delta_i``, ``G_i(x) = int_0^x phi_i' phi_i'^T``
(docs/dynamics.md, "Consistent (second-order) kinematics").
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.exceptions import ParameterError
from flexarm.modal.shapes import LinkModes, gauss_legendre_nodes

__all__ = [
    "KINEMATICS",
    "ArmOutline",
    "Frames",
    "KinematicsFlags",
    "S",
    "arm_outline",
    "frames",
    "joint_positions",
    "kinematics_flags",
    "point_positions",
    "point_velocities",
    "rotation",
    "slope_gram",
]

#: The planar cross-product matrix ``S = [[0, -1], [1, 0]]``.
S = np.array([[0.0, -1.0], [1.0, 0.0]])


class KinematicsFlags(NamedTuple):
    """The two second-order corrections of a ``kinematics`` option value.

    Unpacks as ``rotation, foreshortening``.

    Attributes
    ----------
    rotation : bool
        ``E_k = R(y'_k(l_k))`` instead of ``I + y'_k(l_k) S``.
    foreshortening : bool
        Points at ``x - s_i(x)`` along the link instead of ``x``.
    """

    rotation: bool
    foreshortening: bool


class Frames(NamedTuple):
    """Link frames and joint positions with their rates; unpacks as ``W, r, Wd, rd``.

    Attributes
    ----------
    W : ndarray, shape (n, 2, 2)
        Frame matrices ``W_i`` [-].
    r : ndarray, shape (n + 1, 2)
        Joint positions ``r_1 .. r_(n+1)`` [m]; ``r_(n+1)`` is the tip.
    Wd : ndarray, shape (n, 2, 2)
        ``dW_i/dt`` [1/s].
    rd : ndarray, shape (n + 1, 2)
        ``dr_i/dt`` [m/s].
    """

    W: FloatArray
    r: FloatArray
    Wd: FloatArray
    rd: FloatArray


#: Values of the ``kinematics`` option -> ``(rotation, foreshortening)``.
KINEMATICS: dict[str, KinematicsFlags] = {
    "small-slope": KinematicsFlags(rotation=False, foreshortening=False),
    "consistent": KinematicsFlags(rotation=True, foreshortening=True),
    "rotation": KinematicsFlags(rotation=True, foreshortening=False),
    "foreshortening": KinematicsFlags(rotation=False, foreshortening=True),
}


def rotation(angle: float) -> FloatArray:
    """The planar rotation ``R(angle)``, shape (2, 2)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def kinematics_flags(kinematics: object) -> KinematicsFlags:
    """The corrections ``(rotation, foreshortening)`` of a ``kinematics`` option value.

    Raises
    ------
    ParameterError
        If ``kinematics`` is not a key of :data:`KINEMATICS`.

    Examples
    --------
    >>> kinematics_flags("rotation")
    KinematicsFlags(rotation=True, foreshortening=False)
    """
    if isinstance(kinematics, str) and kinematics in KINEMATICS:
        return KINEMATICS[kinematics]
    raise ParameterError(
        f"`kinematics` must be one of {', '.join(map(repr, KINEMATICS))}; "
        f"got {kinematics!r}"
    )


def _split(q: FloatArray, modes: Sequence[LinkModes]) -> list[FloatArray]:
    n = len(modes)
    out = []
    k = n
    for lm in modes:
        out.append(q[k : k + lm.n_modes])
        k += lm.n_modes
    return out


def slope_gram(modes: LinkModes, x: ArrayLike) -> FloatArray:
    """``G(x) = int_0^x phi' phi'^T dxi`` [1/m] at the points ``x``, shape (k, m, m).

    Composite Gauss–Legendre rule on each ``[0, x]`` (as many panels as the link's
    own rule, so at least as fine), exact to round-off for the mode products.
    """
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    m = modes.n_modes
    if m == 0:
        return np.zeros((xs.size, 0, 0))
    omax = float(modes.beta_l.max())
    u, w = gauss_legendre_nodes(1.0, omax)
    pts = xs[:, None] * u[None, :]  # (k, K)
    d = modes.shape(pts.ravel(), 1).reshape(m, xs.size, u.size)
    return np.einsum("jab,kab,b->ajk", d, d, w) * xs[:, None, None]


def _shortening(
    lm: LinkModes, x: FloatArray, delta: FloatArray, rate: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """``s(x) = 1/2 delta^T G(x) delta`` [m] and its rate [m/s], shapes (len(x),)."""
    G = slope_gram(lm, x)
    Gd = G @ delta  # (k, m)
    return 0.5 * Gd @ delta, Gd @ rate


def frames(
    q: ArrayLike,
    modes: Sequence[LinkModes],
    qd: ArrayLike | None = None,
    *,
    kinematics: str = "small-slope",
) -> Frames:
    """Link frames and joint positions, with their time derivatives.

    Parameters
    ----------
    q : array_like, shape (n_q,)
        Generalised coordinates [rad, m].
    modes : sequence of LinkModes
        The links' assumed modes, base to tip.
    qd : array_like, shape (n_q,), optional
        Rates [rad/s, m/s]; zero if omitted.
    kinematics : str, default "small-slope"
        A key of :data:`KINEMATICS`: ``"rotation"`` makes ``E_k = R(y'_k(l_k))``,
        ``"foreshortening"`` puts the joints at the foreshortened tips
        ``r_(i+1) = r_i + W_i [l_i - s_i(l_i), y_i(l_i)]^T``, ``"consistent"`` both.

    Returns
    -------
    Frames
        ``W`` (n, 2, 2) [-], ``r`` (n + 1, 2) [m], ``Wd`` [1/s] and ``rd`` [m/s];
        unpacks as ``W, r, Wd, rd``.
    """
    rot, fs = kinematics_flags(kinematics)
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
        if fs:
            s_arr, sd_arr = _shortening(lm, np.array([L]), deltas[i], rates[i])
            local = np.array([L - s_arr[0], y_l])
            local_d = np.array([-sd_arr[0], yd_l])
        else:
            local = np.array([L, y_l])
            local_d = np.array([0.0, yd_l])
        r[i + 1] = r[i] + W[i] @ local
        rd[i + 1] = rd[i] + Wd[i] @ local + W[i] @ local_d
        e = lm.tip_slope @ deltas[i]
        ed = lm.tip_slope @ rates[i]
        if rot:
            E = rotation(float(e))
            Ed = ed * S @ E
        else:
            E = np.eye(2) + e * S
            Ed = ed * S
        prev, prev_d = W[i] @ E, Wd[i] @ E + W[i] @ Ed
    return Frames(W=W, r=r, Wd=Wd, rd=rd)


def joint_positions(
    q: ArrayLike, modes: Sequence[LinkModes], *, kinematics: str = "small-slope"
) -> FloatArray:
    """Positions ``r_1`` to ``r_(n+1)`` [m], shape (n + 1, 2); the last row is the tip.

    ``kinematics`` as in :func:`frames`.
    """
    return frames(q, modes, kinematics=kinematics).r


def point_positions(
    link: int,
    x: ArrayLike,
    q: ArrayLike,
    modes: Sequence[LinkModes],
    *,
    kinematics: str = "small-slope",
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
    kinematics : str, default "small-slope"
        As in :func:`frames`; with foreshortening ``p_i(x) = r_i + W_i [x - s_i(x),
        y_i(x)]^T``.
    """
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    qv = np.asarray(q, dtype=float)
    W, r, _, _ = frames(qv, modes, kinematics=kinematics)
    return _points(link, xs, qv, modes, W, r, kinematics)


def _points(
    link: int,
    xs: FloatArray,
    qv: FloatArray,
    modes: Sequence[LinkModes],
    W: FloatArray,
    r: FloatArray,
    kinematics: str,
) -> FloatArray:
    """``p_i(x)`` of :func:`point_positions` from the frames ``W``, ``r`` of ``qv``."""
    delta = _split(qv, modes)[link]
    y = delta @ modes[link].shape(xs)
    if kinematics_flags(kinematics).foreshortening:
        s, _ = _shortening(modes[link], xs, delta, np.zeros_like(delta))
        local = np.stack([xs - s, y])
    else:
        local = np.stack([xs, y])  # (2, k)
    return (r[link][:, None] + W[link] @ local).T


class ArmOutline(NamedTuple):
    """The drawn arm in one configuration; unpacks as ``joints, links``.

    Attributes
    ----------
    joints : ndarray, shape (n + 1, 2)
        Joint positions ``r_1 .. r_(n+1)`` [m]; the last row is the tip (payload).
    links : ndarray, shape (n, k, 2)
        Points ``p_i(x)`` [m] at ``k`` equally spaced abscissae ``x`` in
        ``[0, l_i]`` along each link, base to tip.
    """

    joints: FloatArray
    links: FloatArray


def arm_outline(
    q: ArrayLike,
    modes: Sequence[LinkModes],
    *,
    kinematics: str = "small-slope",
    n_points: int = 41,
) -> ArmOutline:
    """The deformed arm as points: joints and ``n_points`` points along each link.

    Parameters
    ----------
    q : array_like, shape (n_q,)
        Generalised coordinates [rad, m].
    modes : sequence of LinkModes
        The links' assumed modes.
    kinematics : str, default "small-slope"
        As in :func:`frames`.
    n_points : int, default 41
        Points per link (>= 2), ``x = linspace(0, l_i, n_points)``.

    Returns
    -------
    ArmOutline
        ``joints`` (n + 1, 2) and ``links`` (n, n_points, 2) [m]; ``links[i, 0]`` is
        ``r_i`` and ``links[i, -1]`` is ``r_(i+1)`` (same formula, (2) of MODEL.md §3).
    """
    if isinstance(n_points, bool) or not isinstance(n_points, int) or n_points < 2:
        raise ParameterError(f"`n_points` must be an integer >= 2; got {n_points!r}")
    qv = np.asarray(q, dtype=float)
    W, r, _, _ = frames(qv, modes, kinematics=kinematics)
    links = np.stack(
        [
            _points(
                i, np.linspace(0.0, lm.length, n_points), qv, modes, W, r, kinematics
            )
            for i, lm in enumerate(modes)
        ]
    )
    return ArmOutline(joints=r, links=links)


def point_velocities(
    link: int,
    x: ArrayLike,
    q: ArrayLike,
    qd: ArrayLike,
    modes: Sequence[LinkModes],
    *,
    kinematics: str = "small-slope",
) -> FloatArray:
    """Inertial velocities ``dp_i(x)/dt`` [m/s] along one link, shape (len(x), 2).

    Analytic: ``dp/dt = dr_i/dt + dW_i/dt [x, y]^T + W_i [0, dy/dt]^T``; with
    foreshortening ``x -> x - s(x)`` and ``0 -> -ds/dt``. ``kinematics`` as in
    :func:`frames`.
    """
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    qv = np.asarray(q, dtype=float)
    qdv = np.asarray(qd, dtype=float)
    W, _, Wd, rd = frames(qv, modes, qdv, kinematics=kinematics)
    phi = modes[link].shape(xs)
    delta = _split(qv, modes)[link]
    rate = _split(qdv, modes)[link]
    y = delta @ phi
    yd = rate @ phi
    if kinematics_flags(kinematics).foreshortening:
        s, sd = _shortening(modes[link], xs, delta, rate)
        local, local_d = np.stack([xs - s, y]), np.stack([-sd, yd])
    else:
        local, local_d = np.stack([xs, y]), np.stack([np.zeros_like(xs), yd])
    out = rd[link][:, None] + Wd[link] @ local + W[link] @ local_d
    return out.T
