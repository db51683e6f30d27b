"""Every script in examples/ runs (runpy, in a temporary working directory) and its key
number matches a value computed independently of the code path the script exercises."""

from __future__ import annotations

import math
import re
import runpy
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from support.beams import first_root, spring_hinged_free_det

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def _run(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> dict:
    monkeypatch.chdir(tmp_path)
    return runpy.run_path(str(EXAMPLES / name), run_name="__main__")


def _fe_held_frequencies(stiffness: float) -> np.ndarray:
    # The finite-element engine (Hermite beam elements, a second physics): README
    # "Validation": with the shafts held, 2 modes per link give the first two
    # whole-arm frequencies to 1e-4 of it.
    from flexarm.fe.arm import arm_fe_model, arm_modes_fe
    from flexarm.io.preset_arms import tekweme_two_link

    fe = arm_modes_fe(arm_fe_model(tekweme_two_link(stiffness=stiffness)), 2)
    return fe.omega / (2.0 * math.pi)


# ------------------------------------------------------------------ quickstart
def _readme_snippet() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    match = re.search(r"## Python API\n\n```python\n(.*?)```\n", text, re.S)
    assert match is not None, "README.md has no '## Python API' python block"
    return match.group(1)


def test_quickstart_is_the_readme_snippet() -> None:
    assert (EXAMPLES / "quickstart.py").read_text(encoding="utf-8") == _readme_snippet()


def check_quickstart(ns: dict, tmp_path: Path) -> None:
    # README: the frequencies the snippet prints, and Table 2's sigma = 300 row
    # (f11, f12 = 1.0647, 7.3796 Hz, four decimals).
    np.testing.assert_allclose(
        ns["modes"][0].frequencies_hz, [1.0647, 7.3796], rtol=0, atol=5e-5
    )
    assert ns["sol"].method == "radau-numba"
    header = (tmp_path / "release.csv").read_text(encoding="utf-8").splitlines()[0]
    assert header.startswith("t,theta_1,theta_2,beta_2,tip_deflection,tip_x,tip_y")
    assert (tmp_path / "release.meta.json").is_file()
    assert ns["free"].success


# ------------------------------------------------------- link modes over sigma


def check_link_modes_over_sigma(ns: dict, tmp_path: Path) -> None:
    roots = ns["first_root"]
    # clamped-free: 1 + cos x cosh x = 0 (1.875104); pinned-free: tan x = tanh x
    # (3.926602); STYLE.md §7 and the beam tables (e.g. Blevins, Table 8-1).
    clamped = brentq(lambda x: 1.0 + math.cos(x) * math.cosh(x), 1.0, 3.0, xtol=1e-14)
    pinned = brentq(lambda x: math.tan(x) - math.tanh(x), 3.5, 4.5, xtol=1e-14)
    np.testing.assert_allclose(roots[math.inf], clamped, rtol=1e-9)
    np.testing.assert_allclose(roots[math.inf], 1.875104, atol=1e-6)
    np.testing.assert_allclose(roots[0.0], pinned, rtol=1e-9)
    link = ns["link"]
    for sigma in (1.0, 10.0, 100.0, 1000.0):
        s = sigma * link.length / link.flexural_rigidity
        ref = first_root(spring_hinged_free_det(s))
        np.testing.assert_allclose(roots[sigma], ref, rtol=1e-9)
    finite = [roots[s] for s in ns["sigmas"] if 0.0 < s < math.inf]
    assert np.all(np.diff(finite) > 0.0)


# ---------------------------------------------------------- whole-arm modes
def check_whole_arm_modes(ns: dict, tmp_path: Path) -> None:
    f_fe = _fe_held_frequencies(300.0)
    np.testing.assert_allclose(ns["f1_held"], f_fe[0], rtol=1e-4)
    np.testing.assert_allclose(ns["held"].frequencies_hz[:2], f_fe, rtol=1e-4)
    assert ns["free"].n_zero == 2


# --------------------------------------------------------------- release CSV
def check_release_to_csv(ns: dict, tmp_path: Path) -> None:
    # README "Validation": the released arm's dominant tip frequency agrees with the
    # FE within 5e-5 (held shafts, 2 modes).
    f_fe = _fe_held_frequencies(300.0)
    np.testing.assert_allclose(ns["f_tip"], f_fe[0], rtol=5e-5)
    assert ns["table"].size == 2501
    assert not Path(ns["tmp"]).exists()  # written to, and removed with, a temp dir
    assert not any(tmp_path.iterdir())


CHECKS = {
    "quickstart.py": check_quickstart,
    "link_modes_over_sigma.py": check_link_modes_over_sigma,
    "whole_arm_modes.py": check_whole_arm_modes,
    "release_to_csv.py": check_release_to_csv,
}


def test_every_example_has_a_check() -> None:
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(CHECKS)


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_example_runs_and_gives_its_key_number(name, tmp_path, monkeypatch, capsys):
    ns = _run(name, tmp_path, monkeypatch)
    assert capsys.readouterr().out.strip()  # it prints its result
    CHECKS[name](ns, tmp_path)
