"""Tests of the Hermite cubic beam elements and the one-link FE frequency solver."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from flexarm.description import FlexibleLink, TipLoad
from flexarm.exceptions import ParameterError
from flexarm.fe.beam import (
    beam_matrices,
    hermite_mass_matrix,
    hermite_stiffness_matrix,
    link_frequencies_converged,
    link_frequencies_fe,
    observed_order,
    richardson_extrapolate,
)

# Table 1 link 1 (MODEL.md §1): the FE must scale as (beta l / l)^2 sqrt(EI / rho).
L1, RHO1, EI1 = 0.589, 0.165 / 0.589, 5.434
LINK1 = FlexibleLink(length=L1, linear_density=RHO1, flexural_rigidity=EI1)
UNIT = FlexibleLink(length=1.0, linear_density=1.0, flexural_rigidity=1.0)


def _omega(beta_l: float, length: float, rho: float, ei: float) -> float:
    return (beta_l / length) ** 2 * math.sqrt(ei / rho)


def _roots(f, n: int, start: float = 0.1, step: float = 0.01) -> list[float]:
    """First n sign changes of f on a fine grid, refined by brentq."""
    out, a = [], start
    fa = f(a)
    while len(out) < n:
        b = a + step
        fb = f(b)
        if fa * fb < 0.0:
            out.append(brentq(f, a, b, xtol=1e-15, rtol=1e-15))
        a, fa = b, fb
    return out


def _spring_tip_det(omega_l: float, s: float, mu: float, j: float, c: float) -> float:
    """Determinant of MODEL.md §2's four boundary conditions, built here independently.

    Dimensionless, l = rho = EI = 1, beta = Omega, w^2 = Omega^4, phi in the bounded
    basis cos(u), sin(u), exp(-u), exp(u - Omega); ``s = inf`` uses phi'(0) = 0.
    """
    b = omega_l
    w2 = b**4

    def basis(x: float, k: int) -> np.ndarray:
        u = b * x
        return b**k * np.array(
            [
                math.cos(u + 0.5 * math.pi * k),
                math.sin(u + 0.5 * math.pi * k),
                (-1.0) ** k * math.exp(-u),
                math.exp(u - b),
            ]
        )

    rows = [basis(0.0, 0)]
    if math.isinf(s):
        rows.append(basis(0.0, 1))
    else:
        rows.append(basis(0.0, 2) - s * basis(0.0, 1))
    p0, p1, p2, p3 = (basis(1.0, k) for k in range(4))
    rows.append(p2 - w2 * (j * p1 + c * p0))
    rows.append(p3 + w2 * (mu * p0 + c * p1))
    return float(np.linalg.det(np.array(rows)))


# -------------------------------------------------------------------- elements
def test_element_matrices_match_symbolic_hermite_integrals():
    # Source: direct symbolic integration of the Hermite cubic shape functions.
    x, h = sp.symbols("x h", positive=True)
    xi = x / h
    N = [
        1 - 3 * xi**2 + 2 * xi**3,
        h * (xi - 2 * xi**2 + xi**3),
        3 * xi**2 - 2 * xi**3,
        h * (-(xi**2) + xi**3),
    ]
    hv, ei, rho = 0.37, 2.3, 1.7
    Ks = sp.Matrix(
        4,
        4,
        lambda i, k: sp.integrate(sp.diff(N[i], x, 2) * sp.diff(N[k], x, 2), (x, 0, h)),
    )
    Ms = sp.Matrix(4, 4, lambda i, k: sp.integrate(N[i] * N[k], (x, 0, h)))
    K_ref = np.array(Ks.subs(h, hv), dtype=float) * ei
    M_ref = np.array(Ms.subs(h, hv), dtype=float) * rho
    np.testing.assert_allclose(hermite_stiffness_matrix(hv, ei), K_ref, rtol=1e-13)
    np.testing.assert_allclose(hermite_mass_matrix(hv, rho), M_ref, rtol=1e-13)


def test_assembled_beam_has_rigid_body_modes_and_total_mass():
    # Source: a free beam has exactly two zero-energy modes (translation, rotation),
    # and the consistent mass gives the exact kinetic energy of a rigid translation.
    K, M = beam_matrices(0.8, 1.3, 4.0, 10)
    n = K.shape[0]
    nodes = np.linspace(0.0, 0.8, 11)
    trans = np.zeros(n)
    trans[0::2] = 1.0
    rot = np.zeros(n)
    rot[0::2] = nodes
    rot[1::2] = 1.0
    np.testing.assert_allclose(K @ trans, 0.0, atol=1e-9)
    np.testing.assert_allclose(K @ rot, 0.0, atol=1e-9)
    assert trans @ M @ trans == pytest.approx(1.3 * 0.8, rel=1e-13)
    # rigid rotation about x = 0: J = rho l^3 / 3
    assert rot @ M @ rot == pytest.approx(1.3 * 0.8**3 / 3.0, rel=1e-13)
    assert np.linalg.matrix_rank(K) == n - 2


# --------------------------------------------------------- analytic beam values
@pytest.mark.parametrize(
    ("stiffness", "published"),
    [
        # Source: clamped-free roots of 1 + cos cosh = 0 (Blevins, Formulas for
        # Natural Frequency and Mode Shape, Table 8-1).
        (math.inf, [1.875104, 4.694091, 7.854757]),
        # Source: pinned-free roots of tan = tanh (Blevins, Table 8-1).
        (0.0, [3.926602, 7.068583]),
    ],
)
def test_link_frequencies_match_published_beta_l(stiffness, published):
    w = link_frequencies_fe(LINK1, stiffness, n_elements=64, n_modes=6)
    expected = [_omega(b, L1, RHO1, EI1) for b in published]
    # 6-7 printed digits: rounding is < 3e-7 in beta l, 6e-7 in omega.
    np.testing.assert_allclose(w[: len(published)], expected, rtol=1e-6)


def test_clamped_beam_with_tip_mass_equal_to_link_mass():
    # Source: Blevins Table 8-8 / Laura et al. (1974): clamped beam with a tip point
    # mass equal to the beam mass, beta l = 1.247917; root of
    # 1 + cos cosh + mu Omega (cos sinh - sin cosh) = 0 with mu = 1.
    def f(o: float) -> float:
        return (
            1
            + math.cos(o) * math.cosh(o)
            + o * (math.cos(o) * math.sinh(o) - math.sin(o) * math.cosh(o))
        )

    exact = brentq(f, 1.0, 1.5, xtol=1e-15)
    assert exact == pytest.approx(1.247917, abs=5e-7)
    tip = TipLoad(mass=RHO1 * L1)
    conv = link_frequencies_converged(
        LINK1, math.inf, tip, n_elements=(16, 32, 64), n_modes=3
    )
    np.testing.assert_allclose(
        conv.extrapolated[0], _omega(exact, L1, RHO1, EI1), rtol=1e-8
    )
    np.testing.assert_allclose(
        link_frequencies_fe(LINK1, math.inf, tip)[0],
        _omega(1.247917, L1, RHO1, EI1),
        rtol=1e-6,
    )


@pytest.mark.parametrize("stiffness", [math.inf, 0.0])
def test_richardson_reaches_1e_minus_6_on_exact_roots(stiffness):
    # Source: roots of the analytic frequency equations, computed here by brentq.
    if math.isinf(stiffness):
        exact = _roots(lambda o: 1 + math.cos(o) * math.cosh(o), 4)
    else:
        # tan = tanh, multiplied by cos to stay smooth
        exact = _roots(lambda o: math.sin(o) - math.cos(o) * math.tanh(o), 4, start=1.0)
    conv = link_frequencies_converged(
        UNIT, stiffness, n_elements=(16, 32, 64), n_modes=4
    )
    np.testing.assert_allclose(conv.extrapolated, np.square(exact), rtol=1e-6)
    # the observed order of the Hermite element is 4 (h^4 in frequency)
    np.testing.assert_allclose(conv.observed_order, 4.0, atol=0.1)
    # and the finest mesh overestimates (Rayleigh–Ritz upper bound)
    assert np.all(conv.frequencies[-1] > np.square(exact))


def test_clamp_is_exact_not_a_penalty():
    # Source: clamped-free first root 1.87510406871196 (1 + cos cosh = 0);
    # the clamp removes theta_0 exactly, so the low mode on a fine mesh carries only
    # its h^4 discretisation error (~5e-10 at 128 elements), no penalty round-off.
    w = link_frequencies_fe(UNIT, math.inf, n_elements=128, n_modes=1)
    assert w[0] == pytest.approx(1.87510406871196**2, rel=1e-8)


# ------------------------------------------------------------ property tests
@settings(max_examples=12, deadline=None)
@given(
    s=st.one_of(st.just(0.0), st.floats(0.05, 500.0), st.just(math.inf)),
    mu=st.floats(0.0, 3.0),
    j=st.floats(0.0, 0.5),
    frac=st.floats(-0.9, 0.9),
)
def test_fe_converges_to_boundary_condition_determinant(s, mu, j, frac):
    # Source: the 4x4 determinant of MODEL.md §2's boundary conditions (built
    # independently in this file); FE frequencies are upper bounds converging to it.
    c = frac * math.sqrt(mu * j)
    tip = TipLoad(mass=mu, inertia=j, coupling=c)
    conv = link_frequencies_converged(UNIT, s, tip, n_elements=(16, 32, 64), n_modes=3)
    omega_l = np.sqrt(conv.extrapolated)
    for o in omega_l:
        # the determinant changes sign across each root
        lo = _spring_tip_det(o * (1 - 1e-6), s, mu, j, c)
        hi = _spring_tip_det(o * (1 + 1e-6), s, mu, j, c)
        assert lo * hi < 0.0
    # refinement never raises a frequency (nested Ritz spaces), up to the round-off
    # floor of the nodal matrices, ~eps n^4 = 4e-9 relative at n = 64
    tol = 20 * np.finfo(float).eps * 64**4
    assert np.all(np.diff(conv.frequencies, axis=0) <= tol * conv.frequencies[1:])


@settings(max_examples=20, deadline=None)
@given(s=st.floats(0.01, 1e4), mu=st.floats(0.0, 2.0))
def test_frequencies_rise_with_stiffness_between_hinge_and_clamp(s, mu):
    # Source: Rayleigh's monotonicity: adding stiffness raises every frequency; the
    # hinge's spectrum includes its dropped rigid rotation at 0.
    tip = TipLoad(mass=mu)
    args = dict(n_elements=16, n_modes=3)
    hinge = np.r_[0.0, link_frequencies_fe(UNIT, 0.0, tip, **args)][:3]
    mid = link_frequencies_fe(UNIT, s, tip, **args)
    clamp = link_frequencies_fe(UNIT, math.inf, tip, **args)
    assert np.all(hinge <= mid * (1 + 1e-12))
    assert np.all(mid <= clamp * (1 + 1e-12))


# ---------------------------------------------------------------- helpers
def test_richardson_and_order_on_a_known_sequence():
    # Source: f(h) = 2 + 3 h^4 exactly: the extrapolation is 2 and the order 4.
    f = [2 + 3 * h**4 for h in (0.4, 0.2, 0.1)]
    assert float(richardson_extrapolate(f[1], f[2])) == pytest.approx(2.0, rel=1e-14)
    assert float(observed_order(*f)) == pytest.approx(4.0, rel=1e-12)


# ------------------------------------------------------------------- errors
@pytest.mark.parametrize(
    ("args", "kwargs", "field"),
    [
        ((UNIT, -3.0), {}, "stiffness"),
        ((UNIT, 1.0, (0.1, 0.0, 0.0)), {}, "tip"),
        (("beam", 1.0), {}, "link"),
        ((UNIT, 1.0), {"n_elements": 0}, "n_elements"),
        ((UNIT, 1.0), {"n_elements": 2.5}, "n_elements"),
        ((UNIT, 1.0), {"n_modes": 0}, "n_modes"),
        ((UNIT, 1.0), {"n_elements": 2, "n_modes": 9}, "n_modes"),
    ],
)
def test_bad_input_raises_parameter_error(args, kwargs, field):
    with pytest.raises(ParameterError, match=f"`{field}`"):
        link_frequencies_fe(*args, **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"length": -1.0}, "length"),
        ({"linear_density": 0.0}, "linear_density"),
        ({"flexural_rigidity": math.nan}, "flexural_rigidity"),
        ({"tip_mass": -0.1}, "tip.mass"),
        ({"tip_inertia": math.inf}, "tip.inertia"),
        ({"tip_mass": 1.0, "tip_inertia": 1.0, "tip_coupling": 2.0}, "tip"),
    ],
)
def test_the_former_loose_floats_still_work_deprecated(kwargs, field):
    tip = TipLoad(mass=0.3, inertia=0.01, coupling=0.02)
    with pytest.deprecated_call():
        old = link_frequencies_fe(1.0, 1.0, 1.0, 5.0, 0.3, 0.01, 0.02, n_modes=3)
    np.testing.assert_array_equal(old, link_frequencies_fe(UNIT, 5.0, tip, n_modes=3))
    base = dict(length=1.0, linear_density=1.0, flexural_rigidity=1.0, stiffness=1.0)
    base.update(kwargs)
    with pytest.raises(ParameterError, match=f"`{field}`"), pytest.deprecated_call():
        link_frequencies_fe(**base)


def test_convergence_rejects_non_doubling_meshes():
    with pytest.raises(ParameterError, match="`n_elements`"):
        link_frequencies_converged(UNIT, 1.0, n_elements=(10, 15))
