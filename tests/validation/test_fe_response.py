"""Tests of the FE time response, the paper's initial state and the sine fit."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from flexarm.description import ArmDescription, FlexibleLink, Joint, TipPayload
from flexarm.exceptions import ParameterError
from flexarm.validation.arm_fe import arm_fe_model, arm_modes_fe
from flexarm.validation.fe_response import (
    fe_response,
    fit_sines,
    paper_initial_displacement,
)


def table1(sigma: float) -> ArmDescription:
    """The paper's Table 1 arm (MODEL.md §1), the same sigma at both joints."""
    return ArmDescription(
        links=(
            FlexibleLink(
                length=0.589, linear_density=0.165 / 0.589, flexural_rigidity=5.434
            ),
            FlexibleLink(
                length=0.575, linear_density=0.161 / 0.575, flexural_rigidity=5.434
            ),
        ),
        joints=(
            Joint(stiffness=sigma, hub_inertia=0.0001486),
            Joint(stiffness=sigma, hub_mass=0.347, hub_inertia=0.00041),
        ),
        payload=TipPayload(mass=0.113),
    )


@pytest.mark.parametrize("sigma", [150.0, 3000.0, math.inf])
@pytest.mark.parametrize("theta_ref", [None, [0.4, -0.9]])
def test_paper_initial_state_is_the_static_tip_force_solution(sigma, theta_ref):
    # Source: Euler–Bernoulli statics - with shafts held, K u0 equals a single force
    # at the tip of link 1, normal to it (link 2 moves rigidly, its spring unloaded),
    # and y_1(l_1) = 0.01 m, beta_2 = 0, theta = 0 (MODEL.md §5).
    model = arm_fe_model(
        table1(sigma), shafts="held", theta_ref=theta_ref, n_elements=8
    )
    z0 = paper_initial_displacement(model)
    assert model.output_matrix("Link 1 tip deflection [m]") @ z0 == pytest.approx(0.01)
    for name in (
        "Relative angle beta_2 [rad]",
        "Joint angle theta_1 [rad]",
        "Joint angle theta_2 [rad]",
        "Tip deflection [m]",
    ):
        assert model.output_matrix(name) @ z0 == pytest.approx(0.0, abs=1e-15)
    # force vector: F n_1 at the tip node of link 1
    l, ei = 0.589, 5.434
    force = 0.01 / (l**3 / (3 * ei) + (l * l / sigma if math.isfinite(sigma) else 0.0))
    phi = 0.0 if theta_ref is None else theta_ref[0]
    f = np.zeros(model.transform.shape[0])
    tip = model.node_dofs[0][-1]
    f[tip[0]], f[tip[1]] = -force * math.sin(phi), force * math.cos(phi)
    np.testing.assert_allclose(
        model.stiffness_matrix @ z0, model.transform.T @ f, atol=1e-9 * force
    )


def test_link_deflection_profile_is_the_cubic():
    # Source: y(x) = F (x^2 (3l - x) / (6 EI) + l x / sigma) (cantilever with base
    # spring under a tip force), sampled at the nodes.
    sigma = 300.0
    model = arm_fe_model(table1(sigma), n_elements=6)
    z0 = paper_initial_displacement(model)
    l, ei = 0.589, 5.434
    force = 0.01 / (l**3 / (3 * ei) + l * l / sigma)
    x = model.node_x[0]
    np.testing.assert_allclose(
        model.link_deflection(0, z0) + 0.0,
        force * (x * x * (3 * l - x) / (6 * ei) + l * x / sigma),
        atol=1e-15,
    )
    np.testing.assert_allclose(model.link_deflection(1, z0), 0.0, atol=1e-15)


@pytest.mark.parametrize("shafts", ["held", "free"])
def test_modal_superposition_matches_matrix_exponential(shafts):
    # Source: second method - x(t) = expm(A t) x0 for M zdd + K z = 0 (small mesh).
    model = arm_fe_model(table1(300.0), shafts=shafts, n_elements=3)
    z0 = paper_initial_displacement(model)
    rng = np.random.default_rng(3)
    zd0 = 0.1 * rng.standard_normal(model.n_dof)
    t = np.array([0.0, 0.013, 0.37, 1.1])
    resp = fe_response(model, t, z0, zd0)
    n = model.n_dof
    Minv_K = np.linalg.solve(model.mass_matrix, model.stiffness_matrix)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv_K, np.zeros((n, n))]])
    name = "Tip displacement [m]"
    c = model.output_matrix(name)
    expected = [c @ (scipy.linalg.expm(A * tk) @ np.r_[z0, zd0])[:n] for tk in t]
    np.testing.assert_allclose(resp[name], expected, rtol=1e-7, atol=1e-12)


def test_modal_damping_decays_a_single_mode_as_the_damped_oscillator():
    # Source: the damped oscillator - z0 = X_k (one mode) gives
    # c X_k e^{-zeta w t} (cos wd t + zeta w / wd sin wd t).
    model = arm_fe_model(table1(3000.0), n_elements=6)
    modes = arm_modes_fe(model, 2)
    w = modes.omega[1]
    zeta = 0.05
    t = np.linspace(0.0, 2.0, 50)
    resp = fe_response(model, t, modes.shapes[:, 1], damping_ratio=zeta)
    wd = w * math.sqrt(1 - zeta**2)
    c = model.output_matrix("Tip displacement [m]") @ modes.shapes[:, 1]
    expected = (
        c * np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t))
    )
    np.testing.assert_allclose(
        resp["Tip displacement [m]"], expected, rtol=1e-7, atol=1e-12 * abs(c)
    )
    assert resp.dominant_frequency("Tip displacement [m]") == pytest.approx(
        w, rel=1e-12
    )


@settings(max_examples=8, deadline=None)
@given(
    w=st.lists(st.floats(3.0, 300.0), min_size=2, max_size=2, unique=True),
    amps=st.lists(st.floats(0.2, 2.0), min_size=2, max_size=2),
    phases=st.lists(st.floats(-3.0, 3.0), min_size=2, max_size=2),
)
def test_fit_sines_recovers_known_sinusoids(w, amps, phases):
    # Source: a synthetic signal with known frequencies (exact answer).
    w = sorted(w)
    if w[1] / w[0] < 1.15:
        w[1] = 1.15 * w[0]
    t = np.linspace(0.0, 5.0, 1501)
    y = 0.3 + sum(
        a * np.cos(wk * t + p) for a, wk, p in zip(amps, w, phases, strict=True)
    )
    fit = fit_sines(t, y, 2)
    order = np.argsort(fit.omega)
    np.testing.assert_allclose(fit.omega[order], w, rtol=1e-8)
    np.testing.assert_allclose(fit.amplitude[order], amps, rtol=1e-7)
    assert fit.offset == pytest.approx(0.3, abs=1e-8)
    k = int(np.argmax(amps))
    expected_phase = math.remainder(w[k] * 5.0 + phases[k], 2 * math.pi)
    if abs(amps[0] - amps[1]) > 0.05:
        assert fit.phase_at(5.0) == pytest.approx(expected_phase, abs=1e-6)


def test_fit_sines_close_pair_with_initial_frequencies():
    # Source: a synthetic signal, 3.0 and 3.5 rad/s over 5 s (closer than two FFT
    # bins): the fit itself recovers them exactly when started from omega0.
    t = np.linspace(0.0, 5.0, 1501)
    y = 0.3 + np.cos(3.0 * t + 0.3) + 0.7 * np.cos(3.5 * t - 1.0)
    fit = fit_sines(t, y, 2, omega0=[2.9, 3.6])
    order = np.argsort(fit.omega)
    np.testing.assert_allclose(fit.omega[order], [3.0, 3.5], rtol=1e-8)
    np.testing.assert_allclose(fit.amplitude[order], [1.0, 0.7], rtol=1e-7)


def test_errors():
    model = arm_fe_model(table1(150.0), n_elements=2)
    with pytest.raises(ParameterError, match="`t`"):
        fe_response(model, [-1.0], np.zeros(model.n_dof))
    with pytest.raises(ParameterError, match="`z0`"):
        fe_response(model, [0.0], np.zeros(3))
    with pytest.raises(ParameterError, match="`damping_ratio`"):
        fe_response(model, [0.0], np.zeros(model.n_dof), damping_ratio=1.5)
    with pytest.raises(ParameterError, match="`stiffness`"):
        paper_initial_displacement(arm_fe_model(table1(0.0), n_elements=2))
    with pytest.raises(ParameterError, match="`y`"):
        fit_sines(np.arange(10.0), np.ones(10))
    with pytest.raises(ParameterError, match="`n_sines`"):
        fit_sines(np.arange(10.0), np.arange(10.0), 0)
