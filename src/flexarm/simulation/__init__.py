"""Time simulation: compiled Radau IIA and DOP853 integrators, inputs, results."""

from __future__ import annotations

from flexarm._lazy import lazy_attributes
from flexarm.simulation._drives import StateFeedback
from flexarm.simulation.inputs import (
    TorqueFunction,
    TorqueTable,
    as_torque,
    bang_bang_torque,
    constant_torque,
    parse_torque_spec,
    read_torque_table,
    step_torque,
    zero_torque,
)
from flexarm.simulation.method import METHODS, choose_method
from flexarm.simulation.run import (
    DEFAULT_ATOL,
    DEFAULT_BLOCK_SAMPLES,
    DEFAULT_RTOL,
    DEFAULT_SAMPLE_RATE,
    StreamedRun,
    simulate,
    simulate_to_csv,
)
from flexarm.simulation.scenarios import (
    SCENARIOS,
    paper_initial_state,
    static_tip_deflection_state,
)
from flexarm.simulation.solution import Solution, contract_columns, metadata_path

__all__ = [
    "DEFAULT_ATOL",
    "DEFAULT_BLOCK_SAMPLES",
    "DEFAULT_RTOL",
    "DEFAULT_SAMPLE_RATE",
    "METHODS",
    "SCENARIOS",
    "SimulationCase",
    "Solution",
    "StateFeedback",
    "StreamedRun",
    "TorqueFunction",
    "TorqueTable",
    "as_torque",
    "bang_bang_torque",
    "choose_method",
    "constant_torque",
    "contract_columns",
    "metadata_path",
    "paper_initial_state",
    "parse_torque_spec",
    "read_torque_table",
    "simulate",
    "simulate_many",
    "simulate_to_csv",
    "static_tip_deflection_state",
    "step_torque",
    "zero_torque",
]

# batches (threads, concurrent.futures) on first use: a single run's start-up
# does not pay for them (issue 11, instant start)
_LAZY = {
    name: "flexarm.simulation.batch" for name in ("SimulationCase", "simulate_many")
}
__getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
