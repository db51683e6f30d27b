"""Whole-arm frequencies of the assumed-modes model against the finite elements.

The assumed-modes model with 1..M modes per link (``whole_arm_modes`` of the
assembled model) against the mesh-converged FE reference (Richardson-extrapolated
Hermite elements), for free or held shafts (MODEL.md §5).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.description import ArmDescription
from flexarm.exceptions import ParameterError
from flexarm.fe.arm import arm_frequencies_fe_converged
from flexarm.study.validation._checks import check_arm, check_modes, check_shafts

__all__ = ["FrequencyConvergence", "frequency_convergence"]


@dataclass(frozen=True, kw_only=True, eq=False)
class FrequencyConvergence:
    """Whole-arm frequencies of the assumed-modes model against the FE reference.

    Attributes
    ----------
    shafts : str
        ``"free"`` or ``"held"``.
    stiffness : tuple of float
        Coupling stiffness of each joint [N m/rad].
    modes : tuple of int
        Modes per link of each row (1..M).
    reference : ndarray, shape (k,)
        FE reference frequencies [rad/s] (Richardson limit), non-zero ones.
    reference_error : ndarray, shape (k,)
        Estimated relative error of the finest FE mesh [-].
    assumed_modes : ndarray, shape (len(modes), k)
        Assumed-modes frequencies [rad/s] by mode count, then frequency; nan where
        the model has fewer non-zero frequencies.
    """

    shafts: str
    stiffness: tuple[float, ...]
    modes: tuple[int, ...]
    reference: FloatArray
    reference_error: FloatArray
    assumed_modes: FloatArray

    @property
    def relative_error(self) -> FloatArray:
        """``f_AM / f_FE - 1`` [-], shape (len(modes), k)."""
        return self.assumed_modes / self.reference[None, :] - 1.0

    def converged_modes(self, n_frequencies: int = 2) -> int:
        """Fewest modes keeping the first ``n_frequencies`` within 0.1 % (else 1 %).

        Falls back to the largest count in :attr:`modes` if neither is reached.
        """
        for tol in (1e-3, 1e-2):
            reach = self.modes_to_reach(tol)[:n_frequencies]
            if all(r is not None for r in reach):
                return max(r for r in reach if r is not None)
        return self.modes[-1]

    def modes_to_reach(self, tolerance: float) -> list[int | None]:
        """Fewest modes per link from which each frequency stays within ``tolerance``.

        Returns one entry per frequency: the smallest ``m`` such that
        ``|f_AM / f_FE - 1| <= tolerance`` for ``m`` and every larger count in
        :attr:`modes`; None if the largest count does not reach it.
        """
        tol = float(tolerance)
        if not tol > 0.0:
            raise ParameterError(f"`tolerance` must be > 0; got {tol:g}")
        err = np.abs(self.relative_error)
        out: list[int | None] = []
        for k in range(err.shape[1]):
            ok = np.nan_to_num(err[:, k], nan=np.inf) <= tol
            reach: int | None = None
            for i in range(len(self.modes) - 1, -1, -1):
                if not ok[i]:
                    break
                reach = self.modes[i]
            out.append(reach)
        return out


def _assumed_modes_frequencies(
    arm: ArmDescription,
    modes: int,
    shafts: str,
    theta_ref: FloatArray | None,
    zero_below: float,
    basis: str = "paper",
) -> FloatArray:
    """Non-zero whole-arm frequencies [rad/s] of the assumed-modes model, ascending."""
    from flexarm.analysis.whole_arm import whole_arm_modes
    from flexarm.dynamics.assemble import assemble_model

    model = assemble_model(
        arm.with_modes(modes),
        damping="none",
        theta_ref=theta_ref,
        basis=basis,
        shafts=shafts,
    )
    result = whole_arm_modes(model, shafts=shafts, theta_ref=theta_ref)
    hz = np.sort(np.asarray(result.frequencies_hz, dtype=float))
    w = 2.0 * math.pi * hz
    return w[w > zero_below]


def frequency_convergence(
    arm: ArmDescription,
    *,
    shafts: str = "held",
    modes_max: int = 8,
    n_frequencies: int = 4,
    n_elements: Sequence[int] = (16, 32),
    theta_ref: ArrayLike | None = None,
    basis: str = "paper",
) -> FrequencyConvergence:
    """Assumed-modes whole-arm frequencies for 1..``modes_max`` modes vs the FE.

    Parameters
    ----------
    arm : ArmDescription
        The arm (its coupling stiffnesses, hubs, payload).
    shafts : {"held", "free"}, optional
        Shafts held by the actuators or free (MODEL.md §5).
    modes_max : int, optional
        Largest number of assumed modes per link (1..30).
    n_frequencies : int, optional
        Number of non-zero whole-arm frequencies compared.
    n_elements : sequence of int, optional
        FE meshes (elements per link), each twice the previous.
    theta_ref : array_like, shape (n,), optional
        Configuration [rad] of the linearisation and of the tip loads.
    basis : str, optional
        Mode basis of the assumed-modes models (``assemble_model``'s, built for
        ``shafts``; ``"auto"`` per drive, docs/modal.md §9); default MODEL.md's.

    Returns
    -------
    FrequencyConvergence
    """
    arm = check_arm(arm)
    case = check_shafts(shafts)
    m_max = check_modes("modes_max", modes_max)
    if (
        isinstance(n_frequencies, bool)
        or not isinstance(n_frequencies, int)
        or not (1 <= n_frequencies <= 20)
    ):
        raise ParameterError(
            f"`n_frequencies` must be an integer in [1, 20]; got {n_frequencies!r}"
        )
    th = None if theta_ref is None else np.asarray(theta_ref, dtype=float)
    fe = arm_frequencies_fe_converged(
        arm,
        shafts=case,
        theta_ref=th,
        n_elements=tuple(n_elements),
        n_modes=n_frequencies,
    )
    zero_below = 1e-3 * float(fe.extrapolated[0])
    rows = []
    for m in range(1, m_max + 1):
        w = _assumed_modes_frequencies(arm, m, case, th, zero_below, basis)
        w = w[:n_frequencies]
        rows.append(np.r_[w, np.full(n_frequencies - w.size, np.nan)])
    return FrequencyConvergence(
        shafts=case,
        stiffness=tuple(j.stiffness for j in arm.joints),
        modes=tuple(range(1, m_max + 1)),
        reference=fe.extrapolated,
        reference_error=np.abs(fe.frequencies[-1] - fe.extrapolated) / fe.extrapolated,
        assumed_modes=np.vstack(rows),
    )
