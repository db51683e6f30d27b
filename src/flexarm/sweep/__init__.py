"""Sweeps: one arm varied over a grid of arm-file parameters and run settings.

The stage above control, simulation and analysis, below the studies. A
:class:`Sweep` holds a base arm and a grid over arm-file key paths
(``"joints.*.stiffness"``); for each grid point it builds the arm, its link modes
and its assembled models once, on first use, and hands the same objects to every
later caller (the paper's study uses it).

:func:`run_sweep` runs a sweep at scale: a product (or zipped) grid over key paths
and run settings (:mod:`flexarm.sweep.spec`, :mod:`flexarm.sweep.settings`), the
outputs of :mod:`flexarm.sweep.outputs` at each point, chunked over local worker
processes or a Dask cluster, resumable (:mod:`flexarm.sweep.run`), into an xarray
Dataset written to NetCDF and long-form CSV (:mod:`flexarm.sweep.dataset`).

>>> from flexarm.io.preset_arms import tekweme_two_link
>>> from flexarm.sweep import Sweep
>>> sweep = Sweep(tekweme_two_link(), {"joints.*.stiffness": [150.0, float("inf")]})
>>> len(sweep), sweep.values("joints.*.stiffness")
(2, (150.0, inf))
>>> sweep.modes(1) is sweep.modes(1)
True
"""

from __future__ import annotations

from flexarm.sweep.grid import KEY_PATHS, Sweep, stiffness_sweep
from flexarm.sweep.outputs import OUTPUTS, evaluate_chunk
from flexarm.sweep.run import run_sweep
from flexarm.sweep.spec import SweepSpec

__all__ = [
    "KEY_PATHS",
    "OUTPUTS",
    "Sweep",
    "SweepSpec",
    "evaluate_chunk",
    "run_sweep",
    "stiffness_sweep",
]
