"""Named initial conditions, among them the paper's released static deflection.

References
----------
MODEL.md §5; the paper's section 4 (Figs 7–8).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from flexarm._typing import FloatArray
from flexarm.exceptions import ParameterError

__all__ = [
    "PAPER_TIP_DEFLECTION",
    "SCENARIOS",
    "paper_initial_state",
    "static_tip_deflection_state",
]

#: Static tip deflection of link 1 in the paper's scenario [m] (MODEL.md §5).
PAPER_TIP_DEFLECTION = 0.01


def static_tip_deflection_state(
    model: Any, *, link: int = 0, deflection: float = PAPER_TIP_DEFLECTION
) -> tuple[FloatArray, FloatArray]:
    """Link ``link`` bent statically by a tip force, all else at rest and straight.

    In the modal basis a transverse tip force ``F`` on link i gives
    ``K_i delta_i = phi_i(l_i) F`` (``K_i = diag(P_i w_ij^2)``), so
    ``delta_i = K_i^-1 phi_i(l_i) F`` with ``F`` scaled such that
    ``y_i(l_i) = phi_i(l_i) . delta_i = deflection``. Every ``theta`` and every other
    link's ``delta`` is zero, all rates are zero.

    Parameters
    ----------
    model : ArmModel
        The assembled model (its link modes and ``K``).
    link : int
        Link index, 0-based.
    deflection : float
        Tip deflection ``y_i(l_i)`` [m], finite.

    Returns
    -------
    q0, qd0 : ndarray, shape (n_q,)
        Initial coordinates [rad, m] and rates (zero).

    Raises
    ------
    ParameterError
        A bad ``link`` or ``deflection``, or a link whose modal stiffness is not
        positive and finite (no static deflection exists).
    """
    n = model.n_links
    if not (isinstance(link, int | np.integer) and 0 <= link < n):
        raise ParameterError(
            f"`link` must be a link index in [0, {n - 1}]; got {link!r}"
        )
    d = float(deflection)
    if not math.isfinite(d):
        raise ParameterError(f"`deflection` must be finite (m); got {deflection!r}")
    lm = model.modes[link]
    off = n + sum(model.modes_per_link[:link])
    m = model.modes_per_link[link]
    k_diag = np.diag(model.stiffness_matrix)[off : off + m]
    phi_tip = np.asarray(lm.tip_value, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        shape = phi_tip / k_diag  # K^-1 phi(l), per unit force [m/N]
        compliance = float(phi_tip @ shape)  # y(l) per unit force [m/N]
    if not (np.all(np.isfinite(shape)) and math.isfinite(compliance) and compliance):
        raise ParameterError(
            f"link {link + 1} cannot be bent statically by a tip force: its modal "
            "stiffness must be positive and finite (a joint stiffness near 0 or "
            "inf gives none)"
        )
    q0 = np.zeros(model.n_q)
    sigma = float(model.arm.joints[link].stiffness)
    if getattr(lm, "relative_rotation", True) or not 0.0 < sigma < math.inf:
        q0[off : off + m] = shape * (d / compliance)
        return q0, np.zeros(model.n_q)
    # a drive basis with a free massless shaft (docs/modal.md §9): the span has
    # y'(0) = 0 and theta_i turns the link's base; the exact static deflection
    # (base spring, fixed shaft, as the FE arm starts) is projected onto it
    from flexarm.modal.moment_free import static_tip_projection

    theta, delta = static_tip_projection(lm, sigma)
    length, ei = float(lm.length), float(lm.flexural_rigidity)
    force = d / (length**3 / (3.0 * ei) + length * length / sigma)
    q0[off : off + m] = delta * force
    q0[link] = theta * force
    return q0, np.zeros(model.n_q)


def paper_initial_state(model: Any) -> tuple[FloatArray, FloatArray]:
    """The paper's scenario: link 1 statically deflected 0.01 m at its tip, released.

    MODEL.md §5: the arm fully stretched (``theta = 0``), link 1 bent by a tip force
    in the modal basis so that ``y_1(l_1) = 0.01 m``, link 2 undeformed (so the
    relative angle ``beta_2 = theta_2 + y_2'(0) = 0``), all rates zero. It runs with
    shafts held or free; which one decides the answer (MODEL.md §5).

    Parameters
    ----------
    model : ArmModel

    Returns
    -------
    q0, qd0 : ndarray, shape (n_q,)
    """
    return static_tip_deflection_state(model, link=0, deflection=PAPER_TIP_DEFLECTION)


#: Named scenarios: name -> function(model) -> (q0, qd0).
SCENARIOS = {
    "paper": paper_initial_state,
    "rest": lambda model: (np.zeros(model.n_q), np.zeros(model.n_q)),
}
