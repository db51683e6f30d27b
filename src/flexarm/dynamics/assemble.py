"""Assemble the dynamic model of an arm from its description and modes (MODEL.md §4)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.description.arm import ArmDescription
from flexarm.dynamics._consistent import consistent_params
from flexarm.dynamics._kernels import KernelParams, link_block, pack_params
from flexarm.dynamics.kinematics import kinematics_flags
from flexarm.dynamics.model import ArmModel
from flexarm.exceptions import ModelError, ParameterError
from flexarm.modal.shapes import LinkModes

__all__ = [
    "Damping",
    "DampingSpec",
    "assemble_model",
    "damping_diagonal",
    "parse_damping",
]

DampingSpec = str | tuple[str, float]


class Damping(NamedTuple):
    """A parsed damping rule (unpacks as ``kind, zeta``).

    Attributes
    ----------
    kind : str
        ``"paper"``, ``"none"`` or ``"modal"``.
    zeta : float
        Damping ratio [-] (0 unless ``kind == "modal"``).

    Examples
    --------
    >>> parse_damping("modal:0.02")
    Damping(kind='modal', zeta=0.02)
    >>> kind, zeta = parse_damping("paper")
    >>> kind, zeta
    ('paper', 0.0)
    """

    kind: str
    zeta: float


def parse_damping(damping: object) -> Damping:
    """Normalise a damping specification to a :class:`Damping` ``(kind, zeta)``.

    Parameters
    ----------
    damping : str or tuple
        ``"paper"`` (``D_jj = 0.1 sqrt(K_jj)``), ``"none"``, ``("modal", zeta)`` or
        ``"modal:ZETA"`` (``D_jj = 2 zeta P w_j``), with ``zeta`` in [0, inf).

    Returns
    -------
    Damping
        ``kind`` (``"paper"``, ``"none"`` or ``"modal"``) and ``zeta``, the damping
        ratio [-] (0 unless ``kind == "modal"``); unpacks as ``kind, zeta``.

    Raises
    ------
    ParameterError
        If ``damping`` is none of the forms above or ``zeta`` is negative or infinite.
    """
    msg = (
        "`damping` must be 'paper', 'none', ('modal', zeta) or 'modal:ZETA' "
        f"with zeta >= 0; got {damping!r}"
    )
    if isinstance(damping, str):
        text = damping.strip().lower()
        if text in ("paper", "none"):
            return Damping(text, 0.0)
        if text.startswith("modal:"):
            try:
                zeta = float(text.split(":", 1)[1])
            except ValueError as err:
                raise ParameterError(msg) from err
        else:
            raise ParameterError(msg)
    elif (
        isinstance(damping, tuple)
        and len(damping) == 2
        and isinstance(damping[0], str)
        and damping[0].strip().lower() == "modal"
    ):
        try:
            zeta = float(damping[1])
        except (TypeError, ValueError) as err:
            raise ParameterError(msg) from err
    else:
        raise ParameterError(msg)
    if not (0.0 <= zeta < math.inf):
        raise ParameterError(msg)
    return Damping("modal", zeta)


def damping_diagonal(modes: Sequence[LinkModes], damping: object) -> FloatArray:
    """Diagonal of ``D`` on the modal coordinates [N s/m], shape (sum m_i,)."""
    kind, zeta = parse_damping(damping)
    parts = []
    for lm in modes:
        k = np.diag(lm.modal_stiffness)
        if kind == "paper":
            parts.append(0.1 * np.sqrt(k))
        elif kind == "modal":
            parts.append(2.0 * zeta * lm.scale * lm.omega)
        else:
            parts.append(np.zeros(lm.n_modes))
    return np.concatenate(parts) if parts else np.zeros(0)


def _check_modes(
    arm: ArmDescription, modes: Sequence[LinkModes]
) -> tuple[LinkModes, ...]:
    out = tuple(modes)
    if len(out) != arm.n_links:
        raise ModelError(
            f"`modes` must hold one LinkModes per link: {arm.n_links} links, "
            f"got {len(out)}"
        )
    for i, (lm, link, joint) in enumerate(zip(out, arm.links, arm.joints, strict=True)):
        if not isinstance(lm, LinkModes):
            raise ModelError(f"`modes[{i}]` must be a LinkModes")
        for name, a, b in (
            ("length", lm.length, link.length),
            ("linear_density", lm.linear_density, link.linear_density),
            ("flexural_rigidity", lm.flexural_rigidity, link.flexural_rigidity),
        ):
            if not math.isclose(a, b, rel_tol=1e-12):
                raise ModelError(f"`modes[{i}].{name}` = {a:g} but link {i} has {b:g}")
        both_inf = math.isinf(lm.stiffness) and math.isinf(joint.stiffness)
        same = both_inf or math.isclose(lm.stiffness, joint.stiffness, rel_tol=1e-12)
        if not same:
            raise ModelError(
                f"`modes[{i}].stiffness` = {lm.stiffness:g} but joint {i} has "
                f"{joint.stiffness:g}"
            )
    return out


def _pack(
    arm: ArmDescription,
    modes: tuple[LinkModes, ...],
    K: FloatArray,
    D: FloatArray,
) -> KernelParams:
    """The small-slope kernel parameters: Gram blocks from the modal integrals."""
    blocks = []
    for lm, joint in zip(modes, arm.joints, strict=True):
        m = lm.n_modes
        rho, L = lm.linear_density, lm.length
        gram = np.zeros((m + 2, m + 2))  # int rho u u^T, u = [1, x, phi_1..phi_m]
        gram[0, 0] = rho * L
        gram[0, 1] = gram[1, 0] = 0.5 * rho * L * L
        gram[1, 1] = rho * L**3 / 3.0
        gram[0, 2:] = gram[2:, 0] = lm.int_rho_phi
        gram[1, 2:] = gram[2:, 1] = lm.int_rho_x_phi
        gram[2:, 2:] = lm.int_rho_phi_phi
        hub = (joint.hub_mass, joint.hub_inertia, joint.rotor_inertia)
        blocks.append(link_block(lm, hub, gram))
    return pack_params(
        blocks,
        float(arm.payload.mass),
        float(arm.payload.inertia),
        float(arm.gravity),
        K,
        D,
    )


def assemble_model(
    arm: ArmDescription,
    modes: Sequence[LinkModes] | None = None,
    *,
    damping: DampingSpec = "paper",
    theta_ref: ArrayLike | None = None,
    coupling: bool = True,
    kinematics: str = "small-slope",
    basis: str = "paper",
    shafts: str | None = None,
) -> ArmModel:
    """Assemble ``M(q), h(q, qd), g(q), K, D, Q`` of an n-link arm (MODEL.md §3–4).

    Parameters
    ----------
    arm : ArmDescription
        The arm.
    modes : sequence of LinkModes, optional
        Assumed modes per link (any basis with the modal integrals works; ``K`` is
        ``LinkModes.modal_stiffness``). Default: ``modal_analysis(arm, theta_ref=...,
        coupling=...)``.
    damping : str or tuple, default "paper"
        ``"paper"`` (``D_jj = 0.1 sqrt(K_jj)``), ``"none"``, ``("modal", zeta)`` or
        ``"modal:ZETA"`` (``D_jj = 2 zeta P w_j``); zero on the joint rows.
    theta_ref : array_like, shape (n,), optional
        Reference configuration of the tip loads, passed to the modal analysis.
    coupling : bool, default True
        Keep the ``MD`` coupling term in the tip loads (modal analysis).
    kinematics : str, default "small-slope"
        ``"small-slope"``: MODEL.md §3 exactly (tip matrix ``E_k = I + y_k'(l_k) S``,
        no foreshortening), assembler of :mod:`flexarm.dynamics._kernels`.
        ``"consistent"``: kinematics consistent to second order in the slopes,
        ``E_k = R(y_k'(l_k))`` and inextensible axial foreshortening
        ``p_i(x) = r_i + W_i [x - s_i(x), y_i(x)]^T``,
        ``s_i = 1/2 delta_i^T G_i(x) delta_i``, ``G_i(x) = int_0^x phi' phi'^T``;
        assembler of :mod:`flexarm.dynamics._consistent`. ``"rotation"`` and
        ``"foreshortening"`` apply one of the two corrections alone. ``K``, ``D``,
        ``Q``, the inertias and ``M(0)`` are the same for all four.
    basis : {"paper", "hub", "pinned", "shaft", "auto"}, default "paper"
        Mode basis of the modal analysis (only when ``modes`` is None):
        ``"paper"`` MODEL.md §2, ``"hub"`` with joint i's hub inertia in link i's
        base condition (:func:`flexarm.modal.analysis.modal_analysis`);
        ``"pinned"`` (hinged modes) and ``"shaft"`` (the coupling spring's modes),
        both with each link's rotation against its shaft as a coordinate where the
        shaft is a degree of freedom and the spring as a stiffness between it and
        the link's base slope (:mod:`flexarm.modal.moment_free`, docs/modal.md §9);
        ``"auto"`` the one that converges fastest for ``shafts``
        (:func:`flexarm.modal.moment_free.auto_basis`). ``K`` is diagonal in the
        model's coordinates for all of them.
    shafts : {"free", "held", "servo"}, optional
        The drive a drive basis is built for (a free massless shaft drops its
        link's relative rotation, MODEL.md §5); required with ``basis="auto"``,
        default ``"held"`` for ``"pinned"`` and ``"shaft"``, ignored otherwise.

    Returns
    -------
    ArmModel

    Raises
    ------
    ParameterError
        Bad ``damping``, ``kinematics`` or ``basis``, or
        ``theta_ref``/``coupling``/``basis`` given together with ``modes``.
    ModelError
        ``modes`` that do not belong to the arm's links.
    """
    if not isinstance(arm, ArmDescription):
        raise ParameterError("`arm` must be an ArmDescription")
    kind, zeta = parse_damping(damping)
    rotation, foreshortening = kinematics_flags(kinematics)
    from flexarm.modal.analysis import modal_analysis
    from flexarm.modal.moment_free import (
        PinnedLinkModes,
        auto_basis,
        check_drive,
        check_model_basis,
        drive_modal_analysis,
    )

    basis = check_model_basis(basis)
    if basis == "auto":
        if shafts is None:
            raise ParameterError(
                "`basis='auto'` needs the drive: `shafts` 'free', 'held' or 'servo'"
            )
        basis = auto_basis(shafts)
    label_basis = basis
    basis_shafts: str | None = None
    if modes is None:
        if basis in ("pinned", "shaft"):
            basis_shafts = check_drive("held" if shafts is None else shafts)
            modes = drive_modal_analysis(
                arm,
                basis=basis,
                shafts=basis_shafts,
                theta_ref=theta_ref,
                coupling=coupling,
            )
        else:
            modes = modal_analysis(
                arm, theta_ref=theta_ref, coupling=coupling, basis=basis
            )
    elif theta_ref is not None or coupling is not True or basis != "paper":
        raise ParameterError(
            "`theta_ref`, `coupling` and `basis` apply only when `modes` is None "
            "(modal analysis)"
        )
    link_modes = _check_modes(arm, modes)
    if label_basis == "paper" and any(lm.base_inertia != 0.0 for lm in link_modes):
        label_basis = "hub"  # given modes with a base inertia (the hub basis)
    if label_basis in ("paper", "hub"):
        drive_built = [lm for lm in link_modes if isinstance(lm, PinnedLinkModes)]
        if drive_built:  # given modes of a drive basis
            label_basis, basis_shafts = drive_built[0].basis, drive_built[0].shafts
    for i, lm in enumerate(link_modes):
        k_i = np.asarray(lm.modal_stiffness, dtype=float)
        if np.any(k_i != np.diag(np.diag(k_i))):
            # the kernels apply K as its diagonal (KernelParams.stiffness_diag); a
            # span with a full K is carried in its Ritz coordinates instead
            # (flexarm.modal.moment_free, docs/modal.md §9)
            raise ModelError(f"`modes[{i}].modal_stiffness` must be diagonal")
    k_diag = (
        np.concatenate([np.diag(lm.modal_stiffness) for lm in link_modes])
        if link_modes
        else np.zeros(0)
    )
    d_diag = damping_diagonal(link_modes, damping)
    n = arm.n_links
    K = np.diag(np.concatenate([np.zeros(n), k_diag]))
    D = np.diag(np.concatenate([np.zeros(n), d_diag]))
    label = kind if kind != "modal" else f"modal:{zeta:g}"
    base = _pack(arm, link_modes, K, D)
    params = base
    if kinematics != "small-slope":
        params = consistent_params(
            base, link_modes, rotation=rotation, foreshortening=foreshortening
        )
    return ArmModel(
        arm=arm,
        modes=link_modes,
        stiffness_matrix=K,
        damping_matrix=D,
        damping=label,
        kernel_params=params,
        kinematics=kinematics,
        basis=label_basis,
        basis_shafts=basis_shafts,
    )
