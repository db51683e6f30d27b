"""Finite-element reference models and the validation study of the assumed modes."""

from flexarm.validation.arm_fe import (
    ArmFEModel,
    ArmFEModes,
    arm_fe_model,
    arm_frequencies_fe_converged,
    arm_modes_fe,
)
from flexarm.validation.beam_fe import (
    MeshConvergence,
    beam_matrices,
    hermite_mass_matrix,
    hermite_stiffness_matrix,
    link_frequencies_converged,
    link_frequencies_fe,
    lowest_eigenpairs,
    observed_order,
    richardson_extrapolate,
)
from flexarm.validation.fe_response import (
    FEResponse,
    SineFit,
    fe_response,
    fit_sines,
    paper_initial_displacement,
)
from flexarm.validation.study import (
    FrequencyConvergence,
    ResponseComparison,
    ValidationStudy,
    frequency_convergence,
    response_comparison,
    validation_study,
)

__all__ = [
    "ArmFEModel",
    "ArmFEModes",
    "FEResponse",
    "FrequencyConvergence",
    "MeshConvergence",
    "ResponseComparison",
    "SineFit",
    "ValidationStudy",
    "arm_fe_model",
    "arm_frequencies_fe_converged",
    "arm_modes_fe",
    "beam_matrices",
    "fe_response",
    "fit_sines",
    "frequency_convergence",
    "hermite_mass_matrix",
    "hermite_stiffness_matrix",
    "link_frequencies_converged",
    "link_frequencies_fe",
    "lowest_eigenpairs",
    "observed_order",
    "paper_initial_displacement",
    "response_comparison",
    "richardson_extrapolate",
    "validation_study",
]
