"""The one assembler of every kinematics against a reference built from the energies.

The reference does not use the kernels: ``M`` is the Hessian in ``qd`` of the kinetic
energy by quadrature of the point velocities (:func:`flexarm.dynamics.energy.
kinetic_energy`, exact polarisation of a quadratic form), ``h`` the Christoffel form
of its five-point finite-difference derivatives, ``g`` the central difference of the
gravity potential (:func:`flexarm.dynamics.energy.potential_energy` minus
``1/2 q^T K q``), ``qdd`` the NumPy solve of MODEL.md §4 with these terms. Arms of
1, 2 and 3 links, 1 to 4 modes, the hub basis, all four kinematics.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm.description import ArmDescription
from flexarm.dynamics import _entry, _kernels, assemble_model, energy
from flexarm.dynamics.assemble import _pack
from flexarm.dynamics.kinematics import KINEMATICS
from flexarm.io.preset_arms import tekweme_two_link
from support.arms import chain_arm
from support.dynamics import mass_derivatives, max_relative_error, random_state


class _EnergyModel:
    """``M(q)`` from the kinetic energy alone (the reference of this module)."""

    def __init__(self, model):
        self.model = model
        self.n_q = model.n_q

    def kinetic(self, q, qd):
        m = self.model
        return energy.kinetic_energy(q, qd, m.modes, m.arm, kinematics=m.kinematics)

    def mass_matrix(self, q):
        N = self.n_q
        e = np.eye(N)
        t = [self.kinetic(q, e[a]) for a in range(N)]
        M = np.diag(2.0 * np.array(t))
        for a in range(N):
            for b in range(a + 1, N):
                # T(e_a + e_b) = T(e_a) + T(e_b) + M_ab
                M[a, b] = M[b, a] = self.kinetic(q, e[a] + e[b]) - t[a] - t[b]
        return M

    def gravity(self, q, eps=1e-6):
        m = self.model
        zero_k = np.zeros((self.n_q, self.n_q))

        def v(x):
            return energy.potential_energy(
                x, m.modes, m.arm, zero_k, kinematics=m.kinematics
            )

        out = np.zeros(self.n_q)
        for k in range(self.n_q):
            d = np.zeros(self.n_q)
            d[k] = eps
            out[k] = (v(q + d) - v(q - d)) / (2 * eps)
        return out


def _arms():
    paper = tekweme_two_link(stiffness=150.0, modes=2)
    hinge = tekweme_two_link(stiffness=0.0, modes=4)
    one = ArmDescription(
        links=hinge.links[:1], joints=hinge.joints[:1], payload=hinge.payload,
        gravity=9.81,
    )  # fmt: skip
    two = tekweme_two_link(stiffness=80.0, modes=1)
    three = ArmDescription(
        links=(*two.links, two.links[1]),
        joints=(*two.joints, two.joints[1]),
        payload=two.payload,
        gravity=9.81,
    ).with_link(2, modes=3)
    return {
        "1 link x 4 modes, hinge, gravity": (one, "paper"),
        "2 x 2, hub basis": (paper, "hub"),
        "2 x 3": (tekweme_two_link(stiffness=300.0, modes=3), "paper"),
        "3 links, modes (1, 1, 3), gravity": (three, "paper"),
    }


ARMS = _arms()
#: The reference's quadrature costs 20-30 s a case with foreshortening on the larger
#: arms (its point velocities are Python loops): those run with the slow tests; the
#: fast suite keeps every kinematics on the smaller arms and every arm on the others.
_SLOW = {"2 x 3", "3 links, modes (1, 1, 3), gravity"}
_HEAVY = {"consistent", "foreshortening"}
CASES = [
    pytest.param(
        name,
        kin,
        id=f"{name}-{kin}",
        marks=[pytest.mark.slow] if name in _SLOW and kin in _HEAVY else [],
    )
    for name in sorted(ARMS)
    for kin in sorted(KINEMATICS)
]


@pytest.mark.parametrize(("arm_name", "kin"), CASES)
def test_terms_match_the_energy_reference(arm_name, kin):
    arm, basis = ARMS[arm_name]
    model = assemble_model(arm, kinematics=kin, basis=basis, damping="paper")
    ref = _EnergyModel(model)
    q, qd = random_state(7, model.n_q, model.n_links, 0.03)
    M, h, g = _entry.model_terms(q, qd, model.kernel_params)
    M_ref = ref.mass_matrix(q)
    assert max_relative_error(M, M_ref) < 1e-11
    np.testing.assert_array_equal(M, M.T)
    dM = mass_derivatives(ref, q)  # dM[c, a, b] = dM_ab / dq_c
    h_ref = np.einsum("cab,b,c->a", dM, qd, qd) - 0.5 * np.einsum(
        "abc,b,c->a", dM, qd, qd
    )
    assert max_relative_error(h, h_ref) < 1e-7
    if arm.gravity:
        assert max_relative_error(g, ref.gravity(q)) < 1e-7
    else:
        np.testing.assert_array_equal(g, 0.0)
    # forward dynamics, free and held, against the NumPy solve of MODEL.md §4
    u = np.linspace(0.3, -0.2, model.n_links)
    K, D = model.stiffness_matrix, model.damping_matrix
    rhs = model.input_matrix @ u - h_ref - D @ qd - K @ q - (g if arm.gravity else 0)
    for held in (None, (True,) * model.n_links):
        free = model.free_mask(held)
        want = np.zeros(model.n_q)
        want[free] = np.linalg.solve(M_ref[np.ix_(free, free)], rhs[free])
        got = _entry.forward_dynamics(q, qd, u, free, model.kernel_params)
        assert max_relative_error(got, want) < 1e-6
        out = np.empty(model.n_q)
        _entry.forward_dynamics_into(q, qd, u, free, model.kernel_params, out)
        np.testing.assert_array_equal(out, got)


def test_one_params_type_and_one_set_of_entry_points():
    # the kinematics is data: the flags of one parameter type, read by one assembler
    arm = tekweme_two_link(stiffness=150.0, modes=2)
    models = {k: assemble_model(arm, kinematics=k) for k in KINEMATICS}
    for kin, model in models.items():
        p = model.kernel_params
        assert type(p) is _kernels.KernelParams
        assert (p.rotation, p.foreshortening) == (
            kin in ("rotation", "consistent"),
            kin in ("foreshortening", "consistent"),
        )
        assert model.kernels is _entry
    before = len(_entry.mass_matrix.signatures)
    for model in models.values():
        model.mass_matrix(np.zeros(model.n_q))
    # one compiled variant serves every kinematics
    assert len(_entry.mass_matrix.signatures) - before <= 1


def test_general_stiffness_and_damping_matrices_enter_the_right_side():
    # K and D need not be diagonal (a stiffness coupling of the shaft and the link's
    # base slope, issue 13): the right side is Q u - h - D qd - K q - g, checked
    # against the NumPy products with the full matrices
    arm = tekweme_two_link(stiffness=150.0, modes=2)
    model = assemble_model(arm)
    N = model.n_q
    rng = np.random.default_rng(5)
    K = model.stiffness_matrix.copy()
    K[0, 2] = K[2, 0] = 3.0
    K[1, 4] = K[4, 1] = -2.0
    D = model.damping_matrix + 0.01 * np.eye(N)
    D[2, 3] = 0.05
    p = _pack(arm, model.modes, K, D)
    np.testing.assert_array_equal(p.stiffness_matrix, K)
    np.testing.assert_array_equal(p.damping_matrix, D)
    q, qd = random_state(3, N, 2)
    u = rng.normal(size=2)
    M, h, g = _entry.model_terms(q, qd, p)
    rhs = model.input_matrix @ u - h - D @ qd - K @ q - g
    got = _entry.forward_dynamics(q, qd, u, np.ones(N, bool), p)
    assert max_relative_error(got, np.linalg.solve(M, rhs)) < 1e-12


def test_not_positive_definite_gives_nan():
    # a negative payload inertia large enough to make M indefinite
    arm = tekweme_two_link(stiffness=150.0, modes=2)
    model = assemble_model(arm)
    p = model.kernel_params
    real = p.real.copy()
    real[_kernels._PAYLOAD_INERTIA] = -1e3  # [kg m^2]
    bad = _kernels.KernelParams(p.ints, real)
    N = model.n_q
    zero, free = np.zeros(N), np.ones(N, bool)
    assert np.all(np.isnan(_entry.forward_dynamics(zero, zero, np.zeros(2), free, bad)))
    assert not math.isnan(model.forward_dynamics(zero, zero)[0])


@pytest.mark.parametrize("kin", sorted(KINEMATICS))
def test_partial_masks_match_the_solve_of_the_whole_mass_matrix(kin):
    # the lean kernel assembles only the free columns (held shafts skipped); second
    # method: the whole M, h, g of model_terms and NumPy's LAPACK solve of the free
    # block, for one shaft held, a held modal coordinate, and both (MODEL.md §4, §7)
    arm, basis = ARMS["3 links, modes (1, 1, 3), gravity"]
    model = assemble_model(arm, kinematics=kin, basis=basis, damping="paper")
    p, N, n = model.kernel_params, model.n_q, model.n_links
    q, qd = random_state(5, N, n)
    u = np.array([0.3, -0.2, 0.1])  # [N m]
    M, h, g = _entry.model_terms(q, qd, p)
    rhs = _kernels._applied_forces(q, qd, u, h, g, p)
    for held in ((False, True, False), (True, False, True)):
        for modal in (None, n + 1):
            free = model.free_mask(held)
            if modal is not None:
                free[modal] = False
            want = np.zeros(N)
            want[free] = np.linalg.solve(M[np.ix_(free, free)], rhs[free])
            got = _entry.forward_dynamics(q, qd, u, free, p)
            assert max_relative_error(got, want) < 1e-12
            out = np.empty(N)
            _entry.forward_dynamics_into(q, qd, u, free, p, out)
            np.testing.assert_array_equal(out, got)


@pytest.mark.parametrize(("n_links", "modes"), [(5, 5), (19, 8)])
def test_leading_held_shafts_and_large_arms_match_the_whole_solve(n_links, modes):
    # the lean kernel factorises the free coordinates where they lie when they are a
    # tail of q (the first shafts held: the joint angles come first), and takes its
    # work table from the heap beyond _kernels.STACK_TABLE entries (19 x 8: N = 171);
    # second method: the whole M, h, g of model_terms and the equations of MODEL.md
    # §4, §7 on the free block: a backward-stable solve leaves a residual of rounding
    # size whatever cond(M_ff) (up to 3e10 here), and qdd = 0 on held coordinates
    model = assemble_model(chain_arm(n_links, modes, gravity=9.81), damping="paper")
    p, N, n = model.kernel_params, model.n_q, model.n_links
    assert ((N + _kernels.ROWS) * N > _kernels.STACK_TABLE) == (n_links == 19)
    q, qd = random_state(7, N, n)
    u = np.linspace(0.3, -0.2, n)  # [N m]
    M, h, g = _entry.model_terms(q, qd, p)
    rhs = _kernels._applied_forces(q, qd, u, h, g, p)
    for k in (0, 1, n - 1, n):  # the first k shafts held
        free = model.free_mask((True,) * k + (False,) * (n - k))
        got = _entry.forward_dynamics(q, qd, u, free, p)
        Mf, xf = M[np.ix_(free, free)], got[free]
        residual = np.abs(Mf @ xf - rhs[free]).max()
        assert residual < 1e-14 * np.abs(Mf).max() * np.abs(xf).max()  # seen: 4e-17
        np.testing.assert_array_equal(got[~free], 0.0)
        out = np.empty(N)
        _entry.forward_dynamics_into(q, qd, u, free, p, out)
        np.testing.assert_array_equal(out, got)
