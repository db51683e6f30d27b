"""The paper's study end to end (``flexarm reproduce``): Table 2, Figs 3-8, report.

Not imported by ``import flexarm`` (it pulls in simulation and plotting); use
``from flexarm.study import reproduce``.
"""

from __future__ import annotations

from flexarm.study.arm_modes import WholeArmTable, whole_arm_table
from flexarm.study.explain import TipLoadFit, fit_paper_tip_loads
from flexarm.study.paper import (
    PAPER_FREQUENCY_LABELS,
    PAPER_STIFFNESSES,
    PAPER_TABLE2_HZ,
    PAPER_TIP_DEFLECTION,
    paper_table2,
)
from flexarm.study.reproduce import StudyResult, is_paper_arm, reproduce
from flexarm.study.table2 import FrequencyTable, frequency_table
from flexarm.study.transient import ReleaseRun, release_run, static_deflection

__all__ = [
    "PAPER_FREQUENCY_LABELS",
    "PAPER_STIFFNESSES",
    "PAPER_TABLE2_HZ",
    "PAPER_TIP_DEFLECTION",
    "FrequencyTable",
    "ReleaseRun",
    "StudyResult",
    "TipLoadFit",
    "WholeArmTable",
    "fit_paper_tip_loads",
    "frequency_table",
    "is_paper_arm",
    "paper_table2",
    "release_run",
    "reproduce",
    "static_deflection",
    "whole_arm_table",
]
