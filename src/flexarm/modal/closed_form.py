"""The paper's closed-form frequency equation (13)–(15), with the erratum of MODEL.md.

``Delta_1 + Delta_2 / sigma = 0`` in ``sin, cos, sinh, cosh`` of ``beta l``, exactly as
printed except that the ``M_L J_L beta^4 / rho`` term of (15) reads ``/ rho^2``
(MODEL.md, Errata). This form grows like ``cosh(beta l)``: it is kept as the paper's
statement and as an independent check of :mod:`flexarm.modal.roots`, whose
bounded form is the one to use for computation.

References
----------
Tekweme, eqs. (13)–(15); MODEL.md §2 and Errata.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from flexarm._typing import FloatArray
from flexarm._validate import non_negative
from flexarm.description import FlexibleLink, TipLoad
from flexarm.description.link_problem import (
    as_tip_load,
    check_link,
    link_problem,
    loose_link_form,
)
from flexarm.exceptions import ModalAnalysisError
from flexarm.modal._args import legacy_order

__all__ = ["delta_1", "delta_2", "paper_frequency_function", "paper_roots"]


def _deltas(beta: float, link: FlexibleLink, tip: TipLoad) -> tuple[float, float]:
    """``(Delta_1, Delta_2)`` of (14), (15) at ``beta`` [1/m] (inputs checked)."""
    b = non_negative("beta", beta)
    l, rho, ei = link.length, link.linear_density, link.flexural_rigidity
    m_l, j_l, md = tip.mass, tip.inertia, tip.coupling
    x = b * l
    c, s, ch, sh = math.cos(x), math.sin(x), math.cosh(x), math.sinh(x)
    d1 = (
        1.0
        + c * ch
        - b * m_l / rho * (s * ch - c * sh)
        - b**3 * j_l / rho * (s * ch + c * sh)
        + b**4 * m_l * j_l / rho**2 * (1.0 - c * ch)
        - md**2 * b**4 / rho**2 * (1.0 - c * ch)
        - 2.0 * md * b**2 / rho * s * sh
    )
    d2 = (
        ei
        * b
        * (
            c * sh
            - s * ch
            - 2.0 * m_l * b / rho * s * sh
            - 2.0 * j_l * b**3 / rho * c * ch
            - m_l * j_l * b**4 / rho**2 * (c * sh - s * ch)
            - 2.0 * md * b**2 / rho * (c * sh + s * ch)
            - md**2 * b**4 / rho**2 * (s * ch - c * sh)
        )
    )
    return d1, d2


@loose_link_form
def delta_1(beta: float, link: FlexibleLink, tip: TipLoad | None = None) -> float:
    """``Delta_1`` of (14) [-].

    Parameters
    ----------
    beta : float
        Wavenumber ``beta`` [1/m], ``beta^4 = rho w^2 / EI``.
    link : FlexibleLink
        The link (``l`` [m], ``rho`` [kg/m]; ``EI`` does not enter ``Delta_1``).
    tip : TipLoad, optional
        ``M_L`` [kg], ``J_L`` [kg m^2], ``MD`` [kg m]; default none.

    Returns
    -------
    float
    """
    return _deltas(beta, check_link(link), as_tip_load(tip))[0]


@loose_link_form
def delta_2(beta: float, link: FlexibleLink, tip: TipLoad | None = None) -> float:
    """``Delta_2`` of (15) [N m], with the erratum ``M_L J_L beta^4 / rho^2``.

    Parameters
    ----------
    beta, link, tip
        As in :func:`delta_1`; ``EI`` [N m^2] of the link enters here.

    Returns
    -------
    float
    """
    return _deltas(beta, check_link(link), as_tip_load(tip))[1]


@loose_link_form
def paper_frequency_function(
    beta: float,
    link: FlexibleLink,
    stiffness: float,
    tip: TipLoad | None = None,
) -> float:
    """Left side of (13), ``Delta_1 + Delta_2 / sigma``, with both limits exact.

    For ``sigma = inf`` it is ``Delta_1``; for ``sigma = 0`` (where (13) multiplied
    by ``sigma`` is ``Delta_2 = 0``) it returns ``Delta_2 / EI`` [1/m].

    Parameters
    ----------
    beta, link, tip
        As in :func:`delta_1` and :func:`delta_2`.
    stiffness : float
        ``sigma`` [N m/rad] in ``[0, inf]``.

    Returns
    -------
    float
        Grows like ``cosh(beta l)``; overflows beyond ``beta l ~ 710``.
    """
    link, sigma, tip = link_problem(link, stiffness, tip)
    d1, d2 = _deltas(beta, link, tip)
    if math.isinf(sigma):
        return d1
    if sigma == 0.0:
        return d2 / link.flexural_rigidity
    return d1 + d2 / sigma


@legacy_order("n_modes")
@loose_link_form
def paper_roots(
    link: FlexibleLink,
    stiffness: float,
    tip: TipLoad | None = None,
    *,
    n_modes: int,
    points_per_pi: int = 64,
) -> FloatArray:
    """First roots ``beta_k l`` of (13) by a sign-change scan and Brent's method.

    This is the straightforward method (a fixed grid of ``points_per_pi`` points per
    ``pi`` in ``beta l``): it misses roots closer than the grid step. It exists to
    cross-check :func:`flexarm.modal.roots.solve_frequency_equation`, which is
    certified by a root count.

    Parameters
    ----------
    link, stiffness, tip
        As in :func:`paper_frequency_function`.
    n_modes : int
        Number of roots, >= 1 (keyword; the former ``paper_roots(n_modes, ...)``
        still works, deprecated).
    points_per_pi : int
        Scan density.

    Returns
    -------
    ndarray, shape (n_modes,)
        ``beta_k l`` [-], ascending; the ``beta = 0`` rigid root at ``sigma = 0`` is
        not included.

    Raises
    ------
    ModalAnalysisError
        Fewer than ``n_modes`` sign changes below ``beta l = 700``.
    """
    link, sigma, tip = link_problem(link, stiffness, tip)
    l = link.length

    def f(x: float) -> float:
        return paper_frequency_function(x / l, link, sigma, tip)

    step = math.pi / points_per_pi
    roots: list[float] = []
    x0 = 1e-3
    f0 = f(x0)
    while len(roots) < n_modes:
        x1 = x0 + step
        if x1 > 700.0:
            raise ModalAnalysisError(f"found {len(roots)} of {n_modes} roots of (13)")
        f1 = f(x1)
        if f0 == 0.0:
            roots.append(x0)
        elif (f0 < 0.0) != (f1 < 0.0):
            roots.append(
                float(brentq(f, x0, x1, xtol=1e-14, rtol=4 * np.finfo(float).eps))
            )
        x0, f0 = x1, f1
    return np.array(roots[:n_modes])
