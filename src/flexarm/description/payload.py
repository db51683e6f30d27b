"""The payload at the tip of the last link (MODEL.md §1)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from flexarm._validate import non_negative
from flexarm.description._fields import Rule, RuledFields

__all__ = ["TipPayload"]


@dataclass(frozen=True, kw_only=True)
class TipPayload(RuledFields):
    """A rigid payload clamped to the tip of link n.

    Attributes
    ----------
    mass : float
        Payload mass ``m_p`` [kg].
    inertia : float
        Payload inertia ``J_p`` about the tip [kg m^2].
    """

    #: Each validated field and its rule (applied here and by the arm file).
    RULES: ClassVar[dict[str, Rule]] = {
        "mass": non_negative,
        "inertia": non_negative,
    }

    mass: float = 0.0
    inertia: float = 0.0
