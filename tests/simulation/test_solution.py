"""Solution outputs against the model's own (independent) kinematics and energies."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from flexarm.dynamics import assemble_model
from flexarm.io.preset_arms import tekweme_two_link
from flexarm.simulation import metadata_path, simulate
from flexarm.simulation.progress import ProgressBar


@pytest.fixture(scope="module")
def swinging():
    # a bang-bang manoeuvre with free shafts: large angles, deflections and rates
    model = assemble_model(tekweme_two_link(stiffness=300.0, modes=3), damping="paper")
    return simulate(model, 1.0, torque="bang-bang:0.4:0.8:1.5,0.3", sample_rate=50)


def test_tip_and_joint_positions_match_model_kinematics(swinging):
    # Solution vectorises (2) in complex form; ArmModel.joint_positions is the
    # per-sample frame recursion of MODEL.md §3
    sol = swinging
    assert np.ptp(sol.q[0]) > 0.3  # a large rotation: the kinematics is nonlinear
    for k in range(0, sol.t.size, 7):
        ref = sol.model.joint_positions(sol.q[:, k])
        np.testing.assert_allclose(sol.joint_positions[:, :, k], ref, atol=1e-14)
        assert sol.tip_deflection[k] == pytest.approx(
            sol.model.tip_deflection(sol.q[:, k]), abs=1e-16
        )
        np.testing.assert_allclose(
            sol.relative_angles[:, k],
            sol.model.relative_angles(sol.q[:, k]),
            atol=1e-15,
        )


def test_kinetic_energy_matches_quadrature_of_point_velocities(swinging):
    # Solution uses 1/2 qd^T M qd; ArmModel.kinetic_energy integrates |dp/dt|^2 along
    # the links (18) without the mass matrix
    sol = swinging
    for k in range(1, sol.t.size, 9):
        ref = sol.model.kinetic_energy(sol.q[:, k], sol.qd[:, k])
        assert sol.kinetic_energy[k] == pytest.approx(ref, rel=1e-10)
        assert sol.potential_energy[k] == pytest.approx(
            sol.model.potential_energy(sol.q[:, k]), rel=1e-12
        )


def test_csv_round_trip_and_units(swinging, tmp_path):
    p = swinging.to_csv(tmp_path / "r.csv")
    data = np.genfromtxt(p, delimiter=",", names=True)
    np.testing.assert_allclose(data["tip_x"], swinging.tip_position[0], rtol=1e-9)
    np.testing.assert_allclose(
        data["delta_2_3_dot"], swinging.qd[-1], rtol=1e-9, atol=1e-12
    )
    meta = json.loads(metadata_path(p).read_text())
    assert set(meta["columns"]) == set(data.dtype.names)
    assert meta["columns"]["theta_1_dot"]["unit"] == "rad/s"
    assert meta["columns"]["u_2"]["unit"] == "N m"
    assert meta["shafts"] == "free"
    assert meta["torque"] == "bang-bang:0.4:0.8:1.5,0.3"
    assert swinging["energy"] is not None


def test_progress_bar_draws_only_on_terminals_after_the_delay():
    buf = io.StringIO()
    quiet = ProgressBar(0.0, 10.0, stream=buf, delay=0.0)
    quiet(5.0)
    assert buf.getvalue() == ""  # StringIO is not a terminal
    bar = ProgressBar(0.0, 10.0, stream=buf, delay=0.0, force=True)
    bar(2.5)
    bar.close()
    assert "25.0%" in buf.getvalue()
    assert buf.getvalue().endswith("\n")
    late = ProgressBar(0.0, 10.0, stream=io.StringIO(), delay=3600.0, force=True)
    late(5.0)
    assert not late.drawn


def test_progress_bar_estimates_the_time_left_from_the_rate_after_its_first_report():
    bar = ProgressBar(0.0, 10.0, stream=io.StringIO(), force=True)
    bar(1.0)  # the first report: after a first run's compile, say
    assert bar._first is not None
    assert "~? s left" in bar.render(1.0, bar._first[1])
    bar._first = (0.1, 48.0)  # 10 % done after 48 s, of which the compile
    # 1 s for the next 10 %: 8 s for the last 80 % (not 48 s per 10 %)
    assert bar.left(0.2, 49.0) == pytest.approx(8.0)
    assert "~8.0 s left" in bar.render(2.0, 49.0)
    assert bar.left(1.0, 60.0) == 0.0
