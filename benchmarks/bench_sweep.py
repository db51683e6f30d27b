"""Benchmark of sweeps (``python benchmarks/run.py f``): points per second.

(f) the Table 1 arm (examples/tekweme_two_link.toml):

- a modal sweep: ``joints.*.stiffness = log:1:1e5:100`` x ``payload.mass =
  lin:0:0.5:10`` (1000 points), outputs link_frequencies, whole_arm_held,
  whole_arm_free;
- a simulation sweep: ``joints.*.stiffness = log:10:1e4:64`` (64 points), the
  paper's release with the shafts held for 2 s (outputs release);

each with 1 worker (in this process) and 2 local worker processes: cold (the pool
started for the run: the workers' start, imports and loading of the cached kernels
are in the time, as for one ``flexarm sweep`` command) and warm (the same pool again,
as for a later sweep of the same Python process). The 2-worker result equals the
1-worker one (checked).

Goal (issue 12): a sweep scales out over the machine's cores: 2 workers at least
1.6x the points per second of 1 on a 2-core machine. Not a test: wall times depend
on the machine's load (the figures in docs/sweeps.md say what else ran).
"""

from __future__ import annotations

import time

import numpy as np

from flexarm.io.preset_arms import tekweme_two_link
from flexarm.sweep import run_sweep

GOAL_RATIO = 1.6
MODAL = (
    {"joints.*.stiffness": "log:1:1e5:100", "payload.mass": "lin:0:0.5:10"},
    "link_frequencies,whole_arm_held,whole_arm_free",
)
SIMULATION = ({"joints.*.stiffness": "log:10:1e4:64"}, "release")


def _rate(params: dict, outputs: str, workers: int) -> tuple[float, object]:
    t0 = time.perf_counter()
    ds = run_sweep(tekweme_two_link(), params, outputs, workers=workers)
    wall = time.perf_counter() - t0
    n = int(np.prod([ds.sizes[d] for d in params]))
    return n / wall, ds


def bench_f() -> list[str]:
    """Points per second of a modal and a simulation sweep, 1 and 2 workers."""
    lines = ["(f) sweeps of the Table 1 arm, points per second (1 worker / 2 workers):"]
    for label, (params, outputs) in (("modal", MODAL), ("simulation", SIMULATION)):
        small = {k: (v.rsplit(":", 1)[0] + ":2") for k, v in params.items()}
        run_sweep(tekweme_two_link(), small, outputs, workers=1)  # kernels loaded
        r1, a = _rate(params, outputs, 1)
        cold, b = _rate(params, outputs, 2)
        r2, b = _rate(params, outputs, 2)
        same = all(
            np.array_equal(a[v].values, b[v].values, equal_nan=True)  # type: ignore[index]
            for v in a.data_vars  # type: ignore[attr-defined]
        )
        ratio = r2 / r1
        ok = "✔" if ratio >= GOAL_RATIO else "✘"
        n = int(np.prod([a.sizes[d] for d in params]))  # type: ignore[attr-defined]
        lines.append(
            f"  {label} ({n} points, {outputs}): 1 worker {r1:.1f} points/s; "
            f"2 workers cold {cold:.1f}, warm {r2:.1f} points/s; warm 2w/1w "
            f"{ratio:.2f}x [goal >= {GOAL_RATIO:g}x {ok}]; equal: {same}"
        )
    return lines


if __name__ == "__main__":
    for line in bench_f():
        print(line)
