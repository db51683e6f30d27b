"""Natural frequencies and mode shapes of the assembled arm, linearised (MODEL.md §4–5).

About a configuration ``q0`` at rest the equations of motion linearise to

    M(q0) dqdd + D dqd + (K + dg/dq(q0)) dq = Q du,

``h`` being quadratic in ``qd``. The undamped modes solve the generalised symmetric
eigenproblem ``(K + dg/dq) v = w^2 M v`` on the free coordinates: all of them with the
shafts free (``u = 0``; each free joint adds a zero-frequency mechanism mode), or with
the joint angles of held shafts removed (a joint with ``sigma = 0`` stays free: holding
its shaft does not restrain the hinged link, MODEL.md §5).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from flexarm._typing import ArrayLike, FloatArray
from flexarm.dynamics.kinematics import ArmOutline, arm_outline
from flexarm.dynamics.model import ArmModel
from flexarm.exceptions import ParameterError

__all__ = [
    "ModeOutlines",
    "WholeArmModes",
    "gravity_stiffness",
    "mode_outlines",
    "whole_arm_modes",
]

#: Eigenvalues below this fraction of the largest one are zero-frequency modes.
ZERO_TOLERANCE = 1e-12


@dataclass(frozen=True, kw_only=True, eq=False)
class WholeArmModes:
    """Linear modes of the assembled arm about ``q0``.

    Attributes
    ----------
    shafts : str
        ``"free"``, ``"held"`` or ``"mixed"`` (some shafts held).
    held : tuple of bool
        Per joint: whether its shaft was held.
    q0 : ndarray, shape (n_q,)
        Configuration of the linearisation [rad, m].
    free : ndarray of bool, shape (n_q,)
        Coordinates kept in the eigenproblem.
    eigenvalues : ndarray, shape (k,)
        ``w^2`` [rad^2/s^2], ascending, ``k = free.sum()``; zero-frequency modes are
        exactly 0.0; negative values mean a statically unstable ``q0`` (gravity).
    omega : ndarray, shape (k,)
        Natural frequencies ``w = sqrt(max(w^2, 0))`` [rad/s], ascending, zeros first.
    mode_shapes : ndarray, shape (n_q, k)
        Mode shapes in ``q`` (column j is mode j), mass-normalised
        (``v^T M(q0) v = 1``), zero on held coordinates; the largest entry of each
        column is positive.
    labels : tuple of str
        Coordinate labels of the rows of ``mode_shapes``.
    """

    shafts: str
    held: tuple[bool, ...]
    q0: FloatArray
    free: np.ndarray
    eigenvalues: FloatArray
    omega: FloatArray
    mode_shapes: FloatArray
    labels: tuple[str, ...]

    @property
    def frequencies_hz(self) -> FloatArray:
        """Natural frequencies [Hz], shape (k,)."""
        return self.omega / (2.0 * math.pi)

    @property
    def n_zero(self) -> int:
        """Number of zero-frequency (mechanism) modes."""
        return int(np.count_nonzero(self.eigenvalues == 0.0))

    @property
    def elastic_frequencies_hz(self) -> FloatArray:
        """Frequencies [Hz] of the modes with ``w > 0``, shape (k - n_zero,)."""
        return self.frequencies_hz[self.eigenvalues > 0.0]


def _central_difference(
    f: Callable[[FloatArray], FloatArray], q: FloatArray, k: int, eps: float = 1e-3
) -> FloatArray:
    """``df/dq_k`` at ``q`` by five-point central differences (error ~ eps^4)."""
    e = np.zeros(q.size)
    e[k] = eps
    return (f(q - 2 * e) - 8 * f(q - e) + 8 * f(q + e) - f(q + 2 * e)) / (12 * eps)


def gravity_stiffness(model: ArmModel, q0: ArrayLike) -> FloatArray:
    """``dg/dq`` at ``q0`` [N m/rad, N/m], shape (n_q, n_q), symmetrised.

    The Hessian of the gravity potential, by five-point central differences of the
    kernel's ``g(q)`` (error ~ 1e-13 relative); zero without gravity.
    """
    q = np.asarray(q0, dtype=float)
    n_q = model.n_q
    if model.arm.gravity == 0.0:
        return np.zeros((n_q, n_q))
    out = np.zeros((n_q, n_q))
    for k in range(n_q):
        out[:, k] = _central_difference(model.gravity_forces, q, k)
    return 0.5 * (out + out.T)


def _held_flags(model: ArmModel, shafts: object) -> tuple[tuple[bool, ...], str]:
    n = model.n_links
    if isinstance(shafts, str):
        key = shafts.strip().lower()
        if key == "free":
            return (False,) * n, "free"
        if key == "held":
            return (True,) * n, "held"
    elif (
        isinstance(shafts, Sequence)
        and len(shafts) == n
        and all(isinstance(s, bool | np.bool_) for s in shafts)
    ):
        flags = tuple(bool(s) for s in shafts)
        label = "held" if all(flags) else ("free" if not any(flags) else "mixed")
        return flags, label
    raise ParameterError(
        f"`shafts` must be 'free', 'held' or {n} bools (held per joint); got {shafts!r}"
    )


def _fits(model: ArmModel, drives: Sequence[str]) -> None:
    """ParameterError if the model's drive basis was built for another drive."""
    from flexarm.modal.moment_free import check_basis_drive

    check_basis_drive(model.arm, model.basis, model.basis_shafts, drives)


def whole_arm_modes(
    model: ArmModel,
    shafts: str | Sequence[bool] = "free",
    q0: ArrayLike | None = None,
    *,
    theta_ref: ArrayLike | None = None,
) -> WholeArmModes:
    """Linear modes of the assembled arm about ``q0`` (MODEL.md §4–5).

    Parameters
    ----------
    model : ArmModel
        The assembled model.
    shafts : {"free", "held"} or sequence of bool, default "free"
        ``"free"``: ``u = 0``, every joint free (one zero-frequency mode per joint
        without gravity). ``"held"``: every shaft held, its ``theta`` row and column
        removed — except joints with ``sigma = 0``, whose ``theta`` stays free. A
        sequence of bools holds the shafts marked True.
    q0 : array_like, shape (n_q,), optional
        Configuration [rad, m]; default fully stretched, undeformed (zeros). With
        gravity it should be an equilibrium; otherwise the result is the tangent
        problem at ``q0``.
    theta_ref : array_like, shape (n,), optional
        Shaft angles [rad] of an undeformed configuration, ``q0 = [theta_ref, 0]``;
        not together with ``q0``.

    Returns
    -------
    WholeArmModes

    Raises
    ------
    ParameterError
        Bad ``shafts`` or ``q0``.

    Examples
    --------
    >>> from flexarm import assemble_model, tekweme_two_link
    >>> model = assemble_model(tekweme_two_link(stiffness=300.0), damping="none")
    >>> whole_arm_modes(model, shafts="held").frequencies_hz.round(4)  # Hz
    array([ 1.0325,  5.1071, 25.4121, 56.737 ])
    >>> whole_arm_modes(model, shafts="free").n_zero  # one mechanism mode per joint
    2
    """
    if not isinstance(model, ArmModel):
        raise ParameterError("`model` must be an ArmModel (see assemble_model)")
    held, label = _held_flags(model, shafts)
    _fits(model, ["held" if h else "free" for h in held])
    if theta_ref is not None:
        if q0 is not None:
            raise ParameterError("give `q0` or `theta_ref`, not both")
        theta = np.asarray(theta_ref, dtype=float)
        if theta.shape != (model.n_links,):
            raise ParameterError(
                f"`theta_ref` must have shape ({model.n_links},), one shaft angle "
                f"per joint [rad]; got shape {theta.shape}"
            )
        q0 = np.concatenate([theta, np.zeros(model.n_q - model.n_links)])
    if q0 is None:
        q = np.zeros(model.n_q)
    else:
        q = np.asarray(q0, dtype=float)
        if q.shape != (model.n_q,) or not np.all(np.isfinite(q)):
            raise ParameterError(
                f"`q0` must be finite with shape ({model.n_q},); got shape {q.shape}"
            )
    free = model.free_mask(held)
    M = model.mass_matrix(q)
    K = model.stiffness_matrix + gravity_stiffness(model, q)
    idx = np.flatnonzero(free)
    lam, vec = eigh(K[np.ix_(idx, idx)], M[np.ix_(idx, idx)])
    scale = np.abs(lam).max() if lam.size else 0.0
    lam = np.where(np.abs(lam) <= ZERO_TOLERANCE * scale, 0.0, lam)
    order = np.argsort(lam, kind="stable")
    lam, vec = lam[order], vec[:, order]
    shapes = np.zeros((model.n_q, idx.size))
    shapes[idx] = vec
    for j in range(idx.size):
        k = int(np.argmax(np.abs(shapes[:, j])))
        if shapes[k, j] < 0.0:
            shapes[:, j] = -shapes[:, j]
    return WholeArmModes(
        shafts=label,
        held=held,
        q0=q,
        free=free,
        eigenvalues=lam,
        omega=np.sqrt(np.maximum(lam, 0.0)),
        mode_shapes=shapes,
        labels=model.coordinate_labels,
    )


@dataclass(frozen=True, kw_only=True, eq=False)
class ModeOutlines:
    """The whole-arm mode shapes drawn as the deformed arm.

    Attributes
    ----------
    undeformed : ArmOutline
        The arm at ``q0`` (joints (n + 1, 2), links (n, k, 2)) [m].
    deformed : tuple of ArmOutline
        The arm displaced along each mode j (column ``v_j`` of ``mode_shapes``),
        linearised: ``p(q0) + a_j dp/dq(q0) v_j`` for every drawn point [m].
    amplitudes : ndarray, shape (n_modes,)
        ``a_j`` [-] (on the mass-normalised ``v_j``): the largest displacement of a
        drawn point is ``size`` times the arm's length.
    frequencies_hz : ndarray, shape (n_modes,)
        The modes' natural frequencies [Hz].
    shafts : str
        As in :class:`WholeArmModes`.
    """

    undeformed: ArmOutline
    deformed: tuple[ArmOutline, ...]
    amplitudes: FloatArray
    frequencies_hz: FloatArray
    shafts: str


def mode_outlines(
    modes: WholeArmModes,
    model: ArmModel,
    *,
    size: float = 0.15,
    n_points: int = 41,
) -> ModeOutlines:
    """Each whole-arm mode as the deformed arm, by the kinematics of MODEL.md §3.

    Parameters
    ----------
    modes : WholeArmModes
        From :func:`whole_arm_modes` of ``model``.
    model : ArmModel
        The model (its link modes give ``y_i(x)``, its ``kinematics`` the drawing).
    size : float, default 0.15
        The largest displacement of a point of the arm, as a fraction of the arm's
        length ``sum l_i`` [-]; in (0, 1].
    n_points : int
        Points along each link.

    Returns
    -------
    ModeOutlines
        The arm at ``q0`` and displaced by ``a_j dp/dq v_j`` (the linear mode: the
        outline's derivative along ``v_j``, by central differences of
        :func:`flexarm.dynamics.kinematics.arm_outline`), ``a_j`` such that every
        mode is drawn equally large whatever its normalisation.
    """
    if not (isinstance(size, int | float) and 0.0 < size <= 1.0):
        raise ParameterError(f"`size` must be in (0, 1]; got {size!r}")
    q0 = modes.q0
    reach = float(sum(lm.length for lm in model.modes))

    def outline(q: FloatArray) -> ArmOutline:
        return arm_outline(
            q, model.modes, kinematics=model.kinematics, n_points=n_points
        )

    base = outline(q0)
    amplitudes, deformed = [], []
    for j in range(modes.mode_shapes.shape[1]):
        v = modes.mode_shapes[:, j]
        eps = 1e-6 / max(float(np.max(np.abs(v))), 1e-300)
        # a mode is linear: every drawn point moves along the derivative of the
        # outline in the direction v (central difference, error ~ eps^2)
        up, down = outline(q0 + eps * v), outline(q0 - eps * v)
        d_links = (up.links - down.links) / (2 * eps)
        d_joints = (up.joints - down.joints) / (2 * eps)
        rate = float(np.max(np.hypot(d_links[..., 0], d_links[..., 1])))
        a = size * reach / rate if rate > 0.0 else 0.0
        amplitudes.append(a)
        deformed.append(
            ArmOutline(
                joints=base.joints + a * d_joints, links=base.links + a * d_links
            )
        )
    return ModeOutlines(
        undeformed=base,
        deformed=tuple(deformed),
        amplitudes=np.array(amplitudes),
        frequencies_hz=modes.frequencies_hz,
        shafts=modes.shafts,
    )
