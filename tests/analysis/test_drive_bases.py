"""The drive bases ("pinned", "shaft", "auto") against the finite-element arm.

References (independent of the assumed modes):

* free and held shafts: the whole-arm FE model :mod:`flexarm.fe.arm` (Hermite
  cubics, the T and V of MODEL.md §4, massless free shafts condensed to hinges),
  16 and 32 elements per link, Richardson-extrapolated;
* servo shafts: the same FE arm with a rotation DOF per shaft (massless here) and the
  PD loop on the joint angle, :func:`flexarm.fe.servo.servo_poles_fe` (the finite
  eigenvalues of the descriptor pencil; 32 elements, converged to ~1e-5 here);
* the one-link held arm: the exact eigenmodes of MODEL.md §2 with ``J_h`` in the
  base condition (the hub basis is exact there, tests/analysis/test_mode_bases.py).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from flexarm.analysis import whole_arm_modes
from flexarm.analysis.linearization import linearize
from flexarm.description import ArmDescription, FlexibleLink, Joint, TipPayload
from flexarm.dynamics import assemble_model
from flexarm.exceptions import ParameterError
from flexarm.fe.arm import arm_frequencies_fe_converged
from flexarm.fe.servo import servo_poles_fe
from flexarm.io.preset_arms import tekweme_two_link
from flexarm.modal.moment_free import PinnedLinkModes, auto_basis
from support.arms import one_link_model

KP, KD = (40.0, 5.0), (4.0, 0.5)  # issue 13's servo loop [N m/rad, N m s/rad]
GAINS = {
    "soft": ((0.4, 0.05), (0.04, 0.005)),
    "mid": (KP, KD),
    "stiff": ((4000.0, 500.0), (40.0, 5.0)),
}


def three_link(sigma: float) -> ArmDescription:
    links = tuple(
        FlexibleLink(length=ln, linear_density=r, flexural_rigidity=e, modes=2)
        for ln, r, e in [(0.5, 0.3, 6.0), (0.4, 0.25, 4.0), (0.3, 0.2, 2.5)]
    )
    joints = (
        Joint(stiffness=sigma, hub_inertia=2e-4),
        Joint(stiffness=sigma, hub_mass=0.2, hub_inertia=3e-4),
        Joint(stiffness=sigma, hub_mass=0.15, hub_inertia=2e-4),
    )
    return ArmDescription(
        links=links,
        joints=joints,
        payload=TipPayload(mass=0.08, inertia=1e-4),
        name="three links",
    )


def soft_couplings() -> ArmDescription:
    arm = tekweme_two_link()
    joints = tuple(
        dataclasses.replace(j, stiffness=s)
        for j, s in zip(arm.joints, (5.0, 2.0), strict=True)
    )
    return dataclasses.replace(arm, joints=joints, name="soft couplings")


ARMS = {
    **{
        f"table1-{s:g}": (lambda s=s: tekweme_two_link(stiffness=s))
        for s in (0.0, 150.0, 300.0, 3000.0, math.inf)
    },
    "three-80": lambda: three_link(80.0),
    "three-inf": lambda: three_link(math.inf),
    "soft": soft_couplings,
    "hinged": lambda: three_link(0.0),
}


def _oscillatory_hz(poles: np.ndarray, count: int = 2) -> np.ndarray:
    """The lowest ``count`` non-zero oscillatory eigenvalues as |lambda|/(2 pi) [Hz].

    Mechanism (zero) eigenvalues come out of the pencils at round-off, |lambda| <
    1e-5 1/s here; every oscillatory eigenvalue of these arms is above 0.5 1/s.
    """
    mag = np.abs(poles)
    keep = (poles.imag > 1e-9 * mag) & (mag > 1e-3)
    return np.sort(mag[keep])[:count] / (2.0 * math.pi)


def _fe_hz(arm: ArmDescription, shafts: str, kp=None, kd=None) -> np.ndarray:
    if shafts == "servo":
        n = arm.n_links
        lam = servo_poles_fe(arm, np.resize(kp, n), np.resize(kd, n))
        return _oscillatory_hz(lam)
    conv = arm_frequencies_fe_converged(
        arm, shafts=shafts, n_elements=(16, 32), n_modes=4
    )
    f = conv.extrapolated / (2.0 * math.pi)
    return f[f > 1e-6][:2]


def _am_hz(arm: ArmDescription, shafts: str, basis: str, kp=None, kd=None):
    model = assemble_model(
        arm.with_modes(2), damping="none", basis=basis, shafts=shafts
    )
    if shafts == "servo":
        n = arm.n_links
        lin = linearize(model, shafts="servo", kp=np.resize(kp, n), kd=np.resize(kd, n))
        assert lin.basis == model.basis
        return _oscillatory_hz(lin.poles()), model
    return whole_arm_modes(model, shafts).elastic_frequencies_hz[:2], model


@pytest.mark.parametrize("shafts", ["free", "held", "servo"])
def test_two_modes_within_one_percent_table1_150(shafts):
    # issue 13: with 2 modes per link the first two non-zero whole-arm frequencies
    # within 1 % of the FE arm, for every drive; MODEL.md's basis is 8.2 % off free
    arm = tekweme_two_link(stiffness=150.0)
    fe = _fe_hz(arm, shafts, *GAINS["mid"])
    f, model = _am_hz(arm, shafts, "auto", *GAINS["mid"])
    assert model.basis == auto_basis(shafts)
    np.testing.assert_allclose(f, fe, rtol=0.01)
    if shafts == "free":
        assert fe[0] == pytest.approx(20.013, abs=5e-4)  # issue 13's FE value
        paper, _ = _am_hz(arm, shafts, "paper")
        assert paper[0] == pytest.approx(21.645, abs=5e-3)  # 8.2 % high
        assert abs(f[0] / fe[0] - 1.0) < 2e-3  # measured 0.11 %


@pytest.mark.slow
@pytest.mark.parametrize("arm_name", list(ARMS))
@pytest.mark.parametrize("drive", ["free", "held", *(f"servo-{g}" for g in GAINS)])
def test_two_modes_within_one_percent_every_arm_and_drive(arm_name, drive):
    # Table 1 arm at sigma 0 .. inf, a three-link arm (coupled and clamped), soft
    # couplings (5, 2 N m/rad) and a hinged three-link arm; servo gains soft to stiff
    arm = ARMS[arm_name]()
    shafts, _, gain = drive.partition("-")
    kp, kd = GAINS[gain] if gain else (None, None)
    fe = _fe_hz(arm, shafts, kp, kd)
    f, _ = _am_hz(arm, shafts, "auto", kp, kd)
    np.testing.assert_allclose(f, fe, rtol=0.01)


@pytest.mark.parametrize("modes", [2, 6])
def test_servo_eigenvalues_of_the_table1_arm_match_the_fe_arm(modes):
    # issue 13: massless shafts, kp = (40, 5), kd = (4, 0.5). The FE arm's only real
    # eigenvalues are -12.7 and -20.9 1/s, beside 0.778 Hz (zeta 0.098) and
    # 3.943 Hz (0.401); MODEL.md's basis adds overdamped ones near -2.1e4 and
    # -2.8e3 1/s (2 modes) that grow with the mode count
    arm = tekweme_two_link(stiffness=150.0)
    fe = servo_poles_fe(arm, KP, KD)
    fe_real = np.sort(fe[np.abs(fe.imag) <= 1e-9 * np.abs(fe)].real)
    np.testing.assert_allclose(fe_real, [-20.9, -12.7], rtol=0.005)
    model = assemble_model(
        arm.with_modes(modes), damping="none", basis="shaft", shafts="servo"
    )
    lin = linearize(model, shafts="servo", kp=KP, kd=KD)
    lam = lin.poles()
    real = np.sort(lam[np.abs(lam.imag) <= 1e-9 * np.abs(lam)].real)
    # no eigenvalue the FE arm does not have: the same real ones, nothing else real
    np.testing.assert_allclose(real, fe_real, rtol=0.01)
    # the first two oscillatory ones within 1 % (frequency and damping ratio)
    osc_fe = fe[fe.imag > 0][np.argsort(np.abs(fe[fe.imag > 0]))][:2]
    osc = lam[lam.imag > 0][np.argsort(np.abs(lam[lam.imag > 0]))][:2]
    np.testing.assert_allclose(osc, osc_fe, rtol=0.01)
    np.testing.assert_allclose(lin.frequencies_hz[:2], [0.778, 3.943], atol=1.5e-3)
    # every eigenvalue is near one of the FE arm (an assumed-modes eigenvalue lies
    # above its FE counterpart; 2 modes: the highest retained ones up to ~35 %)
    for p in lam:
        assert np.min(np.abs(fe - p) / np.abs(fe)) < 0.35
    # MODEL.md's basis on the same arm has the spurious overdamped pair
    paper = linearize(
        assemble_model(arm.with_modes(modes), damping="none"),
        shafts="servo",
        kp=KP,
        kd=KD,
    ).poles()
    assert np.sum(np.abs(paper.imag) <= 1e-9 * np.abs(paper)) == 4
    assert paper.real.min() < -2e3


def _one_link(sigma: float, modes: int, basis: str, shafts: str = "held"):
    """:func:`support.arms.one_link_model`, built for held shafts by default."""
    return one_link_model(sigma, modes, basis, shafts)


def test_massless_servo_state_and_outputs():
    # the massless shafts' angles are first-order states; the outputs follow the
    # physical state (tip_y, theta_i), checked against the held/free-independent
    # definition: a static theta_ref step gives theta = theta_ref (kp only, at rest)
    arm = tekweme_two_link(stiffness=150.0)
    model = assemble_model(arm, damping="none", basis="shaft", shafts="servo")
    lin = linearize(model, shafts="servo", kp=KP, kd=KD)
    assert lin.A.shape == (2 * model.n_q - 2, 2 * model.n_q - 2)
    assert lin.states[-2:] == ("theta_1", "theta_2")
    assert np.all(lin.poles().real < 0.0)
    # static gain: x_ss = -A^-1 B u; a step of theta_ref_1 of 1 rad gives theta_1
    # = 1 and theta_2 = 0 (no spring is loaded at rest in the horizontal plane)
    x = -np.linalg.solve(lin.A, lin.B[:, 0])
    y = lin.C @ x + lin.D[:, 0]
    theta = dict(zip(lin.outputs, y, strict=True))
    assert theta["theta_1"] == pytest.approx(1.0, abs=1e-9)
    assert theta["theta_2"] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("sigma", [40.0, 150.0])
def test_one_link_held_shaft_basis_holds_the_exact_modes(sigma):
    # the shaft basis spans the exact held eigenmodes (the hub modes) and the
    # relative rotation: by Rayleigh-Ritz its lowest m frequencies are the exact ones
    exact = _one_link(sigma, 3, "hub").modes[0].frequencies_hz
    held = whole_arm_modes(_one_link(sigma, 3, "shaft"), "held").frequencies_hz
    np.testing.assert_allclose(held[:3], exact, rtol=1e-9)
    assert held.size == 4  # m + 1 coordinates: the rotation against the shaft


def test_ritz_coordinates_keep_k_diagonal():
    # the model's coordinates are mass-orthonormal with K diagonal: the quadrature
    # of the shapes (int EI phi'' phi'' + sigma phi'(0) phi'(0), and (16)) agrees
    for basis, shafts in (("pinned", "held"), ("shaft", "servo"), ("pinned", "free")):
        model = assemble_model(
            tekweme_two_link(stiffness=150.0), basis=basis, shafts=shafts
        )
        assert model.basis == basis
        assert model.basis_shafts == shafts
        for lm in model.modes:
            assert isinstance(lm, PinnedLinkModes)
            np.testing.assert_allclose(
                lm.mass_gram(), lm.scale * np.eye(lm.n_modes), atol=1e-10 * lm.scale
            )
            k = lm.modal_stiffness
            np.testing.assert_allclose(
                lm.stiffness_gram(), k, rtol=1e-8, atol=1e-8 * np.abs(k).max()
            )
        np.testing.assert_array_equal(
            model.stiffness_matrix, np.diag(np.diag(model.stiffness_matrix))
        )
        if shafts == "free":  # massless free shafts: y'(0) = 0, no extra coordinate
            assert model.n_q == 6
            for lm in model.modes:
                np.testing.assert_allclose(lm.base_slope, 0.0, atol=1e-12)
        else:
            assert model.n_q == 8


def test_basis_and_drive_are_checked():
    arm = tekweme_two_link(stiffness=150.0)
    paper = assemble_model(arm)
    assert (paper.basis, paper.basis_shafts) == ("paper", None)
    with pytest.raises(ParameterError, match="shafts"):
        assemble_model(arm, basis="auto")
    with pytest.raises(ParameterError, match="basis"):
        assemble_model(arm, basis="moment-free")
    held = assemble_model(arm, basis="pinned", shafts="held")
    with pytest.raises(ParameterError, match="built for shafts='held'"):
        whole_arm_modes(held, "free")
    free = assemble_model(arm, basis="pinned", shafts="free")
    with pytest.raises(ParameterError, match="built for shafts='free'"):
        linearize(free, shafts="servo", kp=KP, kd=KD)
    # given modes carry their basis
    again = assemble_model(arm, held.modes)
    assert (again.basis, again.basis_shafts) == ("pinned", "held")
    assert [auto_basis(s) for s in ("held", "free", "servo")] == [
        "hub",
        "pinned",
        "shaft",
    ]


@pytest.mark.slow
def test_free_release_of_the_paper_scenario_within_one_percent():
    # issue 13: the paper's release (link 1 bent to y_1(l_1) = 0.01 m, shafts free)
    # against the FE modal superposition of the same release (32 elements), 2 modes
    # per link: the consistent kinematics in the free drive's basis (pinned) within
    # 1 %; MODEL.md's basis is off by 6-8 % whatever the kinematics
    from flexarm.study.validation.responses import (
        compare_with_reference,
        fe_reference,
    )

    arm = tekweme_two_link(stiffness=150.0)
    ref = fe_reference(arm, shafts="free", duration=2.0)
    run = compare_with_reference(ref, arm, 2, kinematics="consistent", basis="auto")
    assert run.basis == "pinned"
    assert abs(run.frequency_error) < 0.01  # measured +0.07 %
    assert abs(run.amplitude_error) < 0.01  # measured -0.01 %
    # small-slope kinematics in the same basis: -1.0 %
    slope = compare_with_reference(ref, arm, 2, kinematics="small-slope", basis="auto")
    assert abs(slope.frequency_error) > abs(run.frequency_error)


@pytest.mark.parametrize(
    ("basis", "shafts", "rotor"),
    [("pinned", "free", 3e-4), ("shaft", "held", 0.0), ("pinned", "free", 0.0)],
)
def test_energy_is_conserved_in_the_drive_bases(basis, shafts, rotor):
    # MODEL.md §4: with u = 0 and no damping T + V is constant; the nonlinear run
    # (small-slope kernels, the rigid rotation x as one more shape) from the
    # paper's initial state, checked on the model's own energy (18), (19)
    from flexarm.simulation import simulate
    from flexarm.simulation.scenarios import paper_initial_state

    arm = tekweme_two_link(stiffness=150.0)
    joints = tuple(dataclasses.replace(j, rotor_inertia=rotor) for j in arm.joints)
    arm = dataclasses.replace(arm, joints=joints)
    model = assemble_model(arm, damping="none", basis=basis, shafts=shafts)
    q0, qd0 = paper_initial_state(model)
    sol = simulate(model, 0.2, q0=q0, qd0=qd0, shafts=shafts, rtol=1e-10, atol=1e-12)
    e = sol.energy
    assert e[0] > 0.0
    assert np.ptp(e) < 1e-6 * e[0]
