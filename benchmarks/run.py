"""Run the simulation benchmarks and print figures and ratios.

Usage::

    python benchmarks/run.py            # (a) .. (f), memory, batch
    python benchmarks/run.py goals      # issue 11's goals 1-4 (with the RK45 baseline)
    python benchmarks/run.py a b        # a subset
    python benchmarks/run.py --no-python-baseline   # skip the slow pure-Python RHS
    python benchmarks/run.py memory --memory-durations=1e3,1e4   # goal 6 (minutes)
    python benchmarks/run.py batch      # goal 7
    python benchmarks/run.py start      # goal 5: start-up (--no-cold: warm only)

See ``benchmarks/bench_simulate.py`` (a-d) and ``benchmarks/bench_control.py`` (e,
the compiled servo loop against a Python callback; goals: issue 11's goals 1-4),
``benchmarks/bench_sweep.py``
(f, sweep points per second with 1 and 2 workers), ``benchmarks/bench_memory.py``
(memory: peak RSS of long streamed runs, issue 11 goal 6) and
``benchmarks/bench_batch.py`` (batch: ``simulate_many`` against a loop of single
runs, goal 7) and ``benchmarks/bench_start.py`` (start: new-process start-up of
``flexarm modes`` and ``flexarm simulate``, goal 5) for what each item measures;
the figures of the last run are in ``docs/simulation.md`` and ``docs/sweeps.md`` (f).
"""

from __future__ import annotations

import os
import platform
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_batch as bb
import bench_control as bc
import bench_memory as bm
import bench_simulate as bs
import bench_start as bst
import bench_sweep as bw


def main(argv: list[str]) -> int:
    """Run the items named in ``argv`` (default all); return 0."""
    python_baseline = "--no-python-baseline" not in argv
    items = [a for a in argv if not a.startswith("--")] or [
        "a", "b", "c", "d", "e", "f", "memory", "batch",
    ]  # fmt: skip
    durations = bm.DURATIONS
    for a in argv:
        if a.startswith("--memory-durations="):
            durations = tuple(float(v) for v in a.split("=", 1)[1].split(","))
    import numba
    import numpy
    import scipy

    print(
        f"flexarm simulation benchmarks: {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} CPUs, Python {platform.python_version()}, numpy "
        f"{numpy.__version__}, scipy {scipy.__version__}, numba {numba.__version__}"
    )
    runs = {
        "a": lambda: bs.bench_a(python_baseline),
        "b": bs.bench_b,
        "c": bs.bench_c,
        "d": bs.bench_d,
        "e": bc.bench_e,
        "f": bw.bench_f,
        "goals": lambda: bs.bench_f(python_baseline),
        "memory": lambda: bm.bench_memory(durations),
        "batch": bb.bench_batch,
        "start": lambda: bst.bench_start("--no-cold" not in argv),
    }
    for item in items:
        t0 = time.perf_counter()
        for line in runs[item]():
            print(line, flush=True)
        print(f"  [{item} took {time.perf_counter() - t0:.1f} s]", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
