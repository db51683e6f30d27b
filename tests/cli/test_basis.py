"""`--basis paper|hub` on `flexarm modes --whole-arm` and `flexarm linearize`.

References: the FE whole arm (:mod:`flexarm.fe.arm`, 16/32 elements per link,
Richardson-extrapolated) for the frequencies; the API (`modal_analysis`,
`linearize`) for what the commands report.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from flexarm.cli import main

ARM = Path(__file__).parents[2] / "src/flexarm/io/presets/tekweme_two_link.toml"


def _json(capsys, argv: list[str]) -> dict:
    assert main(argv) == 0
    out, _ = capsys.readouterr()
    lines = out.strip().splitlines()
    assert len(lines) == 1
    return json.loads(lines[0])


def test_modes_whole_arm_hub_basis_against_fe(capsys) -> None:
    from flexarm.fe.arm import arm_frequencies_fe_converged
    from flexarm.io.preset_arms import tekweme_two_link

    argv = ["modes", str(ARM), "--stiffness", "150", "--modes", "6", "--whole-arm"]
    hub = _json(capsys, [*argv, "--basis", "hub", "--json"])
    paper = _json(capsys, [*argv, "--json"])
    assert hub["basis"] == hub["whole_arm"]["basis"] == "hub"
    assert paper["basis"] == paper["whole_arm"]["basis"] == "paper"
    fe = arm_frequencies_fe_converged(
        tekweme_two_link(stiffness=150.0), shafts="held", n_elements=(16, 32), n_modes=5
    ).extrapolated / (2 * math.pi)
    f_hub = np.asarray(hub["whole_arm"]["frequencies_hz"][:5])
    f_paper = np.asarray(paper["whole_arm"]["frequencies_hz"][:5])
    # issue 13: mode 5 is 71.93 Hz (FE), 74.98 Hz with 6 paper modes per link;
    # measured with the hub basis 71.930 Hz (error 6e-5)
    np.testing.assert_allclose(f_hub, fe, rtol=1e-4)
    assert f_paper[4] / fe[4] - 1.0 > 0.04
    # the link modes reported are the hub basis's: J_h1 lowers link 1's modes
    assert hub["links"][0]["frequencies_hz"][0] < paper["links"][0]["frequencies_hz"][0]


def test_basis_needs_whole_arm_and_a_known_name(capsys) -> None:
    assert main(["modes", str(ARM), "--basis", "hub"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("flexarm: error:")
    assert "--whole-arm" in err
    assert main(["modes", str(ARM), "--whole-arm", "--basis", "moment-free"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("flexarm: error:")
    assert "invalid choice" in err


def test_linearize_records_the_basis(capsys) -> None:
    from flexarm.analysis import linearize
    from flexarm.dynamics import assemble_model
    from flexarm.io import load_arm

    argv = ["linearize", str(ARM), "--stiffness", "150", "--shafts", "held"]
    d = _json(capsys, [*argv, "--basis", "hub", "--json"])
    assert d["basis"] == "hub"
    model = assemble_model(load_arm(ARM).with_stiffness(150.0), basis="hub")
    lin = linearize(model, shafts="held")
    np.testing.assert_allclose(d["frequencies_hz"], lin.frequencies_hz, rtol=1e-12)
    assert _json(capsys, [*argv, "--json"])["basis"] == "paper"


def test_simulate_records_the_basis(capsys, tmp_path) -> None:
    # the held release from rest stays at rest (no input): what matters here is the
    # record of the choice in the summary and the CSV sidecar
    out = tmp_path / "run.csv"
    argv = ["simulate", str(ARM), "--duration", "0.01", "--shafts", "held"]
    assert main([*argv, "--basis", "hub", "--out", str(out)]) == 0
    assert "basis: hub" in capsys.readouterr().out
    meta = json.loads(out.with_name("run.meta.json").read_text())
    assert meta["basis"] == "hub"
    assert meta["shafts"] == "held"
    assert main([*argv, "--out", str(out)]) == 0
    assert "basis: paper" in capsys.readouterr().out
    assert json.loads(out.with_name("run.meta.json").read_text())["basis"] == "paper"
