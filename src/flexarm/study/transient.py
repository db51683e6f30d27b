"""Figs 7-8: the arm released from a static deflection of link 1 (MODEL.md §5).

For every coupling stiffness the released arm is simulated twice, with the shafts
held by the actuators and with the shafts free (``u = 0``); the paper does not say
which, and the answer depends on it (MODEL.md §5). Each run records the relative
angle ``beta_2(t)`` (5), the tip deflection of the last link ``y_n(l_n, t)``, the
dominant tip frequencies, and a check of the paper's remark that "initially, the
static solutions coincide with the dynamic solutions".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm._typing import FloatArray
from flexarm.dynamics.model import ArmModel

__all__ = [
    "SHAFT_CASES",
    "EarlyWindow",
    "ReleaseRun",
    "release_run",
    "static_deflection",
]

#: The two readings of "released" (MODEL.md §5), in report order.
SHAFT_CASES: tuple[str, ...] = ("held", "free")

#: Windows after release over which the response is compared with the static shape [s].
EARLY_WINDOWS: tuple[float, ...] = (0.001, 0.002, 0.005, 0.010)


@dataclass(frozen=True, kw_only=True, eq=False)
class EarlyWindow:
    """How far the released link 1 has moved from its static shape by time ``t``.

    Attributes
    ----------
    t : float
        End of the window after release [s].
    shape_deviation : float
        ``max over [0, t] and x of |y_1(x, t) - y_1,static(x)|`` divided by the
        initial tip deflection [-].
    tip_deviation : float
        ``max over [0, t] of |y_1(l_1, t) - y_1(l_1, 0)| / y_1(l_1, 0)`` [-].
    """

    t: float
    shape_deviation: float
    tip_deviation: float


@dataclass(frozen=True, kw_only=True, eq=False)
class ReleaseRun:
    """One simulated release (one stiffness, one shaft case).

    Attributes
    ----------
    stiffness : float
        Coupling stiffness of both joints [N m/rad].
    shafts : str
        ``"held"`` or ``"free"``.
    damping : str
        Damping rule of the model (MODEL.md §4).
    t : ndarray, shape (n_t,)
        Output times [s], uniform from 0.
    relative_angle : ndarray, shape (n_t,)
        ``beta_2 = theta_2 + y_2'(0)`` [rad] (5).
    tip_deflection : ndarray, shape (n_t,)
        Tip deflection of the last link ``y_n(l_n)`` [m] in its own frame.
    tip_frequencies_hz : ndarray, shape (k,)
        Dominant frequencies of the tip deflection [Hz], strongest first.
    initial_tip_deflection : float
        ``y_1(l_1, 0)`` of the simulated state [m].
    initial_static_error : float
        ``max_x |y_1(x, 0) - y_1,static(x)|`` [m]: the simulated initial shape
        against the static solution computed here independently.
    initial_rate : float
        ``max |qd(0)|`` [rad/s, m/s].
    initial_relative_angle : float
        ``beta_2(0)`` [rad].
    early : tuple of EarlyWindow
        Departure from the static shape over the first milliseconds.
    nfev : int
        Right-hand-side evaluations of the integration.
    """

    stiffness: float
    shafts: str
    damping: str
    t: FloatArray
    relative_angle: FloatArray
    tip_deflection: FloatArray
    tip_frequencies_hz: FloatArray
    initial_tip_deflection: float
    initial_static_error: float
    initial_rate: float
    initial_relative_angle: float
    early: tuple[EarlyWindow, ...]
    nfev: int


def static_deflection(model: ArmModel, tip_deflection: float) -> FloatArray:
    """Modal coordinates of link 1 under a static tip force (MODEL.md §5).

    ``delta_1 = K_1^-1 phi_1(l_1) F``, with ``F`` chosen so that ``y_1(l_1)`` equals
    ``tip_deflection`` [m]. Returns shape (m_1,) [m].
    """
    lm = model.modes[0]
    a = lm.tip_value
    shape = np.linalg.solve(lm.modal_stiffness, a)
    return np.asarray(tip_deflection * shape / float(a @ shape), dtype=float)
