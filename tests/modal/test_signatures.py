"""The modal package's names and signatures: one place for ``n_modes``, old orders kept.

Every modal function takes the physical inputs first and ``n_modes`` as a keyword; the
former orders keep working with a DeprecationWarning and give the same numbers.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from flexarm.description import FlexibleLink
from flexarm.description.tip_load import TipLoad
from flexarm.exceptions import ParameterError
from flexarm.modal import basis, count, frequency, roots
from flexarm.modal.analysis import link_modes, normalised_coefficients
from flexarm.modal.closed_form import paper_roots
from flexarm.modal.dimensionless import (
    beta_l,
    plot_dimensionless_frequencies,
    stiffness_sweep,
)
from flexarm.modal.roots import solve_frequency_equation

LINK = FlexibleLink(length=0.5, linear_density=0.3, flexural_rigidity=5.0)
TIP = TipLoad(mass=0.2, inertia=0.01, coupling=0.02)


def test_facade_reexports_the_solver():
    assert frequency.solve_frequency_equation is roots.solve_frequency_equation
    assert frequency.count_roots_below is count.count_roots_below
    assert frequency.frequency_determinant is basis.frequency_determinant
    assert frequency.boundary_matrix is basis.boundary_matrix
    assert frequency.validate_dimensionless is basis.validate_dimensionless
    assert frequency.MAX_MODES == 30


def test_link_modes_and_tip_loads_stay_functions():
    # a fresh interpreter: before and after importing every submodule of flexarm.modal
    code = """
import importlib, inspect, pkgutil
import flexarm.modal as m
def kinds():
    return [inspect.isfunction(m.link_modes), inspect.isfunction(m.tip_loads)]
before = kinds()
for info in pkgutil.iter_modules(m.__path__):
    importlib.import_module(f"flexarm.modal.{info.name}")
clash = sorted(set(m.__all__) & {i.name for i in pkgutil.iter_modules(m.__path__)})
print(before, kinds(), clash)
"""
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.split() == ["[True,", "True]", "[True,", "True]", "[]"]


def test_old_orders_warn_and_agree():
    new = solve_frequency_equation(3.0, 0.5, 0.02, 0.05, n_modes=4)
    with pytest.deprecated_call():
        old = solve_frequency_equation(4, 3.0, 0.5, 0.02, 0.05)
    np.testing.assert_array_equal(old, new)

    with pytest.deprecated_call():
        old = beta_l([3.0], 0.5, 0.02, 0.05, 4)
    np.testing.assert_array_equal(old[0], new)

    sweep = stiffness_sweep(0.5, 0.02, 0.05, n_modes=2, n_points=5)
    with pytest.deprecated_call():
        old_sweep = stiffness_sweep(2, 0.5, 0.02, 0.05, n_points=5)
    np.testing.assert_array_equal(old_sweep.beta_l, sweep.beta_l)
    np.testing.assert_array_equal(old_sweep.clamped, sweep.clamped)

    modes = link_modes(LINK, 150.0, TIP, n_modes=3, scale=0.2)
    with pytest.deprecated_call():
        old_modes = link_modes(LINK, 150.0, TIP, 3, 0.2)
    np.testing.assert_array_equal(old_modes.coefficients, modes.coefficients)

    unit = FlexibleLink(length=1.0, linear_density=1.0, flexural_rigidity=1.0)
    paper = paper_roots(unit, math.inf, n_modes=2)
    kw = {"length": 1.0, "linear_density": 1.0, "flexural_rigidity": 1.0}
    with pytest.deprecated_call():
        old_paper = paper_roots(2, **kw, stiffness=math.inf)
    np.testing.assert_array_equal(old_paper, paper)


def test_old_order_of_the_plot_warns(tmp_path):
    with pytest.deprecated_call():
        fig = plot_dimensionless_frequencies(2, 0.5, n_points=5)
    middle = fig.axes[1]
    curves = [ln for ln in middle.get_lines() if len(ln.get_xdata()) == 5]
    sweep = stiffness_sweep(0.5, n_modes=2, n_points=5)
    for k, ln in enumerate(curves):
        np.testing.assert_array_equal(ln.get_ydata(), sweep.beta_l[:, k])


def test_n_modes_is_a_keyword_after_the_physical_inputs():
    import inspect

    for func in (
        solve_frequency_equation,
        beta_l,
        stiffness_sweep,
        link_modes,
        paper_roots,
        plot_dimensionless_frequencies,
    ):
        param = inspect.signature(func).parameters["n_modes"]
        assert param.kind is param.KEYWORD_ONLY, func.__name__


@pytest.mark.parametrize("n", [0, 31, 2.0, True, "3"])
def test_one_mode_count_rule(n):
    for call in (
        lambda: solve_frequency_equation(1.0, n_modes=n),
        lambda: link_modes(LINK, 1.0, n_modes=n),
        lambda: beta_l(1.0, n_modes=n),
        lambda: stiffness_sweep(n_modes=n, n_points=3),
    ):
        with pytest.raises(ParameterError, match="`n_modes`"):
            call()


def test_numpy_integer_mode_count():
    got = solve_frequency_equation(math.inf, n_modes=np.int64(2))
    np.testing.assert_array_equal(got, solve_frequency_equation(math.inf, n_modes=2))
    with pytest.raises(
        ParameterError, match=r"`n_modes` must be an integer in \[1, 30\]"
    ):
        solve_frequency_equation(math.inf, n_modes=31)


# The signatures as the release before the shared parameter list wrote them out
# (`git show 9d3a65f:src/flexarm/modal/basis.py` etc.): the functions that forward
# their groups or their sweep (flexarm.modal._args.forwards) show exactly these.
_GROUPS = (
    "s: 'float', mu: 'float' = 0.0, j: 'float' = 0.0, c: 'float' = 0.0, *, "
    "jh: 'float' = 0.0"
)
SIGNATURES = {
    basis.boundary_matrix: f"(omega: 'float', {_GROUPS}) -> 'FloatArray'",
    basis.frequency_determinant: f"(omega: 'float', {_GROUPS}) -> 'float'",
    count.count_roots_below: f"(omega: 'float', {_GROUPS}) -> 'int'",
    normalised_coefficients: f"(beta_l: 'ArrayLike', {_GROUPS}) -> 'FloatArray'",
    plot_dimensionless_frequencies: (
        "(mu: 'float' = 0.0, j: 'float' = 0.0, c: 'float' = 0.0, *, "
        "n_modes: 'int' = 4, s_min: 'float' = 0.001, s_max: 'float' = 10000.0, "
        "n_points: 'int' = 121, sweep: 'DimensionlessSweep | None' = None, "
        "path: 'str | Path | None' = None, title: 'str | None' = None) -> 'Figure'"
    ),
}


@pytest.mark.parametrize("func", list(SIGNATURES), ids=lambda f: f.__name__)
def test_forwarded_signatures_are_the_written_out_ones(func):
    import inspect

    assert str(inspect.signature(func)) == SIGNATURES[func]
    assert "%(" not in func.__doc__  # every shared Parameters entry filled in


@pytest.mark.parametrize(
    "func", [basis.boundary_matrix, count.count_roots_below, normalised_coefficients]
)
def test_shared_parameter_entries_are_filled_in(func):
    doc = func.__doc__
    assert (
        "    s, mu, j, c : float\n        Dimensionless groups ``sigma l / EI``" in doc
    )
    assert "    jh : float, default 0\n        Base inertia ``J_h / (rho l^3)``" in doc


def test_forwarded_groups_bind_by_position_and_by_name():
    by_position = count.count_roots_below(7.0, 2.0, 0.3, 0.02, 0.05, jh=0.1)
    by_name = count.count_roots_below(omega=7.0, s=2.0, mu=0.3, j=0.02, c=0.05, jh=0.1)
    assert by_position == by_name
    with pytest.raises(TypeError):
        basis.frequency_determinant(2.0, 1.0, 0.0, 0.0, 0.0, 0.0)  # jh keyword-only
    with pytest.raises(TypeError):
        basis.boundary_matrix(2.0, 1.0, bogus=1.0)


def test_plot_checks_the_sweep_arguments_even_with_a_sweep():
    sweep = stiffness_sweep(0.5, n_modes=2, n_points=5)
    with pytest.raises(TypeError):
        plot_dimensionless_frequencies(sweep=sweep, n_point=5)  # misspelt
