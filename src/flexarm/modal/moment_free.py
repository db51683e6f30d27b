"""Drive bases: each link's rotation against its shaft as a coordinate (issue 13).

MODEL.md §2's basis gives link i the modes of the coupling spring at a fixed shaft,
``EI phi''(0) = sigma phi'(0)``. Those represent the shaft turning against its link
only through high elastic modes, so with free or servo shafts (MODEL.md §5, §7) they
converge slowly, and a servo loop gets spurious fast eigenvalues. The drive bases
span instead

    y_i(x) = a_0 x + sum_j a_j phi_j(x),

``x`` the rigid rotation of link i against its shaft and ``phi_j`` m elastic modes
with the hub inertia ``J_h`` in the base condition (docs/modal.md §8) and the tip
load of MODEL.md §2: the moment-free (hinged, ``sigma = 0``) modes for
``basis="pinned"``, the spring's modes for ``basis="shaft"``. The coupling spring is
a stiffness between the shaft and the link's base slope,
``V_sigma = 1/2 sigma y_i'(0)^2 = 1/2 sigma (b^T a)^2`` with ``b = [1, phi'(0)]``
(MODEL.md (19)), so ``K_a = int EI phi'' phi''^T + sigma b b^T`` is full on the
amplitudes ``a``. The coordinates ``delta_i`` the model carries are the
combinations that make the link's mass Gram (16) ``P I`` and its stiffness diagonal
(a Rayleigh–Ritz step on the span): ``delta`` differs from ``a`` by a fixed linear
map, which changes no whole-arm result (the span is what converges), and the
kernels of :mod:`flexarm.dynamics` keep their diagonal ``K`` (docs/modal.md §9).

Per link the span depends on the joint and the drive (docs/modal.md §9):

* ``0 < sigma < inf`` and the shaft a degree of freedom (held, servo, or free with a
  rotor inertia ``J_r > 0``): ``x`` and ``m`` elastic modes (``m + 1`` coordinates).
* a free massless shaft (``J_r = 0``, any ``sigma > 0``): its spring carries no
  torque (MODEL.md §5), ``y_i'(0) = 0`` exactly, and the shaft turns with the link:
  the ``m`` hinged modes less their base rotation, ``phi - x phi'(0)`` (both bases).
* ``sigma = 0`` (a hinge): the ``m`` hinged modes, ``theta_i`` carrying the rigid
  rotation (MODEL.md §5) — the hub basis at ``sigma = 0``.
* ``sigma = inf`` with the shaft a degree of freedom: the clamped modes of
  MODEL.md §2 (``phi'(0) = 0``; ``J_h`` has no effect there).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.description.arm import ArmDescription
from flexarm.description.joint import Joint
from flexarm.description.link import FlexibleLink
from flexarm.description.tip_load import TipLoad
from flexarm.exceptions import ParameterError
from flexarm.modal._args import DRIVES, MODEL_BASES
from flexarm.modal.shapes import LinkModes

__all__ = [
    "DRIVES",
    "MODEL_BASES",
    "PinnedLinkModes",
    "auto_basis",
    "check_basis_drive",
    "check_drive",
    "check_model_basis",
    "drive_link_modes",
    "drive_modal_analysis",
    "has_relative_rotation",
]


#: ``basis="auto"``: per drive, the basis that converges fastest (auto_basis).
_AUTO = {"held": "hub", "free": "pinned", "servo": "shaft"}


@dataclass(frozen=True, kw_only=True, eq=False)
class PinnedLinkModes(LinkModes):
    """Link modes spanned by the rigid rotation ``x`` and hinged modes.

    The inherited ``beta_l``, ``coefficients`` and ``base_inertia`` describe the
    hinged modes ``phi^h`` (``sigma = 0``, ``J_h`` in the base condition);
    ``stiffness`` is the joint's coupling ``sigma``, which enters ``K`` only.

    Attributes
    ----------
    combination : ndarray, shape (m, 1 + m_h)
        Mode k is ``combination[k, 0] x + sum_j combination[k, 1 + j] phi^h_j(x)``
        (first column in 1/m, the others dimensionless).
    ritz_omega : ndarray, shape (m,)
        The Ritz frequencies ``w_k`` [rad/s]: ``K_i = diag(P w_k^2)``, ascending
        (0 for a rigid rotation against a spring of stiffness 0).
    relative_rotation : bool
        Whether the span holds the rotation of the link against its shaft.
    basis : str
        ``"pinned"`` (hinged elastic modes) or ``"shaft"`` (the spring's).
    shafts : str
        The drive the span was built for (``"free"``, ``"held"``, ``"servo"``).
    """

    combination: FloatArray
    ritz_omega: FloatArray
    relative_rotation: bool = True
    basis: str = "pinned"
    shafts: str = "held"

    @property
    def n_modes(self) -> int:
        """Number of modes m (rows of :attr:`combination`)."""
        return int(self.combination.shape[0])

    @property
    def omega(self) -> FloatArray:
        """Ritz frequencies ``w_k`` [rad/s], shape (m,)."""
        return self.ritz_omega

    def shape(self, x: ArrayLike, derivative: int = 0) -> FloatArray:
        """``d^k phi_j / dx^k`` at the points ``x`` [m], shape (m, len(x))."""
        xs = np.atleast_1d(np.asarray(x, dtype=float))
        hinged = super().shape(xs, derivative)
        rigid = (xs, np.ones_like(xs), np.zeros_like(xs), np.zeros_like(xs))
        rows = np.vstack([rigid[derivative][None, :], hinged])
        return np.asarray(self.combination @ rows, dtype=float)

    @property
    def base_slope(self) -> FloatArray:  # type: ignore[override]
        """``phi_j'(0)`` [1/m], shape (m,)."""
        return self.shape([0.0], 1)[:, 0]

    def stiffness_gram(self) -> FloatArray:
        """Strain energy and coupling spring on the modes (17) [N m], shape (m, m).

        ``int EI phi'' phi'' + sigma phi'(0) phi'(0)``; the spring term is left out
        where the span has ``phi'(0) = 0`` (``sigma = inf`` and the free massless
        shaft).
        """
        out = self.int_ei_ddphi_ddphi.copy()
        if self.relative_rotation:
            out += self.stiffness * np.outer(self.base_slope, self.base_slope)
        return out

    @property
    def modal_stiffness(self) -> FloatArray:
        """``K_i = diag(P w_k^2)`` [N/m], shape (m, m) (the Ritz coordinates)."""
        return np.diag(self.scale * self.ritz_omega**2)


def _spanned(
    hinged: LinkModes,
    sigma: float,
    combination: FloatArray,
    relative: bool,
    labels: tuple[str, str],
) -> PinnedLinkModes:
    """Ritz step: the span of ``combination`` with ``G = P I`` and K diagonal."""
    inherited = {f.name: getattr(hinged, f.name) for f in dataclasses.fields(LinkModes)}
    trial = PinnedLinkModes(
        **{**inherited, "stiffness": sigma},
        combination=combination,
        ritz_omega=np.zeros(combination.shape[0]),
        relative_rotation=relative,
        basis=labels[0],
        shafts=labels[1],
    )
    from scipy.linalg import eigh

    gram = trial.mass_gram()
    stiff = trial.stiffness_gram()
    lam, vec = eigh(0.5 * (stiff + stiff.T), 0.5 * (gram + gram.T))
    lam = np.maximum(lam, 0.0)
    lam[lam <= 1e-12 * max(float(lam.max(initial=0.0)), 1e-300)] = 0.0
    vec = vec * math.sqrt(hinged.scale)
    comb = vec.T @ combination
    tip = comb[:, 1:] @ hinged.tip_value + comb[:, 0] * hinged.length
    comb = comb * np.where(tip < 0.0, -1.0, 1.0)[:, None]
    return dataclasses.replace(trial, combination=comb, ritz_omega=np.sqrt(lam))


def check_drive(drive: object) -> str:
    """The name of a drive, ``"free"``, ``"held"`` or ``"servo"`` (case-insensitive).

    Raises
    ------
    ParameterError
        Anything else.
    """
    if isinstance(drive, str) and drive.strip().lower() in DRIVES:
        return drive.strip().lower()
    raise ParameterError(f"`shafts` must be one of {', '.join(DRIVES)}; got {drive!r}")


def check_model_basis(basis: object, *, auto: bool = True) -> str:
    """The name of a model basis of :data:`MODEL_BASES` (or ``"auto"``).

    Raises
    ------
    ParameterError
        Anything else.
    """
    names = (*MODEL_BASES, "auto") if auto else MODEL_BASES
    if isinstance(basis, str) and basis.strip().lower() in names:
        return basis.strip().lower()
    raise ParameterError(f"`basis` must be one of {', '.join(names)}; got {basis!r}")


def auto_basis(
    shafts: object, arm: ArmDescription | None = None, *, time_domain: bool = False
) -> str:
    """The basis ``basis="auto"`` takes for a drive (docs/validation.md "Mode bases").

    ``"held"`` -> ``"hub"``, ``"free"`` -> ``"pinned"``, ``"servo"`` -> ``"shaft"``:
    per drive the basis whose first two whole-arm frequencies converge fastest
    with the number of modes per link (measured against the FE arm, tests in
    tests/analysis/test_drive_bases.py). In the time domain (``time_domain=True``,
    with the ``arm``) a servo arm with a massless shaft (``J_r = 0``,
    ``0 < sigma < inf``) takes ``"hub"``: the shaft basis makes its mass matrix
    singular there (the shaft's equation is first order), which the linear
    analysis handles and the integrators do not.
    """
    drive = check_drive(shafts)
    if time_domain and drive == "servo" and arm is not None:
        if _massless_relative(arm):
            return "hub"
    return _AUTO[drive]


def _massless_relative(arm: ArmDescription) -> bool:
    return any(
        j.rotor_inertia == 0.0 and has_relative_rotation(j, "servo") for j in arm.joints
    )


def has_relative_rotation(joint: Joint, shafts: str) -> bool:
    """Whether link i's span holds its rotation against the shaft (module docstring).

    True for ``0 < sigma < inf`` unless the shaft is free and massless (``J_r = 0``).
    """
    sigma = float(joint.stiffness)
    massless_free = check_drive(shafts) == "free" and joint.rotor_inertia == 0.0
    return 0.0 < sigma < math.inf and not massless_free


def drive_link_modes(
    link: FlexibleLink,
    joint: Joint,
    tip: TipLoad | None = None,
    *,
    basis: str = "pinned",
    shafts: str = "held",
    n_modes: int | None = None,
    scale: float | None = None,
) -> LinkModes:
    """Modes of one link in the ``"pinned"`` or ``"shaft"`` basis (module docstring).

    Parameters
    ----------
    link : FlexibleLink
        The link; ``link.modes`` is the default number ``m`` of elastic modes.
    joint : Joint
        Its joint: ``stiffness`` ``sigma`` [N m/rad], ``hub_inertia`` ``J_h``
        [kg m^2] (in the base condition), ``rotor_inertia`` ``J_r`` [kg m^2].
    tip : TipLoad, optional
        Tip body (MODEL.md §2); default none.
    basis : {"pinned", "shaft"}
        The elastic modes: hinged (``sigma = 0``) or the coupling spring's
        (``sigma``), both with ``J_h`` in the base condition.
    shafts : {"held", "free", "servo"}, default "held"
        The drive: a free massless shaft drops the relative rotation (its spring
        carries no torque, MODEL.md §5) and takes the hinged span.
    n_modes : int, optional
        ``m``, default ``link.modes``. Where the relative rotation is kept the
        link has ``m + 1`` coordinates (the rotation is the shaft's own degree of
        freedom, like the FE arm's shaft rotation).
    scale : float, optional
        ``P`` [kg] of (16); default the link mass.

    Returns
    -------
    LinkModes
        A :class:`PinnedLinkModes` (a relative rotation, or a free massless shaft),
        else the plain hinged (``sigma = 0``) or clamped (``sigma = inf``) modes of
        :func:`flexarm.modal.analysis.link_modes` with ``base_inertia = J_h``. Its
        ``mass_gram()`` is ``P I`` and ``modal_stiffness`` is ``stiffness_gram()``,
        diagonal.

    Raises
    ------
    ParameterError
        A bad ``basis``, ``shafts``, ``n_modes``, ``scale`` or tip load.
    """
    from flexarm.modal._args import check_n_modes
    from flexarm.modal.analysis import link_modes

    kind = check_model_basis(basis, auto=False)
    if kind not in ("pinned", "shaft"):
        raise ParameterError(f"`basis` must be 'pinned' or 'shaft'; got {basis!r}")
    drive = check_drive(shafts)
    m = link.modes if n_modes is None else check_n_modes(n_modes)
    sigma = float(joint.stiffness)
    j_h = float(joint.hub_inertia)
    if has_relative_rotation(joint, drive):
        elastic = link_modes(
            link,
            0.0 if kind == "pinned" else sigma,
            tip,
            n_modes=m,
            scale=scale,
            base_inertia=j_h,
        )
        return _spanned(elastic, sigma, np.eye(m + 1), True, (kind, drive))
    if sigma > 0.0 and drive == "free" and joint.rotor_inertia == 0.0:
        # a free massless shaft: hinged modes less their base rotation, y'(0) = 0
        hinged = link_modes(link, 0.0, tip, n_modes=m, scale=scale, base_inertia=j_h)
        comb = np.hstack([-hinged.shape([0.0], 1), np.eye(m)])
        return _spanned(hinged, sigma, comb, False, (kind, drive))
    # a hinge (sigma = 0, theta carries the rotation) or a clamp with the shaft a
    # degree of freedom (sigma = inf, phi'(0) = 0): the hub basis is exact there
    return link_modes(link, sigma, tip, n_modes=m, scale=scale, base_inertia=j_h)


def drive_modal_analysis(
    arm: ArmDescription,
    *,
    basis: str = "pinned",
    shafts: str = "held",
    theta_ref: ArrayLike | None = None,
    coupling: bool = True,
) -> tuple[LinkModes, ...]:
    """``"pinned"`` or ``"shaft"`` modes of every link of ``arm`` under a drive.

    Parameters
    ----------
    arm : ArmDescription
        The arm.
    basis : {"pinned", "shaft"}
        See :func:`drive_link_modes`.
    shafts : {"held", "free", "servo"}, default "held"
        The drive of every joint.
    theta_ref : array_like, shape (n,), optional
        Reference joint angles [rad] of the tip loads (MODEL.md §2).
    coupling : bool
        Keep the ``MD`` coupling of the tip loads.

    Returns
    -------
    tuple of LinkModes, length n
    """
    from flexarm.modal.loads import tip_loads

    if not isinstance(arm, ArmDescription):
        raise ParameterError("`arm` must be an ArmDescription")
    tips = tip_loads(arm, theta_ref, coupling)
    return tuple(
        drive_link_modes(link, joint, tip, basis=basis, shafts=shafts)
        for link, joint, tip in zip(arm.links, arm.joints, tips, strict=True)
    )


def check_basis_drive(
    arm: ArmDescription,
    basis: str,
    built: str | None,
    drives: Sequence[str],
    *,
    time_domain: bool = False,
) -> None:
    """Refuse a drive basis built for another drive where that changes the span.

    A free massless shaft has no relative rotation in its link's span (its spring
    carries no torque, MODEL.md §5); held and servo shafts need it. ``built`` is the
    drive the basis was built for (None: ``"paper"``/``"hub"``, which fit every
    drive), ``drives`` one of ``"free"``, ``"held"``, ``"servo"`` per joint.

    Raises
    ------
    ParameterError
        The model cannot represent ``drives``.
    """
    if built is None:
        return
    for i, (joint, drive) in enumerate(zip(arm.joints, drives, strict=True)):
        if has_relative_rotation(joint, drive) != has_relative_rotation(joint, built):
            raise ParameterError(
                f"the {basis!r} basis was built for shafts={built!r}, which at "
                f"joint {i + 1} spans other link motions than shafts={drive!r}; "
                f"assemble the model with shafts={drive!r} (or basis='auto')"
            )
        if (
            time_domain
            and drive == "servo"
            and joint.rotor_inertia == 0.0
            and has_relative_rotation(joint, drive)
        ):
            raise ParameterError(
                f"the {basis!r} basis gives servo shaft {i + 1} without "
                "rotor inertia no mass (a first-order equation the integrators do "
                "not solve); simulate it in basis 'hub' or 'paper' (basis='auto' "
                "does), or linearize it"
            )


def static_tip_projection(lm: LinkModes, sigma: float) -> tuple[float, FloatArray]:
    """The static tip-force deflection of a link in a span without base slope.

    For a link whose span has ``y'(0) = 0`` and whose joint angle ``theta_i`` turns
    its base (a free massless shaft, :func:`drive_link_modes`), the exact static
    deflection of a unit tip force on the link with base spring ``sigma`` and fixed
    shaft (the FE arm's initial state, MODEL.md §5,
    :func:`flexarm.fe.response.paper_initial_displacement`),
    ``y(x) = x^2 (3 l - x) / (6 EI) + l x / sigma``, projected onto
    ``theta_i x + sum_j phi_j(x) delta_j`` in the inner product of (16) (with the
    tip body and ``J_h``): the amplitudes of the whole-arm modes it excites.

    Returns
    -------
    theta : float
        ``theta_i`` per unit force [rad/N].
    delta : ndarray, shape (m,)
        The modal coordinates per unit force [m/N].
    """
    length, ei = lm.length, lm.flexural_rigidity
    compliance = 1.0 / sigma if 0.0 < sigma < math.inf else 0.0

    def value(p: FloatArray | float) -> FloatArray:
        p = np.asarray(p, dtype=float)
        return np.asarray(
            p * p * (3.0 * length - p) / (6.0 * ei) + length * p * compliance
        )

    def slope(p: float) -> float:
        return p * (2.0 * length - p) / (2.0 * ei) + length * compliance

    x, w = lm._quadrature
    # the functions [x, phi_1..phi_m]: at the nodes, tip value, tip slope, base slope
    f = np.vstack([x[None, :], lm.shape(x)])
    f_l = np.r_[length, lm.tip_value]
    f_s = np.r_[1.0, lm.tip_slope]
    f_b = np.r_[1.0, lm.base_slope]
    t = lm.tip
    gram = (
        lm.linear_density * (f * w) @ f.T
        + t.mass * np.outer(f_l, f_l)
        + t.inertia * np.outer(f_s, f_s)
        + t.coupling * (np.outer(f_l, f_s) + np.outer(f_s, f_l))
        + lm.base_inertia * np.outer(f_b, f_b)
    )
    y_l, y_s, y_b = float(value(length)), slope(length), slope(0.0)
    rhs = (
        lm.linear_density * (f * w) @ value(x)
        + t.mass * f_l * y_l
        + t.inertia * f_s * y_s
        + t.coupling * (f_l * y_s + f_s * y_l)
        + lm.base_inertia * f_b * y_b
    )
    coef = np.asarray(np.linalg.solve(gram, rhs), dtype=float)
    return float(coef[0]), coef[1:]
