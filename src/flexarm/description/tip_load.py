"""The rigid body at a link's tip in its modal problem (MODEL.md §2)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from flexarm._validate import finite, non_negative, rigid_body_moments
from flexarm.description._fields import Rule, RuledFields
from flexarm.exceptions import ParameterError

__all__ = ["TipLoad", "check_tip_load"]


@dataclass(frozen=True, kw_only=True)
class TipLoad(RuledFields):
    """The rigid body clamped to a link's tip in the modal problem (MODEL.md §2).

    Attributes
    ----------
    mass : float
        ``M_L`` [kg].
    inertia : float
        ``J_L`` about the link tip [kg m^2].
    coupling : float
        ``MD``, first moment of mass about the tip along the tip tangent [kg m].
    """

    #: Each validated field and its rule (applied here and by the arm file).
    RULES: ClassVar[dict[str, Rule]] = {
        "mass": non_negative,
        "inertia": non_negative,
        "coupling": finite,
    }

    mass: float = 0.0
    inertia: float = 0.0
    coupling: float = 0.0

    PREFIX: ClassVar[str] = "tip."

    def __post_init__(self) -> None:
        super().__post_init__()
        rigid_body_moments("tip", self.mass, self.inertia, self.coupling)


def check_tip_load(tip: object, name: str = "tip") -> TipLoad:
    """Return ``tip`` if it is a :class:`TipLoad`.

    A ``TipLoad`` checks its moments once, when it is built (``M_L >= 0``,
    ``J_L >= 0``, ``MD`` finite, ``M_L J_L >= MD^2``: a rigid body's mass, second and
    first moments obey the Cauchy–Schwarz inequality, MODEL.md §2), so only the type
    is left to check here.

    Raises
    ------
    ParameterError
        If ``tip`` is not a ``TipLoad``; the message names ``name``.
    """
    if not isinstance(tip, TipLoad):
        raise ParameterError(f"`{name}` must be a TipLoad; got {type(tip).__name__}")
    return tip
