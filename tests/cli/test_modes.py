"""`flexarm modes` and the CLI's error handling (cli/__init__.py, cli/_modes.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

import flexarm
from flexarm.cli import main
from flexarm.exceptions import ModalAnalysisError, SimulationError

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TEKWEME = EXAMPLES / "tekweme_two_link.toml"
DLS = EXAMPLES / "de_luca_siciliano.toml"


def _variant(tmp_path: Path, old: str, new: str, count: int = 1) -> Path:
    src = TEKWEME.read_text()
    assert old in src
    path = tmp_path / "arm.toml"
    path.write_text(src.replace(old, new, count))
    return path


def _assert_usage_error(capsys, argv: list[str], *fragments: str) -> str:
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 2
    assert out == ""
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("flexarm: error: ")
    for frag in fragments:
        assert frag in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize(
    ("old", "new", "fragments"),
    [
        ("length = 0.575", "length = -0.4", ["`links[1].length`", "(> 0)", "got -0.4"]),
        ("length = 0.589", "length = 0.0", ["`links[0].length`", "must be positive"]),
        ("mass = 0.165", "mass = 0.0", ["`links[0].mass`", "must be positive"]),
        ("mass = 0.161", "mass = -0.2", ["`links[1].mass`", "(> 0)"]),
        ("flexural_rigidity = 5.434", "flexural_rigidity = 0", ["`links[0].flexural_"]),
        (
            "stiffness = 150.0",
            "stiffness = -10.0",
            ["`joints[0].stiffness`", "[0, inf]"],
        ),
        ("hub_mass = 0.347", "hub_mass = nan", ["`joints[1].hub_mass`", "NaN"]),
        ("length = 0.589", "length = nan", ["`links[0].length`", "NaN"]),
        (
            "inertia = 0.0              # kg m^2, J_p (not printed)",
            "inertia = nan",
            ["`payload.inertia`", "NaN"],
        ),
        ("length = 0.589             # m, l_1\n", "", ["`links[0].length`", "missing"]),
        ("hub_inertia = 0.00041", "", ["`joints[1].hub_inertia`", "missing"]),
        ("modes = 2", "modes = 0", ["`links[0].modes`", "[1, 30]"]),
        (
            "rotor_inertia = 0.0",
            "rotor_inertia = 0.0\nfriction = 1.0",
            ["`joints[0].friction`", "unknown key"],
        ),
        (
            "modes = 2",
            "modes = 2\ntip_load = { mass = 0.5, inertia = 0.01, coupling = 0.2 }",
            ["`links[0].tip_load`", "M_L J_L >= MD^2"],
        ),
        ("[[links]]", "[[links]", ["malformed TOML", "line"]),
    ],
)
def test_bad_arm_file_exits_2_with_one_line(tmp_path, capsys, old, new, fragments):
    path = _variant(tmp_path, old, new)
    _assert_usage_error(capsys, ["modes", str(path)], *fragments)


def test_unequal_links_and_joints(tmp_path, capsys) -> None:
    src = TEKWEME.read_text()
    cut = src.index("[[joints]]", src.index("[[joints]]") + 1)
    path = tmp_path / "arm.toml"
    path.write_text(src[:cut] + src[src.index("[payload]") :])
    _assert_usage_error(capsys, ["modes", str(path)], "`joints`", "one entry per link")


def test_missing_file(tmp_path, capsys) -> None:
    missing = tmp_path / "nope.toml"
    _assert_usage_error(capsys, ["modes", str(missing)], "file not found", "nope.toml")


def test_directory_instead_of_file(tmp_path, capsys) -> None:
    _assert_usage_error(capsys, ["modes", str(tmp_path)], "flexarm: error:")


@pytest.mark.parametrize(
    ("option", "fragments"),
    [
        (["--stiffness", "-1"], ["`--stiffness`", "[0, inf]"]),
        (["--stiffness", "nan"], ["`--stiffness`", "NaN"]),
        (["--stiffness", "stiff"], ["`--stiffness`", "[0, inf]"]),
        (["--modes", "0"], ["`--modes`", "[1, 30]"]),
        (["--modes", "2.5"], ["`--modes`", "integer"]),
        (["--theta-ref", "0.1"], ["`--theta-ref`", "2 finite angles"]),
        (["--shafts", "held"], ["`--shafts` needs `--whole-arm`"]),
    ],
)
def test_bad_options_exit_2(capsys, option, fragments) -> None:
    _assert_usage_error(capsys, ["modes", str(TEKWEME), *option], *fragments)


def test_debug_shows_traceback(tmp_path, capsys) -> None:
    path = _variant(tmp_path, "length = 0.575", "length = -0.4")
    assert main(["--debug", "modes", str(path)]) == 2
    assert "Traceback" in capsys.readouterr().err
    assert main(["modes", "--debug", str(path)]) == 2
    assert "Traceback" in capsys.readouterr().err


@pytest.mark.parametrize("exc", [SimulationError("diverged"), ModalAnalysisError("no")])
def test_failed_run_exits_1(monkeypatch, capsys, exc) -> None:
    import flexarm.cli._modes as modes_cli

    def fail(args):
        raise exc

    monkeypatch.setattr(modes_cli, "run", fail)
    assert main(["modes", str(TEKWEME)]) == 1
    err = capsys.readouterr().err
    assert err.strip() == f"flexarm: error: {exc}"


def test_version(capsys) -> None:
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"flexarm {flexarm.__version__}"


def test_no_command_is_a_usage_error(capsys) -> None:
    assert main([]) == 2
    assert "a command is required" in capsys.readouterr().err


def test_unknown_option_is_a_usage_error(capsys) -> None:
    assert main(["modes", str(TEKWEME), "--frobnicate"]) == 2
    assert "unrecognized arguments" in capsys.readouterr().err
