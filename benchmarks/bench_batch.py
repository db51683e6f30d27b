"""A batch of runs on all cores against a loop of single runs (issue 11, goal 7).

The batch: the Table 1 arm (2 links x 2 modes, sigma = 300 N m/rad, no damping),
10 s of the paper's release scaled to 12 initial tip deflections (0.002 .. 0.024 m),
held shafts, rtol 1e-8, 100 Hz output — each run about the cost of the paper's case.
Three ways to run it, after a warm-up (compiled integrators loaded):

* a loop of single ``simulate`` calls (the baseline);
* ``simulate_many`` (threads; the compiled integrators release the GIL);
* a process pool (``concurrent.futures.ProcessPoolExecutor``, forked workers that
  inherit the loaded integrators; each returns the final state).

Each is timed as the best of a few interleaved repeats; the batch results are
checked equal to the single runs (bit for bit). The speed-up needs the cores free: the
load average is printed beside it. Usage: ``python benchmarks/run.py batch``.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from flexarm.dynamics import assemble_model
from flexarm.io.preset_arms import tekweme_two_link
from flexarm.simulation import (
    SimulationCase,
    paper_initial_state,
    simulate,
    simulate_many,
)

GOAL = 1.8  # speed-up on 2 cores
N_CASES = 12
COMMON = {"duration": 10.0, "shafts": "held", "rtol": 1e-8, "atol": 1e-10,
          "sample_rate": 100.0, "method": "auto"}  # fmt: skip
_MODEL = None


def _model():
    global _MODEL
    if _MODEL is None:
        _MODEL = assemble_model(tekweme_two_link(stiffness=300.0), damping="none")
    return _MODEL


def cases() -> list[SimulationCase]:
    """The batch: the paper's state scaled to tip deflections 0.002 .. 0.024 m."""
    q0, qd0 = paper_initial_state(_model())
    return [
        SimulationCase(q0=q0 * (k + 1) / 5.0, qd0=qd0, label=f"{2 * (k + 1)} mm")
        for k in range(N_CASES)
    ]


def _final_state(sol) -> np.ndarray:
    return np.r_[sol.q[:, -1], sol.qd[:, -1]]


def _one(index: int) -> np.ndarray:  # a process-pool task
    case = cases()[index]
    kw = {k: v for k, v in COMMON.items() if k != "duration"}
    return _final_state(simulate(_model(), COMMON["duration"], **kw, **case.keywords()))


def bench_batch(repeats: int = 3) -> list[str]:
    """Wall times of the three ways and the speed-ups over the loop."""
    model = _model()
    todo = cases()
    kw = {k: v for k, v in COMMON.items() if k != "duration"}
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 1
    lines = [
        f"(batch) goal 7: {N_CASES} runs of 10 s, Table 1 arm, no damping, held "
        f"shafts, rtol 1e-8, {cores} cores, best of {repeats}"
    ]
    simulate_many(model, todo[:2], **COMMON)  # warm-up: load the integrators

    def loop():
        return [simulate(model, 10.0, **kw, **c.keywords()) for c in todo]

    def timed(fn):
        t0 = time.perf_counter()
        out = fn()
        return time.perf_counter() - t0, out

    ctx = multiprocessing.get_context("fork")
    t_loop = t_many = t_proc = math.inf
    with ProcessPoolExecutor(max_workers=cores, mp_context=ctx) as pool:
        list(pool.map(_one, range(cores)))  # start the workers
        # interleaved repeats: a change of the machine's load hits all three alike
        for _ in range(repeats):
            dt, singles = timed(loop)
            t_loop = min(t_loop, dt)
            dt, batch = timed(lambda: simulate_many(model, todo, **COMMON))
            t_many = min(t_many, dt)
            dt, finals = timed(lambda: list(pool.map(_one, range(N_CASES))))
            t_proc = min(t_proc, dt)
    same = all(
        np.array_equal(a.q, b.q) and np.array_equal(a.qd, b.qd) and a.nfev == b.nfev
        for a, b in zip(singles, batch, strict=True)
    )
    same_p = all(
        np.array_equal(f, _final_state(s)) for f, s in zip(finals, singles, strict=True)
    )
    nfev = sum(s.nfev for s in singles)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    lines.append(
        f"  loop of single simulate calls : {t_loop:6.3f} s ({nfev} evaluations, "
        f"{singles[0].method}; load average {load:.1f})"
    )
    lines.append(
        f"  simulate_many (threads)       : {t_many:6.3f} s  speed-up "
        f"{t_loop / t_many:4.2f}x  (results equal the single runs bit for bit: "
        f"{same})"
    )
    lines.append(
        f"  process pool (fork, warm)     : {t_proc:6.3f} s  speed-up "
        f"{t_loop / t_proc:4.2f}x  (final states equal: {same_p})"
    )
    ratio = t_loop / t_many
    lines.append(
        f"  simulate_many speed-up {ratio:.2f}x on {cores} cores   goal >= {GOAL:g}x: "
        f"{'met' if ratio >= GOAL else 'NOT met'}"
    )
    return lines


if __name__ == "__main__":
    for line in bench_batch():
        print(line, flush=True)
