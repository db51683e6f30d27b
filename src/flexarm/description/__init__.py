"""What the arm is: immutable, validated descriptions in SI units."""

from flexarm.description.arm import ArmDescription
from flexarm.description.joint import Joint
from flexarm.description.link import FlexibleLink
from flexarm.description.payload import TipPayload

__all__ = ["ArmDescription", "FlexibleLink", "Joint", "TipPayload"]
