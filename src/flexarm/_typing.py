"""Type aliases shared across flexarm."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike
#: A torque law ``u(t, q, qd) -> u`` with ``u`` of shape (n_links,) [N m].
TorqueFunction = Callable[[float, FloatArray, FloatArray], npt.ArrayLike]

__all__ = ["ArrayLike", "FloatArray", "TorqueFunction"]
