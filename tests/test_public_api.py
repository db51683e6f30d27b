"""The public API: what each name in ``flexarm.__all__`` is and where it is defined."""

from __future__ import annotations

import importlib
import inspect
import re
import subprocess
import sys

import pytest

import flexarm

# name -> (kind, defining module `obj.__module__`), for today's tree. A name that moves
# changes its row here, on purpose: the public names stay, their homes are recorded.
EXPECTED: dict[str, tuple[str, str | None]] = {
    # descriptions and errors (imported eagerly)
    "ArmDescription": ("class", "flexarm.description.arm"),
    "FlexibleLink": ("class", "flexarm.description.link"),
    "Joint": ("class", "flexarm.description.joint"),
    "TipLoad": ("class", "flexarm.description.tip_load"),
    "TipPayload": ("class", "flexarm.description.payload"),
    "FlexarmError": ("exception", "flexarm.exceptions"),
    "ConfigError": ("exception", "flexarm.exceptions"),
    "ModalAnalysisError": ("exception", "flexarm.exceptions"),
    "ModelError": ("exception", "flexarm.exceptions"),
    "ParameterError": ("exception", "flexarm.exceptions"),
    "SimulationError": ("exception", "flexarm.exceptions"),
    "FlexarmWarning": ("warning", "flexarm.exceptions"),
    "__version__": ("str", None),
    # arm files and presets
    "load_arm": ("function", "flexarm.io.arm_file"),
    "dump_arm": ("function", "flexarm.io.arm_file"),
    "tekweme_two_link": ("function", "flexarm.io.preset_arms"),
    "de_luca_siciliano_two_link": ("function", "flexarm.io.preset_arms"),
    # link modes
    "LinkModes": ("class", "flexarm.modal.shapes"),
    "tip_loads": ("function", "flexarm.modal.loads"),
    "link_modes": ("function", "flexarm.modal.analysis"),
    "modal_analysis": ("function", "flexarm.modal.analysis"),
    "solve_frequency_equation": ("function", "flexarm.modal.roots"),
    "count_roots_below": ("function", "flexarm.modal.count"),
    "paper_frequency_function": ("function", "flexarm.modal.closed_form"),
    "beta_l": ("function", "flexarm.modal.dimensionless"),
    "stiffness_sweep": ("function", "flexarm.modal.dimensionless"),
    "DimensionlessSweep": ("class", "flexarm.modal.dimensionless"),
    # assembled model and its analysis
    "assemble_model": ("function", "flexarm.dynamics.assemble"),
    "ArmModel": ("class", "flexarm.dynamics.model"),
    "whole_arm_modes": ("function", "flexarm.analysis.whole_arm"),
    "WholeArmModes": ("class", "flexarm.analysis.whole_arm"),
    "linearize": ("function", "flexarm.analysis.linearization"),
    "LinearModel": ("class", "flexarm.analysis.linearization"),
    "dominant_frequencies": ("function", "flexarm.analysis.spectrum"),
    # simulation
    "simulate": ("function", "flexarm.simulation.run"),
    "simulate_to_csv": ("function", "flexarm.simulation.run"),
    "simulate_many": ("function", "flexarm.simulation.batch"),
    "SimulationCase": ("class", "flexarm.simulation.batch"),
    "Solution": ("class", "flexarm.simulation.solution"),
    "paper_initial_state": ("function", "flexarm.simulation.scenarios"),
    "static_tip_deflection_state": ("function", "flexarm.simulation.scenarios"),
    "parse_torque_spec": ("function", "flexarm.simulation.inputs"),
    "zero_torque": ("function", "flexarm.simulation.inputs"),
    "constant_torque": ("function", "flexarm.simulation.inputs"),
    "step_torque": ("function", "flexarm.simulation.inputs"),
    "bang_bang_torque": ("function", "flexarm.simulation.inputs"),
    "read_torque_table": ("function", "flexarm.simulation.inputs"),
    # plots, study, finite elements
    "plot_mode_shapes": ("function", "flexarm.plotting.modes"),
    "plot_dimensionless_frequencies": ("function", "flexarm.modal.dimensionless"),
    "plot_response": ("function", "flexarm.plotting.timeplot"),
    "reproduce": ("function", "flexarm.study.paper_study"),
    "validation_study": ("function", "flexarm.study.validation.study"),
    "Sweep": ("class", "flexarm.sweep.grid"),
    "Shaper": ("class", "flexarm.control.impulses"),
    "design_shaper": ("function", "flexarm.control.shapers"),
    "lqr": ("function", "flexarm.control.state_feedback"),
    "LQRDesign": ("class", "flexarm.control.state_feedback"),
    "arm_modes_fe": ("function", "flexarm.fe.arm"),
    "link_frequencies_fe": ("function", "flexarm.fe.beam"),
}


def _kind(obj: object) -> str:
    if isinstance(obj, type):
        if issubclass(obj, Warning):
            return "warning"
        return "exception" if issubclass(obj, BaseException) else "class"
    if inspect.isfunction(obj):
        return "function"
    return type(obj).__name__


def test_the_table_lists_every_public_name_once() -> None:
    assert len(flexarm.__all__) == len(set(flexarm.__all__))
    assert sorted(EXPECTED) == sorted(flexarm.__all__)
    assert dir(flexarm) == sorted(flexarm.__all__)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_public_name_is_what_the_table_says(name: str) -> None:
    kind, module = EXPECTED[name]
    obj = getattr(flexarm, name)
    assert _kind(obj) == kind
    if module is not None:
        assert obj.__module__ == module
        assert getattr(importlib.import_module(module), name) is obj


def test_version_is_a_pep440_string() -> None:
    assert re.fullmatch(r"\d+\.\d+(\.\d+)?([.+-].*)?", flexarm.__version__)


def test_unknown_attribute_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        flexarm.not_a_name  # noqa: B018


@pytest.mark.parametrize("name", sorted(flexarm.__all__))
def test_public_name_resolves(name: str) -> None:
    assert getattr(flexarm, name) is not None


def test_import_flexarm_does_not_load_numba() -> None:
    # A fresh interpreter: `import flexarm` stays light (STYLE.md §2).
    code = "import sys, flexarm; print('numba' in sys.modules)"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "False"


def test_tip_load_is_validated_on_construction() -> None:
    with pytest.raises(flexarm.ParameterError, match=r"M_L J_L >= MD\^2"):
        flexarm.TipLoad(mass=1.0, inertia=1.0, coupling=2.0)
    with pytest.raises(flexarm.ParameterError, match=r"`tip.mass`"):
        flexarm.TipLoad(mass=-1.0)
