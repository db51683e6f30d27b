"""The assembled multilink dynamic model (MODEL.md §3–4)."""

from flexarm.dynamics.assemble import assemble_model
from flexarm.dynamics.model import ArmModel

__all__ = ["ArmModel", "assemble_model"]
