"""Plotting draws arrays and plain fields: duck-typed inputs, no stage imported."""

from __future__ import annotations

import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from flexarm.exceptions import ParameterError
from flexarm.plotting.dimensionless import plot_dimensionless_sweep
from flexarm.plotting.modes import plot_mode_shapes


def test_plotting_imports_no_stage():
    code = """
import sys
import flexarm.plotting.dimensionless, flexarm.plotting.modes, flexarm.plotting.timeplot
import flexarm.plotting.animation
stages = ("modal", "dynamics", "analysis", "simulation", "study", "fe", "cli")
print([s for s in stages if f"flexarm.{s}" in sys.modules])
"""
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "[]"


def test_dimensionless_sweep_from_plain_fields():
    s = np.logspace(-2, 3, 7)
    values = np.column_stack([1.0 + 0.1 * np.arange(7), 4.0 + 0.1 * np.arange(7)])
    sweep = SimpleNamespace(
        s=s,
        beta_l=values,
        hinged=np.array([3.9, 7.0]),
        clamped=np.array([1.9, 4.7]),
        mu=0.0,
        j=0.0,
        c=0.0,
    )
    fig = plot_dimensionless_sweep(sweep, title="plain")
    left, middle, _ = fig.axes
    curves = [ln for ln in middle.get_lines() if len(ln.get_xdata()) == 7]
    for k, ln in enumerate(curves):
        np.testing.assert_array_equal(ln.get_ydata(), values[:, k])
    np.testing.assert_allclose(
        sorted(ln.get_ydata()[0] for ln in left.get_lines()), [0.0, 3.9]
    )
    with pytest.raises(ParameterError, match="`sweep`"):
        plot_dimensionless_sweep(SimpleNamespace(s=s))


class _Shapes:
    """A link's modes as plain fields: phi_k(x) = sin(k pi x / 2 l)."""

    length = 2.0
    stiffness = float("inf")
    n_modes = 2
    frequencies_hz = np.array([1.0, 2.0])

    def shape(self, x):
        k = np.arange(1, 3)[:, None]
        return np.sin(k * np.pi * np.asarray(x)[None, :] / (2 * self.length))


def test_mode_shapes_from_plain_fields():
    fig = plot_mode_shapes(_Shapes(), n_points=11)
    (ax,) = fig.axes
    lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == 11]
    assert len(lines) == 2
    np.testing.assert_allclose(lines[1].get_ydata()[-1], 0.0, atol=1e-15)
    with pytest.raises(ParameterError, match="`link_modes`"):
        plot_mode_shapes([object()])
