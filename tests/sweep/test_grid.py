"""The sweep: each point's arm, modes and models built once, equal to direct calls."""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexarm.sweep.grid as grid
from flexarm.dynamics.assemble import assemble_model
from flexarm.exceptions import ParameterError
from flexarm.io.preset_arms import tekweme_two_link
from flexarm.modal.analysis import modal_analysis
from flexarm.sweep import Sweep, stiffness_sweep

SIGMA = (150.0, 3000.0, math.inf)


@pytest.fixture
def arm():
    return tekweme_two_link()


@pytest.fixture
def calls(monkeypatch):
    """Count the modal analyses the sweep runs, by arm."""
    seen = []

    def counting(arm, **kwargs):
        seen.append(arm)
        return modal_analysis(arm, **kwargs)

    monkeypatch.setattr(grid, "modal_analysis", counting)
    return seen


def test_modes_and_models_are_built_once_per_point(arm, calls):
    sweep = stiffness_sweep(arm, SIGMA)
    for _ in range(2):
        for i in range(len(sweep)):
            sweep.modes(i)
            sweep.model(i, damping="paper")
            sweep.model(i, damping="none")
            sweep.model(i, damping="modal:0.05", kinematics="consistent")
    assert len(calls) == len(SIGMA)
    assert [a.joints[0].stiffness for a in calls] == list(SIGMA)
    assert sweep.modes(1) is sweep.modes(1)
    assert sweep.model(2, damping="paper") is sweep.model(2)
    assert sweep.model(2, damping=("modal", 0.05)) is sweep.model(
        2, damping="modal:0.05"
    )
    assert sweep.model(2, damping="none") is not sweep.model(2)
    # models are assembled on the cached modes
    assert sweep.model(0).modes is sweep.modes(0)


def test_results_equal_direct_calls(arm):
    sweep = stiffness_sweep(arm, SIGMA)
    for i, sigma in enumerate(SIGMA):
        direct_arm = arm.with_stiffness(sigma)
        assert sweep.arm(i) == direct_arm
        for lm, direct in zip(sweep.modes(i), modal_analysis(direct_arm), strict=True):
            np.testing.assert_array_equal(lm.beta_l, direct.beta_l)
            np.testing.assert_array_equal(lm.coefficients, direct.coefficients)
        model = sweep.model(i, damping="paper")
        ref = assemble_model(direct_arm, damping="paper")
        q = np.linspace(-0.1, 0.1, ref.n_q)
        np.testing.assert_array_equal(model.mass_matrix(q), ref.mass_matrix(q))
        np.testing.assert_array_equal(model.stiffness_matrix, ref.stiffness_matrix)
        np.testing.assert_array_equal(model.damping_matrix, ref.damping_matrix)
        assert model.damping == ref.damping


def test_with_modes_is_cached_and_self_when_unchanged(arm, calls):
    sweep = stiffness_sweep(arm, SIGMA)
    assert sweep.with_modes(2) is sweep  # the preset keeps 2 modes per link
    four = sweep.with_modes(4)
    assert four is sweep.with_modes(4)
    assert four.base == arm.with_modes(4)
    assert four.modes(0)[0].n_modes == 4
    four.modes(0)
    assert len(calls) == 1


def test_one_joint_key_path_and_grid_order(arm):
    sweep = Sweep(
        arm, {"joints.1.stiffness": [0.0, 300.0], "joints.2.stiffness": [1.0, 2.0, 3.0]}
    )
    assert len(sweep) == 6
    assert sweep.paths == ("joints.1.stiffness", "joints.2.stiffness")
    assert sweep.values("joints.2.stiffness") == (1.0, 2.0, 3.0)
    # the last axis varies fastest
    assert sweep.points[1] == {"joints.1.stiffness": 0.0, "joints.2.stiffness": 2.0}
    stiff = [tuple(j.stiffness for j in sweep.arm(i).joints) for i in range(6)]
    assert stiff == [
        (0.0, 1.0),
        (0.0, 2.0),
        (0.0, 3.0),
        (300.0, 1.0),
        (300.0, 2.0),
        (300.0, 3.0),
    ]
    # only the swept fields change
    assert sweep.arm(4).joints[1].hub_mass == arm.joints[1].hub_mass
    assert sweep.arm(4).links == arm.links


@pytest.mark.parametrize(
    "path",
    ["links.*.colour", "joints.3.stiffness", "joints.0.stiffness", "stiffness", 3],
)
def test_unknown_key_path_is_named(arm, path):
    with pytest.raises(ParameterError, match=f"key path {path!r}"):
        Sweep(arm, {path: [1.0]})


@pytest.mark.parametrize(
    ("axes", "match"),
    [
        ({}, "`axes`"),
        ({"joints.*.stiffness": []}, "at least one value"),
        ({"joints.*.stiffness": [-1.0]}, r"\[0, inf\]"),
        ({"joints.*.stiffness": "150"}, "sequence"),
    ],
)
def test_bad_grid(arm, axes, match):
    with pytest.raises(ParameterError, match=match):
        Sweep(arm, axes)


def test_bad_index_and_path(arm):
    sweep = stiffness_sweep(arm, ["inf"])
    assert sweep.values("joints.*.stiffness") == (math.inf,)
    with pytest.raises(ParameterError, match="`index`"):
        sweep.modes(1)
    with pytest.raises(ParameterError, match="`index`"):
        sweep.arm(True)
    with pytest.raises(ParameterError, match="`path`"):
        sweep.values("joints.1.stiffness")
    with pytest.raises(ParameterError, match="`damping`"):
        sweep.model(0, damping="viscous")
    with pytest.raises(ParameterError, match="`kinematics`"):
        sweep.model(0, kinematics="exact")


def test_a_shared_sweep_is_checked(arm):
    sweep = stiffness_sweep(arm, SIGMA)
    assert stiffness_sweep(arm, list(SIGMA), sweep=sweep) is sweep
    with pytest.raises(ParameterError, match="`sweep`"):
        stiffness_sweep(arm, SIGMA[:2], sweep=sweep)
    with pytest.raises(ParameterError, match="`sweep`"):
        stiffness_sweep(arm.with_modes(3), SIGMA, sweep=sweep)
