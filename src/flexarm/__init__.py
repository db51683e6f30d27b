"""flexarm: planar multilink flexible robots with elastic joint-link couplings.

Data flow: arm description -> link modes -> assembled model -> simulation -> results::

    import flexarm as fa
    arm = fa.tekweme_two_link(stiffness=300.0)   # or fa.load_arm("arm.toml")
    modes = fa.modal_analysis(arm)                # tuple[LinkModes], MODEL.md §2
    model = fa.assemble_model(arm, modes)         # ArmModel, MODEL.md §3-4
    sol = fa.simulate(model, 5.0, scenario="paper", shafts="held")
    sol.to_csv("release.csv")

Only the light description layer is imported eagerly; everything else (which
loads numba, scipy or matplotlib) is imported on first use.
"""

from __future__ import annotations

from flexarm._kernel_cache import install_cache
from flexarm._lazy import lazy_attributes
from flexarm._version import __version__
from flexarm.description import ArmDescription, FlexibleLink, Joint, TipLoad, TipPayload
from flexarm.exceptions import (
    ConfigError,
    FlexarmError,
    FlexarmWarning,
    ModalAnalysisError,
    ModelError,
    ParameterError,
    SimulationError,
)

_LAZY = {
    "LinkModes": "flexarm.modal.shapes",
    # arm files and presets
    "load_arm": "flexarm.io.arm_file",
    "dump_arm": "flexarm.io.arm_file",
    "tekweme_two_link": "flexarm.io.preset_arms",
    "de_luca_siciliano_two_link": "flexarm.io.preset_arms",
    # link modes
    "tip_loads": "flexarm.modal.loads",
    "link_modes": "flexarm.modal.analysis",
    "modal_analysis": "flexarm.modal.analysis",
    "solve_frequency_equation": "flexarm.modal.roots",
    "count_roots_below": "flexarm.modal.count",
    "paper_frequency_function": "flexarm.modal.closed_form",
    "beta_l": "flexarm.modal.dimensionless",
    "stiffness_sweep": "flexarm.modal.dimensionless",
    "DimensionlessSweep": "flexarm.modal.dimensionless",
    # assembled model and its analysis
    "assemble_model": "flexarm.dynamics.assemble",
    "ArmModel": "flexarm.dynamics.model",
    "whole_arm_modes": "flexarm.analysis.whole_arm",
    "WholeArmModes": "flexarm.analysis.whole_arm",
    "linearize": "flexarm.analysis.linearization",
    "LinearModel": "flexarm.analysis.linearization",
    "dominant_frequencies": "flexarm.analysis.spectrum",
    # simulation
    "simulate": "flexarm.simulation.run",
    "simulate_to_csv": "flexarm.simulation.run",
    "simulate_many": "flexarm.simulation.batch",
    "SimulationCase": "flexarm.simulation.batch",
    "Solution": "flexarm.simulation.solution",
    "paper_initial_state": "flexarm.simulation.scenarios",
    "static_tip_deflection_state": "flexarm.simulation.scenarios",
    "parse_torque_spec": "flexarm.simulation.inputs",
    "zero_torque": "flexarm.simulation.inputs",
    "constant_torque": "flexarm.simulation.inputs",
    "step_torque": "flexarm.simulation.inputs",
    "bang_bang_torque": "flexarm.simulation.inputs",
    "read_torque_table": "flexarm.simulation.inputs",
    # control
    "Shaper": "flexarm.control",
    "design_shaper": "flexarm.control",
    "lqr": "flexarm.control",
    "LQRDesign": "flexarm.control",
    # plots, study, validation
    "plot_mode_shapes": "flexarm.plotting.modes",
    "plot_dimensionless_frequencies": "flexarm.modal.dimensionless",
    "plot_response": "flexarm.plotting.timeplot",
    "reproduce": "flexarm.study.paper_study",
    "Sweep": "flexarm.sweep",
    "validation_study": "flexarm.study.validation",
    "arm_modes_fe": "flexarm.fe.arm",
    "link_frequencies_fe": "flexarm.fe.beam",
}

__all__ = [
    "ArmDescription",
    "ConfigError",
    "FlexarmError",
    "FlexarmWarning",
    "FlexibleLink",
    "Joint",
    "ModalAnalysisError",
    "ModelError",
    "ParameterError",
    "SimulationError",
    "TipLoad",
    "TipPayload",
    "__version__",
    *sorted(_LAZY),
]


__getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
install_cache()  # numba's cache of flexarm's kernels: flexarm._kernel_cache
