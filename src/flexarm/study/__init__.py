"""The paper's study end to end (``flexarm reproduce``): Table 2, Figs 3-8, report.

Not imported by ``import flexarm`` (it pulls in simulation and plotting); use
``from flexarm.study import reproduce`` (the function; its module is ``paper_study``).
"""

from __future__ import annotations

from flexarm._lazy import lazy_attributes

__all__ = [
    "PAPER_FREQUENCY_LABELS",
    "PAPER_STIFFNESSES",
    "PAPER_TABLE2_HZ",
    "PAPER_TIP_DEFLECTION",
    "Findings",
    "FrequencyRatioMap",
    "FrequencyTable",
    "ReleaseRun",
    "StudyResult",
    "TipLoadFit",
    "WholeArmTable",
    "dimensionless_maps",
    "fit_paper_tip_loads",
    "frequency_table",
    "is_paper_arm",
    "paper_table2",
    "release_run",
    "reproduce",
    "simulate_release",
    "static_deflection",
    "study_findings",
    "whole_arm_ratio",
    "whole_arm_table",
]

_LAZY = {
    "Findings": "flexarm.study.findings",
    "FrequencyRatioMap": "flexarm.study.maps",
    "FrequencyTable": "flexarm.study.table2",
    "PAPER_FREQUENCY_LABELS": "flexarm.study.paper",
    "PAPER_STIFFNESSES": "flexarm.study.paper",
    "PAPER_TABLE2_HZ": "flexarm.study.paper",
    "PAPER_TIP_DEFLECTION": "flexarm.study.paper",
    "ReleaseRun": "flexarm.study.transient",
    "StudyResult": "flexarm.study.result",
    "TipLoadFit": "flexarm.study.explain",
    "WholeArmTable": "flexarm.study.arm_modes",
    "dimensionless_maps": "flexarm.study.maps",
    "fit_paper_tip_loads": "flexarm.study.explain",
    "frequency_table": "flexarm.study.table2",
    "is_paper_arm": "flexarm.study.paper_study",
    "paper_table2": "flexarm.study.paper",
    "release_run": "flexarm.study.transient",
    "reproduce": "flexarm.study.paper_study",
    "simulate_release": "flexarm.study.transient",
    "static_deflection": "flexarm.study.transient",
    "study_findings": "flexarm.study.findings",
    "whole_arm_ratio": "flexarm.study.maps",
    "whole_arm_table": "flexarm.study.arm_modes",
}


__getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
