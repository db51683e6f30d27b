"""The modal integrator and the lean kernel against tight references (issue 11)."""

from __future__ import annotations

import numpy as np
import pytest

from flexarm.dynamics import _entry, assemble_model
from flexarm.exceptions import ParameterError
from flexarm.io.preset_arms import tekweme_two_link
from flexarm.simulation import choose_method, paper_initial_state, simulate
from flexarm.simulation.method import arm_integrator
from flexarm.simulation.modal import modal_basis


@pytest.fixture(scope="module")
def undamped():
    # Table 1 arm (MODEL.md §5), sigma = 300 N m/rad, no damping
    return assemble_model(tekweme_two_link(stiffness=300.0), damping="none")


@pytest.fixture(scope="module")
def held_reference(undamped):
    # the independent reference: DOP853 (Hairer's tableau, SciPy's step control)
    # on the plain equations at rtol 1e-12
    q0, qd0 = paper_initial_state(undamped)
    kw = {"q0": q0, "qd0": qd0, "shafts": "held", "sample_rate": 50.0}
    ref = simulate(undamped, 2.0, rtol=1e-12, atol=1e-14, method="dop853", **kw)
    return kw, ref


def test_modal_beats_dop853_against_a_tight_reference(undamped, held_reference):
    # issue 11, goal 1: at the default tolerances the error against a rtol-1e-12
    # reference is no worse than DOP853's, with fewer model evaluations
    kw, ref = held_reference
    modal = simulate(undamped, 2.0, method="modal", **kw)
    dop = simulate(undamped, 2.0, method="dop853", **kw)
    assert modal.method == "modal-numba"
    err_modal = np.max(np.abs(modal.q - ref.q))
    err_dop = np.max(np.abs(dop.q - ref.q))
    assert err_modal <= err_dop
    assert err_modal < 1e-10  # rtol 1e-8 on a 0.01 m motion
    assert np.max(np.abs(modal.qd - ref.qd)) <= np.max(np.abs(dop.qd - ref.qd))
    assert modal.nfev < dop.nfev
    # the held shafts stay exactly at their angles
    np.testing.assert_array_equal(modal.q[:2], 0.0)
    # the first sample is the initial state itself
    np.testing.assert_array_equal(modal.q[:, 0], kw["q0"])
    np.testing.assert_array_equal(modal.qd[:, 0], kw["qd0"])


def test_modal_conserves_energy(undamped):
    # MODEL.md §4: u = 0, D = 0 -> T + V constant (held shafts do no work)
    q0, qd0 = paper_initial_state(undamped)
    sol = simulate(
        undamped, 2.0, q0=q0, qd0=qd0, shafts="held", rtol=1e-11, atol=1e-13,
        sample_rate=200.0, method="modal",
    )  # fmt: skip
    e = sol.energy
    # V0 = 1/2 q0^T K q0 (released static deflection, no kinetic energy)
    v0 = 0.5 * q0 @ undamped.stiffness_matrix @ q0
    assert e[0] == pytest.approx(v0, rel=1e-12)
    assert np.max(np.abs(e - e[0])) < 1e-9 * e[0]
    assert sol.kinetic_energy.max() > 0.3 * e[0]  # energy really moves


def test_modal_with_free_shafts_and_a_torque_matches_dop853():
    # a mode of zero frequency (free shafts) is left unsplit; a constant torque on
    # joint 1 (in psi) -- the same trajectory as the tight DOP853 reference
    arm = assemble_model(tekweme_two_link(stiffness=300.0), damping="modal:0.001")
    q0, qd0 = paper_initial_state(arm)
    kw = {"q0": q0, "qd0": qd0, "torque": "constant:0.02,0", "sample_rate": 20.0}
    ref = simulate(arm, 0.5, rtol=1e-12, atol=1e-14, method="dop853", **kw)
    sol = simulate(arm, 0.5, rtol=1e-9, atol=1e-11, method="modal", **kw)
    assert np.max(np.abs(sol.q - ref.q)) < 1e-7
    assert np.max(np.abs(sol.q[0])) > 1e-3  # the arm turned


def test_modal_basis_has_the_linearised_held_frequencies(undamped):
    # independent: eigenvalues of M0^-1 K0 on the free (modal) coordinates by
    # numpy's general eigensolver; and the exact map to and from the modal variables
    q0 = paper_initial_state(undamped)[0]
    free = undamped.free_mask((True, True))
    basis = modal_basis(undamped.kernel_params, free, q0, 2)
    idx = np.flatnonzero(free)
    M0 = undamped.mass_matrix(np.zeros(undamped.n_q))[np.ix_(idx, idx)]
    K0 = undamped.stiffness_matrix[np.ix_(idx, idx)]
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(M0, K0)).real)
    np.testing.assert_allclose(basis.omega**2, w2, rtol=1e-10)
    # held Table 1 arm, sigma = 300: highest whole-arm mode about 56.7 Hz (issue 11)
    assert basis.omega[-1] / (2 * np.pi) == pytest.approx(56.7, abs=0.1)
    np.testing.assert_allclose(np.max(np.abs(basis.phi), axis=0), 1.0)
    y = np.r_[q0, np.r_[0.0, 0.0, 0.3, -0.2, 0.1, 0.05]]
    for t in (0.0, 0.37, 9.9):
        back = basis.to_state(t, basis.to_modal(t, y))[0]
        np.testing.assert_allclose(back, y, atol=1e-15 * 1e3)


@pytest.mark.parametrize("held", [(False, False), (True, True), (True, False)])
def test_lean_kernel_equals_forward_dynamics(undamped, held):
    # forward_dynamics_into: the same equations as forward_dynamics (Cholesky of
    # the free block with index arrays), and as numpy's solve of M_ff qdd_f = f_f
    rng = np.random.default_rng(7)
    N = undamped.n_q
    free = undamped.free_mask(held)
    p = undamped.kernel_params
    for _ in range(5):
        q = rng.normal(scale=0.05, size=N)
        qd = rng.normal(scale=0.5, size=N)
        u = rng.normal(size=2)
        a = _entry.forward_dynamics(q, qd, u, free, p)
        out = np.empty(N)
        _entry.forward_dynamics_into(q, qd, u, free, p, out)
        np.testing.assert_allclose(out, a, rtol=1e-12, atol=1e-12 * np.abs(a).max())
        M, h, g = _entry.model_terms(q, qd, p)
        f = np.r_[u, np.zeros(N - 2)] - h - g - p.stiffness_diag * q
        f -= p.damping_diag * qd
        idx = np.flatnonzero(free)
        x = np.linalg.solve(M[np.ix_(idx, idx)], f[idx])
        np.testing.assert_allclose(out[idx], x, rtol=1e-10, atol=1e-10)
        assert np.all(out[~free] == 0.0)


def test_auto_takes_modal_only_for_held_lightly_damped_arms(undamped):
    q0 = paper_initial_state(undamped)[0]
    held = undamped.free_mask((True, True))
    assert choose_method(undamped, held, q0, 10.0, 1e-8) == "modal"
    # free massless shafts: two modes of zero frequency, the arm swings as a
    # mechanism far from its linearisation -> DOP853
    assert choose_method(undamped, undamped.free_mask(), q0, 10.0, 1e-8) == "dop853"
    damped = assemble_model(tekweme_two_link(stiffness=300.0), damping="modal:0.05")
    assert choose_method(damped, held, q0, 0.1, 1e-8) == "dop853"
    sol = simulate(undamped, 0.05, q0=q0, shafts="held")
    assert sol.method == "modal-numba"
    # with a reference for the held shafts the driven equations run: DOP853
    ref = simulate(undamped, 0.05, q0=q0, shafts="held", theta_ref=[0.0, 0.0])
    assert ref.method == "dop853-numba"
    np.testing.assert_allclose(ref.q, sol.q, atol=1e-9)


def test_modal_refuses_driven_runs():
    with pytest.raises(ParameterError, match="modal"):
        arm_integrator("modal", driven=True)


@pytest.fixture(scope="module")
def paper_damped():
    # Table 1 arm, sigma = 300, the paper's damping D_jj = 0.1 sqrt(K_jj) (MODEL.md §4)
    return assemble_model(tekweme_two_link(stiffness=300.0), damping="paper")


def test_damped_flow_has_the_eigenvalues_of_the_linearisation(paper_damped):
    # independent: numpy's eigenvalues of [[0, I], [-M0^-1 K0, -M0^-1 D0]] on the
    # free coordinates of the held arm; the flow's blocks carry exactly those, and
    # what is left to the integrator (psi) has no linear part: at amplitude eps it
    # is O(eps^2), not O(eps)
    arm = paper_damped
    q0 = paper_initial_state(arm)[0]
    free = arm.free_mask((True, True))
    p = arm.kernel_params
    basis = modal_basis(p, free, q0, 2)
    assert basis.damped
    idx = np.flatnonzero(free)
    M0 = arm.mass_matrix(basis.q_ref)[np.ix_(idx, idx)]
    nf = idx.size
    A = np.zeros((2 * nf, 2 * nf))
    A[:nf, nf:] = np.eye(nf)
    A[nf:, :nf] = -np.linalg.solve(M0, np.diag(p.stiffness_diag[idx]))
    A[nf:, nf:] = -np.linalg.solve(M0, np.diag(p.damping_diag[idx]))
    lam = np.linalg.eigvals(A)
    ours = []
    for kind, sig, s2 in zip(basis.kind, basis.sig, basis.s2, strict=True):
        if kind == 1:  # two real eigenvalues
            ours += [sig, s2]
        else:  # sig +- i sqrt(s2)
            ours += [sig + 1j * np.sqrt(s2), sig - 1j * np.sqrt(s2)]
    key = lambda z: (round(z.real, 6), round(z.imag, 6))  # noqa: E731
    np.testing.assert_allclose(
        sorted(ours, key=key), sorted(lam, key=key), rtol=1e-9, atol=1e-9
    )
    from flexarm.simulation._arm_rhs import run_data
    from flexarm.simulation.modal import _compiled, modal_data

    rhs = _compiled()[0]
    zero = run_data(p, free, np.zeros(1), np.zeros((1, 2)), np.zeros((1, 2)))
    data = modal_data(zero, basis, 0.0)
    for eps in (1e-4, 1e-6):
        worst = 0.0
        for k in range(2 * nf):
            v = np.zeros(2 * nf)
            v[k] = eps
            out = np.zeros(2 * nf)
            rhs(0.0, v, 0, data, out)
            worst = max(worst, np.abs(out).max())
        # the linear terms alone would be ~ |lambda| eps ~ 4e2 eps
        assert worst < 1e3 * eps**2


def test_modal_with_damping_against_a_tight_reference(paper_damped):
    # issue 11, goals 2 and 4: the held, damped paper scenario at rtol 1e-9 against
    # DOP853 on the plain equations at rtol 1e-12 (Radau at 1e-12 agrees with it
    # to 1e-14): as accurate as Radau at a fraction of its evaluations, and far
    # more accurate than DOP853 at the same tolerances
    arm = paper_damped
    q0, qd0 = paper_initial_state(arm)
    kw = {"q0": q0, "qd0": qd0, "shafts": "held", "sample_rate": 50.0}
    ref = simulate(arm, 1.0, rtol=1e-12, atol=1e-14, method="dop853", **kw)
    tol = {"rtol": 1e-9, "atol": 1e-11}
    modal = simulate(arm, 1.0, method="modal", **tol, **kw)
    rad = simulate(arm, 1.0, method="radau", **tol, **kw)
    dop = simulate(arm, 1.0, method="dop853", **tol, **kw)
    assert modal.method == "modal-numba"
    err_modal = np.max(np.abs(modal.q - ref.q))
    assert err_modal < 1e-11  # rtol 1e-9 on a 0.03 m motion
    assert err_modal < 0.1 * np.max(np.abs(dop.q - ref.q))
    assert np.max(np.abs(modal.qd - ref.qd)) < 1e-9
    assert modal.nfev < 0.5 * rad.nfev
    np.testing.assert_array_equal(modal.q[:2], 0.0)
    np.testing.assert_array_equal(modal.q[:, 0], q0)


def test_auto_takes_modal_for_held_damped_arms_at_tight_tolerances(paper_damped):
    # choose_method: where Radau would run, rtol <= 1e-9 and the damped flow exists
    q0 = paper_initial_state(paper_damped)[0]
    held = paper_damped.free_mask((True, True))
    assert choose_method(paper_damped, held, q0, 10.0, 1e-9) == "modal"
    assert choose_method(paper_damped, held, q0, 10.0, 1e-8) == "radau"
    # free shafts: modes of zero frequency, no modal integrator
    free = paper_damped.free_mask()
    assert choose_method(paper_damped, free, q0, 10.0, 1e-9) == "radau"
    # servo gains: the driven equations, Radau as before
    kp, kd = np.array([50.0, 20.0]), np.array([2.0, 1.0])
    assert choose_method(paper_damped, free, q0, 10.0, 1e-9, kp, kd) == "radau"


def test_auto_hands_its_basis_to_the_run_unchanged(paper_damped):
    # method="auto" builds the damped modal basis to decide (rtol <= 1e-9, the
    # paper's scenario over 2 s as in the work-precision diagram) and the
    # run reuses it: the same basis as the run builds itself, and a run given it
    # equals the run without it bit for bit
    from flexarm.simulation.method import _choose_with_basis

    arm = paper_damped
    q0, qd0 = paper_initial_state(arm)
    held = arm.free_mask((True, True))
    kind, basis = _choose_with_basis(arm, held, q0, 2.0, 1e-9)
    assert kind == "modal"
    assert basis is not None
    assert basis.damped
    own = modal_basis(arm.kernel_params, held, q0, 2)
    for name in ("q_ref", "idx", "phi", "phi_inv", "omega", "W", "W_inv", "sig", "s2"):
        np.testing.assert_array_equal(getattr(basis, name), getattr(own, name))
    assert _choose_with_basis(arm, held, q0, 2.0, 1e-8) == ("radau", None)
    kw = {"q0": q0, "qd0": qd0, "shafts": "held", "sample_rate": 50.0}
    tol = {"rtol": 1e-9, "atol": 1e-11}
    auto = simulate(arm, 2.0, method="auto", **tol, **kw)
    modal = simulate(arm, 2.0, method="modal", **tol, **kw)
    assert auto.method == modal.method == "modal-numba"
    assert auto.nfev == modal.nfev
    for name in ("t", "q", "qd", "u", "hold_torque"):
        np.testing.assert_array_equal(getattr(auto, name), getattr(modal, name))


def test_choice_reads_the_free_block_of_the_mass_matrix(paper_damped):
    # energy_mass_matrix(rows=...) is that block of the whole matrix, entry for
    # entry, and both agree with ArmModel.mass_matrix
    from flexarm.simulation._arm_rhs import energy_mass_matrix

    q0 = paper_initial_state(paper_damped)[0]
    p = paper_damped.kernel_params
    whole = energy_mass_matrix(q0, p)
    for rows in (np.arange(6), np.array([2, 3, 4, 5]), np.array([0, 3, 5])):
        block = energy_mass_matrix(q0, p, rows=rows)
        np.testing.assert_array_equal(block, whole[np.ix_(rows, rows)])
    np.testing.assert_allclose(
        whole, paper_damped.mass_matrix(q0), rtol=1e-14, atol=1e-15
    )
    np.testing.assert_array_equal(p.stiffness_diag, np.diag(p.stiffness_matrix))
    np.testing.assert_array_equal(p.damping_diag, np.diag(p.damping_matrix))
