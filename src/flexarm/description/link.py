"""A uniform Euler–Bernoulli flexible link (MODEL.md §1)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import ClassVar

from flexarm._validate import link_scale, mode_count, positive
from flexarm.description._fields import Rule, RuledFields

__all__ = ["FlexibleLink"]


@dataclass(frozen=True, kw_only=True)
class FlexibleLink(RuledFields):
    """One uniform flexible link.

    Attributes
    ----------
    length : float
        Link length ``l`` [m].
    linear_density : float
        Mass per unit length ``rho`` [kg/m].
    flexural_rigidity : float
        Bending stiffness ``EI`` [N m^2].
    modes : int
        Number of assumed modes kept for this link (1..30).

    Notes
    -----
    ``length``, ``linear_density`` and ``flexural_rigidity`` each lie in
    ``LINK_SCALE_RANGE`` = [1e-9, 1e9] (SI units), where the modal numerics hold
    (``flexarm._validate.LINK_SCALE_RANGE`` gives the reason).
    """

    #: Each validated field, its rule and unit (applied here and by the arm file).
    RULES: ClassVar[dict[str, Rule]] = {
        "length": partial(link_scale, unit="m"),
        "linear_density": partial(link_scale, unit="kg/m"),
        "flexural_rigidity": partial(link_scale, unit="N m^2"),
        "modes": mode_count,
    }

    length: float
    linear_density: float
    flexural_rigidity: float
    modes: int = 2

    @property
    def mass(self) -> float:
        """Link mass ``m = rho l`` [kg]."""
        return self.linear_density * self.length

    @property
    def base_inertia(self) -> float:
        """Moment of inertia about the link base ``J_o = rho l^3 / 3`` [kg m^2]."""
        return self.linear_density * self.length**3 / 3.0

    @classmethod
    def from_material(
        cls,
        *,
        length: float,
        youngs_modulus: float,
        width: float,
        thickness: float,
        density: float,
        modes: int = 2,
    ) -> FlexibleLink:
        """Build a link of rectangular section from its material.

        ``rho = density * width * thickness``, ``EI = E * width * thickness^3 / 12``
        (MODEL.md §1). Units: m, Pa, m, m, kg/m^3.
        """
        E = positive("youngs_modulus", youngs_modulus)
        b = positive("width", width)
        h = positive("thickness", thickness)
        d = positive("density", density)
        return cls(
            length=length,
            linear_density=d * b * h,
            flexural_rigidity=E * b * h**3 / 12.0,
            modes=modes,
        )
