"""Whole-arm modes drawn as the deformed arm: the displacement is the linear mode."""

from __future__ import annotations

import numpy as np
import pytest

from flexarm.analysis.outputs import tip_jacobian
from flexarm.analysis.whole_arm import mode_outlines, whole_arm_modes
from flexarm.dynamics import assemble_model
from flexarm.exceptions import ParameterError
from flexarm.io.preset_arms import tekweme_two_link


@pytest.fixture(scope="module")
def model():
    return assemble_model(tekweme_two_link(stiffness=300.0), damping="none")


@pytest.mark.parametrize("shafts", ["held", "free"])
def test_tip_moves_by_the_analytic_jacobian_along_each_mode(model, shafts):
    modes = whole_arm_modes(model, shafts=shafts)
    drawn = mode_outlines(modes, model, size=0.2)
    assert (
        len(drawn.deformed)
        == modes.mode_shapes.shape[1]
        == (4 if shafts == "held" else 6)
    )
    # second method: the analytic point velocities (outputs.tip_jacobian) times a_j v_j
    J = tip_jacobian(model, modes.q0)
    reach = sum(lm.length for lm in model.modes)
    for j, outline in enumerate(drawn.deformed):
        a, v = drawn.amplitudes[j], modes.mode_shapes[:, j]
        np.testing.assert_allclose(
            outline.joints[-1] - drawn.undeformed.joints[-1], a * (J @ v), atol=1e-7
        )
        move = outline.links - drawn.undeformed.links
        assert np.max(np.hypot(move[..., 0], move[..., 1])) == pytest.approx(
            0.2 * reach, rel=1e-6
        )


def test_held_link_1_bends_as_its_shape_functions(model):
    # at theta = 0 with theta_1 held, link 1 moves by [0, phi_1(x) . v_delta1] (§3)
    modes = whole_arm_modes(model, shafts="held")
    drawn = mode_outlines(modes, model, n_points=11)
    lm = model.modes[0]
    x = np.linspace(0.0, lm.length, 11)
    for j, outline in enumerate(drawn.deformed):
        v = modes.mode_shapes[2:4, j]  # delta_1_1, delta_1_2
        move = outline.links[0] - drawn.undeformed.links[0]
        np.testing.assert_allclose(move[:, 0], 0.0, atol=1e-9)
        np.testing.assert_allclose(
            move[:, 1], drawn.amplitudes[j] * (v @ lm.shape(x)), rtol=1e-7, atol=1e-10
        )
    with pytest.raises(ParameterError, match="`size`"):
        mode_outlines(modes, model, size=0.0)
