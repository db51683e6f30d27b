"""Finite-element reference models and the validation study of the assumed modes."""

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

__all__ = [
    "MeshConvergence",
    "beam_matrices",
    "hermite_mass_matrix",
    "hermite_stiffness_matrix",
    "link_frequencies_converged",
    "link_frequencies_fe",
    "lowest_eigenpairs",
    "observed_order",
    "richardson_extrapolate",
]
