"""Frames of the arm in motion: times, interpolation, outlines, progress lines."""

from __future__ import annotations

import io

import numpy as np
import pytest

from flexarm.dynamics import assemble_model
from flexarm.dynamics.kinematics import arm_outline
from flexarm.exceptions import ParameterError
from flexarm.io.preset_arms import tekweme_two_link
from flexarm.simulation import simulate
from flexarm.simulation.animation import arm_frames, frame_times
from flexarm.simulation.progress import StepProgress


@pytest.fixture(scope="module")
def model():
    return assemble_model(tekweme_two_link(stiffness=300.0), damping="paper")


def test_frame_times_every_one_over_fps():
    # frames at t0 + k / fps while <= t_end: 0.25 .. 1.25 s at 8 fps -> 9 frames
    np.testing.assert_allclose(frame_times(0.25, 1.25, 8.0), 0.25 + np.arange(9) / 8)
    np.testing.assert_allclose(frame_times(0.0, 1.0, 3.0), [0, 1 / 3, 2 / 3, 1.0])
    with pytest.raises(ParameterError, match="frames"):
        frame_times(0.0, 1000.0, 1000.0)


def test_hermite_interpolation_is_exact_for_cubics(model):
    # a cubic in t with its derivative: the Hermite cubic between samples is exact
    t = np.linspace(0.0, 0.4, 5)
    c = np.array([0.3, -1.0, 2.0, 0.5, -0.2, 0.1])[:, None] * 1e-3
    q = c * (1 + t - 3 * t**2 + 4 * t**3)
    qd = c * (1 - 6 * t + 12 * t**2)
    frames = arm_frames(t, q, model.modes, qd=qd, fps=25.0)  # 0.04 s: between samples
    tf = frames.times
    assert tf.size == 11
    np.testing.assert_allclose(
        frames.q, c * (1 + tf - 3 * tf**2 + 4 * tf**3), rtol=1e-12, atol=1e-18
    )
    # without rates: linear interpolation, exact at the samples only
    lin = arm_frames(t, q, model.modes, fps=25.0)
    np.testing.assert_allclose(lin.q[:, ::5], q[:, [0, 2, 4]], rtol=1e-12)


def test_outline_ends_are_the_joints_of_the_solution(model):
    # Solution.joint_positions is (2) in complex form, vectorised; arm_outline is the
    # frame recursion of dynamics.kinematics: two implementations of MODEL.md §3
    # the paper's release with free shafts: the arm turns as a mechanism (MODEL.md §5)
    sol = simulate(model, 0.2, scenario="paper", shafts="free", sample_rate=50)
    assert np.ptp(sol.q[0]) > 1e-3
    r = sol.joint_positions  # (n + 1, 2, n_t)
    for k in range(sol.t.size):
        joints, links = arm_outline(sol.q[:, k], model.modes, n_points=5)
        np.testing.assert_allclose(joints, r[:, :, k], rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(links[:, 0], joints[:-1], atol=1e-14)
        np.testing.assert_allclose(links[:, -1], joints[1:], atol=1e-14)
    # frames at the samples (50 fps) are the samples: scale 1 draws the arm itself
    frames = arm_frames(sol.t, sol.q, model.modes, qd=sol.qd, fps=50.0)
    np.testing.assert_allclose(frames.tip, sol.tip_position.T, rtol=1e-10, atol=1e-12)


def test_scale_multiplies_the_deflections_only(model):
    # link 1 at theta_1 = 0: p_1(x) = [x, S y_1(x)] (MODEL.md §3), y_1 = phi_1 . delta_1
    q = np.array([0.0, 0.4, 2e-3, -1e-3, 1e-3, 5e-4])
    frames = arm_frames(np.array([0.0]), q[:, None], model.modes, scale=7.0)
    lm = model.modes[0]
    x = np.linspace(0.0, lm.length, frames.links.shape[2])
    np.testing.assert_allclose(frames.links[0, 0, :, 0], x, atol=1e-15)
    np.testing.assert_allclose(
        frames.links[0, 0, :, 1], 7.0 * (q[2:4] @ lm.shape(x)), rtol=1e-12
    )
    # the undeformed reference: rigid links at the same angles
    ref = frames.reference[0]
    np.testing.assert_allclose(ref[1], [lm.length, 0.0], atol=1e-15)
    l2 = model.modes[1].length
    np.testing.assert_allclose(
        ref[2], ref[1] + l2 * np.array([np.cos(0.4), np.sin(0.4)]), atol=1e-15
    )


def test_step_progress_only_on_terminals_after_the_delay():
    buf = io.StringIO()
    StepProgress("validate", stream=buf, delay=0.0)("one")
    assert buf.getvalue() == ""  # StringIO is not a terminal
    line = StepProgress("validate", stream=buf, delay=0.0, force=True)
    line("frequencies")
    line("release")
    line.close()
    text = buf.getvalue()
    assert "validate: step 2: release" in text
    assert text.endswith("\n")
    late = StepProgress("validate", stream=io.StringIO(), delay=3600.0, force=True)
    late("x")
    assert not late.drawn
