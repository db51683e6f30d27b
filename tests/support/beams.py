"""Classical beam references built independently of flexarm: frequency determinants
in the basis ``cos, sin, cosh, sinh`` and a bracketed root finder."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy.optimize import brentq


def spring_hinged_free_det(s: float) -> Callable[[float], float]:
    """The frequency determinant in ``u = beta l`` of a beam on a base spring.

    Euler-Bernoulli beam ``w = A cos bx + B sin bx + C cosh bx + D sinh bx``,
    ``s = sigma l / EI``: ``w(0) = 0``, ``EI w''(0) = sigma w'(0)``,
    ``w''(l) = w'''(l) = 0``.
    """

    def det(u: float) -> float:
        rows = [
            [1.0, 0.0, 1.0, 0.0],
            [-u, -s, u, -s],
            [-math.cos(u), -math.sin(u), math.cosh(u), math.sinh(u)],
            [math.sin(u), -math.cos(u), math.sinh(u), math.cosh(u)],
        ]
        return float(np.linalg.det(rows))

    return det


def first_root(
    det: Callable[[float], float], lo: float = 0.05, hi: float = 6.0, n: int = 2000
) -> float:
    """The first sign change of ``det`` on a grid of ``n`` points, by Brent's method."""
    grid = np.linspace(lo, hi, n)
    vals = np.array([det(u) for u in grid])
    k = int(np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0])
    return float(brentq(det, grid[k], grid[k + 1], xtol=1e-14))
