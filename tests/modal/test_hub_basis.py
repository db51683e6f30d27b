"""The hub basis: link modes with a base inertia ``J_h`` on ``phi'(0)``.

Base condition ``EI phi''(0) = (sigma - w^2 J_h) phi'(0)`` (docs/modal.md, "Mode
bases"; from T and V of MODEL.md §4 with the shaft held). References:

* ``jh = 0``: the existing MODEL.md §2 kernels, which must be reproduced exactly;
* ``jh > 0``: a Hermite-cubic finite-element link built here from
  :func:`flexarm.fe.beam.beam_matrices`, with ``J_h`` added to the base rotation's
  mass and ``sigma`` to its stiffness — T and V of the link discretised directly,
  independent of the boundary condition derived by hand. Two meshes (32, 64
  elements) and Richardson extrapolation (``h^4``) put its error below ~1e-10.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm.description import FlexibleLink
from flexarm.description.tip_load import TipLoad
from flexarm.exceptions import ParameterError
from flexarm.fe.beam import beam_matrices, lowest_eigenpairs
from flexarm.modal.analysis import (
    dimensionless_groups,
    link_modes,
    normalised_coefficients,
)
from flexarm.modal.basis import boundary_matrix, frequency_determinant
from flexarm.modal.count import count_roots_below
from flexarm.modal.roots import solve_frequency_equation

# Table 1 link 2 (MODEL.md §1) and the Table 1 hub inertia scale (3.8e-3 kg m^2)
LINK = FlexibleLink(length=0.5, linear_density=0.2799, flexural_rigidity=5.434)
TIP = TipLoad(mass=0.1, inertia=0.002, coupling=0.01)
GROUPS = [
    (0.0, 5.3, 0.0, 0.0),
    (20.0, 0.0, 0.0, 0.0),
    (1e-7, 0.7, 0.1, 0.2),
    (150.0, 0.8, 0.06, 0.1),
    (3000.0, 0.0, 0.0, 0.0),
    (math.inf, 0.8, 0.06, 0.1),
]


def fe_link(sigma: float, tip: TipLoad, j_h: float, n_el: int, k: int) -> np.ndarray:
    """Lowest ``k`` FE frequencies [rad/s] of the link with ``J_h`` at the base."""
    K, M = beam_matrices(LINK.length, LINK.linear_density, LINK.flexural_rigidity, n_el)
    M[-2:, -2:] += np.array([[tip.mass, tip.coupling], [tip.coupling, tip.inertia]])
    M[1, 1] += j_h  # the bracket inertia turns with the base slope
    if math.isinf(sigma):
        keep = np.arange(2, K.shape[0])
    else:
        K[1, 1] += sigma
        keep = np.arange(1, K.shape[0])
    K, M = K[np.ix_(keep, keep)], M[np.ix_(keep, keep)]
    n_rigid = 1 if sigma == 0.0 else 0
    shift = LINK.flexural_rigidity / (LINK.linear_density * LINK.length**4)
    lam, _ = lowest_eigenpairs(K, M, n_rigid + k, shift=shift)
    return np.sqrt(lam[n_rigid:])


def fe_extrapolated(sigma: float, tip: TipLoad, j_h: float, k: int) -> np.ndarray:
    coarse, fine = (fe_link(sigma, tip, j_h, n, k) for n in (32, 64))
    return fine + (fine - coarse) / 15.0  # Richardson, h^4


@pytest.mark.parametrize("groups", GROUPS)
def test_zero_base_inertia_is_the_paper_basis_exactly(groups):
    # jh = 0 takes the MODEL.md §2 kernels: same roots and coefficients, bit for bit
    s, mu, j, c = groups
    old = solve_frequency_equation(s, mu, j, c, n_modes=12)
    new = solve_frequency_equation(s, mu, j, c, n_modes=12, jh=0.0)
    assert np.array_equal(old, new)
    assert np.array_equal(
        normalised_coefficients(old, s, mu, j, c),
        normalised_coefficients(old, s, mu, j, c, jh=0.0),
    )
    for w in (0.3, 2.5, 17.0):
        assert frequency_determinant(w, s, mu, j, c) == frequency_determinant(
            w, s, mu, j, c, jh=0.0
        )
        assert count_roots_below(w, s, mu, j, c) == count_roots_below(
            w, s, mu, j, c, jh=0.0
        )


def test_link_modes_default_is_unchanged():
    a = link_modes(LINK, 150.0, TIP, n_modes=8)
    b = link_modes(LINK, 150.0, TIP, n_modes=8, base_inertia=0.0)
    assert np.array_equal(a.beta_l, b.beta_l)
    assert np.array_equal(a.coefficients, b.coefficients)
    assert a.base_inertia == 0.0


@pytest.mark.parametrize("sigma", [0.0, 20.0, 150.0, 3000.0])
@pytest.mark.parametrize("tip", [TipLoad(), TIP], ids=["bare", "tip body"])
@pytest.mark.parametrize("j_h", [1e-4, 3.8e-3, 0.05])
def test_frequencies_match_fe_with_base_inertia(sigma, tip, j_h):
    ours = link_modes(LINK, sigma, tip, n_modes=5, base_inertia=j_h)
    np.testing.assert_allclose(
        ours.omega, fe_extrapolated(sigma, tip, j_h, 5), rtol=1e-6
    )


def test_base_inertia_lowers_frequencies_and_clamp_ignores_it():
    # Rayleigh: added inertia cannot raise a frequency; at sigma = inf phi'(0) = 0
    bare = link_modes(LINK, 150.0, TIP, n_modes=6).omega
    hub = link_modes(LINK, 150.0, TIP, n_modes=6, base_inertia=3.8e-3).omega
    assert np.all(hub < bare)
    clamp = link_modes(LINK, math.inf, TIP, n_modes=6).omega
    clamp_h = link_modes(LINK, math.inf, TIP, n_modes=6, base_inertia=3.8e-3).omega
    assert np.array_equal(clamp, clamp_h)


@pytest.mark.parametrize("sigma", [0.0, 150.0, 3000.0])
@pytest.mark.parametrize("j_h", [3.8e-3, 0.05])
def test_count_matches_fe_with_base_inertia(sigma, j_h):
    # the extended Wittrick-Williams count = FE eigenvalues below each trial, at
    # trials midway between and just beside consecutive FE roots
    fe = fe_extrapolated(sigma, TIP, j_h, 10)
    scale = math.sqrt(LINK.flexural_rigidity / LINK.linear_density) / LINK.length**2
    beta_l = np.sqrt(fe / scale)  # w = (Omega / l)^2 sqrt(EI / rho)
    s, mu, j, c = dimensionless_groups(LINK, sigma, TIP)
    jh = j_h / (LINK.linear_density * LINK.length**3)
    edges = np.r_[0.5 * beta_l[0], beta_l]
    for k in range(10):
        for trial in (
            0.5 * (edges[k] + edges[k + 1]),
            beta_l[k] * (1 - 1e-5),
            beta_l[k] * (1 + 1e-5),
        ):
            expected = int(np.sum(beta_l < trial))
            assert count_roots_below(trial, s, mu, j, c, jh=jh) == expected


@pytest.mark.parametrize("sigma", [1e-6, 0.0, 150.0, 3000.0])
@pytest.mark.parametrize("j_h", [3.8e-3, 0.05])
def test_orthogonality_with_base_inertia(sigma, j_h):
    # (16) with + J_h phi_j'(0) phi_k'(0) and (17) unchanged, to 1e-12, 20 modes
    m = link_modes(LINK, sigma, TIP, n_modes=20, base_inertia=j_h)
    np.testing.assert_allclose(m.mass_gram() / m.scale, np.eye(20), atol=1e-12)
    k = m.stiffness_gram() / (m.scale * m.omega.max() ** 2)
    np.testing.assert_allclose(k, np.diag(m.omega**2 / m.omega.max() ** 2), atol=1e-12)
    # the null vector satisfies the base condition itself:
    # EI phi''(0) = (sigma - w^2 J_h) phi'(0)
    d1, d2 = m.shape([0.0], 1)[:, 0], m.shape([0.0], 2)[:, 0]
    lhs = LINK.flexural_rigidity * d2
    rhs = (sigma - m.omega**2 * j_h) * d1
    ref = LINK.flexural_rigidity * np.abs(m.shape([0.0, LINK.length], 2)).max(axis=1)
    np.testing.assert_allclose((lhs - rhs) / ref, 0.0, atol=1e-10)


def test_boundary_matrix_is_singular_at_hub_roots():
    s, mu, j, c = dimensionless_groups(LINK, 150.0, TIP)
    jh = 3.8e-3 / (LINK.linear_density * LINK.length**3)
    roots = solve_frequency_equation(s, mu, j, c, n_modes=6, jh=jh)
    for w in roots:
        sv = np.linalg.svd(boundary_matrix(w, s, mu, j, c, jh=jh), compute_uv=False)
        assert sv[-1] < 1e-12 * sv[0]


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf])
def test_bad_base_inertia_is_refused(bad):
    with pytest.raises(ParameterError, match="jh"):
        solve_frequency_equation(1.0, n_modes=2, jh=bad)
    with pytest.raises(ParameterError, match="base_inertia"):
        link_modes(LINK, 1.0, n_modes=2, base_inertia=bad)
