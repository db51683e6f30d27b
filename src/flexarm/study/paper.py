"""The paper's published numbers (Tekweme, section 4), kept verbatim for comparison.

These are never used as inputs to a computation: the study computes from Table 1 and
prints these beside (MODEL.md §6).
"""

from __future__ import annotations

import math

import numpy as np

from flexarm._typing import FloatArray

__all__ = [
    "DEFAULT_DURATION",
    "PAPER_FREQUENCY_LABELS",
    "PAPER_STIFFNESSES",
    "PAPER_TABLE2_HZ",
    "PAPER_TIP_DEFLECTION",
    "paper_table2",
]

#: Coupling stiffnesses of the study, both joints alike [N m/rad]; ``inf`` = clamped.
PAPER_STIFFNESSES: tuple[float, ...] = (150.0, 300.0, 3000.0, math.inf)

#: Column labels of Table 2: link i, mode j.
PAPER_FREQUENCY_LABELS: tuple[str, ...] = ("f11", "f12", "f21", "f22")

#: Table 2 of the paper [Hz], rows = ``PAPER_STIFFNESSES``, columns = f11 f12 f21 f22.
PAPER_TABLE2_HZ: FloatArray = np.array(
    [
        [0.9303, 6.0177, 3.3229, 31.5773],
        [0.9612, 6.1706, 3.4742, 32.8893],
        [0.9910, 6.3466, 3.6320, 34.4734],
        [0.9963, 6.3712, 3.6471, 34.7430],
    ]
)
PAPER_TABLE2_HZ.setflags(write=False)

#: Initial static tip deflection of link 1 in Figs 7-8 [m] (MODEL.md §5).
PAPER_TIP_DEFLECTION: float = 0.01


def paper_table2(stiffness: float) -> FloatArray | None:
    """The paper's Table 2 row for ``stiffness`` [N m/rad], or None if not tabulated.

    Returns a copy, shape (4,), [Hz] (f11, f12, f21, f22).
    """
    for k, s in enumerate(PAPER_STIFFNESSES):
        if s == stiffness:
            return np.array(PAPER_TABLE2_HZ[k])
    return None


#: Simulated time after release [s]: about five periods of the slowest held mode,
#: by which the paper's damping (D = 0.1 sqrt(K), zeta ~ 0.12) has removed > 99 %.
DEFAULT_DURATION: float = 5.0
