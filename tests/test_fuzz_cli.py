"""Seeded fuzz of the CLI: random mutations of an arm file and of the flags.

Every run of ``flexarm modes`` / ``flexarm simulate`` through :func:`flexarm.cli.main`
ends in one of three ways (issue 9, item 7):

* exit 0 (the numbers were computed);
* exit 2 and exactly one stderr line ``flexarm: error: ...`` (bad input refused up
  front, naming the field);
* for ``simulate`` only, exit 1 and a short message (the simulation failed or ran
  away); ``modes`` computes or refuses, never exit 1.

No run may print a traceback, and no run may reach the CLI's catch-all for
exceptions that escape a subcommand ("flexarm: internal error: ...").
"""

from __future__ import annotations

import itertools
import random
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from flexarm.cli import main
from flexarm.io.preset_arms import preset_path

BASE = Path(preset_path("tekweme_two_link")).read_text(encoding="utf-8")

#: Values written in place of a number in the arm file or a flag.
VALUES = (
    "1e-300",
    "1e-30",
    "1e-12",
    "1e-6",
    "1e6",
    "1e12",
    "1e20",
    "1e300",
    "inf",
    "-inf",
    "nan",
    "-1",
    "0",
    "-0.0",
    "2.5",
    "31",
    '"abc"',
    '"inf"',
    "[1, 2]",
    "true",
    "{ a = 1 }",
)
#: Values of a flag (argv strings, not TOML).
FLAG_VALUES = (
    "1e-300",
    "1e-12",
    "1e20",
    "1e300",
    "inf",
    "-inf",
    "nan",
    "-1",
    "0",
    "2.5",
    "3",
    "abc",
    "",
    "1,2",
)


def _value_lines(lines: list[str]) -> list[int]:
    return [
        i
        for i, line in enumerate(lines)
        if "=" in line and not line.lstrip().startswith("#")
    ]


def mutate_arm(rng: random.Random) -> str:
    """The preset's text with one to three random mutations."""
    lines = BASE.splitlines()
    for _ in range(rng.choice((1, 1, 1, 2, 3))):
        kind = rng.random()
        numeric = _value_lines(lines)
        if kind < 0.75 and numeric:
            i = rng.choice(numeric)
            key = lines[i].split("=", 1)[0]
            lines[i] = f"{key}= {rng.choice(VALUES)}"
        elif kind < 0.85 and numeric:
            del lines[rng.choice(numeric)]
        elif kind < 0.95:
            heads = [i for i, line in enumerate(lines) if line.startswith("[")]
            if heads:
                k = rng.randrange(len(heads))
                end = heads[k + 1] if k + 1 < len(heads) else len(lines)
                del lines[heads[k] : end]
        else:
            i = rng.randrange(len(lines) + 1)
            lines.insert(i, rng.choice(("[[links]]", "[payload]", "x = 1", "[[")))
    return "\n".join(lines) + "\n"


def _flag(
    rng: random.Random, name: str, p: float = 0.3, values: tuple[str, ...] = ()
) -> list[str]:
    return [name, rng.choice(FLAG_VALUES + values)] if rng.random() < p else []


def modes_argv(rng: random.Random, arm: str) -> list[str]:
    argv = ["modes", arm]
    argv += _flag(rng, "--stiffness")
    argv += _flag(rng, "--modes", 0.2)
    if rng.random() < 0.15:
        argv += ["--theta-ref", rng.choice(("0,1.2", "0", "nan,0", "1e300,0", "a,b"))]
    if rng.random() < 0.2:
        argv.append("--no-coupling")
    if rng.random() < 0.4:
        argv.append("--whole-arm")
        if rng.random() < 0.5:
            argv += ["--shafts", rng.choice(("free", "held"))]
    if rng.random() < 0.5:
        argv.append("--json")
    return argv


def simulate_argv(rng: random.Random, arm: str) -> list[str]:
    argv = ["simulate", arm, "--duration", "0.2", "--sample-rate", "100"]
    # (a near-hinge coupling, undamped and released from the paper's state, runs
    # away: the step budget stops it, test_runaway_simulation_stops_on_the_step_budget)
    stiffness = ("300", "inf", "30", "1e6") * 3 + ("1e-3", "1e-300")
    argv += _flag(rng, "--stiffness", 0.25, stiffness)
    argv += _flag(rng, "--rtol", 0.1, ("1e-6", "1e-10"))
    argv += _flag(rng, "--atol", 0.1, ("1e-8", "1e-12"))
    if rng.random() < 0.3:
        u = rng.choice(("0.01", "-1", "1e9", "1e20", "nan", "inf", "abc"))
        argv += ["--torque", f"constant:{u},0"]
    if rng.random() < 0.2:
        argv += ["--damping", rng.choice(("none", "modal:0.05", "modal:-1", "x"))]
    if rng.random() < 0.3:
        argv += ["--scenario", "paper"]
    if rng.random() < 0.2:
        argv += ["--shafts", "held"]
    return argv


def check_run(
    capsys: pytest.CaptureFixture[str], argv: list[str], *, may_fail: bool
) -> int:
    """Run ``argv``; assert the exit contract; return the exit status."""
    rc = main(argv)
    _, err = capsys.readouterr()
    assert "Traceback" not in err, (argv, err)
    assert "internal error" not in err, (argv, err)
    lines = err.strip().splitlines()
    if rc == 0:
        return rc
    if rc == 2:
        assert len(lines) == 1, (argv, err)
        assert lines[0].startswith("flexarm: error: "), (argv, err)
        return rc
    assert rc == 1, (argv, rc, err)
    assert may_fail, (argv, err)  # only a simulation may fail
    assert lines, (argv, err)
    assert lines[-1].startswith("flexarm: error: "), (argv, err)
    assert len(err) < 2000, (argv, err)
    return rc


def _run_cases(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    seed: int,
    n: int,
    build: Callable[[random.Random, str], list[str]],
    *,
    may_fail: bool,
    p_mutate: float = 0.8,
) -> dict[int, int]:
    """``n`` seeded cases; the count of each exit status."""
    rng = random.Random(seed)
    counts = {0: 0, 1: 0, 2: 0}
    for k in range(n):
        text = mutate_arm(rng) if rng.random() < p_mutate else BASE
        arm = tmp_path / f"arm{k}.toml"
        arm.write_text(text, encoding="utf-8")
        argv = build(random.Random(rng.random()), str(arm))
        start = time.perf_counter()
        rc = check_run(capsys, argv, may_fail=may_fail)
        elapsed = time.perf_counter() - start
        # issue 9: with the kernels compiled, no fuzzed run takes a minute
        assert elapsed < 60.0, (argv, text, elapsed)
        counts[rc] += 1
    return counts


def test_fuzz_modes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    counts = _run_cases(tmp_path, capsys, 20261216, 400, modes_argv, may_fail=False)
    assert counts[1] == 0
    # the mutations both pass and fail: the test exercises the numerics and the
    # refusals (measured: about 1 in 5 runs computes)
    assert counts[0] >= 30, counts
    assert counts[2] >= 150, counts


def test_fuzz_simulate(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # compile (or load) the kernels the fuzzed runs take before they are timed: both
    # integrators (undamped runs take DOP853), shafts free and held
    for method, shafts in itertools.product(("radau", "dop853"), ("free", "held")):
        assert main(["simulate", str(preset_path("tekweme_two_link")), "--duration",
                     "0.01", "--sample-rate", "100", "--method", method,
                     "--shafts", shafts]) == 0  # fmt: skip
    capsys.readouterr()
    counts = _run_cases(
        tmp_path, capsys, 20261217, 120, simulate_argv, may_fail=True, p_mutate=0.5
    )
    assert counts[0] >= 20, counts


@pytest.mark.parametrize(
    "value",
    ["1e-300", "1e20", "inf", "nan", "-1", "0", '"abc"', "[1, 2]"],
)
@pytest.mark.parametrize(
    "line",
    [
        i
        for i in _value_lines(BASE.splitlines())
        if "schema_version" not in BASE.splitlines()[i]
    ],
)
def test_every_field_every_extreme(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], line: int, value: str
) -> None:
    # the mutations that found tracebacks (a link length or mass of 1e-300, a
    # payload inertia of 1e20), applied to every key of the file
    lines = BASE.splitlines()
    key = lines[line].split("=", 1)[0]
    lines[line] = f"{key}= {value}"
    arm = tmp_path / "arm.toml"
    arm.write_text("\n".join(lines) + "\n", encoding="utf-8")
    check_run(capsys, ["modes", str(arm), "--whole-arm", "--json"], may_fail=False)
    check_run(
        capsys,
        ["modes", str(arm), "--whole-arm", "--shafts", "free"],
        may_fail=False,
    )


@pytest.mark.parametrize(
    ("field", "line_start", "value", "needle"),
    [
        ("links[1].length", "length = 0.575", "1e-300", "[1e-09, 1e+09] m"),
        ("links[0].mass", "mass = 0.165", "1e-300", "`links[0]`"),
        ("payload.inertia", "inertia = 0.0", "1e20", "`payload.inertia`"),
        (
            "joints[1].stiffness",
            "stiffness = 150.0          # N m/rad, sigma_o2",
            "1e-300",
            "`joints[1].stiffness` must be 0 (a hinge) or >=",
        ),
    ],
)
def test_found_tracebacks_are_refused_naming_the_field(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    field: str,
    line_start: str,
    value: str,
    needle: str,
) -> None:
    lines = BASE.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith(line_start))
    lines[i] = f"{line_start.split('=')[0]}= {value}"
    arm = tmp_path / "arm.toml"
    arm.write_text("\n".join(lines) + "\n", encoding="utf-8")
    for argv in (
        ["modes", str(arm), "--whole-arm"],
        ["simulate", str(arm), "--duration", "0.2", "--sample-rate", "100"],
    ):
        assert check_run(capsys, argv, may_fail=False) == 2
    rc = main(["modes", str(arm)])
    err = capsys.readouterr().err
    assert rc == 2
    assert needle in err, err
    assert "range" in err, err


def test_runaway_simulation_stops_on_the_step_budget(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # Found by this fuzz: a near-hinge coupling, undamped, released from the paper's
    # state ran for many minutes (t = 0.2 s). The integrator's step budget
    # (``simulate(..., max_steps=...)``) now ends it with SimulationError, exit 1.
    argv = [
        "simulate", str(preset_path("tekweme_two_link")), "--duration", "0.2",
        "--sample-rate", "100", "--stiffness", "1e-3", "--damping", "none",
        "--scenario", "paper",
    ]  # fmt: skip
    start = time.perf_counter()
    check_run(capsys, argv, may_fail=True)
    assert time.perf_counter() - start < 60.0


#: A measurement of the preset at sigma = 300, held shafts (the four lowest whole-arm
#: frequencies of ``flexarm modes --whole-arm --stiffness 300``, rounded), mutated.
MEASURED = ((1, 1.0325), (2, 5.0970), (3, 25.4122), (4, 56.7352))


def mutate_measurement(rng: random.Random) -> str:
    """A ``mode,frequency_hz[,std_hz]`` CSV with zero to two random mutations."""
    header = ["mode", "frequency_hz"] + (["std_hz"] if rng.random() < 0.4 else [])
    rows = [
        [str(m), str(f)] + (["0.01"] if len(header) == 3 else []) for m, f in MEASURED
    ]
    for _ in range(rng.choice((0, 0, 1, 2))):
        kind = rng.random()
        if kind < 0.5 and rows:
            row = rng.choice(rows)
            row[rng.randrange(len(row))] = rng.choice(FLAG_VALUES)
        elif kind < 0.7 and rows:
            del rows[rng.randrange(len(rows))]
        elif kind < 0.85:
            header[rng.randrange(len(header))] = rng.choice(("freq", "", "mode"))
        else:
            rows.append(list(rng.choice(rows)) if rows else ["1"])
    return "\n".join(",".join(r) for r in [header, *rows]) + "\n"


def identify_argv(rng: random.Random, arm: str) -> list[str]:
    fit = rng.choice(
        ("joints.*.stiffness",) * 4
        + ("joints.2.stiffness", "joints.1.stiffness,joints.2.stiffness",
           "joints.3.stiffness", "damping:modal", "payload.mass", "links.1.modes", "")
    )  # fmt: skip
    meas = Path(arm).with_suffix(".csv")
    meas.write_text(mutate_measurement(rng), encoding="utf-8")
    argv = ["identify", arm, "--fit", fit, "--frequencies", str(meas)]
    argv += _flag(rng, "--modes", 0.15)
    if rng.random() < 0.3:
        argv += ["--shafts", rng.choice(("held", "free", "servo", "x"))]
    if rng.random() < 0.5:
        argv.append("--json")
    return argv


def test_fuzz_identify(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # a fit computes or refuses: like `modes`, it never ends in exit 1
    counts = _run_cases(
        tmp_path, capsys, 20261218, 40, identify_argv, may_fail=False, p_mutate=0.3
    )
    assert counts[0] >= 8, counts
    assert counts[2] >= 8, counts
