"""The assembled model ``M qdd + h + D qd + K q + g = Q u`` (MODEL.md §3–4)."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property
from types import ModuleType
from typing import Any

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.description.arm import ArmDescription
from flexarm.dynamics import _entry, _kernels, energy, kinematics
from flexarm.exceptions import ModelError, ParameterError
from flexarm.modal.shapes import LinkModes

__all__ = ["ArmModel"]

#: Joint torques ``u`` [N m], shape (n,); ``None`` for zero.
Torques = ArrayLike | None
#: One flag per joint, ``True`` where the shaft is held; ``None`` for all free.
HeldShafts = Sequence[bool] | None


def _deprecated_alias(old: str, new: str) -> Callable[..., FloatArray]:
    """A method ``old`` that warns (DeprecationWarning) and calls method ``new``."""

    def alias(self: ArmModel, *args: Any, **kwargs: Any) -> FloatArray:
        warnings.warn(
            f"`ArmModel.{old}` is deprecated; use `ArmModel.{new}`",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(self, new)(*args, **kwargs)

    alias.__name__ = alias.__qualname__ = old
    alias.__doc__ = f"Deprecated name of :meth:`{new}`."
    return alias


@dataclass(frozen=True, kw_only=True, eq=False)
class ArmModel:
    """The assembled dynamic model of an n-link flexible arm.

    Build it with :func:`flexarm.dynamics.assemble.assemble_model`. Coordinates are
    ``q = [theta_1..theta_n, delta_11..delta_1m1, ..., delta_n1..delta_nmn]`` and the
    state is ``x = [q, qd]`` (see :attr:`state_labels`).

    Attributes
    ----------
    arm : ArmDescription
        The arm.
    modes : tuple of LinkModes
        Assumed modes of each link, base to tip.
    stiffness_matrix : ndarray, shape (n_q, n_q)
        ``K`` [N/m]: ``diag(P_i w_ij^2)`` on the modal coordinates, zero on the joints.
    damping_matrix : ndarray, shape (n_q, n_q)
        ``D`` [N s/m]: diagonal, zero on the joint rows.
    damping : str
        The damping rule used (``"paper"``, ``"none"`` or ``"modal:ZETA"``).
    kernel_params : KernelParams
        Packed parameters for :attr:`kernels` (the kinematics' flags included).
    kinematics : str
        ``"small-slope"`` (MODEL.md §3, the default), ``"consistent"`` (second order
        in the slopes: ``E_k = R(y_k'(l_k))`` and axial foreshortening), or one
        correction alone, ``"rotation"`` or ``"foreshortening"``.
    basis : str
        The mode basis of the modal analysis: ``"paper"`` (MODEL.md §2, the
        default) or ``"hub"`` (hub inertia in the links' base conditions); for
        modes passed in, ``"hub"`` if any carries a ``base_inertia``; or a drive
        basis, ``"pinned"`` or ``"shaft"`` (:mod:`flexarm.modal.moment_free`:
        each link's rotation against its shaft a coordinate where the shaft is a
        degree of freedom; docs/modal.md §9).
    basis_shafts : str or None
        The drive a drive basis was built for (``"free"``, ``"held"`` or
        ``"servo"``; a free massless shaft drops its link's relative rotation);
        None for ``"paper"`` and ``"hub"``, which fit every drive.
    kernels : module
        The kernel entry points (read-only): :mod:`flexarm.dynamics._entry` for
        every kinematics (the flags of :attr:`kernel_params` select it), e.g.
        ``model.kernels.forward_dynamics(q, qd, u, free, model.kernel_params)``.

    Examples
    --------
    >>> import numpy as np
    >>> from flexarm import assemble_model, tekweme_two_link
    >>> model = assemble_model(tekweme_two_link(), damping="paper")
    >>> model.n_q, model.coordinate_labels[:3]
    (6, ('theta_1 [rad]', 'theta_2 [rad]', 'delta_1_1 [m]'))
    >>> q = np.zeros(model.n_q)  # stretched, undeformed, at rest: an equilibrium
    >>> bool(np.allclose(model.forward_dynamics(q, q), 0.0))
    True
    >>> M = model.mass_matrix(q)
    >>> bool(np.allclose(M, M.T)), bool(np.all(np.linalg.eigvalsh(M) > 0))
    (True, True)
    """

    arm: ArmDescription
    modes: tuple[LinkModes, ...]
    stiffness_matrix: FloatArray
    damping_matrix: FloatArray
    damping: str
    kernel_params: _kernels.KernelParams
    kinematics: str = "small-slope"
    basis: str = "paper"
    basis_shafts: str | None = None

    def __post_init__(self) -> None:
        # ParameterError if unknown
        rotation, foreshortening = kinematics.kinematics_flags(self.kinematics)
        p = self.kernel_params
        if not (
            isinstance(p, _kernels.KernelParams)
            and (p.rotation, p.foreshortening) == (rotation, foreshortening)
        ):
            raise ModelError(
                "`kernel_params` must be KernelParams with the flags of "
                f"kinematics={self.kinematics!r}"
            )

    @property
    def kernels(self) -> ModuleType:
        """The kernel entry points, :mod:`flexarm.dynamics._entry` (model pickles)."""
        return _entry

    # ------------------------------------------------------------------ sizes
    @property
    def n_links(self) -> int:
        """Number of links n."""
        return len(self.modes)

    @cached_property
    def modes_per_link(self) -> tuple[int, ...]:
        """Assumed modes kept per link ``(m_1, .., m_n)``."""
        return tuple(lm.n_modes for lm in self.modes)

    @cached_property
    def n_q(self) -> int:
        """Number of generalised coordinates ``N = n + sum m_i``."""
        return self.n_links + sum(self.modes_per_link)

    @property
    def n_states(self) -> int:
        """State dimension ``2 N``."""
        return 2 * self.n_q

    @property
    def n_inputs(self) -> int:
        """Number of joint torques n."""
        return self.n_links

    @cached_property
    def coordinate_labels(self) -> tuple[str, ...]:
        """Labels of ``q`` with units, e.g. ``"theta_1 [rad]"``, ``"delta_2_1 [m]"``."""
        labels = [f"theta_{i + 1} [rad]" for i in range(self.n_links)]
        for i, m in enumerate(self.modes_per_link):
            labels += [f"delta_{i + 1}_{j + 1} [m]" for j in range(m)]
        return tuple(labels)

    @cached_property
    def state_labels(self) -> tuple[str, ...]:
        """Labels of ``x = [q, qd]``; rates read ``"d(theta_1)/dt [rad/s]"``."""
        rates = []
        for lab in self.coordinate_labels:
            name, unit = lab.split(" ")
            rates.append(f"d({name})/dt [{unit[1:-1]}/s]")
        return (*self.coordinate_labels, *rates)

    @cached_property
    def input_matrix(self) -> FloatArray:
        """``Q = [I_n 0]^T`` [-], shape (n_q, n)."""
        Q = np.zeros((self.n_q, self.n_links))
        Q[: self.n_links, : self.n_links] = np.eye(self.n_links)
        return Q

    @cached_property
    def joint_stiffness(self) -> FloatArray:
        """Coupling stiffness ``sigma_i`` of each joint [N m/rad], shape (n,)."""
        return np.array([lm.stiffness for lm in self.modes])

    # ----------------------------------------------------------- validation
    def _vec(self, name: str, value: ArrayLike, size: int | None = None) -> FloatArray:
        size = self.n_q if size is None else size
        out = np.asarray(value, dtype=float)
        if out.shape != (size,):
            raise ParameterError(f"`{name}` must have shape ({size},); got {out.shape}")
        if not np.all(np.isfinite(out)):
            raise ParameterError(f"`{name}` must be finite")
        return out

    def free_mask(self, held: HeldShafts = None) -> np.ndarray:
        """Which coordinates are free, shape (n_q,) bool.

        A held joint's ``theta_i`` is not free, except at ``sigma_i = 0`` where holding
        the shaft leaves the link to swing on its hinge (MODEL.md §5).
        """
        free = np.ones(self.n_q, dtype=bool)
        if held is None:
            return free
        flags = tuple(held)
        if len(flags) != self.n_links or not all(
            isinstance(f, bool | np.bool_) for f in flags
        ):
            raise ParameterError(
                f"`held` must be {self.n_links} bools (one per joint); got {held!r}"
            )
        for i, flag in enumerate(flags):
            if flag and self.joint_stiffness[i] != 0.0:
                free[i] = False
        return free

    # ------------------------------------------------------------- dynamics
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """``M(q)``, shape (n_q, n_q), symmetric positive definite (MODEL.md §4)."""
        return self.kernels.mass_matrix(self._vec("q", q), self.kernel_params)

    def bias_forces(self, q: ArrayLike, qd: ArrayLike) -> FloatArray:
        """``h(q, qd) = dM/dt qd - 1/2 d(qd^T M qd)/dq``, shape (n_q,) [N m, N].

        The Coriolis and centrifugal forces (gravity is :meth:`gravity_forces`).
        """
        return self.kernels.bias_forces(
            self._vec("q", q), self._vec("qd", qd), self.kernel_params
        )

    def gravity_forces(self, q: ArrayLike) -> FloatArray:
        """``g(q) = dV_g/dq``, shape (n_q,) [N m, N]; zero without gravity."""
        return self.kernels.gravity_forces(self._vec("q", q), self.kernel_params)

    def forward_dynamics(
        self, q: ArrayLike, qd: ArrayLike, u: Torques = None, held: HeldShafts = None
    ) -> FloatArray:
        """Accelerations ``qdd`` [rad/s^2, m/s^2], shape (n_q,).

        Solves ``M qdd = Q u - h - D qd - K q - g`` on the free coordinates.

        Parameters
        ----------
        q, qd : array_like, shape (n_q,)
            Coordinates and rates.
        u : array_like, shape (n,), optional
            Joint torques [N m]; zero if omitted.
        held : sequence of bool, shape (n,), optional
            Joints whose shaft is held (``theta_i`` fixed, ``qdd = 0`` there; the joint
            row becomes a constraint). A held joint with ``sigma = 0`` stays free.
        """
        uv = np.zeros(self.n_links) if u is None else self._vec("u", u, self.n_links)
        return self.kernels.forward_dynamics(
            self._vec("q", q),
            self._vec("qd", qd),
            uv,
            self.free_mask(held),
            self.kernel_params,
        )

    # --------------------------------------- deprecated names (kept as aliases)
    coriolis_centrifugal = _deprecated_alias("coriolis_centrifugal", "bias_forces")
    gravity_terms = _deprecated_alias("gravity_terms", "gravity_forces")
    accelerations = _deprecated_alias("accelerations", "forward_dynamics")

    def rhs(
        self, t: float, x: ArrayLike, u: Torques = None, held: HeldShafts = None
    ) -> FloatArray:
        """State derivative ``dx/dt = [qd, qdd]``, shape (n_states,).

        Parameters
        ----------
        t : float
            Time [s] (unused: the model is autonomous; kept for the (t, x, u) order).
        x : array_like, shape (n_states,)
            State ``[q, qd]``.
        u : array_like, shape (n,), optional
            Joint torques [N m]; zero if omitted.
        held : sequence of bool, optional
            Held shafts, as in :meth:`forward_dynamics`.
        """
        xv = self._vec("x", x, self.n_states)
        q, qd = xv[: self.n_q], xv[self.n_q :]
        return np.concatenate([qd, self.forward_dynamics(q, qd, u, held)])

    def held_reactions(
        self, q: ArrayLike, qd: ArrayLike, u: Torques = None, held: HeldShafts = None
    ) -> FloatArray:
        """Torque the holding constraint adds at each joint [N m], shape (n,).

        ``tau_i = (M qdd + h + D qd + K q + g)_i - u_i`` on held shafts with ``qdd``
        from :meth:`forward_dynamics`; zero on free joints. The actuator then delivers
        ``u_i + tau_i``.
        """
        qv, qdv = self._vec("q", q), self._vec("qd", qd)
        uv = np.zeros(self.n_links) if u is None else self._vec("u", u, self.n_links)
        free = self.free_mask(held)
        qdd = self.forward_dynamics(qv, qdv, uv, held)
        M, h, g = self.kernels.model_terms(qv, qdv, self.kernel_params)
        lhs = M @ qdd + h + self.damping_matrix @ qdv + self.stiffness_matrix @ qv + g
        tau = lhs[: self.n_links] - uv
        tau[free[: self.n_links]] = 0.0
        return tau

    # ----------------------------------------------------------- kinematics
    def point_position(self, i: int, x: ArrayLike, q: ArrayLike) -> FloatArray:
        """Inertial position [m] of points ``x`` along link ``i`` (0-based).

        Returns shape (2,) for scalar ``x``, else (len(x), 2).
        """
        if not (isinstance(i, int | np.integer) and 0 <= i < self.n_links):
            raise ParameterError(f"`i` must be a link index in [0, {self.n_links - 1}]")
        xs = np.asarray(x, dtype=float)
        L = self.modes[i].length
        if np.any(xs < 0.0) or np.any(xs > L * (1 + 1e-12)):
            raise ParameterError(f"`x` must lie in [0, {L:g}] m along link {i}")
        out = kinematics.point_positions(
            i, xs, self._vec("q", q), self.modes, kinematics=self.kinematics
        )
        return out[0] if xs.ndim == 0 else out

    def joint_positions(self, q: ArrayLike) -> FloatArray:
        """``r_1 .. r_(n+1)`` [m], shape (n + 1, 2); ``r_(n+1)`` is the tip."""
        return kinematics.joint_positions(
            self._vec("q", q), self.modes, kinematics=self.kinematics
        )

    def tip_position(self, q: ArrayLike) -> FloatArray:
        """Tip position ``r_(n+1)`` [m], shape (2,)."""
        return self.joint_positions(q)[-1]

    def _deltas(self, q: FloatArray) -> list[FloatArray]:
        out, k = [], self.n_links
        for m in self.modes_per_link:
            out.append(q[k : k + m])
            k += m
        return out

    def tip_deflection(self, q: ArrayLike) -> float:
        """Tip deflection of the last link ``y_n(l_n)`` [m]."""
        d = self._deltas(self._vec("q", q))[-1]
        return float(self.modes[-1].tip_value @ d)

    def link_deflections(self, q: ArrayLike) -> FloatArray:
        """Tip deflection ``y_i(l_i)`` [m] of every link, shape (n,)."""
        ds = self._deltas(self._vec("q", q))
        pairs = zip(self.modes, ds, strict=True)
        return np.array([lm.tip_value @ d for lm, d in pairs])

    def relative_angles(self, q: ArrayLike) -> FloatArray:
        """``beta_i = theta_i + y_i'(0)`` [rad], shape (n,) — (5)."""
        qv = self._vec("q", q)
        ds = self._deltas(qv)
        return np.array(
            [
                qv[i] + float(lm.base_slope @ d)
                for i, (lm, d) in enumerate(zip(self.modes, ds, strict=True))
            ]
        )

    # -------------------------------------------------------------- energies
    def kinetic_energy(self, q: ArrayLike, qd: ArrayLike) -> float:
        """Kinetic energy ``T`` (18) [J], by quadrature of the point velocities.

        Independent of :meth:`mass_matrix`; equals ``1/2 qd^T M(q) qd``.
        """
        return energy.kinetic_energy(
            self._vec("q", q),
            self._vec("qd", qd),
            self.modes,
            self.arm,
            kinematics=self.kinematics,
        )

    def potential_energy(self, q: ArrayLike) -> float:
        """Potential energy ``V = 1/2 q^T K q`` (+ gravity) (19) [J]."""
        return energy.potential_energy(
            self._vec("q", q),
            self.modes,
            self.arm,
            self.stiffness_matrix,
            kinematics=self.kinematics,
        )

    def total_energy(self, q: ArrayLike, qd: ArrayLike) -> float:
        """``T + V`` [J]; constant when ``u = 0`` and ``D = 0`` (MODEL.md §4)."""
        return self.kinetic_energy(q, qd) + self.potential_energy(q)
