"""A small compiled function for the tests of :mod:`flexarm._aot` (a recipe)."""

from __future__ import annotations

from typing import Any


def _weighted_sum(a, w, scale):  # pragma: no cover - compiled
    acc = 0.0
    for k in range(a.shape[0]):
        acc += a[k] * w[k]
    return acc * scale


def weighted_sum() -> Any:
    """The numba dispatcher of ``sum_k a_k w_k * scale`` (nogil, as flexarm's)."""
    import numba

    return numba.njit(nogil=True)(_weighted_sum)
