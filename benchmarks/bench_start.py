"""Start-up of the ``flexarm`` command (issue 11, goal 5), each figure beside its goal.

Every figure is the wall time of a new process (``python -m flexarm ...``), the
median of several runs after one warm-up run, with the interpreter's bytecode
cached as after an installation (``PYTHONPYCACHEPREFIX`` in a temporary directory,
so nothing is written into the source tree). The floor beside each figure is the
same interpreter importing what the command cannot do without (numpy; numpy and
numba), measured in the same session: the machine is shared, and the ratio to the
floor is what carries over to a quiet one.

A warm ``flexarm simulate`` loads the kernels built ahead of time (``flexarm._aot``:
the first run asks for them, a background process builds them); before it is timed,
each command runs once and ``python -m flexarm._aot`` finishes those builds. The
same command with ``FLEXARM_AOT=0`` (the JIT's cache only, numba imported) is timed
beside it.

The first command after an installation is emulated by an empty compiled-kernel
cache (``FLEXARM_CACHE_DIR`` pointing to a new directory): every kernel the command
uses compiles. It takes minutes here; ``--no-cold`` skips it.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ARM = str(ROOT / "examples" / "tekweme_two_link.toml")
REPEATS = 5

#: Issue 11, goal 5 [s].
GOAL_SIMULATE = 0.5
GOAL_MODES = 0.3
GOAL_FIRST = 10.0


def _wall(argv: list[str], env: dict[str, str]) -> float:
    """Wall time [s] of one new process running ``argv``."""
    t0 = time.perf_counter()
    subprocess.run(argv, env=env, check=True, capture_output=True)
    return time.perf_counter() - t0


def _median(argv: list[str], env: dict[str, str], repeats: int = REPEATS) -> float:
    _wall(argv, env)  # warm-up: bytecode, kernel cache, file cache
    return statistics.median(_wall(argv, env) for _ in range(repeats))


def _load() -> str:
    try:
        return ", ".join(f"{x:.1f}" for x in os.getloadavg())
    except OSError:  # pragma: no cover - no getloadavg
        return "n/a"


def _mark(value: float, goal: float) -> str:
    return "✔" if value <= goal else "✘"


def bench_start(cold: bool = True) -> list[str]:
    """The start-up figures of ``flexarm modes`` and ``flexarm simulate``."""
    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        env = {
            k: v
            for k, v in os.environ.items()
            if k not in ("PYTHONDONTWRITEBYTECODE", "NUMBA_CACHE_DIR")
        }
        env["PYTHONPYCACHEPREFIX"] = str(Path(tmp) / "pyc")
        env["PYTHONPATH"] = os.pathsep.join(
            [str(ROOT / "src"), *filter(None, [env.get("PYTHONPATH")])]
        )
        out = str(Path(tmp) / "run.csv")
        modes = [py, "-m", "flexarm", "modes", ARM]
        simulate = [
            py, "-m", "flexarm", "simulate", ARM, "--duration", "10",
            "--sample-rate", "10", "--out", out,
        ]  # fmt: skip
        lines = [
            f"(start) new processes, median of {REPEATS} after a warm-up; load "
            f"average {_load()}"
        ]
        floor_py = _median([py, "-c", "pass"], env)
        floor_np = _median([py, "-c", "import numpy"], env)
        floor_nb = _median([py, "-c", "import numpy, numba"], env)
        lines.append(
            f"  floor: python {floor_py:.3f} s, + import numpy {floor_np:.3f} s, "
            f"+ import numba {floor_nb:.3f} s"
        )
        t_modes = _median(modes, env)
        lines.append(
            f"  flexarm modes (link modes as Python, no numba/SciPy): {t_modes:.3f} s "
            f"(goal <= {GOAL_MODES} s {_mark(t_modes, GOAL_MODES)}; "
            f"{t_modes - floor_np:+.3f} s over importing numpy)"
        )
        paper = [*simulate, "--scenario", "paper", "--shafts", "held"]
        for argv in (simulate, paper):  # their kernels built ahead of time
            _wall(argv, env)
        _wall([py, "-m", "flexarm._aot"], env)
        t_sim = _median(simulate, env)
        lines.append(
            f"  flexarm simulate, 10 s, warm cache: {t_sim:.3f} s (goal <= "
            f"{GOAL_SIMULATE} s {_mark(t_sim, GOAL_SIMULATE)}; "
            f"{t_sim - floor_np:+.3f} s over importing numpy: kernels built ahead "
            f"of time, no numba)"
        )
        t_paper = _median(paper, env)
        lines.append(
            f"  ... the paper's scenario, held shafts: {t_paper:.3f} s "
            f"({t_paper - floor_np:+.3f} s over importing numpy)"
        )
        jit_only = {**env, "FLEXARM_AOT": "0"}
        t_jit = _median(simulate, jit_only)
        lines.append(
            f"  ... JIT only (FLEXARM_AOT=0, numba imported): {t_jit:.3f} s "
            f"({t_jit - floor_nb:+.3f} s over importing numpy and numba; "
            f"the built kernels take {t_sim / t_jit:.2f}x of it)"
        )
        if cold:
            cache = Path(tmp) / "empty-cache"
            t_cold = _wall(simulate, {**env, "FLEXARM_CACHE_DIR": str(cache)})
            lines.append(
                f"  flexarm simulate, 10 s, first run (empty kernel cache): "
                f"{t_cold:.1f} s (goal <= {GOAL_FIRST:g} s "
                f"{_mark(t_cold, GOAL_FIRST)})"
            )
            cold_env = {**env, "FLEXARM_CACHE_DIR": str(cache)}
            t_build = _wall([py, "-m", "flexarm._aot"], cold_env)
            lines.append(
                f"  ... its kernels built ahead of time (in the background after "
                f"it; waited for here): {t_build:.1f} s"
            )
            t_again = _wall(simulate, cold_env)
            lines.append(f"  ... the next run from that cache: {t_again:.3f} s")
    return lines


if __name__ == "__main__":
    for line in bench_start("--no-cold" not in sys.argv):
        print(line)
