"""Errors and warnings raised by flexarm."""

from __future__ import annotations

__all__ = [
    "ConfigError",
    "FlexarmError",
    "FlexarmWarning",
    "MissingExtraError",
    "ModalAnalysisError",
    "ModelError",
    "ParameterError",
    "SimulationError",
]


class FlexarmError(Exception):
    """Base class for all flexarm errors."""


class ParameterError(FlexarmError, ValueError):
    """Invalid physical or numerical parameter."""


class ConfigError(ParameterError):
    """Invalid configuration (arm) file or mapping."""


class ModalAnalysisError(FlexarmError, RuntimeError):
    """Frequency-equation roots could not be found or certified."""


class ModelError(FlexarmError):
    """Inconsistent arm or model (for example sizes that do not match)."""


class SimulationError(FlexarmError, RuntimeError):
    """Time integration failed; ``partial`` holds what was computed until then."""

    def __init__(self, message: str, partial: object | None = None) -> None:
        super().__init__(message)
        self.partial = partial


class MissingExtraError(FlexarmError, ModuleNotFoundError):
    """An optional dependency is not installed; the message names the flexarm extra
    (``pip install "flexarm[EXTRA]"``) that provides it."""


class FlexarmWarning(UserWarning):
    """Base class for flexarm warnings."""
