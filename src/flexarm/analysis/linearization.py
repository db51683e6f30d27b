"""Linearisation of the assembled arm about a configuration at rest (MODEL.md §4, §7).

With ``x = [q, qd]`` and ``f(x, u) = [qd, qdd(q, qd, u)]`` the model is linearised about
``(q0, qd = 0, u0)``. ``h`` is quadratic in ``qd``, so at rest

    d qdd / d qd = -M^-1 D,
    d qdd / d q  = -M^-1 (K + dg/dq) - M^-1 (dM/dq_k qdd0)_k,
    d qdd / d u  =  M^-1 Q,

with ``qdd0 = M^-1 (Q u0 - K q0 - g(q0))``; the last term of ``d qdd/dq`` vanishes at an
equilibrium. The three drives of MODEL.md §7:

- ``free``: inputs the joint torques ``u_i`` [N m].
- ``held``: held shafts leave the state; the input is the prescribed shaft
  acceleration ``theta_i_ddot`` [rad/s^2]; the flexible rows
  ``M_dt thdd + M_dd deltadd + ... = 0`` give ``B = -M_dd^-1 M_dt``.
- ``servo``: ``u = kp (theta_ref - theta) + kd (theta_ref_dot - theta_dot) + u0``:
  ``K + diag(kp)`` and ``D + diag(kd)`` on the joint rows, inputs ``theta_ref_i``
  [rad] and ``theta_ref_i_dot`` [rad/s] (deviations from ``theta_ref = theta0``).

A joint with ``sigma = 0`` held or servoed drives only its shaft: its ``theta`` stays
in the state, unrestrained, and its input column is zero.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.linalg import cho_factor, cho_solve

from flexarm import _validate as v
from flexarm._typing import ArrayLike, FloatArray
from flexarm.analysis import export
from flexarm.analysis.outputs import output_rows, state_names
from flexarm.analysis.whole_arm import (
    _central_difference,
    _fits,
    _held_flags,
    gravity_stiffness,
    whole_arm_modes,
)
from flexarm.dynamics.model import ArmModel
from flexarm.exceptions import ParameterError

__all__ = ["SHAFT_DRIVES", "LinearModel", "linearize"]

#: The drives of :func:`linearize` (MODEL.md §7).
SHAFT_DRIVES = ("free", "held", "servo")

#: A closed-loop eigenvalue is oscillatory when ``Im > this * |lambda|``.
_OSCILLATORY = 1e-9


@dataclass(frozen=True, kw_only=True, eq=False)
class LinearModel:
    """``dx/dt = A x + B u``, ``y = C x + D u`` about ``(q0, 0, u0)``.

    Attributes
    ----------
    A : ndarray, shape (n_x, n_x)
        State matrix [1/s, 1/s^2]; ``n_x = 2 k`` with ``k`` free coordinates.
    B : ndarray, shape (n_x, n_u)
        Input matrix (the inputs :attr:`inputs`, in :attr:`input_units`).
    C : ndarray, shape (n_y, n_x)
        Output matrix: the linearised output maps :attr:`outputs`.
    D : ndarray, shape (n_y, n_u)
        Feedthrough: zero.
    q0 : ndarray, shape (n_q,)
        Linearisation point [rad, m].
    u0 : ndarray, shape (n,)
        Joint torque at the linearisation point [N m] (servo: the feed-forward).
    free : ndarray of bool, shape (n_q,)
        Coordinates kept (held shafts removed).
    state_labels : tuple of str
        Labels with units of the state, e.g. ``"d(theta_1)/dt [rad/s]"``.
    states, inputs, outputs : tuple of str
        Names: ``theta_i``, ``delta_i_j``, ``theta_i_dot``, ``delta_i_j_dot`` (the
        CSV names of ``flexarm simulate``); ``u_i``, ``theta_i_ddot`` or
        ``theta_ref_i``, ``theta_ref_i_dot``; the outputs asked for.
    state_units, input_units, output_units : tuple of str
        Their units (``rad``, ``m``, ``rad/s``, ``N m``, ...).
    shafts : str
        ``"free"``, ``"held"``, ``"servo"`` or ``"mixed"`` (some shafts held).
    frequencies_hz : ndarray
        Free and held: the undamped natural frequencies [Hz], zero modes as 0.0
        first (those of :func:`~flexarm.analysis.whole_arm.whole_arm_modes`). Servo:
        ``|lambda| / (2 pi)`` of the oscillatory closed-loop eigenvalues, ascending.
    damping_ratios : ndarray or None
        Servo: ``-Re(lambda) / |lambda|`` beside :attr:`frequencies_hz`; else None.
    kp, kd : ndarray, shape (n,), or None
        Servo gains as applied [N m/rad, N m s/rad] (zero at joints with
        ``sigma = 0``, whose servo drives only the shaft); None for other drives.
    name : str
        The arm's name.
    basis : str
        The model's mode basis (:attr:`flexarm.dynamics.model.ArmModel.basis`).
    """

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    q0: FloatArray
    u0: FloatArray
    free: np.ndarray
    state_labels: tuple[str, ...]
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    state_units: tuple[str, ...]
    input_units: tuple[str, ...]
    output_units: tuple[str, ...]
    shafts: str
    frequencies_hz: FloatArray
    damping_ratios: FloatArray | None = None
    kp: FloatArray | None = None
    kd: FloatArray | None = None
    name: str = ""
    basis: str = "paper"

    @property
    def n_states(self) -> int:
        """Dimension of the reduced state."""
        return int(self.A.shape[0])

    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A`` [1/s], complex, shape (n_x,)."""
        return np.linalg.eigvals(self.A)

    def oscillatory_modes(self) -> tuple[FloatArray, FloatArray]:
        """``(f, zeta)`` of the oscillatory eigenvalues of ``A``, by ascending ``f``.

        ``f = |lambda| / (2 pi)`` [Hz], ``zeta = -Re(lambda) / |lambda|`` (the design
        modes of MODEL.md §7).
        """
        return _oscillatory(self.poles())

    def frequency_response(self, frequencies_hz: ArrayLike) -> np.ndarray:
        """``G(i w) = C (i w I - A)^-1 B + D``, complex, shape (n_y, n_u, n_f)."""
        f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
        eye = np.eye(self.n_states)
        out = np.empty((self.C.shape[0], self.B.shape[1], f.size), dtype=complex)
        for k, fk in enumerate(f):
            s = 2j * math.pi * fk
            out[:, :, k] = self.C @ np.linalg.solve(s * eye - self.A, self.B) + self.D
        return out

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (the keys of ``flexarm linearize --json``)."""
        return export.as_dict(self)

    def to_json(self) -> str:
        """The model as one line of JSON (see :meth:`as_dict`)."""
        return export.to_json(self)

    def to_control(self) -> Any:
        """A python-control ``StateSpace`` with the state, input and output names.

        Raises
        ------
        ModuleNotFoundError
            python-control is not installed (``pip install "flexarm[control]"``).
        """
        return export.to_control(self)

    def to_mat(self, path: str | Path) -> Path:
        """Write a MATLAB ``.mat`` file for ``ss(A, B, C, D, 'StateName', ...)``."""
        return export.to_mat(self, path)

    def to_npz(self, path: str | Path) -> Path:
        """Write the matrices, names and units as a NumPy ``.npz`` file."""
        return export.to_npz(self, path)

    def save(self, path: str | Path) -> Path:
        """Write by suffix: ``.mat``, ``.json`` or ``.npz``."""
        return export.save(self, path)


def _oscillatory(poles: np.ndarray) -> tuple[FloatArray, FloatArray]:
    mag = np.abs(poles)
    osc = poles.imag > _OSCILLATORY * np.maximum(mag, 1e-300)
    lam, mag = poles[osc], mag[osc]
    order = np.argsort(mag, kind="stable")
    return mag[order] / (2.0 * math.pi), -lam.real[order] / mag[order]


def _mass_derivatives(model: ArmModel, q: FloatArray, eps: float = 1e-3) -> FloatArray:
    """``dM/dq_k`` by five-point central differences, shape (n_q, n_q, n_q)."""
    n_q = model.n_q
    out = np.zeros((n_q, n_q, n_q))
    for k in range(n_q):
        out[k] = _central_difference(model.mass_matrix, q, k, eps)
    return out


def _drive(
    model: ArmModel, shafts: object, kp: ArrayLike | None, kd: ArrayLike | None
) -> tuple[tuple[bool, ...], str, FloatArray | None, FloatArray | None]:
    """Held flags, the drive label and the servo gains (None unless servo)."""
    n = model.n_links
    if isinstance(shafts, str) and shafts.strip().lower() == "servo":
        return (
            (False,) * n,
            "servo",
            v.servo_gains("kp", kp, n),
            v.servo_gains("kd", kd, n),
        )
    if kp is not None or kd is not None:
        raise ParameterError("`kp` and `kd` are for shafts='servo' only")
    try:
        held, label = _held_flags(model, shafts)
    except ParameterError as err:
        raise ParameterError(
            f"`shafts` must be 'free', 'held', 'servo' or {n} bools (held per "
            f"joint); got {shafts!r}"
        ) from err
    return held, label, None, None


def _default_outputs(n: int, reduced: bool) -> tuple[str, ...]:
    if reduced:
        return ("tip_deflection",)
    return ("tip_y", *(f"theta_{i + 1}" for i in range(n)))


def _output_list(
    outputs: str | Sequence[str] | None, n: int, reduced: bool, states: tuple[str, ...]
) -> tuple[str, ...]:
    if outputs is None:
        return _default_outputs(n, reduced)
    if isinstance(outputs, str):
        if outputs.strip() == "states":
            return states
        return tuple(p.strip() for p in outputs.split(",") if p.strip())
    return tuple(outputs)


def linearize(
    model: ArmModel,
    q0: ArrayLike | None = None,
    u0: ArrayLike | None = None,
    *,
    shafts: str | Sequence[bool] = "free",
    kp: ArrayLike | None = None,
    kd: ArrayLike | None = None,
    outputs: str | Sequence[str] | None = None,
) -> LinearModel:
    """Linearise the arm about ``(q0, qd = 0, u0)`` under one drive (MODEL.md §7).

    Parameters
    ----------
    model : ArmModel
        The assembled model.
    q0 : array_like, shape (n_q,), optional
        Configuration [rad, m]; default stretched and undeformed (zeros). Servo: the
        reference is ``theta_ref = theta0``.
    u0 : array_like, shape (n,), optional
        Joint torques [N m] (servo: the feed-forward); default zero.
    shafts : {"free", "held", "servo"} or sequence of bool, default "free"
        The drive. Held shafts (``theta_i`` prescribed) are removed from the state;
        a sequence of bools holds the shafts marked True. A held or servoed joint
        with ``sigma = 0`` stays free (MODEL.md §5, §7).
    kp, kd : array_like, shape (n,), or float, optional
        Servo gains [N m/rad, N m s/rad], >= 0; required with ``shafts="servo"``.
    outputs : sequence of str, comma-separated str or "states", optional
        Among ``theta_i``, ``beta_i``, ``tip_x``, ``tip_y``, ``tip_deflection``,
        ``y_i_tip``, ``root_moment_i`` and the state names; ``"states"``: ``C = I``.
        Default ``tip_y`` and the shaft angles; with held shafts ``tip_deflection``.

    Returns
    -------
    LinearModel

    Raises
    ------
    ParameterError
        Bad ``q0``, ``u0``, ``shafts``, gains, or an output that is unknown or
        depends on a held shaft angle.

    Examples
    --------
    Held shafts leave the four modal coordinates of the Table 1 arm; undamped, the
    poles are ``+-i w`` at the whole-arm frequencies.

    >>> import numpy as np
    >>> from flexarm import assemble_model, tekweme_two_link
    >>> model = assemble_model(tekweme_two_link(stiffness=300.0), damping="none")
    >>> lin = linearize(model, shafts="held")
    >>> lin.A.shape, lin.states[0], lin.inputs, lin.outputs
    ((8, 8), 'delta_1_1', ('theta_1_ddot', 'theta_2_ddot'), ('tip_deflection',))
    >>> w = lin.poles().imag
    >>> np.sort(w[w > 0]) / (2 * np.pi)  # Hz
    array([ 1.032518,  5.107137, 25.412122, 56.736999])
    >>> lin.frequencies_hz.round(4)
    array([ 1.0325,  5.1071, 25.4121, 56.737 ])
    """
    if not isinstance(model, ArmModel):
        raise ParameterError("`model` must be an ArmModel (see assemble_model)")
    held, label, kp_v, kd_v = _drive(model, shafts, kp, kd)
    n = model.n_links
    _fits(
        model, ["servo" if label == "servo" else "held" if h else "free" for h in held]
    )
    q = np.zeros(model.n_q) if q0 is None else np.asarray(q0, dtype=float)
    if q.shape != (model.n_q,) or not np.all(np.isfinite(q)):
        raise ParameterError(f"`q0` must be finite with shape ({model.n_q},)")
    u = np.zeros(n) if u0 is None else np.asarray(u0, dtype=float)
    if u.shape != (n,) or not np.all(np.isfinite(u)):
        raise ParameterError(f"`u0` must be finite with shape ({n},)")
    # joints whose shaft the drive moves (sigma = 0: the shaft drives nothing)
    hinged = model.joint_stiffness == 0.0
    free = model.free_mask(held)
    idx = np.flatnonzero(free)
    k = idx.size
    K_full = model.stiffness_matrix + gravity_stiffness(model, q)
    D_full = model.damping_matrix.copy()
    if kp_v is not None and kd_v is not None:
        kp_v = np.where(hinged, 0.0, kp_v)
        kd_v = np.where(hinged, 0.0, kd_v)
        K_full[:n, :n] += np.diag(kp_v)
        D_full[:n, :n] += np.diag(kd_v)
    M_full = model.mass_matrix(q)
    M = M_full[np.ix_(idx, idx)]
    if (
        label == "servo"
        and kp_v is not None
        and kd_v is not None
        and _massless_shafts(model).size
    ):
        parts = _massless_servo(
            model, q, u, M_full, K_full, D_full, kp_v, kd_v, outputs
        )
        return _linear_model(model, q, u, label, kp_v, kd_v, parts)
    chol = cho_factor(M)
    r0 = model.input_matrix @ u - model.stiffness_matrix @ q - model.gravity_forces(q)
    qdd0 = cho_solve(chol, r0[idx])
    dqdd_dq = -cho_solve(chol, K_full[np.ix_(idx, idx)])
    if np.abs(qdd0).max(initial=0.0) > 0.0:
        dM = _mass_derivatives(model, q)[np.ix_(idx, idx, idx)]
        dqdd_dq -= cho_solve(chol, np.einsum("kij,j->ik", dM, qdd0))
    A = np.zeros((2 * k, 2 * k))
    A[:k, k:] = np.eye(k)
    A[k:, :k] = dqdd_dq
    A[k:, k:] = -cho_solve(chol, D_full[np.ix_(idx, idx)])

    Q = model.input_matrix[idx]
    if kp_v is not None and kd_v is not None:
        inputs = (
            *(f"theta_ref_{i + 1}" for i in range(n)),
            *(f"theta_ref_{i + 1}_dot" for i in range(n)),
        )
        input_units = ("rad",) * n + ("rad/s",) * n
        Bq = np.hstack([Q @ np.diag(kp_v), Q @ np.diag(kd_v)])
    else:
        inputs = tuple(
            f"theta_{i + 1}_ddot" if held[i] else f"u_{i + 1}" for i in range(n)
        )
        input_units = tuple("rad/s^2" if held[i] else "N m" for i in range(n))
        Bq = np.zeros((k, n))
        for i in range(n):
            if not held[i]:
                Bq[:, i] = Q[:, i]
            elif not hinged[i]:  # M_dt thdd on the right-hand side
                Bq[:, i] = -M_full[idx, i]
    B = np.zeros((2 * k, Bq.shape[1]))
    B[k:] = cho_solve(chol, Bq)

    names, units = state_names(model)
    kept = np.concatenate([free, free])
    states = tuple(s for s, keep in zip(names, kept, strict=True) if keep)
    state_units = tuple(s for s, keep in zip(units, kept, strict=True) if keep)
    out_names = _output_list(outputs, n, bool(np.any(~free)), states)
    C, output_units = output_rows(model, out_names, q, kept)
    labels = model.state_labels
    state_labels = tuple(labels[i] for i in idx) + tuple(
        labels[model.n_q + i] for i in idx
    )
    if label == "servo":
        freqs, zetas = _oscillatory(np.linalg.eigvals(A))
    else:
        freqs, zetas = whole_arm_modes(model, held, q).frequencies_hz, None
    parts = {
        "A": A,
        "B": B,
        "C": C,
        "D": np.zeros((C.shape[0], B.shape[1])),
        "free": free,
        "state_labels": state_labels,
        "states": states,
        "inputs": inputs,
        "outputs": out_names,
        "state_units": state_units,
        "input_units": input_units,
        "output_units": output_units,
        "frequencies_hz": np.asarray(freqs, dtype=float),
        "damping_ratios": zetas,
    }
    return _linear_model(model, q, u, label, kp_v, kd_v, parts)


def _linear_model(
    model: ArmModel,
    q: FloatArray,
    u: FloatArray,
    label: str,
    kp: FloatArray | None,
    kd: FloatArray | None,
    parts: dict[str, Any],
) -> LinearModel:
    """The :class:`LinearModel` of ``linearize``: ``parts`` (matrices, names, units,
    frequencies) beside the linearisation point, the drive and the model's names."""
    return LinearModel(
        **parts,
        q0=q,
        u0=u,
        shafts=label,
        kp=kp,
        kd=kd,
        name=model.arm.name,
        basis=model.basis,
    )


def _massless_shafts(model: ArmModel) -> np.ndarray:
    """Joints whose servoed shaft is a massless degree of freedom of a drive basis.

    In the ``"pinned"`` and ``"shaft"`` bases the link's rotation against its shaft
    is a coordinate (0 < sigma < inf); with ``J_r = 0`` the shaft then carries no
    inertia and ``M`` is singular along it (docs/modal.md §9).
    """
    from flexarm.modal.moment_free import has_relative_rotation

    if model.basis_shafts is None:
        return np.zeros(0, dtype=np.int64)
    return np.array(
        [
            i
            for i, j in enumerate(model.arm.joints)
            if j.rotor_inertia == 0.0 and has_relative_rotation(j, "servo")
        ],
        dtype=np.int64,
    )


def _massless_servo(
    model: ArmModel,
    q: FloatArray,
    u: FloatArray,
    M: FloatArray,
    K: FloatArray,
    D: FloatArray,
    kp_v: FloatArray,
    kd_v: FloatArray,
    outputs: str | Sequence[str] | None,
) -> dict[str, Any]:
    """The servo loop with massless shafts: a first-order state per shaft.

    ``M`` (n_q, n_q) is singular along each massless shaft's rotation ``N_s`` (the
    shaft turning, its link still). With ``q = V r + N s``, ``s`` the massless shaft
    angles (``N`` has the identity on their rows, ``V`` selects the other
    coordinates), ``M`` becomes ``diag(M_rr, 0)`` and the shaft rows are first order,

        D_ss sd = B_s u - K_sr r - K_ss s - D_sr rd,
        M_rr rdd = B_r u - K_rr r - K_rs s - D_rr rd - D_rs sd,

    the state is ``x = [r, rd, s]`` (``2 n_q - n_s``). The ``r`` of a link with a
    massless shaft is its coordinate in the frame that turns with the link
    (``delta + theta_i e``, named ``delta_i_j_link``). Returns the ``parts`` of
    :func:`_linear_model`.
    """
    from scipy.linalg import eigh

    n = model.n_links
    n_q = model.n_q
    s_idx = _massless_shafts(model)
    ns = s_idx.size
    r_idx = np.setdiff1d(np.arange(n_q), s_idx)
    nr = r_idx.size
    r0 = model.input_matrix @ u - model.stiffness_matrix @ q - model.gravity_forces(q)
    if np.abs(r0).max(initial=0.0) > 1e-9 * max(1.0, float(np.abs(K).max())):
        raise ParameterError(
            "servo shafts without inertia (J_r = 0) in a drive basis linearise "
            "about an equilibrium only (q0, u0 at rest)"
        )
    lam, vec = eigh(M)
    top = float(lam.max())
    if lam[ns - 1] > 1e-9 * top or (nr and lam[ns] <= 1e-9 * top):
        raise ParameterError(
            "the mass matrix is not singular along the massless shafts alone; "
            "give the rotors an inertia or use basis='hub'"
        )
    null = vec[:, :ns]
    N = null @ np.linalg.inv(null[s_idx, :])
    T = np.zeros((n_q, n_q))
    T[r_idx, np.arange(nr)] = 1.0
    T[:, nr:] = N
    Mt, Kt, Dt = T.T @ M @ T, T.T @ K @ T, T.T @ D @ T
    Q = model.input_matrix
    Bq = np.hstack([Q @ np.diag(kp_v), Q @ np.diag(kd_v)])
    Bt = T.T @ Bq
    Dss = Dt[nr:, nr:]
    if np.any(kd_v[s_idx] <= 0.0):
        raise ParameterError(
            "servo shafts without inertia (J_r = 0) in a drive basis need kd > 0 "
            "(a massless shaft's equation is first order in its angle)"
        )
    g_r = -np.linalg.solve(Dss, Kt[nr:, :nr])
    g_rd = -np.linalg.solve(Dss, Dt[nr:, :nr])
    g_s = -np.linalg.solve(Dss, Kt[nr:, nr:])
    g_u = np.linalg.solve(Dss, Bt[nr:])
    chol = cho_factor(Mt[:nr, :nr])
    d_rs = Dt[:nr, nr:]
    A = np.zeros((2 * nr + ns, 2 * nr + ns))
    A[:nr, nr : 2 * nr] = np.eye(nr)
    A[nr : 2 * nr, :nr] = -cho_solve(chol, Kt[:nr, :nr] + d_rs @ g_r)
    A[nr : 2 * nr, nr : 2 * nr] = -cho_solve(chol, Dt[:nr, :nr] + d_rs @ g_rd)
    A[nr : 2 * nr, 2 * nr :] = -cho_solve(chol, Kt[:nr, nr:] + d_rs @ g_s)
    A[2 * nr :, :nr] = g_r
    A[2 * nr :, nr : 2 * nr] = g_rd
    A[2 * nr :, 2 * nr :] = g_s
    B = np.zeros((A.shape[0], 2 * n))
    B[nr : 2 * nr] = cho_solve(chol, Bt[:nr] - d_rs @ g_u)
    B[2 * nr :] = g_u
    # the physical state from x: q = V r + N s, qd = V rd + N sd
    to_q = np.hstack([T[:, :nr], np.zeros((n_q, nr)), N])
    to_qd = np.hstack([N @ g_r, T[:, :nr] + N @ g_rd, N @ g_s])
    names, units = state_names(model)
    coords = [names[k] for k in r_idx]
    link_rows = {int(k) for k in np.flatnonzero(np.any(N[:, :] != 0.0, axis=1))}
    coords = [
        f"{c}_link" if int(k) in link_rows and c.startswith("delta") else c
        for c, k in zip(coords, r_idx, strict=True)
    ]
    states = (
        *coords,
        *(f"{c}_dot" for c in coords),
        *(names[k] for k in s_idx),
    )
    state_units = (
        *(units[k] for k in r_idx),
        *(units[n_q + k] for k in r_idx),
        *(units[k] for k in s_idx),
    )
    labels = model.state_labels
    state_labels = (
        *(labels[k] for k in r_idx),
        *(labels[n_q + k] for k in r_idx),
        *(labels[k] for k in s_idx),
    )
    if isinstance(outputs, str) and outputs.strip() == "states":
        out_names: tuple[str, ...] = states
        C = np.eye(A.shape[0])
        Dy = np.zeros((A.shape[0], B.shape[1]))
        output_units = state_units
    else:
        out_names = _output_list(outputs, n, False, names)
        C_phys, output_units = output_rows(
            model, out_names, q, np.ones(2 * n_q, dtype=bool)
        )
        C = C_phys[:, :n_q] @ to_q + C_phys[:, n_q:] @ to_qd
        Dy = C_phys[:, n_q:] @ (N @ g_u)
    freqs, zetas = _oscillatory(np.linalg.eigvals(A))
    return {
        "A": A,
        "B": B,
        "C": C,
        "D": Dy,
        "free": np.ones(n_q, dtype=bool),
        "state_labels": state_labels,
        "states": states,
        "inputs": (
            *(f"theta_ref_{i + 1}" for i in range(n)),
            *(f"theta_ref_{i + 1}_dot" for i in range(n)),
        ),
        "outputs": out_names,
        "state_units": state_units,
        "input_units": ("rad",) * n + ("rad/s",) * n,
        "output_units": output_units,
        "frequencies_hz": np.asarray(freqs, dtype=float),
        "damping_ratios": zetas,
    }
