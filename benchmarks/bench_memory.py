"""Peak memory of long runs streamed to a CSV file (issue 11, goal 6).

``flexarm simulate ... --out F.csv`` integrates and writes its samples a block at a
time (:func:`flexarm.simulation.simulate_to_csv`), so its peak resident memory must
not grow with the duration. Each duration runs in a new process (the peak RSS of that
child, from ``os.wait4``); the scenario is cheap on purpose (the paper's release with
the paper's damping, free shafts: the arm settles and the steps grow long), so that
the cost is the output itself: 1e4 s at 1 kHz is 1e7 rows, 3.5 GB of CSV. For
comparison the same run of the shortest duration in memory (``simulate`` then
``Solution.to_csv``, what ``--plot`` needs).

Usage: ``python benchmarks/run.py memory`` (``--memory-durations=1e3,1e4``).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time

from flexarm.io.preset_arms import preset_path

RATE = 1000.0  # [Hz]
DURATIONS = (1e3, 1e4)  # [s]
GOAL = 1.1  # peak RSS of the longest over the shortest run


def _cmd(duration: float, out: str, *, plot: str | None = None) -> list[str]:
    exe = shutil.which("flexarm")
    prefix = (
        [exe]
        if exe
        else [sys.executable, "-c", "import sys; from flexarm.cli import main; "
              "sys.exit(main())"]
    )  # fmt: skip
    cmd = [
        *prefix, "simulate", preset_path("tekweme_two_link"), "--duration",
        f"{duration:g}", "--scenario", "paper", "--shafts", "free", "--damping",
        "paper", "--sample-rate", f"{RATE:g}", "--out", out,
    ]  # fmt: skip
    return [*cmd, "--plot", plot] if plot else cmd


def peak_rss(cmd: list[str]) -> tuple[float, float, int]:
    """(peak resident memory [MB], wall time [s], exit status) of ``cmd``."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    if proc.stderr is not None:
        proc.stderr.close()
    return usage.ru_maxrss / 1024.0, wall, os.waitstatus_to_exitcode(status)


def bench_memory(durations: tuple[float, ...] = DURATIONS) -> list[str]:
    """Peak RSS of ``flexarm simulate --out`` for each duration, and the ratio."""
    lines = [
        f"(memory) goal 6: `flexarm simulate` streamed to --out, paper's release, "
        f"free shafts, paper damping, {RATE:g} Hz output, a new process per duration"
    ]
    peaks = []
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run.csv")
        for d in durations:
            mb, wall, rc = peak_rss(_cmd(d, out))
            size = os.path.getsize(out) / 1e9 if os.path.exists(out) else 0.0
            peaks.append(mb)
            lines.append(
                f"  {d:8g} s: {int(d * RATE) + 1:>10,d} rows, {size:6.2f} GB CSV, peak "
                f"RSS {mb:7.1f} MB, {wall:7.1f} s (exit {rc})"
            )
        d0 = durations[0]
        mb, wall, rc = peak_rss(_cmd(d0, out, plot=os.path.join(tmp, "run.png")))
        lines.append(
            f"  in memory (--plot), {d0:g} s: peak RSS {mb:7.1f} MB, {wall:7.1f} s "
            f"(exit {rc})"
        )
    ratio = peaks[-1] / peaks[0]
    lines.append(
        f"  peak RSS {durations[-1]:g} s / {durations[0]:g} s = {ratio:.3f}   goal <= "
        f"{GOAL:g}: {'met' if ratio <= GOAL else 'NOT met'}"
    )
    return lines


if __name__ == "__main__":
    args = [float(a) for a in sys.argv[1:]] or list(DURATIONS)
    for line in bench_memory(tuple(args)):
        print(line, flush=True)
