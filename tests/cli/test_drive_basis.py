"""`--basis pinned|shaft|auto` on the commands, against the FE arm and the API.

References: the whole-arm FE model (:mod:`flexarm.fe.arm`, 16/32 elements,
Richardson-extrapolated) for free shafts; the FE arm under the same PD loop
(:func:`flexarm.fe.servo.servo_poles_fe`) for servo shafts; the API
(``assemble_model``, ``linearize``) for what the commands report.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from flexarm.cli import main

ARM = Path(__file__).parents[2] / "src/flexarm/io/presets/tekweme_two_link.toml"
SERVO = ["--shafts", "servo", "--kp", "40,5", "--kd", "4,0.5"]


def _json(capsys, argv: list[str]) -> dict:
    assert main(argv) == 0
    out, _ = capsys.readouterr()
    return json.loads(out.strip().splitlines()[-1])


def test_modes_whole_arm_free_auto_is_pinned_and_within_one_percent(capsys) -> None:
    from flexarm.fe.arm import arm_frequencies_fe_converged
    from flexarm.io.preset_arms import tekweme_two_link

    argv = ["modes", str(ARM), "--stiffness", "150", "--whole-arm", "--shafts", "free"]
    auto = _json(capsys, [*argv, "--basis", "auto", "--json"])
    assert auto["basis"] == auto["whole_arm"]["basis"] == "pinned"
    fe = arm_frequencies_fe_converged(
        tekweme_two_link(stiffness=150.0), shafts="free", n_elements=(16, 32), n_modes=4
    ).extrapolated / (2 * math.pi)
    f = np.asarray(auto["whole_arm"]["frequencies_hz"])
    f = f[f > 0.0][:2]
    # issue 13: FE 20.013 Hz; MODEL.md's basis 21.645 Hz with 2 modes per link
    np.testing.assert_allclose(f, fe[fe > 1e-6][:2], rtol=0.01)
    paper = _json(capsys, [*argv, "--json"])["whole_arm"]["frequencies_hz"]
    assert next(x for x in paper if x > 0.0) == pytest.approx(21.645, abs=5e-3)


def test_linearize_servo_auto_has_no_spurious_eigenvalues(capsys) -> None:
    from flexarm.analysis import linearize
    from flexarm.dynamics import assemble_model
    from flexarm.fe.servo import servo_poles_fe
    from flexarm.io import load_arm

    argv = ["linearize", str(ARM), "--stiffness", "150", *SERVO, "--json"]
    argv += ["--damping", "none"]  # the FE arm is undamped
    d = _json(capsys, [*argv, "--basis", "auto"])
    assert d["basis"] == "shaft"
    arm = load_arm(ARM).with_stiffness(150.0)
    lin = linearize(
        assemble_model(arm, damping="none", basis="shaft", shafts="servo"),
        shafts="servo",
        kp=(40, 5),
        kd=(4, 0.5),
    )
    np.testing.assert_allclose(d["frequencies_hz"], lin.frequencies_hz, rtol=1e-12)
    fe = servo_poles_fe(arm, (40, 5), (4, 0.5))
    fe_hz = np.sort(np.abs(fe[fe.imag > 0]))[:2] / (2 * math.pi)
    np.testing.assert_allclose(d["frequencies_hz"][:2], fe_hz, rtol=0.01)
    lam = lin.poles()
    assert lam.real.min() > -1e3  # MODEL.md's basis: -2.1e4 1/s


def test_simulate_records_the_drive_basis(capsys, tmp_path) -> None:
    out = tmp_path / "run.csv"
    argv = ["simulate", str(ARM), "--duration", "0.01", "--basis", "auto"]
    assert main([*argv, "--shafts", "free", "--out", str(out)]) == 0
    assert "basis: pinned" in capsys.readouterr().out
    meta = json.loads(out.with_name("run.meta.json").read_text())
    assert (meta["basis"], meta["shafts"]) == ("pinned", "free")
    # servo with massless shafts: the shaft basis has no mass on them, so auto
    # integrates in the hub basis, and the shaft basis is refused in one line
    assert main([*argv, *SERVO, "--out", str(out)]) == 0
    assert "basis: hub" in capsys.readouterr().out
    argv[-1] = "shaft"
    assert main([*argv, *SERVO]) == 2
    err = capsys.readouterr().err
    assert err.startswith("flexarm: error:")
    assert "rotor inertia" in err
    assert len(err.strip().splitlines()) == 1


def test_move_prints_the_basis(capsys) -> None:
    argv = [
        "move",
        str(ARM),
        "--move",
        "0.1,0",
        "--move-time",
        "0.2",
        "--duration",
        "0.3",
        "--shafts",
        "held",
    ]
    assert main([*argv, "--basis", "auto"]) == 0
    assert "move, shafts held, basis hub" in capsys.readouterr().out
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "move, shafts held\n" in out


def test_validate_free_shafts_auto_converges_with_two_modes(capsys, tmp_path) -> None:
    # the frequency study of `flexarm validate` against its FE arm: with the free
    # drive's basis the first two free frequencies are within 1 % from 2 modes per
    # link on (MODEL.md's basis needs 3: 8.2 % off at 2)
    argv = ["validate", str(ARM), "--shafts", "free", "--no-responses"]
    argv += ["--modes-max", "3", "--no-plot"]
    assert main([*argv, "--basis", "auto", "--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr().out
    assert "shafts free: basis pinned" in out
    assert "modes per link for 1 %: 2, 2," in out
    assert main([*argv, "--out", str(tmp_path / "p")]) == 0
    out = capsys.readouterr().out
    assert "basis" not in out
    assert "modes per link for 1 %: 3, " in out
