"""Link frequencies against the Hermite-cubic finite-element model (second method).

``flexarm.fe.beam`` discretises the same link (spring at the base, rigid
tip body) with consistent-mass Hermite cubics; its frequencies converge from above as
``h^4``. Three meshes, Richardson extrapolation and the observed order show that the
FE reference is converged well below the 1e-6 tolerance used here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexarm.description import FlexibleLink
from flexarm.description.tip_load import TipLoad
from flexarm.fe.beam import link_frequencies_converged, link_frequencies_fe
from flexarm.modal.analysis import dimensionless_groups, link_modes
from flexarm.modal.count import count_roots_below

LINK = FlexibleLink(length=0.5, linear_density=0.2799, flexural_rigidity=5.434)

CASES = {
    "spring-hinged": (20.0, TipLoad()),
    "spring, tip body": (20.0, TipLoad(mass=0.1, inertia=0.002, coupling=0.01)),
    "hinge, tip mass and inertia": (0.0, TipLoad(mass=0.05, inertia=0.004)),
    "clamp, tip inertia": (math.inf, TipLoad(inertia=0.003)),
    "stiff spring": (3000.0, TipLoad(mass=0.113, inertia=1e-4)),
}


@pytest.mark.parametrize("case", CASES)
def test_frequencies_match_converged_fe(case):
    sigma, tip = CASES[case]
    fe = link_frequencies_converged(
        LINK, sigma, tip, n_elements=(16, 32, 64), n_modes=4
    )
    # the FE sequence converges at its theoretical rate h^4 (modes 2-4; mode 1 is
    # already at round-off on these meshes)
    np.testing.assert_allclose(fe.observed_order[1:], 4.0, atol=0.2)
    assert np.all(fe.relative_error < 1e-6)
    ours = link_modes(LINK, sigma, tip, n_modes=4).omega
    np.testing.assert_allclose(ours, fe.extrapolated, rtol=1e-6)
    # FE bounds from above (Rayleigh-Ritz) where its error exceeds its round-off
    # (~1e-10 here): modes 2-4; the errors shrink ~16x per halving of h
    err = fe.frequencies[:, 1:] / ours[1:] - 1.0
    assert np.all(err > 0.0)
    np.testing.assert_allclose(err[:-1] / err[1:], 16.0, rtol=0.15)


@settings(max_examples=15, deadline=None)
@given(
    sigma=st.one_of(st.just(0.0), st.just(math.inf), st.floats(0.5, 5e3)),
    mass=st.floats(0.0, 0.3),
    inertia=st.floats(0.0, 0.01),
    t=st.floats(-1.0, 1.0),
    trial=st.floats(0.5, 14.0),
)
def test_root_count_matches_fe(sigma, mass, inertia, t, trial):
    # Wittrick-Williams count = number of FE eigenvalues below the trial frequency
    tip = TipLoad(mass=mass, inertia=inertia, coupling=t * math.sqrt(mass * inertia))
    fe = link_frequencies_fe(LINK, sigma, tip, n_elements=48, n_modes=8)
    s, mu, j, c = dimensionless_groups(LINK, sigma, tip)
    omega_scale = (
        math.sqrt(LINK.flexural_rigidity / LINK.linear_density) / LINK.length**2
    )
    fe_beta_l = np.sqrt(fe / omega_scale)  # w = (Omega / l)^2 sqrt(EI / rho)
    if np.min(np.abs(fe_beta_l / trial - 1.0)) < 1e-4:
        return  # FE (error ~1e-6 at 48 elements) cannot decide that close to a root
    assert count_roots_below(trial, s, mu, j, c) == int(np.sum(fe_beta_l < trial))
