"""flexarm: planar multilink flexible robots with elastic joint-link couplings.

Data flow: arm description -> link modes -> assembled model -> simulation -> results.
"""

from __future__ import annotations

__version__ = "0.1.0"

from flexarm.description import ArmDescription, FlexibleLink, Joint, TipPayload
from flexarm.exceptions import (
    ConfigError,
    FlexarmError,
    FlexarmWarning,
    ModalAnalysisError,
    ModelError,
    ParameterError,
    SimulationError,
)
from flexarm.modal.link_modes import LinkModes, TipLoad

__all__ = [
    "ArmDescription",
    "ConfigError",
    "FlexarmError",
    "FlexarmWarning",
    "FlexibleLink",
    "Joint",
    "LinkModes",
    "ModalAnalysisError",
    "ModelError",
    "ParameterError",
    "SimulationError",
    "TipLoad",
    "TipPayload",
    "__version__",
]
