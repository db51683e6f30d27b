"""Every example of the documentation site runs with plain Python and gives its numbers.

The examples are MyST-NB text notebooks (docs/examples/*.md). Their ``{code-cell}``
blocks are executed in order in one namespace, as the site build's kernel does (no
Jupyter needed: the cells are plain Python), in a temporary working directory with
matplotlib's Agg backend. Then each page's key numbers are checked against a source
independent of the code path the page exercises. A page whose front matter names a
module that does not import (``flexarm_requires``, docs/examples/_requires.py) is
skipped with that module as the reason, as the site build leaves it out.
"""

from __future__ import annotations

import importlib.util
import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from support.beams import first_root, spring_hinged_free_det

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "docs" / "examples"
PAGES = sorted(p.name for p in EXAMPLES.glob("[0-9]*.md"))

_CELL = re.compile(r"^```\{code-cell\}[^\n]*\n(.*?)^```\s*$", re.M | re.S)


def _requires():
    spec = importlib.util.spec_from_file_location(
        "_docs_requires", EXAMPLES / "_requires.py"
    )
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def code_cells(page: Path) -> list[str]:
    """The sources of the page's ``{code-cell}`` blocks, in order (options dropped)."""
    cells = []
    for body in _CELL.findall(page.read_text(encoding="utf-8")):
        lines = body.splitlines()
        while lines and lines[0].startswith(":"):  # ":tags: [...]" cell options
            lines.pop(0)
        cells.append("\n".join(lines) + "\n")
    return cells


def run_page(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> dict:
    missing = _requires().missing_requirements(EXAMPLES / name)
    if missing:
        pytest.skip(f"{name} needs {', '.join(missing)} (not importable here)")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "agg")
    ns: dict = {"__name__": "__main__"}
    cells = code_cells(EXAMPLES / name)
    assert cells, f"{name} has no code cells"
    for k, source in enumerate(cells):
        exec(compile(source, f"{name}[cell {k + 1}]", "exec"), ns)
    return ns


def _fe_held_hz(stiffness: float, n_modes: int = 2) -> np.ndarray:
    # The finite-element engine (Hermite beam elements, a second physics; README
    # "Validation": with the shafts held, 2 modes per link give the first two
    # whole-arm frequencies to 1e-4 of it).
    from flexarm.fe.arm import arm_fe_model, arm_modes_fe
    from flexarm.io.preset_arms import tekweme_two_link

    fe = arm_modes_fe(arm_fe_model(tekweme_two_link(stiffness=stiffness)), n_modes)
    return fe.omega / (2.0 * math.pi)


# ------------------------------------------------------------ the paper's study
# Tekweme, Table 2 (seed/000_917e827192585bf5.txt) [Hz]: rows sigma = 150, 300,
# 3000, inf N m/rad; columns f11 f12 f21 f22. Typed in from the paper.
PAPER_TABLE2 = np.array(
    [
        [0.9303, 6.0177, 3.3229, 31.5773],
        [0.9612, 6.1706, 3.4742, 32.8893],
        [0.9910, 6.3466, 3.6320, 34.4734],
        [0.9963, 6.3712, 3.6471, 34.7430],
    ]
)


def check_paper_study(ns: dict) -> None:
    table = ns["table"]
    # The ratios f(sigma)/f(inf) are the checkable content (MODEL.md §6): they agree
    # with the paper's within 0.7 % (README, docs/reproduce.md).
    paper_ratio = PAPER_TABLE2 / PAPER_TABLE2[-1]
    np.testing.assert_allclose(table.computed_ratio, paper_ratio, rtol=7e-3)
    # The clamped f11 of link 2 alone is a clamped-free beam with a tip mass: beta l
    # from 1 + cos cosh + mu beta l (cos sinh - sin cosh) = 0 (Blevins, Table 8-1
    # case 3), mu = m_p / (rho l) with Table 1's m_p = 0.113 kg, m_2 = 0.161 kg.
    link = ns["arm"].links[1]
    mu = 0.113 / link.mass

    def tip_mass_det(x: float) -> float:
        c, s, ch, sh = math.cos(x), math.sin(x), math.cosh(x), math.sinh(x)
        return 1.0 + c * ch + mu * x * (c * sh - s * ch)

    root = brentq(tip_mass_det, 0.5, 3.0, xtol=1e-14)
    rho = link.mass / link.length
    f21 = (
        root**2
        / link.length**2
        * math.sqrt(link.flexural_rigidity / rho)
        / (2 * math.pi)
    )
    np.testing.assert_allclose(table.computed_hz[-1, 2], f21, rtol=1e-9)
    # The spring at the base, MODEL.md §2 (10): EI phi''(0) = sigma phi'(0) for every
    # mode of the soft coupling; phi'(0) = 0 for the clamped one.
    zero = np.array([0.0])
    for lm, link in zip(ns["soft"], ns["arm"].links, strict=True):
        moment = link.flexural_rigidity * lm.shape(zero, derivative=2)[:, 0]
        np.testing.assert_allclose(
            moment, 150.0 * lm.shape(zero, derivative=1)[:, 0], rtol=1e-8
        )
    for lm in ns["clamped"]:
        np.testing.assert_allclose(lm.shape(zero, derivative=1)[:, 0], 0.0, atol=1e-10)
    np.testing.assert_array_equal(
        ns["base_slope"], ns["soft"][0].shape(zero, derivative=1)[:, 0]
    )
    assert ns["fig"] is not None


# ------------------------------------------------------- link modes over sigma


def check_link_modes_over_sigma(ns: dict) -> None:
    roots, sigmas, link = ns["roots"], ns["sigmas"], ns["link"]
    # clamped-free: 1 + cos x cosh x = 0; pinned-free: tan x = tanh x (Blevins,
    # Table 8-1): the two exact ends of the sweep.
    clamped = brentq(lambda x: 1.0 + math.cos(x) * math.cosh(x), 1.0, 3.0, xtol=1e-14)
    pinned = brentq(lambda x: math.tan(x) - math.tanh(x), 3.5, 4.5, xtol=1e-14)
    np.testing.assert_allclose(roots[-1, 0], clamped, rtol=1e-9)
    np.testing.assert_allclose(roots[0, 0], pinned, rtol=1e-9)
    # The spring-hinged-free determinant, solved independently, at finite sigmas.
    for k in (1, 8, 16, 24):
        s = sigmas[k] * link.length / link.flexural_rigidity
        ref = first_root(spring_hinged_free_det(s), lo=0.02, n=3000)
        np.testing.assert_allclose(roots[k, 0], ref, rtol=1e-9)
    assert np.all(np.diff(roots[1:-1, 0]) > 0.0)  # the spring mode rises with sigma
    assert ns["fig"] is not None


# ------------------------------------------------------------ release
def check_release(ns: dict) -> None:
    # README "Validation": the released arm's dominant tip frequency agrees with the
    # FE within 5e-5 (held shafts, 2 modes).
    fe = _fe_held_hz(300.0)
    np.testing.assert_allclose(ns["peaks"][0], fe[0], rtol=5e-5)
    np.testing.assert_allclose(ns["linear"], fe, rtol=1e-4)
    assert ns["held"].success
    assert ns["free"].success
    # The paper's initial state: link 1's tip deflected by 0.01 m (MODEL.md §5).
    model, q0 = ns["model"], ns["held"].x[:, 0]
    phi_tip = model.modes[0].shape(np.array([model.arm.links[0].length]))[:, 0]
    np.testing.assert_allclose(phi_tip @ q0[2:4], 0.01, rtol=1e-10)


# ------------------------------------------------------------ shaped move
def check_shaped_move(ns: dict) -> None:
    runs = ns["runs"]
    for label in ("ZV, clamped design", "ZV, true-sigma design"):
        shaper = runs[label].shaper
        # A two-mode ZV is the convolution of two one-mode ZVs; one mode's is
        # (1, K) / (1 + K) at 0 and T_d / 2, K = exp(-zeta pi / sqrt(1 - zeta^2)),
        # T_d = 2 pi / (omega sqrt(1 - zeta^2)) (Singer & Seering 1990).
        times, amps = np.zeros(1), np.ones(1)
        for f, z in zip(
            shaper.design_frequencies_hz, shaper.design_damping, strict=True
        ):
            wd = 2 * math.pi * f * math.sqrt(1 - z**2)
            k = math.exp(-z * math.pi / math.sqrt(1 - z**2))
            times = (times[:, None] + np.array([0.0, math.pi / wd])[None, :]).ravel()
            amps = (amps[:, None] * np.array([1.0, k])[None, :] / (1 + k)).ravel()
        order = np.argsort(times, kind="stable")
        np.testing.assert_allclose(shaper.times, times[order], atol=1e-12)
        np.testing.assert_allclose(shaper.amplitudes, amps[order], atol=1e-12)
    # The residual vibration recomputed from the samples (a second computation):
    # the largest distance of the tip from the target after the move ends.
    for run in runs.values():
        t = run.solution.t
        d = ns["distance"](run)[t >= run.move_end_s]
        np.testing.assert_allclose(run.residual_vibration_m, d.max(), rtol=1e-12)
    # The target: the undeformed arm's tip, l1 cos A1 + l2 cos(A1 + A2), ...
    l1, l2 = (link.length for link in ns["arm"].links)
    target = runs["unshaped"].tip_target
    np.testing.assert_allclose(
        target,
        [
            l1 * math.cos(0.5) + l2 * math.cos(0.8),
            l1 * math.sin(0.5) + l2 * math.sin(0.8),
        ],
    )
    # docs/control.md, "What sigma costs": the clamped ZV design leaves more than 4
    # times the true-sigma design's residual (18.7 measured), both far below the
    # unshaped move's.
    assert ns["clamped"] > 4.0 * ns["true"]
    assert ns["clamped"] < 0.2 * runs["unshaped"].residual_vibration_m


# ------------------------------------------------------------ identification
def check_identify(ns: dict) -> None:
    fit = ns["fit"]
    lo, hi = (float(v) for v in fit["ci95"])
    # The "measurements" are the FE model's at sigma = 150 (a second physics): the
    # interval must hold the stiffness they were made at.
    assert lo <= ns["true_sigma"] <= hi
    assert fit["identifiable"] is True
    np.testing.assert_allclose(ns["f_meas"][:2], _fe_held_hz(150.0), rtol=1e-12)


# ------------------------------------------------------------ sweep map
def check_sweep_map(ns: dict) -> None:
    # A sweep point is the single run (issue 12, "sweep values equal single runs").
    single = ns["single"]
    np.testing.assert_allclose(ns["swept"][: single.size], single, rtol=1e-10)
    # ... and that is the FE model's within 1e-4 (held shafts, 2 modes per link;
    # README "Validation"), at the same point of the grid.
    from flexarm.fe.arm import arm_fe_model, arm_modes_fe

    fe = arm_modes_fe(arm_fe_model(ns["arm"]), 2).omega / (2.0 * math.pi)
    np.testing.assert_allclose(ns["swept"][:2], fe, rtol=1e-4)
    # The grid is the CLI's: log:10:1e4:13 and lin:0:0.5:6, both ends included.
    np.testing.assert_allclose(ns["sigma"], np.logspace(1.0, 4.0, 13), rtol=1e-12)
    np.testing.assert_allclose(ns["mass"], np.linspace(0.0, 0.5, 6), atol=1e-15)
    f1 = ns["ds"]["whole_arm_held_hz"].isel(arm_mode=0)
    assert np.all(f1.diff("joints.*.stiffness") > 0.0)  # rises with sigma
    assert np.all(f1.diff("payload.mass") < 0.0)  # falls with the payload


CHECKS = {
    "01_paper_study.md": check_paper_study,
    "02_link_modes_over_sigma.md": check_link_modes_over_sigma,
    "03_release_simulation.md": check_release,
    "04_shaped_move.md": check_shaped_move,
    "05_identify_sigma.md": check_identify,
    "06_sweep_map.md": check_sweep_map,
}


def test_every_example_has_a_check() -> None:
    assert PAGES == sorted(CHECKS)


def test_cells_are_parsed(tmp_path: Path) -> None:
    # The parser against a page written here: two cells, an option line dropped,
    # the Markdown between them ignored.
    page = (
        "---\nfile_format: mystnb\n---\n# t\n\n```{code-cell} ipython3\nx = 1\n```\n"
        "text\n\n```{code-cell} ipython3\n:tags: [hide-input]\ny = x + 1\n```\n"
    )
    path = tmp_path / "page.md"
    path.write_text(page, encoding="utf-8")
    assert code_cells(path) == ["x = 1\n", "y = x + 1\n"]


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_example_runs_and_gives_its_numbers(name, tmp_path, monkeypatch, capsys):
    ns = run_page(name, tmp_path, monkeypatch)
    assert capsys.readouterr().out.strip()  # it prints its results
    CHECKS[name](ns)
