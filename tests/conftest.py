"""Shared test configuration: non-interactive matplotlib, seeded randomness."""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import settings

os.environ.setdefault("MPLBACKEND", "Agg")
# The runs of the suite are the JIT's: no ahead-of-time modules used or built
# (flexarm._aot; tests/test_aot.py turns them on where it tests them).
os.environ.setdefault("FLEXARM_AOT", "0")

# CI runs a fixed set of hypothesis examples (reproducible verdicts); local runs
# draw new ones each time, so that the properties keep being explored.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator so that failures reproduce."""
    return np.random.default_rng(20261213)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import sys

    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")
