"""The paper's closed form (13)-(15) with the erratum of MODEL.md.

References: the determinant of the four boundary conditions (9)-(12) formed here
numerically in the classical basis ``cos, sin, cosh, sinh`` (numpy), which (14)-(15)
must reproduce up to a factor that depends on ``beta`` only; and the general solver
:func:`solve_frequency_equation` (bounded basis, Wittrick–Williams count), whose roots
must coincide with those of (13).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexarm.description import FlexibleLink, TipLoad
from flexarm.exceptions import ParameterError
from flexarm.modal.closed_form import (
    delta_1,
    delta_2,
    paper_frequency_function,
    paper_roots,
)
from flexarm.modal.roots import solve_frequency_equation


def _classical_bc_det(beta, l, rho, ei, sigma, m_l, j_l, md):
    """det of (9)-(12), dimensional, on phi = [cos, sin, cosh, sinh](beta x)."""
    w2 = ei * beta**4 / rho

    def d(k, x):
        u = beta * x
        c, s, ch, sh = math.cos(u), math.sin(u), math.cosh(u), math.sinh(u)
        rows = [
            [c, s, ch, sh],
            [-s, c, sh, ch],
            [-c, -s, ch, sh],
            [s, -c, sh, ch],
        ]
        return np.array(rows[k]) * beta**k

    rows = [
        d(0, 0.0),
        ei * d(2, 0.0) - sigma * d(1, 0.0),
        ei * d(2, l) - w2 * (j_l * d(1, l) + md * d(0, l)),
        ei * d(3, l) + w2 * (m_l * d(0, l) + md * d(1, l)),
    ]
    return float(np.linalg.det(np.array(rows)))


@st.composite
def bodies(draw):
    l = draw(st.floats(0.2, 2.0))
    rho = draw(st.floats(0.1, 5.0))
    ei = draw(st.floats(0.5, 50.0))
    m = rho * l
    m_l = draw(st.floats(0.0, 2.0)) * m
    j_l = draw(st.floats(0.0, 0.5)) * m * l**2
    md = draw(st.floats(-1.0, 1.0)) * math.sqrt(m_l * j_l)
    return l, rho, ei, m_l, j_l, md


@settings(max_examples=30, deadline=None)
@given(
    body=bodies(),
    x=st.floats(0.5, 8.0),
    sigmas=st.tuples(st.floats(0.1, 50.0), st.floats(0.1, 50.0)),
)
def test_delta_terms_are_the_boundary_determinant(body, x, sigmas):
    # sigma Delta_1 + Delta_2 = K(beta) det(BC): K must not depend on sigma or the tip,
    # which holds only with the erratum M_L J_L beta^4 / rho^2 in (15)
    l, rho, ei, m_l, j_l, md = body
    link = FlexibleLink(length=l, linear_density=rho, flexural_rigidity=ei)
    beta = x / l
    ratios = []
    for sigma in sigmas:
        for tip in ((m_l, j_l, md), (0.0, 0.0, 0.0)):
            body_at_tip = TipLoad(mass=tip[0], inertia=tip[1], coupling=tip[2])
            lhs = sigma * delta_1(beta, link, body_at_tip) + delta_2(
                beta, link, body_at_tip
            )
            det = _classical_bc_det(beta, l, rho, ei, sigma, *tip)
            ratios.append(lhs / det)
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-7)


def test_printed_15_is_not_the_determinant():
    # the term as printed (M_L J_L beta^4 / rho) is off by a factor rho: with rho != 1
    # its roots differ from the boundary-condition roots (the reason for the erratum)
    l, rho, ei, m_l, j_l = 1.0, 2.5, 1.0, 1.0, 0.4
    sigma = 3.0
    link = FlexibleLink(length=l, linear_density=rho, flexural_rigidity=ei)
    tip = TipLoad(mass=m_l, inertia=j_l)
    roots = paper_roots(link, sigma, tip, n_modes=3)
    beta = roots[0] / l
    c, s, ch, sh = (f(roots[0]) for f in (math.cos, math.sin, math.cosh, math.sinh))
    extra = (
        ei * beta * (m_l * j_l * beta**4) * (c * sh - s * ch) * (1 / rho**2 - 1 / rho)
    )
    printed = paper_frequency_function(beta, link, sigma, tip) + extra / sigma
    scale = abs(delta_1(beta, link, tip))
    assert abs(printed) > 1e-3 * scale


@settings(max_examples=20, deadline=None)
@given(
    body=bodies(),
    sigma=st.one_of(st.just(0.0), st.just(math.inf), st.floats(0.05, 1e4)),
)
def test_closed_form_roots_equal_general_solver(body, sigma):
    l, rho, ei, m_l, j_l, md = body
    link = FlexibleLink(length=l, linear_density=rho, flexural_rigidity=ei)
    tip = TipLoad(mass=m_l, inertia=j_l, coupling=md)
    s = sigma * l / ei
    general = solve_frequency_equation(
        s, m_l / (rho * l), j_l / (rho * l**3), md / (rho * l**2), n_modes=6
    )
    if general[0] < 2e-3 or np.min(np.diff(general)) < 0.05:
        return  # outside what a grid scan of (13) can resolve
    paper = paper_roots(link, sigma, tip, n_modes=6)
    np.testing.assert_allclose(paper, general, rtol=1e-11)


def test_limits_of_13():
    # sigma = inf -> Delta_1 (clamped: 1 + cos cosh at zero tip load); sigma = 0 ->
    # Delta_2 / EI (pinned: cos sinh - sin cosh)
    x = 2.3
    link = FlexibleLink(length=1.0, linear_density=1.0, flexural_rigidity=2.0)
    clamp = paper_frequency_function(x, link, math.inf)
    hinge = paper_frequency_function(x, link, 0.0)
    np.testing.assert_allclose(clamp, 1 + math.cos(x) * math.cosh(x), rtol=1e-14)
    np.testing.assert_allclose(
        hinge, x * (math.cos(x) * math.sinh(x) - math.sin(x) * math.cosh(x)), rtol=1e-14
    )


UNIT = FlexibleLink(length=1.0, linear_density=1.0, flexural_rigidity=1.0)


@pytest.mark.parametrize(
    ("args", "field"),
    [
        ((UNIT, -1.0), "stiffness"),
        ((UNIT, 1.0, (0.1, 0.1, 0.0)), "tip"),
        (("beam", 1.0), "link"),
    ],
)
def test_bad_input_raises(args, field):
    with pytest.raises(ParameterError, match=rf"`{field}`"):
        paper_frequency_function(1.0, *args)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"stiffness": -1.0}, "stiffness"),
        ({"stiffness": 1.0, "length": 0.0}, "length"),
        ({"stiffness": 1.0, "tip_mass": -1.0}, "tip.mass"),
        ({"stiffness": 1.0, "tip_coupling": math.nan}, "tip.coupling"),
    ],
)
def test_the_former_loose_floats_still_work_deprecated(kwargs, field):
    base = {"length": 1.0, "linear_density": 1.0, "flexural_rigidity": 1.0}
    x = 2.3
    with pytest.deprecated_call():
        old = paper_frequency_function(x, **base, stiffness=7.0, tip_mass=0.2)
    assert old == paper_frequency_function(x, UNIT, 7.0, TipLoad(mass=0.2))
    with pytest.deprecated_call():
        old_d1 = delta_1(x, length=1.0, linear_density=1.0, tip_inertia=0.1)
    assert old_d1 == delta_1(x, UNIT, TipLoad(inertia=0.1))
    base.update(kwargs)
    with pytest.raises(ParameterError, match=rf"`{field}`"), pytest.deprecated_call():
        paper_frequency_function(1.0, **base)
