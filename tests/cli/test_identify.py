"""`flexarm identify`: the JSON contract, the report, bad input (cli/_identify.py)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flexarm.analysis.whole_arm import whole_arm_modes
from flexarm.cli import main
from flexarm.dynamics.assemble import assemble_model
from flexarm.identify import identify
from flexarm.io.preset_arms import tekweme_two_link

ARM = (
    Path(__file__).resolve().parents[2] / "src/flexarm/io/presets/tekweme_two_link.toml"
)


def _frequencies_csv(tmp_path: Path, sigma: float, std: bool = True) -> Path:
    # the held frequencies of the Table 1 arm at sigma (flexarm.analysis), + noise
    model = assemble_model(tekweme_two_link(stiffness=sigma), damping="none")
    f = whole_arm_modes(model, shafts="held").elastic_frequencies_hz
    s = np.full(4, 0.004)
    f = f + np.random.default_rng(2).normal(0.0, s)
    p = tmp_path / "meas.csv"
    rows = [
        f"{k + 1},{float(f[k])!r}" + (f",{float(s[k])!r}" if std else "")
        for k in range(4)
    ]
    p.write_text(
        ("mode,frequency_hz,std_hz\n" if std else "mode,frequency_hz\n")
        + "\n".join(rows)
        + "\n"
    )
    return p


def _frequency_fit(
    meas: Path, *extra: str, fit: str = "joints.*.stiffness"
) -> list[str]:
    """``flexarm identify ARM --fit FIT --frequencies MEAS EXTRA...``."""
    return ["identify", str(ARM), "--fit", fit, "--frequencies", str(meas), *extra]


def test_json_contract_and_report(tmp_path: Path, capsys) -> None:
    meas = _frequencies_csv(tmp_path, 300.0)
    out = tmp_path / "fit"
    argv = _frequency_fit(meas, "--json", "--out", str(out))
    assert main(argv) == 0
    stdout = capsys.readouterr().out
    assert len(stdout.strip().splitlines()) == 1
    data = json.loads(stdout)
    est = data["parameters"]["joints.*.stiffness"]
    assert set(est) >= {"estimate", "std", "ci95", "identifiable"}
    assert est["identifiable"] is True
    # the noise drawn (seed 2) puts 300 just outside this one 95 % interval: the
    # coverage is checked over many seeds in tests/identify; here the CLI equals the API
    assert abs(est["estimate"] - 300.0) < 4 * est["std"]
    api = identify(tekweme_two_link(), "joints.*.stiffness", frequencies=meas)
    assert data == json.loads(api.to_json_text())
    assert len(data["residuals"]) == 4
    assert data["modes"] == 2
    assert data["cost"] == pytest.approx(
        sum((r / 0.004) ** 2 for r in data["residuals"]), rel=1e-9
    )
    for name in ("identification.md", "identification.png", "identification.json"):
        assert (out / name).stat().st_size > 0
    assert json.loads((out / "identification.json").read_text()) == data


def test_stiff_coupling_json_inf(tmp_path: Path, capsys) -> None:
    meas = _frequencies_csv(tmp_path, float("inf"))
    argv = _frequency_fit(meas, "--json")
    assert main(argv) == 0
    est = json.loads(capsys.readouterr().out)["parameters"]["joints.*.stiffness"]
    assert est["identifiable"] is False
    assert est["ci95"][1] == "inf"
    assert est["estimate"] == est["ci95"][0]


def test_free_shafts_text_output(tmp_path: Path, capsys) -> None:
    meas = _frequencies_csv(tmp_path, 300.0, std=False)
    argv = _frequency_fit(meas, "--shafts", "free", "--modes", "4")
    assert main(argv) == 0
    assert "not identifiable" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("fit", "text", "fragment"),
    [
        ("joints.7.stiffness", "mode,frequency_hz\n1,1.0\n", "unknown key path"),
        ("joints.*.stiffness", "mode,f\n1,1.0\n", "missing column"),
        ("joints.*.stiffness", "mode,frequency_hz\n1,-2\n", "must be > 0"),
        ("joints.*.stiffness", "mode,frequency_hz\n1,x\n", "must be a number"),
        (
            "joints.1.stiffness,joints.2.stiffness",
            "mode,frequency_hz\n1,1.0\n",
            "more parameters than data",
        ),
        (
            "joints.*.stiffness,damping:modal",
            "mode,frequency_hz\n1,1\n2,5\n",
            "damping",
        ),
    ],
)
def test_bad_input_exit_2(tmp_path: Path, capsys, fit: str, text: str, fragment: str):
    p = tmp_path / "m.csv"
    p.write_text(text)
    rc = main(_frequency_fit(p, "--json", fit=fit))
    out, err = capsys.readouterr()
    assert rc == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("flexarm: error: ")
    assert fragment in lines[0]


def test_response_from_simulate_csv(tmp_path: Path, capsys) -> None:
    sim = tmp_path / "sim.csv"
    assert (
        main(
            [
                "simulate",
                str(ARM),
                "--duration",
                "0.6",
                "--stiffness",
                "500",
                "--scenario",
                "paper",
                "--shafts",
                "held",
                "--damping",
                "modal:0.03",
                "--sample-rate",
                "200",
                "--out",
                str(sim),
            ]
        )
        == 0
    )
    capsys.readouterr()
    argv = [
        "identify",
        str(ARM),
        "--fit",
        "joints.*.stiffness",
        "--response",
        str(sim),
        "--signal",
        "beta_2",
        "--damping",
        "modal:0.03",
        "--json",
    ]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    est = data["parameters"]["joints.*.stiffness"]
    # noise-free data of the same model: the stiffness comes back (CSV %.10g)
    assert est["estimate"] == pytest.approx(500.0, rel=1e-5)
    assert data["signal"] == "beta_2"
    assert len(data["residuals"]) == 121
