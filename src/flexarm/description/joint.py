"""A joint: actuator shaft, elastic coupling and hub (MODEL.md §1)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from flexarm._validate import non_negative, stiffness
from flexarm.description._fields import Rule, RuledFields

__all__ = ["Joint"]


@dataclass(frozen=True, kw_only=True)
class Joint(RuledFields):
    """Joint i: drives link i through a torsional coupling spring.

    Attributes
    ----------
    stiffness : float
        Coupling stiffness ``sigma`` [N m/rad] in [0, inf]; ``inf`` is the clamped
        coupling, ``0`` the frictionless hinge.
    hub_mass : float
        Hub mass ``m_h`` [kg], located at the joint (no effect for joint 1).
    hub_inertia : float
        Hub inertia ``J_h`` [kg m^2]; turns with the link-side bracket angle (18).
    rotor_inertia : float
        Rotor inertia ``J_r`` [kg m^2]; turns with the shaft.
    """

    #: Each validated field and its rule (applied here and by the arm file).
    RULES: ClassVar[dict[str, Rule]] = {
        "stiffness": stiffness,
        "hub_mass": non_negative,
        "hub_inertia": non_negative,
        "rotor_inertia": non_negative,
    }

    stiffness: float = math.inf
    hub_mass: float = 0.0
    hub_inertia: float = 0.0
    rotor_inertia: float = 0.0

    @property
    def clamped(self) -> bool:
        """True for the exact clamped coupling (sigma = inf)."""
        return math.isinf(self.stiffness)

    @property
    def hinged(self) -> bool:
        """True for the exact frictionless hinge (sigma = 0)."""
        return self.stiffness == 0.0
