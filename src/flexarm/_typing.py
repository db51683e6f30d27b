"""Type aliases shared across flexarm.

They only annotate (every module has ``from __future__ import annotations``), so
at run time they are plain stand-ins: ``numpy.typing`` is imported for the type
checker only (it costs a command ~20 ms of start-up, issue 11 goal 5).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

    FloatArray = npt.NDArray[np.float64]
    ArrayLike = npt.ArrayLike
else:
    FloatArray = np.ndarray
    ArrayLike = Any
#: A torque law ``u(t, q, qd) -> u`` with ``u`` of shape (n_links,) [N m].
TorqueFunction = Callable[[float, FloatArray, FloatArray], ArrayLike]

__all__ = ["ArrayLike", "FloatArray", "TorqueFunction"]
