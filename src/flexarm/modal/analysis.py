"""Normalised link modes: ``link_modes`` for one link, ``modal_analysis`` for an arm.

Each link's frequencies come from
:func:`flexarm.modal.roots.solve_frequency_equation` in dimensionless form;
each mode is the null vector of the boundary conditions in the bounded basis of
:class:`~flexarm.modal.shapes.LinkModes`, normalised by (16) with the scale
factor ``P`` (default ``P = m = rho l``), so that (17) gives ``P diag(w^2)``.

Sign convention: every mode has ``phi(l) > 0``; a mode whose tip does not move
(``|phi(l)|`` at round-off level) has ``phi'(l) > 0`` instead.

Accuracy: (16) and (17) hold to ~1e-12 for 30 modes (tests/modal). A mode with
``Omega = beta l << 1`` (the rigid rotation on a weak spring, ``s -> 0``) is found in
the Krylov–Duncan basis and mapped to the bounded basis of ``LinkModes``, whose
coefficients then grow like ``Omega^-3``; evaluating its curvature loses about
``log10(Omega^-3)`` digits (still ~1e-11 in (17) at ``s = 1e-9``).
``LinkModes.modal_stiffness`` uses ``w^2`` directly and is exact.

References
----------
MODEL.md §2; the paper's (8)–(17).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from flexarm._jit import kernel
from flexarm._typing import ArrayLike, FloatArray
from flexarm._validate import non_negative, positive
from flexarm.description import ArmDescription, FlexibleLink
from flexarm.description.link_problem import link_problem
from flexarm.description.tip_load import TipLoad
from flexarm.exceptions import ParameterError
from flexarm.modal._args import check_n_modes, forwards, legacy_order, shared_doc
from flexarm.modal.basis import _bc_rows, checked_groups
from flexarm.modal.roots import solve_frequency_equation
from flexarm.modal.shapes import LinkModes

__all__ = [
    "BASES",
    "check_basis",
    "dimensionless_groups",
    "link_modes",
    "modal_analysis",
    "normalised_coefficients",
]


def dimensionless_groups(
    link: FlexibleLink, stiffness: float, tip: TipLoad | None = None
) -> tuple[float, float, float, float]:
    """``(s, mu, j, c)`` of a link (MODEL.md §2).

    Parameters
    ----------
    link : FlexibleLink
        The link (``l`` [m], ``rho`` [kg/m], ``EI`` [N m^2]).
    stiffness : float
        Coupling stiffness ``sigma`` [N m/rad] in ``[0, inf]``.
    tip : TipLoad, optional
        ``M_L`` [kg], ``J_L`` [kg m^2], ``MD`` [kg m]; default none.

    Returns
    -------
    tuple of float
        ``s = sigma l / EI``, ``mu = M_L / (rho l)``, ``j = J_L / (rho l^3)``,
        ``c = MD / (rho l^2)``, all [-].

    Raises
    ------
    ParameterError
        Stiffness outside ``[0, inf]``, negative or NaN tip values, ``M_L J_L < MD^2``.
    """
    link, sigma, tip = link_problem(link, stiffness, tip)
    m_l, j_l, md = tip.mass, tip.inertia, tip.coupling
    l, rho, ei = link.length, link.linear_density, link.flexural_rigidity
    s = math.inf if math.isinf(sigma) else sigma * l / ei
    mu = m_l / (rho * l)
    j = j_l / (rho * l**3)
    c = md / (rho * l**2)
    if c * c > mu * j:  # round-off in the scaling of a body on the boundary
        c = math.copysign(math.sqrt(mu * j), c)
    return s, mu, j, c


@kernel
def _null_vector(m: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """Null vector of a rank-3 4x4: the cofactors of its best-conditioned row triple."""
    best = np.zeros(4)
    best_norm = -1.0
    for drop in range(4):
        r = np.empty((3, 4))
        q = 0
        for i in range(4):
            if i != drop:
                r[q] = m[i]
                q += 1
        v = np.empty(4)
        for col in range(4):
            cols = [t for t in range(4) if t != col]
            a, b, cc = cols[0], cols[1], cols[2]
            minor = (
                r[0, a] * (r[1, b] * r[2, cc] - r[1, cc] * r[2, b])
                - r[0, b] * (r[1, a] * r[2, cc] - r[1, cc] * r[2, a])
                + r[0, cc] * (r[1, a] * r[2, b] - r[1, b] * r[2, a])
            )
            v[col] = minor if col % 2 == 0 else -minor
        norm = math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2 + v[3] ** 2)
        if norm > best_norm:
            best_norm = norm
            best = v / norm
    return best


@kernel
def _basis_gram(omega: float) -> np.ndarray:  # pragma: no cover - compiled
    """``int_0^1 b_i b_k dxi`` of the bounded basis, in closed form, shape (4, 4)."""
    e = math.exp(-omega)
    cw, sw = math.cos(omega), math.sin(omega)
    s2 = math.sin(2.0 * omega)
    g = np.empty((4, 4))
    g[0, 0] = 0.5 * omega + 0.25 * s2
    g[1, 1] = 0.5 * omega - 0.25 * s2
    g[0, 1] = 0.5 * sw * sw
    g[0, 2] = 0.5 * (e * (sw - cw) + 1.0)
    g[1, 2] = 0.5 * (1.0 - e * (sw + cw))
    g[0, 3] = 0.5 * (cw + sw - e)
    g[1, 3] = 0.5 * (sw - cw + e)
    g[2, 2] = 0.5 * (1.0 - e * e)
    g[2, 3] = omega * e
    g[3, 3] = 0.5 * (1.0 - e * e)
    for r in range(4):
        for t in range(r):
            g[r, t] = g[t, r]
    return g / omega


@kernel
def _normalised(
    roots: np.ndarray,
    s: float,
    mu: float,
    j: float,
    c: float,
    jh: float,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """Bounded-basis coefficients of the modes at ``roots`` into ``out`` (m, 4),
    normalised to dimensionless (16) = 1 (with ``+ jh phi'(0)^2`` for the hub
    basis)."""
    rows = np.empty((4, 4))
    for k in range(roots.shape[0]):
        w = roots[k]
        small = w < 1.0
        _bc_rows(w, s, mu, j, c, jh, small, rows)
        v = _null_vector(rows)
        if small:
            # Krylov-Duncan coefficients (well conditioned there) -> bounded basis:
            # S = cos/2 + e^-u/4 + e^W e^(u-W)/4, T/W, U/W^2, V/W^3 likewise
            ew = 0.25 * math.exp(w)
            w1, w2, w3 = 1.0 / w, 1.0 / (w * w), 1.0 / (w * w * w)
            v = np.array(
                [
                    0.5 * v[0] - 0.5 * w2 * v[2],
                    0.5 * w1 * v[1] - 0.5 * w3 * v[3],
                    0.25 * (v[0] - w1 * v[1] + w2 * v[2] - w3 * v[3]),
                    ew * (v[0] + w1 * v[1] + w2 * v[2] + w3 * v[3]),
                ]
            )
        e = math.exp(-w)
        cw, sw = math.cos(w), math.sin(w)
        tip = v[0] * cw + v[1] * sw + v[2] * e + v[3]
        slope = w * (-v[0] * sw + v[1] * cw - v[2] * e + v[3])
        g = _basis_gram(w)
        gram = 0.0
        for r in range(4):
            for t in range(4):
                gram += v[r] * g[r, t] * v[t]
        gram += mu * tip * tip + j * slope * slope + 2.0 * c * tip * slope
        if jh != 0.0:
            slope0 = w * (v[1] - v[2] + v[3] * e)
            gram += jh * slope0 * slope0
        if abs(tip) > 1e-10 * math.sqrt(gram):
            sign = 1.0 if tip > 0.0 else -1.0
        else:
            sign = 1.0 if slope > 0.0 else -1.0
        scale = sign / math.sqrt(gram)
        for r in range(4):
            out[k, r] = v[r] * scale


@forwards(checked_groups)
@shared_doc
def normalised_coefficients(beta_l: ArrayLike, *args: Any, **kwargs: Any) -> FloatArray:
    """Bounded-basis coefficients of the modes at roots ``beta_l``, normalised by (16).

    Dimensionless normalisation: ``int_0^1 phi^2 dxi + mu phi(1)^2 + j phi'(1)^2 +
    2 c phi(1) phi'(1) (+ jh phi'(0)^2) = 1`` (``xi = x / l``, primes in ``xi``).
    Multiply by ``sqrt(P / (rho l))`` for the dimensional normalisation (16) with
    scale ``P``.

    Parameters
    ----------
    beta_l : array_like, shape (m,)
        Roots ``Omega_k`` of the frequency equation [-].
    %(groups)s
    %(jh)s

    Returns
    -------
    ndarray, shape (m, 4)
        Coefficients of ``[cos u, sin u, exp(-u), exp(u - Omega)]``, ``u = Omega xi``.
    """
    s, mu, j, c, jh = checked_groups(*args, **kwargs)
    roots = np.ascontiguousarray(np.atleast_1d(np.asarray(beta_l, dtype=float)))
    if roots.ndim != 1 or not np.all(np.isfinite(roots) & (roots > 0.0)):
        raise ParameterError("`beta_l` must be a 1-D array of positive finite roots")
    out = np.empty((roots.shape[0], 4))
    _normalised(roots, s, mu, j, c, jh, out)
    return out


@legacy_order("link", "stiffness", "tip", "n_modes", "scale")
def link_modes(
    link: FlexibleLink,
    stiffness: float,
    tip: TipLoad | None = None,
    *,
    n_modes: int | None = None,
    scale: float | None = None,
    base_inertia: float = 0.0,
) -> LinkModes:
    """Natural frequencies and normalised mode shapes of one link.

    Parameters
    ----------
    link : FlexibleLink
        The link; ``link.modes`` is the default number of modes.
    stiffness : float
        Coupling stiffness ``sigma`` [N m/rad] in ``[0, inf]`` (0 hinge, inf clamp).
    tip : TipLoad, optional
        Tip body ``(M_L, J_L, MD)``; default none.
    n_modes : int, optional
        Number of modes 1..30; default ``link.modes``. Keyword, like ``scale``
        (passing them by position is deprecated).
    scale : float, optional
        Normalisation ``P`` [kg] of (16); default the link mass ``m = rho l``.
    base_inertia : float, default 0
        A rotational inertia ``J_h`` [kg m^2] turning with the base slope
        ``phi'(0)`` (the hub basis, docs/modal.md "Mode bases"): base condition
        ``EI phi''(0) = (sigma - w^2 J_h) phi'(0)`` and ``+ J_h phi_j'(0) phi_k'(0)``
        in (16). 0 (default) is MODEL.md §2 exactly; no effect at ``sigma = inf``.

    Returns
    -------
    LinkModes
        ``beta_l`` ascending, coefficients normalised so that ``mass_gram() = P I``
        and ``stiffness_gram() = P diag(w^2)``; ``phi(l) > 0``.

    Raises
    ------
    ParameterError
        Invalid stiffness, tip load, ``n_modes`` or ``scale``.

    Examples
    --------
    >>> from flexarm import FlexibleLink
    >>> from flexarm.modal.analysis import link_modes
    >>> m = link_modes(FlexibleLink(length=1.0, linear_density=1.0,
    ...                             flexural_rigidity=1.0), float("inf"), n_modes=2)
    >>> m.beta_l.round(6).tolist()
    [1.875104, 4.694091]
    """
    s, mu, j, c = dimensionless_groups(link, stiffness, tip)
    n = link.modes if n_modes is None else check_n_modes(n_modes)
    p = link.mass if scale is None else positive("scale", scale)
    j_h = non_negative("base_inertia", base_inertia)
    jh = j_h / (link.linear_density * link.length**3)
    roots = solve_frequency_equation(s, mu, j, c, n_modes=n, jh=jh)
    coef = normalised_coefficients(roots, s, mu, j, c, jh=jh)
    coef = coef * math.sqrt(p / link.mass)
    sigma = float(stiffness)
    return LinkModes(
        length=link.length,
        linear_density=link.linear_density,
        flexural_rigidity=link.flexural_rigidity,
        stiffness=sigma,
        tip=TipLoad() if tip is None else tip,
        scale=p,
        beta_l=roots,
        coefficients=coef,
        base_inertia=j_h,
    )


#: The mode bases of :func:`modal_analysis`: MODEL.md §2's (the default) and the
#: hub basis (joint i's hub inertia in link i's base condition).
BASES = ("paper", "hub")


def check_basis(basis: object) -> str:
    """The name of a mode basis, ``"paper"`` or ``"hub"`` (case-insensitive).

    Raises
    ------
    ParameterError
        Anything else.
    """
    if isinstance(basis, str) and basis.strip().lower() in BASES:
        return basis.strip().lower()
    raise ParameterError(f"`basis` must be one of {', '.join(BASES)}; got {basis!r}")


def modal_analysis(
    arm: ArmDescription,
    *,
    theta_ref: ArrayLike | None = None,
    coupling: bool = True,
    scale: Sequence[float] | None = None,
    basis: str = "paper",
) -> tuple[LinkModes, ...]:
    """Modes of every link of ``arm`` (MODEL.md §2).

    Link i uses its own ``modes``, joint i's coupling ``stiffness`` and the tip load
    of everything distal to it from
    :func:`flexarm.modal.loads.tip_loads` ``(arm, theta_ref, coupling)``. With
    ``basis="hub"`` joint i's ``hub_inertia`` also enters link i's base condition
    (``base_inertia`` of :func:`link_modes`); the tip loads are the same.

    Parameters
    ----------
    arm : ArmDescription
        The arm.
    theta_ref : array_like, shape (n,), optional
        Reference joint angles [rad] of the tip loads; default fully stretched.
    coupling : bool
        Keep the ``MD`` coupling of the tip loads.
    scale : sequence of float, length n, optional
        Normalisation constants ``P_i`` [kg]; default the link masses ``m_i``.
    basis : {"paper", "hub"}, default "paper"
        ``"paper"``: MODEL.md §2 exactly. ``"hub"``: base condition
        ``EI phi''(0) = (sigma - w^2 J_h) phi'(0)`` with ``J_h`` joint i's hub
        inertia, which converges faster for held shafts (docs/validation.md,
        "Mode bases").

    Returns
    -------
    tuple of LinkModes, length n
        Link 1 first.

    Raises
    ------
    ParameterError
        ``arm`` not an ArmDescription, a ``scale`` of the wrong length or sign, or
        an unknown ``basis``.
    """
    from flexarm.modal.loads import tip_loads

    if not isinstance(arm, ArmDescription):
        raise ParameterError("`arm` must be an ArmDescription")
    hub = check_basis(basis) == "hub"
    if scale is None:
        scales: list[float | None] = [None] * arm.n_links
    else:
        scales = list(np.atleast_1d(np.asarray(scale, dtype=float)))
        if len(scales) != arm.n_links:
            raise ParameterError(
                f"`scale` must have one entry per link ({arm.n_links}); got "
                f"{len(scales)}"
            )
    tips = tip_loads(arm, theta_ref, coupling)
    return tuple(
        link_modes(
            link,
            joint.stiffness,
            tip,
            scale=p,
            base_inertia=joint.hub_inertia if hub else 0.0,
        )
        for link, joint, tip, p in zip(arm.links, arm.joints, tips, scales, strict=True)
    )
