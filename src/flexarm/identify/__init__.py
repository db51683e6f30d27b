"""Identification: coupling stiffness and damping from measured frequencies, responses.

The stage beside control and sweep (above simulation and analysis). :func:`identify`
fits arm-file key paths (``joints.*.stiffness``, ``joints.2.stiffness``, ...) and the
modal damping ratio (``damping:modal``) to measured whole-arm frequencies
(:func:`read_frequencies`) or a measured time response (:func:`read_response`) by
bounded least squares, and reports each estimate with a standard deviation and a
95 % interval, or says plainly that the data cannot determine it
(:class:`IdentificationResult`, ``.to_json()``; docs/identification.md).
"""

from __future__ import annotations

from flexarm.identify.fit import identify
from flexarm.identify.measurements import (
    FrequencyMeasurement,
    ResponseMeasurement,
    frequency_measurement,
    read_frequencies,
    read_response,
    response_measurement,
)
from flexarm.identify.parameters import DAMPING_MODAL, FitParameter, parse_fit
from flexarm.identify.report import write_report
from flexarm.identify.result import IdentificationResult, ParameterEstimate

__all__ = [
    "DAMPING_MODAL",
    "FitParameter",
    "FrequencyMeasurement",
    "IdentificationResult",
    "ParameterEstimate",
    "ResponseMeasurement",
    "frequency_measurement",
    "identify",
    "parse_fit",
    "read_frequencies",
    "read_response",
    "response_measurement",
    "write_report",
]
